//! BIOFAM decision tables: a two-input rule base written as a grid of output labels (the
//! paper's Table 2 form), and the cheap ways a tuner changes one.
//!
//! [`biofam`] builds an engine with one rule per non-empty cell, in row-major order: for a full
//! `R × C` table rule `k` is cell `(k / C, k % C)`. A Pittsburgh GA that treats the table as a
//! chromosome of output-term indices does not format or parse rules to try a genome:
//! [`Engine::with_consequents`] swaps the concluded terms of an already-built engine, and
//! [`Engine::with_gains`] scales its universes (the paper's database adaptation, §4.4).
//!
//! ```
//! use fuzzy::biofam::{biofam, PAPER_TABLE_2};
//! use fuzzy::examples::paper_servo_controller;
//! let table2 = paper_servo_controller()?;
//! // the genome of Table 2 itself: one output-term index per cell, row-major
//! let genome: Vec<usize> = table2.consequents().into_iter().map(|c| c.unwrap()).collect();
//! assert_eq!(genome.len(), 28);
//! assert_eq!(genome[0], 2); // Error NL, Velocity ZE -> NS (term 2 of NL NM NS ZE PS PM PL)
//! // a mutant: every cell concludes ZE (term 3); the controller then answers 0 everywhere
//! let flat = table2.with_consequents(&[3; 28])?;
//! assert_eq!(flat.evaluate_once(&[-100.0, 12.0])?, vec![0.0]);
//! // input gain 2 doubles the Error universe: an error of -200 px now reads as -100 did
//! let doubled = table2.with_gains(&[2.0, 1.0], &[1.0])?;
//! assert_eq!(doubled.evaluate_once(&[-200.0, 12.0])?, table2.evaluate_once(&[-100.0, 12.0])?);
//! # let _ = (biofam::<[&str; 4], &str>, PAPER_TABLE_2);
//! # Ok::<(), fuzzy::Error>(())
//! ```

use crate::engine::Engine;
use crate::norm::TNorm;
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
/// use fuzzy::{biofam::biofam, Defuzzifier, InputVariable, OutputVariable, Term, TNorm};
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

/// The paper's Table 2 (rows Error NL…PL, columns Velocity ZE SM ME LA), as printed: it never
/// concludes NM or PM and is not monotone (row NS answers NL at ME where row NM answers NS).
pub const PAPER_TABLE_2: [[&str; 4]; 7] = [
    ["NS", "NL", "NL", "NL"],
    ["NS", "NS", "NS", "NL"],
    ["NS", "NS", "NL", "NL"],
    ["ZE", "ZE", "ZE", "ZE"],
    ["PS", "PS", "PL", "PL"],
    ["PS", "PS", "PS", "PL"],
    ["PS", "PL", "PL", "PL"],
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::term::Term;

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
    fn table_2_is_the_papers() {
        // written out from the paper, not copied from the constant
        let paper = "NS NL NL NL / NS NS NS NL / NS NS NL NL / ZE ZE ZE ZE / PS PS PL PL / \
                     PS PS PS PL / PS PL PL PL";
        let rows: Vec<Vec<&str>> = paper
            .split('/')
            .map(|r| r.split_whitespace().collect())
            .collect();
        assert_eq!(rows, PAPER_TABLE_2.map(|r| r.to_vec()).to_vec());
    }
}
