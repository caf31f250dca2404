//! The controllers of Table 3 behind one trait: Case I's proportional law, the fuzzy controller
//! of Cases II–IV (and of the beyond-paper rows), and a PID baseline.

use crate::paper;
use crate::plant::Plant;
use crate::scenario::{Axis, Scenario};
use crate::Error;
use fuzzy::{Engine, State};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// What the controller sees on one axis at one loop sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Image error, pixels: the target's measured image position minus the image centre
    /// ((W − 1)/2, (H − 1)/2). Positive = right of (x) or below (y) the centre.
    pub error_px: f64,
    /// Estimated velocity of the target itself (not of its image), pixels per second at the
    /// image centre's scale: the change of (camera angle + measured image angle) over the last
    /// period. 0 on the first sample (no earlier image).
    pub velocity_px_per_s: f64,
    /// Degrees per pixel at the image centre (for controllers that command angles).
    pub deg_per_px: f64,
    /// The loop period, s.
    pub period_s: f64,
}

/// A visual servo controller: image error and target velocity in, camera speed out, per axis.
///
/// One controller serves both axes (the paper's multiplexing, Fig. 13): the loop calls
/// [`Controller::command`] for pan, then tilt, every sample. The command is an angular speed in
/// °/s that moves the optical axis toward +x (pan right) or +y (down the image): a robot loop
/// sends the tilt command to VISCA with its sign flipped (VISCA's positive tilt is up).
/// Controllers with memory (an integrator) keep one state per axis and clear it in
/// [`Controller::reset`].
pub trait Controller: Send {
    /// Forgets everything learned from earlier samples (call before a new run).
    fn reset(&mut self);
    /// The speed command for `axis`, °/s (before the head's limits; a NaN input commands 0).
    fn command(&mut self, axis: Axis, observation: &Observation) -> f64;
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn reset(&mut self) {
        (**self).reset();
    }
    fn command(&mut self, axis: Axis, observation: &Observation) -> f64 {
        (**self).command(axis, observation)
    }
}

impl<C: Controller + ?Sized> Controller for &mut C {
    fn reset(&mut self) {
        (**self).reset();
    }
    fn command(&mut self, axis: Axis, observation: &Observation) -> f64 {
        (**self).command(axis, observation)
    }
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

/// Case I: Corke's proportional visual servo, the camera turning by `k` of the measured angular
/// error per loop period: ω = k · e · (°/px) / Δt.
///
/// In discrete time the loop is the integrator z⁻¹/(z − 1) closed by k, pole 1 − k: k = 0.15
/// (the paper's "common value") leaves 85 % of a step's error after each period and a ramp's
/// error at v·Δt/k.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Proportional {
    /// The gain k (dimensionless: fraction of the error corrected per period), ≥ 0.
    pub k: f64,
}

impl Proportional {
    /// The paper's gain, K = 0.15.
    pub const PAPER_K: f64 = 0.15;

    /// A proportional controller of gain `k`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `k` is negative or not finite.
    pub fn new(k: f64) -> Result<Self, Error> {
        check_gain("k", k)?;
        Ok(Self { k })
    }

    /// Case I: K = 0.15.
    pub fn paper() -> Self {
        Self { k: Self::PAPER_K }
    }
}

impl Controller for Proportional {
    fn reset(&mut self) {}
    fn command(&mut self, _axis: Axis, o: &Observation) -> f64 {
        finite_or_zero(self.k * o.error_px * o.deg_per_px / o.period_s)
    }
}

fn check_gain(name: &'static str, g: f64) -> Result<(), Error> {
    if !(g.is_finite() && g >= 0.0) {
        return Err(Error::invalid(
            name,
            format!("a gain must be finite and >= 0, got {g}"),
        ));
    }
    Ok(())
}

/// A PID baseline with velocity feed-forward, in the proportional controller's units: per
/// period the camera turns by `kp·e + ki·Σe + kd·Δe` pixels' worth of angle, plus `kff` times
/// the target's estimated velocity. (The beyond-paper row a control engineer would tune.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pid {
    /// Proportional gain (fraction of the error per period), ≥ 0.
    pub kp: f64,
    /// Integral gain (fraction of the summed error per period), ≥ 0.
    pub ki: f64,
    /// Derivative gain (fraction of the error's change per period), ≥ 0.
    pub kd: f64,
    /// Feed-forward gain on the target's estimated velocity, ≥ 0.
    pub kff: f64,
    #[serde(skip)]
    memory: [PidMemory; 2],
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct PidMemory {
    sum: f64,
    previous: Option<f64>,
}

impl Pid {
    /// A PID controller.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite gain.
    pub fn new(kp: f64, ki: f64, kd: f64, kff: f64) -> Result<Self, Error> {
        for (n, g) in [("kp", kp), ("ki", ki), ("kd", kd), ("kff", kff)] {
            check_gain(n, g)?;
        }
        Ok(Self {
            kp,
            ki,
            kd,
            kff,
            memory: [PidMemory::default(); 2],
        })
    }
}

impl Controller for Pid {
    fn reset(&mut self) {
        self.memory = [PidMemory::default(); 2];
    }
    fn command(&mut self, axis: Axis, o: &Observation) -> f64 {
        let e = o.error_px;
        if !e.is_finite() {
            return 0.0;
        }
        let m = &mut self.memory[axis.index()];
        m.sum += e;
        let de = m.previous.map_or(0.0, |p| e - p);
        m.previous = Some(e);
        let px = self.kp * e + self.ki * m.sum + self.kd * de;
        finite_or_zero(
            px * o.deg_per_px / o.period_s + self.kff * o.velocity_px_per_s * o.deg_per_px,
        )
    }
}

/// The scaling gains of the paper's database adaptation (§4.4, Case IV): one per input, one for
/// the output. The fuzzy controller sees `error · gain.error` and `speed · gain.velocity` and
/// its correction is multiplied by `gain.output`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    /// Scale of the error input, ≥ 0.
    pub error: f64,
    /// Scale of the velocity input, ≥ 0.
    pub velocity: f64,
    /// Scale of the output correction, ≥ 0.
    pub output: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Self::UNIT
    }
}

impl Gains {
    /// Unit gains: the controller as designed.
    pub const UNIT: Gains = Gains {
        error: 1.0,
        velocity: 1.0,
        output: 1.0,
    };

    /// Checks every gain is finite and ≥ 0.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad gain.
    pub fn validate(&self) -> Result<(), Error> {
        check_gain("gains.error", self.error)?;
        check_gain("gains.velocity", self.velocity)?;
        check_gain("gains.output", self.output)
    }
}

/// The tunable feed-forward of the beyond-paper predictive row (the Table 3 cases have none:
/// their feed-forward is the velocity estimate itself, gain 1).
///
/// Per axis and sample, with v̂ the target's estimated angular velocity (°/s) and C the scaled
/// fuzzy correction, the fuzzy controller's command u₀ = v̂ + C becomes
///
/// ```text
/// v̄  = σ · v̄_prev + (1 − σ) · v̂                   (v̄ = v̂ on the first sample of a run)
/// u₀' = u₀ − v̂ + v̄                                σ = velocity_smoothing
/// u₁ = u₀' + velocity_lead · (v̄ − v̄_prev)         (0 on the first sample of a run)
/// u₂ = u₁ + ι · Σ clamp(e, ±1 px) · δ / Δt          ι = error_integral, δ = °/px
/// u  = (1 − κ) · u₂ + κ · (u₂ Δt − coast) / t_u     κ = plant_compensation
/// ```
///
/// * The **error integral** ι ∈ [0, 1) adds integral action on small errors: the sum runs over
///   the run's samples so far (this one included), each measured error clamped to ±1 px
///   ([`Feedforward::INTEGRAL_LIMIT_PX`]), in units where ι = 1 would turn the camera by the
///   whole sum in one period. A smoothed velocity estimate lags a target whose angular speed
///   changes (a ramp in pixels is not one in degrees); the integral reduces that offset where a
///   lead would amplify noise. The clamp keeps a step's first errors (tens of pixels) from
///   winding it up: the fuzzy law handles large errors, the integral the last fraction of a
///   pixel.
/// * The **velocity smoothing** σ ∈ [0, 1) replaces the raw velocity estimate in the command
///   (and in the lead) by its first-order low-pass v̄. The estimate is a difference of two
///   measured positions over one period, so measurement noise of σₙ px enters it as
///   √2·σₙ/Δt px/s: the raw feed-forward turns the camera by that noise every period, and the
///   lead (a second difference) amplifies it further. v̄ follows a target at constant angular
///   speed exactly (it starts at v̂); a ramp in pixels is not one in degrees, and there v̄ lags
///   (a larger steady-state error, which a lead or the integral takes back). σ = 0 is the raw
///   estimate.
/// * The **velocity lead** extrapolates the estimate: v̂ is the target's mean speed over the
///   last period, the camera needs it over the next one; lead 1 is the linear extrapolation by
///   one period. It is zero for a target at constant angular speed (and on the step, where v̂ is
///   0 throughout), so it adds no steady-state error of its own.
/// * The **plant compensation** reads u₁ as the mean speed wanted over the next period (an
///   angle u₁·Δt to turn) and commands the speed that turns the camera by that angle under the
///   camera model of eq. 24: `coast` is what the camera turns anyway from its modelled speed
///   (t_w·ω̂, plus a delayed command falling due), t_u the angle per °/s held a period
///   ([`Plant::command_gain_deg`]). The model is a copy of the scenario's plant driven by the
///   controller's own commands (so it knows the speed limits and end stops). With a = 1 a
///   steady speed u₁ maps to itself (t_u + t_w = Δt): in steady state the compensation changes
///   nothing, it removes the camera's lag in transients (the first period of a ramp, the coast
///   after a step's first push). κ = 0 is the fuzzy controller as designed; κ = 1 the model's
///   own law. It is exact for a transport delay of 0 (the documented scenario); with a delay it
///   still accounts for the coast and the command falling due, not for the later ones.
///
/// κ and ℓ are ≥ 0 and finite, σ in [0, 1); the zero feed-forward ([`Feedforward::NONE`])
/// leaves the controller as designed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Feedforward {
    /// κ: the weight of the camera-model command, ≥ 0 (0: none, 1: the model's law).
    pub plant_compensation: f64,
    /// ℓ: the command added per °/s of change of the velocity estimate since the last sample, ≥ 0.
    pub velocity_lead: f64,
    /// σ: the weight of the previous smoothed velocity in the low-pass of the velocity
    /// estimate, in [0, 1) (0: the raw estimate). Absent from files saved before it existed,
    /// which read as 0.
    #[serde(default)]
    pub velocity_smoothing: f64,
    /// ι: the integral action on the clamped error, in [0, 1) (0: none). Absent from files
    /// saved before it existed, which read as 0.
    #[serde(default)]
    pub error_integral: f64,
}

impl Feedforward {
    /// No lead, no compensation: the paper's prediction step alone (Cases II–IV).
    pub const NONE: Feedforward = Feedforward {
        plant_compensation: 0.0,
        velocity_lead: 0.0,
        velocity_smoothing: 0.0,
        error_integral: 0.0,
    };

    /// The camera model's own law with a one-period linear extrapolation of the velocity
    /// (κ = 1, ℓ = 1): the values the model states, before any tuning.
    pub const MODEL: Feedforward = Feedforward {
        plant_compensation: 1.0,
        velocity_lead: 1.0,
        velocity_smoothing: 0.0,
        error_integral: 0.0,
    };

    /// The error the integral sums is clamped to ±this, pixels.
    pub const INTEGRAL_LIMIT_PX: f64 = 1.0;

    /// Checks κ and ℓ are finite and ≥ 0, σ and ι in [0, 1).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad one.
    pub fn validate(&self) -> Result<(), Error> {
        check_gain("feedforward.plant_compensation", self.plant_compensation)?;
        check_gain("feedforward.velocity_lead", self.velocity_lead)?;
        for (name, x) in [
            ("feedforward.velocity_smoothing", self.velocity_smoothing),
            ("feedforward.error_integral", self.error_integral),
        ] {
            if !(0.0..1.0).contains(&x) {
                return Err(Error::invalid(name, format!("must be in [0, 1), got {x}")));
            }
        }
        Ok(())
    }
}

/// The camera model a feed-forward needs: the scenario's plant and loop (everything
/// [`Plant::new`] reads), so a saved controller carries it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct CameraModel {
    loop_rate_hz: f64,
    plant_time_constant_s: f64,
    plant_inertia: f64,
    delay_periods: u32,
    quantise_speed: bool,
}

impl CameraModel {
    fn of(s: &Scenario) -> Self {
        Self {
            loop_rate_hz: s.loop_rate_hz,
            plant_time_constant_s: s.plant_time_constant_s,
            plant_inertia: s.plant_inertia,
            delay_periods: s.delay_periods,
            quantise_speed: s.quantise_speed,
        }
    }

    fn scenario(&self) -> Scenario {
        Scenario {
            loop_rate_hz: self.loop_rate_hz,
            plant_time_constant_s: self.plant_time_constant_s,
            plant_inertia: self.plant_inertia,
            delay_periods: self.delay_periods,
            quantise_speed: self.quantise_speed,
            ..Scenario::default()
        }
    }
}

/// What the FLL comment line carrying a feed-forward holds (JSON after [`FEEDFORWARD_TAG`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SavedFeedforward {
    feedforward: Feedforward,
    camera: CameraModel,
}

/// The FLL comment that carries a controller's feed-forward: `# geno-fuzzy feedforward: {JSON}`
/// (FLL readers skip comments; [`FuzzyController::from_fll`] takes it back).
pub const FEEDFORWARD_TAG: &str = "# geno-fuzzy feedforward:";

/// A feed-forward with its camera model and per-axis memory.
#[derive(Debug, Clone)]
struct Predictor {
    feedforward: Feedforward,
    camera: CameraModel,
    /// The models at rest (what [`Controller::reset`] returns to).
    rest: [Plant; 2],
    model: [Plant; 2],
    /// The smoothed velocity v̄ of the axis's last sample (`None` before a run's first).
    previous_velocity: [Option<f64>; 2],
    /// Σ clamp(e, ±limit) · δ over the run's samples so far, degrees.
    integral_deg: [f64; 2],
}

impl Predictor {
    fn new(feedforward: Feedforward, camera: CameraModel) -> Result<Self, Error> {
        feedforward.validate()?;
        let s = camera.scenario();
        s.validate()?;
        let rest = [Plant::new(&s, Axis::Pan), Plant::new(&s, Axis::Tilt)];
        Ok(Self {
            feedforward,
            camera,
            model: rest.clone(),
            rest,
            previous_velocity: [None; 2],
            integral_deg: [0.0; 2],
        })
    }

    fn reset(&mut self) {
        self.model.clone_from(&self.rest);
        self.previous_velocity = [None; 2];
        self.integral_deg = [0.0; 2];
    }

    /// The command for `axis` from the fuzzy command `u0`, the velocity estimate `v` (°/s) and
    /// the measured error `error_deg` (degrees); advances the axis's model by the command as the
    /// head will apply it.
    fn command(&mut self, axis: Axis, u0: f64, v: f64, error_deg: [f64; 2]) -> f64 {
        let i = axis.index();
        let f = self.feedforward;
        let previous = self.previous_velocity[i];
        let smoothed = previous.map_or(v, |p| {
            f.velocity_smoothing * p + (1.0 - f.velocity_smoothing) * v
        });
        let lead = previous.map_or(0.0, |p| f.velocity_lead * (smoothed - p));
        self.previous_velocity[i] = Some(smoothed);
        // σ = 0 leaves u₀ as it is (not u₀ − v̂ + v̂, which can round differently)
        let u0 = if f.velocity_smoothing == 0.0 {
            u0
        } else {
            u0 - v + smoothed
        };
        let mut u1 = u0 + lead;
        if f.error_integral > 0.0 {
            let [e, limit] = error_deg;
            self.integral_deg[i] = finite_or_zero(self.integral_deg[i] + e.clamp(-limit, limit));
            u1 += f.error_integral * self.integral_deg[i] * self.camera.loop_rate_hz;
        }
        let model = &mut self.model[i];
        let u = if f.plant_compensation == 0.0 {
            u1
        } else {
            let dt = self.camera.loop_rate_hz.recip();
            let exact = (u1 * dt - model.coast_deg()) / model.command_gain_deg();
            (1.0 - f.plant_compensation) * u1 + f.plant_compensation * exact
        };
        let u = finite_or_zero(u);
        model.step(u);
        u
    }
}

/// A BIOFAM (decision table) over the paper's variables: `cells[i][j]` is the index (into
/// [`OUTPUT_LABELS`]) of the correction concluded when Error is its i-th term (NL … PL) and
/// Velocity its j-th (ZE SM ME LA).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RuleTable {
    /// Consequent label indices, rows Error NL…PL, columns Velocity ZE…LA.
    pub cells: [[u8; 4]; 7],
}

/// The Error labels (rows of the BIOFAM).
pub const ERROR_LABELS: [&str; 7] = ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"];
/// The Velocity labels (columns of the BIOFAM).
pub const VELOCITY_LABELS: [&str; 4] = ["ZE", "SM", "ME", "LA"];
/// The Correction labels (the consequents).
pub const OUTPUT_LABELS: [&str; 7] = ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"];

impl RuleTable {
    /// Number of genes of the Pittsburgh chromosome (Fig. 15): one per cell.
    pub const GENES: usize = 28;
    /// Number of genes of an odd-symmetric table ([`RuleTable::from_odd_genes`]): rows NL NM NS.
    pub const ODD_GENES: usize = 12;

    /// The paper's Table 2, **as printed** (it never concludes NM or PM, and its NS row answers
    /// NL at ME where the NM row answers NS: neither symmetric in its rows nor monotone).
    pub fn paper() -> Self {
        // Written out from the paper rather than copied from fuzzy::examples.
        Self::from_labels(&[
            ["NS", "NL", "NL", "NL"],
            ["NS", "NS", "NS", "NL"],
            ["NS", "NS", "NL", "NL"],
            ["ZE", "ZE", "ZE", "ZE"],
            ["PS", "PS", "PL", "PL"],
            ["PS", "PS", "PS", "PL"],
            ["PS", "PL", "PL", "PL"],
        ])
        .unwrap_or(Self { cells: [[3; 4]; 7] })
    }

    /// A table from labels, rows NL…PL, columns ZE…LA.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a table that is not 7 rows of 4 labels, or a label not
    /// in [`OUTPUT_LABELS`].
    pub fn from_labels<R: AsRef<[S]>, S: AsRef<str>>(table: &[R]) -> Result<Self, Error> {
        if table.len() != 7 {
            return Err(Error::invalid(
                "rules",
                format!("a BIOFAM has 7 rows (Error NL…PL), got {}", table.len()),
            ));
        }
        let mut cells = [[0u8; 4]; 7];
        for (i, row) in table.iter().enumerate() {
            let row = row.as_ref();
            if row.len() != 4 {
                return Err(Error::invalid(
                    "rules",
                    format!(
                        "BIOFAM row {} ({}) has {} cells, expected 4 (Velocity ZE SM ME LA)",
                        i + 1,
                        ERROR_LABELS[i],
                        row.len()
                    ),
                ));
            }
            for (j, label) in row.iter().enumerate() {
                let label = label.as_ref().trim();
                let k = OUTPUT_LABELS
                    .iter()
                    .position(|l| l.eq_ignore_ascii_case(label))
                    .ok_or_else(|| {
                        Error::invalid(
                            "rules",
                            format!(
                                "unknown label '{label}' at ({}, {}): expected one of {}",
                                ERROR_LABELS[i],
                                VELOCITY_LABELS[j],
                                OUTPUT_LABELS.join(" ")
                            ),
                        )
                    })?;
                cells[i][j] = k as u8;
            }
        }
        Ok(Self { cells })
    }

    /// A table from its chromosome: 28 consequent indices in [0, 6], rows scanned left to right
    /// from BIOFAM position (1, 1) and linked together (Fig. 15).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a wrong length or an index ≥ 7.
    pub fn from_genes(genes: &[u32]) -> Result<Self, Error> {
        if genes.len() != Self::GENES {
            return Err(Error::invalid(
                "rules",
                format!("a rule chromosome has 28 genes, got {}", genes.len()),
            ));
        }
        let mut cells = [[0u8; 4]; 7];
        for (k, &g) in genes.iter().enumerate() {
            if g >= 7 {
                return Err(Error::invalid(
                    "rules",
                    format!("gene {k} is {g}: a consequent index lies in [0, 6]"),
                ));
            }
            cells[k / 4][k % 4] = g as u8;
        }
        Ok(Self { cells })
    }

    /// The chromosome of this table (the inverse of [`RuleTable::from_genes`]).
    pub fn genes(&self) -> [u32; 28] {
        let mut g = [0u32; 28];
        for (k, v) in g.iter_mut().enumerate() {
            *v = u32::from(self.cells[k / 4][k % 4]);
        }
        g
    }

    /// An odd-symmetric table from its 12 genes: rows NL, NM, NS (consequent indices in [0, 6],
    /// scanned as in [`RuleTable::from_genes`]); the ZE row concludes ZE and rows PS, PM, PL mirror
    /// NS, NM, NL (index 6 − c). Such a table commands the same correction, negated, for a
    /// negated error: it has no preferred direction (Table 2 is one).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a wrong length or an index ≥ 7.
    pub fn from_odd_genes(genes: &[u32]) -> Result<Self, Error> {
        if genes.len() != Self::ODD_GENES {
            return Err(Error::invalid(
                "rules",
                format!(
                    "an odd-symmetric rule chromosome has 12 genes (rows NL NM NS), got {}",
                    genes.len()
                ),
            ));
        }
        if let Some(k) = genes.iter().position(|&g| g >= 7) {
            return Err(Error::invalid(
                "rules",
                format!(
                    "gene {k} is {}: a consequent index lies in [0, 6]",
                    genes[k]
                ),
            ));
        }
        // the ZE row (genes 12..16) stays ZE (index 3); row i ↦ row 6 − i, same column
        let mut full = [3u32; Self::GENES];
        full[..Self::ODD_GENES].copy_from_slice(genes);
        for (k, &g) in genes.iter().enumerate() {
            full[(6 - k / 4) * 4 + k % 4] = 6 - g;
        }
        Self::from_genes(&full)
    }

    /// Genes of an odd-symmetric chromosome: the first three rows (NL, NM, NS) of this table.
    /// [`RuleTable::from_odd_genes`] of them is this table when [`RuleTable::is_odd`].
    pub fn odd_genes(&self) -> [u32; 12] {
        let mut g = [0u32; 12];
        g.copy_from_slice(&self.genes()[..Self::ODD_GENES]);
        g
    }

    /// Whether the table is odd-symmetric: ZE row all ZE, row 6 − i the mirror of row i.
    pub fn is_odd(&self) -> bool {
        (0..7).all(|i| (0..4).all(|j| self.cells[i][j] + self.cells[6 - i][j] == 6))
    }

    /// The table as labels.
    pub fn labels(&self) -> [[&'static str; 4]; 7] {
        let mut out = [[""; 4]; 7];
        for (i, row) in self.cells.iter().enumerate() {
            for (j, &c) in row.iter().enumerate() {
                out[i][j] = OUTPUT_LABELS[usize::from(c).min(6)];
            }
        }
        out
    }
}

impl std::fmt::Display for RuleTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "Error\\Velocity  {}", VELOCITY_LABELS.join("  "))?;
        for (i, row) in self.labels().iter().enumerate() {
            writeln!(f, "{:<15} {}", ERROR_LABELS[i], row.join("  "))?;
        }
        Ok(())
    }
}

/// The fuzzy visual servo controller (Cases II–IV): a two-input engine (Error in pixels, the
/// target's speed in pixels per frame) whose output is a **velocity correction** in °/s, added
/// to the target's estimated angular velocity: ω = v̂ + gain.output · F(gain.error · e,
/// gain.velocity · |v̂| Δt).
///
/// The feed-forward is the paper's "prediction step" (§4.5, Case II: the fuzzy controller's
/// near-zero ramp error "can be explained by the fact that we have some prediction step because
/// object velocity is an input"): the rules correct the remaining error while the estimated
/// target velocity carries the camera along.
#[derive(Debug)]
pub struct FuzzyController {
    engine: Arc<Engine>,
    state: State,
    gains: Gains,
    rules: Option<RuleTable>,
    predictor: Option<Box<Predictor>>,
}

impl Clone for FuzzyController {
    fn clone(&self) -> Self {
        Self {
            engine: Arc::clone(&self.engine),
            state: self.engine.state(),
            gains: self.gains,
            rules: self.rules,
            predictor: self.predictor.clone(),
        }
    }
}

impl FuzzyController {
    /// Case II: the hand-tuned controller, Table 2 as printed, unit gains, its Error universe
    /// following the scenario's image.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an invalid scenario.
    pub fn paper(scenario: &Scenario) -> Result<Self, Error> {
        Self::with_rules(scenario, &RuleTable::paper(), Gains::UNIT)
    }

    /// The paper's variables (Fig. 16 as chosen in the crate docs) with `rules` and `gains`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an invalid scenario or gains.
    pub fn with_rules(scenario: &Scenario, rules: &RuleTable, gains: Gains) -> Result<Self, Error> {
        scenario.validate()?;
        gains.validate()?;
        let engine = paper::engine(scenario, rules)?;
        let state = engine.state();
        Ok(Self {
            engine: Arc::new(engine),
            state,
            gains,
            rules: Some(*rules),
            predictor: None,
        })
    }

    /// A controller from any engine with two inputs (error px, speed px/frame) and one output
    /// (correction °/s).
    ///
    /// # Errors
    /// [`Error::NotAController`] for another shape, [`Error::InvalidParameter`] for bad gains.
    pub fn from_engine(engine: Engine, gains: Gains) -> Result<Self, Error> {
        gains.validate()?;
        if engine.inputs().len() != 2 || engine.outputs().len() != 1 {
            return Err(Error::NotAController(format!(
                "engine '{}' has {} inputs and {} outputs; a servo controller has 2 inputs \
                 (error px, speed px/frame) and 1 output (correction °/s)",
                engine.name(),
                engine.inputs().len(),
                engine.outputs().len()
            )));
        }
        if engine.rule_count() == 0 {
            return Err(Error::NotAController(format!(
                "engine '{}' has no rules",
                engine.name()
            )));
        }
        let rules = paper::recognise(&engine);
        let state = engine.state();
        Ok(Self {
            engine: Arc::new(engine),
            state,
            gains,
            rules,
            predictor: None,
        })
    }

    /// Reads a controller saved by [`FuzzyController::to_fll`] (or any two-input FLL
    /// controller); the gains are those baked into its terms, so they load as unit gains. A
    /// [`FEEDFORWARD_TAG`] comment line, if present, gives back the feed-forward and its camera
    /// model.
    ///
    /// # Errors
    /// [`Error::Fuzzy`] for unreadable FLL, [`Error::NotAController`] for another shape,
    /// [`Error::InvalidParameter`] for a feed-forward comment that does not parse or is out of
    /// range.
    pub fn from_fll(text: &str) -> Result<Self, Error> {
        let mut c = Self::from_engine(Engine::from_fll(text)?, Gains::UNIT)?;
        let mut saved = None;
        for line in text.lines() {
            if let Some(json) = line.trim_start().strip_prefix(FEEDFORWARD_TAG) {
                if saved.is_some() {
                    return Err(Error::invalid(
                        "feedforward",
                        "more than one feed-forward comment",
                    ));
                }
                let s: SavedFeedforward = serde_json::from_str(json.trim()).map_err(|e| {
                    Error::invalid(
                        "feedforward",
                        format!("unreadable feed-forward comment: {e}"),
                    )
                })?;
                saved = Some(s);
            }
        }
        if let Some(s) = saved {
            c.predictor = Some(Box::new(Predictor::new(s.feedforward, s.camera)?));
        }
        Ok(c)
    }

    /// The controller as FLL text a user can read and reuse: the gains are baked into the
    /// variables (an input gain g divides the input's terms and range by g, the output gain
    /// multiplies the correction's), so the file evaluates as this controller with unit gains.
    /// A feed-forward (not a fuzzy construct) is written as one [`FEEDFORWARD_TAG`] comment line
    /// of JSON — its two parameters and the camera model (loop rate, T, a, delay, speed
    /// quantisation) — ahead of the engine; numbers are written to round-trip exactly.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a zero gain (no finite term shape has that effect), or
    /// [`Error::NotAController`] for a term shape that cannot be scaled.
    pub fn to_fll(&self) -> Result<String, Error> {
        let fll = paper::bake(&self.engine, self.gains)?.to_fll();
        let Some(p) = &self.predictor else {
            return Ok(fll);
        };
        let saved = SavedFeedforward {
            feedforward: p.feedforward,
            camera: p.camera,
        };
        // Plain finite numbers and a bool: serialising cannot fail.
        let json = serde_json::to_string(&saved).unwrap_or_default();
        Ok(format!(
            "# The camera speed is the fuzzy command passed through this feed-forward \
             (geno_fuzzy::Feedforward):\n{FEEDFORWARD_TAG} {json}\n{fll}"
        ))
    }

    /// The same controller with a feed-forward over the camera model of `scenario`
    /// ([`Feedforward`]); [`Feedforward::NONE`] removes it.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad feed-forward or scenario.
    pub fn with_feedforward(
        &self,
        scenario: &Scenario,
        feedforward: Feedforward,
    ) -> Result<Self, Error> {
        feedforward.validate()?;
        scenario.validate()?;
        let mut c = self.clone();
        c.predictor = if feedforward == Feedforward::NONE {
            None
        } else {
            Some(Box::new(Predictor::new(
                feedforward,
                CameraModel::of(scenario),
            )?))
        };
        Ok(c)
    }

    /// The feed-forward ([`Feedforward::NONE`] for the Table 3 cases).
    pub fn feedforward(&self) -> Feedforward {
        self.predictor
            .as_ref()
            .map_or(Feedforward::NONE, |p| p.feedforward)
    }

    /// A controller of a paper engine built for `rules` (no checks: the tuners' fast path).
    pub(crate) fn from_parts(engine: Arc<Engine>, gains: Gains, rules: RuleTable) -> Self {
        let state = engine.state();
        Self {
            engine,
            state,
            gains,
            rules: Some(rules),
            predictor: None,
        }
    }

    /// The gains.
    pub fn gains(&self) -> Gains {
        self.gains
    }

    /// The BIOFAM, when the engine has the paper's variables.
    pub fn rules(&self) -> Option<&RuleTable> {
        self.rules.as_ref()
    }

    /// The engine.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The same controller with other gains.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for bad gains.
    pub fn with_gains(&self, gains: Gains) -> Result<Self, Error> {
        gains.validate()?;
        let mut c = self.clone();
        c.gains = gains;
        Ok(c)
    }

    /// The correction F(e, speed) of the engine alone, °/s, unscaled (0 when no rule fires or
    /// for a NaN input).
    pub fn correction(&mut self, error_px: f64, speed_px_per_frame: f64) -> f64 {
        match self
            .engine
            .evaluate(&[error_px, speed_px_per_frame], &mut self.state)
        {
            Ok(ev) => finite_or_zero(ev.outputs[0]),
            Err(_) => 0.0,
        }
    }
}

impl Controller for FuzzyController {
    fn reset(&mut self) {
        self.state.reset();
        if let Some(p) = &mut self.predictor {
            p.reset();
        }
    }
    fn command(&mut self, axis: Axis, o: &Observation) -> f64 {
        let g = self.gains;
        let speed = (o.velocity_px_per_s * o.period_s).abs();
        let correction = self.correction(g.error * o.error_px, g.velocity * speed);
        let v = finite_or_zero(o.velocity_px_per_s * o.deg_per_px);
        let u0 = finite_or_zero(o.velocity_px_per_s * o.deg_per_px + g.output * correction);
        match &mut self.predictor {
            None => u0,
            Some(p) => {
                let limit = Feedforward::INTEGRAL_LIMIT_PX * o.deg_per_px;
                let e = finite_or_zero(o.error_px * o.deg_per_px);
                p.command(axis, u0, v, [e, limit])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(e: f64, v: f64) -> Observation {
        Observation {
            error_px: e,
            velocity_px_per_s: v,
            deg_per_px: 0.2,
            period_s: 0.25,
        }
    }

    #[test]
    fn table_2_as_printed() {
        // The paper's Table 2, cell by cell (rows Error NL…PL, columns Velocity ZE SM ME LA).
        let printed = [
            "NS NL NL NL",
            "NS NS NS NL",
            "NS NS NL NL",
            "ZE ZE ZE ZE",
            "PS PS PL PL",
            "PS PS PS PL",
            "PS PL PL PL",
        ];
        let t = RuleTable::paper();
        for (i, row) in printed.iter().enumerate() {
            let want: Vec<&str> = row.split(' ').collect();
            assert_eq!(t.labels()[i].to_vec(), want, "row {}", ERROR_LABELS[i]);
        }
        // it never concludes NM or PM
        assert!(t.cells.iter().flatten().all(|&c| c != 1 && c != 5));
        assert_eq!(RuleTable::from_genes(&t.genes()).unwrap(), t);
        // as printed it is odd-symmetric: PL mirrors NL, PM NM, PS NS, ZE concludes ZE
        assert!(t.is_odd());
        assert_eq!(RuleTable::from_odd_genes(&t.odd_genes()).unwrap(), t);
    }

    #[test]
    fn odd_genes_mirror_the_negative_rows() {
        let genes = [0, 1, 2, 3, 4, 5, 6, 0, 1, 2, 3, 4];
        let t = RuleTable::from_odd_genes(&genes).unwrap();
        assert!(t.is_odd());
        assert_eq!(t.labels()[3], ["ZE"; 4]);
        assert_eq!(t.labels()[6], ["PL", "PM", "PS", "ZE"]);
        assert_eq!(t.labels()[4], ["PM", "PS", "ZE", "NS"]);
        assert!(RuleTable::from_odd_genes(&[0; 11]).is_err());
        assert!(RuleTable::from_odd_genes(&[7; 12]).is_err());
        let mut lopsided = RuleTable::paper();
        lopsided.cells[4][0] = 6;
        assert!(!lopsided.is_odd());
    }

    #[test]
    fn bad_biofams_are_errors() {
        assert!(RuleTable::from_labels(&[["ZE"; 4]; 6]).is_err());
        assert!(RuleTable::from_labels(&[["ZE"; 3]; 7]).is_err());
        let mut t = [["ZE"; 4]; 7];
        t[2][1] = "XX";
        let e = RuleTable::from_labels(&t).unwrap_err().to_string();
        assert!(e.contains("XX"), "{e}");
        assert!(RuleTable::from_genes(&[7; 28]).is_err());
        assert!(RuleTable::from_genes(&[0; 27]).is_err());
    }

    #[test]
    fn gains_are_checked() {
        assert!(Proportional::new(-0.1).is_err());
        assert!(Proportional::new(f64::NAN).is_err());
        assert!(Pid::new(0.1, f64::INFINITY, 0.0, 0.0).is_err());
        let s = Scenario::default();
        let g = Gains {
            error: f64::NAN,
            ..Gains::UNIT
        };
        assert!(FuzzyController::with_rules(&s, &RuleTable::paper(), g).is_err());
    }

    #[test]
    fn proportional_corrects_k_of_the_error_per_period() {
        let mut p = Proportional::paper();
        let u = p.command(Axis::Pan, &obs(10.0, 0.0));
        assert!((u * 0.25 - 0.15 * 10.0 * 0.2).abs() < 1e-12);
        assert_eq!(p.command(Axis::Pan, &obs(f64::NAN, 0.0)), 0.0);
    }

    #[test]
    fn fuzzy_controller_is_odd_and_feeds_velocity_forward() {
        let s = Scenario::default();
        let mut c = FuzzyController::paper(&s).unwrap();
        let a = c.command(Axis::Pan, &obs(-20.0, 0.0));
        let b = c.command(Axis::Tilt, &obs(20.0, 0.0));
        assert!(a < 0.0 && (a + b).abs() < 1e-12);
        // at zero error the Table 2 ZE row concludes ZE: the command is the feed-forward alone
        let u = c.command(Axis::Pan, &obs(0.0, 8.0));
        assert!((u - 8.0 * 0.2).abs() < 1e-12);
        assert_eq!(c.command(Axis::Pan, &obs(f64::NAN, 0.0)), 0.0);
    }

    #[test]
    fn fll_round_trip_bakes_the_gains() {
        let s = Scenario::default();
        let g = Gains {
            error: 1.5,
            velocity: 0.5,
            output: 1.25,
        };
        let mut c = FuzzyController::paper(&s).unwrap().with_gains(g).unwrap();
        let text = c.to_fll().unwrap();
        let mut back = FuzzyController::from_fll(&text).unwrap();
        assert_eq!(back.gains(), Gains::UNIT);
        assert_eq!(back.rules(), Some(&RuleTable::paper()));
        for (e, v) in [
            (-30.0, 4.0),
            (5.0, 60.0),
            (77.0, 0.0),
            (-1.0, -3.0),
            (400.0, 10.0),
        ] {
            let a = c.command(Axis::Pan, &obs(e, v));
            let b = back.command(Axis::Pan, &obs(e, v));
            assert!((a - b).abs() < 1e-9, "{e} {v}: {a} vs {b}");
        }
        let zero = c.with_gains(Gains { velocity: 0.0, ..g });
        assert!(zero.unwrap().to_fll().is_err());
    }

    fn runs(c: &mut FuzzyController, s: &Scenario) -> Vec<[f64; 2]> {
        let mut out = Vec::new();
        for m in crate::Motion::ALL {
            out.extend(crate::simulate(c, m, s).unwrap().error_px);
        }
        out
    }

    #[test]
    fn no_feedforward_is_the_controller_as_designed() {
        let s = Scenario::default();
        let mut plain = FuzzyController::paper(&s).unwrap();
        let mut none = plain.with_feedforward(&s, Feedforward::NONE).unwrap();
        assert_eq!(none.feedforward(), Feedforward::NONE);
        assert_eq!(runs(&mut plain, &s), runs(&mut none, &s));
        assert!(!none.to_fll().unwrap().contains(FEEDFORWARD_TAG));
        let mut model = plain.with_feedforward(&s, Feedforward::MODEL).unwrap();
        assert_ne!(runs(&mut plain, &s), runs(&mut model, &s));
        for bad in [f64::NAN, -0.5, f64::INFINITY] {
            let f = Feedforward {
                velocity_lead: bad,
                ..Feedforward::MODEL
            };
            assert!(plain.with_feedforward(&s, f).is_err(), "{bad}");
        }
    }

    #[test]
    fn feedforward_lead_is_zero_at_constant_velocity_and_compensation_keeps_steady_speed() {
        // a = 1: a steady speed maps to itself (t_u + t_w = Δt), and a constant velocity
        // estimate has no lead, so at zero error and steady state the command is v̂.
        let s = Scenario::default();
        let mut c = FuzzyController::paper(&s)
            .unwrap()
            .with_feedforward(&s, Feedforward::MODEL)
            .unwrap();
        let mut u = 0.0;
        for _ in 0..40 {
            u = c.command(Axis::Pan, &obs(0.0, 8.0));
        }
        assert!((u - 8.0 * 0.2).abs() < 1e-9, "{u}");
        // the first command from rest turns the camera by v̂·Δt in one period
        c.reset();
        let first = c.command(Axis::Pan, &obs(0.0, 8.0));
        let mut p = Plant::new(&s, Axis::Pan);
        p.step(first);
        assert!((p.angle_deg() - 8.0 * 0.2 * s.period_s()).abs() < 1e-9);
    }

    #[test]
    fn feedforward_survives_the_fll_round_trip() {
        let s = Scenario::default();
        let g = Gains {
            error: 1.3,
            velocity: 0.7,
            output: 0.9,
        };
        let ff = Feedforward {
            plant_compensation: 0.987_654_321,
            velocity_lead: 1.234_567_89,
            velocity_smoothing: 0.456_789,
            error_integral: 0.123_456,
        };
        let mut c = FuzzyController::paper(&s)
            .unwrap()
            .with_gains(g)
            .unwrap()
            .with_feedforward(&s, ff)
            .unwrap();
        let text = c.to_fll().unwrap();
        assert!(text.contains(FEEDFORWARD_TAG), "{text}");
        let mut back = FuzzyController::from_fll(&text).unwrap();
        assert_eq!(back.feedforward(), ff);
        let (a, b) = (runs(&mut c, &s), runs(&mut back, &s));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x[0] - y[0]).abs() < 1e-9 && (x[1] - y[1]).abs() < 1e-9,
                "{x:?} {y:?}"
            );
        }
        // the camera model travels with the file: another scenario's plant is not the reader's
        let slow = Scenario {
            plant_time_constant_s: 0.3,
            ..s.clone()
        };
        let mut other = FuzzyController::paper(&s)
            .unwrap()
            .with_feedforward(&slow, ff)
            .unwrap();
        let mut other_back = FuzzyController::from_fll(&other.to_fll().unwrap()).unwrap();
        assert_eq!(runs(&mut other, &s), runs(&mut other_back, &s));
        assert_ne!(runs(&mut other_back, &s), runs(&mut back, &s));
    }

    #[test]
    fn bad_feedforward_comments_are_errors() {
        let s = Scenario::default();
        let fll = FuzzyController::paper(&s).unwrap().to_fll().unwrap();
        let good = FuzzyController::paper(&s)
            .unwrap()
            .with_feedforward(&s, Feedforward::MODEL)
            .unwrap()
            .to_fll()
            .unwrap();
        let line = good
            .lines()
            .find(|l| l.starts_with(FEEDFORWARD_TAG))
            .unwrap()
            .to_string();
        for bad in [
            format!("{FEEDFORWARD_TAG} not json\n{fll}"),
            format!("{FEEDFORWARD_TAG} {{\"feedforward\": 1}}\n{fll}"),
            format!("{line}\n{line}\n{fll}"),
            line.replace("\"velocity_lead\":1.0", "\"velocity_lead\":-1.0") + "\n" + &fll,
            line.replace("\"loop_rate_hz\":4.0", "\"loop_rate_hz\":0.0") + "\n" + &fll,
        ] {
            let e = FuzzyController::from_fll(&bad);
            assert!(
                matches!(e, Err(Error::InvalidParameter { .. })),
                "{bad}: {e:?}"
            );
        }
    }

    #[test]
    fn not_a_two_input_controller() {
        let e = fuzzy::examples::mamdani_5x5x5(10).unwrap();
        let err = FuzzyController::from_engine(e, Gains::UNIT).unwrap_err();
        assert!(matches!(err, Error::NotAController(_)), "{err}");
        assert!(FuzzyController::from_fll("Engine: x\nInputVariable: a\n").is_err());
    }
}
