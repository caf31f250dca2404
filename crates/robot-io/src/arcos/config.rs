//! The CONFIG packet (type 0x20), field order from ARCOS.md §8.
//!
//! Strings are NUL-terminated, integers little-endian. As ARIA does, a field past the end of a
//! short packet reads as zero / empty, so a CONFIG truncated anywhere still parses; we write
//! fields 1–57 like MobileSim.

use super::packet::Packet;
use crate::error::{Error, Result};

/// CONFIG packet type byte.
pub const CONFIG_TYPE: u8 = 0x20;

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> &[u8] {
        let start = self.pos.min(self.bytes.len());
        let end = (self.pos + n).min(self.bytes.len());
        self.pos += n;
        &self.bytes[start..end]
    }
    fn u8(&mut self) -> u8 {
        self.take(1).first().copied().unwrap_or(0)
    }
    fn i8(&mut self) -> i8 {
        self.u8() as i8
    }
    fn u16(&mut self) -> u16 {
        let b = self.take(2);
        u16::from_le_bytes([
            b.first().copied().unwrap_or(0),
            b.get(1).copied().unwrap_or(0),
        ])
    }
    fn i16(&mut self) -> i16 {
        self.u16() as i16
    }
    fn u32(&mut self) -> u32 {
        u32::from(self.u16()) | (u32::from(self.u16()) << 16)
    }
    fn str(&mut self) -> String {
        let rest = self.bytes.get(self.pos..).unwrap_or(&[]);
        let end = rest.iter().position(|&b| b == 0).unwrap_or(rest.len());
        let s = String::from_utf8_lossy(&rest[..end]).into_owned();
        self.pos += end + 1;
        s
    }
}

macro_rules! rd {
    ($r:ident, str) => {
        $r.str()
    };
    ($r:ident, u8) => {
        $r.u8()
    };
    ($r:ident, i8) => {
        $r.i8()
    };
    ($r:ident, u16) => {
        $r.u16()
    };
    ($r:ident, i16) => {
        $r.i16()
    };
    ($r:ident, u32) => {
        $r.u32()
    };
}
macro_rules! wr {
    ($o:ident, $v:expr, str) => {{
        $o.extend_from_slice($v.as_bytes());
        $o.push(0);
    }};
    ($o:ident, $v:expr, u8) => {
        $o.push($v)
    };
    ($o:ident, $v:expr, i8) => {
        $o.push($v as u8)
    };
    ($o:ident, $v:expr, u16) => {
        $o.extend_from_slice(&$v.to_le_bytes())
    };
    ($o:ident, $v:expr, i16) => {
        $o.extend_from_slice(&$v.to_le_bytes())
    };
    ($o:ident, $v:expr, u32) => {
        $o.extend_from_slice(&$v.to_le_bytes())
    };
}
macro_rules! ty {
    (str) => {
        String
    };
    ($t:ident) => {
        $t
    };
}

macro_rules! config_packet {
    ( written: $( $(#[doc = $doc:literal])+ $name:ident : $t:ident, )*
      read_only: $( $(#[doc = $rdoc:literal])+ $rname:ident : $rt:ident, )* ) => {
        /// A CONFIG (0x20) packet, every field of ARCOS.md §8 in order.
        #[derive(Debug, Clone, PartialEq, Eq, Default)]
        pub struct ConfigPacket {
            $( $(#[doc = $doc])+ pub $name: ty!($t), )*
            $( $(#[doc = $rdoc])+ pub $rname: ty!($rt), )*
        }

        impl ConfigPacket {
            /// Parses a CONFIG packet; missing trailing fields read as zero.
            pub fn parse(packet: &Packet) -> Result<Self> {
                if packet.kind != CONFIG_TYPE {
                    return Err(Error::Protocol(format!(
                        "packet type 0x{:02X} is not CONFIG (0x20)", packet.kind
                    )));
                }
                let mut r = Reader { bytes: &packet.data, pos: 0 };
                Ok(Self {
                    $( $name: rd!(r, $t), )*
                    $( $rname: rd!(r, $rt), )*
                })
            }

            /// The packet, fields 1–57 (as MobileSim writes it; the rest ARIA reads as zero).
            pub fn to_packet(&self) -> Packet {
                let mut o = Vec::with_capacity(160);
                $( wr!(o, self.$name, $t); )*
                Packet::new(CONFIG_TYPE, o)
            }
        }
    };
}

config_packet! {
written:
    /// 1: robot type ("Pioneer").
    robot_type: str,
    /// 2: subtype ("p3at").
    subtype: str,
    /// 3: serial number.
    serial_number: str,
    /// 4: legacy AT flag.
    four_motors: u8,
    /// 5: absolute max rotational velocity, deg/s.
    rot_vel_top: u16,
    /// 6: absolute max translational velocity, mm/s.
    trans_vel_top: u16,
    /// 7: absolute max rotational acceleration.
    rot_acc_top: u16,
    /// 8: absolute max translational acceleration.
    trans_acc_top: u16,
    /// 9: PWM maximum.
    pwm_max: u16,
    /// 10: robot name.
    name: str,
    /// 11: ms per SIP.
    sip_cycle_ms: u8,
    /// 12: host baud index.
    host_baud: u8,
    /// 13: AUX1 baud index.
    aux1_baud: u8,
    /// 14: has gripper.
    gripper: u16,
    /// 15: front sonar present.
    front_sonar: u16,
    /// 16: rear sonar present (one byte).
    rear_sonar: u8,
    /// 17: low-battery alarm, decivolts.
    low_battery: u16,
    /// 18: REVCOUNT.
    rev_count: u16,
    /// 19: watchdog, ms.
    watchdog_ms: u16,
    /// 20: P2MPACS.
    p2mpacs: u8,
    /// 21: STALLVAL.
    stall_val: u16,
    /// 22: STALLCOUNT.
    stall_count: u16,
    /// 23: JOYVEL.
    joy_vel: u16,
    /// 24: JOYRVEL.
    joy_rvel: u16,
    /// 25: current max rotational velocity, deg/s.
    rot_vel_max: u16,
    /// 26: current max translational velocity, mm/s.
    trans_vel_max: u16,
    /// 27: rotational acceleration, deg/s².
    rot_acc: u16,
    /// 28: rotational deceleration, deg/s².
    rot_decel: u16,
    /// 29: ROTKP.
    rot_kp: u16,
    /// 30: ROTKV.
    rot_kv: u16,
    /// 31: ROTKI.
    rot_ki: u16,
    /// 32: translational acceleration, mm/s².
    trans_acc: u16,
    /// 33: translational deceleration, mm/s².
    trans_decel: u16,
    /// 34: TRANSKP.
    trans_kp: u16,
    /// 35: TRANSKV.
    trans_kv: u16,
    /// 36: TRANSKI.
    trans_ki: u16,
    /// 37: front bumper segments.
    front_bumps: u8,
    /// 38: rear bumper segments.
    rear_bumps: u8,
    /// 39: charger type.
    charger: u8,
    /// 40: sonar cycle.
    sonar_cycle: u8,
    /// 41: 2 = the client may switch baud rate.
    autobaud: u8,
    /// 42: gyro type.
    has_gyro: u8,
    /// 43: drift factor.
    drift_factor: i16,
    /// 44: AUX2 baud index.
    aux2_baud: u8,
    /// 45: AUX3 baud index.
    aux3_baud: u8,
    /// 46: encoder ticks per mm.
    ticks_mm: u16,
    /// 47: shutdown voltage.
    shutdown_volts: u16,
    /// 48: firmware version.
    version: str,
    /// 49: GYROCW.
    gyro_cw: u16,
    /// 50: GYROCCW.
    gyro_ccw: u16,
    /// 51: kinematics delay, ms.
    kinematics_delay_ms: u8,
    /// 52: LATVELTOP.
    lat_vel_top: u16,
    /// 53: LATACCTOP.
    lat_acc_top: u16,
    /// 54: LATVELMAX.
    lat_vel_max: u16,
    /// 55: LATACCEL.
    lat_accel: u16,
    /// 56: LATDECEL.
    lat_decel: u16,
    /// 57: POWERBOT_CHARGE_THRESHOLD.
    powerbot_charge_threshold: u16,
read_only:
    /// 58: PDB port (ARIA only; read, not written).
    pdb_port: u8,
    /// 59: GYRORATELIMIT.
    gyro_rate_limit: u16,
    /// 60: HIGHTEMPSHUTDOWN, °C.
    high_temp_shutdown: i8,
    /// 61: POWERBITS.
    power_bits: u16,
    /// 62: BATTERYTYPE.
    battery_type: u8,
    /// 63: SOC_LOW.
    soc_low: u16,
    /// 64: SOC_SHUTDOWN.
    soc_shutdown: u16,
    /// 65: bootloader version.
    bootloader_version: str,
    /// 66: CONFIGFLAGS.
    config_flags: u32,
    /// 67: gyro firmware version.
    gyro_fw_version: i16,
}

impl ConfigPacket {
    /// The values MobileSim 0.9.8 sends (ARCOS.md §8), with our `name` and `subtype`.
    pub fn mobilesim_like(name: &str, subtype: &str) -> Self {
        Self {
            robot_type: "Pioneer".into(),
            subtype: subtype.into(),
            serial_number: "SIM".into(),
            rot_vel_top: 9999,
            trans_vel_top: 9999,
            rot_acc_top: 9999,
            trans_acc_top: 9999,
            pwm_max: 400,
            name: name.into(),
            sip_cycle_ms: 100,
            front_sonar: 1,
            rear_sonar: 1,
            watchdog_ms: 2000,
            rot_vel_max: 150,
            trans_vel_max: 3000,
            rot_acc: 100,
            rot_decel: 100,
            trans_acc: 300,
            trans_decel: 300,
            autobaud: 2,
            version: "S.0".into(),
            lat_vel_top: 9999,
            lat_acc_top: 9999,
            ..Self::default()
        }
    }
}
