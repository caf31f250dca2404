//! A run's outputs: the per-step log (CSV and JSON), the pixel-error plot beside the paper's
//! Table 3 figures, and the animated camera view with the track drawn on it.

use crate::error::{Error, Result};
use crate::run::{Run, Step, Summary};
use image::{Rgb, RgbImage};
use std::io::Write;
use std::path::Path;

fn output_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Output {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// The CSV header of [`write_csv`], one column per [`Step`] field (nested ones flattened).
pub const CSV_HEADER: &str = "step,time_s,found,target_x,target_y,error_x_px,error_y_px,\
truth_error_x_px,truth_error_y_px,velocity_x_px_s,velocity_y_px_s,pan_command_deg_s,\
tilt_command_deg_s,pan_sent_deg_s,tilt_sent_deg_s,pan_deg,tilt_deg,zoom,x_mm,y_mm,theta_deg,\
front_clearance_mm,base_velocity_mm_s,base_rotation_deg_s,collided,detect_us,step_us";

fn csv_row(s: &Step) -> String {
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.0}"));
    format!(
        "{},{:.3},{},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{:.3},{:.3},{},{:.1},{:.1},{:.2},{},{:.0},{:.1},{},{:.0},{:.0}",
        s.step, s.time_s, s.found, s.target_x, s.target_y, s.error_x_px, s.error_y_px,
        s.truth_error_x_px, s.truth_error_y_px, s.velocity_x_px_s, s.velocity_y_px_s,
        s.pan_command_deg_s, s.tilt_command_deg_s, s.pan_sent_deg_s, s.tilt_sent_deg_s,
        s.head.pan_deg, s.head.tilt_deg, s.head.zoom, s.base.x_mm, s.base.y_mm, s.base.theta_deg,
        opt(s.base.front_clearance_mm), s.base_velocity_mm_s, s.base_rotation_deg_s, s.collided,
        s.detect_us, s.step_us
    )
}

/// Writes the per-step log as CSV.
///
/// # Errors
/// [`Error::Output`] when the file cannot be written.
pub fn write_csv(run: &Run, path: &Path) -> Result<()> {
    let mut text = String::with_capacity(run.steps.len() * 160);
    text.push_str(CSV_HEADER);
    text.push('\n');
    for s in &run.steps {
        text.push_str(&csv_row(s));
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| output_error(path, e))
}

/// Table 3's row for the controller, if the paper has one: (max step error px, settling s,
/// max ramp error px, ramp steady-state px).
pub fn paper_row(controller: &str) -> Option<[f64; 4]> {
    match controller {
        "proportional" => Some([16.40, 5.25, 11.12, 11.12]),
        "fuzzy" => Some([12.00, 1.50, 0.18, 0.17]),
        _ => None,
    }
}

/// Writes the steps and the summary as one JSON document.
///
/// # Errors
/// [`Error::Output`] when the file cannot be written.
pub fn write_json(run: &Run, summary: &Summary, path: &Path) -> Result<()> {
    let doc = serde_json::json!({
        "controller": run.controller,
        "motion": run.motion.name(),
        "interrupted": run.interrupted,
        "summary": summary,
        "paper_table3": paper_row(run.controller).map(|r| serde_json::json!({
            "step_max_error_px": r[0], "step_settling_s": r[1],
            "ramp_max_error_px": r[2], "ramp_steady_state_px": r[3],
        })),
        "steps": run.steps,
    });
    let text = serde_json::to_string_pretty(&doc).map_err(|e| output_error(path, e))?;
    std::fs::write(path, text + "\n").map_err(|e| output_error(path, e))
}

/// Plots |error| over time (measured and true) with the paper's Table 3 figures for the
/// controller as horizontal lines.
///
/// # Errors
/// [`Error::Output`] when drawing or writing fails.
#[cfg(feature = "plot")]
pub fn write_plot(run: &Run, path: &Path) -> Result<()> {
    let norm = |x: f64, y: f64| (x * x + y * y).sqrt();
    let measured: Vec<(f64, f64)> = run
        .steps
        .iter()
        .filter(|s| s.found)
        .map(|s| (s.time_s, norm(s.error_x_px, s.error_y_px)))
        .collect();
    let truth: Vec<(f64, f64)> = run
        .steps
        .iter()
        .map(|s| (s.time_s, norm(s.truth_error_x_px, s.truth_error_y_px)))
        .filter(|p| p.1.is_finite())
        .collect();
    let t_max = run.steps.last().map_or(1.0, |s| s.time_s.max(1.0));
    let paper = paper_row(run.controller);
    let red = (200, 30, 40);
    let mut panel = chart::Panel::new(
        format!(
            "XidooBot: {} controller, {} motion",
            run.controller,
            run.motion.name()
        ),
        "time (s)",
        "|pixel error|",
    )
    .line(chart::Line::new("measured (detector)", measured, red))
    .line(chart::Line::new("true (emulators)", truth, (40, 60, 200)).width(1))
    .x_max(t_max);
    if let Some(r) = paper {
        for (v, name, c) in [
            (r[0], "paper: step max error", (90, 90, 90)),
            (r[2], "paper: ramp max error", (20, 140, 60)),
        ] {
            panel = panel.line(chart::Line::horizontal(
                format!("{name} {v} px"),
                v,
                t_max,
                c,
            ));
        }
    }
    chart::draw_png(path, 900, 450, &[panel]).map_err(|e| output_error(path, e))
}

fn put(img: &mut RgbImage, x: i64, y: i64, c: Rgb<u8>) {
    if x >= 0 && y >= 0 && x < i64::from(img.width()) && y < i64::from(img.height()) {
        img.put_pixel(x as u32, y as u32, c);
    }
}

/// The frame with the image centre (a cross), the past track (yellow) and this step's
/// detection (a green circle) drawn on it.
pub fn annotate(frame: &RgbImage, past: &[Step], seen: Option<(f64, f64, f64)>) -> RgbImage {
    let mut img = frame.clone();
    let (cx, cy) = (
        (i64::from(img.width()) - 1) / 2,
        (i64::from(img.height()) - 1) / 2,
    );
    for d in -6..=6 {
        put(&mut img, cx + d, cy, Rgb([255, 255, 255]));
        put(&mut img, cx, cy + d, Rgb([255, 255, 255]));
    }
    for s in past.iter().rev().take(40).filter(|s| s.found) {
        put(
            &mut img,
            s.target_x.round() as i64,
            s.target_y.round() as i64,
            Rgb([255, 230, 0]),
        );
    }
    if let Some((x, y, r)) = seen {
        let n = (r * 8.0).clamp(16.0, 400.0) as usize;
        for i in 0..n {
            let a = i as f64 * std::f64::consts::TAU / n as f64;
            put(
                &mut img,
                (x + r * a.cos()).round() as i64,
                (y + r * a.sin()).round() as i64,
                Rgb([0, 255, 0]),
            );
        }
    }
    img
}

/// Writes the kept frames as an animated GIF at the loop's rate.
///
/// # Errors
/// [`Error::Output`] when encoding or writing fails.
pub fn write_gif(run: &Run, loop_rate_hz: f64, path: &Path) -> Result<()> {
    use image::codecs::gif::{GifEncoder, Repeat};
    use image::{Delay, Frame};
    let file = std::fs::File::create(path).map_err(|e| output_error(path, e))?;
    let mut writer = std::io::BufWriter::new(file);
    {
        // Speed 30: the fastest colour quantisation; a camera view needs no better.
        let mut enc = GifEncoder::new_with_speed(&mut writer, 30);
        enc.set_repeat(Repeat::Infinite)
            .map_err(|e| output_error(path, e))?;
        let ms = (1000.0 / loop_rate_hz.max(0.1)).round() as u32;
        for f in &run.frames {
            let rgba = image::DynamicImage::ImageRgb8(f.clone()).to_rgba8();
            enc.encode_frame(Frame::from_parts(
                rgba,
                0,
                0,
                Delay::from_numer_denom_ms(ms, 1),
            ))
            .map_err(|e| output_error(path, e))?;
        }
    }
    writer.flush().map_err(|e| output_error(path, e))
}

/// Writes `xidoobot.csv`, `xidoobot.json`, `pixel_error.png` and `camera.gif` into `dir`.
///
/// # Errors
/// [`Error::Output`] for the first file that cannot be written.
pub fn write_all(run: &Run, summary: &Summary, loop_rate_hz: f64, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
    write_csv(run, &dir.join("xidoobot.csv"))?;
    write_json(run, summary, &dir.join("xidoobot.json"))?;
    #[cfg(feature = "plot")]
    write_plot(run, &dir.join("pixel_error.png"))?;
    if !run.frames.is_empty() {
        write_gif(run, loop_rate_hz, &dir.join("camera.gif"))?;
    }
    Ok(())
}
