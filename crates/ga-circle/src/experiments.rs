//! The experiments: the paper's §3 Table 1 ([`table1`]) and Fig. 9 ([`fig9`]), the harder
//! [`ExperimentSet`]s ([`experiment`]) and the benchmark subsets of [`Benchmark`] run with the
//! detector's defaults ([`benchmark`]). Each returns a report value that serialises (serde); the
//! CLI (`softvision circles-experiment`, `softvision reproduce`), Python
//! (`pysoftvision.circles`) and the tests call these same functions and only format the
//! reports.
//!
//! Matching: a true circle is *found* when some returned circle has |e_x|, |e_y| and |e_r| all
//! within the tolerance (1 px unless said); each returned circle matches at most one true circle
//! (the nearest unmatched, greedily); every returned circle left unmatched is a *false circle*.
//! Times are wall time of one [`detect`] call on the calling thread (edges included, image
//! synthesis excluded).

use crate::detector::{detect, Circle, CircleOptions, EdgeChoice};
use crate::synthetic::{experiment_case, Benchmark, ExperimentSet, Scene, EXPERIMENT_SIZE, TABLE1};
use crate::Error;
use image::GrayImage;
use serde::Serialize;
use std::time::Instant;

/// One image's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageResult {
    /// The true circles (x, y, r).
    pub truth: Vec<(f32, f32, f32)>,
    /// What the detector returned.
    pub found: Vec<Circle>,
    /// For each true circle, its |e_x|, |e_y|, |e_r| when found within the tolerance.
    pub errors: Vec<Option<[f32; 3]>>,
    /// Returned circles that match no true circle.
    pub false_circles: usize,
    /// How the edge map was made.
    pub edges: EdgeChoice,
    /// Wall time of the detection, ms.
    pub time_ms: f64,
}

/// Match `found` against `truth` (see the module doc): per true circle its errors if found, and
/// the number of false circles.
pub fn match_circles(
    found: &[Circle],
    truth: &[(f32, f32, f32)],
    tolerance: f32,
) -> (Vec<Option<[f32; 3]>>, usize) {
    let mut used = vec![false; found.len()];
    let errors = truth
        .iter()
        .map(|&(x, y, r)| {
            let best = found
                .iter()
                .enumerate()
                .filter(|(j, _)| !used[*j])
                .map(|(j, c)| {
                    let e = [
                        (c.center_x - x).abs(),
                        (c.center_y - y).abs(),
                        (c.radius - r).abs(),
                    ];
                    (j, e)
                })
                .filter(|(_, e)| e.iter().all(|&v| v <= tolerance))
                .min_by(|a, b| (a.1[0] + a.1[1] + a.1[2]).total_cmp(&(b.1[0] + b.1[1] + b.1[2])));
            best.map(|(j, e)| {
                used[j] = true;
                e
            })
        })
        .collect();
    let false_circles = used.iter().filter(|u| !**u).count();
    (errors, false_circles)
}

/// Run the detector on one image and score it against `truth`.
///
/// # Errors
/// As [`detect`].
pub fn run_image(
    image: &GrayImage,
    truth: &[(f32, f32, f32)],
    options: &CircleOptions,
    tolerance: f32,
) -> Result<ImageResult, Error> {
    let t = Instant::now();
    let detection = detect(image, options)?;
    let time_ms = t.elapsed().as_secs_f64() * 1e3;
    let (errors, false_circles) = match_circles(&detection.circles, truth, tolerance);
    Ok(ImageResult {
        truth: truth.to_vec(),
        found: detection.circles,
        errors,
        false_circles,
        edges: detection.edges,
        time_ms,
    })
}

/// The outcome of a set of images.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SetReport {
    /// The set's name.
    pub name: String,
    /// The options of image 0 (the others differ only in their seed).
    pub options: CircleOptions,
    /// Each image.
    pub images: Vec<ImageResult>,
}

impl SetReport {
    /// True circles in all.
    pub fn circles(&self) -> usize {
        self.images.iter().map(|i| i.truth.len()).sum()
    }
    /// True circles found within the tolerance.
    pub fn found(&self) -> usize {
        self.errors().count()
    }
    /// The found fraction, in [0, 1] (1 for a set without circles).
    pub fn found_fraction(&self) -> f64 {
        let n = self.circles();
        if n == 0 {
            1.0
        } else {
            self.found() as f64 / n as f64
        }
    }
    fn errors(&self) -> impl Iterator<Item = &[f32; 3]> {
        self.images.iter().flat_map(|i| i.errors.iter().flatten())
    }
    /// Mean |e_x|, |e_y|, |e_r| of the found circles, px (NaN when none was found).
    pub fn mean_error(&self) -> [f64; 3] {
        let n = self.found() as f64;
        let mut sum = [0f64; 3];
        for e in self.errors() {
            for k in 0..3 {
                sum[k] += f64::from(e[k]);
            }
        }
        sum.map(|s| if n > 0.0 { s / n } else { f64::NAN })
    }
    /// Largest |e_x|, |e_y|, |e_r| of the found circles, px.
    pub fn max_error(&self) -> [f32; 3] {
        let mut max = [0f32; 3];
        for e in self.errors() {
            for k in 0..3 {
                max[k] = max[k].max(e[k]);
            }
        }
        max
    }
    /// False circles in all.
    pub fn false_circles(&self) -> usize {
        self.images.iter().map(|i| i.false_circles).sum()
    }
    /// Median detection time per image, ms.
    pub fn median_ms(&self) -> f64 {
        median(self.images.iter().map(|i| i.time_ms).collect())
    }
    /// Images whose edge map was blurred first.
    pub fn presmoothed(&self) -> usize {
        self.images.iter().filter(|i| i.edges.presmooth).count()
    }
    /// Median edge threshold used.
    pub fn median_threshold(&self) -> f64 {
        median(
            self.images
                .iter()
                .map(|i| f64::from(i.edges.edge_threshold))
                .collect(),
        )
    }
}

/// The median of `v` (the upper one for an even count; NaN when empty).
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The options a user gives for `set`: the defaults, the set's radius range and circles per
/// image, nothing else.
pub fn benchmark_options(set: Benchmark) -> CircleOptions {
    let (lo, hi) = set.radius_range();
    CircleOptions::default()
        .min_radius(lo)
        .max_radius(hi)
        .max_circles(set.circles_per_image())
}

/// Cases `cases` of `set` with `options` (seed `i` for case `i`), within 1 px.
///
/// # Errors
/// As [`detect`].
pub fn benchmark(
    set: Benchmark,
    cases: std::ops::Range<usize>,
    options: &CircleOptions,
) -> Result<SetReport, Error> {
    let images = cases
        .map(|i| {
            let case = set.case(i);
            run_image(
                &case.image,
                &case.truth,
                &options.clone().seed(i as u64),
                1.0,
            )
        })
        .collect::<Result<_, _>>()?;
    Ok(SetReport {
        name: set.name(),
        options: options.clone(),
        images,
    })
}

/// The options every [`ExperimentSet`] runs with: the defaults, and a radius range that brackets
/// the set's true radii with a margin, as a user who knows the scene would set it (and the
/// circle count of a multi-circle set).
pub fn experiment_options(set: ExperimentSet) -> CircleOptions {
    let base = CircleOptions::default();
    match set {
        ExperimentSet::Table1 | ExperimentSet::Occlusion(_) | ExperimentSet::Noise(_) => {
            base.min_radius(8.0).max_radius(80.0)
        }
        ExperimentSet::Subpixel => base.min_radius(8.0).max_radius(70.0),
        ExperimentSet::Multi(n) => base.min_radius(8.0).max_radius(48.0).max_circles(n),
        ExperimentSet::Clutter(_) => base.min_radius(8.0).max_radius(60.0).population_size(128),
    }
}

/// Cases `cases` of an [`ExperimentSet`] with [`experiment_options`] (seed `i` for case `i`),
/// within 1 px.
///
/// # Errors
/// As [`detect`].
pub fn experiment(
    name: &str,
    set: ExperimentSet,
    cases: std::ops::Range<usize>,
) -> Result<SetReport, Error> {
    let options = experiment_options(set);
    let images = cases
        .map(|i| {
            let case = experiment_case(set, i);
            run_image(
                &case.image,
                &case.truth,
                &options.clone().seed(i as u64),
                1.0,
            )
        })
        .collect::<Result<_, _>>()?;
    Ok(SetReport {
        name: name.into(),
        options,
        images,
    })
}

/// One row of the paper's Table 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperTable1Row {
    /// Time, s.
    pub time_s: f64,
    /// Mean |e_x|, |e_y|, |e_r| over its 100 runs, px.
    pub mean_error: [f64; 3],
    /// Largest |e_x|, |e_y|, |e_r|, px.
    pub max_error: [f64; 3],
}

const fn paper_row(time_s: f64, mean_error: [f64; 3], max_error: [f64; 3]) -> PaperTable1Row {
    PaperTable1Row {
        time_s,
        mean_error,
        max_error,
    }
}

/// The paper's Table 1, image by image (its circles are [`TABLE1`]).
pub const PAPER_TABLE1: [PaperTable1Row; 10] = [
    paper_row(0.003, [0.046, 0.023, 0.023], [0.046, 0.023, 0.023]),
    paper_row(0.001, [0.052, 0.042, 0.052], [0.056, 0.056, 0.056]),
    paper_row(0.000, [0.069, 0.023, 0.069], [0.103, 0.035, 0.104]),
    paper_row(0.004, [0.003, 0.005, 0.013], [0.005, 0.009, 0.018]),
    paper_row(0.025, [0.001, 0.005, 0.013], [0.009, 0.022, 0.018]),
    paper_row(0.000, [0.110, 0.077, 0.118], [0.144, 0.126, 0.126]),
    paper_row(0.001, [0.014, 0.018, 0.035], [0.044, 0.059, 0.050]),
    paper_row(0.001, [0.101, 0.117, 0.171], [0.194, 0.160, 0.194]),
    paper_row(0.484, [0.001, 0.001, 0.009], [0.029, 0.009, 0.019]),
    paper_row(0.001, [0.068, 0.150, 0.086], [0.068, 0.150, 0.086]),
];

/// The paper's bound on every Table 1 error, px ("lower than 0.194 pixels").
pub const PAPER_TABLE1_MAX_ERROR: f64 = 0.194;

/// The paper's average time to find one circle, ms.
pub const PAPER_TABLE1_TIME_MS: f64 = 5.0;

/// A Table 1 run counts as detected when |e_x|, |e_y| and |e_r| are all within this, px.
pub const TABLE1_TOLERANCE: f32 = 0.5;

/// One run of Table 1.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Run {
    /// Image number, 1 ..= 10.
    pub image: usize,
    /// GA seed.
    pub seed: u64,
    /// The best circle returned, if any.
    pub found: Option<Circle>,
    /// Its |e_x|, |e_y|, |e_r|, px.
    pub error: Option<[f32; 3]>,
    /// Whether all three errors are within [`TABLE1_TOLERANCE`].
    pub detected: bool,
    /// Wall time of the detection, ms.
    pub time_ms: f64,
}

/// One image of Table 1 over its runs, beside the paper's row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Image {
    /// Image number, 1 ..= 10.
    pub image: usize,
    /// The true circle (x, y, r).
    pub truth: [f32; 3],
    /// Runs in which a circle was returned.
    pub runs_with_a_circle: usize,
    /// Runs detected within [`TABLE1_TOLERANCE`].
    pub detected: usize,
    /// Mean returned centre and radius (x̄, ȳ, r̄).
    pub mean_detected: [f64; 3],
    /// Mean |e_x|, |e_y|, |e_r|, px.
    pub mean_error: [f64; 3],
    /// Largest |e_x|, |e_y|, |e_r|, px.
    pub max_error: [f32; 3],
    /// Median detection time, ms.
    pub median_ms: f64,
    /// The paper's row.
    pub paper: PaperTable1Row,
}

/// A set of runs summarised.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ErrorSummary {
    /// Runs.
    pub runs: usize,
    /// Runs detected within `tolerance_px`.
    pub detected: usize,
    /// The tolerance, px.
    pub tolerance_px: f32,
    /// Mean |e_x|, |e_y|, |e_r| over the runs that returned a circle, px.
    pub mean_error: [f64; 3],
    /// Largest |e_x|, |e_y|, |e_r|, px.
    pub max_error: [f32; 3],
    /// Median detection time, ms.
    pub median_ms: f64,
}

impl ErrorSummary {
    fn of(runs: &[Table1Run], tolerance_px: f32) -> Self {
        let errors: Vec<[f32; 3]> = runs.iter().filter_map(|r| r.error).collect();
        let mut mean = [0f64; 3];
        let mut max = [0f32; 3];
        for e in &errors {
            for k in 0..3 {
                mean[k] += f64::from(e[k]) / errors.len() as f64;
                max[k] = max[k].max(e[k]);
            }
        }
        Self {
            runs: runs.len(),
            detected: errors
                .iter()
                .filter(|e| e.iter().all(|&v| v <= tolerance_px))
                .count(),
            tolerance_px,
            mean_error: if errors.is_empty() {
                [f64::NAN; 3]
            } else {
                mean
            },
            max_error: max,
            median_ms: median(runs.iter().map(|r| r.time_ms).collect()),
        }
    }
}

/// The paper's Table 1 reproduced ([`table1`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Report {
    /// Runs per image (seeds 0 .. runs).
    pub runs_per_image: u64,
    /// Side of the square images, px.
    pub image_size: u32,
    /// The options of every run but its seed.
    pub options: CircleOptions,
    /// The ten images, in the paper's order.
    pub images: Vec<Table1Image>,
    /// Every run: image 1's seeds first.
    pub runs: Vec<Table1Run>,
    /// All runs together (detected = within [`TABLE1_TOLERANCE`]).
    pub all: ErrorSummary,
    /// The same images and seeds with `refine: false` and `target_fitness: 1.0` — the paper's
    /// plain three-point circles (detected = within 1 px).
    pub without_refinement: ErrorSummary,
    /// The paper's error bound, px.
    pub paper_max_error_px: f64,
    /// The paper's average time, ms.
    pub paper_time_ms: f64,
}

impl Table1Report {
    /// The report as JSON (the CLI's `table1.json`, Python's `table1()` dict).
    pub fn to_json(&self) -> String {
        // Numbers (NaN as null), strings, bools and options: serialising cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Whether every run is detected and its largest error is within the paper's bound.
    pub fn within_paper_bound(&self) -> bool {
        self.all.detected == self.all.runs
            && self
                .all
                .max_error
                .iter()
                .all(|&e| f64::from(e) <= self.paper_max_error_px)
    }

    /// Image `i`'s (0-based) first run, seed 0 (for the contact sheet).
    pub fn first_run(&self, i: usize) -> Option<&Table1Run> {
        self.runs.iter().find(|r| r.image == i + 1)
    }
}

/// The paper's Table 1: its ten circles ([`TABLE1`], drawn by [`experiment_case`]) with `runs`
/// seeds each (the paper ran 100), the options of [`experiment_options`] for
/// [`ExperimentSet::Table1`] (the defaults and the radius range [8, 80]); and the same runs
/// without refinement.
///
/// # Errors
/// As [`detect`] (none for these images and options).
pub fn table1(runs: u64) -> Result<Table1Report, Error> {
    let options = experiment_options(ExperimentSet::Table1);
    let mut all = Vec::new();
    let mut plain = Vec::new();
    let mut images = Vec::new();
    for (i, &truth) in TABLE1.iter().enumerate() {
        let case = experiment_case(ExperimentSet::Table1, i);
        let first = all.len();
        for seed in 0..runs {
            let opts = options.clone().seed(seed);
            all.push(table1_run(
                &case.image,
                truth,
                i,
                seed,
                &opts,
                TABLE1_TOLERANCE,
            )?);
            plain.push(table1_run(
                &case.image,
                truth,
                i,
                seed,
                // The paper's GA, whose three-point circle is the answer: it runs on to a
                // perfect circle (or stalls) rather than stopping at one good enough to refine.
                &opts.clone().refine(false).target_fitness(1.0),
                1.0,
            )?);
        }
        let these = &all[first..];
        let with = these.iter().filter(|r| r.found.is_some()).count();
        let mut mean_detected = [0f64; 3];
        for c in these.iter().filter_map(|r| r.found) {
            mean_detected[0] += f64::from(c.center_x) / with as f64;
            mean_detected[1] += f64::from(c.center_y) / with as f64;
            mean_detected[2] += f64::from(c.radius) / with as f64;
        }
        let summary = ErrorSummary::of(these, TABLE1_TOLERANCE);
        images.push(Table1Image {
            image: i + 1,
            truth: [truth.0, truth.1, truth.2],
            runs_with_a_circle: with,
            detected: summary.detected,
            mean_detected,
            mean_error: summary.mean_error,
            max_error: summary.max_error,
            median_ms: summary.median_ms,
            paper: PAPER_TABLE1[i],
        });
    }
    Ok(Table1Report {
        runs_per_image: runs,
        image_size: EXPERIMENT_SIZE,
        all: ErrorSummary::of(&all, TABLE1_TOLERANCE),
        without_refinement: ErrorSummary::of(&plain, 1.0),
        options,
        images,
        runs: all,
        paper_max_error_px: PAPER_TABLE1_MAX_ERROR,
        paper_time_ms: PAPER_TABLE1_TIME_MS,
    })
}

fn table1_run(
    image: &GrayImage,
    truth: (f32, f32, f32),
    i: usize,
    seed: u64,
    options: &CircleOptions,
    tolerance: f32,
) -> Result<Table1Run, Error> {
    let t = Instant::now();
    let detection = detect(image, options)?;
    let time_ms = t.elapsed().as_secs_f64() * 1e3;
    let found = detection.circles.first().copied();
    let error = found.map(|c| {
        [
            (c.center_x - truth.0).abs(),
            (c.center_y - truth.1).abs(),
            (c.radius - truth.2).abs(),
        ]
    });
    Ok(Table1Run {
        image: i + 1,
        seed,
        found,
        error,
        detected: error.is_some_and(|e| e.iter().all(|&v| v <= tolerance)),
        time_ms,
    })
}

/// One radius of Fig. 9.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fig9Point {
    /// The disc's radius, px.
    pub radius: f32,
    /// Median detection time over the seeds, ms.
    pub median_ms: f64,
    /// Runs whose best circle is within 1 px of the disc.
    pub found: usize,
}

/// Fig. 9 reproduced ([`fig9`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig9Report {
    /// Seeds per radius.
    pub seeds: u64,
    /// The options of every run but its seed.
    pub options: CircleOptions,
    /// One point per radius, ascending.
    pub points: Vec<Fig9Point>,
    /// The slope of log(median time) against log(radius): 2 is the paper's "quadratic rate".
    pub growth_exponent: f64,
}

impl Fig9Report {
    /// The report as JSON (the CLI's `fig9.json`, Python's `fig9()` dict).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// Fig. 9: median detection time against the radius — one disc centred in a 256 × 256 image
/// per radius 8, 16, …, 120 px, `seeds` seeds each, radius range [5, 125], defaults otherwise.
///
/// # Errors
/// As [`detect`] (none for these images and options).
pub fn fig9(seeds: u64) -> Result<Fig9Report, Error> {
    let options = CircleOptions::default().min_radius(5.0).max_radius(125.0);
    let centre = 0.5 * (EXPERIMENT_SIZE as f32 - 1.0);
    let mut points = Vec::new();
    for k in 1..=15 {
        let radius = 8.0 * k as f32;
        let image = Scene::new(EXPERIMENT_SIZE, EXPERIMENT_SIZE)
            .disk(centre, centre, radius)
            .render();
        let truth = [(centre, centre, radius)];
        let mut times = Vec::new();
        let mut found = 0;
        for seed in 0..seeds {
            let r = run_image(&image, &truth, &options.clone().seed(seed), 1.0)?;
            times.push(r.time_ms);
            found += usize::from(r.errors[0].is_some());
        }
        points.push(Fig9Point {
            radius,
            median_ms: median(times),
            found,
        });
    }
    let growth_exponent = growth_exponent(
        &points
            .iter()
            .map(|p| (f64::from(p.radius), p.median_ms))
            .collect::<Vec<_>>(),
    );
    Ok(Fig9Report {
        seeds,
        options,
        points,
        growth_exponent,
    })
}

/// The least-squares slope of log(y) against log(x) over the points with both positive (NaN
/// with fewer than two): the exponent of a power law y ∝ x^k.
///
/// ```
/// let quadratic: Vec<(f64, f64)> = (1..6).map(|x| (x as f64, 3.0 * (x * x) as f64)).collect();
/// assert!((ga_circle::experiments::growth_exponent(&quadratic) - 2.0).abs() < 1e-9);
/// ```
pub fn growth_exponent(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = logs.len() as f64;
    if logs.len() < 2 {
        return f64::NAN;
    }
    let (mx, my) = logs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = logs.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    if sxx == 0.0 {
        f64::NAN
    } else {
        sxy / sxx
    }
}
