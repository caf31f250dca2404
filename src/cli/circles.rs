//! `softvision circles IMAGE` (detect circles in a file) and `softvision circles-experiment SET
//! --out DIR` (the paper's §3 experiments: Table 1, Fig. 9 and the harder sets).
//!
//! The experiments are a separate subcommand because `circles` takes a positional IMAGE; each
//! writes `<set>.csv` (one row per run), `<set>.md` (summary tables) and PNGs into `--out`.
//! Timing is single-threaded wall time of `detect_circles` alone (edges included, image synthesis
//! excluded).

use anyhow::Context;
use ga_circle::experiments::{Fig9Report, Table1Report, TABLE1_TOLERANCE};
use ga_circle::synthetic::{experiment_case, Case, ExperimentSet, TABLE1};
use ga_circle::{Circle, CircleOptions};
use image::{Rgb, RgbImage};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `softvision circles`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Image file (PNG or JPEG; colour is converted to grey).
    image: PathBuf,
    /// Most circles to report.
    #[arg(long, default_value_t = 1)]
    max_circles: usize,
    /// Smallest radius searched, px.
    #[arg(long, default_value_t = 5.0)]
    min_radius: f32,
    /// Largest radius searched, px [default: half the image's smaller side].
    #[arg(long)]
    max_radius: Option<f32>,
    /// Seed of the GA.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Sobel-magnitude threshold of an edge pixel, in [0, 1443] (a step of h grey levels gives
    /// 4h) [default: chosen from the image's noise and contrast].
    #[arg(long)]
    edge_threshold: Option<f32>,
    /// Always blur (5-tap binomial) before Sobel [default: when the image's noise estimate is
    /// at least 1 grey level].
    #[arg(long, conflicts_with = "no_presmooth")]
    presmooth: bool,
    /// Never blur before Sobel.
    #[arg(long)]
    no_presmooth: bool,
    /// Skip the least-squares refinement (the paper's plain three-point circles).
    #[arg(long)]
    no_refine: bool,
    /// Stop looking for more circles when the best fitness falls below this, in [0, 1]
    /// [default: the library's, 0.3, so a circle of which 40 % of the rim shows is found].
    #[arg(long)]
    min_score: Option<f32>,
    /// Print a JSON list of {center_x, center_y, radius, score}.
    #[arg(long)]
    json: bool,
    /// Write the image with the circles drawn on it to this PNG.
    #[arg(long, value_name = "OUT.png")]
    overlay: Option<PathBuf>,
}

pub(crate) fn run(args: Args) -> anyhow::Result<()> {
    let img = super::open_image(&args.image)?;
    let mut options = CircleOptions::default()
        .max_circles(args.max_circles)
        .min_radius(args.min_radius)
        .seed(args.seed)
        .refine(!args.no_refine);
    if let Some(min_score) = args.min_score {
        options = options.min_score(min_score);
    }
    options.max_radius = args.max_radius;
    options.edge_threshold = args.edge_threshold;
    options.presmooth = match (args.presmooth, args.no_presmooth) {
        (true, _) => Some(true),
        (_, true) => Some(false),
        _ => None,
    };
    let gray = img.to_luma8();
    let t = Instant::now();
    let detection = ga_circle::detect(&gray, &options)?;
    let elapsed = t.elapsed();
    let circles = &detection.circles;
    let edges = detection.edges;
    // The overlay first: writing a file must not depend on stdout staying open.
    if let Some(path) = &args.overlay {
        let overlay = draw_overlay(&img.to_rgb8(), circles, &[]);
        overlay
            .save(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        let list: Vec<_> = circles
            .iter()
            .map(|c| {
                serde_json::json!({
                    "center_x": c.center_x, "center_y": c.center_y,
                    "radius": c.radius, "score": c.score,
                })
            })
            .collect();
        let report = serde_json::json!({
            "circles": list,
            "width": gray.width(),
            "height": gray.height(),
            "edges": {
                "automatic": edges.automatic,
                "noise_sigma": edges.noise_sigma,
                "presmooth": edges.presmooth,
                "edge_threshold": edges.edge_threshold,
            },
            "time_ms": elapsed.as_secs_f64() * 1e3,
        });
        writeln!(out, "{report}")?;
    } else {
        writeln!(
            out,
            "{} circle(s) in {}x{} ({:.2} ms); edges: {}, threshold {:.1}{}",
            circles.len(),
            gray.width(),
            gray.height(),
            elapsed.as_secs_f64() * 1e3,
            if edges.presmooth {
                "smoothed"
            } else {
                "not smoothed"
            },
            edges.edge_threshold,
            match edges.noise_sigma {
                Some(n) => format!(" (automatic, noise sigma {n:.1})"),
                None => String::new(),
            }
        )?;
        for c in circles {
            writeln!(
                out,
                "center_x {:9.3}  center_y {:9.3}  radius {:8.3}  score {:.3}",
                c.center_x, c.center_y, c.radius, c.score
            )?;
        }
    }
    out.flush()?;
    Ok(())
}

/// The image with detected circles (red, each with its score written beside its centre) and
/// ground truth (green) drawn on it.
pub(crate) fn draw_overlay(
    image: &RgbImage,
    found: &[Circle],
    truth: &[(f32, f32, f32)],
) -> RgbImage {
    let mut out = image.clone();
    let plot = |out: &mut RgbImage, x: f32, y: f32, colour: Rgb<u8>| {
        let (xi, yi) = (x.round(), y.round());
        if xi >= 0.0 && yi >= 0.0 && (xi as u32) < out.width() && (yi as u32) < out.height() {
            out.put_pixel(xi as u32, yi as u32, colour);
        }
    };
    let ring = |out: &mut RgbImage, x0: f32, y0: f32, r: f32, colour: Rgb<u8>| {
        let n = (std::f32::consts::TAU * r * 2.0).ceil().max(16.0) as usize;
        for i in 0..n {
            let t = std::f32::consts::TAU * i as f32 / n as f32;
            plot(out, x0 + r * t.cos(), y0 + r * t.sin(), colour);
        }
        for d in -2..=2 {
            plot(out, x0 + d as f32, y0, colour);
            plot(out, x0, y0 + d as f32, colour);
        }
    };
    for &(x, y, r) in truth {
        ring(&mut out, x, y, r, Rgb([0, 200, 0]));
    }
    // Glyphs twice the size on large images, so the scores stay legible.
    let scale = if image.width().min(image.height()) >= 512 {
        2
    } else {
        1
    };
    for c in found {
        ring(&mut out, c.center_x, c.center_y, c.radius, Rgb([255, 0, 0]));
        let label = format!("{:.2}", c.score);
        draw_text(
            &mut out,
            c.center_x.round() as i64 + 4,
            c.center_y.round() as i64 + 3,
            &label,
            scale,
            Rgb([255, 255, 0]),
        );
    }
    out
}

/// 3 × 5 glyphs of the characters a score needs, one row per byte (bit 2 = left column).
fn glyph(ch: char) -> [u8; 5] {
    match ch {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        _ => [0; 5],
    }
}

/// Write `text` with its top-left corner at (x, y), each glyph pixel a `scale` × `scale` block,
/// over a black box so it reads on any background; clipped to the image.
fn draw_text(out: &mut RgbImage, x: i64, y: i64, text: &str, scale: i64, colour: Rgb<u8>) {
    let (w, h) = (i64::from(out.width()), i64::from(out.height()));
    let mut put = |px: i64, py: i64, c: Rgb<u8>| {
        if (0..w).contains(&px) && (0..h).contains(&py) {
            out.put_pixel(px as u32, py as u32, c);
        }
    };
    let chars = text.chars().count() as i64;
    for py in -1..6 * scale {
        for px in -1..4 * scale * chars {
            put(x + px, y + py, Rgb([0, 0, 0]));
        }
    }
    for (k, ch) in text.chars().enumerate() {
        for (row, bits) in glyph(ch).iter().enumerate() {
            for col in 0..3 {
                if bits >> (2 - col) & 1 == 1 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            put(
                                x + (k as i64 * 4 + col) * scale + dx,
                                y + row as i64 * scale + dy,
                                colour,
                            );
                        }
                    }
                }
            }
        }
    }
}

/// Which experiment `circles-experiment` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Experiment {
    /// The paper's Table 1 (ten integer circles, 100 seeds each) and Fig. 9 (time vs radius).
    Table1,
    /// Non-integer centres and radii (anti-aliased): the honest sub-pixel test.
    Subpixel,
    /// Table 1's circles under Gaussian noise, σ = 20 and 40.
    Noise,
    /// Table 1's circles with 40 % of the circumference occluded.
    Occlusion,
    /// Five circles per image.
    Multi,
    /// One circle over 20 clutter shapes and σ = 10 noise.
    Clutter,
    /// The benchmark subsets with the detector's defaults (`ga_circle::experiments`).
    Benchmark,
    /// All of the above.
    All,
}

/// Arguments of `softvision circles-experiment`.
#[derive(Debug, clap::Args)]
pub(crate) struct ExperimentArgs {
    /// Which experiment.
    #[arg(value_enum)]
    experiment: Experiment,
    /// Output directory (created).
    #[arg(long, default_value = "out/circles")]
    out: PathBuf,
    /// Few seeds / images, for a smoke run.
    #[arg(long)]
    quick: bool,
}

pub(crate) fn run_experiment(args: ExperimentArgs) -> anyhow::Result<()> {
    let out = &args.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let quick = args.quick;
    match args.experiment {
        Experiment::All => {
            reproduce(out, quick)?;
        }
        Experiment::Table1 => {
            table1(out, quick)?;
            fig9(out, quick)?;
        }
        Experiment::Subpixel => harder(out, "subpixel", ExperimentSet::Subpixel, quick)?,
        Experiment::Noise => {
            harder(out, "noise20", ExperimentSet::Noise(20.0), quick)?;
            harder(out, "noise40", ExperimentSet::Noise(40.0), quick)?;
        }
        Experiment::Occlusion => {
            harder(out, "occlusion40", ExperimentSet::Occlusion(0.4), quick)?;
        }
        Experiment::Multi => harder(out, "multi5", ExperimentSet::Multi(5), quick)?,
        Experiment::Clutter => harder(out, "clutter20", ExperimentSet::Clutter(20), quick)?,
        Experiment::Benchmark => benchmark_table(out, quick)?,
    }
    Ok(())
}

/// The circle results `softvision reproduce` shows beside the paper's.
#[derive(Debug)]
pub(crate) struct Reproduced {
    /// Table 1.
    pub(crate) table1: Table1Report,
    /// Fig. 9.
    pub(crate) fig9: Fig9Report,
}

/// Table 1, Fig. 9 and the harder sets, for `softvision reproduce` (quick = a few seeds each):
/// the files of `circles-experiment all` in `out_dir`, and the two paper reports.
pub(crate) fn reproduce(out_dir: &Path, quick: bool) -> anyhow::Result<Reproduced> {
    std::fs::create_dir_all(out_dir)
        .with_context(|| format!("cannot create {}", out_dir.display()))?;
    let table1 = table1(out_dir, quick)?;
    let fig9 = fig9(out_dir, quick)?;
    for (name, set) in HARDER {
        harder(out_dir, name, set, quick)?;
    }
    benchmark_table(out_dir, quick)?;
    Ok(Reproduced { table1, fig9 })
}

/// The harder sets `circles-experiment all` runs, by file name.
const HARDER: [(&str, ExperimentSet); 6] = [
    ("subpixel", ExperimentSet::Subpixel),
    ("noise20", ExperimentSet::Noise(20.0)),
    ("noise40", ExperimentSet::Noise(40.0)),
    ("occlusion40", ExperimentSet::Occlusion(0.4)),
    ("multi5", ExperimentSet::Multi(5)),
    ("clutter20", ExperimentSet::Clutter(20)),
];

/// `[a, b, c]` as "a / b / c" with `digits` decimals.
fn triple<T: Into<f64> + Copy>(v: [T; 3], digits: usize) -> String {
    v.map(|x| format!("{:.digits$}", x.into())).join(" / ")
}

/// `table1.md`: the paper's layout, ours beside its errors and times.
fn table1_markdown(r: &Table1Report) -> String {
    let o = &r.options;
    let runs = r.runs_per_image;
    let mut md = format!(
        "# Table 1 reproduction\n\n{size} × {size} grey images, one anti-aliased filled disk (level \
         192 on 64, 8 × 8 sub-samples at the boundary), no noise; {runs} runs per image with seeds \
         0..{runs}; the detector's defaults with radius range [{}, {}] px \
         (`ga_circle::experiments::table1`).\nTime: median ms per image of `detect`, single \
         thread. Detected = all three errors ≤ {TABLE1_TOLERANCE} px.\n\n\
         | Img | Time ms (median) | Position | x̄ | ȳ | r̄ | Error | \\|e_x\\| | \\|e_y\\| | \\|e_r\\| | \
         paper \\|e_x\\| | paper \\|e_y\\| | paper \\|e_r\\| | paper time s |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        o.min_radius,
        o.max_radius.unwrap_or(f32::NAN),
        size = r.image_size,
    );
    for im in &r.images {
        let (t, e, m, p, d) = (
            im.truth,
            im.mean_error,
            im.max_error,
            im.paper,
            im.mean_detected,
        );
        md.push_str(&format!(
            "| {} | {:.3} | Real | {:.2} | {:.2} | {:.2} | avg | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |\n\
             | | | Detected | {:.2} | {:.2} | {:.2} | max | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | |\n",
            im.image, im.median_ms, t[0], t[1], t[2], e[0], e[1], e[2],
            p.mean_error[0], p.mean_error[1], p.mean_error[2], p.time_s,
            d[0], d[1], d[2], m[0], m[1], m[2], p.max_error[0], p.max_error[1], p.max_error[2],
        ));
    }
    let (a, plain) = (&r.all, &r.without_refinement);
    md.push_str(&format!(
        "\n**All {} runs:** detected {}/{} ({:.1} %), mean |e_x| / |e_y| / |e_r| {} px; max {} px; \
         median time {:.3} ms per image (paper: max error {} px, {} ms average).\n\n\
         **Without the least-squares refinement** (`refine: false`, the paper's three-point \
         circles; same images and seeds): within 1 px {}/{}, mean {} px; max {} px; median time \
         {:.3} ms.\n",
        a.runs,
        a.detected,
        a.runs,
        100.0 * a.detected as f64 / a.runs.max(1) as f64,
        triple(a.mean_error, 4),
        triple(a.max_error, 4),
        a.median_ms,
        r.paper_max_error_px,
        r.paper_time_ms,
        plain.detected,
        plain.runs,
        triple(plain.mean_error, 3),
        triple(plain.max_error, 3),
        plain.median_ms,
    ));
    md
}

/// `table1.csv`: one row per run.
fn table1_csv(r: &Table1Report) -> String {
    let mut csv = String::from(
        "image,seed,x,y,r,det_x,det_y,det_r,score,abs_ex,abs_ey,abs_er,time_ms,detected\n",
    );
    for run in &r.runs {
        let t = r.images[run.image - 1].truth;
        let (dx, dy, dr, sc) = run
            .found
            .map_or((f32::NAN, f32::NAN, f32::NAN, f32::NAN), |c| {
                (c.center_x, c.center_y, c.radius, c.score)
            });
        let e = run.error.unwrap_or([f32::NAN; 3]);
        csv.push_str(&format!(
            "{},{},{},{},{},{dx:.4},{dy:.4},{dr:.4},{sc:.4},{:.4},{:.4},{:.4},{:.4},{}\n",
            run.image,
            run.seed,
            t[0],
            t[1],
            t[2],
            e[0],
            e[1],
            e[2],
            run.time_ms,
            u8::from(run.detected)
        ));
    }
    csv
}

/// Table 1 ([`ga_circle::experiments::table1`], 100 seeds or 5 with `quick`): `table1.md`,
/// `.csv`, `.json`, image 1's overlay and the contact sheet of all ten.
fn table1(out: &Path, quick: bool) -> anyhow::Result<Table1Report> {
    let report = ga_circle::experiments::table1(if quick { 5 } else { 100 })?;
    let md = table1_markdown(&report);
    write_outputs(out, "table1", &table1_csv(&report), &md)?;
    write_file(&out.join("table1.json"), report.to_json().as_bytes())?;
    let case = experiment_case(ExperimentSet::Table1, 0);
    let found: Vec<Circle> = report
        .first_run(0)
        .and_then(|r| r.found)
        .into_iter()
        .collect();
    save_overlay(out, "table1", &case, &found)?;
    let sheet = out.join(TABLE1_CONTACT_SHEET);
    table1_contact_sheet(&report)?
        .save(&sheet)
        .with_context(|| format!("cannot write {}", sheet.display()))?;
    super::output::out!("{md}")?;
    Ok(report)
}

/// The file name of the Table 1 contact sheet (`softvision reproduce` links it).
pub(crate) const TABLE1_CONTACT_SHEET: &str = "table1_contact_sheet.png";

/// All ten Table 1 images side by side (5 × 2), each with its seed-0 detection drawn (red, with
/// its score) over the truth (green) and a caption with its errors.
fn table1_contact_sheet(report: &Table1Report) -> anyhow::Result<RgbImage> {
    let tile = report.image_size;
    let (cols, caption, gap) = (5u32, 40u32, 8u32);
    let rows = (TABLE1.len() as u32).div_ceil(cols);
    let (w, h) = (
        cols * tile + (cols + 1) * gap,
        rows * (tile + caption) + (rows + 1) * gap,
    );
    let mut sheet = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    let mut captions = Vec::new();
    for i in 0..TABLE1.len() {
        let case = experiment_case(ExperimentSet::Table1, i);
        let run = report.first_run(i);
        let found: Vec<Circle> = run.and_then(|r| r.found).into_iter().collect();
        let rgb = image::DynamicImage::ImageLuma8(case.image).to_rgb8();
        let drawn = draw_overlay(&rgb, &found, &case.truth);
        let (x0, y0) = (
            gap + (i as u32 % cols) * (tile + gap),
            gap + (i as u32 / cols) * (tile + caption + gap),
        );
        image::imageops::replace(&mut sheet, &drawn, i64::from(x0), i64::from(y0));
        let t = case.truth[0];
        let text = match run.and_then(|r| r.error) {
            Some(e) => format!("{}: e = {} px", i + 1, triple(e.map(f64::from), 3)),
            None => format!("{}: no circle", i + 1),
        };
        captions.push((
            (x0 as i32, (y0 + tile + 4) as i32),
            text,
            format!("truth ({}, {}, {})", t.0, t.1, t.2),
        ));
    }
    let labels: Vec<((i32, i32), &str)> = captions
        .iter()
        .flat_map(|((x, y), line1, line2)| {
            [((*x, *y), line1.as_str()), ((*x, *y + 17), line2.as_str())]
        })
        .collect();
    chart::draw_text(sheet.as_mut(), (w, h), &labels, 15)?;
    Ok(sheet)
}

/// Fig. 9 ([`ga_circle::experiments::fig9`], 20 seeds per radius or 3 with `quick`):
/// `fig9.csv`, `.json` and `.png`.
fn fig9(out: &Path, quick: bool) -> anyhow::Result<Fig9Report> {
    let report = ga_circle::experiments::fig9(if quick { 3 } else { 20 })?;
    let mut csv = String::from("radius,median_ms\n");
    for p in &report.points {
        csv.push_str(&format!("{},{:.4}\n", p.radius, p.median_ms));
    }
    write_file(&out.join("fig9.csv"), csv.as_bytes())?;
    write_file(&out.join("fig9.json"), report.to_json().as_bytes())?;
    let points: Vec<(f64, f64)> = report
        .points
        .iter()
        .map(|p| (f64::from(p.radius), p.median_ms))
        .collect();
    plot_fig9(&out.join("fig9.png"), &points)?;
    super::output::outln!(
        "fig9: {} (time ∝ radius^{:.2})",
        out.join("fig9.png").display(),
        report.growth_exponent
    )?;
    Ok(report)
}

fn plot_fig9(path: &Path, points: &[(f64, f64)]) -> anyhow::Result<()> {
    let panel = chart::Panel::new(
        "Fig. 9: time to find one circle vs radius (256x256, single thread)",
        "radius (px)",
        "median time (ms)",
    )
    .line(chart::Line::new("", points.to_vec(), (0, 0, 255)).markers())
    .x_max(125.0);
    Ok(chart::draw_png(path, 720, 480, &[panel])?)
}

/// A harder set ([`ga_circle::experiments::experiment`], 200 images or 10 with `quick`):
/// detection within 1 px, errors of the detected, time, false circles.
fn harder(out: &Path, name: &str, set: ExperimentSet, quick: bool) -> anyhow::Result<()> {
    let cases = if quick { 10 } else { 200 };
    let r = ga_circle::experiments::experiment(name, set, 0..cases)?;
    let mut csv =
        String::from("case,truth_x,truth_y,truth_r,abs_ex,abs_ey,abs_er,within_1px,time_ms\n");
    for (i, im) in r.images.iter().enumerate() {
        for (t, e) in im.truth.iter().zip(&im.errors) {
            let v = e.unwrap_or([f32::NAN; 3]);
            csv.push_str(&format!(
                "{i},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{},{:.4}\n",
                t.0,
                t.1,
                t.2,
                v[0],
                v[1],
                v[2],
                u8::from(e.is_some()),
                im.time_ms
            ));
        }
    }
    let o = &r.options;
    let md = format!(
        "# {name}\n\n{cases} images ({set:?}, 256 × 256, seeds 0..{cases}); the detector's \
         defaults with radius range [{}, {}] px{}{} (`ga_circle::experiments::experiment`).\n\n\
         | circles | within 1 px | false circles | mean \\|e_x\\| / \\|e_y\\| / \\|e_r\\| | max \\|e_x\\| / \\|e_y\\| / \\|e_r\\| | median ms |\n\
         |---|---|---|---|---|---|\n\
         | {} | {} ({:.1} %) | {} | {} | {} | {:.3} |\n\n\
         Errors are over the circles found within 1 px; {} circles returned in all.",
        o.min_radius,
        o.max_radius.unwrap_or(f32::NAN),
        if o.max_circles > 1 {
            format!(", max_circles {}", o.max_circles)
        } else {
            String::new()
        },
        if o.population_size != CircleOptions::default().population_size {
            format!(", population {}", o.population_size)
        } else {
            String::new()
        },
        r.circles(),
        r.found(),
        100.0 * r.found_fraction(),
        r.false_circles(),
        triple(r.mean_error(), 4),
        triple(r.max_error(), 3),
        r.median_ms(),
        r.images.iter().map(|i| i.found.len()).sum::<usize>(),
    );
    write_outputs(out, name, &csv, &md)?;
    save_overlay(out, name, &experiment_case(set, 0), &r.images[0].found)?;
    super::output::out!("{md}\n\n")?;
    Ok(())
}

/// Every benchmark subset with the defaults (only the radius range and circle count given):
/// `benchmark.md`, one row per subset.
fn benchmark_table(out: &Path, quick: bool) -> anyhow::Result<()> {
    use ga_circle::experiments::{benchmark, benchmark_options};
    use ga_circle::synthetic::Benchmark;
    let n = if quick { 5 } else { 100 };
    let mut md = format!(
        "# Benchmark subsets, detector defaults\n\n{n} images per subset (seeds 0..{n}), 256 × 256; \
         found = |e_x|, |e_y|, |e_r| all ≤ 1 px; errors over the found.\n\n\
         | subset | radius range | found | mean \\|e_x\\| / \\|e_y\\| / \\|e_r\\| px | false circles | \
         median ms | smoothed | median threshold |\n|---|---|---|---|---|---|---|---|\n"
    );
    for set in Benchmark::ALL {
        let r = benchmark(set, 0..n, &benchmark_options(set))?;
        let m = r.mean_error();
        let (lo, hi) = set.radius_range();
        writeln!(
            md,
            "| {} | [{lo}, {hi}] | {}/{} ({:.1} %) | {:.3} / {:.3} / {:.3} | {} | {:.3} | {}/{} | {:.0} |",
            r.name,
            r.found(),
            r.circles(),
            100.0 * r.found_fraction(),
            m[0],
            m[1],
            m[2],
            r.false_circles(),
            r.median_ms(),
            r.presmoothed(),
            r.images.len(),
            r.median_threshold()
        )?;
    }
    write_outputs(out, "benchmark", "", &md)?;
    super::output::out!("{md}")?;
    Ok(())
}

fn write_outputs(out: &Path, name: &str, csv: &str, md: &str) -> anyhow::Result<()> {
    for (ext, body) in [("csv", csv), ("md", md)] {
        if !body.is_empty() {
            write_file(&out.join(format!("{name}.{ext}")), body.as_bytes())?;
        }
    }
    Ok(())
}

fn write_file(path: &Path, body: &[u8]) -> anyhow::Result<()> {
    std::fs::write(path, body).with_context(|| format!("cannot write {}", path.display()))
}

fn save_overlay(out: &Path, name: &str, case: &Case, found: &[Circle]) -> anyhow::Result<()> {
    let rgb = image::DynamicImage::ImageLuma8(case.image.clone()).to_rgb8();
    let path = out.join(format!("{name}_overlay.png"));
    draw_overlay(&rgb, found, &case.truth)
        .save(&path)
        .with_context(|| format!("cannot write {}", path.display()))
}
