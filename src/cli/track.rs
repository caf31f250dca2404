//! `softvision track`: the fuzzy colour tracker (paper §2) on a directory of frames, or on the
//! generated ball sequence; and [`reproduce`], the paper's Figs. 6 and 7.
//!
//! - `softvision track --frames DIR --roi x,y,w,h [--json] [--overlay OUTDIR]` tracks through the
//!   PNG/JPEG files of `DIR` in name order, fitting the model on the first frame's ROI (or loading
//!   it with `--model FILE`), and writes one line per frame: JSON with `--json`, else a table row.
//! - `softvision track --synthetic` runs the adaptive and the fixed tracker on the generated scene
//!   and prints their error summary (`--out DIR` also writes the figures).

use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use softvision::fuzzy_color::{
    BallScene, BallSceneConfig, ColorTracker, FuzzyColorModel, GroundTruth, ModelOptions, Rect,
    Selection, ShapeKind, Track, TrackerConfig,
};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `softvision track`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Directory of frames (PNG or JPEG), processed in file-name order.
    #[arg(
        long,
        value_name = "DIR",
        conflicts_with = "synthetic",
        required_unless_present = "synthetic"
    )]
    frames: Option<PathBuf>,
    /// Region of interest on the first frame, `x,y,w,h` in pixels: the target to learn.
    #[arg(long, value_name = "x,y,w,h", value_parser = parse_roi)]
    roi: Option<Rect>,
    /// Load the fuzzy colour model from this JSON file instead of fitting it on `--roi`.
    #[arg(long, value_name = "FILE", conflicts_with = "synthetic")]
    model: Option<PathBuf>,
    /// Save the model (after the last frame, i.e. adapted) to this JSON file.
    #[arg(long, value_name = "FILE")]
    save_model: Option<PathBuf>,
    /// Membership shape fitted to each channel: triangular, trapezoidal or gaussian.
    #[arg(long, default_value = "triangular", value_parser = parse_shape)]
    shape: ShapeKind,
    /// α of the region cut, in (0, 1].
    #[arg(long, default_value_t = TrackerConfig::default().alpha)]
    alpha: f32,
    /// Adaptation smoothing γ in [0, 1] (0: fixed model).
    #[arg(long, default_value_t = TrackerConfig::default().gamma)]
    gamma: f32,
    /// Print one JSON object per frame (and a JSON summary with `--synthetic`).
    #[arg(long)]
    json: bool,
    /// Write each frame with the track drawn on it (box, cross, search window) into this directory.
    #[arg(long, value_name = "OUTDIR")]
    overlay: Option<PathBuf>,
    /// Run on the generated ball sequence (paper §2.3) and print the error summary.
    #[arg(long)]
    synthetic: bool,
    /// Frames of the generated sequence.
    #[arg(long, default_value_t = 100, requires = "synthetic")]
    length: usize,
    /// Seed of the generated sequence's sensor noise.
    #[arg(long, default_value_t = 0, requires = "synthetic")]
    seed: u64,
    /// With `--synthetic`: also write the per-frame CSV and the Fig. 6/7 plots into this directory.
    #[arg(long, value_name = "DIR", requires = "synthetic")]
    out: Option<PathBuf>,
}

fn parse_roi(s: &str) -> Result<Rect, String> {
    let v: Vec<&str> = s.split(',').map(str::trim).collect();
    if v.len() != 4 {
        return Err(format!("expected x,y,w,h (four integers), got {s:?}"));
    }
    let n = |i: usize| {
        v[i].parse::<u32>()
            .map_err(|_| format!("{:?} is not a non-negative integer in {s:?}", v[i]))
    };
    Ok(Rect::new(n(0)?, n(1)?, n(2)?, n(3)?))
}

fn parse_shape(s: &str) -> Result<ShapeKind, String> {
    ShapeKind::from_name(s).map_err(|e| e.to_string())
}

pub(crate) fn run(args: Args) -> anyhow::Result<()> {
    let result = if args.synthetic {
        run_synthetic(&args)
    } else {
        run_frames(&args)
    };
    // `softvision track ... | head` closing the pipe early is not an error.
    match result {
        Err(e)
            if e.downcast_ref::<std::io::Error>().map(|e| e.kind())
                == Some(std::io::ErrorKind::BrokenPipe) =>
        {
            Ok(())
        }
        other => other,
    }
}

fn run_frames(args: &Args) -> anyhow::Result<()> {
    let dir = args
        .frames
        .as_ref()
        .context("--frames DIR is required (or --synthetic)")?;
    let files = frame_files(dir)?;
    let config = TrackerConfig {
        alpha: args.alpha,
        gamma: args.gamma,
        ..TrackerConfig::default()
    };
    let first = load_frame(&files[0])?;
    let mut tracker = match (&args.model, args.roi) {
        (Some(path), roi) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read the model file {}", path.display()))?;
            let model = FuzzyColorModel::from_json(&text).with_context(|| {
                format!("{} is not a usable fuzzy colour model", path.display())
            })?;
            let t = ColorTracker::new(model, config)?;
            match roi {
                Some(r) => {
                    r.check_inside(first.width(), first.height())
                        .context("--roi on the first frame")?;
                    t.with_start(r)?
                }
                None => t,
            }
        }
        (None, Some(roi)) => ColorTracker::from_selection(
            &first,
            Selection::Roi(roi),
            &ModelOptions {
                shape: args.shape,
                ..ModelOptions::default()
            },
            config,
        )
        .with_context(|| {
            format!(
                "cannot learn the target from --roi on {}",
                files[0].display()
            )
        })?,
        (None, None) => bail!("give --roi x,y,w,h (the target on the first frame) or --model FILE"),
    };
    if let Some(o) = &args.overlay {
        std::fs::create_dir_all(o).with_context(|| format!("cannot create {}", o.display()))?;
    }
    let bar = progress(files.len() as u64);
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if !args.json {
        writeln!(
            out,
            "frame  found  center_x  center_y  pixels  confidence  file"
        )?;
    }
    let mut frame = first;
    for (i, path) in files.iter().enumerate() {
        if i > 0 {
            frame = load_frame(path)?;
        }
        let t = tracker
            .update(&frame)
            .with_context(|| format!("frame {} ({})", i, path.display()))?;
        if args.json {
            writeln!(out, "{}", track_json(&t, path))?;
        } else {
            writeln!(
                out,
                "{:5}  {:5}  {:8.2}  {:8.2}  {:6}  {:10.3}  {}",
                t.frame,
                t.found,
                t.center_x,
                t.center_y,
                t.pixels,
                t.confidence,
                path.display()
            )?;
        }
        if let Some(o) = &args.overlay {
            let mut img = frame.clone();
            draw_track(&mut img, &t);
            let name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
            let dest = o.join(format!("{}.png", name.unwrap_or_else(|| format!("{i:06}"))));
            img.save(&dest)
                .with_context(|| format!("cannot write {}", dest.display()))?;
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    if let Some(path) = &args.save_model {
        std::fs::write(path, tracker.model().to_json())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// The PNG/JPEG files of `dir`, sorted by name; an error if there are none.
fn frame_files(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read the frame directory {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension()
                .and_then(|e| e.to_str())
                .map(|e| matches!(e.to_ascii_lowercase().as_str(), "png" | "jpg" | "jpeg"))
                .unwrap_or(false)
        })
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("{} holds no PNG or JPEG frames", dir.display());
    }
    Ok(files)
}

/// Loads a colour frame; grayscale files are refused (the tracker works on colour).
fn load_frame(path: &Path) -> anyhow::Result<image::RgbImage> {
    let img =
        image::open(path).with_context(|| format!("cannot read {} as an image", path.display()))?;
    if !img.color().has_color() {
        bail!(
            "{} is a grayscale image ({:?}); the colour tracker needs RGB frames",
            path.display(),
            img.color()
        );
    }
    Ok(img.to_rgb8())
}

fn track_json(t: &Track, path: &Path) -> serde_json::Value {
    serde_json::json!({
        "frame": t.frame,
        "file": path.display().to_string(),
        "found": t.found,
        "center_x": t.center_x,
        "center_y": t.center_y,
        "pixels": t.pixels,
        "bbox": [t.bbox.x, t.bbox.y, t.bbox.width, t.bbox.height],
        "confidence": t.confidence,
        "search_window": [t.search_window.x, t.search_window.y, t.search_window.width, t.search_window.height],
        "reacquired": t.reacquired,
    })
}

/// A progress bar on stderr; indicatif hides it when stderr is not a terminal.
fn progress(len: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} frames {eta}") {
        bar.set_style(style);
    }
    bar
}

/// Draws the search window (blue), the bounding box (green, or red when lost) and a cross at the
/// centre.
fn draw_track(img: &mut image::RgbImage, t: &Track) {
    let (w, h) = img.dimensions();
    let mut rect = |r: Rect, c: [u8; 3]| {
        if r.is_empty() {
            return;
        }
        let (x1, y1) = (
            (r.right() as u32).min(w) - 1,
            (r.bottom() as u32).min(h) - 1,
        );
        for x in r.x..=x1 {
            img.put_pixel(x, r.y, image::Rgb(c));
            img.put_pixel(x, y1, image::Rgb(c));
        }
        for y in r.y..=y1 {
            img.put_pixel(r.x, y, image::Rgb(c));
            img.put_pixel(x1, y, image::Rgb(c));
        }
    };
    rect(t.search_window, [40, 90, 255]);
    rect(t.bbox, if t.found { [0, 255, 0] } else { [255, 0, 0] });
    let (cx, cy) = (t.center_x as i64, t.center_y as i64);
    for d in -6i64..=6 {
        for (x, y) in [(cx + d, cy), (cx, cy + d)] {
            if (0..w as i64).contains(&x) && (0..h as i64).contains(&y) {
                img.put_pixel(x as u32, y as u32, image::Rgb([255, 255, 0]));
            }
        }
    }
}

/// One tracker's result on one frame of the generated sequence.
#[derive(Debug, Clone, Copy)]
struct Row {
    found: bool,
    x: f32,
    y: f32,
    error: f32,
    pixels: usize,
}

/// Both trackers over the generated sequence.
struct Run {
    truth: Vec<GroundTruth>,
    adaptive: Vec<Row>,
    fixed: Vec<Row>,
    seconds_per_frame: [f64; 2],
}

fn run_scene(config: BallSceneConfig, tracker: TrackerConfig) -> anyhow::Result<Run> {
    let scene = BallScene::new(config)?;
    let (first, t0) = scene.render(0);
    let roi = t0.roi(config.width, config.height);
    let make = |gamma: f32| {
        ColorTracker::from_selection(
            &first,
            Selection::Roi(roi),
            &ModelOptions::default(),
            TrackerConfig { gamma, ..tracker },
        )
    };
    let mut trackers = [make(tracker.gamma)?, make(0.0)?];
    let mut rows: [Vec<Row>; 2] = [Vec::new(), Vec::new()];
    let mut seconds = [0f64; 2];
    let mut truth = Vec::with_capacity(scene.len());
    let bar = progress(scene.len() as u64);
    let mut frame = first;
    for i in 0..scene.len() {
        let t = scene.render_into(i, &mut frame);
        for (k, tr) in trackers.iter_mut().enumerate() {
            let start = Instant::now();
            let r = tr.update(&frame)?;
            seconds[k] += start.elapsed().as_secs_f64();
            rows[k].push(Row {
                found: r.found,
                x: r.center_x,
                y: r.center_y,
                error: (r.center_x - t.center_x).hypot(r.center_y - t.center_y),
                pixels: r.pixels,
            });
        }
        truth.push(t);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let n = scene.len() as f64;
    let [adaptive, fixed] = rows;
    Ok(Run {
        truth,
        adaptive,
        fixed,
        seconds_per_frame: seconds.map(|s| s / n),
    })
}

/// Mean and max error over found frames, and the number of lost frames.
fn summary(rows: &[Row]) -> (f64, f64, usize) {
    let found: Vec<f64> = rows
        .iter()
        .filter(|r| r.found)
        .map(|r| f64::from(r.error))
        .collect();
    let mean = found.iter().sum::<f64>() / found.len().max(1) as f64;
    let max = found.iter().cloned().fold(0.0, f64::max);
    (mean, max, rows.len() - found.len())
}

fn run_synthetic(args: &Args) -> anyhow::Result<()> {
    let config = BallSceneConfig {
        frames: args.length,
        seed: args.seed,
        ..BallSceneConfig::default()
    };
    let tracker = TrackerConfig {
        alpha: args.alpha,
        gamma: args.gamma,
        ..TrackerConfig::default()
    };
    let run = run_scene(config, tracker)?;
    print_summary(&run, config, args.json)?;
    if let Some(dir) = &args.out {
        write_figures(dir, &run)?;
    }
    Ok(())
}

fn print_summary(run: &Run, config: BallSceneConfig, json: bool) -> anyhow::Result<()> {
    let a = summary(&run.adaptive);
    let f = summary(&run.fixed);
    if json {
        let s = |(mean, max, lost): (f64, f64, usize), secs: f64| {
            serde_json::json!({"mean_error_px": mean, "max_error_px": max, "frames_lost": lost,
                               "ms_per_frame": secs * 1e3})
        };
        println!(
            "{}",
            serde_json::json!({
                "frames": run.truth.len(), "width": config.width, "height": config.height,
                "seed": config.seed,
                "adaptive": s(a, run.seconds_per_frame[0]),
                "fixed": s(f, run.seconds_per_frame[1]),
            })
        );
    } else {
        println!(
            "generated ball sequence: {} frames of {}x{}, seed {}",
            run.truth.len(),
            config.width,
            config.height,
            config.seed
        );
        println!("tracker    mean error  max error  frames lost  ms/frame");
        for (name, s, secs) in [
            ("adaptive", a, run.seconds_per_frame[0]),
            ("fixed", f, run.seconds_per_frame[1]),
        ] {
            println!(
                "{name:9}  {:7.3} px  {:6.3} px  {:11}  {:8.3}",
                s.0,
                s.1,
                s.2,
                secs * 1e3
            );
        }
    }
    Ok(())
}

/// CSV of every frame plus the Fig. 6 (error) and Fig. 7 (pixels) plots.
fn write_figures(dir: &Path, run: &Run) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let csv = dir.join("tracking.csv");
    let mut w = std::io::BufWriter::new(
        std::fs::File::create(&csv).with_context(|| format!("cannot write {}", csv.display()))?,
    );
    writeln!(
        w,
        "frame,truth_x,truth_y,truth_pixels,light_intensity,adaptive_found,adaptive_x,adaptive_y,\
         adaptive_error_px,adaptive_pixels,fixed_found,fixed_x,fixed_y,fixed_error_px,fixed_pixels"
    )?;
    for ((t, a), f) in run.truth.iter().zip(&run.adaptive).zip(&run.fixed) {
        writeln!(
            w,
            "{},{:.3},{:.3},{},{:.4},{},{:.3},{:.3},{:.4},{},{},{:.3},{:.3},{:.4},{}",
            t.frame,
            t.center_x,
            t.center_y,
            t.visible_pixels,
            t.light_intensity,
            a.found,
            a.x,
            a.y,
            a.error,
            a.pixels,
            f.found,
            f.x,
            f.y,
            f.error,
            f.pixels
        )?;
    }
    w.flush()?;
    let err = |rows: &[Row]| -> Vec<(f64, f64)> {
        rows.iter()
            .enumerate()
            .filter(|(_, r)| r.found)
            .map(|(i, r)| (i as f64, f64::from(r.error)))
            .collect()
    };
    let px = |rows: &[Row]| -> Vec<(f64, f64)> {
        rows.iter()
            .enumerate()
            .map(|(i, r)| (i as f64, r.pixels as f64))
            .collect()
    };
    let truth_px: Vec<(f64, f64)> = run
        .truth
        .iter()
        .map(|t| (t.frame as f64, t.visible_pixels as f64))
        .collect();
    plot(
        &dir.join("fig6_position_error.png"),
        "Fig. 6: position error per frame",
        "error (px)",
        &[
            ("adaptive", err(&run.adaptive), (200, 30, 40)),
            ("fixed", err(&run.fixed), (60, 60, 200)),
        ],
    )?;
    plot(
        &dir.join("fig7_pixels_detected.png"),
        "Fig. 7: pixels detected per frame",
        "pixels",
        &[
            ("adaptive", px(&run.adaptive), (200, 30, 40)),
            ("fixed", px(&run.fixed), (60, 60, 200)),
            ("ground truth (visible)", truth_px, (40, 40, 40)),
        ],
    )?;
    Ok(())
}

type Series<'a> = (&'a str, Vec<(f64, f64)>, (u8, u8, u8));

fn plot(path: &Path, title: &str, y_label: &str, series: &[Series<'_>]) -> anyhow::Result<()> {
    use plotters::prelude::*;
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(path, (800, 450)).into_drawing_area();
        root.fill(&WHITE)?;
        let x_max = series
            .iter()
            .flat_map(|s| s.1.iter().map(|p| p.0))
            .fold(1.0, f64::max);
        let y_max = series
            .iter()
            .flat_map(|s| s.1.iter().map(|p| p.1))
            .fold(1.0, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..x_max, 0f64..y_max)?;
        chart
            .configure_mesh()
            .x_desc("frame")
            .y_desc(y_label)
            .draw()?;
        for (name, points, (r, g, b)) in series {
            let color = RGBColor(*r, *g, *b);
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    color.stroke_width(2),
                ))?
                .label(*name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| anyhow::anyhow!("cannot draw {}: {e}", path.display()))
}

/// The paper's §2.3 experiment (Figs. 6 and 7) into `out_dir`: `tracking.csv`,
/// `fig6_position_error.png`, `fig7_pixels_detected.png` and `summary.json`, for the adaptive and
/// the fixed tracker on the generated 640×480, 100-frame sequence (`quick`: 30 frames at
/// 320×240).
// Called by `softvision reproduce` once the integrator adds the tracking system there.
#[allow(dead_code)]
pub(crate) fn reproduce(out_dir: &Path, quick: bool) -> anyhow::Result<()> {
    let config = if quick {
        BallSceneConfig {
            frames: 30,
            ..BallSceneConfig::scaled(320, 240)
        }
    } else {
        BallSceneConfig::default()
    };
    let run = run_scene(config, TrackerConfig::default())?;
    write_figures(out_dir, &run)?;
    let (a, f) = (summary(&run.adaptive), summary(&run.fixed));
    let s = |(mean, max, lost): (f64, f64, usize)| serde_json::json!({"mean_error_px": mean, "max_error_px": max, "frames_lost": lost});
    let json = serde_json::json!({
        "frames": run.truth.len(), "width": config.width, "height": config.height,
        "paper_max_error_px": 4.0, "adaptive": s(a), "fixed": s(f),
    });
    let path = out_dir.join("summary.json");
    std::fs::write(&path, format!("{json:#}\n"))
        .with_context(|| format!("cannot write {}", path.display()))?;
    eprintln!(
        "   adaptive: mean {:.2} px, max {:.2} px, {} lost; fixed: mean {:.2} px, max {:.2} px, {} lost (paper: max ≤ 4 px)",
        a.0, a.1, a.2, f.0, f.1, f.2
    );
    Ok(())
}
