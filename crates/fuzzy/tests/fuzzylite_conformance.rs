//! Conformance with fuzzylite on its own reference data: every FLL engine pyfuzzylite 8 ships
//! with a FuzzyLite Dataset (`.fld`: the inputs and fuzzylite's outputs, row by row, generated
//! with one engine whose state carries from row to row) is read and evaluated row by row with
//! [`Engine::evaluate_sequence`], and every output must agree to 1e-6 (relative above 1).
//!
//! The files are fuzzylite's (GPL) and are not part of this repository: `scripts/test` installs
//! pyfuzzylite into its venv and passes its `fuzzylite/examples` folder in
//! `SOFTVISION_FUZZYLITE_EXAMPLES`. Without it the test is skipped with a message, except
//! under `CI=true`, where a missing folder fails.

use std::path::{Path, PathBuf};

use fuzzy::Engine;

/// Datasets fuzzylite itself does not reproduce, with the reason; they are still evaluated
/// (no error) but not required to agree.
const REFERENCE_DISAGREES: &[(&str, &str)] = &[(
    "terms/discrete",
    "pyfuzzylite 8.0.6 misses this dataset by 7.6e-5 too; this engine agrees with pyfuzzylite \
     there to 1e-14 (pysoftvision's test_fuzzy_reference.py checks it)",
)];

/// How many datasets pyfuzzylite 8.0.x ships: a packaging change must not shrink the suite.
const SHIPPED: usize = 61;

fn examples() -> Option<PathBuf> {
    match std::env::var_os("SOFTVISION_FUZZYLITE_EXAMPLES") {
        Some(p) => {
            let p = PathBuf::from(p);
            assert!(
                p.is_dir(),
                "SOFTVISION_FUZZYLITE_EXAMPLES={} is not a folder",
                p.display()
            );
            Some(p)
        }
        None => {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI=true but SOFTVISION_FUZZYLITE_EXAMPLES is not set: scripts/test sets it to \
                 pyfuzzylite's examples folder"
            );
            eprintln!(
                "skipped: set SOFTVISION_FUZZYLITE_EXAMPLES to pyfuzzylite 8's \
                 fuzzylite/examples folder to run the conformance suite"
            );
            None
        }
    }
}

fn datasets(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("readable examples folder")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            datasets(&p, out);
        } else if p.extension().is_some_and(|e| e == "fld") {
            out.push(p);
        }
    }
}

fn close(got: f64, want: f64) -> bool {
    (got.is_nan() && want.is_nan())
        || got == want
        || (got - want).abs() <= 1e-6 * want.abs().max(1.0)
}

/// `Ok(rows)` if every row agrees, else the first few disagreements.
fn check(fll: &Path, fld: &Path) -> Result<usize, String> {
    let text = std::fs::read_to_string(fll).map_err(|e| format!("read: {e}"))?;
    let engine = Engine::from_fll_fuzzylite(&text).map_err(|e| format!("load: {e}"))?;
    let data = std::fs::read_to_string(fld).map_err(|e| format!("read: {e}"))?;
    let mut lines = data.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap_or("").split_whitespace().collect();
    let (ni, no) = (engine.inputs().len(), engine.outputs().len());
    let names: Vec<&str> = engine
        .input_names()
        .into_iter()
        .chain(engine.output_names())
        .collect();
    if header != names {
        return Err(format!("header {header:?} is not the engine's {names:?}"));
    }
    let mut inputs = Vec::new();
    let mut want = Vec::new();
    for line in lines {
        let values: Vec<f64> = line
            .split_whitespace()
            .map(|v| v.parse::<f64>().map_err(|e| format!("{v}: {e}")))
            .collect::<Result<_, _>>()?;
        if values.len() != ni + no {
            return Err(format!("row of {} values: {line}", values.len()));
        }
        inputs.extend_from_slice(&values[..ni]);
        want.extend_from_slice(&values[ni..]);
    }
    let mut got = vec![0.0; want.len()];
    engine
        .evaluate_sequence(&inputs, &mut got, &mut engine.state())
        .map_err(|e| format!("evaluate: {e}"))?;
    let mut misses = Vec::new();
    let mut worst: f64 = 0.0;
    for (k, (&g, &w)) in got.iter().zip(&want).enumerate() {
        if !close(g, w) {
            let diff = if g.is_nan() || w.is_nan() {
                f64::INFINITY
            } else {
                (g - w).abs()
            };
            worst = worst.max(diff);
            if misses.len() < 3 {
                let row = k / no.max(1);
                misses.push(format!(
                    "row {row} {:?}: {} = {g}, fuzzylite {w}",
                    &inputs[row * ni..(row + 1) * ni],
                    names[ni + k % no]
                ));
            }
        }
    }
    if misses.is_empty() {
        Ok(want.len() / no.max(1))
    } else {
        Err(format!("worst difference {worst:e}; {}", misses.join("; ")))
    }
}

#[test]
fn every_fuzzylite_dataset_agrees() {
    let Some(dir) = examples() else { return };
    let mut fld = Vec::new();
    datasets(&dir, &mut fld);
    assert!(
        fld.len() >= SHIPPED,
        "{} datasets under {}, pyfuzzylite 8 ships {SHIPPED}",
        fld.len(),
        dir.display()
    );
    let mut agree = 0;
    let mut failures = Vec::new();
    for d in &fld {
        let name = d
            .strip_prefix(&dir)
            .unwrap_or(d)
            .with_extension("")
            .to_string_lossy()
            .replace('\\', "/");
        let result = check(&d.with_extension("fll"), d);
        let expected_miss = REFERENCE_DISAGREES.iter().find(|(n, _)| *n == name);
        match (result, expected_miss) {
            (Ok(_), _) => agree += 1,
            (Err(e), Some((_, why))) => {
                eprintln!("{name}: disagrees as fuzzylite does ({why}): {e}")
            }
            (Err(e), None) => failures.push(format!("{name}: {e}")),
        }
    }
    eprintln!("{agree} of {} fuzzylite datasets agree to 1e-6", fld.len());
    assert!(
        failures.is_empty(),
        "{agree} of {} agree; {} do not:\n{}",
        fld.len(),
        failures.len(),
        failures.join("\n")
    );
}
