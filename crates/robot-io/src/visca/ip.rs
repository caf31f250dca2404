//! Sony's VISCA over IP (VISCA.md §7): an 8-byte header in front of each VISCA packet, one
//! packet per UDP datagram, and the client transport that speaks it (`udp://host:port`).
//!
//! ```text
//! bytes 0-1  payload type   01 00 command · 01 10 inquiry · 01 11 reply · 01 20 device setting
//!                           02 00 control · 02 01 control reply
//! bytes 2-3  payload length (big-endian, 1..16)
//! bytes 4-7  sequence number (big-endian; the controller counts up, replies echo it)
//! bytes 8..  the VISCA packet
//! ```
//!
//! Control RESET (payload `01`) sets the sequence counter back to 0 and is acknowledged with a
//! control reply `01`; a camera reports a sequence-number abnormality with control reply
//! `0F 01` and a malformed message or unknown type with `0F 02`.

use crate::error::{Error, Result};
use crate::transport::Transport;
use std::collections::VecDeque;
use std::io::ErrorKind;
use std::net::{ToSocketAddrs, UdpSocket};
use std::time::{Duration, Instant};

/// The UDP port Sony cameras listen on.
pub const VISCA_IP_PORT: u16 = 52381;
/// Longest payload (one VISCA packet).
pub const MAX_PAYLOAD: usize = 16;

/// The payload type in bytes 0–1 of the header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PayloadType {
    /// `01 00`: a VISCA command (some clients send inquiries with it too).
    Command,
    /// `01 10`: a VISCA inquiry.
    Inquiry,
    /// `01 11`: a VISCA reply (ACK, Completion, error).
    Reply,
    /// `01 20`: a VISCA device-setting command.
    DeviceSetting,
    /// `02 00`: a control command (RESET).
    Control,
    /// `02 01`: a control reply.
    ControlReply,
}

impl PayloadType {
    /// The two header bytes as one number.
    pub fn code(self) -> u16 {
        match self {
            Self::Command => 0x0100,
            Self::Inquiry => 0x0110,
            Self::Reply => 0x0111,
            Self::DeviceSetting => 0x0120,
            Self::Control => 0x0200,
            Self::ControlReply => 0x0201,
        }
    }

    /// The type for a header code, if it is one.
    pub fn from_code(code: u16) -> Option<Self> {
        Some(match code {
            0x0100 => Self::Command,
            0x0110 => Self::Inquiry,
            0x0111 => Self::Reply,
            0x0120 => Self::DeviceSetting,
            0x0200 => Self::Control,
            0x0201 => Self::ControlReply,
            _ => return None,
        })
    }
}

/// Control payload RESET, and its acknowledge in a control reply.
pub const CONTROL_RESET: [u8; 1] = [0x01];
/// Control-reply payload: sequence-number abnormality.
pub const ERROR_SEQUENCE: [u8; 2] = [0x0F, 0x01];
/// Control-reply payload: abnormal message (bad length or unknown payload type).
pub const ERROR_MESSAGE: [u8; 2] = [0x0F, 0x02];

/// One VISCA-over-IP message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IpMessage {
    /// What the payload is.
    pub kind: PayloadType,
    /// Sequence number.
    pub sequence: u32,
    /// The VISCA packet or control payload, 1–16 bytes.
    pub payload: Vec<u8>,
}

/// Why a datagram is not a VISCA-over-IP message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IpError {
    /// Shorter than the 8-byte header: nothing to answer (no sequence number).
    NoHeader,
    /// A header, but an unknown type, a length of 0 or over 16, or a length that is not the
    /// payload's. Carries the sequence number, so the camera can answer `0F 02`.
    Abnormal {
        /// The datagram's sequence number.
        sequence: u32,
    },
}

impl IpMessage {
    /// A message.
    pub fn new(kind: PayloadType, sequence: u32, payload: Vec<u8>) -> Self {
        Self {
            kind,
            sequence,
            payload,
        }
    }

    /// The datagram bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(8 + self.payload.len());
        out.extend_from_slice(&self.kind.code().to_be_bytes());
        // Payloads are at most 16 bytes: the length always fits.
        out.extend_from_slice(&(self.payload.len().min(0xFFFF) as u16).to_be_bytes());
        out.extend_from_slice(&self.sequence.to_be_bytes());
        out.extend_from_slice(&self.payload);
        out
    }

    /// Parses one datagram. Never panics.
    pub fn parse(datagram: &[u8]) -> std::result::Result<Self, IpError> {
        let [t0, t1, l0, l1, s0, s1, s2, s3, payload @ ..] = datagram else {
            return Err(IpError::NoHeader);
        };
        let sequence = u32::from_be_bytes([*s0, *s1, *s2, *s3]);
        let length = usize::from(u16::from_be_bytes([*l0, *l1]));
        let kind = PayloadType::from_code(u16::from_be_bytes([*t0, *t1]));
        match kind {
            Some(kind) if (1..=MAX_PAYLOAD).contains(&length) && length == payload.len() => {
                Ok(Self::new(kind, sequence, payload.to_vec()))
            }
            _ => Err(IpError::Abnormal { sequence }),
        }
    }
}

/// The client side of VISCA over IP: a connected UDP socket that wraps each VISCA packet
/// written in a header and hands the payloads of replies to the reader.
///
/// Inquiries (`8x 09 …`) go out as type `01 10`, everything else as `01 00`; the sequence
/// number counts up from 0 after [`ViscaIpTransport::reset`]. Replies are taken whatever their
/// sequence number (a Completion echoes the number of the command it ends, which is older
/// than the latest); the VISCA socket numbers in them say what they answer.
#[derive(Debug)]
pub struct ViscaIpTransport {
    socket: UdpSocket,
    peer: String,
    sequence: u32,
    pending: VecDeque<u8>,
}

impl ViscaIpTransport {
    /// Opens a UDP socket to `host:port` and sends control RESET, waiting at most `timeout`
    /// for its acknowledge.
    pub fn connect(addr: &str, timeout: Duration) -> Result<Self> {
        let peer = format!("udp://{addr}");
        let target = addr
            .to_socket_addrs()
            .map_err(|e| Error::io(format!("resolving {peer}"), e))?
            .next()
            .ok_or_else(|| {
                Error::io(
                    format!("resolving {peer}"),
                    std::io::Error::new(ErrorKind::NotFound, "no address"),
                )
            })?;
        let local = if target.is_ipv4() {
            "0.0.0.0:0"
        } else {
            "[::]:0"
        };
        let ctx = || format!("opening {peer}");
        let socket = UdpSocket::bind(local).map_err(|e| Error::io(ctx(), e))?;
        socket.connect(target).map_err(|e| Error::io(ctx(), e))?;
        let mut t = Self {
            socket,
            peer,
            sequence: 0,
            pending: VecDeque::new(),
        };
        t.reset(timeout)?;
        Ok(t)
    }

    /// Control RESET: the camera's expected sequence number and ours go back to 0.
    pub fn reset(&mut self, timeout: Duration) -> Result<()> {
        let msg = IpMessage::new(PayloadType::Control, 0, CONTROL_RESET.to_vec());
        self.send_datagram(&msg.encode())?;
        let deadline = Instant::now() + timeout;
        while let Some(m) = self.recv(deadline)? {
            if m.kind == PayloadType::ControlReply && m.payload == CONTROL_RESET {
                self.sequence = 0;
                self.pending.clear();
                return Ok(());
            }
        }
        Err(Error::Timeout {
            what: format!("the RESET acknowledge from the camera at {}", self.peer),
            waited: timeout,
        })
    }

    fn send_datagram(&self, bytes: &[u8]) -> Result<()> {
        match self.socket.send(bytes) {
            Ok(_) => Ok(()),
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => Err(Error::Disconnected(
                format!("nothing listens on {}", self.peer),
            )),
            Err(e) => Err(Error::io(self.peer.clone(), e)),
        }
    }

    /// The next well-formed message before `deadline`; `None` at the deadline.
    fn recv(&mut self, deadline: Instant) -> Result<Option<IpMessage>> {
        let mut buf = [0u8; 64];
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Ok(None);
            }
            let wait = (deadline - now).max(Duration::from_millis(1));
            self.socket
                .set_read_timeout(Some(wait))
                .map_err(|e| Error::io(self.peer.clone(), e))?;
            match self.socket.recv(&mut buf) {
                Ok(n) => {
                    // Datagrams that are not VISCA over IP are dropped, like line noise.
                    if let Ok(m) = IpMessage::parse(&buf[..n]) {
                        return Ok(Some(m));
                    }
                }
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                    return Ok(None)
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                // An ICMP "port unreachable" for an earlier datagram.
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => {
                    return Err(Error::Disconnected(format!(
                        "nothing listens on {}",
                        self.peer
                    )))
                }
                Err(e) => return Err(Error::io(self.peer.clone(), e)),
            }
        }
    }
}

impl Transport for ViscaIpTransport {
    fn read_before(&mut self, buf: &mut [u8], deadline: Instant) -> Result<usize> {
        while self.pending.is_empty() {
            let Some(m) = self.recv(deadline)? else {
                return Ok(0);
            };
            match m.kind {
                PayloadType::Reply => self.pending.extend(m.payload),
                PayloadType::ControlReply if m.payload == ERROR_SEQUENCE => {
                    return Err(Error::Protocol(format!(
                        "the camera at {} reported a sequence-number abnormality (0F 01)",
                        self.peer
                    )))
                }
                PayloadType::ControlReply if m.payload == ERROR_MESSAGE => {
                    return Err(Error::Protocol(format!(
                        "the camera at {} reported an abnormal message (0F 02)",
                        self.peer
                    )))
                }
                _ => {}
            }
        }
        let n = buf.len().min(self.pending.len());
        for (slot, b) in buf.iter_mut().zip(self.pending.drain(..n)) {
            *slot = b;
        }
        Ok(n)
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        // One VISCA packet per write (the client writes whole frames); a longer write is
        // split at its terminators so each datagram carries one packet.
        for packet in bytes.split_inclusive(|&b| b == 0xFF) {
            let kind = if packet.get(1) == Some(&0x09) {
                PayloadType::Inquiry
            } else {
                PayloadType::Command
            };
            let msg = IpMessage::new(kind, self.sequence, packet.to_vec());
            self.send_datagram(&msg.encode())?;
            self.sequence = self.sequence.wrapping_add(1);
        }
        Ok(())
    }

    fn clear_input(&mut self) -> Result<()> {
        self.pending.clear();
        let deadline = Instant::now() + Duration::from_millis(5);
        while self.recv(deadline)?.is_some() {}
        Ok(())
    }

    fn try_clone(&self) -> Result<Box<dyn Transport>> {
        let socket = self
            .socket
            .try_clone()
            .map_err(|e| Error::io(self.peer.clone(), e))?;
        Ok(Box::new(Self {
            socket,
            peer: self.peer.clone(),
            sequence: self.sequence,
            pending: VecDeque::new(),
        }))
    }

    fn set_baud_rate(&mut self, _baud: u32) -> Result<()> {
        Ok(())
    }

    fn is_serial(&self) -> bool {
        false
    }

    fn describe(&self) -> String {
        self.peer.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_from_visca_md() {
        // VISCA.md §8 vector 25: Home with sequence 0x2A.
        let home = IpMessage::new(
            PayloadType::Command,
            0x2A,
            vec![0x81, 0x01, 0x06, 0x04, 0xFF],
        );
        assert_eq!(
            home.encode(),
            [0x01, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00, 0x2A, 0x81, 0x01, 0x06, 0x04, 0xFF]
        );
        // Vector 27: control RESET.
        let reset = [0x02, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x01];
        assert_eq!(
            IpMessage::parse(&reset),
            Ok(IpMessage::new(PayloadType::Control, 0, vec![0x01]))
        );
        assert_eq!(IpMessage::parse(&reset[..7]), Err(IpError::NoHeader));
        // Length field disagreeing with the payload, unknown type, empty payload.
        let mut bad = reset;
        bad[3] = 2;
        assert_eq!(
            IpMessage::parse(&bad),
            Err(IpError::Abnormal { sequence: 0 })
        );
        let mut bad = reset;
        bad[1] = 0x07;
        assert!(IpMessage::parse(&bad).is_err());
        assert!(IpMessage::parse(&[1, 0, 0, 0, 0, 0, 0, 9]).is_err());
    }
}
