//! The one place this crate builds fuzzy engines: the paper's variables (Fig. 16, parameters as
//! chosen in the crate docs) with a BIOFAM, recognising a BIOFAM in a loaded engine, and baking
//! scaling gains into an engine's terms for FLL.

use crate::controller::{Gains, RuleTable, ERROR_LABELS, OUTPUT_LABELS, VELOCITY_LABELS};
use crate::scenario::Scenario;
use crate::Error;
use fuzzy::{Engine, InputVariable, OutputVariable, TNorm, Term};

/// The paper's three variables for `scenario`: Error over ± half the image's larger side (the
/// one controller serves both axes), Velocity and Correction as `fuzzy`'s paper controller.
#[derive(Debug, Clone)]
pub(crate) struct Variables {
    error: InputVariable,
    velocity: InputVariable,
    correction: OutputVariable,
}

impl Variables {
    pub(crate) fn new(scenario: &Scenario) -> Result<Self, Error> {
        let base = fuzzy::examples::paper_servo_controller()?;
        let mut error = base.inputs()[0].clone();
        let velocity = base.inputs()[1].clone();
        let correction = base.outputs()[0].clone();
        let half = f64::from(scenario.image_width.max(scenario.image_height)) / 2.0;
        let scale = half / error.maximum;
        scale_input(&mut error, scale)?;
        Ok(Self {
            error,
            velocity,
            correction,
        })
    }

    /// The engine of `rules` over these variables.
    pub(crate) fn engine(&self, rules: &RuleTable) -> Result<Engine, Error> {
        let labels = rules.labels();
        let engine = fuzzy::examples::biofam(
            "servo",
            self.error.clone(),
            self.velocity.clone(),
            self.correction.clone(),
            &labels,
            TNorm::Minimum,
        )?;
        Ok(engine.with_description(
            "softvision servo controller (Perez-Garcia et al. section 4): camera speed = \
             target velocity + Correction",
        ))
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
/// `gains.output · engine(gains.error · e, gains.velocity · v)`.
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
    let mut inputs = engine.inputs().to_vec();
    let mut outputs = engine.outputs().to_vec();
    scale_input(&mut inputs[0], 1.0 / gains.error)?;
    scale_input(&mut inputs[1], 1.0 / gains.velocity)?;
    let out = &mut outputs[0];
    out.minimum *= gains.output;
    out.maximum *= gains.output;
    for t in &mut out.terms {
        t.term = scale_term(&t.term, gains.output)?;
    }
    if out.default_value.is_finite() {
        out.default_value *= gains.output;
    }
    let e = Engine::new(
        engine.name(),
        inputs,
        outputs,
        engine.rule_blocks().to_vec(),
    )?;
    Ok(e.with_description(format!(
        "{} (gains error {}, velocity {}, output {} folded into the terms)",
        engine.description(),
        gains.error,
        gains.velocity,
        gains.output
    )))
}

fn scale_input(v: &mut InputVariable, s: f64) -> Result<(), Error> {
    v.minimum *= s;
    v.maximum *= s;
    for t in &mut v.terms {
        t.term = scale_term(&t.term, s)?;
    }
    Ok(())
}

/// The term whose membership at `s·x` is this term's at `x` (positive `s`).
fn scale_term(term: &Term, s: f64) -> Result<Term, Error> {
    Ok(match *term {
        Term::Constant { value } => Term::Constant { value: value * s },
        Term::Triangle {
            left,
            top,
            right,
            height,
        } => Term::Triangle {
            left: left * s,
            top: top * s,
            right: right * s,
            height,
        },
        Term::Trapezoid { a, b, c, d, height } => Term::Trapezoid {
            a: a * s,
            b: b * s,
            c: c * s,
            d: d * s,
            height,
        },
        Term::Rectangle { start, end, height } => Term::Rectangle {
            start: start * s,
            end: end * s,
            height,
        },
        _ => {
            return Err(Error::NotAController(format!(
                "cannot scale a {} term by a gain; use triangles, trapezoids, rectangles or constants",
                term.type_name()
            )))
        }
    })
}
