//! `softvision circles` as a user runs it: the automatic edge choice in `--json`, the overlay
//! with scores, options outside their range, a closed stdout.

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "softvision-cli-circles-{name}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn succeeds(cmd: &mut Command) -> Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A noisy disc at a non-integer position (σ = 30), as a PNG.
fn noisy_disc(dir: &std::path::Path) -> (PathBuf, (f32, f32, f32)) {
    let truth = (101.3, 77.6, 33.2);
    let image = ga_circle::synthetic::Scene::new(200, 150)
        .disk(truth.0, truth.1, truth.2)
        .noise(30.0)
        .seed(4)
        .render();
    let path = dir.join("noisy.png");
    image.save(&path).unwrap();
    (path, truth)
}

#[test]
fn json_reports_the_circles_and_the_automatic_edge_choice() {
    let dir = scratch("json");
    let (path, (x, y, r)) = noisy_disc(&dir);
    let out = succeeds(softvision().arg("circles").arg(&path).args([
        "--min-radius",
        "10",
        "--max-radius",
        "60",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &v["circles"][0];
    let at = |k: &str| c[k].as_f64().unwrap() as f32;
    assert!(
        (at("center_x") - x).abs() < 0.5 && (at("center_y") - y).abs() < 0.5,
        "{v}"
    );
    assert!((at("radius") - r).abs() < 0.5, "{v}");
    let edges = &v["edges"];
    assert_eq!(edges["automatic"], true, "{v}");
    assert_eq!(edges["presmooth"], true, "{v}");
    assert!(
        (edges["noise_sigma"].as_f64().unwrap() - 30.0).abs() < 5.0,
        "{v}"
    );
    assert!(edges["edge_threshold"].as_f64().unwrap() > 0.0, "{v}");
    // Given values are used, and no estimate is made.
    let out = succeeds(softvision().arg("circles").arg(&path).args([
        "--min-radius",
        "10",
        "--max-radius",
        "60",
        "--json",
        "--no-presmooth",
        "--edge-threshold",
        "300",
    ]));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["edges"]["automatic"], false, "{v}");
    assert_eq!(v["edges"]["presmooth"], false, "{v}");
    assert_eq!(v["edges"]["edge_threshold"], 300.0, "{v}");
    assert!(v["edges"]["noise_sigma"].is_null(), "{v}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_overlay_draws_the_circle_and_its_score() {
    let dir = scratch("overlay");
    let (path, (x, y, r)) = noisy_disc(&dir);
    let overlay = dir.join("found.png");
    succeeds(
        softvision()
            .arg("circles")
            .arg(&path)
            .args(["--min-radius", "10", "--max-radius", "60", "--overlay"])
            .arg(&overlay),
    );
    let img = image::open(&overlay).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (200, 150));
    let red = |px: &image::Rgb<u8>| px.0 == [255, 0, 0];
    let yellow = |px: &image::Rgb<u8>| px.0 == [255, 255, 0];
    // The rim is drawn in red where the circle is, and the score in yellow beside the centre.
    let on_rim = (0..64)
        .filter(|k| {
            let t = std::f32::consts::TAU * *k as f32 / 64.0;
            let (px, py) = ((x + r * t.cos()).round(), (y + r * t.sin()).round());
            red(img.get_pixel(px as u32, py as u32))
        })
        .count();
    assert!(on_rim >= 56, "{on_rim} of 64 rim points red");
    let text = img
        .enumerate_pixels()
        .filter(|(px, py, p)| {
            yellow(p) && (*px as f32 - x).abs() < 30.0 && (*py as f32 - y).abs() < 12.0
        })
        .count();
    assert!(text >= 10, "{text} score pixels");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_min_radius_no_circle_can_have_is_an_error_with_the_range() {
    let dir = scratch("range");
    let path = dir.join("blank.png");
    image::GrayImage::new(200, 150).save(&path).unwrap();
    let out = softvision()
        .arg("circles")
        .arg(&path)
        .args(["--min-radius", "500"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("min_radius") && err.contains("(0, 250]"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    for bad in [
        ["--edge-threshold", "2000"],
        ["--min-score", "1.5"],
        ["--max-circles", "0"],
    ] {
        let out = softvision()
            .arg("circles")
            .arg(&path)
            .args(bad)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && !err.contains("panicked"),
            "{bad:?}: {err}"
        );
        let name = bad[0].trim_start_matches("--").replace('-', "_");
        assert!(err.contains(&name), "{bad:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_closed_stdout_is_no_panic() {
    let dir = scratch("pipe");
    let (path, _) = noisy_disc(&dir);
    let overlay = dir.join("o.png");
    for json in [false, true] {
        let mut cmd = softvision();
        cmd.arg("circles")
            .arg(&path)
            .args(["--min-radius", "10", "--max-radius", "60", "--overlay"])
            .arg(&overlay);
        if json {
            cmd.arg("--json");
        }
        // stdout is a pipe whose reader has gone.
        let mut child = cmd
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert_ne!(out.status.code(), Some(101), "{err}");
        // The overlay does not depend on stdout.
        assert!(image::open(&overlay).is_ok());
        std::fs::remove_file(&overlay).ok();
    }
    // A full disk is a one-line error, no panic.
    if std::path::Path::new("/dev/full").exists() {
        let out = softvision()
            .arg("circles")
            .arg(&path)
            .args(["--min-radius", "10", "--max-radius", "60"])
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && !err.contains("panicked"), "{err}");
    }
    let out = softvision()
        .args(["circles-experiment", "table1", "--quick", "--out"])
        .arg(dir.join("exp"))
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn table1_writes_its_report_and_one_contact_sheet_of_the_ten_images() {
    let dir = scratch("table1");
    succeeds(
        softvision()
            .args(["circles-experiment", "table1", "--quick", "--out"])
            .arg(&dir),
    );
    // The library's report as JSON: ten images beside the paper's rows, every run detected.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("table1.json")).unwrap()).unwrap();
    assert_eq!(json["images"].as_array().unwrap().len(), 10);
    assert_eq!(json["all"]["detected"], json["all"]["runs"]);
    assert_eq!(json["images"][7]["paper"]["max_error"][0], 0.194);
    let md = std::fs::read_to_string(dir.join("table1.md")).unwrap();
    assert!(md.contains("| 8 |") && md.contains("0.194"), "{md}");
    // One sheet: 5 × 2 tiles of 256 px with captions, each tile with its circle drawn in red.
    let sheet = image::open(dir.join("table1_contact_sheet.png"))
        .unwrap()
        .to_rgb8();
    assert!(
        sheet.width() >= 5 * 256 && sheet.height() >= 2 * 256,
        "{:?}",
        sheet.dimensions()
    );
    let red = sheet.pixels().filter(|p| p.0 == [255, 0, 0]).count();
    assert!(red > 10 * 50, "{red} red pixels");
    let fig9: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fig9.json")).unwrap()).unwrap();
    assert_eq!(fig9["points"].as_array().unwrap().len(), 15);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_disc_sixty_percent_hidden_is_found_with_the_cli_defaults() {
    // The library's defaults, min_score 0.3 included: 40 % of a rim scores about 0.4.
    let dir = scratch("occluded");
    let set = ga_circle::synthetic::Benchmark::Occlusion(0.6);
    for i in 0..3 {
        let case = set.case(i);
        let path = dir.join(format!("occluded{i}.png"));
        case.image.save(&path).unwrap();
        let (x, y, r) = case.truth[0];
        let out = succeeds(softvision().arg("circles").arg(&path).args([
            "--min-radius",
            "6",
            "--max-radius",
            "64",
            "--seed",
            &i.to_string(),
            "--json",
        ]));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let c = &v["circles"][0];
        let at = |k: &str| c[k].as_f64().unwrap() as f32;
        assert!(
            (at("center_x") - x).abs() <= 1.0
                && (at("center_y") - y).abs() <= 1.0
                && (at("radius") - r).abs() <= 1.0,
            "case {i}: truth ({x}, {y}, {r}), {v}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
