//! `softvision circles IMAGE` (detect circles in a file) and `softvision circles-experiment SET
//! --out DIR` (the paper's §3 experiments: Table 1, Fig. 9 and the harder sets).
//!
//! The experiments are a separate subcommand because `circles` takes a positional IMAGE; each
//! writes `<set>.csv` (one row per run), `<set>.md` (summary tables) and PNGs into `--out`.
//! Timing is single-threaded wall time of `detect_circles` alone (edges included, image synthesis
//! excluded).

use anyhow::{bail, Context};
use ga_circle::synthetic::{experiment_case, Case, ExperimentSet, Scene, TABLE1};
use ga_circle::{detect_circles, Circle, CircleOptions};
use image::{GrayImage, Rgb, RgbImage};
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
    /// Stop looking for more circles when the best fitness falls below this.
    #[arg(long, default_value_t = 0.5)]
    min_score: f32,
    /// Print a JSON list of {center_x, center_y, radius, score}.
    #[arg(long)]
    json: bool,
    /// Write the image with the circles drawn on it to this PNG.
    #[arg(long, value_name = "OUT.png")]
    overlay: Option<PathBuf>,
}

pub(crate) fn run(args: Args) -> anyhow::Result<()> {
    let img = image::open(&args.image)
        .with_context(|| format!("cannot read {} as an image", args.image.display()))?;
    let mut options = CircleOptions::default()
        .max_circles(args.max_circles)
        .min_radius(args.min_radius)
        .seed(args.seed)
        .refine(!args.no_refine)
        .min_score(args.min_score);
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
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let all = args.experiment == Experiment::All;
    let want = |e| all || args.experiment == e;
    if want(Experiment::Table1) {
        table1(&args.out, args.quick)?;
        fig9(&args.out, args.quick)?;
    }
    if want(Experiment::Subpixel) {
        harder(&args.out, "subpixel", ExperimentSet::Subpixel, args.quick)?;
    }
    if want(Experiment::Noise) {
        harder(&args.out, "noise20", ExperimentSet::Noise(20.0), args.quick)?;
        harder(&args.out, "noise40", ExperimentSet::Noise(40.0), args.quick)?;
    }
    if want(Experiment::Occlusion) {
        harder(
            &args.out,
            "occlusion40",
            ExperimentSet::Occlusion(0.4),
            args.quick,
        )?;
    }
    if want(Experiment::Multi) {
        harder(&args.out, "multi5", ExperimentSet::Multi(5), args.quick)?;
    }
    if want(Experiment::Benchmark) {
        benchmark_table(&args.out, args.quick)?;
    }
    if want(Experiment::Clutter) {
        harder(
            &args.out,
            "clutter20",
            ExperimentSet::Clutter(20),
            args.quick,
        )?;
    }
    Ok(())
}

/// Table 1 and the harder sets, for `softvision reproduce` (quick = a few seeds each).
pub(crate) fn reproduce(out_dir: &Path, quick: bool) -> anyhow::Result<()> {
    run_experiment(ExperimentArgs {
        experiment: Experiment::All,
        out: out_dir.to_path_buf(),
        quick,
    })
}

/// The options every experiment uses for `set` (documented in BENCHMARKS.md). The radius range
/// brackets the set's true radii with a margin, as a user who knows the scene would set it.
pub(crate) fn experiment_options(set: ExperimentSet) -> CircleOptions {
    let base = CircleOptions::default();
    match set {
        ExperimentSet::Table1 | ExperimentSet::Occlusion(_) => {
            base.min_radius(8.0).max_radius(80.0)
        }
        ExperimentSet::Noise(_) => base.min_radius(8.0).max_radius(80.0),
        ExperimentSet::Subpixel => base.min_radius(8.0).max_radius(70.0),
        ExperimentSet::Multi(n) => base.min_radius(8.0).max_radius(48.0).max_circles(n),
        ExperimentSet::Clutter(_) => base.min_radius(8.0).max_radius(60.0).population_size(128),
    }
}

/// One detection run: the circles and the time `detect_circles` took, ms.
fn timed(image: &GrayImage, options: &CircleOptions) -> anyhow::Result<(Vec<Circle>, f64)> {
    let t = Instant::now();
    let found = detect_circles(image, options)?;
    Ok((found, t.elapsed().as_secs_f64() * 1e3))
}

/// Errors of the detected circle nearest to a truth circle (by centre), if any.
fn match_error(found: &[Circle], (x, y, r): (f32, f32, f32)) -> Option<[f32; 3]> {
    found
        .iter()
        .min_by(|a, b| {
            let da = (a.center_x - x).hypot(a.center_y - y);
            let db = (b.center_x - x).hypot(b.center_y - y);
            da.total_cmp(&db)
        })
        .map(|c| {
            [
                (c.center_x - x).abs(),
                (c.center_y - y).abs(),
                (c.radius - r).abs(),
            ]
        })
}

fn within(e: &[f32; 3], tolerance: f32) -> bool {
    e.iter().all(|&v| v <= tolerance)
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The paper's Table 1: per image time (s) then avg and max |e_x|, |e_y|, |e_r|.
const PAPER_TABLE1: [(f64, [f64; 3], [f64; 3]); 10] = [
    (0.003, [0.046, 0.023, 0.023], [0.046, 0.023, 0.023]),
    (0.001, [0.052, 0.042, 0.052], [0.056, 0.056, 0.056]),
    (0.000, [0.069, 0.023, 0.069], [0.103, 0.035, 0.104]),
    (0.004, [0.003, 0.005, 0.013], [0.005, 0.009, 0.018]),
    (0.025, [0.001, 0.005, 0.013], [0.009, 0.022, 0.018]),
    (0.000, [0.110, 0.077, 0.118], [0.144, 0.126, 0.126]),
    (0.001, [0.014, 0.018, 0.035], [0.044, 0.059, 0.050]),
    (0.001, [0.101, 0.117, 0.171], [0.194, 0.160, 0.194]),
    (0.484, [0.001, 0.001, 0.009], [0.029, 0.009, 0.019]),
    (0.001, [0.068, 0.150, 0.086], [0.068, 0.150, 0.086]),
];

fn table1(out: &Path, quick: bool) -> anyhow::Result<()> {
    let runs = if quick { 5 } else { 100 };
    let mut csv = String::from(
        "image,seed,x,y,r,det_x,det_y,det_r,score,abs_ex,abs_ey,abs_er,time_ms,detected\n",
    );
    let mut md = String::new();
    writeln!(
        md,
        "# Table 1 reproduction\n\n256 × 256 grey images, one anti-aliased filled disk (level 192 on 64, 8 × 8 \
         sub-samples at the boundary), no noise; {runs} runs per image with seeds 0..{runs}; the \
         detector's defaults with radius range [{}, {}] px.\n\
         Time: median ms per image of `detect_circles`, single thread. Detected = all three errors ≤ 0.5 px.\n",
        experiment_options(ExperimentSet::Table1).min_radius,
        experiment_options(ExperimentSet::Table1)
            .max_radius
            .map_or_else(|| "half the image".to_string(), |r| r.to_string()),
    )?;
    md.push_str(
        "| Img | Time ms (median) | Position | x̄ | ȳ | r̄ | Error | \\|e_x\\| | \\|e_y\\| | \\|e_r\\| | paper \\|e_x\\| | paper \\|e_y\\| | paper \\|e_r\\| | paper time s |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let (mut all_times, mut all_err_sum, mut all_err_max, mut detected, mut total) =
        (Vec::new(), [0f64; 3], [0f32; 3], 0usize, 0usize);
    let mut first_overlay = None;
    for (img_i, &truth) in TABLE1.iter().enumerate() {
        let case = experiment_case(ExperimentSet::Table1, img_i);
        let (mut times, mut sum_det, mut sum_err, mut max_err, mut n_ok) =
            (Vec::new(), [0f64; 3], [0f64; 3], [0f32; 3], 0usize);
        for seed in 0..runs {
            let opts = experiment_options(ExperimentSet::Table1).seed(seed as u64);
            let (found, ms) = timed(&case.image, &opts)?;
            times.push(ms);
            total += 1;
            let c = found.first();
            let e = match_error(&found, truth);
            let ok = e.is_some_and(|e| within(&e, 0.5));
            if let (Some(c), Some(e)) = (c, e) {
                for k in 0..3 {
                    sum_err[k] += f64::from(e[k]);
                    max_err[k] = max_err[k].max(e[k]);
                    all_err_max[k] = all_err_max[k].max(e[k]);
                    all_err_sum[k] += f64::from(e[k]);
                }
                sum_det[0] += f64::from(c.center_x);
                sum_det[1] += f64::from(c.center_y);
                sum_det[2] += f64::from(c.radius);
                n_ok += 1;
                if img_i == 0 && seed == 0 {
                    first_overlay = Some(found.clone());
                }
            }
            detected += usize::from(ok);
            let (dx, dy, dr, sc) = c.map_or((f32::NAN, f32::NAN, f32::NAN, f32::NAN), |c| {
                (c.center_x, c.center_y, c.radius, c.score)
            });
            let e = e.unwrap_or([f32::NAN; 3]);
            writeln!(
                csv,
                "{},{seed},{},{},{},{dx:.4},{dy:.4},{dr:.4},{sc:.4},{:.4},{:.4},{:.4},{ms:.4},{}",
                img_i + 1,
                truth.0,
                truth.1,
                truth.2,
                e[0],
                e[1],
                e[2],
                u8::from(ok)
            )?;
        }
        let n = n_ok.max(1) as f64;
        let med = median(&mut times.clone());
        all_times.extend(times);
        let p = PAPER_TABLE1[img_i];
        writeln!(
            md,
            "| {} | {med:.3} | Real | {:.2} | {:.2} | {:.2} | avg | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            img_i + 1,
            truth.0,
            truth.1,
            truth.2,
            sum_err[0] / n,
            sum_err[1] / n,
            sum_err[2] / n,
            p.1[0],
            p.1[1],
            p.1[2],
            p.0
        )?;
        writeln!(
            md,
            "| | | Detected | {:.2} | {:.2} | {:.2} | max | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | |",
            sum_det[0] / n,
            sum_det[1] / n,
            sum_det[2] / n,
            max_err[0],
            max_err[1],
            max_err[2],
            p.2[0],
            p.2[1],
            p.2[2]
        )?;
    }
    let n = total as f64;
    writeln!(
        md,
        "\n**All {total} runs:** detected {detected}/{total} ({:.1} %), mean |e_x| {:.4}, |e_y| {:.4}, |e_r| {:.4} px; \
         max {:.4}, {:.4}, {:.4} px; median time {:.3} ms per image (paper: max error 0.194 px, 5 ms average).",
        100.0 * detected as f64 / n,
        all_err_sum[0] / n,
        all_err_sum[1] / n,
        all_err_sum[2] / n,
        all_err_max[0],
        all_err_max[1],
        all_err_max[2],
        median(&mut all_times)
    )?;
    // The paper's plain three-point circles (no refinement) on the same images and seeds.
    let (mut sum, mut max, mut within_1px, mut times) = ([0f64; 3], [0f32; 3], 0usize, Vec::new());
    for (img_i, &truth) in TABLE1.iter().enumerate() {
        let case = experiment_case(ExperimentSet::Table1, img_i);
        for seed in 0..runs {
            let opts = experiment_options(ExperimentSet::Table1)
                .seed(seed as u64)
                .refine(false);
            let (found, ms) = timed(&case.image, &opts)?;
            times.push(ms);
            if let Some(e) = match_error(&found, truth) {
                within_1px += usize::from(within(&e, 1.0));
                for k in 0..3 {
                    sum[k] += f64::from(e[k]) / n;
                    max[k] = max[k].max(e[k]);
                }
            }
        }
    }
    writeln!(
        md,
        "\n**Without the least-squares refinement** (`refine: false`, the paper's three-point circles; same \
         images and seeds): within 1 px {within_1px}/{total}, mean |e_x| {:.3}, |e_y| {:.3}, |e_r| {:.3} px; \
         max {:.3}, {:.3}, {:.3} px; median time {:.3} ms.",
        sum[0],
        sum[1],
        sum[2],
        max[0],
        max[1],
        max[2],
        median(&mut times)
    )?;
    write_outputs(out, "table1", &csv, &md)?;
    if let Some(found) = first_overlay {
        let case = experiment_case(ExperimentSet::Table1, 0);
        save_overlay(out, "table1", &case, &found)?;
    }
    super::output::out!("{md}")?;
    Ok(())
}

/// Fig. 9: median detection time against radius (one centred disk per radius, 20 seeds).
fn fig9(out: &Path, quick: bool) -> anyhow::Result<()> {
    let seeds = if quick { 3 } else { 20 };
    let radii: Vec<f32> = (1..=15).map(|k| 8.0 * k as f32).collect();
    let mut csv = String::from("radius,median_ms\n");
    let mut points = Vec::new();
    for &r in &radii {
        let image = Scene::new(256, 256).disk(127.5, 127.5, r).render();
        let mut times = Vec::new();
        for seed in 0..seeds {
            let opts = CircleOptions::default()
                .min_radius(5.0)
                .max_radius(125.0)
                .seed(seed);
            times.push(timed(&image, &opts)?.1);
        }
        let m = median(&mut times);
        writeln!(csv, "{r},{m:.4}")?;
        points.push((f64::from(r), m));
    }
    std::fs::write(out.join("fig9.csv"), csv)?;
    plot_fig9(&out.join("fig9.png"), &points)?;
    super::output::outln!("fig9: {}", out.join("fig9.png").display())?;
    Ok(())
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

/// A harder set: detection within 1 px, errors of the detected, time, false circles.
fn harder(out: &Path, name: &str, set: ExperimentSet, quick: bool) -> anyhow::Result<()> {
    let cases = if quick { 10 } else { 200 };
    let options = experiment_options(set);
    let mut csv =
        String::from("case,truth_x,truth_y,truth_r,abs_ex,abs_ey,abs_er,within_1px,time_ms\n");
    let (mut times, mut n_truth, mut n_within, mut n_found, mut sums, mut maxs) =
        (Vec::new(), 0usize, 0usize, 0usize, [0f64; 3], [0f32; 3]);
    let mut n_false = 0usize;
    for i in 0..cases {
        let case = experiment_case(set, i);
        let (found, ms) = timed(&case.image, &options.clone().seed(i as u64))?;
        times.push(ms);
        n_found += found.len();
        let mut used = vec![false; found.len()];
        for &t in &case.truth {
            n_truth += 1;
            let e = match_error(&found, t);
            let ok = e.is_some_and(|e| within(&e, 1.0));
            if let (true, Some(e)) = (ok, e) {
                n_within += 1;
                for k in 0..3 {
                    sums[k] += f64::from(e[k]);
                    maxs[k] = maxs[k].max(e[k]);
                }
                if let Some(j) = found.iter().position(|c| {
                    within(
                        &[
                            (c.center_x - t.0).abs(),
                            (c.center_y - t.1).abs(),
                            (c.radius - t.2).abs(),
                        ],
                        1.0,
                    )
                }) {
                    used[j] = true;
                }
            }
            let e = e.unwrap_or([f32::NAN; 3]);
            writeln!(
                csv,
                "{i},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{},{ms:.4}",
                t.0,
                t.1,
                t.2,
                e[0],
                e[1],
                e[2],
                u8::from(ok)
            )?;
        }
        n_false += used.iter().filter(|u| !**u).count();
        if i == 0 {
            save_overlay(out, name, &case, &found)?;
        }
    }
    let k = n_within.max(1) as f64;
    let mut md = String::new();
    writeln!(
        md,
        "# {name}\n\n{cases} images ({set:?}, 256 × 256, seeds 0..{cases}), options {options:?}.\n\n\
         | circles | within 1 px | false circles | mean \\|e_x\\| | mean \\|e_y\\| | mean \\|e_r\\| | max \\|e_x\\| | max \\|e_y\\| | max \\|e_r\\| | median ms |\n\
         |---|---|---|---|---|---|---|---|---|---|\n\
         | {n_truth} | {n_within} ({:.1} %) | {n_false} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3} | {:.3} | {:.3} |\n\n\
         Errors are over the circles detected within 1 px; {n_found} circles returned in all.",
        100.0 * n_within as f64 / n_truth.max(1) as f64,
        sums[0] / k,
        sums[1] / k,
        sums[2] / k,
        maxs[0],
        maxs[1],
        maxs[2],
        median(&mut times)
    )?;
    write_outputs(out, name, &csv, &md)?;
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
        if body.is_empty() {
            continue;
        }
        let path = out.join(format!("{name}.{ext}"));
        std::fs::write(&path, body).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

fn save_overlay(out: &Path, name: &str, case: &Case, found: &[Circle]) -> anyhow::Result<()> {
    let rgb = image::DynamicImage::ImageLuma8(case.image.clone()).to_rgb8();
    let path = out.join(format!("{name}_overlay.png"));
    draw_overlay(&rgb, found, &case.truth)
        .save(&path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    if !path.exists() {
        bail!("{} was not written", path.display());
    }
    Ok(())
}
