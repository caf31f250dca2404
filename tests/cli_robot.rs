//! `softvision robot`, `camera` and `emulate`, driven as a user would: closed pipes, a full
//! disk, options out of range, VISCA over IP, error text that does not repeat itself.

use std::io::BufRead;
use std::process::{Command, Output, Stdio};

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
}

fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// An emulator child serving for `seconds`; killed on drop.
struct Emulator {
    child: std::process::Child,
    address: String,
}

impl Drop for Emulator {
    fn drop(&mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

fn emulator(args: &[&str]) -> Emulator {
    let mut child = softvision()
        .arg("emulate")
        .args(args)
        .args(["--seconds", "30"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    let stdout = child.stdout.take().unwrap();
    std::io::BufReader::new(stdout)
        .read_line(&mut line)
        .unwrap();
    let address = line.trim().to_string();
    assert!(!address.is_empty(), "the emulator printed its address");
    Emulator { child, address }
}

/// Runs `cmd` with its stdout a pipe whose reader is already gone.
fn with_closed_stdout(cmd: &mut Command) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

fn with_full_stdout(cmd: &mut Command) -> Output {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    cmd.stdout(full).stderr(Stdio::piped()).output().unwrap()
}

fn quiet_end(out: &Output) {
    use std::os::unix::process::ExitStatusExt;
    let code = out.status.code().or(out.status.signal().map(|s| 128 + s));
    assert!(
        matches!(code, Some(0) | Some(141)),
        "a closed pipe ends quietly: {:?} {}",
        out.status,
        stderr_of(out)
    );
    // Diagnostics (an emulator's "serving on …") may still go to stderr; no error, no panic.
    let err = stderr_of(out);
    assert!(!err.contains("error") && !err.contains("panicked"), "{err}");
}

fn one_line_error(out: &Output, needle: &str) {
    let err = stderr_of(out);
    assert!(!out.status.success());
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err}");
}

#[test]
fn robot_status_on_a_closed_pipe_and_a_full_disk() {
    let emu = emulator(&["p3at", "--tcp", "127.0.0.1:0"]);
    for json in [false, true] {
        let mut cmd = softvision();
        cmd.args(["robot", "status", &emu.address]);
        if json {
            cmd.arg("--json");
        }
        quiet_end(&with_closed_stdout(&mut cmd));
        let mut cmd = softvision();
        cmd.args(["robot", "status", &emu.address]);
        one_line_error(&with_full_stdout(&mut cmd), "No space left on device");
    }
    let mut cmd = softvision();
    cmd.args(["robot", "drive", &emu.address, "--seconds", "0.3"]);
    quiet_end(&with_closed_stdout(&mut cmd));
}

#[test]
fn camera_and_emulate_on_a_closed_pipe_and_a_full_disk() {
    let emu = emulator(&["evi-d30", "--tcp", "127.0.0.1:0"]);
    let mut cmd = softvision();
    cmd.args(["camera", &emu.address, "position"]);
    quiet_end(&with_closed_stdout(&mut cmd));
    let mut cmd = softvision();
    cmd.args(["camera", &emu.address, "zoom", "300"]);
    one_line_error(&with_full_stdout(&mut cmd), "No space left on device");
    for device in ["p3at", "evi-d30"] {
        let mut cmd = softvision();
        cmd.args([
            "emulate",
            device,
            "--tcp",
            "127.0.0.1:0",
            "--seconds",
            "0.2",
        ]);
        quiet_end(&with_closed_stdout(&mut cmd));
        let mut cmd = softvision();
        cmd.args([
            "emulate",
            device,
            "--tcp",
            "127.0.0.1:0",
            "--seconds",
            "0.2",
        ]);
        one_line_error(&with_full_stdout(&mut cmd), "No space left on device");
    }
}

#[test]
fn options_out_of_range_are_errors_that_say_the_range() {
    let emu = emulator(&["p3at", "--tcp", "127.0.0.1:0"]);
    let out = softvision()
        .args(["robot", "drive", &emu.address, "--velocity", "99999"])
        .output()
        .unwrap();
    one_line_error(&out, "--velocity must be within ±1200 mm/s");
    let out = softvision()
        .args(["robot", "drive", &emu.address, "--rotation", "-400"])
        .output()
        .unwrap();
    one_line_error(&out, "--rotation must be within ±300 deg/s");
    drop(emu);

    let cam = emulator(&["evi-d30", "--tcp", "127.0.0.1:0"]);
    let out = softvision()
        .args([
            "camera",
            &cam.address,
            "pan-tilt",
            "10",
            "0",
            "--speed",
            "1000",
        ])
        .output()
        .unwrap();
    one_line_error(&out, "at most 80 deg/s");
    let out = softvision()
        .args([
            "camera",
            &cam.address,
            "pan-tilt",
            "10",
            "0",
            "--speed",
            "0",
        ])
        .output()
        .unwrap();
    one_line_error(&out, "--speed must be more than 0");
    // Above tilt's maximum: it runs, with a warning that names the limit.
    let out = softvision()
        .args([
            "camera",
            &cam.address,
            "pan-tilt",
            "10",
            "5",
            "--speed",
            "60",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    let err = stderr_of(&out);
    assert!(
        err.contains("warning") && err.contains("50.0 deg/s"),
        "{err}"
    );
    // Zoom limits in decimal, not hex.
    let out = softvision()
        .args(["camera", &cam.address, "zoom", "5000"])
        .output()
        .unwrap();
    let err = stderr_of(&out);
    assert!(!out.status.success() && err.contains("1023"), "{err}");
    assert!(!err.contains("0x"), "{err}");
    let out = softvision()
        .args(["emulate", "evi-d30", "--time-scale", "-1"])
        .output()
        .unwrap();
    one_line_error(&out, "--time-scale must be 0 (paused) to 1000");
}

#[test]
fn camera_over_visca_over_ip() {
    let emu = emulator(&["evi-d30", "--udp", "127.0.0.1:0"]);
    assert!(
        emu.address.starts_with("udp://127.0.0.1:"),
        "{}",
        emu.address
    );
    let out = softvision()
        .args(["camera", &emu.address, "pan-tilt", "-20", "4"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(text.contains("pan -20.00° tilt 4.00°"), "{text}");
}

#[test]
fn connection_errors_say_each_thing_once() {
    let out = softvision()
        .args(["robot", "status", "tcp://127.0.0.1:1"])
        .output()
        .unwrap();
    one_line_error(&out, "127.0.0.1:1");
    let err = stderr_of(&out);
    assert_eq!(err.matches("Connection refused").count(), 1, "{err}");
    let out = softvision()
        .args(["camera", "tcp://127.0.0.1:1", "position"])
        .output()
        .unwrap();
    let err = stderr_of(&out);
    assert_eq!(err.matches("Connection refused").count(), 1, "{err}");
}
