//! The `softvision` binary, driven as a user would.

use std::process::Command;

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
}

#[test]
fn version_names_the_package_version() {
    let out = softvision().arg("--version").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.trim(),
        format!("softvision {}", env!("CARGO_PKG_VERSION"))
    );
}

#[test]
fn lab_reports_statistics_of_an_image_file() {
    let dir = std::env::temp_dir().join(format!("softvision-cli-lab-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("white.png");
    image::RgbImage::from_pixel(8, 4, image::Rgb([255, 255, 255]))
        .save(&path)
        .unwrap();
    let out = softvision()
        .arg("lab")
        .arg(&path)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["width"], 8);
    assert!((v["mean"][0].as_f64().unwrap() - 100.0).abs() < 1e-3);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_file_that_is_not_an_image_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("softvision-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("not-an-image.png");
    std::fs::write(&path, b"hello").unwrap();
    let out = softvision().arg("lab").arg(&path).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot read") && err.contains("not-an-image.png"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A fresh directory under the system temp dir, named for the test and this process.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("softvision-cli-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr_of(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Runs `cmd` and returns its output, failing the test with its stderr if it did not succeed.
fn succeeds(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    out
}

#[test]
fn circles_finds_a_drawn_disc_with_sub_pixel_accuracy() {
    let dir = scratch("circles");
    let (cx, cy, r) = (100.0f32, 90.0f32, 40.0f32);
    // A dark disc on white, sampled 4×4 per pixel so its edge is anti-aliased; pixel centres at
    // integer coordinates, ga-circle's convention.
    let img = image::GrayImage::from_fn(200, 200, |x, y| {
        let inside = (0..16)
            .filter(|k| {
                let offset = |i: u32| i as f32 / 4.0 - 0.375;
                let (sx, sy) = (x as f32 + offset(k % 4), y as f32 + offset(k / 4));
                (sx - cx).hypot(sy - cy) < r
            })
            .count();
        image::Luma([(255 - inside * 255 / 16) as u8])
    });
    let path = dir.join("disc.png");
    img.save(&path).unwrap();
    let overlay = dir.join("found.png");
    let out = succeeds(
        softvision()
            .arg("circles")
            .arg(&path)
            .args([
                "--min-radius",
                "10",
                "--max-radius",
                "80",
                "--json",
                "--overlay",
            ])
            .arg(&overlay),
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &v["circles"].as_array().unwrap()[0];
    let at = |k: &str| c[k].as_f64().unwrap() as f32;
    assert!((at("center_x") - cx).abs() < 0.5, "{c}");
    assert!((at("center_y") - cy).abs() < 0.5, "{c}");
    assert!((at("radius") - r).abs() < 0.5, "{c}");
    assert!(image::open(&overlay).is_ok());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fuzzy_paper_controller_round_trips_through_eval() {
    let dir = scratch("fuzzy");
    let out = succeeds(softvision().args(["fuzzy", "paper"]));
    let fll = dir.join("paper.fll");
    std::fs::write(&fll, &out.stdout).unwrap();
    let eval = |error: &str| {
        let out = succeeds(softvision().args(["fuzzy", "eval"]).arg(&fll).args([
            "--input",
            &format!("Error={error}"),
            "--input",
            "Velocity=5",
            "--json",
        ]));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["outputs"]["Correction"].as_f64().unwrap()
    };
    // The BIOFAM is antisymmetric in the error: a correction of the opposite sign.
    let (left, right) = (eval("-60"), eval("60"));
    assert!(left < 0.0 && right > 0.0, "{left} {right}");
    let out = softvision()
        .args(["fuzzy", "eval"])
        .arg(&fll)
        .args(["--input", "Error=abc"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(stderr_of(&out).contains("not a number"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Starts `softvision emulate WHICH --tcp 127.0.0.1:0` for a few seconds and returns the child
/// and the address it printed.
fn emulator(which: &str) -> (std::process::Child, String) {
    use std::io::BufRead;
    let mut child = softvision()
        .args(["emulate", which, "--tcp", "127.0.0.1:0", "--seconds", "20"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    let stdout = child.stdout.take().unwrap();
    std::io::BufReader::new(stdout)
        .read_line(&mut line)
        .unwrap();
    let address = line.trim().to_string();
    assert!(address.starts_with("tcp://127.0.0.1:"), "{address:?}");
    (child, address)
}

#[test]
fn robot_and_camera_commands_drive_their_emulators() {
    let (mut robot, address) = emulator("p3at");
    let out = succeeds(softvision().args(["robot", "status", &address, "--json"]));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["class"], "Pioneer");
    assert_eq!(v["sonar_mm"].as_array().unwrap().len(), 16);
    succeeds(softvision().args([
        "robot",
        "drive",
        &address,
        "--velocity",
        "200",
        "--seconds",
        "1",
    ]));
    robot.kill().ok();
    robot.wait().ok();

    let (mut camera, address) = emulator("evi-d30");
    succeeds(softvision().args(["camera", &address, "pan-tilt", "10", "5"]));
    let out = succeeds(softvision().args(["camera", &address, "position"]));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("pan 10.00°") && text.contains("tilt 5.00°"),
        "{text}"
    );
    camera.kill().ok();
    camera.wait().ok();

    // Nobody listening: a clear error, not a hang.
    let out = softvision()
        .args(["robot", "status", "tcp://127.0.0.1:1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        stderr_of(&out).contains("127.0.0.1:1"),
        "{}",
        stderr_of(&out)
    );
}

#[test]
fn reproduce_tracking_quick_writes_its_results() {
    let dir = scratch("reproduce");
    succeeds(
        softvision()
            .args(["reproduce", "tracking", "--quick", "--out"])
            .arg(&dir),
    );
    let written: Vec<String> = walk(&dir);
    assert!(
        written.iter().any(|p| p.ends_with("summary.json")),
        "{written:?}"
    );
    assert!(written.iter().any(|p| p.ends_with(".png")), "{written:?}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Every file under `dir`, as paths relative to it.
fn walk(dir: &std::path::Path) -> Vec<String> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if let Ok(rel) = p.strip_prefix(dir) {
                files.push(rel.display().to_string());
            }
        }
    }
    files
}
