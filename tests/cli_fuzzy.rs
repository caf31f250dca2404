//! `softvision fuzzy`: bad input is a clear error with exit code 2, never an empty success or a
//! panic, and output to a closed pipe does not panic.

use std::io::Read;
use std::path::PathBuf;
use std::process::{Command, Stdio};

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softvision-cli-fuzzy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn empty_and_comment_only_engine_files_exit_2() {
    for (name, text) in [
        ("empty.fll", ""),
        ("comments.fll", "# nothing here\n\n# at all\n"),
        ("empty.fis", "\n"),
        ("comments.fis", "% MATLAB comment\n# fuzzylite comment\n"),
    ] {
        let path = scratch(name, text);
        let out = softvision()
            .args(["fuzzy", "eval"])
            .arg(&path)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}: {out:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("no engine in {}", path.display())),
            "{name}: {err}"
        );
        assert!(out.stdout.is_empty(), "{name}");
    }
}

#[test]
fn plot_resolution_outside_its_range_is_an_error_naming_the_range() {
    let fll = scratch("paper.fll", "");
    for bad in ["0", "1", "401"] {
        let out = softvision()
            .args(["fuzzy", "plot"])
            .arg(&fll)
            .args(["--out", "/nonexistent", "--resolution", bad])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--resolution {bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("2..=400"), "--resolution {bad}: {err}");
    }
}

#[test]
fn a_closed_stdout_does_not_panic() {
    let mut child = softvision()
        .args(["fuzzy", "paper"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the first write
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(status.code(), Some(101), "{err}");
}

#[test]
fn a_fis_error_names_its_line_and_column() {
    let path = scratch(
        "bad_operator.fis",
        "[System]\nName='x'\n  AndMethod='lukasiewicz'\n",
    );
    let out = softvision()
        .args(["fuzzy", "eval"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("line 3, column 13") && err.contains("unknown AndMethod 'lukasiewicz'"),
        "{err}"
    );
}

/// `fuzzy eval FILE` at one input, the output line.
fn eval_at(file: &std::path::Path, error: f64, velocity: f64) -> String {
    let out = softvision()
        .args(["fuzzy", "eval"])
        .arg(file)
        .args([
            "--input",
            &format!("Error={error}"),
            "--input",
            &format!("Velocity={velocity}"),
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    String::from_utf8(out.stdout).unwrap()
}

/// `softvision fuzzy convert FILE ARGS...`.
fn convert(file: &std::path::Path, args: &[&std::ffi::OsStr]) -> std::process::Output {
    softvision()
        .args(["fuzzy", "convert"])
        .arg(file)
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn convert_goes_fll_to_fis_and_back_to_the_same_engine() {
    let paper = softvision().args(["fuzzy", "paper"]).output().unwrap();
    assert!(paper.status.success());
    // its own directory: other tests here clean theirs up
    let dir = std::env::temp_dir().join(format!(
        "softvision-cli-fuzzy-convert-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let fll = dir.join("paper.fll");
    std::fs::write(&fll, &paper.stdout).unwrap();
    let fis = fll.with_extension("fis");
    let back = fll.with_file_name("paper_back.fll");
    // the output file's extension picks the format
    let out = convert(&fll, &["-o".as_ref(), fis.as_os_str()]);
    assert!(out.status.success(), "{out:?}");
    let text = std::fs::read_to_string(&fis).unwrap();
    assert!(
        text.starts_with("[System]") && text.contains("Type='sugeno'"),
        "{text}"
    );
    // from .fis the default is FLL, on stdout
    let out = convert(&fis, &[]);
    assert!(out.status.success(), "{out:?}");
    std::fs::write(&back, &out.stdout).unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("Engine:"));
    for (e, v) in [(-12.0, 3.0), (40.5, 0.0), (0.0, 17.25), (-150.0, 29.0)] {
        let want = eval_at(&fll, e, v);
        assert_eq!(eval_at(&fis, e, v), want, "({e}, {v})");
        assert_eq!(eval_at(&back, e, v), want, "({e}, {v})");
    }
    // --to wins over the extension; an unknown format is clap's error, exit 2
    let out = convert(&fll, &["--to".as_ref(), "fis".as_ref()]);
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("[System]"));
    let out = convert(&fll, &["--to".as_ref(), "json".as_ref()]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
}
