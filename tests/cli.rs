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

/// The first `n` frames of the generated ball sequence as PNGs in `dir`, with their truth.
fn ball_frames(dir: &std::path::Path, n: usize) -> Vec<fuzzy_color::GroundTruth> {
    let scene = fuzzy_color::BallScene::new(fuzzy_color::BallSceneConfig::default()).unwrap();
    (0..n)
        .map(|i| {
            let (frame, truth) = scene.render(i);
            frame.save(dir.join(format!("frame{i:03}.png"))).unwrap();
            truth
        })
        .collect()
}

fn roi_arg(t: &fuzzy_color::GroundTruth) -> String {
    let r = t.roi(640, 480);
    format!("{},{},{},{}", r.x, r.y, r.width, r.height)
}

fn stderr_of(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn track_synthetic_reproduces_the_papers_error_and_writes_the_figures() {
    let dir = scratch("track-synthetic");
    let out = softvision()
        .args(["track", "--synthetic", "--json", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["frames"], 100);
    let adaptive = &v["adaptive"];
    assert!(adaptive["mean_error_px"].as_f64().unwrap() <= 1.0, "{v}");
    assert!(adaptive["max_error_px"].as_f64().unwrap() <= 4.0, "{v}");
    assert_eq!(adaptive["frames_lost"], 0, "{v}");
    // The fixed model is measured beside it, and does worse.
    assert!(
        v["fixed"]["mean_error_px"].as_f64().unwrap() > adaptive["mean_error_px"].as_f64().unwrap()
    );
    for name in ["fig6_position_error.png", "fig7_pixels_detected.png"] {
        let img = image::open(dir.join(name)).unwrap();
        assert!(img.width() > 100 && img.height() > 100, "{name}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn track_frames_writes_a_json_line_per_frame_overlays_and_a_model() {
    let dir = scratch("track-frames");
    let (frames, overlays) = (dir.join("frames"), dir.join("overlays"));
    std::fs::create_dir_all(&frames).unwrap();
    let truth = ball_frames(&frames, 6);
    // Not a frame: skipped by extension.
    std::fs::write(frames.join("notes.txt"), b"not a frame").unwrap();
    let model = dir.join("model.json");
    let out = softvision()
        .args(["track", "--frames"])
        .arg(&frames)
        .args(["--roi", &roi_arg(&truth[0]), "--json", "--overlay"])
        .arg(&overlays)
        .arg("--save-model")
        .arg(&model)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 6);
    for (i, (v, t)) in lines.iter().zip(&truth).enumerate() {
        assert_eq!(v["frame"], i);
        assert_eq!(v["found"], true, "{v}");
        let (x, y) = (
            v["center_x"].as_f64().unwrap(),
            v["center_y"].as_f64().unwrap(),
        );
        let error = (x - f64::from(t.center_x)).hypot(y - f64::from(t.center_y));
        assert!(error <= 4.0, "frame {i}: {error} px off");
        assert!(v["pixels"].as_u64().unwrap() > 1000, "{v}");
        assert_eq!(v["bbox"].as_array().unwrap().len(), 4);
        let confidence = v["confidence"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&confidence), "{v}");
        assert!(v["file"]
            .as_str()
            .unwrap()
            .ends_with(&format!("frame{i:03}.png")));
        let overlay = image::open(overlays.join(format!("frame{i:03}.png"))).unwrap();
        assert_eq!((overlay.width(), overlay.height()), (640, 480));
    }
    // The saved (adapted) model loads back and tracks without a ROI.
    let text = std::fs::read_to_string(&model).unwrap();
    fuzzy_color::FuzzyColorModel::from_json(&text).unwrap();
    let out = softvision()
        .args(["track", "--frames"])
        .arg(&frames)
        .arg("--model")
        .arg(&model)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.starts_with("frame  found"), "{table}");
    assert_eq!(table.lines().count(), 7, "{table}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn track_bad_input_is_a_clear_error() {
    let dir = scratch("track-bad");
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let truth = ball_frames(&frames, 2);
    let roi = roi_arg(&truth[0]);
    let fails = |args: &[&std::ffi::OsStr]| {
        let out = softvision().arg("track").args(args).output().unwrap();
        assert!(!out.status.success(), "{args:?} should fail");
        stderr_of(&out)
    };
    let os = |s: &str| std::ffi::OsString::from(s);
    let frames_arg = frames.clone().into_os_string();

    // Neither a ROI nor a model.
    let err = fails(&[&os("--frames"), &frames_arg]);
    assert!(err.contains("--roi") && err.contains("--model"), "{err}");
    // A ROI outside the frame.
    let err = fails(&[
        &os("--frames"),
        &frames_arg,
        &os("--roi"),
        &os("630,470,40,40"),
    ]);
    assert!(err.contains("not inside"), "{err}");
    // A ROI that does not parse.
    let err = fails(&[&os("--frames"), &frames_arg, &os("--roi"), &os("1,2,3")]);
    assert!(err.contains("x,y,w,h"), "{err}");
    // A model file that does not parse.
    let bad_model = dir.join("bad.json");
    std::fs::write(&bad_model, b"{ not json").unwrap();
    let err = fails(&[
        &os("--frames"),
        &frames_arg,
        &os("--model"),
        bad_model.as_os_str(),
    ]);
    assert!(
        err.contains("bad.json") && err.contains("not a usable"),
        "{err}"
    );
    // A directory with no frames.
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let err = fails(&[&os("--frames"), empty.as_os_str(), &os("--roi"), &os(&roi)]);
    assert!(err.contains("no PNG or JPEG"), "{err}");
    // A frame that changes size mid-sequence, then a grayscale one.
    image::RgbImage::new(320, 240)
        .save(frames.join("frame900.png"))
        .unwrap();
    let err = fails(&[&os("--frames"), &frames_arg, &os("--roi"), &os(&roi)]);
    assert!(
        err.contains("frame900.png") && err.contains("size"),
        "{err}"
    );
    std::fs::remove_file(frames.join("frame900.png")).unwrap();
    image::GrayImage::new(640, 480)
        .save(frames.join("frame901.png"))
        .unwrap();
    let err = fails(&[&os("--frames"), &frames_arg, &os("--roi"), &os(&roi)]);
    assert!(
        err.contains("frame901.png") && err.contains("grayscale"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
