//! Server (robot → client) packets other than the SIP and CONFIG, and a dispatcher over all.

use super::config::{ConfigPacket, CONFIG_TYPE};
use super::packet::Packet;
use super::sip::{Sip, SIP_MOVING, SIP_STOPPED};
use crate::error::{Error, Result};

/// The SYNC2 reply: three NUL-terminated strings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyncReply {
    /// Robot name ("MobileSim").
    pub name: String,
    /// Robot type/class ("Pioneer").
    pub class: String,
    /// Robot subtype ("p3at", "p3at-sh").
    pub subclass: String,
}

impl SyncReply {
    /// The type-2 packet.
    pub fn to_packet(&self) -> Packet {
        let mut d = Vec::new();
        for s in [&self.name, &self.class, &self.subclass] {
            d.extend_from_slice(s.as_bytes());
            d.push(0);
        }
        Packet::new(2, d)
    }

    /// Parses a type-2 packet; missing strings read as empty.
    pub fn parse(packet: &Packet) -> Result<Self> {
        if packet.kind != 2 {
            return Err(Error::Protocol(format!(
                "packet type 0x{:02X} is not a SYNC2 reply",
                packet.kind
            )));
        }
        let mut parts = packet
            .data
            .split(|&b| b == 0)
            .map(|s| String::from_utf8_lossy(s).into_owned());
        Ok(Self {
            name: parts.next().unwrap_or_default(),
            class: parts.next().unwrap_or_default(),
            subclass: parts.next().unwrap_or_default(),
        })
    }
}

/// Encoder packet (0x90): raw left and right encoder counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EncoderPacket {
    /// Left encoder count.
    pub left: i32,
    /// Right encoder count.
    pub right: i32,
}

/// I/O packet (0xF0).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IoPacket {
    /// Digital inputs.
    pub digital_in: Vec<u8>,
    /// Digital outputs.
    pub digital_out: Vec<u8>,
    /// Analog inputs.
    pub analog: Vec<u16>,
}

/// Any packet a robot sends, classified.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ServerPacket {
    /// Echo of SYNC0 / SYNC1 during the handshake (type 0 / 1, no data).
    SyncEcho(u8),
    /// SYNC2 reply.
    Sync2(SyncReply),
    /// A standard SIP.
    Sip(Sip),
    /// A CONFIG packet.
    Config(Box<ConfigPacket>),
    /// Encoder packet.
    Encoder(EncoderPacket),
    /// I/O packet.
    Io(IoPacket),
    /// Microcontroller reset (0xFF) or reset with diagnostics (0xFE): the session is over.
    Reset(u8),
    /// Any other type, kept raw.
    Other(Packet),
}

impl ServerPacket {
    /// Classifies and parses a packet. Malformed SIP/CONFIG/encoder/I/O bodies are errors.
    pub fn parse(packet: &Packet) -> Result<Self> {
        Ok(match packet.kind {
            0 | 1 => Self::SyncEcho(packet.kind),
            2 => Self::Sync2(SyncReply::parse(packet)?),
            SIP_STOPPED | SIP_MOVING => Self::Sip(Sip::parse(packet)?),
            CONFIG_TYPE => Self::Config(Box::new(ConfigPacket::parse(packet)?)),
            0x90 => {
                let d = &packet.data;
                if d.len() < 8 {
                    return Err(Error::Protocol(
                        "encoder packet shorter than 8 bytes".into(),
                    ));
                }
                Self::Encoder(EncoderPacket {
                    left: i32::from_le_bytes([d[0], d[1], d[2], d[3]]),
                    right: i32::from_le_bytes([d[4], d[5], d[6], d[7]]),
                })
            }
            0xF0 => Self::Io(parse_io(&packet.data)?),
            0xFE | 0xFF => Self::Reset(packet.kind),
            _ => Self::Other(packet.clone()),
        })
    }
}

fn parse_io(d: &[u8]) -> Result<IoPacket> {
    let bad = || Error::Protocol("I/O packet truncated".into());
    let mut pos = 0;
    let mut take = |n: usize| -> Result<&[u8]> {
        let s = d.get(pos..pos + n).ok_or_else(bad)?;
        pos += n;
        Ok(s)
    };
    let n = usize::from(take(1)?[0]);
    let digital_in = take(n)?.to_vec();
    let m = usize::from(take(1)?[0]);
    let digital_out = take(m)?.to_vec();
    let a = usize::from(take(1)?[0]);
    let analog = take(2 * a)?
        .chunks_exact(2)
        .map(|c| u16::from_le_bytes([c[0], c[1]]))
        .collect();
    Ok(IoPacket {
        digital_in,
        digital_out,
        analog,
    })
}
