//! `softvision track`: the fuzzy colour tracker (paper §2) on a directory of frames, or on the
//! generated ball sequence; and [`reproduce`], the paper's Figs. 6 and 7.
//!
//! - `softvision track --frames DIR --roi x,y,w,h [--json] [--overlay OUTDIR] [--plot FILE]`
//!   tracks through the PNG/JPEG files of `DIR` in name order, fitting the model on the first
//!   frame's ROI (or loading it with `--model FILE`), and writes one line per frame: JSON with
//!   `--json`, else a table row; overlays, and a plot of confidence and region size over time.
//! - `softvision track --synthetic` runs the adaptive and the fixed tracker on the generated scene
//!   (the experiment is [`fuzzy_color::experiments::paper_sequence`]; this module only formats
//!   it) and prints their error summary (`--json`: a line per frame, then the summary; `--out DIR`
//!   also writes the figures, `--overlay DIR` every frame with the adaptive track drawn).
//!
//! Coordinates are pixel centres at integers (pixel `x` covers [x − ½, x + ½]).
//!
//! stdout closing early (`| head`) stops the output, not the work: overlays, plots and
//! `--save-model` are still written, and the command exits 0.

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use softvision::fuzzy_color::experiments::{self, PaperOptions, PaperReport};
use softvision::fuzzy_color::{
    BallSceneConfig, ColorTracker, FuzzyColorModel, ModelOptions, Rect, Selection, ShapeKind,
    Track, TrackerConfig,
};
use std::io::Write;
use std::path::{Path, PathBuf};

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
    #[arg(long, value_name = "x,y,w,h", value_parser = parse_roi, conflicts_with = "synthetic")]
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
    /// Print one JSON object per frame (with `--synthetic`, then a last line with the summary).
    #[arg(long)]
    json: bool,
    /// Write each frame with the track drawn on it (box, cross, search window) into this
    /// directory; with `--frames`, also `confidence_and_size.png` there.
    #[arg(long, value_name = "OUTDIR")]
    overlay: Option<PathBuf>,
    /// With `--frames`: write a plot of confidence and region size over time to this PNG file.
    #[arg(long, value_name = "FILE", conflicts_with = "synthetic")]
    plot: Option<PathBuf>,
    /// Run on the generated ball sequence (paper §2.3) and print the error summary.
    #[arg(long)]
    synthetic: bool,
    /// Frames of the generated sequence.
    #[arg(long, default_value_t = 100, conflicts_with = "frames")]
    length: usize,
    /// Seed of the generated sequence's sensor noise.
    #[arg(long, default_value_t = 0, conflicts_with = "frames")]
    seed: u64,
    /// With `--synthetic`: also write the per-frame CSV and the Fig. 6/7 plots into this directory.
    #[arg(long, value_name = "DIR", conflicts_with = "frames")]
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
    // Written after the last frame: a bad path must fail before the sequence is processed.
    if let Some(path) = &args.save_model {
        super::check_output_folder("--save-model", path)?;
    }
    if let Some(path) = &args.plot {
        super::check_output_folder("--plot", path)?;
    }
    let mut out = Quiet::stdout();
    if args.synthetic {
        run_synthetic(&args, &mut out)
    } else {
        run_frames(&args, &mut out)
    }
}

/// stdout that goes quiet when its reader leaves: after a broken pipe every later line is
/// dropped (the work goes on, so files are still written); any other write error (a full disk
/// behind `> file`) is returned.
struct Quiet {
    out: std::io::StdoutLock<'static>,
    closed: bool,
}

impl Quiet {
    fn stdout() -> Self {
        Self {
            out: std::io::stdout().lock(),
            closed: false,
        }
    }

    fn line(&mut self, text: &str) -> anyhow::Result<()> {
        if self.closed {
            return Ok(());
        }
        match writeln!(self.out, "{text}").and_then(|_| self.out.flush()) {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
                self.closed = true;
                Ok(())
            }
            other => other.context("cannot write to stdout"),
        }
    }
}

fn run_frames(args: &Args, out: &mut Quiet) -> anyhow::Result<()> {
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
        (None, None) => {
            super::bad_input!("give --roi x,y,w,h (the target on the first frame) or --model FILE")
        }
    };
    if let Some(o) = &args.overlay {
        std::fs::create_dir_all(o).with_context(|| format!("cannot create {}", o.display()))?;
    }
    let bar = progress(files.len() as u64);
    if !args.json {
        out.line("frame  found  center_x  center_y  pixels  confidence  file")?;
    }
    let mut tracks = Vec::with_capacity(files.len());
    let mut frame = first;
    for (i, path) in files.iter().enumerate() {
        if i > 0 {
            frame = load_frame(path)?;
        }
        let t = tracker
            .update(&frame)
            .with_context(|| format!("frame {} ({})", i, path.display()))?;
        tracks.push(t);
        if args.json {
            let mut v = track_json(&t);
            v["file"] = path.display().to_string().into();
            out.line(&v.to_string())?;
        } else {
            out.line(&format!(
                "{:5}  {:5}  {:8.2}  {:8.2}  {:6}  {:10.3}  {}",
                t.frame,
                t.found,
                t.center_x,
                t.center_y,
                t.pixels,
                t.confidence,
                path.display()
            ))?;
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
            .with_context(|| format!("cannot write --save-model {}", path.display()))?;
    }
    let plots = args.plot.iter().cloned().chain(
        args.overlay
            .iter()
            .map(|o| o.join("confidence_and_size.png")),
    );
    for path in plots {
        plot_confidence_and_size(&path, &tracks)?;
    }
    Ok(())
}

/// Two panels over the frames: the track's confidence (0 when lost) and its region's size.
fn plot_confidence_and_size(path: &Path, tracks: &[Track]) -> anyhow::Result<()> {
    let confidence: Vec<(f64, f64)> = tracks
        .iter()
        .map(|t| (t.frame as f64, f64::from(t.confidence)))
        .collect();
    let pixels: Vec<(f64, f64)> = tracks
        .iter()
        .map(|t| (t.frame as f64, t.pixels as f64))
        .collect();
    plot_panels(
        path,
        &[
            (
                "confidence (mean region membership; 0 = not found)",
                "confidence",
                vec![("confidence", confidence, (200, 30, 40))],
            ),
            (
                "region size",
                "pixels",
                vec![("pixels in the region", pixels, (60, 60, 200))],
            ),
        ],
    )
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
        super::bad_input!("{} holds no PNG or JPEG frames", dir.display());
    }
    Ok(files)
}

/// Loads a colour frame; grayscale files are refused (the tracker works on colour).
fn load_frame(path: &Path) -> anyhow::Result<image::RgbImage> {
    let img = super::open_image(path)?;
    if !img.color().has_color() {
        super::bad_input!(
            "{} is a grayscale image ({:?}); the colour tracker needs RGB frames",
            path.display(),
            img.color()
        );
    }
    Ok(img.to_rgb8())
}

fn track_json(t: &Track) -> serde_json::Value {
    serde_json::json!({
        "frame": t.frame,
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
    let (cx, cy) = (t.center_x.round() as i64, t.center_y.round() as i64);
    for d in -6i64..=6 {
        for (x, y) in [(cx + d, cy), (cx, cy + d)] {
            if (0..w as i64).contains(&x) && (0..h as i64).contains(&y) {
                img.put_pixel(x as u32, y as u32, image::Rgb([255, 255, 0]));
            }
        }
    }
}

fn run_synthetic(args: &Args, out: &mut Quiet) -> anyhow::Result<()> {
    let options = PaperOptions {
        scene: BallSceneConfig {
            frames: args.length,
            seed: args.seed,
            ..BallSceneConfig::default()
        },
        tracker: TrackerConfig {
            alpha: args.alpha,
            gamma: args.gamma,
            ..TrackerConfig::default()
        },
        model: ModelOptions {
            shape: args.shape,
            ..ModelOptions::default()
        },
    };
    if let Some(o) = &args.overlay {
        std::fs::create_dir_all(o).with_context(|| format!("cannot create {}", o.display()))?;
    }
    let bar = progress(options.scene.frames as u64);
    let mut failed: Option<anyhow::Error> = None;
    let report = experiments::paper_sequence_with(&options, |r, frame| {
        if failed.is_none() {
            let mut step = || -> anyhow::Result<()> {
                if args.json {
                    let mut v = track_json(&r.adaptive);
                    v["truth_x"] = r.truth.center_x.into();
                    v["truth_y"] = r.truth.center_y.into();
                    v["error_px"] = r.adaptive_error_px.into();
                    v["fixed"] = track_json(&r.fixed);
                    v["fixed"]["error_px"] = r.fixed_error_px.into();
                    out.line(&v.to_string())?;
                }
                if let Some(o) = &args.overlay {
                    let mut img = frame.clone();
                    draw_track(&mut img, &r.adaptive);
                    let dest = o.join(format!("frame{:04}.png", r.truth.frame));
                    img.save(&dest)
                        .with_context(|| format!("cannot write {}", dest.display()))?;
                }
                Ok(())
            };
            failed = step().err();
        }
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    if let Some(e) = failed {
        return Err(e);
    }
    if let Some(path) = &args.save_model {
        std::fs::write(path, report.adapted_model.to_json())
            .with_context(|| format!("cannot write --save-model {}", path.display()))?;
    }
    if let Some(dir) = &args.out {
        write_figures(dir, &report)?;
    }
    print_summary(&report, args.json, out)
}

fn summary_json(report: &PaperReport) -> serde_json::Value {
    let s = |s: &experiments::Summary| {
        serde_json::json!({"mean_error_px": s.mean_error_px, "max_error_px": s.max_error_px,
                           "frames_within_4px": s.frames_within_4px,
                           "frames_lost": s.frames_lost, "ms_per_frame": s.ms_per_frame})
    };
    serde_json::json!({
        "summary": true,
        "frames": report.frames.len(), "width": report.width, "height": report.height,
        "seed": report.seed, "paper_max_error_px": report.paper_max_error_px,
        "adaptive": s(&report.adaptive),
        "fixed": s(&report.fixed),
    })
}

fn print_summary(report: &PaperReport, json: bool, out: &mut Quiet) -> anyhow::Result<()> {
    if json {
        return out.line(&summary_json(report).to_string());
    }
    out.line(&format!(
        "generated ball sequence: {} frames of {}x{}, seed {}",
        report.frames.len(),
        report.width,
        report.height,
        report.seed
    ))?;
    out.line("tracker    mean error  max error  frames lost  ms/frame")?;
    for (name, s) in [("adaptive", &report.adaptive), ("fixed", &report.fixed)] {
        out.line(&format!(
            "{name:9}  {:7.3} px  {:6.3} px  {:11}  {:8.3}",
            s.mean_error_px, s.max_error_px, s.frames_lost, s.ms_per_frame
        ))?;
    }
    Ok(())
}

/// CSV of every frame plus the Fig. 6 (error) and Fig. 7 (pixels) plots.
fn write_figures(dir: &Path, report: &PaperReport) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let csv = dir.join("tracking.csv");
    let write_csv = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&csv)?);
        writeln!(
            w,
            "frame,truth_x,truth_y,truth_pixels,light_intensity,adaptive_found,adaptive_x,\
             adaptive_y,adaptive_error_px,adaptive_pixels,fixed_found,fixed_x,fixed_y,\
             fixed_error_px,fixed_pixels"
        )?;
        for r in &report.frames {
            let (t, a, f) = (&r.truth, &r.adaptive, &r.fixed);
            writeln!(
                w,
                "{},{:.3},{:.3},{},{:.4},{},{:.3},{:.3},{:.4},{},{},{:.3},{:.3},{:.4},{}",
                t.frame,
                t.center_x,
                t.center_y,
                t.visible_pixels,
                t.light_intensity,
                a.found,
                a.center_x,
                a.center_y,
                r.adaptive_error_px,
                a.pixels,
                f.found,
                f.center_x,
                f.center_y,
                r.fixed_error_px,
                f.pixels
            )?;
        }
        w.flush()
    };
    write_csv().with_context(|| format!("cannot write {}", csv.display()))?;
    let err = |pick: fn(&experiments::FrameRecord) -> (bool, f32)| -> Vec<(f64, f64)> {
        report
            .frames
            .iter()
            .enumerate()
            .map(|(i, r)| (i, pick(r)))
            .filter(|(_, p)| p.0)
            .map(|(i, p)| (i as f64, f64::from(p.1)))
            .collect()
    };
    let px = |pick: fn(&experiments::FrameRecord) -> usize| -> Vec<(f64, f64)> {
        report
            .frames
            .iter()
            .enumerate()
            .map(|(i, r)| (i as f64, pick(r) as f64))
            .collect()
    };
    plot(
        &dir.join("fig6_position_error.png"),
        "Fig. 6: position error per frame",
        "error (px)",
        &[
            (
                "adaptive",
                err(|r| (r.adaptive.found, r.adaptive_error_px)),
                (200, 30, 40),
            ),
            (
                "fixed",
                err(|r| (r.fixed.found, r.fixed_error_px)),
                (60, 60, 200),
            ),
        ],
    )?;
    plot(
        &dir.join("fig7_pixels_detected.png"),
        "Fig. 7: pixels detected per frame",
        "pixels",
        &[
            ("adaptive", px(|r| r.adaptive.pixels), (200, 30, 40)),
            ("fixed", px(|r| r.fixed.pixels), (60, 60, 200)),
            (
                "ground truth (visible)",
                px(|r| r.truth.visible_pixels),
                (40, 40, 40),
            ),
        ],
    )?;
    Ok(())
}

type Series<'a> = (&'a str, Vec<(f64, f64)>, (u8, u8, u8));

fn plot(path: &Path, title: &str, y_label: &str, series: &[Series<'_>]) -> anyhow::Result<()> {
    plot_panels(path, &[(title, y_label, series.to_vec())])
}

/// One PNG of `panels` stacked vertically, each `(title, y label, series)` over frames.
fn plot_panels(path: &Path, panels: &[(&str, &str, Vec<Series<'_>>)]) -> anyhow::Result<()> {
    let panels: Vec<chart::Panel> = panels
        .iter()
        .map(|(title, y_label, series)| {
            series.iter().fold(
                chart::Panel::new(*title, "frame", *y_label),
                |panel, (name, points, color)| {
                    panel.line(chart::Line::new(*name, points.clone(), *color))
                },
            )
        })
        .collect();
    Ok(chart::draw_png(path, 800, 450, &panels)?)
}

/// The paper's §2.3 experiment (Figs. 6 and 7) into `out_dir`: `tracking.csv`,
/// `fig6_position_error.png`, `fig7_pixels_detected.png` and `summary.json`, for the adaptive and
/// the fixed tracker on the generated 640×480, 100-frame sequence (`quick`: 30 frames at
/// 320×240).
pub(crate) fn reproduce(out_dir: &Path, quick: bool) -> anyhow::Result<()> {
    let options = if quick {
        PaperOptions::quick()
    } else {
        PaperOptions::default()
    };
    let report = experiments::paper_sequence(&options)?;
    write_figures(out_dir, &report)?;
    let path = out_dir.join("summary.json");
    std::fs::write(&path, format!("{:#}\n", summary_json(&report)))
        .with_context(|| format!("cannot write {}", path.display()))?;
    let (a, f) = (&report.adaptive, &report.fixed);
    // stderr gone is no reason to fail a run whose results are on disk.
    let _ = writeln!(
        std::io::stderr(),
        "   adaptive: mean {:.2} px, max {:.2} px, {} lost; fixed: mean {:.2} px, max {:.2} px, {} lost (paper: max ≤ 4 px)",
        a.mean_error_px, a.max_error_px, a.frames_lost, f.mean_error_px, f.max_error_px, f.frames_lost
    );
    Ok(())
}
