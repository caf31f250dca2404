//! `.fis` files from other tools, read by this crate, and this crate's `.fis` read by fuzzylite.
//!
//! The reference material is installed by `scripts/test` (GPL and FuzzyLite-licensed files:
//! downloaded, never committed): Debian's `fuzzylite` package (the C++ fuzzylite 6.0 command
//! line tool, its library and its examples, 29 `.fis` files) and `octave-fuzzy-logic-toolkit`
//! (Octave's six example `.fis` files), unpacked with `dpkg-deb -x` into one folder passed in
//! `SOFTVISION_FIS_REFERENCE`; pyfuzzylite 8's 61 FLL engines with their datasets come through
//! `SOFTVISION_FUZZYLITE_EXAMPLES` as for `fuzzylite_conformance.rs`. Without the folders the
//! tests are skipped with a message, except under `CI=true`, where they fail.
//!
//! * every shipped `.fis` loads, and each fuzzylite example agrees to 1e-9 with the `.fll`
//!   fuzzylite wrote beside it;
//! * every `.fis` fuzzylite exports from pyfuzzylite 8's engines loads and agrees to 1e-9 with
//!   the FLL engine on its dataset's inputs (state carried row to row);
//! * every `.fis` this crate writes for those engines is read by fuzzylite's `FisImporter` (its
//!   command line tool converts it to FLL) into an engine that agrees to 1e-9 with ours, and
//!   reads back here into the same `.fis`;
//! * with `SOFTVISION_OCTAVE` set (an `octave` with the fuzzy-logic-toolkit, which `scripts/test`
//!   installs), Octave's `readfis` accepts every `.fis` this crate writes for the paper's
//!   controller, pyfuzzylite 8's engines and the toolkit's own examples (but a formula term),
//!   and where the toolkit's `evalfis` can evaluate one it agrees to 1e-6 unless the toolkit's
//!   semantics depart (hedges, bisector); the examples written back evaluate as shipped.

use std::path::{Path, PathBuf};
use std::process::Command;

use fuzzy::rule::{Expression, VariableRef};
use fuzzy::{Defuzzifier, Engine};

/// `.fis` files the two Debian packages ship (fuzzylite 6.0: 29, Octave's toolkit 0.4.6: 6).
const SHIPPED_FIS: usize = 35;
/// FLL engines pyfuzzylite 8.0.x ships.
const SHIPPED_FLL: usize = 61;

fn folder(var: &str, what: &str) -> Option<PathBuf> {
    match std::env::var_os(var) {
        Some(p) => {
            let p = PathBuf::from(p);
            assert!(p.is_dir(), "{var}={} is not a folder", p.display());
            Some(p)
        }
        None => {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI=true but {var} is not set: scripts/test sets it to {what}"
            );
            eprintln!("skipped: set {var} to {what}");
            None
        }
    }
}

fn reference() -> Option<PathBuf> {
    folder(
        "SOFTVISION_FIS_REFERENCE",
        "the folder Debian's fuzzylite and octave-fuzzy-logic-toolkit packages are unpacked into",
    )
}

fn fuzzylite_examples() -> Option<PathBuf> {
    folder(
        "SOFTVISION_FUZZYLITE_EXAMPLES",
        "pyfuzzylite 8's fuzzylite/examples folder",
    )
}

fn files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("readable folder")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, ext, out);
        } else if p.extension().is_some_and(|e| e == ext) {
            out.push(p);
        }
    }
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs fuzzylite 6's command line tool from the unpacked package.
fn fuzzylite(reference: &Path, args: &[&str]) -> Result<String, String> {
    let out = Command::new(reference.join("usr/bin/fuzzylite"))
        .args(args)
        .env(
            "LD_LIBRARY_PATH",
            reference.join("usr/lib/x86_64-linux-gnu"),
        )
        .output()
        .map_err(|e| format!("cannot run fuzzylite: {e}"))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    // the tool reports import errors on stderr (or stdout) and still exits 0
    if !out.status.success() || stderr.contains("error") || stdout.contains("[factory error]") {
        return Err(format!("fuzzylite {args:?}: {stderr}{stdout}"));
    }
    Ok(stdout)
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softvision-fis-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary folder");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("temporary file");
    p
}

fn close(got: f64, want: f64, tolerance: f64) -> bool {
    (got.is_nan() && want.is_nan())
        || got == want
        || (got - want).abs() <= tolerance * want.abs().max(1.0)
}

/// Rows of inputs covering every input's range: a grid of up to 4096 points.
fn grid(engine: &Engine) -> Vec<f64> {
    let ni = engine.inputs().len();
    let per = match ni {
        0 => return Vec::new(),
        1 => 4096,
        2 => 64,
        3 => 16,
        4 => 8,
        5 | 6 => 4,
        _ => 2,
    };
    let total = (per as u64).pow(ni as u32).min(4096) as usize;
    let mut rows = Vec::with_capacity(total * ni);
    for k in 0..total {
        let mut rest = k;
        for v in engine.inputs() {
            let i = rest % per;
            rest /= per;
            let t = i as f64 / (per - 1) as f64;
            rows.push(v.minimum + t * (v.maximum - v.minimum));
        }
    }
    rows
}

/// The inputs of a `.fld` dataset, row after row.
fn dataset_inputs(fld: &Path, inputs: usize) -> Vec<f64> {
    let text = read(fld);
    let mut rows = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let values: Vec<f64> = line
            .split_whitespace()
            .map(|v| v.parse::<f64>().expect("a number"))
            .collect();
        rows.extend_from_slice(&values[..inputs]);
    }
    rows
}

/// `Ok(())` if both engines give the same outputs to `tolerance` on `rows`, state carried.
fn agree(a: &Engine, b: &Engine, rows: &[f64], tolerance: f64) -> Result<(), String> {
    let (ni, no) = (a.inputs().len(), a.outputs().len());
    if b.inputs().len() != ni || b.outputs().len() != no {
        return Err(format!(
            "{ni} inputs and {no} outputs against {} and {}",
            b.inputs().len(),
            b.outputs().len()
        ));
    }
    let mut ya = vec![0.0; rows.len() / ni.max(1) * no];
    let mut yb = ya.clone();
    a.evaluate_sequence(rows, &mut ya, &mut a.state())
        .map_err(|e| format!("evaluate: {e}"))?;
    b.evaluate_sequence(rows, &mut yb, &mut b.state())
        .map_err(|e| format!("evaluate: {e}"))?;
    for (k, (&x, &y)) in ya.iter().zip(&yb).enumerate() {
        if !close(x, y, tolerance) {
            let row = k / no;
            return Err(format!(
                "row {row} {:?}: output {} = {x} against {y}",
                &rows[row * ni..(row + 1) * ni],
                k % no
            ));
        }
    }
    Ok(())
}

/// What fuzzylite's `FisExporter` leaves out of an engine (it writes one defuzzifier and
/// aggregation, Name/Range/terms per variable, and 0 for every output a rule's antecedent
/// reads), found on the engine itself: an engine with none of these must agree exactly.
fn dropped_by_fuzzylite_export(e: &Engine) -> Vec<String> {
    let mut lost = Vec::new();
    let outputs = e.outputs();
    if let Some(first) = outputs.first() {
        if outputs.iter().any(|o| o.defuzzifier != first.defuzzifier) {
            lost.push("outputs with different defuzzifiers".to_string());
        }
        if outputs.iter().any(|o| o.aggregation != first.aggregation) {
            lost.push("outputs with different aggregations".to_string());
        }
    }
    for o in outputs {
        if o.lock_previous {
            lost.push(format!("{}: lock-previous", o.name));
        }
        if !o.default_value.is_nan() {
            lost.push(format!("{}: default {}", o.name, o.default_value));
        }
        if o.lock_range {
            lost.push(format!("{}: lock-range", o.name));
        }
    }
    for v in e.inputs() {
        if v.lock_range {
            lost.push(format!("{}: lock-range", v.name));
        }
    }
    fn reads_output(x: &Expression) -> bool {
        match x {
            Expression::Proposition(p) => matches!(p.variable, VariableRef::Output(_)),
            Expression::And(a, b) | Expression::Or(a, b) => reads_output(a) || reads_output(b),
        }
    }
    for b in 0..e.rule_blocks().len() {
        if e.rules(b).iter().any(|r| reads_output(&r.antecedent)) {
            lost.push("rules reading output variables".to_string());
        }
    }
    if e.rule_blocks().len() > 1 {
        lost.push(format!("{} rule blocks", e.rule_blocks().len()));
    }
    lost
}

/// FLL text with every integral defuzzifier at [`Defuzzifier::DEFAULT_RESOLUTION`]: `.fis` has
/// no resolution, so any reader gives its default.
fn default_resolution(fll: &str) -> String {
    fll.lines()
        .map(|l| {
            let t = l.trim_start();
            match t.strip_prefix("defuzzifier:").map(str::split_whitespace) {
                Some(mut w) => match (w.next(), w.next()) {
                    (Some(d), Some(r)) if r.parse::<usize>().is_ok() => {
                        format!("  defuzzifier: {d} {}", Defuzzifier::DEFAULT_RESOLUTION)
                    }
                    _ => l.to_string(),
                },
                None => l.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_shipped_fis_file_loads_and_agrees_with_its_fll() {
    let Some(root) = reference() else { return };
    let mut fis = Vec::new();
    files(&root.join("usr/share"), "fis", &mut fis);
    assert!(
        fis.len() >= SHIPPED_FIS,
        "{} .fis files under {}, the packages ship {SHIPPED_FIS}",
        fis.len(),
        root.display()
    );
    let mut failures = Vec::new();
    let (mut loaded, mut compared, mut agreed) = (0, 0, 0);
    for path in &fis {
        let name = path
            .strip_prefix(&root)
            .unwrap_or(path)
            .display()
            .to_string();
        let engine = match Engine::from_fis(&read(path)) {
            Ok(e) => e,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        loaded += 1;
        // only where fuzzylite wrote this .fis from the .fll beside it (the `original/` .fll
        // files are fuzzylite's edited versions of the MATLAB/Octave files)
        let fll = path.with_extension("fll");
        if !fll.exists() || !read(path).starts_with("#Code automatically generated with fuzzylite")
        {
            continue;
        }
        match Engine::from_fll_fuzzylite(&default_resolution(&read(&fll))) {
            Ok(reference) => {
                let lost = dropped_by_fuzzylite_export(&reference);
                if !lost.is_empty() {
                    eprintln!("{name}: not compared, its .fll has what .fis drops: {lost:?}");
                    continue;
                }
                compared += 1;
                match agree(&engine, &reference, &grid(&reference), 1e-9) {
                    Ok(()) => agreed += 1,
                    Err(e) => failures.push(format!("{name} against its .fll: {e}")),
                }
            }
            Err(e) => failures.push(format!("{}: {e}", fll.display())),
        }
    }
    eprintln!(
        "{loaded} of {} shipped .fis files load; {agreed} of the {compared} beside an .fll that \
         .fis can hold agree with it to 1e-9",
        fis.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn fis_exported_by_fuzzylite_agrees_with_the_fll_engine() {
    let (Some(root), Some(examples)) = (reference(), fuzzylite_examples()) else {
        return;
    };
    let mut fll = Vec::new();
    files(&examples, "fll", &mut fll);
    assert!(fll.len() >= SHIPPED_FLL, "{} FLL engines", fll.len());
    let (mut exported, mut agreed) = (0, 0);
    let mut failures = Vec::new();
    for path in &fll {
        let name = path
            .strip_prefix(&examples)
            .unwrap_or(path)
            .display()
            .to_string();
        let Some(p) = path.to_str() else { continue };
        // fuzzylite 6 does not know every term pyfuzzylite 8 has (Arc, SemiEllipse)
        let Ok(fis) = fuzzylite(
            &root,
            &["-i", p, "-if", "fll", "-of", "fis", "-decimals", "17"],
        ) else {
            continue;
        };
        exported += 1;
        let engine = Engine::from_fll_fuzzylite(&read(path)).expect("pyfuzzylite's FLL loads");
        let lost = dropped_by_fuzzylite_export(&engine);
        if !lost.is_empty() {
            // still read: it must load
            if let Err(e) = Engine::from_fis(&fis) {
                failures.push(format!("{name}: {e}"));
            }
            eprintln!("{name}: not compared, fuzzylite's .fis drops {lost:?}");
            continue;
        }
        match Engine::from_fis(&fis) {
            Ok(back) => {
                let rows = dataset_inputs(&path.with_extension("fld"), engine.inputs().len());
                match agree(&back, &engine, &rows, 1e-9) {
                    Ok(()) => agreed += 1,
                    Err(e) => failures.push(format!("{name}: {e}")),
                }
            }
            Err(e) => failures.push(format!("{name}: {e}\n{fis}")),
        }
    }
    eprintln!(
        "fuzzylite exports {exported} of {} engines as .fis; {agreed} hold nothing it drops, load \
         and agree to 1e-9",
        fll.len()
    );
    assert!(exported > 0);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// What the fuzzylite 6.0 that Debian packages cannot read in a `.fis` fuzzylite 7 reads.
fn beyond_fuzzylite_6(fis: &str) -> Option<&'static str> {
    if fis.contains(":'Arc',") || fis.contains(":'SemiEllipse',") {
        return Some("fuzzylite 6 has no Arc or SemiEllipse term");
    }
    let comma_in_formula = fis.lines().any(|l| {
        l.split_once(":'function',")
            .is_some_and(|(_, formula)| formula.contains(','))
    });
    if comma_in_formula {
        return Some("fuzzylite 6's FisImporter splits a function's formula at its commas");
    }
    None
}

#[test]
fn fuzzylite_reads_the_fis_this_crate_writes() {
    let (Some(root), Some(examples)) = (reference(), fuzzylite_examples()) else {
        return;
    };
    let mut fll = Vec::new();
    files(&examples, "fll", &mut fll);
    let (mut written, mut agreed) = (0, 0);
    let mut failures = Vec::new();
    for path in &fll {
        let name = path
            .strip_prefix(&examples)
            .unwrap_or(path)
            .display()
            .to_string();
        let engine = Engine::from_fll_fuzzylite(&read(path)).expect("pyfuzzylite's FLL loads");
        // what .fis cannot hold (several rule blocks, activations, ...) is an error, not a file
        let fis = match engine.to_fis() {
            Ok(fis) => fis,
            Err(e) => {
                eprintln!("{name}: {e}");
                continue;
            }
        };
        written += 1;
        let ours = match Engine::from_fis(&fis) {
            Ok(e) => e,
            Err(e) => {
                failures.push(format!("{name}: our reader: {e}\n{fis}"));
                continue;
            }
        };
        if ours.to_fis().as_deref() != Ok(fis.as_str()) {
            failures.push(format!("{name}: the .fis does not round-trip"));
        }
        if let Some(why) = beyond_fuzzylite_6(&fis) {
            eprintln!("{name}: not given to fuzzylite: {why}");
            continue;
        }
        let file = temp_file(&format!("{}.fis", name.replace('/', "_")), &fis);
        let Some(f) = file.to_str() else { continue };
        let theirs = match fuzzylite(
            &root,
            &["-i", f, "-if", "fis", "-of", "fll", "-decimals", "17"],
        ) {
            Ok(text) => text,
            Err(e) => {
                failures.push(format!("{name}: fuzzylite refuses our .fis: {e}\n{fis}"));
                continue;
            }
        };
        // fuzzylite 6's FisImporter gives integral defuzzifiers its default resolution (100),
        // fuzzylite 7's (and ours) 1000: .fis has no key for it
        let theirs = theirs.replace(
            " 100\n",
            &format!(" {}\n", fuzzy::Defuzzifier::DEFAULT_RESOLUTION),
        );
        match Engine::from_fll_fuzzylite(&theirs) {
            Ok(theirs) => {
                let rows = dataset_inputs(&path.with_extension("fld"), engine.inputs().len());
                match agree(&ours, &theirs, &rows, 1e-9) {
                    Ok(()) => agreed += 1,
                    Err(e) => failures.push(format!("{name}: fuzzylite's reading differs: {e}")),
                }
            }
            Err(e) => failures.push(format!("{name}: fuzzylite's FLL: {e}\n{theirs}")),
        }
    }
    eprintln!(
        "this crate writes {written} of {} engines as .fis; fuzzylite reads {agreed} of them into \
         the same engine",
        fll.len()
    );
    assert!(written > 0);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The engines where pyfuzzylite 8 disagrees with this crate on a variant
/// (`crates/pysoftvision/tests/test_fuzzy_reference.py`), and the variants.
const PYFUZZYLITE_DEPARTURES: [&str; 3] = [
    "mamdani/matlab/tipper1.fll",
    "mamdani/octave/mamdani_tip_calculator.fll",
    "takagi_sugeno/octave/linear_tip_calculator.fll",
];

/// `(what, FLL text)` of the variants pyfuzzylite 8 evaluates differently from C++ fuzzylite:
/// Bisector (pyfuzzylite 8 takes the midpoint where the cumulative area is nearest one half;
/// C++ fuzzylite walks in from both ends and interpolates) and "not extremely" in consequents
/// (pyfuzzylite 8 modifies the consequent of every rule, so `not` turns a rule of degree 0 into
/// a full activation; C++ fuzzylite triggers only rules of positive degree). The resolution is
/// written out: fuzzylite 6's default is 100.
fn departing_variants(fll: &str) -> Vec<(&'static str, String)> {
    let resolution = format!(" {}", Defuzzifier::DEFAULT_RESOLUTION);
    let explicit = fll
        .lines()
        .map(|l| {
            if l.trim() == "defuzzifier: Centroid" {
                format!("{l}{resolution}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = Vec::new();
    if explicit.contains("defuzzifier: Centroid") {
        out.push((
            "Bisector",
            explicit.replace("defuzzifier: Centroid", "defuzzifier: Bisector"),
        ));
    }
    let hedged = explicit
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("rule:") {
                l.replace(" is ", " is not extremely ")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    out.push(("'not extremely'", hedged));
    out
}

#[test]
fn where_pyfuzzylite_departs_from_cpp_fuzzylite_this_engine_agrees_with_cpp() {
    let (Some(root), Some(examples)) = (reference(), fuzzylite_examples()) else {
        return;
    };
    let mut failures = Vec::new();
    for name in PYFUZZYLITE_DEPARTURES {
        for (what, fll) in departing_variants(&read(&examples.join(name))) {
            let engine = Engine::from_fll_fuzzylite(&fll).expect("the variant loads");
            let ni = engine.inputs().len();
            let rows = grid(&engine);
            let names: Vec<&str> = engine.input_names();
            let mut input = names.join(" ");
            for row in rows.chunks(ni) {
                input.push('\n');
                input.push_str(
                    &row.iter()
                        .map(|x| format!("{x:.17}"))
                        .collect::<Vec<_>>()
                        .join(" "),
                );
            }
            let fll_file = temp_file("departure.fll", &fll);
            let fld_file = temp_file("departure.fld", &input);
            let (Some(f), Some(d)) = (fll_file.to_str(), fld_file.to_str()) else {
                continue;
            };
            let cpp = fuzzylite(
                &root,
                &[
                    "-i",
                    f,
                    "-if",
                    "fll",
                    "-of",
                    "fld",
                    "-d",
                    d,
                    "-decimals",
                    "17",
                ],
            )
            .unwrap_or_else(|e| panic!("{name} {what}: {e}"));
            let cpp_rows: Vec<Vec<f64>> = cpp
                .lines()
                .skip(1)
                .filter(|l| !l.trim().is_empty())
                .map(|l| {
                    l.split_whitespace()
                        .map(|v| v.parse().unwrap_or(f64::NAN))
                        .collect()
                })
                .collect();
            assert_eq!(cpp_rows.len() * ni, rows.len(), "{name} {what}: {cpp}");
            // C++ fuzzylite 6 triggers a rule above its tolerance 1e-6, this crate (and the
            // reference datasets, `fuzzylite_conformance.rs`) above 0: rows with a rule of
            // degree in between are left out
            let mut state = engine.state();
            let (mut compared, mut skipped) = (0, 0);
            for (row, want) in rows.chunks(ni).zip(&cpp_rows) {
                let e = engine.evaluate(row, &mut state).expect("evaluates");
                if e.rule_activations.iter().any(|&d| d > 0.0 && d < 1e-6) {
                    skipped += 1;
                    continue;
                }
                compared += 1;
                for (k, (&got, &cpp)) in e.outputs.iter().zip(&want[ni..]).enumerate() {
                    if !close(got, cpp, 1e-9) {
                        failures.push(format!(
                            "{name} {what}: {row:?}: output {k} = {got}, C++ fuzzylite {cpp}"
                        ));
                    }
                }
            }
            eprintln!(
                "{name} {what}: {compared} grid points agree with C++ fuzzylite to 1e-9 \
                 ({skipped} with a rule of degree in (0, 1e-6) left out)"
            );
            assert!(
                compared * 2 > rows.len() / ni,
                "{name} {what}: too few compared"
            );
        }
    }
    failures.truncate(10);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Octave with its fuzzy-logic-toolkit, from `SOFTVISION_OCTAVE` (the `octave` program; the
/// toolkit is loaded with `pkg load`). Not installed by `scripts/test`: skipped without it.
fn octave() -> Option<PathBuf> {
    match std::env::var_os("SOFTVISION_OCTAVE") {
        Some(p) => Some(PathBuf::from(p)),
        None => {
            eprintln!(
                "skipped: set SOFTVISION_OCTAVE to an octave with the fuzzy-logic-toolkit \
                 package (Debian: octave-fuzzy-logic-toolkit)"
            );
            None
        }
    }
}

/// `rows` input rows inside every input's range (Octave's `evalfis` refuses values outside):
/// input `j` of row `r` at fraction `T[(r + 2j) % 5]` of its range.
fn interior_points(engine: &Engine, rows: usize) -> Vec<f64> {
    const T: [f64; 5] = [0.13, 0.31, 0.5, 0.69, 0.87];
    let mut x = Vec::new();
    for r in 0..rows {
        for (j, v) in engine.inputs().iter().enumerate() {
            x.push(v.minimum + T[(r + 2 * j) % T.len()] * (v.maximum - v.minimum));
        }
    }
    x
}

/// `.fis` text with the integral defuzzifier at `resolution` (the `% softvision:` comment this
/// crate reads back; MATLAB and Octave skip it).
fn with_resolution(fis: &str, resolution: usize) -> String {
    let mut out = String::new();
    for line in fis.lines() {
        if line.starts_with("% softvision: Resolution=") {
            continue;
        }
        out.push_str(line);
        out.push('\n');
        if line.starts_with("DefuzzMethod=") {
            out.push_str(&format!("% softvision: Resolution={resolution}\n"));
        }
    }
    out
}

/// One line of Octave's answers: `TAG k rest`.
fn octave_lines<'a>(text: &'a str, tag: &str) -> std::collections::HashMap<usize, &'a str> {
    text.lines()
        .filter_map(|l| {
            let rest = l.strip_prefix(tag)?.strip_prefix(' ')?;
            let (k, rest) = rest.split_once(' ').unwrap_or((rest, ""));
            Some((k.parse().ok()?, rest))
        })
        .collect()
}

/// What Octave's fuzzy-logic-toolkit (0.4.6) cannot read in a `.fis` fuzzylite reads.
fn beyond_octave(fis: &str) -> Option<&'static str> {
    fis.contains(":'function',")
        .then_some("MATLAB and Octave have no membership function of a formula")
}

/// Where the toolkit's `evalfis` computes something else than fuzzylite for the same `.fis`.
fn octave_departs(fis: &str) -> Option<&'static str> {
    let rules = fis.split_once("[Rules]").map_or("", |(_, r)| r);
    let hedged = rules.lines().any(|l| {
        l.split(['(', ','])
            .take(2)
            .flat_map(str::split_whitespace)
            .any(|code| code.contains('.') && !code.ends_with(".0"))
    });
    if hedged {
        // evalmf raises a membership to the power h of the fraction (.3 is x³, fuzzylite's
        // extremely is 2x² below one half); a Sugeno consequent's hedge makes the degree w^(1/h)
        return Some("hedges: the toolkit's are powers (.3 = x^3), in Sugeno consequents w^(1/h)");
    }
    if fis.contains("DefuzzMethod='bisector'") {
        return Some("the toolkit's bisector returns the index of a sample, not its x");
    }
    None
}

#[test]
fn octave_reads_the_fis_this_crate_writes() {
    let Some(octave) = octave() else { return };
    // what to write: the paper's controller, pyfuzzylite 8's engines, Octave's own examples
    // (name, engine, the .fis it was read from)
    let mut cases: Vec<(String, Engine, Option<PathBuf>)> = vec![(
        "paper_servo_controller".to_string(),
        fuzzy::examples::paper_servo_controller().expect("the paper's controller builds"),
        None,
    )];
    if let Some(examples) = fuzzylite_examples() {
        let mut fll = Vec::new();
        files(&examples, "fll", &mut fll);
        for path in &fll {
            let name = path.strip_prefix(&examples).unwrap_or(path).display();
            let e = Engine::from_fll_fuzzylite(&read(path)).expect("pyfuzzylite's FLL loads");
            cases.push((format!("pyfuzzylite/{name}"), e, None));
        }
    }
    if let Some(root) = reference() {
        let mut fis = Vec::new();
        files(&root.join("usr/share/octave"), "fis", &mut fis);
        for path in &fis {
            let name = path.file_name().unwrap_or_default().to_string_lossy();
            let e = Engine::from_fis(&read(path)).expect("Octave's example loads");
            cases.push((format!("octave/{name}"), e, Some(path.clone())));
        }
    }
    // Octave's evalfis samples an output at `points` (linspace, trapezoids); this crate at
    // `points - 1` midpoints: both converge to the integral, their difference is O(h²)
    let points = 10001;
    let dir = std::env::temp_dir().join(format!("softvision-octave-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary folder");
    let mut written = Vec::new();
    let mut script = String::from("pkg load fuzzy-logic-toolkit;\n");
    for (name, engine, original) in &cases {
        let fis = match engine.to_fis() {
            Ok(fis) => fis,
            Err(e) => {
                eprintln!("{name}: not written: {e}");
                continue;
            }
        };
        let k = written.len();
        let file = dir.join(format!("{k}.fis"));
        std::fs::write(&file, &fis).expect("temporary file");
        let x = interior_points(engine, 5);
        let ni = engine.inputs().len();
        let matrix = x
            .chunks(ni.max(1))
            .map(|r| {
                r.iter()
                    .map(|v| format!("{v:.17e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect::<Vec<_>>()
            .join("; ");
        // the inputs and the case's name beside it, for running Octave on one file by hand
        std::fs::write(dir.join(format!("{k}.in")), matrix.replace("; ", "\n"))
            .expect("temporary file");
        std::fs::write(dir.join(format!("{k}.name")), name).expect("temporary file");
        script.push_str(&format!(
            "try; fis = readfis('{f}'); printf('READ {k} ok\\n'); \
             catch err; printf('READ {k} %s\\n', strrep(err.message, \"\\n\", ' ')); end_try_catch\n\
             try; y = evalfis([{matrix}], fis, {points}); printf('EVAL {k}'); printf(' %.17g', y'); printf('\\n'); \
             catch err; printf('EVALERR {k} %s\\n', strrep(err.message, \"\\n\", ' ')); end_try_catch\n\
             clear fis;\n",
            f = file.display()
        ));
        // Octave's example as shipped, against its round trip through this crate
        if let Some(o) = original {
            script.push_str(&format!(
                "try; y = evalfis([{matrix}], readfis('{o}'), {points}); printf('ORIG {k}'); \
                 printf(' %.17g', y'); printf('\\n'); \
                 catch err; printf('ORIGERR {k} %s\\n', strrep(err.message, \"\\n\", ' ')); \
                 end_try_catch\n",
                o = o.display()
            ));
        }
        written.push((name.clone(), fis, x));
    }
    eprintln!(
        "the .fis files, inputs and Octave script: {}",
        dir.display()
    );
    let script_file = dir.join("run.m");
    std::fs::write(&script_file, &script).expect("temporary file");
    let out = Command::new(&octave)
        .args(["--no-gui", "--no-window-system", "--quiet", "--norc"])
        .arg(&script_file)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", octave.display()));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let read_answers = octave_lines(&stdout, "READ");
    let evaluated = octave_lines(&stdout, "EVAL");
    let refused = octave_lines(&stdout, "EVALERR");
    let originals = octave_lines(&stdout, "ORIG");
    let mut round_trips = 0;
    let (mut accepted, mut agreed, mut compared) = (0, 0, 0);
    let mut failures = Vec::new();
    for (k, (name, fis, x)) in written.iter().enumerate() {
        match read_answers.get(&k) {
            Some(&"ok") => accepted += 1,
            Some(why) => {
                match beyond_octave(fis) {
                    Some(known) => eprintln!("{name}: readfis refuses it ({known}): {why}"),
                    None => {
                        failures.push(format!("{name}: readfis refuses our .fis: {why}\n{fis}"))
                    }
                }
                continue;
            }
            None => {
                failures.push(format!(
                    "{name}: no answer from Octave: {}",
                    String::from_utf8_lossy(&out.stderr)
                ));
                continue;
            }
        }
        let Some(values) = evaluated.get(&k) else {
            eprintln!(
                "{name}: evalfis: {}",
                refused.get(&k).copied().unwrap_or("no answer")
            );
            continue;
        };
        let numbers = |text: &str| -> Vec<f64> {
            text.split_whitespace()
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        };
        let theirs = numbers(values);
        if cases.iter().any(|c| c.0 == *name && c.2.is_some()) {
            // the same evaluator on the shipped file and on ours: the same numbers
            match originals.get(&k) {
                Some(shipped) if numbers(shipped) == theirs => round_trips += 1,
                Some(shipped) => failures.push(format!(
                    "{name}: Octave evaluates the shipped file to {shipped}, our round trip to {values}"
                )),
                None => failures.push(format!("{name}: Octave cannot evaluate the shipped file")),
            }
        }
        let ours = Engine::from_fis(&with_resolution(fis, points - 1)).expect("reads back");
        let ni = ours.inputs().len().max(1);
        let no = ours.outputs().len();
        let mut worst = 0.0f64;
        let mut diffs = Vec::new();
        for (r, row) in x.chunks(ni).enumerate() {
            let y = ours.evaluate_once(row).expect("evaluates");
            for (o, &got) in y.iter().enumerate() {
                let want = theirs.get(r * no + o).copied().unwrap_or(f64::NAN);
                let d = (got - want).abs() / want.abs().max(1.0);
                if !close(got, want, 1e-6) {
                    diffs.push(format!("{row:?} output {o}: {got} against Octave's {want}"));
                }
                if d.is_finite() {
                    worst = worst.max(d);
                }
            }
        }
        compared += 1;
        if diffs.is_empty() {
            agreed += 1;
            eprintln!("{name}: evalfis agrees (largest difference {worst:.1e})");
        } else if let Some(known) = octave_departs(fis) {
            eprintln!("{name}: evalfis differs ({known}): {}", diffs.join("; "));
        } else {
            failures.push(format!("{name}: evalfis differs: {}", diffs.join("; ")));
        }
    }
    eprintln!(
        "readfis accepts {accepted} of the {} .fis files this crate writes ({} cases); evalfis \
         evaluates {compared}, {agreed} agree to 1e-6; {round_trips} round trips of Octave's \
         examples evaluate as the shipped files",
        written.len(),
        cases.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
