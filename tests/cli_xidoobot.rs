//! `softvision xidoobot`: a run on the emulators writes the log, the plot and the animation;
//! bad arguments are clear errors.

use std::process::Command;

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
}

#[test]
fn a_simulated_run_writes_log_plot_and_gif() {
    let dir = std::env::temp_dir().join(format!("softvision-xidoobot-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = softvision()
        .args(["xidoobot", "--seconds", "8", "--motion", "ramp", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("33 steps (33 found)"), "{stdout}");
    assert!(stdout.contains("collided: false"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("xidoobot.csv")).unwrap();
    assert_eq!(csv.lines().count(), 34);
    assert!(csv.starts_with("step,time_s,found,"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("xidoobot.json")).unwrap()).unwrap();
    assert_eq!(json["steps"].as_array().unwrap().len(), 33);
    assert_eq!(json["paper_table3"]["ramp_steady_state_px"], 0.17);
    let png = std::fs::read(dir.join("pixel_error.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let gif = std::fs::read(dir.join("camera.gif")).unwrap();
    assert_eq!(&gif[..3], b"GIF");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arguments_are_clear_errors() {
    for (args, needle) in [
        (vec!["xidoobot", "--motion", "zigzag"], "unknown motion"),
        (vec!["xidoobot", "--detector", "sonar"], "unknown detector"),
        (
            vec!["xidoobot", "--controller", "/no/such.fll"],
            "not proportional, fuzzy or a readable FLL file",
        ),
        (vec!["xidoobot", "--seconds", "0"], "seconds"),
        (
            vec!["xidoobot", "--frames", "/tmp"],
            "--frames needs --camera and --robot",
        ),
        (vec!["xidoobot", "--camera", "tcp://127.0.0.1:1"], "--robot"),
    ] {
        let out = softvision().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}

#[test]
fn no_device_listening_is_an_error_not_a_hang() {
    let out = softvision()
        .args([
            "xidoobot",
            "--camera",
            "tcp://127.0.0.1:1",
            "--robot",
            "tcp://127.0.0.1:1",
            "--seconds",
            "1",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("camera"));
}

#[test]
fn help_says_the_camera_has_no_watchdog_and_what_the_loop_does() {
    let out = softvision().args(["xidoobot", "--help"]).output().unwrap();
    assert!(out.status.success());
    // Clap re-wraps the text: compare with single spaces.
    let help = String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    for needle in [
        "no watchdog",
        "first commands are a pan-tilt stop and",
        "every exit",
    ] {
        assert!(help.contains(needle), "--help lacks {needle:?}:\n{help}");
    }
}
