//! The exit-code contract (`src/cli/mod.rs`, `exit_code`): 2 when the request itself is wrong
//! (a flag, an input file, a parameter the library refuses), 1 when a valid request failed
//! while working (a robot that does not answer), so a script can tell "fix the command" from
//! "try again". Each case is one a user meets on a first try.

use std::path::PathBuf;
use std::process::Command;

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softvision-exit-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `args`, expects `code`, one `softvision: error:` line (or clap's `error:`) naming
/// `needle`, and no panic.
fn expect(args: &[&str], code: i32, needle: &str) {
    let out = softvision().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

#[test]
fn bad_input_exits_2() {
    let dir = scratch("bad");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let frame = frames.join("f000.png");
    image::RgbImage::from_pixel(40, 30, image::Rgb([200, 30, 30]))
        .save(&frame)
        .unwrap();
    let not_an_image = dir.join("notes.png");
    std::fs::write(&not_an_image, "not a png").unwrap();
    let (empty, frames, frame, not_an_image) = (
        empty.to_str().unwrap(),
        frames.to_str().unwrap(),
        frame.to_str().unwrap(),
        not_an_image.to_str().unwrap(),
    );
    let missing = dir.join("missing.png");
    let missing = missing.to_str().unwrap();

    expect(&["circles", missing], 2, "cannot read");
    expect(&["circles", not_an_image], 2, "cannot read");
    expect(
        &["circles", frame, "--min-radius", "20", "--max-radius", "5"],
        2,
        "max_radius",
    );
    expect(&["lab", missing], 2, "cannot read");
    expect(
        &["track", "--frames", empty, "--roi", "1,1,3,3"],
        2,
        "no PNG",
    );
    expect(
        &["track", "--frames", frames, "--roi", "30,20,30,30"],
        2,
        "not inside",
    );
    expect(&["track", "--frames", frames], 2, "--roi");
    expect(
        &[
            "track",
            "--frames",
            frames,
            "--roi",
            "1,1,3,3",
            "--save-model",
            &format!("{empty}/x/m.json"),
        ],
        2,
        "does not exist",
    );
    // `--length`, `--seed` and `--out` belong to `--synthetic`: with `--frames` they would be
    // ignored without a word, so clap refuses them.
    for flag in [["--length", "5"], ["--seed", "3"], ["--out", empty]] {
        let mut args = vec!["track", "--frames", frames, "--roi", "1,1,3,3"];
        args.extend(flag);
        expect(&args, 2, "cannot be used with");
    }
    expect(
        &["emulate", "evi-d30", "--time-scale", "-1"],
        2,
        "--time-scale",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_robot_that_is_not_there_exits_1() {
    // A port nobody listens on: the request is well formed, the robot is not reachable.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("tcp://127.0.0.1:{port}");
    expect(&["robot", "status", &addr], 1, "softvision: error:");
}
