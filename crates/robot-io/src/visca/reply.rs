//! Camera replies: ACK, Completion (with inquiry data), errors with sockets, and the network
//! administration replies (VISCA.md §3–§4).

use super::frame::Frame;
use crate::error::{Error, Result, ViscaErrorCode};

/// One reply from a camera.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reply {
    /// `z0 4y FF`: command accepted into socket y.
    Ack {
        /// Socket 1 or 2.
        socket: u8,
    },
    /// `z0 5y data… FF`: command in socket y finished, or (socket 0) an inquiry answer /
    /// IF_Clear completion.
    Completion {
        /// Socket; 0 for inquiries and IF_Clear.
        socket: u8,
        /// Inquiry data (empty for commands).
        data: Vec<u8>,
    },
    /// `z0 6y code FF`.
    Error {
        /// Socket (0 for syntax / buffer full).
        socket: u8,
        /// What went wrong.
        code: ViscaErrorCode,
    },
    /// `88 30 0n FF`: the Address Set came back with the next free address n.
    AddressSet {
        /// One more than the last camera's address.
        next: u8,
    },
    /// `88 01 00 01 FF`: broadcast IF_Clear came back.
    IfClearBroadcast,
    /// `z0 38 FF`: the chain changed; re-send Address Set.
    NetworkChange,
}

impl Reply {
    /// The frame camera `camera` sends.
    pub fn to_frame(&self, camera: u8) -> Frame {
        match self {
            Self::Ack { socket } => Frame::from_camera(camera, vec![0x40 | (socket & 0x0F)]),
            Self::Completion { socket, data } => {
                let mut m = vec![0x50 | (socket & 0x0F)];
                m.extend_from_slice(data);
                Frame::from_camera(camera, m)
            }
            Self::Error { socket, code } => {
                Frame::from_camera(camera, vec![0x60 | (socket & 0x0F), code.byte()])
            }
            Self::AddressSet { next } => Frame::broadcast(vec![0x30, *next]),
            Self::IfClearBroadcast => Frame::broadcast(vec![0x01, 0x00, 0x01]),
            Self::NetworkChange => Frame::from_camera(camera, vec![0x38]),
        }
    }

    /// Parses a reply frame into (camera address, reply). Broadcast replies report address 0.
    pub fn parse(frame: &Frame) -> Result<(u8, Self)> {
        let m = frame.message.as_slice();
        if frame.header == 0x88 {
            return match m {
                [0x30, n] => Ok((0, Self::AddressSet { next: *n })),
                [0x01, 0x00, 0x01] => Ok((0, Self::IfClearBroadcast)),
                _ => Err(Error::Protocol(format!(
                    "unexpected broadcast reply {m:02X?}"
                ))),
            };
        }
        if frame.header & 0x8F != 0x80 || frame.sender() == 0 {
            return Err(Error::Protocol(format!(
                "0x{:02X} is not a camera-to-controller header",
                frame.header
            )));
        }
        let camera = frame.sender();
        let reply = match m {
            [0x38] => Self::NetworkChange,
            [b] if b & 0xF0 == 0x40 => Self::Ack { socket: b & 0x0F },
            [b, data @ ..] if b & 0xF0 == 0x50 => Self::Completion {
                socket: b & 0x0F,
                data: data.to_vec(),
            },
            [b, code] if b & 0xF0 == 0x60 => Self::Error {
                socket: b & 0x0F,
                code: ViscaErrorCode::from_byte(*code),
            },
            _ => return Err(Error::Protocol(format!("unknown camera reply {m:02X?}"))),
        };
        Ok((camera, reply))
    }
}
