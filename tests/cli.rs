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
