//! The one place this crate builds fuzzy engines: the paper's variables (Fig. 16, parameters as
//! chosen in the crate docs) with a BIOFAM, recognising a BIOFAM in a loaded engine, and baking
//! scaling gains into an engine's terms for FLL.

use crate::controller::{Gains, RuleTable, ERROR_LABELS, OUTPUT_LABELS, VELOCITY_LABELS};
use crate::scenario::{Axis, Scenario};
use crate::Error;
use fuzzy::examples::{paper_servo_controller_for, ServoRanges};
use fuzzy::{Engine, InputVariable, TNorm, Term};

/// The paper's controller drawn to `scenario` (`fuzzy`'s [`ServoRanges::for_frame`]: Error over
/// half the image's larger side — one controller serves both axes — Velocity up to 3/32 of it
/// per frame, Correction up to half the pan speed limit), Table 2 as printed; other BIOFAMs are
/// consequent swaps of it.
#[derive(Debug, Clone)]
pub(crate) struct Variables {
    base: Engine,
}

impl Variables {
    pub(crate) fn new(scenario: &Scenario) -> Result<Self, Error> {
        let side = f64::from(scenario.image_width.max(scenario.image_height));
        let ranges = ServoRanges::for_frame(side, Axis::Pan.max_speed_deg_s());
        let base = paper_servo_controller_for(&ranges)?.with_description(
            "softvision servo controller (Perez-Garcia et al. section 4): camera speed = \
             target velocity + Correction",
        );
        Ok(Self { base })
    }

    /// The engine of `rules` over these variables: the base's 28 rules, row-major as a BIOFAM,
    /// concluding `rules`' cells.
    pub(crate) fn engine(&self, rules: &RuleTable) -> Result<Engine, Error> {
        let cells: Vec<usize> = rules.genes().iter().map(|&g| g as usize).collect();
        Ok(self.base.with_consequents(&cells)?)
    }

    /// Half the Error universe, E (px): the Error input spans [−E, E].
    pub(crate) fn error_range_px(&self) -> f64 {
        self.base.inputs()[0].maximum
    }

    /// The engine of `rules` with the Error sets' peaks moved (the membership functions tuned):
    /// ZE at 0, PS PM PL at `peaks` = (p₁, p₂, p₃) with 0 < p₁ < p₂ < p₃ ≤ E, NS NM NL at their
    /// negatives. Each set is a triangle from its left neighbour's peak to its right one's and NL,
    /// PL are shoulders out to ∓E, so the memberships still sum to 1 at every error: with the
    /// singleton consequents and centre-of-average the correction at Velocity = ZE interpolates
    /// linearly between the peaks. `peaks` = (E/3, 2E/3, E) is [`Variables::engine`]'s.
    pub(crate) fn engine_with_error_peaks(
        &self,
        rules: &RuleTable,
        peaks: [f64; 3],
    ) -> Result<Engine, Error> {
        let e = self.error_range_px();
        let [p1, p2, p3] = peaks;
        if !(p1 > 0.0 && p1 < p2 && p2 < p3 && p3 <= e) {
            return Err(Error::invalid(
                "error_peaks",
                format!("need 0 < p1 < p2 < p3 <= {e}, got {peaks:?}"),
            ));
        }
        let c = [-p3, -p2, -p1, 0.0, p1, p2, p3];
        let beyond = e + (p3 - p2).max(1.0);
        let mut error = InputVariable::new("Error", -e, e).lock_range(true);
        for (k, l) in ERROR_LABELS.iter().enumerate() {
            let term = match k {
                0 => Term::trapezoid(-beyond, -e, c[0], c[1]),
                6 => Term::trapezoid(c[5], c[6], e, beyond),
                _ => Term::triangle(c[k - 1], c[k], c[k + 1]),
            };
            error = error.term(*l, term);
        }
        let labels = rules.labels();
        Ok(fuzzy::biofam::biofam(
            self.base.name(),
            error,
            self.base.inputs()[1].clone(),
            self.base.outputs()[0].clone(),
            &labels,
            TNorm::Minimum,
        )?
        .with_description(format!(
            "{} (Error sets peaking at 0, ±{p1}, ±{p2}, ±{p3} px)",
            self.base.description()
        )))
    }
}

/// The paper engine of `rules` for `scenario`.
pub(crate) fn engine(scenario: &Scenario, rules: &RuleTable) -> Result<Engine, Error> {
    Variables::new(scenario)?.engine(rules)
}

/// The BIOFAM of `engine` if it has the paper's variable and label names and one rule per cell.
pub(crate) fn recognise(engine: &Engine) -> Option<RuleTable> {
    let (inputs, outputs) = (engine.inputs(), engine.outputs());
    let names = |terms: &[fuzzy::NamedTerm]| -> Vec<String> {
        terms.iter().map(|t| t.name.clone()).collect()
    };
    if names(&inputs[0].terms) != ERROR_LABELS
        || names(&inputs[1].terms) != VELOCITY_LABELS
        || names(&outputs[0].terms) != OUTPUT_LABELS
        || engine.rule_blocks().len() != 1
    {
        return None;
    }
    let mut cells = [[u8::MAX; 4]; 7];
    for rule in &engine.rule_blocks()[0].rules {
        let w: Vec<&str> = rule.split_whitespace().collect();
        let [_if, a, _is, ta, _and, b, _is2, tb, _then, c, _is3, tc] = w[..] else {
            return None;
        };
        if a != inputs[0].name || b != inputs[1].name || c != outputs[0].name {
            return None;
        }
        let i = ERROR_LABELS.iter().position(|l| *l == ta)?;
        let j = VELOCITY_LABELS.iter().position(|l| *l == tb)?;
        let k = OUTPUT_LABELS.iter().position(|l| *l == tc)?;
        if cells[i][j] != u8::MAX {
            return None;
        }
        cells[i][j] = k as u8;
    }
    cells
        .iter()
        .flatten()
        .all(|&c| c != u8::MAX)
        .then_some(RuleTable { cells })
}

/// `engine` with `gains` folded into its variables: evaluating the result at (e, v) gives
/// `gains.output · engine(gains.error · e, gains.velocity · v)` (`fuzzy`'s `with_gains`
/// stretches an input's universe by its gain, so an input gain g is a stretch by 1/g).
pub(crate) fn bake(engine: &Engine, gains: Gains) -> Result<Engine, Error> {
    gains.validate()?;
    if gains == Gains::UNIT {
        return Ok(engine.clone());
    }
    for (name, g) in [
        ("gains.error", gains.error),
        ("gains.velocity", gains.velocity),
        ("gains.output", gains.output),
    ] {
        if g == 0.0 {
            return Err(Error::invalid(
                name,
                "a zero gain cannot be written into FLL terms",
            ));
        }
    }
    let baked = engine
        .with_gains(&[1.0 / gains.error, 1.0 / gains.velocity], &[gains.output])
        .map_err(|e| Error::NotAController(format!("cannot fold the gains into the terms: {e}")))?;
    Ok(baked.with_description(format!(
        "{} (gains error {}, velocity {}, output {} folded into the terms)",
        engine.description(),
        gains.error,
        gains.velocity,
        gains.output
    )))
}
