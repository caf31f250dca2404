//! Degrees ↔ EVI-D30 raw units and speed codes (VISCA.md §6).

use super::command::{MAX_PAN_SPEED, MAX_TILT_SPEED, PAN_LIMIT, TILT_LIMIT};

/// Pan units per degree (880 units = 100°).
pub const PAN_UNITS_PER_DEG: f64 = 8.8;
/// Tilt units per degree (300 units = 25°).
pub const TILT_UNITS_PER_DEG: f64 = 12.0;
/// Pan °/s per speed code (code 0x18 = 80 °/s).
pub const PAN_DEG_S_PER_CODE: f64 = 10.0 / 3.0;
/// Tilt °/s per speed code (code 0x14 = 50 °/s).
pub const TILT_DEG_S_PER_CODE: f64 = 2.5;
/// The fastest pan, deg/s (speed code 0x18).
pub const MAX_PAN_DEG_S: f64 = 80.0;
/// The fastest tilt, deg/s (speed code 0x14).
pub const MAX_TILT_DEG_S: f64 = 50.0;

/// A pan–tilt position in degrees: positive pan = right, positive tilt = up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PanTilt {
    /// Pan, degrees (−100 … 100).
    pub pan_deg: f64,
    /// Tilt, degrees (−25 … 25).
    pub tilt_deg: f64,
}

impl PanTilt {
    /// From raw units.
    pub fn from_units(pan: i16, tilt: i16) -> Self {
        Self {
            pan_deg: f64::from(pan) / PAN_UNITS_PER_DEG,
            tilt_deg: f64::from(tilt) / TILT_UNITS_PER_DEG,
        }
    }
}

/// Pan degrees → units, rounded; `None` outside ±100°.
pub fn pan_units(deg: f64) -> Option<i16> {
    let u = (deg * PAN_UNITS_PER_DEG).round();
    (u.is_finite() && u.abs() <= f64::from(PAN_LIMIT)).then_some(u as i16)
}

/// Tilt degrees → units, rounded; `None` outside ±25°.
pub fn tilt_units(deg: f64) -> Option<i16> {
    let u = (deg * TILT_UNITS_PER_DEG).round();
    (u.is_finite() && u.abs() <= f64::from(TILT_LIMIT)).then_some(u as i16)
}

/// The pan speed code nearest `deg_per_s`, clamped to 1–0x18.
pub fn pan_speed_code(deg_per_s: f64) -> u8 {
    (deg_per_s / PAN_DEG_S_PER_CODE)
        .round()
        .clamp(1.0, f64::from(MAX_PAN_SPEED)) as u8
}

/// The tilt speed code nearest `deg_per_s`, clamped to 1–0x14.
pub fn tilt_speed_code(deg_per_s: f64) -> u8 {
    (deg_per_s / TILT_DEG_S_PER_CODE)
        .round()
        .clamp(1.0, f64::from(MAX_TILT_SPEED)) as u8
}

/// Pan rate of speed code `code`, units/s.
pub fn pan_rate_units(code: u8) -> f64 {
    f64::from(code) * PAN_DEG_S_PER_CODE * PAN_UNITS_PER_DEG
}

/// Tilt rate of speed code `code`, units/s.
pub fn tilt_rate_units(code: u8) -> f64 {
    f64::from(code) * TILT_DEG_S_PER_CODE * TILT_UNITS_PER_DEG
}
