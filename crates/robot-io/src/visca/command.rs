//! VISCA commands and inquiries of the EVI-D30 (VISCA.md §3, §5), raw units.

use super::frame::{from_nibbles, to_nibbles, Frame};

/// Maximum pan speed code of the EVI-D30 (80 °/s).
pub const MAX_PAN_SPEED: u8 = 0x18;
/// Maximum tilt speed code of the EVI-D30 (50 °/s).
pub const MAX_TILT_SPEED: u8 = 0x14;
/// Pan range, units (±100°).
pub const PAN_LIMIT: i16 = 880;
/// Tilt range, units (±25°).
pub const TILT_LIMIT: i16 = 300;
/// Zoom range, wide 0 to tele 0x3FF.
pub const ZOOM_MAX: u16 = 0x03FF;

/// Pan direction byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PanDirection {
    /// `01`.
    Left,
    /// `02`.
    Right,
    /// `03`.
    Stop,
}

/// Tilt direction byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TiltDirection {
    /// `01`.
    Up,
    /// `02`.
    Down,
    /// `03`.
    Stop,
}

/// Which corner a limit command sets or clears.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    /// `W = 1`: the up-right corner (maximum pan and tilt).
    UpRight,
    /// `W = 0`: the down-left corner (minimum pan and tilt).
    DownLeft,
}

/// Inquiries (`8x 09 …`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inquiry {
    /// `09 04 00`: power on / standby.
    Power,
    /// `09 04 47`: zoom position.
    ZoomPosition,
    /// `09 04 38`: focus auto / manual.
    FocusMode,
    /// `09 04 48`: focus position.
    FocusPosition,
    /// `09 06 10`: pan-tilt status bits.
    PanTiltMode,
    /// `09 06 11`: maximum speeds (raw bytes).
    PanTiltMaxSpeed,
    /// `09 06 12`: pan and tilt position.
    PanTiltPosition,
    /// `09 00 02`: vendor, model, ROM, sockets.
    Version,
    /// `09 06 23`: NTSC / PAL.
    VideoSystem,
}

impl Inquiry {
    fn bytes(self) -> [u8; 3] {
        match self {
            Self::Power => [0x09, 0x04, 0x00],
            Self::ZoomPosition => [0x09, 0x04, 0x47],
            Self::FocusMode => [0x09, 0x04, 0x38],
            Self::FocusPosition => [0x09, 0x04, 0x48],
            Self::PanTiltMode => [0x09, 0x06, 0x10],
            Self::PanTiltMaxSpeed => [0x09, 0x06, 0x11],
            Self::PanTiltPosition => [0x09, 0x06, 0x12],
            Self::Version => [0x09, 0x00, 0x02],
            Self::VideoSystem => [0x09, 0x06, 0x23],
        }
    }
}

/// Everything a controller sends to an EVI-D30.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Command {
    /// `88 30 01 FF` (always broadcast). The parser also accepts a start number 2–7 (`88 30 0n
    /// FF`, a controller numbering a second chain); the camera then takes that address.
    AddressSet,
    /// `8x 01 00 01 FF`, or broadcast `88 01 00 01 FF`.
    IfClear {
        /// Send as broadcast.
        broadcast: bool,
    },
    /// `8x 2y FF`: cancel the command in socket y (1 or 2).
    Cancel {
        /// Socket 1 or 2.
        socket: u8,
    },
    /// `8x 01 06 01 VV WW dp dt FF`.
    PanTiltDrive {
        /// Pan direction.
        pan: PanDirection,
        /// Tilt direction.
        tilt: TiltDirection,
        /// Pan speed code 1–0x18.
        pan_speed: u8,
        /// Tilt speed code 1–0x14.
        tilt_speed: u8,
    },
    /// `8x 01 06 02 VV WW Y×4 Z×4 FF`.
    AbsolutePosition {
        /// Pan speed code.
        pan_speed: u8,
        /// Tilt speed code.
        tilt_speed: u8,
        /// Pan, units (±880).
        pan: i16,
        /// Tilt, units (±300).
        tilt: i16,
    },
    /// `8x 01 06 03 VV WW Y×4 Z×4 FF`.
    RelativePosition {
        /// Pan speed code.
        pan_speed: u8,
        /// Tilt speed code.
        tilt_speed: u8,
        /// Pan offset, units.
        pan: i16,
        /// Tilt offset, units.
        tilt: i16,
    },
    /// `8x 01 06 04 FF`.
    Home,
    /// `8x 01 06 05 FF`.
    Reset,
    /// `8x 01 06 07 00 0W Y×4 Z×4 FF`.
    LimitSet {
        /// Corner.
        corner: Corner,
        /// Pan, units.
        pan: i16,
        /// Tilt, units.
        tilt: i16,
    },
    /// `8x 01 06 07 01 0W 07 0F 0F 0F 07 0F 0F 0F FF`.
    LimitClear {
        /// Corner.
        corner: Corner,
    },
    /// `8x 01 04 00 02/03 FF`.
    Power(bool),
    /// `8x 01 04 07 00 FF`.
    ZoomStop,
    /// `8x 01 04 07 02 FF` (standard) or `2p` with speed p = 2–7.
    ZoomTele(Option<u8>),
    /// `8x 01 04 07 03 FF` or `3p`.
    ZoomWide(Option<u8>),
    /// `8x 01 04 47 p q r s FF`, 0–0x3FF.
    ZoomDirect(u16),
    /// `8x 01 04 08 00 FF`.
    FocusStop,
    /// `8x 01 04 08 02 FF` (or `2p`).
    FocusFar,
    /// `8x 01 04 08 03 FF` (or `3p`).
    FocusNear,
    /// `8x 01 04 38 02/03 FF`: auto (`true`) or manual focus.
    FocusAuto(bool),
    /// `8x 01 04 48 p q r s FF`, 0x1000–0x9FFF.
    FocusDirect(u16),
    /// An inquiry.
    Inquiry(Inquiry),
}

fn dir_pan(d: PanDirection) -> u8 {
    match d {
        PanDirection::Left => 1,
        PanDirection::Right => 2,
        PanDirection::Stop => 3,
    }
}

fn dir_tilt(d: TiltDirection) -> u8 {
    match d {
        TiltDirection::Up => 1,
        TiltDirection::Down => 2,
        TiltDirection::Stop => 3,
    }
}

fn corner_byte(c: Corner) -> u8 {
    match c {
        Corner::UpRight => 1,
        Corner::DownLeft => 0,
    }
}

impl Command {
    /// The message bytes (between header and terminator).
    pub fn message(&self) -> Vec<u8> {
        let pos = |p: i16, t: i16| {
            let mut v = to_nibbles(p as u16).to_vec();
            v.extend_from_slice(&to_nibbles(t as u16));
            v
        };
        match self {
            Self::AddressSet => vec![0x30, 0x01],
            Self::IfClear { .. } => vec![0x01, 0x00, 0x01],
            Self::Cancel { socket } => vec![0x20 | (socket & 0x0F)],
            Self::PanTiltDrive {
                pan,
                tilt,
                pan_speed,
                tilt_speed,
            } => vec![
                0x01,
                0x06,
                0x01,
                *pan_speed,
                *tilt_speed,
                dir_pan(*pan),
                dir_tilt(*tilt),
            ],
            Self::AbsolutePosition {
                pan_speed,
                tilt_speed,
                pan,
                tilt,
            } => [
                vec![0x01, 0x06, 0x02, *pan_speed, *tilt_speed],
                pos(*pan, *tilt),
            ]
            .concat(),
            Self::RelativePosition {
                pan_speed,
                tilt_speed,
                pan,
                tilt,
            } => [
                vec![0x01, 0x06, 0x03, *pan_speed, *tilt_speed],
                pos(*pan, *tilt),
            ]
            .concat(),
            Self::Home => vec![0x01, 0x06, 0x04],
            Self::Reset => vec![0x01, 0x06, 0x05],
            Self::LimitSet { corner, pan, tilt } => [
                vec![0x01, 0x06, 0x07, 0x00, corner_byte(*corner)],
                pos(*pan, *tilt),
            ]
            .concat(),
            Self::LimitClear { corner } => [
                vec![0x01, 0x06, 0x07, 0x01, corner_byte(*corner)],
                pos(0x7FFF, 0x7FFF),
            ]
            .concat(),
            Self::Power(on) => vec![0x01, 0x04, 0x00, if *on { 0x02 } else { 0x03 }],
            Self::ZoomStop => vec![0x01, 0x04, 0x07, 0x00],
            Self::ZoomTele(p) => vec![0x01, 0x04, 0x07, p.map_or(0x02, |p| 0x20 | (p & 0x0F))],
            Self::ZoomWide(p) => vec![0x01, 0x04, 0x07, p.map_or(0x03, |p| 0x30 | (p & 0x0F))],
            Self::ZoomDirect(z) => [vec![0x01, 0x04, 0x47], to_nibbles(*z).to_vec()].concat(),
            Self::FocusStop => vec![0x01, 0x04, 0x08, 0x00],
            Self::FocusFar => vec![0x01, 0x04, 0x08, 0x02],
            Self::FocusNear => vec![0x01, 0x04, 0x08, 0x03],
            Self::FocusAuto(on) => vec![0x01, 0x04, 0x38, if *on { 0x02 } else { 0x03 }],
            Self::FocusDirect(f) => [vec![0x01, 0x04, 0x48], to_nibbles(*f).to_vec()].concat(),
            Self::Inquiry(q) => q.bytes().to_vec(),
        }
    }

    /// The frame to camera `camera` (Address Set and broadcast IF_Clear go to `88`).
    pub fn to_frame(&self, camera: u8) -> Frame {
        match self {
            Self::AddressSet | Self::IfClear { broadcast: true } => {
                Frame::broadcast(self.message())
            }
            _ => Frame::to_camera(camera, self.message()),
        }
    }

    /// Whether the camera answers this directly (no ACK): inquiries, IF_Clear, Address Set,
    /// Cancel.
    pub fn is_immediate(&self) -> bool {
        matches!(
            self,
            Self::Inquiry(_) | Self::IfClear { .. } | Self::AddressSet | Self::Cancel { .. }
        )
    }

    /// Parses a message (camera side). `None` = syntax error (unknown command, wrong length,
    /// bad nibble). Speed and range checks are the camera's job, not the parser's.
    pub fn parse(frame: &Frame) -> Option<Self> {
        let m = frame.message.as_slice();
        let pos = |b: &[u8]| -> Option<(i16, i16)> {
            Some((
                from_nibbles(&b[0..4])? as i16,
                from_nibbles(&b[4..8])? as i16,
            ))
        };
        let pan_dir = |b| match b {
            1 => Some(PanDirection::Left),
            2 => Some(PanDirection::Right),
            3 => Some(PanDirection::Stop),
            _ => None,
        };
        let tilt_dir = |b| match b {
            1 => Some(TiltDirection::Up),
            2 => Some(TiltDirection::Down),
            3 => Some(TiltDirection::Stop),
            _ => None,
        };
        let corner = |b| match b {
            1 => Some(Corner::UpRight),
            0 => Some(Corner::DownLeft),
            _ => None,
        };
        Some(match m {
            [0x30, n] if (1..=7).contains(n) => Self::AddressSet,
            [0x01, 0x00, 0x01] => Self::IfClear {
                broadcast: frame.is_broadcast(),
            },
            [c] if *c & 0xF0 == 0x20 => Self::Cancel { socket: c & 0x0F },
            [0x01, 0x06, 0x01, vv, ww, p, t] => Self::PanTiltDrive {
                pan: pan_dir(*p)?,
                tilt: tilt_dir(*t)?,
                pan_speed: *vv,
                tilt_speed: *ww,
            },
            [0x01, 0x06, 0x02, vv, ww, rest @ ..] if rest.len() == 8 => {
                let (pan, tilt) = pos(rest)?;
                Self::AbsolutePosition {
                    pan_speed: *vv,
                    tilt_speed: *ww,
                    pan,
                    tilt,
                }
            }
            [0x01, 0x06, 0x03, vv, ww, rest @ ..] if rest.len() == 8 => {
                let (pan, tilt) = pos(rest)?;
                Self::RelativePosition {
                    pan_speed: *vv,
                    tilt_speed: *ww,
                    pan,
                    tilt,
                }
            }
            [0x01, 0x06, 0x04] => Self::Home,
            [0x01, 0x06, 0x05] => Self::Reset,
            [0x01, 0x06, 0x07, 0x00, w, rest @ ..] if rest.len() == 8 => {
                let (pan, tilt) = pos(rest)?;
                Self::LimitSet {
                    corner: corner(*w)?,
                    pan,
                    tilt,
                }
            }
            [0x01, 0x06, 0x07, 0x01, w, rest @ ..] if rest.len() == 8 => {
                pos(rest)?;
                Self::LimitClear {
                    corner: corner(*w)?,
                }
            }
            [0x01, 0x04, 0x00, 0x02] => Self::Power(true),
            [0x01, 0x04, 0x00, 0x03] => Self::Power(false),
            [0x01, 0x04, 0x07, 0x00] => Self::ZoomStop,
            [0x01, 0x04, 0x07, 0x02] => Self::ZoomTele(None),
            [0x01, 0x04, 0x07, 0x03] => Self::ZoomWide(None),
            [0x01, 0x04, 0x07, b] if b & 0xF0 == 0x20 => Self::ZoomTele(Some(b & 0x0F)),
            [0x01, 0x04, 0x07, b] if b & 0xF0 == 0x30 => Self::ZoomWide(Some(b & 0x0F)),
            [0x01, 0x04, 0x47, rest @ ..] if rest.len() == 4 => {
                Self::ZoomDirect(from_nibbles(rest)?)
            }
            [0x01, 0x04, 0x08, 0x00] => Self::FocusStop,
            // Variable-speed focus is accepted and treated like standard (VISCA.md §5.2).
            [0x01, 0x04, 0x08, b] if *b == 0x02 || b & 0xF0 == 0x20 => Self::FocusFar,
            [0x01, 0x04, 0x08, b] if *b == 0x03 || b & 0xF0 == 0x30 => Self::FocusNear,
            [0x01, 0x04, 0x38, 0x02] => Self::FocusAuto(true),
            [0x01, 0x04, 0x38, 0x03] => Self::FocusAuto(false),
            [0x01, 0x04, 0x48, rest @ ..] if rest.len() == 4 => {
                Self::FocusDirect(from_nibbles(rest)?)
            }
            [0x09, 0x04, 0x00] => Self::Inquiry(Inquiry::Power),
            [0x09, 0x04, 0x47] => Self::Inquiry(Inquiry::ZoomPosition),
            [0x09, 0x04, 0x38] => Self::Inquiry(Inquiry::FocusMode),
            [0x09, 0x04, 0x48] => Self::Inquiry(Inquiry::FocusPosition),
            [0x09, 0x06, 0x10] => Self::Inquiry(Inquiry::PanTiltMode),
            [0x09, 0x06, 0x11] => Self::Inquiry(Inquiry::PanTiltMaxSpeed),
            [0x09, 0x06, 0x12] => Self::Inquiry(Inquiry::PanTiltPosition),
            [0x09, 0x00, 0x02] => Self::Inquiry(Inquiry::Version),
            [0x09, 0x06, 0x23] => Self::Inquiry(Inquiry::VideoSystem),
            _ => return None,
        })
    }
}
