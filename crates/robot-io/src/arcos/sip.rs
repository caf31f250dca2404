//! The standard SIP (types 0x32 / 0x33), raw fields exactly as on the wire (ARCOS.md §6).
//!
//! Fields after the sonar block are optional, as ARIA reads each only if bytes remain.

use super::packet::Packet;
use crate::error::{Error, Result};

/// SIP type byte: robot stopped.
pub const SIP_STOPPED: u8 = 0x32;
/// SIP type byte: robot moving.
pub const SIP_MOVING: u8 = 0x33;

/// One sonar reading in a SIP: disc number and raw range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawSonar {
    /// 0-based disc index.
    pub disc: u8,
    /// Range in RangeConvFactor units (mm on the P3-AT).
    pub range: u16,
}

/// The optional tail after the sonar block (ARIA reads each field only if present).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SipTail {
    /// Gripper state.
    pub grip_state: u8,
    /// Selected analog port.
    pub analog_port: u8,
    /// Analog reading.
    pub analog: u8,
    /// Digital inputs.
    pub digital_in: u8,
    /// Digital outputs.
    pub digital_out: u8,
    /// Battery × 10 V (higher resolution than the byte at offset 14).
    pub battery_x10: Option<u16>,
    /// Charge state (0 not charging … 4 balance).
    pub charge_state: Option<u8>,
    /// Rotational velocity in 0.1 deg/s.
    pub rot_vel: Option<i16>,
    /// Fault flags.
    pub fault_flags: Option<u16>,
}

/// A standard SIP, raw.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sip {
    /// `true` for type 0x33 (moving), `false` for 0x32.
    pub moving: bool,
    /// 15-bit X counter (mask 0x7FFF applied).
    pub x: u16,
    /// 15-bit Y counter.
    pub y: u16,
    /// Heading, 4096 units per revolution.
    pub theta: i16,
    /// Left wheel velocity, VelConvFactor units.
    pub left_vel: i16,
    /// Right wheel velocity.
    pub right_vel: i16,
    /// Battery × 10 V.
    pub battery: u8,
    /// Bit 0 left stalled, bits 1–7 rear bumpers, bit 8 right stalled, bits 9–15 front bumpers.
    pub stall_bump: u16,
    /// Legacy heading set-point.
    pub control: i16,
    /// Bit 0 motors enabled, bits 1–4 sonar arrays, bit 5 e-stop.
    pub flags: u16,
    /// Compass, 2° units.
    pub compass: u8,
    /// The sonar readings in this packet.
    pub sonar: Vec<RawSonar>,
    /// The optional fields after the sonar block, if any byte of them is present.
    pub tail: Option<SipTail>,
}

/// Little-endian field reader over a packet's data; the offsets in ARCOS.md §6 are from FA, so
/// data offset = table offset − 4.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn u8(&mut self) -> Option<u8> {
        let b = *self.bytes.get(self.pos)?;
        self.pos += 1;
        Some(b)
    }
    fn u16(&mut self) -> Option<u16> {
        let b = self.bytes.get(self.pos..self.pos + 2)?;
        self.pos += 2;
        Some(u16::from_le_bytes([b[0], b[1]]))
    }
    fn i16(&mut self) -> Option<i16> {
        self.u16().map(|v| v as i16)
    }
    fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.pos)
    }
}

/// Bytes of the fixed part of the SIP data (XPOS … SONAR COUNT).
const FIXED_LEN: usize = 19;

impl Sip {
    /// Parses a SIP out of a packet of type 0x32/0x33.
    ///
    /// Rejects (as [`Error::Protocol`]) a wrong type, a packet too short for its fixed fields or
    /// for the sonar count it announces, a sonar disc number ≥ 32 or reported twice — checks that catch most
    /// corruption the checksum lets through.
    pub fn parse(packet: &Packet) -> Result<Self> {
        let moving = match packet.kind {
            SIP_STOPPED => false,
            SIP_MOVING => true,
            k => {
                return Err(Error::Protocol(format!(
                    "packet type 0x{k:02X} is not a SIP (0x32/0x33)"
                )))
            }
        };
        let d = &packet.data;
        if d.len() < FIXED_LEN {
            return Err(Error::Protocol(format!(
                "a SIP has at least {FIXED_LEN} data bytes, got {}",
                d.len()
            )));
        }
        let short = || Error::Protocol("SIP truncated".into());
        let mut c = Cursor { bytes: d, pos: 0 };
        let x = c.u16().ok_or_else(short)? & 0x7FFF;
        let y = c.u16().ok_or_else(short)? & 0x7FFF;
        let theta = c.i16().ok_or_else(short)?;
        let left_vel = c.i16().ok_or_else(short)?;
        let right_vel = c.i16().ok_or_else(short)?;
        let battery = c.u8().ok_or_else(short)?;
        let stall_bump = c.u16().ok_or_else(short)?;
        let control = c.i16().ok_or_else(short)?;
        let flags = c.u16().ok_or_else(short)?;
        let compass = c.u8().ok_or_else(short)?;
        let count = c.u8().ok_or_else(short)?;
        // ARIA reads the count as a signed byte; a negative count means none.
        let count = if count >= 0x80 { 0 } else { usize::from(count) };
        if c.remaining() < 3 * count {
            return Err(Error::Protocol(format!(
                "SIP announces {count} sonar readings but only {} bytes follow",
                c.remaining()
            )));
        }
        let mut sonar = Vec::with_capacity(count);
        for _ in 0..count {
            let disc = c.u8().ok_or_else(short)?;
            let range = c.u16().ok_or_else(short)?;
            if disc >= 32 {
                return Err(Error::Protocol(format!(
                    "sonar disc number {disc} is out of range"
                )));
            }
            // ARCOS reports each disc at most once per SIP; a repeat is corruption.
            if sonar.iter().any(|s: &RawSonar| s.disc == disc) {
                return Err(Error::Protocol(format!("sonar disc {disc} reported twice")));
            }
            sonar.push(RawSonar { disc, range });
        }
        let tail = if c.remaining() == 0 {
            None
        } else {
            Some(SipTail {
                grip_state: c.u8().unwrap_or(0),
                analog_port: c.u8().unwrap_or(0),
                analog: c.u8().unwrap_or(0),
                digital_in: c.u8().unwrap_or(0),
                digital_out: c.u8().unwrap_or(0),
                battery_x10: c.u16(),
                charge_state: c.u8(),
                rot_vel: c.i16(),
                fault_flags: c.u16(),
            })
        };
        Ok(Self {
            moving,
            x,
            y,
            theta,
            left_vel,
            right_vel,
            battery,
            stall_bump,
            control,
            flags,
            compass,
            sonar,
            tail,
        })
    }

    /// The packet carrying this SIP. A tail is written up to FAULTFLAGS, then MobileSim's
    /// LATVEL 0, TEMPERATURE −127 (none) and SOC 0, as MobileSim does.
    pub fn to_packet(&self) -> Packet {
        let mut d = Vec::with_capacity(FIXED_LEN + 3 * self.sonar.len() + 20);
        d.extend_from_slice(&(self.x & 0x7FFF).to_le_bytes());
        d.extend_from_slice(&(self.y & 0x7FFF).to_le_bytes());
        d.extend_from_slice(&self.theta.to_le_bytes());
        d.extend_from_slice(&self.left_vel.to_le_bytes());
        d.extend_from_slice(&self.right_vel.to_le_bytes());
        d.push(self.battery);
        d.extend_from_slice(&self.stall_bump.to_le_bytes());
        d.extend_from_slice(&self.control.to_le_bytes());
        d.extend_from_slice(&self.flags.to_le_bytes());
        d.push(self.compass);
        // At most 32 readings fit the 200-byte limit; callers send ≤ 16.
        let n = self.sonar.len().min(32);
        d.push(n as u8);
        for s in &self.sonar[..n] {
            d.push(s.disc);
            d.extend_from_slice(&s.range.to_le_bytes());
        }
        if let Some(t) = &self.tail {
            d.extend_from_slice(&[
                t.grip_state,
                t.analog_port,
                t.analog,
                t.digital_in,
                t.digital_out,
            ]);
            d.extend_from_slice(&t.battery_x10.unwrap_or(0).to_le_bytes());
            d.push(t.charge_state.unwrap_or(0));
            d.extend_from_slice(&t.rot_vel.unwrap_or(0).to_le_bytes());
            d.extend_from_slice(&t.fault_flags.unwrap_or(0).to_le_bytes());
            d.extend_from_slice(&[0, 0, 0x81, 0]);
        }
        Packet::new(if self.moving { SIP_MOVING } else { SIP_STOPPED }, d)
    }

    /// Whether the SIP is physically possible for a robot with `params`: every sonar disc
    /// exists on it and no wheel runs faster than twice the absolute velocity limit. The client
    /// drops SIPs that fail (they can only be corruption the checksum missed; see TESTING.md).
    pub fn plausible_for(&self, params: &super::params::RobotParams) -> bool {
        let vmax = 2.0 * params.max_velocity_mm_s / params.vel_conv.max(1e-9);
        self.sonar
            .iter()
            .all(|s| usize::from(s.disc) < params.sonar.len())
            && f64::from(self.left_vel).abs() <= vmax
            && f64::from(self.right_vel).abs() <= vmax
    }

    /// Whether the left wheel is stalled.
    pub fn left_stalled(&self) -> bool {
        self.stall_bump & 0x0001 != 0
    }

    /// Whether the right wheel is stalled.
    pub fn right_stalled(&self) -> bool {
        self.stall_bump & 0x0100 != 0
    }

    /// Front bumper segments (bit i = segment i+1).
    pub fn front_bumpers(&self) -> u8 {
        ((self.stall_bump >> 9) & 0x7F) as u8
    }

    /// Rear bumper segments.
    pub fn rear_bumpers(&self) -> u8 {
        ((self.stall_bump >> 1) & 0x7F) as u8
    }

    /// Whether the motors are enabled (FLAGS bit 0).
    pub fn motors_enabled(&self) -> bool {
        self.flags & 1 != 0
    }
}
