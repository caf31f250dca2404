//! The experiments: the benchmark subsets of [`Benchmark`] run with the detector's defaults, and
//! the paper's §3 Table 1 and Fig. 9. Each returns a report value; the CLI
//! (`softvision circles-experiment`), Python and the tests call these same functions and only
//! format the reports.
//!
//! Matching: a true circle is *found* when some returned circle has |e_x|, |e_y| and |e_r| all
//! within the tolerance (1 px unless said); each returned circle matches at most one true circle
//! (the nearest unmatched, greedily); every returned circle left unmatched is a *false circle*.
//! Times are wall time of one [`detect`] call on the calling thread (edges included, image
//! synthesis excluded).

use crate::detector::{detect, Circle, CircleOptions, EdgeChoice};
use crate::synthetic::Benchmark;
use crate::Error;
use image::GrayImage;
use std::time::Instant;

/// One image's outcome.
#[derive(Debug, Clone, PartialEq)]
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
#[derive(Debug, Clone, PartialEq)]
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
