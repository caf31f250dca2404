//! Ready-made engines: the paper's servo controller and a Mamdani benchmark system.
//!
//! [`biofam`] and [`PAPER_TABLE_2`] live in [`crate::biofam`] and are re-exported here.
//!
//! # The paper's controller (§4.3, Table 2, Fig. 16)
//!
//! Inputs are the horizontal (or vertical — the controller is multiplexed) **Error** between the
//! image centre and the target, in pixels, and the target's speed magnitude **Velocity**, in
//! pixels per frame; the output is the camera's velocity **Correction** in degrees per second.
//! The paper gives the labels and the BIOFAM (Table 2) but not Fig. 16's parameters, so these are
//! chosen here and are the values a later tuning step (the GA) starts from:
//!
//! * Error ∈ [−160, 160] px (half of a 320-pixel-wide frame): NL, NM, NS, ZE, PS, PM, PL are
//!   triangles centred every 160/3 px (−160, −106.7, −53.3, 0, 53.3, 106.7, 160), each reaching
//!   its neighbours' centres, so they form a partition of unity; the range is locked (a larger
//!   error saturates at NL/PL).
//! * Velocity ∈ [0, 30] px/frame: ZE, SM, ME, LA are triangles centred at 0, 10, 20, 30, range
//!   locked.
//! * Correction ∈ [−40, 40] °/s (the Sony EVI-D30 pans at up to ≈ 80 °/s; ±40 °/s keeps the
//!   target in view at 4 Hz): NL…PL are singletons ([`Term::Constant`]) at −40, −26.7, −13.3, 0,
//!   13.3, 26.7, 40.
//! * Singleton fuzzifier (crisp inputs), `and` = Minimum, and the paper's centre-of-average
//!   defuzzification = [`Defuzzifier::WeightedAverage`](crate::Defuzzifier::WeightedAverage) of the singleton centres
//!   ([`Defuzzifier::CENTER_OF_AVERAGE`](crate::Defuzzifier::CENTER_OF_AVERAGE)). With no rule firing (impossible here: the partitions
//!   cover both ranges) the default output is 0 °/s.

use crate::engine::Engine;
use crate::norm::TNorm;
use crate::term::Term;
use crate::variable::{InputVariable, OutputVariable, RuleBlock};
use crate::Error;

// Kept here so callers of the old paths do not break; the home is [`crate::biofam`].
pub use crate::biofam::{biofam, PAPER_TABLE_2};

/// The universes of the paper's controller: the Error half-range, the Velocity range and the
/// Correction half-range. The terms are laid out over them as the module docs describe (for
/// [`ServoRanges::PAPER`], exactly the figures given there), so a scenario with another image
/// size or speed limit gets the same controller drawn to its scale.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ServoRanges {
    /// Error ∈ [−error_px, error_px] (half the frame along the controlled axis), px.
    pub error_px: f64,
    /// Velocity ∈ [0, velocity_px_per_frame], px per frame.
    pub velocity_px_per_frame: f64,
    /// Correction ∈ [−correction_deg_per_s, correction_deg_per_s], °/s.
    pub correction_deg_per_s: f64,
}

impl ServoRanges {
    /// The module's choice for a 320-px frame and the EVI-D30: ±160 px, 0…30 px/frame, ±40 °/s.
    pub const PAPER: Self = Self {
        error_px: 160.0,
        velocity_px_per_frame: 30.0,
        correction_deg_per_s: 40.0,
    };

    /// The paper's proportions for a frame `image_size_px` long on the controlled axis and a
    /// camera whose speed limit on that axis is `max_speed_deg_per_s`: Error over half the
    /// frame, Velocity up to 3/32 of the frame per frame (30 px of 320), Correction up to half
    /// the speed limit (40 of the EVI-D30's 80 °/s pan). `for_frame(320.0, 80.0)` is
    /// [`ServoRanges::PAPER`].
    ///
    /// ```
    /// use fuzzy::examples::ServoRanges;
    /// assert_eq!(ServoRanges::for_frame(320.0, 80.0), ServoRanges::PAPER);
    /// let tilt = ServoRanges::for_frame(240.0, 50.0); // a 240-px-high frame, tilt ≤ 50 °/s
    /// assert_eq!((tilt.error_px, tilt.velocity_px_per_frame, tilt.correction_deg_per_s), (120.0, 22.5, 25.0));
    /// ```
    pub fn for_frame(image_size_px: f64, max_speed_deg_per_s: f64) -> Self {
        Self {
            error_px: image_size_px / 2.0,
            velocity_px_per_frame: image_size_px * 3.0 / 32.0,
            correction_deg_per_s: max_speed_deg_per_s / 2.0,
        }
    }

    fn check(&self) -> Result<(), Error> {
        for (what, v) in [
            ("error_px", self.error_px),
            ("velocity_px_per_frame", self.velocity_px_per_frame),
            ("correction_deg_per_s", self.correction_deg_per_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid_engine(format!(
                    "servo range {what} must be finite and positive, got {v}"
                )));
            }
        }
        Ok(())
    }
}

impl Default for ServoRanges {
    fn default() -> Self {
        Self::PAPER
    }
}

/// The paper's 7×4 servo controller over [`ServoRanges::PAPER`] (see the module docs for the
/// chosen parameters).
///
/// ```
/// let c = fuzzy::examples::paper_servo_controller()?;
/// let u = c.evaluate_once(&[-12.0, 3.0])?;
/// assert!(u[0] < 0.0 && u[0] > -13.4); // a small negative error -> a small negative correction
/// # Ok::<(), fuzzy::Error>(())
/// ```
pub fn paper_servo_controller() -> Result<Engine, Error> {
    paper_servo_controller_for(&ServoRanges::PAPER)
}

/// The paper's 7×4 servo controller drawn over `ranges`: the same partitions and Table 2,
/// scaled to a scenario's frame and speed limit.
///
/// # Errors
/// [`Error::InvalidEngine`] if a range is not finite and positive.
///
/// ```
/// use fuzzy::examples::{paper_servo_controller, paper_servo_controller_for, ServoRanges};
/// let wide = paper_servo_controller_for(&ServoRanges::for_frame(640.0, 80.0))?;
/// let paper = paper_servo_controller()?;
/// // twice the frame: twice the error and velocity for the same correction
/// assert_eq!(wide.evaluate_once(&[-90.0, 14.0])?, paper.evaluate_once(&[-45.0, 7.0])?);
/// assert!(paper_servo_controller_for(&ServoRanges { error_px: 0.0, ..ServoRanges::PAPER }).is_err());
/// # Ok::<(), fuzzy::Error>(())
/// ```
pub fn paper_servo_controller_for(ranges: &ServoRanges) -> Result<Engine, Error> {
    ranges.check()?;
    let ServoRanges {
        error_px: e,
        velocity_px_per_frame: v,
        correction_deg_per_s: u,
    } = *ranges;
    let labels = ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"];
    let step = e / 3.0;
    let mut error = InputVariable::new("Error", -e, e).lock_range(true);
    for (k, l) in labels.iter().enumerate() {
        let c = -e + k as f64 * step;
        error = error.term(*l, Term::triangle(c - step, c, c + step));
    }
    let step = v / 3.0;
    let mut velocity = InputVariable::new("Velocity", 0.0, v).lock_range(true);
    for (k, l) in ["ZE", "SM", "ME", "LA"].iter().enumerate() {
        let c = k as f64 * step;
        velocity = velocity.term(*l, Term::triangle(c - step, c, c + step));
    }
    let mut correction = OutputVariable::new("Correction", -u, u)
        .defuzzifier(crate::Defuzzifier::CENTER_OF_AVERAGE)
        .aggregation(None)
        .default_value(0.0);
    for (k, l) in labels.iter().enumerate() {
        correction = correction.term(*l, Term::constant(-u + k as f64 * 2.0 * u / 6.0));
    }
    let engine = biofam(
        "paper_servo",
        error,
        velocity,
        correction,
        &PAPER_TABLE_2,
        TNorm::Minimum,
    )?;
    Ok(engine.with_description(
        "Perez-Garcia et al. servo controller: BIOFAM of Table 2, centre-of-average",
    ))
}

/// A 5×5×5 Mamdani engine (three inputs of five triangles, 125 rules, centroid at `resolution`):
/// the benchmark system for integral defuzzification.
pub fn mamdani_5x5x5(resolution: usize) -> Result<Engine, Error> {
    let labels = ["NL", "NS", "ZE", "PS", "PL"];
    let var = |name: &str| {
        let mut v = InputVariable::new(name, -1.0, 1.0);
        for (k, l) in labels.iter().enumerate() {
            let c = -1.0 + k as f64 * 0.5;
            v = v.term(*l, Term::triangle(c - 0.5, c, c + 0.5));
        }
        v
    };
    let mut out = OutputVariable::new("y", -1.0, 1.0)
        .defuzzifier(crate::Defuzzifier::Centroid { resolution });
    for (k, l) in labels.iter().enumerate() {
        let c = -1.0 + k as f64 * 0.5;
        out = out.term(*l, Term::triangle(c - 0.5, c, c + 0.5));
    }
    let mut block = RuleBlock::new("rules");
    for a in 0..5 {
        for b in 0..5 {
            for c in 0..5 {
                let k = ((a + b + c) as f64 / 3.0).round() as usize;
                block.rules.push(format!(
                    "if a is {} and b is {} and c is {} then y is {}",
                    labels[a],
                    labels[b],
                    labels[c],
                    labels[k.min(4)]
                ));
            }
        }
    }
    Engine::new(
        "mamdani_5x5x5",
        vec![var("a"), var("b"), var("c")],
        vec![out],
        vec![block],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_controller_follows_table_2() {
        let c = paper_servo_controller().unwrap();
        assert_eq!(c.rule_count(), 28);
        // at term centres exactly one rule fires and the output is that cell's singleton
        let centres = [
            -160.0,
            -320.0 / 3.0,
            -160.0 / 3.0,
            0.0,
            160.0 / 3.0,
            320.0 / 3.0,
            160.0,
        ];
        let singleton = |l: &str| {
            -40.0
                + ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"]
                    .iter()
                    .position(|x| *x == l)
                    .unwrap() as f64
                    * 80.0
                    / 6.0
        };
        for (i, e) in centres.iter().enumerate() {
            for (j, v) in [0.0, 10.0, 20.0, 30.0].iter().enumerate() {
                let u = c.evaluate_once(&[*e, *v]).unwrap()[0];
                assert!(
                    (u - singleton(PAPER_TABLE_2[i][j])).abs() < 1e-9,
                    "{e} {v} -> {u}"
                );
            }
        }
        // odd symmetry of the table
        let a = c.evaluate_once(&[-37.0, 13.0]).unwrap()[0];
        let b = c.evaluate_once(&[37.0, 13.0]).unwrap()[0];
        assert!((a + b).abs() < 1e-9);
        // saturation beyond the range
        assert_eq!(
            c.evaluate_once(&[-500.0, 100.0]).unwrap(),
            c.evaluate_once(&[-160.0, 30.0]).unwrap()
        );
    }

    #[test]
    fn mamdani_benchmark_system_builds() {
        let e = mamdani_5x5x5(100).unwrap();
        assert_eq!(e.rule_count(), 125);
        let y = e.evaluate_once(&[0.0, 0.0, 0.0]).unwrap()[0];
        assert!(y.abs() < 1e-9);
    }
}
