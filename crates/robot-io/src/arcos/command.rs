//! Client commands: the argument encoding (ARCOS.md §3) and the command table (§5).

use super::packet::Packet;
use crate::error::{Error, Result};

/// Argument-type byte of a positive (or zero) integer.
pub const ARG_POSITIVE: u8 = 0x3B;
/// Argument-type byte of a negative integer (magnitude follows).
pub const ARG_NEGATIVE: u8 = 0x1B;
/// Argument-type byte of a string (length byte follows).
pub const ARG_STRING: u8 = 0x2B;

/// Command numbers (ARCOS.md §5; `ArCommands.h` and p2os agree on all of them).
#[allow(missing_docs)] // each constant is the command of the same name in ARCOS.md §5
pub mod number {
    pub const SYNC0: u8 = 0;
    pub const PULSE: u8 = 0;
    pub const SYNC1: u8 = 1;
    pub const OPEN: u8 = 1;
    pub const SYNC2: u8 = 2;
    pub const CLOSE: u8 = 2;
    pub const POLLING: u8 = 3;
    pub const ENABLE: u8 = 4;
    pub const SETA: u8 = 5;
    pub const SETV: u8 = 6;
    pub const SETO: u8 = 7;
    pub const MOVE: u8 = 8;
    pub const ROTATE: u8 = 9;
    pub const SETRV: u8 = 10;
    pub const VEL: u8 = 11;
    pub const HEAD: u8 = 12;
    pub const DHEAD: u8 = 13;
    pub const SAY: u8 = 15;
    pub const JOYINFO: u8 = 17;
    pub const CONFIG: u8 = 18;
    pub const ENCODER: u8 = 19;
    pub const SETRVDIR: u8 = 20;
    pub const RVEL: u8 = 21;
    pub const DCHEAD: u8 = 22;
    pub const SETRA: u8 = 23;
    pub const IMUREQUEST: u8 = 26;
    pub const SONAR: u8 = 28;
    pub const STOP: u8 = 29;
    pub const DIGOUT: u8 = 30;
    pub const VEL2: u8 = 32;
    pub const GRIPPER: u8 = 33;
    pub const ADSEL: u8 = 35;
    pub const GRIPPERVAL: u8 = 36;
    pub const GRIPREQUEST: u8 = 37;
    pub const IOREQUEST: u8 = 40;
    pub const PTUPOS: u8 = 41;
    pub const TTY2: u8 = 42;
    pub const GETAUX: u8 = 43;
    pub const BUMPSTALL: u8 = 44;
    pub const TCM2: u8 = 45;
    pub const JOYDRIVE: u8 = 47;
    pub const MOVINGBLINK: u8 = 49;
    pub const HOSTBAUD: u8 = 50;
    pub const AUX1BAUD: u8 = 51;
    pub const AUX2BAUD: u8 = 52;
    pub const ESTOP: u8 = 55;
    pub const ESTALL: u8 = 56;
    pub const GYRO: u8 = 58;
    pub const BATTERYINFO: u8 = 62;
    pub const CALCOMP: u8 = 65;
    pub const TTY3: u8 = 66;
    pub const GETAUX2: u8 = 67;
    pub const BATTEST: u8 = 250;
}

/// The name of command `n` after the handshake (`"VEL"`, `"OPEN"`), if it is in the table.
pub fn command_name(n: u8) -> Option<&'static str> {
    use number::*;
    Some(match n {
        PULSE => "PULSE",
        OPEN => "OPEN",
        CLOSE => "CLOSE",
        POLLING => "POLLING",
        ENABLE => "ENABLE",
        SETA => "SETA",
        SETV => "SETV",
        SETO => "SETO",
        MOVE => "MOVE",
        ROTATE => "ROTATE",
        SETRV => "SETRV",
        VEL => "VEL",
        HEAD => "HEAD",
        DHEAD => "DHEAD",
        SAY => "SAY",
        JOYINFO => "JOYINFO",
        CONFIG => "CONFIG",
        ENCODER => "ENCODER",
        SETRVDIR => "SETRVDIR",
        RVEL => "RVEL",
        DCHEAD => "DCHEAD",
        SETRA => "SETRA",
        IMUREQUEST => "IMUREQUEST",
        SONAR => "SONAR",
        STOP => "STOP",
        DIGOUT => "DIGOUT",
        VEL2 => "VEL2",
        GRIPPER => "GRIPPER",
        ADSEL => "ADSEL",
        GRIPPERVAL => "GRIPPERVAL",
        GRIPREQUEST => "GRIPREQUEST",
        IOREQUEST => "IOREQUEST",
        PTUPOS => "PTUPOS",
        TTY2 => "TTY2",
        GETAUX => "GETAUX",
        BUMPSTALL => "BUMPSTALL",
        TCM2 => "TCM2",
        JOYDRIVE => "JOYDRIVE",
        MOVINGBLINK => "MOVINGBLINK",
        HOSTBAUD => "HOSTBAUD",
        AUX1BAUD => "AUX1BAUD",
        AUX2BAUD => "AUX2BAUD",
        ESTOP => "ESTOP",
        ESTALL => "ESTALL",
        GYRO => "GYRO",
        BATTERYINFO => "BATTERYINFO",
        CALCOMP => "CALCOMP",
        TTY3 => "TTY3",
        GETAUX2 => "GETAUX2",
        BATTEST => "BATTEST",
        _ => return None,
    })
}

/// A command's argument (ARCOS.md §3).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Arg {
    /// No argument (COUNT = 3).
    None,
    /// A sign-magnitude integer: `3B lo hi` or `1B lo hi` (magnitude ≤ 65535).
    Int(i32),
    /// A string: `2B len bytes…`.
    Str(Vec<u8>),
}

impl Arg {
    /// The integer argument built from a packed `(high, low)` byte pair, as ARIA's `com2Bytes`
    /// sends it: the 16-bit pattern is read as a signed short, so a high byte ≥ 0x80 goes out as
    /// a negative magnitude.
    pub fn packed(high: u8, low: u8) -> Self {
        Self::Int(i32::from(i16::from_be_bytes([high, low])))
    }

    /// The packed `(high, low)` pair of an integer argument, undoing [`Arg::packed`]: the value's
    /// 16-bit two's-complement pattern split into bytes.
    pub fn unpack(value: i32) -> (u8, u8) {
        let [high, low] = (value as u16).to_be_bytes();
        (high, low)
    }

    /// The integer value, if this is an integer argument.
    pub fn int(&self) -> Option<i32> {
        match self {
            Self::Int(v) => Some(*v),
            _ => None,
        }
    }

    fn encode_into(&self, out: &mut Vec<u8>) -> Result<()> {
        match self {
            Self::None => {}
            Self::Int(v) => {
                let magnitude = u16::try_from(v.unsigned_abs()).map_err(|_| {
                    Error::invalid(
                        "argument",
                        format!("an ARCOS integer is within ±65535, got {v}"),
                    )
                })?;
                out.push(if *v < 0 { ARG_NEGATIVE } else { ARG_POSITIVE });
                out.extend_from_slice(&magnitude.to_le_bytes());
            }
            Self::Str(s) => {
                let len = u8::try_from(s.len())
                    .ok()
                    .filter(|&n| n <= 199)
                    .ok_or_else(|| {
                        Error::invalid(
                            "argument",
                            format!("an ARCOS string is at most 199 bytes, got {}", s.len()),
                        )
                    })?;
                out.push(ARG_STRING);
                out.push(len);
                out.extend_from_slice(s);
            }
        }
        Ok(())
    }

    /// Parses a command's data bytes into an argument.
    ///
    /// Lenient where ARIA's senders differ (ARCOS.md §3): a string may carry an uncounted
    /// trailing NUL, and bytes after a complete integer are ignored.
    pub fn decode(data: &[u8]) -> Result<Self> {
        match data {
            [] => Ok(Self::None),
            [ARG_POSITIVE, lo, hi, ..] => Ok(Self::Int(i32::from(u16::from_le_bytes([*lo, *hi])))),
            [ARG_NEGATIVE, lo, hi, ..] => Ok(Self::Int(-i32::from(u16::from_le_bytes([*lo, *hi])))),
            [ARG_STRING, len, rest @ ..] => {
                let len = usize::from(*len);
                rest.get(..len)
                    .map(|s| Self::Str(s.to_vec()))
                    .ok_or_else(|| {
                        Error::Protocol(format!(
                            "string argument says {len} bytes but {} follow",
                            rest.len()
                        ))
                    })
            }
            [t, ..] => Err(Error::Protocol(format!(
                "argument type 0x{t:02X} is not 3B, 1B or 2B, or the integer is truncated"
            ))),
        }
    }
}

/// One command on the wire: its number and its argument.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CommandPacket {
    /// The command number (see [`number`]).
    pub number: u8,
    /// Its argument.
    pub arg: Arg,
}

impl CommandPacket {
    /// Command `number` with `arg`.
    pub fn new(number: u8, arg: Arg) -> Self {
        Self { number, arg }
    }

    /// The ARCOS packet carrying this command.
    pub fn to_packet(&self) -> Result<Packet> {
        let mut data = Vec::new();
        self.arg.encode_into(&mut data)?;
        Ok(Packet::new(self.number, data))
    }

    /// The bytes on the wire.
    pub fn encode(&self) -> Result<Vec<u8>> {
        self.to_packet()?.encode()
    }

    /// Reads a command out of a received packet.
    pub fn from_packet(packet: &Packet) -> Result<Self> {
        Ok(Self {
            number: packet.kind,
            arg: Arg::decode(&packet.data)?,
        })
    }
}

/// Which bumpers stall the robot (the BUMPSTALL argument).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BumpStall {
    /// Bumpers never stall the motors.
    Off = 0,
    /// The front bumper stalls.
    Front = 1,
    /// The rear bumper stalls.
    Rear = 2,
    /// Both bumpers stall.
    Both = 3,
}

/// The commands this crate's client sends, typed.
///
/// Units are the protocol's: mm, mm/s, mm/s², degrees, deg/s, deg/s².
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Command {
    /// SYNC0 during the handshake.
    Sync0,
    /// SYNC1 during the handshake.
    Sync1,
    /// SYNC2 during the handshake.
    Sync2,
    /// Keep-alive; resets the robot's watchdog.
    Pulse,
    /// Start the servers and the SIP stream (sent with argument 1, as ARIA does).
    Open,
    /// End the session (sent with argument 1, as ARIA does).
    Close,
    /// Motors on (`true`) or off.
    Enable(bool),
    /// Translational acceleration (positive) or deceleration (negative), mm/s².
    SetAccel(i32),
    /// Maximum translational velocity, mm/s.
    SetMaxVelocity(i32),
    /// Reset odometry to 0, 0, 0.
    ResetOdometry,
    /// Translate by ± mm.
    Move(i32),
    /// Rotate at ± deg/s (same as RVEL).
    Rotate(i32),
    /// Maximum rotational velocity, deg/s.
    SetMaxRotVelocity(i32),
    /// Translational velocity ± mm/s.
    Vel(i32),
    /// Turn to an absolute heading, degrees.
    Head(i32),
    /// Turn by ± degrees relative to the current heading.
    DHead(i32),
    /// Request one CONFIG packet.
    Config,
    /// Rotational velocity ± deg/s, counter-clockwise positive.
    RVel(i32),
    /// Rotational acceleration (positive) or deceleration (negative), deg/s².
    SetRotAccel(i32),
    /// Sonar on or off.
    Sonar(bool),
    /// Stop translation and rotation (using the deceleration limits).
    Stop,
    /// Independent wheel velocities in VEL2 units (signed bytes × Vel2Divisor mm/s).
    Vel2 {
        /// Left wheel, VEL2 units.
        left: i8,
        /// Right wheel, VEL2 units.
        right: i8,
    },
    /// Which bumpers stall the robot.
    BumpStall(BumpStall),
    /// Host port baud index: 0=9600 1=19200 2=38400 3=57600 4=115200.
    HostBaud(u8),
    /// Emergency stop at maximum deceleration.
    EStop,
    /// Anything else, by number.
    Raw(CommandPacket),
}

impl Command {
    /// The command as number + argument.
    pub fn to_wire(&self) -> CommandPacket {
        use number as n;
        let (num, arg) = match self {
            Self::Sync0 => (n::SYNC0, Arg::None),
            Self::Sync1 => (n::SYNC1, Arg::None),
            Self::Sync2 => (n::SYNC2, Arg::None),
            Self::Pulse => (n::PULSE, Arg::None),
            Self::Open => (n::OPEN, Arg::Int(1)),
            Self::Close => (n::CLOSE, Arg::Int(1)),
            Self::Enable(on) => (n::ENABLE, Arg::Int(i32::from(*on))),
            Self::SetAccel(v) => (n::SETA, Arg::Int(*v)),
            Self::SetMaxVelocity(v) => (n::SETV, Arg::Int(*v)),
            Self::ResetOdometry => (n::SETO, Arg::None),
            Self::Move(v) => (n::MOVE, Arg::Int(*v)),
            Self::Rotate(v) => (n::ROTATE, Arg::Int(*v)),
            Self::SetMaxRotVelocity(v) => (n::SETRV, Arg::Int(*v)),
            Self::Vel(v) => (n::VEL, Arg::Int(*v)),
            Self::Head(v) => (n::HEAD, Arg::Int(*v)),
            Self::DHead(v) => (n::DHEAD, Arg::Int(*v)),
            Self::Config => (n::CONFIG, Arg::Int(1)),
            Self::RVel(v) => (n::RVEL, Arg::Int(*v)),
            Self::SetRotAccel(v) => (n::SETRA, Arg::Int(*v)),
            Self::Sonar(on) => (n::SONAR, Arg::Int(i32::from(*on))),
            Self::Stop => (n::STOP, Arg::None),
            Self::Vel2 { left, right } => (n::VEL2, Arg::packed(*left as u8, *right as u8)),
            Self::BumpStall(b) => (n::BUMPSTALL, Arg::Int(*b as i32)),
            Self::HostBaud(i) => (n::HOSTBAUD, Arg::Int(i32::from(*i))),
            Self::EStop => (n::ESTOP, Arg::None),
            Self::Raw(c) => return c.clone(),
        };
        CommandPacket::new(num, arg)
    }

    /// The bytes on the wire.
    pub fn encode(&self) -> Result<Vec<u8>> {
        self.to_wire().encode()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_round_trip() {
        for (hi, lo) in [
            (0x0A, 0xFB),
            (0xFB, 0x0A),
            (0xFF, 0x01),
            (0x80, 0x00),
            (0, 0),
        ] {
            let Arg::Int(v) = Arg::packed(hi, lo) else {
                panic!()
            };
            assert_eq!(Arg::unpack(v), (hi, lo));
        }
    }

    #[test]
    fn oversized_arguments_are_errors() {
        assert!(CommandPacket::new(11, Arg::Int(70000)).encode().is_err());
        assert!(CommandPacket::new(15, Arg::Str(vec![0; 200]))
            .encode()
            .is_err());
    }
}
