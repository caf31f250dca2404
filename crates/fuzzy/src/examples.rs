//! Ready-made engines: the BIOFAM table constructor and the paper's servo controller.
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

/// Builds a two-input engine from a BIOFAM (decision) table, the paper's Table 2 form.
///
/// `table[i][j]` names the output term concluded when `row` is its i-th term and `column` its
/// j-th: rule `if ROW is Rᵢ and COLUMN is Cⱼ then OUTPUT is table[i][j]`. An empty cell or `-`
/// means no rule. The block uses `conjunction` for `and`, Maximum for `or`; it has an
/// implication (Minimum) only if the output's defuzzifier is an integral one (Mamdani).
///
/// # Errors
/// [`Error::WrongWidth`] if the table is not `row terms × column terms`; the errors of
/// [`Engine::new`] otherwise (unknown output term, duplicate names, …).
///
/// ```
/// use fuzzy::{examples::biofam, Defuzzifier, InputVariable, OutputVariable, Term, TNorm};
/// let e = InputVariable::new("e", -1.0, 1.0)
///     .term("N", Term::triangle(-2.0, -1.0, 1.0))
///     .term("P", Term::triangle(-1.0, 1.0, 2.0));
/// let v = InputVariable::new("v", 0.0, 1.0)
///     .term("S", Term::triangle(-1.0, 0.0, 1.0))
///     .term("L", Term::triangle(0.0, 1.0, 2.0));
/// let u = OutputVariable::new("u", -1.0, 1.0)
///     .term("N", Term::constant(-1.0))
///     .term("P", Term::constant(1.0))
///     .defuzzifier(Defuzzifier::CENTER_OF_AVERAGE)
///     .aggregation(None);
/// let engine = biofam("demo", e, v, u, &[["N", "N"], ["P", "P"]], TNorm::Minimum)?;
/// assert_eq!(engine.evaluate_once(&[1.0, 0.5])?, vec![1.0]);
/// # Ok::<(), fuzzy::Error>(())
/// ```
pub fn biofam<R, S>(
    name: &str,
    row: InputVariable,
    column: InputVariable,
    output: OutputVariable,
    table: &[R],
    conjunction: TNorm,
) -> Result<Engine, Error>
where
    R: AsRef<[S]>,
    S: AsRef<str>,
{
    if table.len() != row.terms.len() {
        return Err(Error::WrongWidth {
            what: "BIOFAM rows (one per term of the row variable)",
            expected: row.terms.len(),
            got: table.len(),
        });
    }
    let mut block = RuleBlock::new(name).conjunction(Some(conjunction));
    let integral = output.defuzzifier.and_then(|d| d.resolution()).is_some();
    block.implication = if integral { Some(TNorm::Minimum) } else { None };
    for (i, cells) in table.iter().enumerate() {
        let cells = cells.as_ref();
        if cells.len() != column.terms.len() {
            return Err(Error::WrongWidth {
                what: "BIOFAM cells in a row (one per term of the column variable)",
                expected: column.terms.len(),
                got: cells.len(),
            });
        }
        for (j, cell) in cells.iter().enumerate() {
            let cell = cell.as_ref().trim();
            if cell.is_empty() || cell == "-" {
                continue;
            }
            block.rules.push(format!(
                "if {} is {} and {} is {} then {} is {}",
                row.name, row.terms[i].name, column.name, column.terms[j].name, output.name, cell
            ));
        }
    }
    Engine::new(name, vec![row, column], vec![output], vec![block])
}

/// The paper's Table 2 (rows Error NL…PL, columns Velocity ZE SM ME LA).
pub const PAPER_TABLE_2: [[&str; 4]; 7] = [
    ["NS", "NL", "NL", "NL"],
    ["NS", "NS", "NS", "NL"],
    ["NS", "NS", "NL", "NL"],
    ["ZE", "ZE", "ZE", "ZE"],
    ["PS", "PS", "PL", "PL"],
    ["PS", "PS", "PS", "PL"],
    ["PS", "PL", "PL", "PL"],
];

/// The paper's 7×4 servo controller (see the module docs for the chosen parameters).
///
/// ```
/// let c = fuzzy::examples::paper_servo_controller()?;
/// let u = c.evaluate_once(&[-12.0, 3.0])?;
/// assert!(u[0] < 0.0 && u[0] > -13.4); // a small negative error -> a small negative correction
/// # Ok::<(), fuzzy::Error>(())
/// ```
pub fn paper_servo_controller() -> Result<Engine, Error> {
    let labels = ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"];
    let step = 160.0 / 3.0;
    let mut error = InputVariable::new("Error", -160.0, 160.0).lock_range(true);
    for (k, l) in labels.iter().enumerate() {
        let c = -160.0 + k as f64 * step;
        error = error.term(*l, Term::triangle(c - step, c, c + step));
    }
    let mut velocity = InputVariable::new("Velocity", 0.0, 30.0).lock_range(true);
    for (k, l) in ["ZE", "SM", "ME", "LA"].iter().enumerate() {
        let c = k as f64 * 10.0;
        velocity = velocity.term(*l, Term::triangle(c - 10.0, c, c + 10.0));
    }
    let mut correction = OutputVariable::new("Correction", -40.0, 40.0)
        .defuzzifier(crate::Defuzzifier::CENTER_OF_AVERAGE)
        .aggregation(None)
        .default_value(0.0);
    for (k, l) in labels.iter().enumerate() {
        correction = correction.term(*l, Term::constant(-40.0 + k as f64 * 80.0 / 6.0));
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
    fn biofam_checks_the_table_shape() {
        let r = InputVariable::new("r", 0.0, 1.0).term("A", Term::triangle(0.0, 0.0, 1.0));
        let c = InputVariable::new("c", 0.0, 1.0).term("B", Term::triangle(0.0, 0.0, 1.0));
        let o = OutputVariable::new("o", 0.0, 1.0).term("X", Term::triangle(0.0, 0.5, 1.0));
        let e = biofam(
            "t",
            r.clone(),
            c.clone(),
            o.clone(),
            &[["X", "X"]],
            TNorm::Minimum,
        )
        .unwrap_err();
        assert!(matches!(e, Error::WrongWidth { .. }));
        let e = biofam("t", r, c, o, &[["Y"]], TNorm::Minimum).unwrap_err();
        assert!(matches!(e, Error::UnknownTerm { .. }), "{e}");
    }

    #[test]
    fn mamdani_benchmark_system_builds() {
        let e = mamdani_5x5x5(100).unwrap();
        assert_eq!(e.rule_count(), 125);
        let y = e.evaluate_once(&[0.0, 0.0, 0.0]).unwrap()[0];
        assert!(y.abs() < 1e-9);
    }
}
