//! The closed loop: frame → detector → image error and target velocity → geno-fuzzy
//! controller → VISCA pan/tilt speeds → the head moves → next frame; the base follows over
//! ARCOS.
//!
//! One step at time `t = k·Δt`:
//!
//! 1. ask the head for its pan, tilt and zoom (VISCA inquiries) and fold in the base's SIPs
//!    (odometry, sonar);
//! 2. take a frame — rendered from exactly those replies ([`RenderedRoom`]), or the next one
//!    of a user's source;
//! 3. find the target (the fuzzy colour tracker by default, or the Monte Carlo Hausdorff
//!    matcher on the edges of the ball-coloured regions — its chromaticity read on the first
//!    frame — searched within three radii of the last sighting);
//! 4. the error is the target's pixel minus the image centre `((W−1)/2, (H−1)/2)`; the target's
//!    velocity is the change of its direction (head angle + image angle) over the period, in
//!    pixels per second at the image centre (the servo crate's [`Observation`]);
//! 5. the controller's pan and tilt speeds go out as one VISCA Pan-tiltDrive (tilt's sign
//!    flipped: the controller's +y is down the image, VISCA's +tilt is up);
//! 6. the base turns when the pan passes [`FollowConfig::turn_beyond_deg`], drives to keep the
//!    target's apparent radius at its first value, and never forward when the front sonar sees
//!    a wall closer than [`FollowConfig::min_clearance_mm`] (nor back on the rear sonar);
//! 7. time passes to `t + Δt` (simulated time on [`VirtualWire`]s, the wall clock otherwise).
//!
//! Before its first step the loop's first commands stop the head and the base (the EVI-D30 has no
//! watchdog: a camera a dead client left panning is stopped by the next one). However the loop
//! ends — its planned steps, the stop flag (Ctrl-C), an error, or a panic — a
//! [`StopGuard`] stops the head and the base before it returns.

use crate::devices::{
    Base, BaseState, Head, HeadState, SimBase, SimClock, StopGuard, VirtualWire, ViscaHead,
};
use crate::error::{Error, Result};
use crate::hausdorff::{EdgeModel, HausdorffMatcher, MatcherConfig};
use crate::scene::{hfov_deg_for_zoom, CameraPose, Scene, SceneConfig};
use fuzzy_color::{ColorTracker, ModelOptions, Rect, Selection, TrackerConfig};
use geno_fuzzy::{Axis, Controller, FuzzyController, Motion, Observation, Proportional, Scenario};
use image::{GrayImage, RgbImage};
use robot_io::sim::{CameraConfig, CameraSim, EmulatorConfig, P3atSim};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Which detector finds the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DetectorKind {
    /// The adaptive fuzzy colour tracker of §2 (the default).
    #[default]
    Color,
    /// The Monte Carlo Hausdorff matcher on a circle edge model (§4.5's robot detector).
    Hausdorff,
}

impl std::str::FromStr for DetectorKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "color" | "colour" => Ok(Self::Color),
            "hausdorff" => Ok(Self::Hausdorff),
            _ => Err(Error::invalid(
                "detector",
                format!("unknown detector '{s}': expected color or hausdorff"),
            )),
        }
    }
}

/// Which of Table 3's controllers drives the head.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum ControllerChoice {
    /// Case I: K = 0.15.
    Proportional,
    /// Case II: the hand-tuned fuzzy controller (the default).
    #[default]
    Fuzzy,
    /// A controller saved as FLL text (Cases III and IV as the servo tuner writes them).
    Fll(String),
}

impl ControllerChoice {
    /// Parses `proportional`, `fuzzy`, or a path to an FLL file (read here).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when it is none of those or the file cannot be read.
    pub fn parse(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "proportional" | "p" | "case1" => Ok(Self::Proportional),
            "fuzzy" | "case2" => Ok(Self::Fuzzy),
            _ => std::fs::read_to_string(s).map(Self::Fll).map_err(|e| {
                Error::invalid(
                    "controller",
                    format!("'{s}' is not proportional, fuzzy or a readable FLL file: {e}"),
                )
            }),
        }
    }

    /// The name logs use.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Proportional => "proportional",
            Self::Fuzzy => "fuzzy",
            Self::Fll(_) => "fll",
        }
    }

    /// Builds the controller for `scenario`'s image and rate.
    ///
    /// # Errors
    /// [`Error::Controller`] for FLL that is not a servo controller.
    pub fn build(&self, scenario: &Scenario) -> Result<Box<dyn Controller>> {
        Ok(match self {
            Self::Proportional => Box::new(Proportional::paper()),
            Self::Fuzzy => Box::new(FuzzyController::paper(scenario)?),
            Self::Fll(text) => Box::new(FuzzyController::from_fll(text)?),
        })
    }
}

/// How the base follows the target.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct FollowConfig {
    /// The base turns toward the pan once |pan| exceeds this, degrees. Default 40 (of the
    /// EVI-D30's ±100).
    pub turn_beyond_deg: f64,
    /// Turn rate per degree of pan beyond the threshold, (°/s)/°. Default 1.
    pub turn_gain: f64,
    /// Largest turn rate, °/s. Default 30.
    pub max_turn_deg_s: f64,
    /// Forward speed per unit of relative apparent-size error, mm/s. Default 600.
    pub distance_gain_mm_s: f64,
    /// Largest translational speed, mm/s. Default 250.
    pub max_speed_mm_s: f64,
    /// Never drive toward an echo nearer than this, mm (from the robot's centre). Default 800.
    pub min_clearance_mm: f64,
}

impl Default for FollowConfig {
    fn default() -> Self {
        Self {
            turn_beyond_deg: 40.0,
            turn_gain: 1.0,
            max_turn_deg_s: 30.0,
            distance_gain_mm_s: 600.0,
            max_speed_mm_s: 250.0,
            min_clearance_mm: 800.0,
        }
    }
}

/// Everything a run needs; every field's default is in [`RunConfig::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// Simulated (or real) duration, s. Default 60.
    pub seconds: f64,
    /// Loop rate, Hz. Default 4 (the paper's PC loop).
    pub loop_rate_hz: f64,
    /// How the ball moves (the servo's motions, in the servo scenario's rest pixels, placed on a
    /// sphere of `ball_distance_mm` around the camera's start, or nearer along the same ray
    /// where that sphere runs into the floor or the ceiling). Default sine.
    pub motion: Motion,
    /// The motions' parameters (the servo crate's documented scenario by default; its image
    /// size and rate are replaced by the scene's and the loop's).
    pub scenario: Scenario,
    /// Distance of the ball from the camera's start, mm (at most: a ball that would be below
    /// the floor rests on it, nearer). Default 2500.
    pub ball_distance_mm: f64,
    /// The controller. Default Case II (fuzzy).
    pub controller: ControllerChoice,
    /// The detector. Default the colour tracker.
    pub detector: DetectorKind,
    /// The room and the camera image.
    pub scene: SceneConfig,
    /// The base's following behaviour.
    pub follow: FollowConfig,
    /// Keep the camera view of every `gif_every`-th step for the animation (0: none). Default 1.
    pub gif_every: usize,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            seconds: 60.0,
            loop_rate_hz: 4.0,
            motion: Motion::Sine,
            scenario: Scenario::default(),
            ball_distance_mm: 2500.0,
            controller: ControllerChoice::Fuzzy,
            detector: DetectorKind::Color,
            scene: SceneConfig::default(),
            follow: FollowConfig::default(),
            gif_every: 1,
        }
    }
}

impl RunConfig {
    /// The servo scenario the controller is built for: the motions' parameters with the loop's
    /// rate, the scene's image and field of view, and the run's duration.
    pub fn servo_scenario(&self) -> Scenario {
        Scenario {
            loop_rate_hz: self.loop_rate_hz,
            duration_s: self.seconds,
            image_width: self.scene.width,
            image_height: self.scene.height,
            horizontal_fov_deg: crate::scene::WIDE_HFOV_DEG,
            ..self.scenario.clone()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        if !(self.seconds.is_finite() && self.seconds > 0.0 && self.seconds <= 86_400.0) {
            return Err(Error::invalid(
                "seconds",
                format!("must be in (0, 86400], got {}", self.seconds),
            ));
        }
        if !(self.loop_rate_hz.is_finite()
            && self.loop_rate_hz > 0.0
            && self.loop_rate_hz <= 1000.0)
        {
            return Err(Error::invalid(
                "loop_rate_hz",
                format!("must be in (0, 1000], got {}", self.loop_rate_hz),
            ));
        }
        if !(self.ball_distance_mm.is_finite() && self.ball_distance_mm > 500.0) {
            return Err(Error::invalid(
                "ball_distance_mm",
                format!("must be > 500, got {}", self.ball_distance_mm),
            ));
        }
        self.scene.validate()?;
        self.servo_scenario().validate()?;
        Ok(())
    }

    /// Number of loop steps.
    pub fn steps(&self) -> usize {
        ((self.seconds * self.loop_rate_hz).round() as usize).max(1)
    }
}

/// What the loop saw and did at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Step {
    /// Step index.
    pub step: usize,
    /// Loop time, s.
    pub time_s: f64,
    /// Whether the detector found the target.
    pub found: bool,
    /// Measured target position, pixels (integer-centre convention).
    pub target_x: f64,
    /// Measured target row.
    pub target_y: f64,
    /// Measured image error, x (target − centre), pixels.
    pub error_x_px: f64,
    /// Measured image error, y.
    pub error_y_px: f64,
    /// The ball's true image error x from the emulators' ground truth (NaN when not known).
    pub truth_error_x_px: f64,
    /// True image error y.
    pub truth_error_y_px: f64,
    /// Estimated target velocity x, px/s.
    pub velocity_x_px_s: f64,
    /// Estimated target velocity y, px/s.
    pub velocity_y_px_s: f64,
    /// Controller's pan speed, °/s (positive right).
    pub pan_command_deg_s: f64,
    /// Controller's tilt speed, °/s (VISCA sign: positive up).
    pub tilt_command_deg_s: f64,
    /// Pan speed sent (VISCA speed steps), °/s.
    pub pan_sent_deg_s: f64,
    /// Tilt speed sent, °/s.
    pub tilt_sent_deg_s: f64,
    /// Head state as the camera reported it.
    pub head: HeadState,
    /// Base state as the robot reported it.
    pub base: BaseState,
    /// Base translational command, mm/s.
    pub base_velocity_mm_s: f64,
    /// Base rotational command, °/s.
    pub base_rotation_deg_s: f64,
    /// The emulated robot touched a wall (ground truth; false on hardware).
    pub collided: bool,
    /// Detector time, µs.
    pub detect_us: f64,
    /// Whole step time (frame, detection, control, protocol), µs.
    pub step_us: f64,
}

/// Everything a run produced.
#[derive(Debug, Clone)]
pub struct Run {
    /// The configuration's controller name.
    pub controller: &'static str,
    /// The motion.
    pub motion: Motion,
    /// One record per step.
    pub steps: Vec<Step>,
    /// The camera view with the track drawn, every `gif_every`-th step.
    pub frames: Vec<RgbImage>,
    /// Why the run ended early, if it did (the devices were stopped).
    pub interrupted: bool,
}

/// Figures of a run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Steps run.
    pub steps: usize,
    /// Steps where the target was found.
    pub found: usize,
    /// Largest measured |error| after `settle_s`, pixels (Euclidean).
    pub max_error_after_settle_px: f64,
    /// Mean measured |error| after `settle_s`, pixels.
    pub mean_error_after_settle_px: f64,
    /// Largest true |error| after `settle_s` (NaN when not known).
    pub max_truth_error_after_settle_px: f64,
    /// Mean true |error| after `settle_s`.
    pub mean_truth_error_after_settle_px: f64,
    /// The settling allowance, s.
    pub settle_s: f64,
    /// Whether the robot ever touched a wall.
    pub collided: bool,
    /// Median step time, µs.
    pub median_step_us: f64,
}

impl Run {
    /// The figures after a settling allowance of `settle_s` seconds.
    pub fn summary(&self, settle_s: f64) -> Summary {
        let after: Vec<&Step> = self.steps.iter().filter(|s| s.time_s >= settle_s).collect();
        let norm = |x: f64, y: f64| (x * x + y * y).sqrt();
        let measured: Vec<f64> = after
            .iter()
            .filter(|s| s.found)
            .map(|s| norm(s.error_x_px, s.error_y_px))
            .collect();
        let truth: Vec<f64> = after
            .iter()
            .map(|s| norm(s.truth_error_x_px, s.truth_error_y_px))
            .filter(|v| v.is_finite())
            .collect();
        let max = |v: &[f64]| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().copied().fold(0.0, f64::max)
            }
        };
        let mean = |v: &[f64]| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        let mut times: Vec<f64> = self.steps.iter().map(|s| s.step_us).collect();
        times.sort_by(f64::total_cmp);
        Summary {
            steps: self.steps.len(),
            found: self.steps.iter().filter(|s| s.found).count(),
            max_error_after_settle_px: max(&measured),
            mean_error_after_settle_px: mean(&measured),
            max_truth_error_after_settle_px: max(&truth),
            mean_truth_error_after_settle_px: mean(&truth),
            settle_s,
            collided: self.steps.iter().any(|s| s.collided),
            median_step_us: times.get(times.len() / 2).copied().unwrap_or(f64::NAN),
        }
    }
}

/// What a frame source is told at each step.
#[derive(Debug, Clone, Copy)]
pub struct FrameContext {
    /// Step index.
    pub step: usize,
    /// Loop time, s.
    pub time_s: f64,
    /// The head as it reported itself this step.
    pub head: HeadState,
    /// The base as it reported itself this step.
    pub base: BaseState,
    /// The head's last commanded speeds (pan, tilt), °/s, for the motion blur.
    pub head_rate_deg_s: [f64; 2],
}

/// Where frames come from.
pub trait FrameSource {
    /// The frame for this step; `None` when the source has run dry (the run ends there).
    ///
    /// # Errors
    /// [`Error::FrameSource`] when a frame cannot be had.
    fn next_frame(&mut self, context: &FrameContext) -> Result<Option<RgbImage>>;
    /// The ball's true image error at this step, when the source knows it.
    fn truth_error(&self, _context: &FrameContext) -> Option<[f64; 2]> {
        None
    }
    /// The ball's true apparent radius at this step, pixels, when the source knows it.
    fn truth_radius_px(&self, _context: &FrameContext) -> Option<f64> {
        None
    }
}

/// The rendered room: the view from the pose the devices report, with the ball on its motion.
#[derive(Debug, Clone)]
pub struct RenderedRoom {
    scene: Scene,
    ball: Vec<[f64; 3]>,
    /// Ground truth of the robot's and camera's poses, when the devices are emulated here.
    truth: Option<(VirtualWire<P3atSim>, VirtualWire<CameraSim>)>,
}

/// The ball's world position for a direction given in the servo scenario's rest pixels.
///
/// The ball lies in that direction from the camera's start, `ball_distance_mm` away — unless
/// that point would put it into the floor or the ceiling: then it lies nearer along the same
/// ray, resting on the floor (or touching the ceiling). So the start camera sees exactly the
/// motion's direction, and a motion that runs below the floor's horizon at the ball's distance
/// (the ramp after ~17 s, a random walk's excursions) rolls the ball toward the robot instead
/// of sinking it out of sight.
fn ball_position(config: &RunConfig, rest_px: [f64; 2]) -> [f64; 3] {
    let s = config.servo_scenario();
    // Rest pixels → angles: +x right (negative yaw), +y down (negative elevation).
    let az = -s.angle_deg(rest_px[0]).to_radians();
    let el = -s.angle_deg(rest_px[1]).to_radians();
    let c = &config.scene;
    // Along the ray, the ball's centre stays `ball_radius_mm` above the floor and below the
    // ceiling (the camera's height is between them, so the room is in front of the ray).
    let room = if el < 0.0 {
        (c.camera_height_mm - c.ball_radius_mm) / -el.sin()
    } else if el > 0.0 {
        (c.wall_height_mm - c.ball_radius_mm - c.camera_height_mm) / el.sin()
    } else {
        f64::INFINITY
    };
    // (A camera no higher than the ball's radius sees no floor below the ball: keep the sphere.)
    let r = if room > 0.0 {
        config.ball_distance_mm.min(room)
    } else {
        config.ball_distance_mm
    };
    [
        r * el.cos() * az.cos(),
        r * el.cos() * az.sin(),
        c.camera_height_mm + r * el.sin(),
    ]
}

impl RenderedRoom {
    /// The room of `config.scene` with the ball on `config.motion`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad configuration.
    pub fn new(config: &RunConfig) -> Result<Self> {
        config.validate()?;
        let scenario = config.servo_scenario();
        let ball = scenario
            .trajectory(config.motion)
            .into_iter()
            .map(|p| ball_position(config, p))
            .collect();
        Ok(Self {
            scene: Scene::new(config.scene.clone())?,
            ball,
            truth: None,
        })
    }

    fn ball_at(&self, step: usize) -> [f64; 3] {
        self.ball[step.min(self.ball.len().saturating_sub(1))]
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
}

fn pose_of(head: &HeadState, base: &BaseState) -> CameraPose {
    CameraPose {
        x_mm: base.x_mm,
        y_mm: base.y_mm,
        heading_deg: base.theta_deg,
        pan_deg: head.pan_deg,
        tilt_deg: head.tilt_deg,
        hfov_deg: hfov_deg_for_zoom(head.zoom),
    }
}

impl FrameSource for RenderedRoom {
    fn next_frame(&mut self, c: &FrameContext) -> Result<Option<RgbImage>> {
        let pose = pose_of(&c.head, &c.base);
        Ok(Some(self.scene.render(
            &pose,
            self.ball_at(c.step),
            c.time_s,
            c.step as u64,
            c.head_rate_deg_s,
        )))
    }

    fn truth_radius_px(&self, c: &FrameContext) -> Option<f64> {
        let pose = pose_of(&c.head, &c.base);
        self.scene
            .ball_image(&pose, self.ball_at(c.step))
            .map(|(_, r)| r)
    }

    fn truth_error(&self, c: &FrameContext) -> Option<[f64; 2]> {
        // With emulators in this process, the truth is theirs (not the odometry the frame was
        // rendered from: they agree until the wheels slip).
        let pose = match &self.truth {
            Some((robot, camera)) => {
                let t = robot.with_device(|r| r.truth());
                let (p, zoom) = camera.with_device(|c| (c.position(), c.zoom_position()));
                // The emulator starts at the odometry origin, so world = odometry frame.
                CameraPose {
                    x_mm: t.x_mm,
                    y_mm: t.y_mm,
                    heading_deg: t.theta_deg,
                    pan_deg: p.pan_deg,
                    tilt_deg: p.tilt_deg,
                    hfov_deg: hfov_deg_for_zoom(zoom),
                }
            }
            None => pose_of(&c.head, &c.base),
        };
        let (xy, _) = self.scene.ball_image(&pose, self.ball_at(c.step))?;
        let cx = (f64::from(self.scene.config().width) - 1.0) / 2.0;
        let cy = (f64::from(self.scene.config().height) - 1.0) / 2.0;
        Some([xy[0] - cx, xy[1] - cy])
    }
}

/// A detector's answer: centre and apparent radius.
#[derive(Debug, Clone, Copy)]
struct Seen {
    x: f64,
    y: f64,
    radius: f64,
}

enum Detector {
    Color(Box<ColorTracker>),
    Hausdorff {
        matcher: Box<HausdorffMatcher>,
        /// The ball's chromaticity: the colour gate the edges are taken through.
        chroma: [f32; 3],
        radius: f64,
        /// Where the target was last seen: the next search looks around it.
        last: Option<(f64, f64, f64)>,
    },
}

impl std::fmt::Debug for Detector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Color(_) => "Detector::Color",
            Self::Hausdorff { .. } => "Detector::Hausdorff",
        })
    }
}

impl Detector {
    /// Sets the detector up on the first frame, the target inside `roi` (a square around it).
    fn new(kind: DetectorKind, frame: &RgbImage, center: [f64; 2], radius: f64) -> Result<Self> {
        let r = radius.clamp(3.0, 200.0);
        match kind {
            DetectorKind::Color => {
                let half = (r * 0.8).max(2.0);
                let x0 = (center[0] - half).round().max(0.0) as u32;
                let y0 = (center[1] - half).round().max(0.0) as u32;
                let side = (2.0 * half).round() as u32;
                let w = side.min(frame.width().saturating_sub(x0));
                let h = side.min(frame.height().saturating_sub(y0));
                let roi = Rect {
                    x: x0,
                    y: y0,
                    width: w,
                    height: h,
                };
                let tracker = ColorTracker::from_selection(
                    frame,
                    Selection::Roi(roi),
                    &ModelOptions::default(),
                    TrackerConfig::default(),
                )?;
                Ok(Self::Color(Box::new(tracker)))
            }
            DetectorKind::Hausdorff => {
                let model = EdgeModel::circle(r as f32, 200)?;
                let config = MatcherConfig {
                    scales: vec![0.8, 0.9, 1.0, 1.1, 1.25],
                    edge_threshold: 160.0,
                    ..MatcherConfig::default()
                };
                Ok(Self::Hausdorff {
                    matcher: Box::new(HausdorffMatcher::new(model, config)?),
                    chroma: mean_chroma(frame, center, 0.6 * r),
                    radius: r,
                    last: Some((center[0], center[1], r)),
                })
            }
        }
    }

    fn detect(&mut self, frame: &RgbImage) -> Result<Option<Seen>> {
        match self {
            Self::Color(t) => {
                let track = t.update(frame)?;
                Ok(track.found.then(|| Seen {
                    x: f64::from(track.center_x),
                    y: f64::from(track.center_y),
                    radius: (track.pixels as f64 / std::f64::consts::PI).sqrt(),
                }))
            }
            Self::Hausdorff {
                matcher,
                chroma,
                radius,
                last,
            } => {
                // Edges of the ball-coloured regions only: the bricks' and the landmarks'
                // outlines (circles among them) are not the target's colour.
                let gate = colour_gate(frame, *chroma);
                let edges = crate::hausdorff::edge_image(&gate, matcher.config().edge_threshold)?;
                // Search three radii around the last sighting (the whole frame once lost):
                // the room's circular landmarks are circles too.
                let window = last.map_or([0, 0, u32::MAX, u32::MAX], |(x, y, r)| {
                    let reach = 3.0 * r + 8.0;
                    [
                        (x - reach).max(0.0) as u32,
                        (y - reach).max(0.0) as u32,
                        (x + reach).max(0.0) as u32 + 1,
                        (y + reach).max(0.0) as u32 + 1,
                    ]
                });
                let m = matcher.locate_edges_in_window(&edges, window);
                let seen = m.found.then(|| Seen {
                    x: f64::from(m.center_x),
                    y: f64::from(m.center_y),
                    radius: *radius * f64::from(m.scale),
                });
                *last = seen.map(|s| (s.x, s.y, s.radius));
                Ok(seen)
            }
        }
    }
}

/// Pixels darker than this (sum of the channels) have no reliable colour.
const GATE_MIN_SUM: f32 = 60.0;
/// Chromaticity distance at which a pixel stops looking like the ball.
const GATE_REACH: f32 = 0.12;

/// A pixel's chromaticity `rgb / (r + g + b)` (`None` when too dark to tell): shading changes
/// the brightness of the ball, not this.
fn chroma_of(p: &image::Rgb<u8>) -> Option<[f32; 3]> {
    let [r, g, b] = p.0.map(f32::from);
    let sum = r + g + b;
    (sum >= GATE_MIN_SUM).then(|| [r / sum, g / sum, b / sum])
}

/// The mean chromaticity of the pixels within `radius` of `center` (a neutral grey when none
/// has a colour).
fn mean_chroma(frame: &RgbImage, center: [f64; 2], radius: f64) -> [f32; 3] {
    let mut acc = [0.0f32; 3];
    let mut n = 0u32;
    let r = radius.max(1.0);
    let (x0, x1) = ((center[0] - r).floor().max(0.0), center[0] + r);
    let (y0, y1) = ((center[1] - r).floor().max(0.0), center[1] + r);
    for y in (y0 as u32)..=(y1.max(0.0) as u32).min(frame.height().saturating_sub(1)) {
        for x in (x0 as u32)..=(x1.max(0.0) as u32).min(frame.width().saturating_sub(1)) {
            let (dx, dy) = (f64::from(x) - center[0], f64::from(y) - center[1]);
            if dx * dx + dy * dy > r * r {
                continue;
            }
            if let Some(c) = chroma_of(frame.get_pixel(x, y)) {
                for (a, v) in acc.iter_mut().zip(c) {
                    *a += v;
                }
                n += 1;
            }
        }
    }
    if n == 0 {
        return [1.0 / 3.0; 3];
    }
    acc.map(|a| a / n as f32)
}

/// 255 where a pixel has the ball's chromaticity, falling to 0 at [`GATE_REACH`] from it.
fn colour_gate(frame: &RgbImage, chroma: [f32; 3]) -> GrayImage {
    GrayImage::from_fn(frame.width(), frame.height(), |x, y| {
        let like = chroma_of(frame.get_pixel(x, y)).map_or(0.0, |c| {
            let d = c
                .iter()
                .zip(chroma)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f32>()
                .sqrt();
            (1.0 - d / GATE_REACH).max(0.0)
        });
        image::Luma([(255.0 * like).round() as u8])
    })
}

/// Paces the loop: simulated time on the emulators, or the wall clock.
#[derive(Debug)]
pub enum Pacer {
    /// Simulated time: the clock jumps to the next step, the wires deliver what came due.
    Simulated {
        /// The clock.
        clock: SimClock,
        /// The camera's wire (pumped each step).
        camera: VirtualWire<CameraSim>,
        /// The robot's wire.
        robot: VirtualWire<P3atSim>,
    },
    /// Real time: sleep to the next step.
    RealTime {
        /// When step 0 began.
        start: Instant,
    },
}

impl Pacer {
    fn now(&self) -> f64 {
        match self {
            Self::Simulated { clock, .. } => clock.now(),
            Self::RealTime { start } => start.elapsed().as_secs_f64(),
        }
    }

    fn wait_until(&self, t: f64) {
        match self {
            Self::Simulated {
                clock,
                camera,
                robot,
            } => {
                clock.advance_to(t);
                camera.pump();
                robot.pump();
            }
            Self::RealTime { start } => {
                let now = start.elapsed().as_secs_f64();
                if t > now {
                    std::thread::sleep(std::time::Duration::from_secs_f64(t - now));
                }
            }
        }
    }
}

/// The emulated robot: the EVI-D30 and the P3-AT state machines on virtual wires in simulated
/// time, in the room of `scene`.
#[derive(Debug)]
pub struct SimulatedRobot {
    /// The head over VISCA.
    pub head: ViscaHead,
    /// The base over ARCOS.
    pub base: SimBase,
    /// The pacer on their clock.
    pub pacer: Pacer,
    /// The robot's wire (its ground truth, for tests).
    pub robot_wire: VirtualWire<P3atSim>,
    /// The camera's wire.
    pub camera_wire: VirtualWire<CameraSim>,
}

impl SimulatedRobot {
    /// Both emulators, connected.
    ///
    /// # Errors
    /// [`Error::Device`] if a handshake fails (a bug, on emulators).
    pub fn new(scene: &SceneConfig) -> Result<Self> {
        let clock = SimClock::new();
        let camera_wire = VirtualWire::new(
            CameraSim::new(CameraConfig::default()),
            clock.clone(),
            "evi-d30",
        );
        let robot_wire = VirtualWire::new(
            P3atSim::new(EmulatorConfig {
                world: scene.world(),
                ..EmulatorConfig::default()
            }),
            clock.clone(),
            "p3at",
        );
        let head = ViscaHead::from_transport(camera_wire.transport())?;
        let base = SimBase::connect(robot_wire.clone())?;
        Ok(Self {
            head,
            base,
            pacer: Pacer::Simulated {
                clock,
                camera: camera_wire.clone(),
                robot: robot_wire.clone(),
            },
            robot_wire,
            camera_wire,
        })
    }
}

/// Runs the loop on the emulators and the rendered room, in simulated time.
///
/// # Errors
/// As [`run_loop`].
pub fn run_simulated(config: &RunConfig, stop: &AtomicBool) -> Result<Run> {
    let mut robot = SimulatedRobot::new(&config.scene)?;
    let mut room = RenderedRoom::new(config)?;
    room.truth = Some((robot.robot_wire.clone(), robot.camera_wire.clone()));
    let world = config.scene.world();
    let body = EmulatorConfig::default().body_radius_mm;
    let wire = robot.robot_wire.clone();
    let collided = move || {
        let t = wire.with_device(|r| r.truth());
        t.stalled || world.clearance(t.x_mm, t.y_mm) < body
    };
    run_loop(
        config,
        &mut robot.head,
        &mut robot.base,
        &mut room,
        &robot.pacer,
        stop,
        &collided,
    )
}

/// Runs the loop on any head, base and frame source.
///
/// The first commands to the devices are a pan-tilt stop and a base stop, before any frame is
/// asked for: the EVI-D30 has no watchdog, so a camera left panning by a client that died is
/// stopped by whichever loop comes next. Every way out — the planned steps, the stop flag, an
/// error (`?` anywhere in the loop), a panic — goes through a [`StopGuard`] that stops both.
///
/// `collided` reports ground-truth contact where it is known (emulators), else return false.
///
/// # Errors
/// Any device, detector or frame-source error, after the head and base were told to stop;
/// [`Error::Interrupted`] never (an interrupted run returns `Ok` with `interrupted` set).
pub fn run_loop(
    config: &RunConfig,
    head: &mut dyn Head,
    base: &mut dyn Base,
    frames: &mut dyn FrameSource,
    pacer: &Pacer,
    stop: &AtomicBool,
    collided: &dyn Fn() -> bool,
) -> Result<Run> {
    let mut guard = StopGuard::new(head, base)?;
    config.validate()?;
    let (head, base) = guard.devices();
    let result = run_steps(config, head, base, frames, pacer, stop, collided);
    // Whatever happened, leave the robot still. A failing stop must not hide the first error.
    let stopped = guard.finish();
    let run = result?;
    stopped?;
    Ok(run)
}

fn run_steps(
    config: &RunConfig,
    head: &mut dyn Head,
    base: &mut dyn Base,
    frames: &mut dyn FrameSource,
    pacer: &Pacer,
    stop: &AtomicBool,
    collided: &dyn Fn() -> bool,
) -> Result<Run> {
    let scenario = config.servo_scenario();
    let mut controller = config.controller.build(&scenario)?;
    controller.reset();
    let dt = scenario.period_s();
    let focal = scenario.focal_px();
    let [cx, cy] = scenario.image_center();
    let mut detector: Option<Detector> = None;
    let mut reference_radius: Option<f64> = None;
    let mut previous_direction: Option<[f64; 2]> = None;
    let mut head_rate = [0.0, 0.0];
    let mut run = Run {
        controller: config.controller.name(),
        motion: config.motion,
        steps: Vec::with_capacity(config.steps() + 1),
        frames: Vec::new(),
        interrupted: false,
    };
    let t0 = pacer.now();
    for k in 0..=config.steps() {
        if stop.load(Ordering::SeqCst) {
            run.interrupted = true;
            break;
        }
        let started = Instant::now();
        let time_s = k as f64 * dt;
        let head_state = head.state()?;
        let base_state = base.state()?;
        let context = FrameContext {
            step: k,
            time_s,
            head: head_state,
            base: base_state,
            head_rate_deg_s: head_rate,
        };
        let Some(frame) = frames.next_frame(&context)? else {
            break;
        };
        let truth = frames.truth_error(&context);
        if detector.is_none() {
            // Start where the operator points the camera: the true ball on emulators, the
            // image centre on hardware; the radius from the truth or a default.
            let (centre, radius) = match (truth, frames.truth_radius_px(&context)) {
                (Some(e), Some(r)) => ([cx + e[0], cy + e[1]], r),
                _ => ([cx, cy], 12.0),
            };
            detector = Some(Detector::new(config.detector, &frame, centre, radius)?);
        }
        let detect_start = Instant::now();
        let seen = match detector.as_mut() {
            Some(d) => d.detect(&frame)?,
            None => None,
        };
        let detect_us = detect_start.elapsed().as_secs_f64() * 1e6;
        // Angles of the target's direction, degrees: pan-like (right) and tilt-like (down), in
        // the room (the base's turn is part of the camera's).
        let mut step = Step {
            step: k,
            time_s,
            head: head_state,
            base: base_state,
            truth_error_x_px: truth.map_or(f64::NAN, |e| e[0]),
            truth_error_y_px: truth.map_or(f64::NAN, |e| e[1]),
            detect_us,
            ..Step::default()
        };
        let (mut pan_cmd, mut tilt_cmd_down) = (0.0, 0.0);
        if let Some(s) = seen {
            let (ex, ey) = (s.x - cx, s.y - cy);
            let direction = [
                head_state.pan_deg - base_state.theta_deg + (ex / focal).atan().to_degrees(),
                -head_state.tilt_deg + (ey / focal).atan().to_degrees(),
            ];
            let deg_per_px = scenario.deg_per_px();
            let velocity = previous_direction.map_or([0.0, 0.0], |p| {
                [
                    (direction[0] - p[0]) / dt / deg_per_px,
                    (direction[1] - p[1]) / dt / deg_per_px,
                ]
            });
            previous_direction = Some(direction);
            let obs = |e: f64, v: f64| Observation {
                error_px: e,
                velocity_px_per_s: v,
                deg_per_px,
                period_s: dt,
            };
            pan_cmd = controller.command(Axis::Pan, &obs(ex, velocity[0]));
            tilt_cmd_down = controller.command(Axis::Tilt, &obs(ey, velocity[1]));
            step.found = true;
            step.target_x = s.x;
            step.target_y = s.y;
            step.error_x_px = ex;
            step.error_y_px = ey;
            step.velocity_x_px_s = velocity[0];
            step.velocity_y_px_s = velocity[1];
            reference_radius.get_or_insert(s.radius);
        } else {
            // Lost: hold the head still rather than chase a stale estimate.
            previous_direction = None;
            step.error_x_px = f64::NAN;
            step.error_y_px = f64::NAN;
        }
        let sent = head.drive(pan_cmd, -tilt_cmd_down)?;
        head_rate = sent;
        step.pan_command_deg_s = pan_cmd;
        step.tilt_command_deg_s = -tilt_cmd_down;
        step.pan_sent_deg_s = sent[0];
        step.tilt_sent_deg_s = sent[1];
        let (v, w) = follow(
            &config.follow,
            &head_state,
            &base_state,
            seen,
            reference_radius,
        );
        base.drive(v, w)?;
        step.base_velocity_mm_s = v;
        step.base_rotation_deg_s = w;
        step.collided = collided();
        if config.gif_every > 0 && k % config.gif_every == 0 {
            run.frames.push(crate::report::annotate(
                &frame,
                &run.steps,
                seen.map(|s| (s.x, s.y, s.radius)),
            ));
        }
        step.step_us = started.elapsed().as_secs_f64() * 1e6;
        run.steps.push(step);
        pacer.wait_until(t0 + (k + 1) as f64 * dt);
    }
    Ok(run)
}

/// The base's velocities: turn toward a pan beyond the threshold, keep the apparent size,
/// never toward a near echo.
fn follow(
    f: &FollowConfig,
    head: &HeadState,
    base: &BaseState,
    seen: Option<Seen>,
    reference_radius: Option<f64>,
) -> (f64, f64) {
    let beyond = head.pan_deg.abs() - f.turn_beyond_deg;
    // Pan right (positive) means the target is clockwise of the heading: turn clockwise
    // (negative rotational velocity).
    let w = if beyond > 0.0 {
        -(f.turn_gain * beyond).min(f.max_turn_deg_s) * head.pan_deg.signum()
    } else {
        0.0
    };
    let mut v = match (seen, reference_radius) {
        (Some(s), Some(r0)) if s.radius > 0.0 => {
            (f.distance_gain_mm_s * (r0 - s.radius) / r0).clamp(-f.max_speed_mm_s, f.max_speed_mm_s)
        }
        _ => 0.0,
    };
    // Small errors of the size estimate are noise: a dead band keeps the base still.
    if v.abs() < 20.0 {
        v = 0.0;
    }
    if v > 0.0
        && base
            .front_clearance_mm
            .is_none_or(|c| c < f.min_clearance_mm)
    {
        v = 0.0;
    }
    if v < 0.0
        && base
            .rear_clearance_mm
            .is_none_or(|c| c < f.min_clearance_mm)
    {
        v = 0.0;
    }
    (v, w)
}

/// A stop flag that Ctrl-C (or anything else) can raise.
pub fn stop_flag() -> Arc<AtomicBool> {
    Arc::new(AtomicBool::new(false))
}

/// Frames from a directory of PNG/JPEG files in name order (a recorded or live-dumped camera
/// sequence); the run ends at the last file.
#[derive(Debug, Clone)]
pub struct FrameDir {
    files: Vec<std::path::PathBuf>,
    next: usize,
}

impl FrameDir {
    /// The image files of `dir`, sorted by name.
    ///
    /// # Errors
    /// [`Error::FrameSource`] when the directory cannot be read or holds no image.
    pub fn open(dir: &std::path::Path) -> Result<Self> {
        let entries = std::fs::read_dir(dir)
            .map_err(|e| Error::FrameSource(format!("cannot read {}: {e}", dir.display())))?;
        let mut files: Vec<_> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                    matches!(e.to_ascii_lowercase().as_str(), "png" | "jpg" | "jpeg")
                })
            })
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(Error::FrameSource(format!(
                "{} holds no .png/.jpg frame",
                dir.display()
            )));
        }
        Ok(Self { files, next: 0 })
    }
}

impl FrameSource for FrameDir {
    fn next_frame(&mut self, _c: &FrameContext) -> Result<Option<RgbImage>> {
        let Some(path) = self.files.get(self.next) else {
            return Ok(None);
        };
        self.next += 1;
        let img = image::open(path)
            .map_err(|e| Error::FrameSource(format!("cannot decode {}: {e}", path.display())))?;
        Ok(Some(img.to_rgb8()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every motion, over a minute, keeps the ball in the room (not sunk into the floor, as the
    /// ramp was from 17 s on, lost at 25.75 s) and in the motion's direction from the start.
    #[test]
    fn the_ball_stays_above_the_floor_in_the_motions_direction() {
        for motion in Motion::ALL {
            let config = RunConfig {
                motion,
                ..RunConfig::default()
            };
            let s = config.servo_scenario();
            let c = &config.scene;
            for p in s.trajectory(motion) {
                let b = ball_position(&config, p);
                assert!(b[2] >= c.ball_radius_mm - 1e-6, "{motion}: {p:?} -> {b:?}");
                assert!(b[2] <= c.wall_height_mm - c.ball_radius_mm + 1e-6);
                let d = [b[0], b[1], b[2] - c.camera_height_mm];
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                assert!(r <= config.ball_distance_mm + 1e-6);
                let az = (-d[1]).atan2(d[0]).to_degrees();
                let el = (-d[2] / r).asin().to_degrees();
                assert!((az - s.angle_deg(p[0])).abs() < 1e-9, "{motion}: {p:?}");
                assert!((el - s.angle_deg(p[1])).abs() < 1e-9, "{motion}: {p:?}");
            }
        }
    }
}
