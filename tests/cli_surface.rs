//! The CLI's surface, driven as a user's shell drives it: a reader that stops early
//! (`| head -1`, `| true`), a full disk (`> /dev/full`), and the error line a user reads.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("softvision-surface-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A small image for `lab`, saved in the format its extension names.
fn image_file(dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(name);
    image::RgbImage::from_fn(16, 8, |x, y| {
        image::Rgb([(x * 16) as u8, (y * 32) as u8, 128])
    })
    .save(&path)
    .unwrap();
    path
}

/// `| true`: stdout is a pipe whose reader has already gone before the command starts, so the
/// command's first write meets the closed pipe (no race with how fast it prints).
fn with_closed_stdout(cmd: &mut Command) -> Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    cmd.stdout(Stdio::from(writer))
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

/// `> /dev/full`: every write to stdout fails with ENOSPC.
fn with_full_stdout(cmd: &mut Command) -> Output {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    cmd.stdout(Stdio::from(full))
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

/// `| head -1`: read one line, then close the pipe while the command may still be printing.
fn first_line_then_close(cmd: &mut Command) -> (String, Output) {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    // The reader is dropped here: the rest of the command's output meets a closed pipe.
    (line, child.wait_with_output().unwrap())
}

fn assert_quiet_success(out: &Output, what: &str) {
    let err = stderr_of(out);
    assert_eq!(out.status.code(), Some(0), "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    assert!(!err.contains("error"), "{what}: {err}");
}

/// A full stdout is exactly one line on stderr, naming stdout and the OS's reason, exit 1.
fn assert_one_line_disk_full_error(out: &Output, what: &str) {
    let err = stderr_of(out);
    assert_eq!(out.status.code(), Some(1), "{what}: {err}");
    assert_eq!(err.lines().count(), 1, "{what}: {err}");
    assert!(
        err.starts_with("softvision: error: cannot write to stdout: No space left on device"),
        "{what}: {err}"
    );
}

#[test]
fn lab_ends_quietly_when_the_reader_has_gone() {
    let dir = scratch("lab-pipe");
    let img = image_file(&dir, "a.png");
    let out = with_closed_stdout(softvision().arg("lab").arg(&img));
    assert_quiet_success(&out, "lab | true");
    let out = with_closed_stdout(softvision().arg("lab").arg(&img).arg("--json"));
    assert_quiet_success(&out, "lab --json | true");
    let (line, out) = first_line_then_close(softvision().arg("lab").arg(&img));
    assert_eq!(line.trim(), "16x8 pixels");
    assert_quiet_success(&out, "lab | head -1");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn lab_on_a_full_disk_is_a_one_line_error() {
    let dir = scratch("lab-full");
    let img = image_file(&dir, "a.png");
    let out = with_full_stdout(softvision().arg("lab").arg(&img));
    assert_one_line_disk_full_error(&out, "lab > /dev/full");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn help_ends_quietly_on_a_closed_pipe_and_fails_on_a_full_disk() {
    for args in [&["--help"][..], &["lab", "--help"], &["--version"]] {
        let out = with_closed_stdout(softvision().args(args));
        assert_quiet_success(&out, &format!("{args:?} | true"));
        let (line, out) = first_line_then_close(softvision().args(args));
        assert!(!line.is_empty(), "{args:?}");
        assert_quiet_success(&out, &format!("{args:?} | head -1"));
        let out = with_full_stdout(softvision().args(args));
        assert_one_line_disk_full_error(&out, &format!("{args:?} > /dev/full"));
    }
    // Help on a terminal-less stdout is plain text (no colour codes in a pipe).
    let out = softvision().arg("--help").output().unwrap();
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    assert!(help.contains("Usage: softvision"), "{help}");
    assert!(!help.contains('\u{1b}'), "{help}");
}

#[test]
fn a_usage_error_still_goes_to_stderr_with_exit_2() {
    let out = softvision().arg("no-such-command").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert!(stderr_of(&out).contains("no-such-command"));
}

#[test]
fn reproduce_quick_writes_every_result_when_the_reader_has_gone() {
    let dir = scratch("reproduce-pipe");
    let out = with_closed_stdout(
        softvision()
            .args(["reproduce", "--quick", "--out"])
            .arg(&dir),
    );
    let err = stderr_of(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // The results do not depend on anyone reading stdout.
    for file in [
        "tracking/tracking.csv",
        "circles/fig9.png",
        "report.md",
        "report.html",
    ] {
        assert!(dir.join(file).is_file(), "{file} missing; stderr: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn reproduce_quick_stops_with_one_line_on_a_full_disk() {
    let dir = scratch("reproduce-full");
    let out = with_full_stdout(
        softvision()
            .args(["reproduce", "--quick", "--out"])
            .arg(&dir),
    );
    let err = stderr_of(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let last = err.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("softvision: error: cannot write to stdout: No space left on device"),
        "{err}"
    );
    assert_eq!(err.matches("softvision: error").count(), 1, "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn lab_reads_png_jpeg_bmp_and_tiff() {
    let dir = scratch("formats");
    let mut means = Vec::new();
    for name in ["a.png", "a.jpg", "a.jpeg", "a.bmp", "a.tif", "a.tiff"] {
        let img = image_file(&dir, name);
        let out = softvision()
            .arg("lab")
            .arg(&img)
            .arg("--json")
            .output()
            .unwrap();
        assert!(out.status.success(), "{name}: {}", stderr_of(&out));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(
            (v["width"].as_u64(), v["height"].as_u64()),
            (Some(16), Some(8)),
            "{name}"
        );
        means.push((name, v["mean"][0].as_f64().unwrap()));
    }
    // The lossless formats decode to the same pixels; JPEG to nearly the same.
    let png = means[0].1;
    for (name, l) in &means {
        let tolerance = if name.contains("jp") { 1.0 } else { 1e-9 };
        assert!(
            (l - png).abs() <= tolerance,
            "{name}: L mean {l} vs PNG {png}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
