//! Where no rule fires: the answer to scikit-fuzzy's most asked question ("crisp output cannot
//! be calculated").
//!
//! [`Engine::coverage`] evaluates the engine on a grid over the input ranges and reports the
//! grid cells where some output has no fired rule — where it falls back to its default value
//! (NaN unless set), or to its previous value with `lock_previous`.

use std::fmt;

use crate::engine::Engine;
use crate::Error;

/// One grid cell where some outputs get no rule.
#[derive(Debug, Clone, PartialEq)]
pub struct UncoveredRegion {
    /// `(low, high)` per input: the cell around the grid point (half a step each side, within
    /// the range). Adjacent cells along the last input are merged.
    pub bounds: Vec<(f64, f64)>,
    /// Names of the outputs no rule concludes there.
    pub outputs: Vec<String>,
}

/// The result of [`Engine::coverage`].
#[derive(Debug, Clone, PartialEq)]
pub struct Coverage {
    /// Grid points per input.
    pub samples: usize,
    /// Grid points evaluated.
    pub points: usize,
    /// Fraction of grid points where every output had a fired rule.
    pub covered_fraction: f64,
    /// The uncovered cells.
    pub uncovered: Vec<UncoveredRegion>,
    input_names: Vec<String>,
}

impl fmt::Display for Coverage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:.1}% of {} grid points covered ({} per input)",
            100.0 * self.covered_fraction,
            self.points,
            self.samples
        )?;
        if self.uncovered.is_empty() {
            return Ok(());
        }
        writeln!(f, "; no rule fires in:")?;
        for r in &self.uncovered {
            let cell: Vec<String> = self
                .input_names
                .iter()
                .zip(&r.bounds)
                .map(|(n, (lo, hi))| format!("{n} in [{lo}, {hi}]"))
                .collect();
            writeln!(
                f,
                "  {} (outputs: {})",
                cell.join(", "),
                r.outputs.join(", ")
            )?;
        }
        Ok(())
    }
}

/// At most this many grid points per report.
const MAX_POINTS: usize = 4_000_000;

impl Engine {
    /// Evaluates a grid of `samples` points per input (ends included) and reports where no rule
    /// fires for some output.
    ///
    /// # Errors
    /// [`Error::InvalidEngine`] if an input range is infinite, `samples < 2`, or the grid would
    /// exceed 4 million points.
    pub fn coverage(&self, samples: usize) -> Result<Coverage, Error> {
        let inputs = self.inputs();
        let d = inputs.len();
        if samples < 2 {
            return Err(Error::invalid_engine(
                "coverage needs at least 2 samples per input",
            ));
        }
        if let Some(v) = inputs
            .iter()
            .find(|v| !(v.minimum.is_finite() && v.maximum.is_finite()))
        {
            return Err(Error::invalid_engine(format!(
                "coverage needs finite input ranges; '{}' is infinite",
                v.name
            )));
        }
        let points = (0..d)
            .try_fold(1usize, |acc, _| acc.checked_mul(samples))
            .filter(|&p| p <= MAX_POINTS);
        let Some(points) = points else {
            return Err(Error::invalid_engine(format!(
                "a {samples}^{d} grid is too large; use fewer samples"
            )));
        };
        let steps: Vec<f64> = inputs
            .iter()
            .map(|v| (v.maximum - v.minimum) / (samples - 1) as f64)
            .collect();
        let mut state = self.state();
        let mut x = vec![0.0; d];
        let mut index = vec![0usize; d];
        let mut covered = 0usize;
        let mut uncovered: Vec<UncoveredRegion> = Vec::new();
        for _ in 0..points {
            for k in 0..d {
                x[k] = inputs[k].minimum + index[k] as f64 * steps[k];
            }
            state.reset();
            self.evaluate(&x, &mut state)?;
            let missing: Vec<String> = self
                .outputs()
                .iter()
                .enumerate()
                .filter(|(o, v)| v.enabled && state.activated(*o).is_empty())
                .map(|(_, v)| v.name.clone())
                .collect();
            if missing.is_empty() {
                covered += 1;
            } else {
                let bounds: Vec<(f64, f64)> = (0..d)
                    .map(|k| {
                        let v = &inputs[k];
                        (
                            (x[k] - steps[k] / 2.0).max(v.minimum),
                            (x[k] + steps[k] / 2.0).min(v.maximum),
                        )
                    })
                    .collect();
                let merged = uncovered.last_mut().is_some_and(|last| {
                    let mergeable = last.outputs == missing
                        && d > 0
                        && last.bounds[..d - 1] == bounds[..d - 1]
                        && (last.bounds[d - 1].1 - bounds[d - 1].0).abs()
                            <= 1e-9 * steps[d - 1].abs().max(1.0);
                    if mergeable {
                        last.bounds[d - 1].1 = bounds[d - 1].1;
                    }
                    mergeable
                });
                if !merged {
                    uncovered.push(UncoveredRegion {
                        bounds,
                        outputs: missing,
                    });
                }
            }
            // odometer over the grid, last input fastest
            for k in (0..d).rev() {
                index[k] += 1;
                if index[k] < samples {
                    break;
                }
                index[k] = 0;
            }
        }
        Ok(Coverage {
            samples,
            points,
            covered_fraction: covered as f64 / points.max(1) as f64,
            uncovered,
            input_names: inputs.iter().map(|v| v.name.clone()).collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::{Engine, InputVariable, OutputVariable, RuleBlock, Term};

    #[test]
    fn finds_the_gap_between_terms() {
        let x = InputVariable::new("x", 0.0, 10.0)
            .term("low", Term::triangle(0.0, 0.0, 4.0))
            .term("high", Term::triangle(6.0, 10.0, 10.0));
        let y = OutputVariable::new("y", 0.0, 1.0)
            .term("a", Term::triangle(0.0, 0.0, 1.0))
            .term("b", Term::triangle(0.0, 1.0, 1.0));
        let rules = RuleBlock::new("r")
            .rule("if x is low then y is a")
            .rule("if x is high then y is b");
        let e = Engine::new("gap", vec![x], vec![y], vec![rules]).unwrap();
        let c = e.coverage(11).unwrap();
        // x = 4, 5, 6 have no rule (the triangles are 0 at their feet)
        assert_eq!(c.uncovered.len(), 1, "{c}");
        assert_eq!(c.uncovered[0].bounds, vec![(3.5, 6.5)]);
        assert!((c.covered_fraction - 8.0 / 11.0).abs() < 1e-12);
        assert!(c.to_string().contains("x in [3.5, 6.5]"));
        let full = crate::examples::paper_servo_controller()
            .unwrap()
            .coverage(21)
            .unwrap();
        assert!(full.uncovered.is_empty() && full.covered_fraction == 1.0);
    }
}
