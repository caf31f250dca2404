//! Robot state in physical units, built from SIPs: pose with the 15-bit wrap unwrapped, wheel
//! and rotational velocity, battery, stall/bumpers, flags, sonar with its geometry.

use super::params::{RobotParams, SonarDisc};
use super::sip::Sip;

/// A pose: x forward, y left, theta counter-clockwise. [`RobotState::pose`] is in the session
/// frame (the first SIP of a connection is (0, 0, 0), as ARIA reports it);
/// [`RobotState::raw_pose`] is the robot's own odometry as its counters say.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// mm.
    pub x_mm: f64,
    /// mm.
    pub y_mm: f64,
    /// Degrees in (−180, 180].
    pub theta_deg: f64,
}

/// Unwraps the SIP's 15-bit X/Y counters into a continuous position (ARIA's rule, ARCOS.md
/// §6.1): a per-SIP difference beyond ±0x1000 counts is taken as a wrap. The first SIP is the
/// reference, so the session pose starts at (0, 0, 0); the raw pose continues from the first
/// SIP's counters (read unsigned, as ARIA does).
#[derive(Debug, Clone, Default)]
pub struct Odometry {
    last: Option<(u16, u16)>,
    x_counts: i64,
    y_counts: i64,
    /// The first SIP's X, Y (0…0x7FFF) and THPOS.
    first: Option<(u16, u16, i16)>,
}

fn unwrap_delta(now: u16, before: u16) -> i64 {
    let mut d = i64::from(now & 0x7FFF) - i64::from(before & 0x7FFF);
    if d > 0x1000 {
        d -= 0x8000;
    } else if d < -0x1000 {
        d += 0x8000;
    }
    d
}

impl Odometry {
    /// A fresh odometry whose first SIP becomes (0, 0).
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds one SIP's raw counters; returns the accumulated counts since the first SIP.
    pub fn update(&mut self, x: u16, y: u16) -> (i64, i64) {
        if let Some((lx, ly)) = self.last {
            self.x_counts += unwrap_delta(x, lx);
            self.y_counts += unwrap_delta(y, ly);
        }
        self.last = Some((x, y));
        (self.x_counts, self.y_counts)
    }

    /// Feeds one SIP's X, Y and THPOS; returns (session pose, raw pose) in counts and THPOS
    /// units: the session pose is the displacement since the first SIP expressed in the
    /// robot's frame at that SIP (x forward then), with the heading relative to its heading.
    fn poses(&mut self, x: u16, y: u16, theta: i16, angle_conv_rad: f64) -> PosePair {
        let first = *self.first.get_or_insert((x & 0x7FFF, y & 0x7FFF, theta));
        let (dx, dy) = self.update(x, y);
        let th0 = f64::from(first.2) * angle_conv_rad;
        let (c, s) = (th0.cos(), th0.sin());
        let (dx, dy) = (dx as f64, dy as f64);
        PosePair {
            session: (
                c * dx + s * dy,
                -s * dx + c * dy,
                i32::from(theta) - i32::from(first.2),
            ),
            raw: (
                i64::from(first.0) as f64 + dx,
                i64::from(first.1) as f64 + dy,
                i32::from(theta),
            ),
        }
    }

    /// The heading of the session frame in the robot's odometry frame, THPOS units (0 before
    /// the first SIP).
    pub fn session_heading_units(&self) -> i16 {
        self.first.map_or(0, |f| f.2)
    }

    /// Forgets the reference (after SETO or a reconnect).
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

struct PosePair {
    session: (f64, f64, i32),
    raw: (f64, f64, i32),
}

/// Stall and bumper state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stall {
    /// Left wheel stalled.
    pub left_wheel: bool,
    /// Right wheel stalled.
    pub right_wheel: bool,
    /// Front bumper segments pressed (bit i = segment i+1).
    pub front_bumpers: u8,
    /// Rear bumper segments pressed.
    pub rear_bumpers: u8,
}

/// One sonar reading with where its disc sits on the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SonarReading {
    /// Disc index 0–15.
    pub disc: u8,
    /// Range, mm (5000 ≈ no echo on MobileSim).
    pub range_mm: f64,
    /// The disc's mounting.
    pub geometry: SonarDisc,
    /// How many SIPs ago this disc was last reported (0 = in the latest SIP).
    pub age_sips: u64,
}

/// Everything the latest SIPs say about the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotState {
    /// Pose in the session frame, mm and degrees: (0, 0, 0) at the first SIP of the
    /// connection (or after [`crate::P3at::reset_odometry`]), x forward at that moment.
    pub pose: Pose,
    /// The robot's own odometry, mm and degrees: its X/Y counters (unwrapped) times the
    /// subtype's DistConvFactor and its THPOS heading, what ARIA calls the raw encoder pose.
    pub raw_pose: Pose,
    /// Left wheel velocity, mm/s.
    pub left_velocity_mm_s: f64,
    /// Right wheel velocity, mm/s.
    pub right_velocity_mm_s: f64,
    /// Translational velocity (mean of the wheels), mm/s.
    pub velocity_mm_s: f64,
    /// Rotational velocity, deg/s (ROTVEL if sent, else from the wheels).
    pub rotational_velocity_deg_s: f64,
    /// Battery voltage, V (the higher-resolution BATTERYX10 when present).
    pub battery_volts: f64,
    /// Stall and bumpers.
    pub stall: Stall,
    /// Raw FLAGS word.
    pub flags: u16,
    /// FLAGS bit 0.
    pub motors_enabled: bool,
    /// FLAGS bits 1–4 (any sonar array enabled).
    pub sonar_enabled: bool,
    /// FLAGS bit 5.
    pub estop: bool,
    /// Whether the last SIP was of the "moving" type 0x33.
    pub moving: bool,
    /// Latest reading of each disc reported so far, by disc.
    pub sonar: Vec<SonarReading>,
    /// SIPs received in this session.
    pub sip_count: u64,
}

impl Default for RobotState {
    fn default() -> Self {
        Self {
            pose: Pose::default(),
            raw_pose: Pose::default(),
            left_velocity_mm_s: 0.0,
            right_velocity_mm_s: 0.0,
            velocity_mm_s: 0.0,
            rotational_velocity_deg_s: 0.0,
            battery_volts: 0.0,
            stall: Stall::default(),
            flags: 0,
            motors_enabled: false,
            sonar_enabled: false,
            estop: false,
            moving: false,
            sonar: Vec::new(),
            sip_count: 0,
        }
    }
}

/// Normalises degrees into (−180, 180].
pub fn normalize_deg(mut deg: f64) -> f64 {
    deg %= 360.0;
    if deg > 180.0 {
        deg -= 360.0;
    } else if deg <= -180.0 {
        deg += 360.0;
    }
    deg
}

impl RobotState {
    /// Folds one SIP into the state.
    pub fn apply(&mut self, sip: &Sip, params: &RobotParams, odometry: &mut Odometry) {
        let poses = odometry.poses(sip.x, sip.y, sip.theta, params.angle_conv_rad);
        let to_pose = |(x, y, th): (f64, f64, i32)| Pose {
            x_mm: x * params.dist_conv_mm,
            y_mm: y * params.dist_conv_mm,
            theta_deg: normalize_deg((f64::from(th) * params.angle_conv_rad).to_degrees()),
        };
        self.pose = to_pose(poses.session);
        self.raw_pose = to_pose(poses.raw);
        self.left_velocity_mm_s = f64::from(sip.left_vel) * params.vel_conv;
        self.right_velocity_mm_s = f64::from(sip.right_vel) * params.vel_conv;
        self.velocity_mm_s = (self.left_velocity_mm_s + self.right_velocity_mm_s) / 2.0;
        let from_wheels = ((self.right_velocity_mm_s - self.left_velocity_mm_s) / 2.0
            * params.diff_conv)
            .to_degrees();
        let tail = sip.tail.as_ref();
        self.rotational_velocity_deg_s = tail
            .and_then(|t| t.rot_vel)
            .map_or(from_wheels, |r| f64::from(r) / 10.0);
        self.battery_volts = tail
            .and_then(|t| t.battery_x10)
            .filter(|&b| b != 0)
            .map_or(f64::from(sip.battery) / 10.0, |b| f64::from(b) / 10.0);
        self.stall = Stall {
            left_wheel: sip.left_stalled(),
            right_wheel: sip.right_stalled(),
            front_bumpers: sip.front_bumpers(),
            rear_bumpers: sip.rear_bumpers(),
        };
        self.flags = sip.flags;
        self.motors_enabled = sip.motors_enabled();
        self.sonar_enabled = sip.flags & 0x1E != 0;
        self.estop = sip.flags & 0x20 != 0;
        self.moving = sip.moving;
        for r in &mut self.sonar {
            r.age_sips += 1;
        }
        for s in &sip.sonar {
            let Some(geometry) = params.sonar.get(usize::from(s.disc)).copied() else {
                continue;
            };
            let reading = SonarReading {
                disc: s.disc,
                range_mm: f64::from(s.range) * params.range_conv_mm,
                geometry,
                age_sips: 0,
            };
            match self.sonar.iter_mut().find(|r| r.disc == s.disc) {
                Some(r) => *r = reading,
                None => {
                    self.sonar.push(reading);
                    self.sonar.sort_by_key(|r| r.disc);
                }
            }
        }
        self.sip_count += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_unwrapped() {
        let mut o = Odometry::new();
        o.update(0x7FF0, 0);
        assert_eq!(o.update(0x0010, 0), (0x20, 0));
        assert_eq!(o.update(0x7FF0, 0x10), (0, 0x10));
    }

    #[test]
    fn normalize() {
        assert_eq!(normalize_deg(270.0), -90.0);
        assert_eq!(normalize_deg(-180.0), 180.0);
        assert_eq!(normalize_deg(45.0), 45.0);
    }
}
