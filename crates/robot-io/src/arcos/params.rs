//! P3-AT parameters by subtype (ARCOS.md §7) and the sonar geometry.

use std::f64::consts::PI;

/// One sonar disc's mounting on the robot: x forward, y left (mm), heading (degrees, CCW).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SonarDisc {
    /// Forward offset from the robot centre, mm.
    pub x_mm: f64,
    /// Leftward offset from the robot centre, mm.
    pub y_mm: f64,
    /// Direction the disc faces, degrees counter-clockwise from forward.
    pub heading_deg: f64,
}

/// The 16 P3-AT sonar discs, identical in `p3at.p`, ARIA's compiled defaults and MobileSim.
pub const P3AT_SONAR: [SonarDisc; 16] = {
    const fn d(x: f64, y: f64, th: f64) -> SonarDisc {
        SonarDisc {
            x_mm: x,
            y_mm: y,
            heading_deg: th,
        }
    }
    [
        d(147.0, 136.0, 90.0),
        d(193.0, 119.0, 50.0),
        d(227.0, 79.0, 30.0),
        d(245.0, 27.0, 10.0),
        d(245.0, -27.0, -10.0),
        d(227.0, -79.0, -30.0),
        d(193.0, -119.0, -50.0),
        d(147.0, -136.0, -90.0),
        d(-144.0, -136.0, -90.0),
        d(-189.0, -119.0, -130.0),
        d(-223.0, -79.0, -150.0),
        d(-241.0, -27.0, -170.0),
        d(-241.0, 27.0, 170.0),
        d(-223.0, 79.0, 150.0),
        d(-189.0, 119.0, 130.0),
        d(-144.0, 136.0, 90.0),
    ]
};

/// Conversion factors and geometry of one robot subtype.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotParams {
    /// The subtype string from SYNC2 (`"p3at"`, `"p3at-sh"`).
    pub subtype: String,
    /// Radians per THPOS unit. We use the exact 2π/4096 (ARCOS.md §11.7: `p3at.p`'s rounded
    /// 0.00153 makes ARIA read 1024 units as 89.77°).
    pub angle_conv_rad: f64,
    /// mm per XPOS/YPOS count: 0.465 for `p3at`, 1.0 for `p3at-sh`.
    pub dist_conv_mm: f64,
    /// mm/s per wheel-velocity unit.
    pub vel_conv: f64,
    /// mm per sonar unit.
    pub range_conv_mm: f64,
    /// See ARCOS.md §6.2: 1/DiffConv = half the effective track (294 mm).
    pub diff_conv: f64,
    /// mm/s per VEL2 unit.
    pub vel2_divisor: f64,
    /// Absolute translational limit, mm/s.
    pub max_velocity_mm_s: f64,
    /// Absolute rotational limit, deg/s.
    pub max_rot_velocity_deg_s: f64,
    /// Baud rate ARIA switches to after CONFIG (serial only).
    pub switch_to_baud: u32,
    /// Sonar discs.
    pub sonar: Vec<SonarDisc>,
}

impl RobotParams {
    /// The earlier-controller P3-AT (`p3at`, DistConvFactor 0.465).
    pub fn p3at() -> Self {
        Self {
            subtype: "p3at".into(),
            angle_conv_rad: 2.0 * PI / 4096.0,
            dist_conv_mm: 0.465,
            vel_conv: 1.0,
            range_conv_mm: 1.0,
            diff_conv: 0.0034,
            vel2_divisor: 20.0,
            max_velocity_mm_s: 1200.0,
            max_rot_velocity_deg_s: 300.0,
            switch_to_baud: 38400,
            sonar: P3AT_SONAR.to_vec(),
        }
    }

    /// The SH-controller P3-AT running ARCOS (`p3at-sh`, DistConvFactor 1.0).
    pub fn p3at_sh() -> Self {
        Self {
            subtype: "p3at-sh".into(),
            dist_conv_mm: 1.0,
            ..Self::p3at()
        }
    }

    /// The parameters for a SYNC2 subtype string (case-insensitive, as ARIA lower-cases it),
    /// or `None` if we do not know the subtype.
    pub fn for_subtype(subtype: &str) -> Option<Self> {
        match subtype.to_ascii_lowercase().as_str() {
            "p3at" => Some(Self::p3at()),
            "p3at-sh" => Some(Self::p3at_sh()),
            _ => None,
        }
    }
}
