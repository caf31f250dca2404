//! `softvision track`, driven as a user would: the generated paper sequence, a folder of frames,
//! closed pipes, a full disk and bad input.

use std::process::{Command, Stdio};

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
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

/// Runs `cmd` and returns its output, failing the test with its stderr if it did not succeed.
fn succeeds(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    out
}

fn json_lines(stdout: &[u8]) -> Vec<serde_json::Value> {
    String::from_utf8(stdout.to_vec())
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// Runs `cmd` with stdout a pipe that is closed after `keep` bytes (like `| head -c keep`):
/// returns the exit status and stderr.
fn with_closed_pipe(cmd: &mut Command, keep: usize) -> (std::process::ExitStatus, String) {
    use std::io::Read;
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut buf = vec![0u8; keep];
    stdout.read_exact(&mut buf).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    (out.status, stderr_of(&out))
}

#[test]
fn track_synthetic_reproduces_the_papers_error_and_writes_the_figures() {
    let dir = scratch("track-synthetic");
    let overlays = dir.join("overlays");
    let out = succeeds(
        softvision()
            .args(["track", "--synthetic", "--json", "--out"])
            .arg(&dir)
            .arg("--overlay")
            .arg(&overlays),
    );
    // One JSON line per frame, then the summary.
    let lines = json_lines(&out.stdout);
    assert_eq!(lines.len(), 101);
    for (i, v) in lines[..100].iter().enumerate() {
        assert_eq!(v["frame"], i, "{v}");
        assert_eq!(v["found"], true, "{v}");
        assert!(v["error_px"].as_f64().unwrap() <= 4.0, "{v}");
        assert!(v["fixed"]["center_x"].is_number(), "{v}");
    }
    let v = &lines[100];
    assert_eq!(v["summary"], true);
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
    // --overlay: every frame, drawn.
    for i in [0, 99] {
        let img = image::open(overlays.join(format!("frame{i:04}.png"))).unwrap();
        assert_eq!((img.width(), img.height()), (640, 480));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn track_synthetic_saves_the_adapted_model_and_rejects_options_it_cannot_use() {
    let dir = scratch("track-synthetic-model");
    let model = dir.join("m.json");
    succeeds(
        softvision()
            .args(["track", "--synthetic", "--length", "10", "--save-model"])
            .arg(&model),
    );
    fuzzy_color::FuzzyColorModel::from_json(&std::fs::read_to_string(&model).unwrap()).unwrap();
    // --roi and --plot mean nothing on the generated sequence: an error, not silence.
    for extra in [["--roi", "1,2,3,4"], ["--plot", "p.png"]] {
        let out = softvision()
            .args(["track", "--synthetic"])
            .args(extra)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{extra:?}");
        assert!(stderr_of(&out).contains(extra[0]), "{}", stderr_of(&out));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn track_frames_writes_a_json_line_per_frame_overlays_a_plot_and_a_model() {
    let dir = scratch("track-frames");
    let (frames, overlays) = (dir.join("frames"), dir.join("overlays"));
    std::fs::create_dir_all(&frames).unwrap();
    let truth = ball_frames(&frames, 6);
    // Not a frame: skipped by extension.
    std::fs::write(frames.join("notes.txt"), b"not a frame").unwrap();
    let model = dir.join("model.json");
    let plot = dir.join("plot.png");
    let out = succeeds(
        softvision()
            .args(["track", "--frames"])
            .arg(&frames)
            .args(["--roi", &roi_arg(&truth[0]), "--json", "--overlay"])
            .arg(&overlays)
            .arg("--save-model")
            .arg(&model)
            .arg("--plot")
            .arg(&plot),
    );
    let lines = json_lines(&out.stdout);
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
    // The plot of confidence and region size, at --plot and beside the overlays.
    for p in [plot, overlays.join("confidence_and_size.png")] {
        let img = image::open(&p).unwrap();
        assert!(img.width() >= 800 && img.height() >= 900, "{}", p.display());
    }
    // The saved (adapted) model loads back and tracks without a ROI.
    let text = std::fs::read_to_string(&model).unwrap();
    fuzzy_color::FuzzyColorModel::from_json(&text).unwrap();
    let out = succeeds(
        softvision()
            .args(["track", "--frames"])
            .arg(&frames)
            .arg("--model")
            .arg(&model),
    );
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.starts_with("frame  found"), "{table}");
    assert_eq!(table.lines().count(), 7, "{table}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The example: a disc drawn centred on pixel (40, 60) is reported at (40.00, 60.00),
/// the circle detector's convention (pixel centres at integers), not (40.50, 60.50).
#[test]
fn track_reports_pixel_centres_at_integers() {
    let dir = scratch("track-convention");
    let img = image::RgbImage::from_fn(100, 100, |x, y| {
        let (dx, dy) = (x as f32 - 40.0, y as f32 - 60.0);
        image::Rgb(if dx * dx + dy * dy <= 100.0 {
            [220, 30, 40]
        } else {
            [40, 120, 60]
        })
    });
    img.save(dir.join("f.png")).unwrap();
    let out = succeeds(softvision().args(["track", "--frames"]).arg(&dir).args([
        "--roi",
        "30,50,20,20",
        "--json",
    ]));
    let v = &json_lines(&out.stdout)[0];
    assert!((v["center_x"].as_f64().unwrap() - 40.0).abs() < 0.01, "{v}");
    assert!((v["center_y"].as_f64().unwrap() - 60.0).abs() < 0.01, "{v}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_closed_stdout_ends_quietly_and_files_are_still_written() {
    let dir = scratch("track-pipe");
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let truth = ball_frames(&frames, 4);
    let model = dir.join("m.json");
    // `track ... --save-model m.json | head -c 20`: exit 0, no panic, the model written.
    let (status, err) = with_closed_pipe(
        softvision()
            .args(["track", "--frames"])
            .arg(&frames)
            .args(["--roi", &roi_arg(&truth[0]), "--save-model"])
            .arg(&model),
        20,
    );
    assert!(status.success(), "{status:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    fuzzy_color::FuzzyColorModel::from_json(&std::fs::read_to_string(&model).unwrap()).unwrap();
    // The same for --synthetic --json.
    let model = dir.join("m2.json");
    let (status, err) = with_closed_pipe(
        softvision()
            .args([
                "track",
                "--synthetic",
                "--length",
                "8",
                "--json",
                "--save-model",
            ])
            .arg(&model),
        20,
    );
    assert!(status.success(), "{status:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(model.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_full_disk_is_a_one_line_error() {
    if !std::path::Path::new("/dev/full").exists() {
        return;
    }
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = softvision()
        .args(["track", "--synthetic", "--length", "3"])
        .stdout(full)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = stderr_of(&out);
    assert!(err.contains("stdout") && !err.contains("panicked"), "{err}");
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
