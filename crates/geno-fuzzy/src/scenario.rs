//! The simulated world: every constant of the experiment, the target motions and the camera
//! geometry (pixel ↔ degree).

use crate::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot_io::visca::command::{MAX_PAN_SPEED, MAX_TILT_SPEED, PAN_LIMIT, TILT_LIMIT};
use robot_io::visca::units::{
    PAN_DEG_S_PER_CODE, PAN_UNITS_PER_DEG, TILT_DEG_S_PER_CODE, TILT_UNITS_PER_DEG,
};
use serde::{Deserialize, Serialize};

/// One of the camera's two axes. The paper multiplexes one controller over both (Fig. 13).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Horizontal: image x, the EVI-D30's pan.
    Pan,
    /// Vertical: image y, the EVI-D30's tilt.
    Tilt,
}

impl Axis {
    /// Both axes in the order the paper's loop visits them (x, then y).
    pub const BOTH: [Axis; 2] = [Axis::Pan, Axis::Tilt];

    /// 0 for pan (x), 1 for tilt (y).
    pub fn index(self) -> usize {
        match self {
            Axis::Pan => 0,
            Axis::Tilt => 1,
        }
    }

    /// Largest speed the EVI-D30 takes on this axis, °/s (robot-io's VISCA units: pan 24 codes
    /// of 10/3 °/s = 80 °/s, tilt 20 codes of 2.5 °/s = 50 °/s).
    pub fn max_speed_deg_s(self) -> f64 {
        match self {
            Axis::Pan => f64::from(MAX_PAN_SPEED) * PAN_DEG_S_PER_CODE,
            Axis::Tilt => f64::from(MAX_TILT_SPEED) * TILT_DEG_S_PER_CODE,
        }
    }

    /// The speed of one VISCA speed code on this axis, °/s (the quantisation step).
    pub fn speed_step_deg_s(self) -> f64 {
        match self {
            Axis::Pan => PAN_DEG_S_PER_CODE,
            Axis::Tilt => TILT_DEG_S_PER_CODE,
        }
    }

    /// The mechanical range on this axis, ± degrees (pan ±100°, tilt ±25°).
    pub fn limit_deg(self) -> f64 {
        match self {
            Axis::Pan => f64::from(PAN_LIMIT) / PAN_UNITS_PER_DEG,
            Axis::Tilt => f64::from(TILT_LIMIT) / TILT_UNITS_PER_DEG,
        }
    }
}

/// How the target moves on its plane. The parameters of each motion are the [`Scenario`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Motion {
    /// The target sits displaced by [`Scenario::step_px`] from t = 0 on: the recentering task.
    /// The first image is the first the loop sees (no earlier frame, velocity estimate 0).
    Step,
    /// The target moves at [`Scenario::ramp_px_per_s`] and crosses the optical axis at t = 0;
    /// the loop saw it one period earlier, so its velocity estimate holds from the first sample.
    Ramp,
    /// `sine_amplitude_px · sin(2π t / sine_period_s)` on each axis (seen one period earlier,
    /// as the ramp).
    Sine,
    /// A seeded Gaussian random walk of [`Scenario::random_walk_px_per_sqrt_s`] on each axis,
    /// from the optical axis (no earlier frame).
    #[serde(rename = "random")]
    RandomWalk,
}

impl Motion {
    /// Every motion, in the order reports list them.
    pub const ALL: [Motion; 4] = [Motion::Step, Motion::Ramp, Motion::Sine, Motion::RandomWalk];

    /// The name the CLI, Python and JSON use: `step`, `ramp`, `sine`, `random`.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Step => "step",
            Motion::Ramp => "ramp",
            Motion::Sine => "sine",
            Motion::RandomWalk => "random",
        }
    }
}

impl std::fmt::Display for Motion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Motion {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s.trim().to_ascii_lowercase().as_str() {
            "step" => Ok(Motion::Step),
            "ramp" => Ok(Motion::Ramp),
            "sine" | "sinusoid" => Ok(Motion::Sine),
            "random" | "random_walk" | "random-walk" => Ok(Motion::RandomWalk),
            _ => Err(Error::invalid(
                "motion",
                format!("unknown motion '{s}': expected step, ramp, sine or random"),
            )),
        }
    }
}

/// Every constant of the simulated experiment, each chosen where the paper leaves it open.
///
/// The reasons are in the crate documentation ("The scenario"). [`Scenario::default`] is the
/// documented scenario Table 3 is reproduced in; it serialises to JSON with serde (every field
/// has a default, so a partial JSON object overrides only what it names).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Control loop rate, Hz (the paper: about 4 Hz on a PC).
    pub loop_rate_hz: f64,
    /// Simulated interval, s (t = 0 … duration, one sample per loop period).
    pub duration_s: f64,
    /// Image width, pixels.
    pub image_width: u32,
    /// Image height, pixels.
    pub image_height: u32,
    /// Horizontal field of view, degrees (square pixels give the vertical one).
    pub horizontal_fov_deg: f64,
    /// The plant's T in C(s) = 1/(Ts + a) (eq. 24), s.
    pub plant_time_constant_s: f64,
    /// The plant's a in C(s) = 1/(Ts + a): the camera's speed settles at command / a.
    pub plant_inertia: f64,
    /// Transport delay, whole loop periods: a command computed at sample k acts from k + d.
    pub delay_periods: u32,
    /// Step motion: the target's displacement (x, y), pixels.
    pub step_px: [f64; 2],
    /// Ramp motion: the target's velocity (x, y), pixels per second.
    pub ramp_px_per_s: [f64; 2],
    /// Sine motion: amplitude (x, y), pixels.
    pub sine_amplitude_px: [f64; 2],
    /// Sine motion: period, s.
    pub sine_period_s: f64,
    /// Random walk: standard deviation of the displacement per axis after one second, pixels
    /// (per loop period: this times √period).
    pub random_walk_px_per_sqrt_s: f64,
    /// Settling band, pixels: the step has settled once the error stays within it.
    pub settling_band_px: f64,
    /// Fraction of the interval, at its end, over which the steady-state error is averaged.
    pub steady_state_fraction: f64,
    /// Standard deviation of the measured image position, pixels (0: exact measurements).
    pub noise_px: f64,
    /// Round speed commands to the EVI-D30's VISCA speed codes (otherwise continuous, clamped).
    pub quantise_speed: bool,
    /// Seed of the random walk and of the measurement noise.
    pub seed: u64,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            loop_rate_hz: 4.0,
            duration_s: 10.0,
            image_width: 320,
            image_height: 240,
            horizontal_fov_deg: 48.8,
            plant_time_constant_s: 0.1,
            plant_inertia: 1.0,
            delay_periods: 0,
            step_px: [16.0, 12.0],
            ramp_px_per_s: [16.0 / 3.0, 4.0],
            sine_amplitude_px: [40.0, 30.0],
            sine_period_s: 4.0,
            random_walk_px_per_sqrt_s: 8.0,
            settling_band_px: 1.0,
            steady_state_fraction: 0.25,
            noise_px: 0.0,
            quantise_speed: false,
            seed: 0,
        }
    }
}

impl Scenario {
    /// Checks every field: positive, finite rates, times and sizes; a field of view in (0°, 180°);
    /// finite motions; a non-negative band and noise; a steady-state fraction in (0, 1].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), Error> {
        let positive = [
            ("loop_rate_hz", self.loop_rate_hz),
            ("duration_s", self.duration_s),
            ("plant_time_constant_s", self.plant_time_constant_s),
            ("plant_inertia", self.plant_inertia),
            ("sine_period_s", self.sine_period_s),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("must be positive and finite, got {v}"),
                ));
            }
        }
        if self.image_width < 2 || self.image_height < 2 {
            return Err(Error::invalid(
                "image_width/image_height",
                format!(
                    "an image needs at least 2×2 pixels, got {}×{}",
                    self.image_width, self.image_height
                ),
            ));
        }
        if !(self.horizontal_fov_deg > 0.0 && self.horizontal_fov_deg < 180.0) {
            return Err(Error::invalid(
                "horizontal_fov_deg",
                format!(
                    "must lie in (0, 180) degrees, got {}",
                    self.horizontal_fov_deg
                ),
            ));
        }
        if self.samples() > 10_000_000 {
            return Err(Error::invalid(
                "duration_s",
                format!(
                    "duration × loop rate must be at most 1e7 samples, got {:.0}",
                    self.duration_s * self.loop_rate_hz
                ),
            ));
        }
        if self.delay_periods > 1000 {
            return Err(Error::invalid(
                "delay_periods",
                format!("must be at most 1000, got {}", self.delay_periods),
            ));
        }
        for (name, v) in [
            ("step_px", self.step_px),
            ("ramp_px_per_s", self.ramp_px_per_s),
            ("sine_amplitude_px", self.sine_amplitude_px),
        ] {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(Error::invalid(name, format!("must be finite, got {v:?}")));
            }
        }
        for (name, v) in [
            ("random_walk_px_per_sqrt_s", self.random_walk_px_per_sqrt_s),
            ("settling_band_px", self.settling_band_px),
            ("noise_px", self.noise_px),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("must be >= 0 and finite, got {v}"),
                ));
            }
        }
        if !(self.steady_state_fraction > 0.0 && self.steady_state_fraction <= 1.0) {
            return Err(Error::invalid(
                "steady_state_fraction",
                format!("must lie in (0, 1], got {}", self.steady_state_fraction),
            ));
        }
        Ok(())
    }

    /// The loop period Δt = 1 / loop rate, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.loop_rate_hz
    }

    /// Number of loop periods simulated, N = round(duration × rate): samples are t = 0 … N·Δt.
    pub fn samples(&self) -> usize {
        let n = (self.duration_s * self.loop_rate_hz).round();
        if n.is_finite() && n >= 1.0 {
            n.min(usize::MAX as f64) as usize
        } else {
            1
        }
    }

    /// The focal length in pixels, f = (W / 2) / tan(hfov / 2): a pinhole camera whose image of
    /// W pixels spans the field of view (pixel x covers [x − ½, x + ½], so the image is W wide).
    pub fn focal_px(&self) -> f64 {
        f64::from(self.image_width) / 2.0 / (self.horizontal_fov_deg.to_radians() / 2.0).tan()
    }

    /// Degrees per pixel at the image centre, atan(1 / f). Controllers that command angles
    /// convert a pixel error with it.
    pub fn deg_per_px(&self) -> f64 {
        (1.0 / self.focal_px()).atan().to_degrees()
    }

    /// The image centre, ((W − 1) / 2, (H − 1) / 2): pixel centres sit at integer coordinates.
    pub fn image_center(&self) -> [f64; 2] {
        [
            (f64::from(self.image_width) - 1.0) / 2.0,
            (f64::from(self.image_height) - 1.0) / 2.0,
        ]
    }

    /// The image error of a target seen at pixel (x, y): target minus image centre, pixels.
    ///
    /// ```
    /// let s = geno_fuzzy::Scenario::default(); // 320 × 240
    /// assert_eq!(s.image_error(159.5, 119.5), [0.0, 0.0]);
    /// assert_eq!(s.image_error(200.0, 10.0), [40.5, -109.5]);
    /// ```
    pub fn image_error(&self, x: f64, y: f64) -> [f64; 2] {
        let [cx, cy] = self.image_center();
        [x - cx, y - cy]
    }

    /// Half the image size per axis, pixels: an error beyond it puts the target outside the
    /// frame (the frame spans [−½, W − ½]).
    pub fn half_size_px(&self) -> [f64; 2] {
        [
            f64::from(self.image_width) / 2.0,
            f64::from(self.image_height) / 2.0,
        ]
    }

    /// Where the image of a target at angle `target_deg` falls, relative to the centre, when the
    /// camera points at `camera_deg` (one axis): f · tan(target − camera), pixels.
    pub fn error_px(&self, target_deg: f64, camera_deg: f64) -> f64 {
        self.focal_px() * (target_deg - camera_deg).to_radians().tan()
    }

    /// The angle of a target whose image, with the camera at rest (pan = tilt = 0), is `px`
    /// pixels from the centre: atan(px / f), degrees. Motions are given in these rest pixels.
    pub fn angle_deg(&self, px: f64) -> f64 {
        (px / self.focal_px()).atan().to_degrees()
    }

    /// The target's position in rest pixels (x, y) at every sample t = k·Δt, k = 0 … N.
    ///
    /// The random walk is drawn from a ChaCha8 generator seeded with [`Scenario::seed`]
    /// (Box–Muller normals), so the same scenario always gives the same path.
    pub fn trajectory(&self, motion: Motion) -> Vec<[f64; 2]> {
        let n = self.samples();
        let dt = self.period_s();
        match motion {
            Motion::Step => vec![self.step_px; n + 1],
            Motion::Ramp => (0..=n)
                .map(|k| {
                    let t = k as f64 * dt;
                    [self.ramp_px_per_s[0] * t, self.ramp_px_per_s[1] * t]
                })
                .collect(),
            Motion::Sine => (0..=n)
                .map(|k| {
                    let s = (std::f64::consts::TAU * k as f64 * dt / self.sine_period_s).sin();
                    [self.sine_amplitude_px[0] * s, self.sine_amplitude_px[1] * s]
                })
                .collect(),
            Motion::RandomWalk => {
                let mut rng = self.rng(STREAM_RANDOM_WALK);
                let sigma = self.random_walk_px_per_sqrt_s * dt.sqrt();
                let mut p = [0.0, 0.0];
                let mut out = Vec::with_capacity(n + 1);
                out.push(p);
                for _ in 0..n {
                    let (a, b) = normal_pair(&mut rng);
                    p = [p[0] + sigma * a, p[1] + sigma * b];
                    out.push(p);
                }
                out
            }
        }
    }

    /// Where the target was one period before t = 0 (rest pixels), for the motions the loop has
    /// already been watching (ramp, sine); `None` when t = 0 is the first image (step, random
    /// walk).
    pub fn previous_position(&self, motion: Motion) -> Option<[f64; 2]> {
        let t = -self.period_s();
        match motion {
            Motion::Ramp => Some([self.ramp_px_per_s[0] * t, self.ramp_px_per_s[1] * t]),
            Motion::Sine => {
                let s = (std::f64::consts::TAU * t / self.sine_period_s).sin();
                Some([self.sine_amplitude_px[0] * s, self.sine_amplitude_px[1] * s])
            }
            Motion::Step | Motion::RandomWalk => None,
        }
    }

    /// The measurement noise (x, y) added at every sample, pixels: zero when `noise_px` is 0,
    /// otherwise seeded Gaussian draws (one stream per motion, so motions are independent).
    pub fn noise(&self, motion: Motion) -> Vec<[f64; 2]> {
        let n = self.samples();
        if self.noise_px == 0.0 {
            return vec![[0.0, 0.0]; n + 1];
        }
        let mut rng = self.rng(STREAM_NOISE + motion as u64);
        (0..=n)
            .map(|_| {
                let (a, b) = normal_pair(&mut rng);
                [self.noise_px * a, self.noise_px * b]
            })
            .collect()
    }

    fn rng(&self, stream: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(stream);
        rng
    }

    /// Reads a scenario from JSON (missing fields take their defaults) and validates it.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for malformed JSON, an unknown field or a value out of range.
    pub fn from_json(text: &str) -> Result<Self, Error> {
        let s: Scenario = serde_json::from_str(text)
            .map_err(|e| Error::invalid("scenario", format!("not a scenario JSON object: {e}")))?;
        s.validate()?;
        Ok(s)
    }

    /// The scenario as pretty-printed JSON.
    pub fn to_json(&self) -> String {
        // Serialising plain numbers, bools and arrays cannot fail; NaN/∞ become `null`.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

const STREAM_RANDOM_WALK: u64 = 1;
const STREAM_NOISE: u64 = 16;

/// Two independent standard normal draws (Box–Muller).
fn normal_pair(rng: &mut ChaCha8Rng) -> (f64, f64) {
    // u1 in (0, 1]: ln(u1) is finite.
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (r * c, r * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_come_from_robot_io() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(Axis::Pan.max_speed_deg_s(), 80.0));
        assert!(close(Axis::Tilt.max_speed_deg_s(), 50.0));
        assert!(close(Axis::Pan.limit_deg(), 100.0));
        assert!(close(Axis::Tilt.limit_deg(), 25.0));
    }

    #[test]
    fn pixel_convention_centre_is_half_way_between_integer_pixels() {
        let s = Scenario {
            image_width: 5,
            image_height: 4,
            ..Scenario::default()
        };
        assert_eq!(s.image_center(), [2.0, 1.5]);
        for (x, y) in [(0.0, 0.0), (4.0, 3.0), (2.0, 1.5), (3.25, 0.5)] {
            assert_eq!(s.image_error(x, y), [x - 2.0, y - 1.5]);
        }
    }

    #[test]
    fn geometry_round_trips() {
        let s = Scenario::default();
        for px in [-150.0, -3.0, 0.0, 0.5, 77.0] {
            let a = s.angle_deg(px);
            assert!((s.error_px(a, 0.0) - px).abs() < 1e-9);
        }
        // the frame edge is at half the field of view
        assert!((s.angle_deg(160.0) - 24.4).abs() < 1e-9);
    }

    #[test]
    fn json_round_trip_and_partial_override() {
        let s = Scenario::default();
        assert_eq!(Scenario::from_json(&s.to_json()).unwrap(), s);
        let p = Scenario::from_json(r#"{"loop_rate_hz": 10}"#).unwrap();
        assert_eq!(p.loop_rate_hz, 10.0);
        assert_eq!(p.duration_s, s.duration_s);
        assert!(Scenario::from_json(r#"{"loop_rate": 10}"#).is_err());
        assert!(Scenario::from_json("3").is_err());
        assert!(Scenario::from_json("").is_err());
    }

    #[test]
    fn validation_rejects_non_positive_times() {
        for bad in [
            Scenario {
                plant_time_constant_s: 0.0,
                ..Scenario::default()
            },
            Scenario {
                loop_rate_hz: -4.0,
                ..Scenario::default()
            },
            Scenario {
                duration_s: f64::NAN,
                ..Scenario::default()
            },
            Scenario {
                steady_state_fraction: 0.0,
                ..Scenario::default()
            },
            Scenario {
                horizontal_fov_deg: 180.0,
                ..Scenario::default()
            },
        ] {
            let e = bad.validate().unwrap_err();
            assert!(matches!(e, Error::InvalidParameter { .. }), "{e}");
        }
    }

    #[test]
    fn random_walk_is_seeded() {
        let s = Scenario::default();
        let a = s.trajectory(Motion::RandomWalk);
        assert_eq!(a, s.trajectory(Motion::RandomWalk));
        assert_eq!(a.len(), s.samples() + 1);
        let b = Scenario { seed: 1, ..s }.trajectory(Motion::RandomWalk);
        assert_ne!(a, b);
    }

    #[test]
    fn motions_parse() {
        for m in Motion::ALL {
            assert_eq!(m.name().parse::<Motion>().unwrap(), m);
        }
        assert!("jump".parse::<Motion>().is_err());
    }
}
