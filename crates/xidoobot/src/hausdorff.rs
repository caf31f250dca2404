//! Edge-model matching with the partial Hausdorff distance, and its Monte Carlo version
//! (§4.5: "we have optimized the frame rate … by implementing a Monte Carlo version of the
//! Hausdorff distance", Perez-Garcia et al. 2006).
//!
//! # What is matched
//!
//! A model `M` is a set of edge points around an origin; the frame's edge image `I` (Sobel,
//! thresholded) is turned once into its Euclidean distance transform `D(p) = min_{q∈I} |p − q|`
//! (imageproc's exact Felzenszwalb transform). The directed Hausdorff distance of the model
//! placed at translation `t` and scale `s` is `h(M_{t,s}, I) = max_{m∈M} D(s·m + t)`; its
//! partial form `h_f` takes the `⌈f·|M|⌉`-th ranked value instead of the maximum, so a fraction
//! `1 − f` of the model may be occluded or missing (Huttenlocher et al. 1993).
//!
//! # How the search ranks placements
//!
//! Every integer translation of the model origin over the frame, at every configured scale, is
//! scored with the *Hausdorff fraction* at threshold `tau`: the share of model points with
//! `D ≤ tau` — the decision form of the partial distance (`h_f ≤ tau` ⇔ fraction ≥ `f`). Ties
//! are broken by how close the inliers lie. Both are packed in one integer cost per model point
//! (an inlier costs `round(15·D/tau)` ≤ 15, an outlier [`OUTLIER_COST`]), so the summed cost
//! orders placements lexicographically by (outliers, inlier closeness) for models of up to
//! [`MAX_MODEL_POINTS`] points, and the sum over a row of translations is a vector add of one
//! shifted image row per model point, a block of columns at a time in registers.
//!
//! Only distances up to `tau` enter a cost, so the frame path ([`HausdorffMatcher::locate`],
//! [`HausdorffMatcher::locate_edges`]) builds the costs straight from the edge image — each
//! pixel's least cost over the few edge offsets within `tau` — instead of a distance transform
//! of the whole frame; the few distances a report needs come from a ring search. Both paths
//! give the same matches.
//!
//! * [`HausdorffMatcher::locate_exhaustive`] sums every model point at every placement.
//! * [`HausdorffMatcher::locate`] (Monte Carlo) sums a seeded random sample of
//!   [`MatcherConfig::sample_size`] model points per frame on a `u8` copy of the costs (inliers
//!   `round(7·D/tau)`, outliers 255, summed in `u16`: twice the vector lanes), coarse to fine:
//!   on every second row and column, each placement scored with the 2×2-pooled costs — a lower
//!   bound of the sampled cost of its whole 2×2 block of placements, a quarter of the work.
//!   It keeps the [`MatcherConfig::candidates`] best peaks (row minima, one per 2-pixel
//!   neighbourhood), and re-scores each block and its neighbourhood (6×6 placements) with the
//!   whole model. The winner is the placement of least full cost, ties to
//!   the first in (scale, row, column) order — the exhaustive search's own rule — so when the
//!   true optimum is among the candidates both searches return the same placement.
//!
//! Coordinates follow the workspace convention: pixel centres at integer coordinates.

use crate::error::{Error, Result};
use image::{GrayImage, Luma};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Cost of a model point farther than `tau` from every edge (or off the frame).
pub const OUTLIER_COST: u16 = u16::MAX;
/// Largest cost of an inlier (a point exactly `tau` from an edge).
pub const INLIER_LEVELS: u16 = 15;
/// Most model points a matcher takes: `INLIER_LEVELS · n ≤ OUTLIER_COST`, so one more outlier
/// always outweighs any closeness of the inliers.
pub const MAX_MODEL_POINTS: usize = (OUTLIER_COST / INLIER_LEVELS) as usize;

/// An edge model: points relative to the model's origin, pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeModel {
    points: Vec<[f32; 2]>,
}

impl EdgeModel {
    /// A model from points relative to its origin (the location a match reports).
    ///
    /// # Errors
    /// [`Error::EmptyModel`] for no points, [`Error::InvalidParameter`] for a non-finite one.
    pub fn new(points: Vec<[f32; 2]>) -> Result<Self> {
        if points.is_empty() {
            return Err(Error::EmptyModel);
        }
        if let Some(p) = points
            .iter()
            .find(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(Error::invalid(
                "points",
                format!("must be finite, got {p:?}"),
            ));
        }
        Ok(Self { points })
    }

    /// The non-zero pixels of an edge image, relative to its centre `((w−1)/2, (h−1)/2)`.
    ///
    /// # Errors
    /// [`Error::EmptyModel`] when the image has no edge pixel.
    pub fn from_edges(edges: &GrayImage) -> Result<Self> {
        let (cx, cy) = (
            (edges.width() as f32 - 1.0) / 2.0,
            (edges.height() as f32 - 1.0) / 2.0,
        );
        let points = edges
            .enumerate_pixels()
            .filter(|(_, _, p)| p[0] != 0)
            .map(|(x, y, _)| [x as f32 - cx, y as f32 - cy])
            .collect();
        Self::new(points)
    }

    /// `points` points evenly spaced on a circle of `radius` pixels around the origin: the
    /// outline of a ball.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `radius > 0` and `points ≥ 1`.
    pub fn circle(radius: f32, points: usize) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(Error::invalid(
                "radius",
                format!("must be > 0, got {radius}"),
            ));
        }
        if points == 0 {
            return Err(Error::invalid("points", "must be >= 1"));
        }
        let step = std::f32::consts::TAU / points as f32;
        Self::new(
            (0..points)
                .map(|i| {
                    let a = i as f32 * step;
                    [radius * a.cos(), radius * a.sin()]
                })
                .collect(),
        )
    }

    /// The points, relative to the origin.
    pub fn points(&self) -> &[[f32; 2]] {
        &self.points
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: a model has at least one point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The largest |coordinate| of any point (how far the model reaches from its origin).
    pub fn reach(&self) -> f32 {
        self.points
            .iter()
            .map(|p| p[0].abs().max(p[1].abs()))
            .fold(0.0, f32::max)
    }

    /// Integer offsets of the points at `scale` (pixel centres are integers).
    fn offsets(&self, scale: f32) -> impl Iterator<Item = (i32, i32)> + '_ {
        self.points
            .iter()
            .map(move |p| ((p[0] * scale).round() as i32, (p[1] * scale).round() as i32))
    }
}

/// The Euclidean distance transform of an edge image: each pixel's distance to the nearest
/// edge pixel (`f32::INFINITY` everywhere when there is none).
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceImage {
    width: u32,
    height: u32,
    distance: Vec<f32>,
}

impl DistanceImage {
    /// The transform of `edges` (non-zero pixels are edges).
    ///
    /// # Errors
    /// [`Error::BadFrame`] for an empty image.
    pub fn from_edges(edges: &GrayImage) -> Result<Self> {
        let (width, height) = edges.dimensions();
        if width == 0 || height == 0 {
            return Err(Error::BadFrame {
                reason: format!("empty edge image {width}x{height}"),
            });
        }
        let squared = imageproc::distance_transform::euclidean_squared_distance_transform(edges);
        let distance = squared.into_raw().into_iter().map(edge_distance).collect();
        Ok(Self {
            width,
            height,
            distance,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The distances, row-major.
    pub fn as_slice(&self) -> &[f32] {
        &self.distance
    }

    /// The distance at pixel `(x, y)`; `f32::INFINITY` off the image (nothing is known there,
    /// so a model point there counts as unmatched).
    pub fn get(&self, x: i32, y: i32) -> f32 {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return f32::INFINITY;
        }
        self.distance[y as usize * self.width as usize + x as usize]
    }
}

/// A squared distance as the distance both cost paths use (so they quantise identically).
fn edge_distance(d2: f64) -> f32 {
    if d2.is_finite() {
        d2.sqrt() as f32
    } else {
        f32::INFINITY
    }
}

/// Distances to the nearest edge pixel read straight from an edge image, for the few points
/// a report needs (the search itself never needs a distance beyond `tau`): a ring search out
/// to [`RING_REACH`] pixels, beyond it a scan of every edge pixel. Same values as the
/// [`DistanceImage`] of the edges.
#[derive(Debug)]
struct EdgeDistances<'a> {
    edges: &'a GrayImage,
    list: std::cell::OnceCell<Vec<(i32, i32)>>,
}

/// How far the ring search of [`EdgeDistances`] looks before it scans every edge pixel.
const RING_REACH: i32 = 8;

impl<'a> EdgeDistances<'a> {
    fn new(edges: &'a GrayImage) -> Self {
        Self {
            edges,
            list: std::cell::OnceCell::new(),
        }
    }

    fn is_edge(&self, x: i32, y: i32) -> bool {
        x >= 0
            && y >= 0
            && (x as u32) < self.edges.width()
            && (y as u32) < self.edges.height()
            && self.edges.get_pixel(x as u32, y as u32)[0] != 0
    }

    /// The distance at `(x, y)` when an edge lies within [`RING_REACH`] of it (infinite off
    /// the image, like [`DistanceImage::get`]); `None` when every edge is farther.
    fn near(&self, x: i32, y: i32) -> Option<f32> {
        let (w, h) = (self.edges.width() as i32, self.edges.height() as i32);
        if x < 0 || y < 0 || x >= w || y >= h {
            return Some(f32::INFINITY);
        }
        let mut best = i32::MAX;
        for r in 0..=RING_REACH {
            // Every pixel of ring r is at least r away: nothing there can beat `best`.
            if r * r > best {
                break;
            }
            for (dx, dy) in ring(r) {
                if self.is_edge(x + dx, y + dy) {
                    best = best.min(dx * dx + dy * dy);
                }
            }
        }
        // Within the searched square every edge at distance ≤ RING_REACH was seen.
        (best <= RING_REACH * RING_REACH).then(|| edge_distance(f64::from(best)))
    }

    /// The distance at `(x, y)` (on the image) by a scan of every edge pixel.
    fn far(&self, x: i32, y: i32) -> f32 {
        let list = self.list.get_or_init(|| {
            self.edges
                .enumerate_pixels()
                .filter(|(_, _, p)| p[0] != 0)
                .map(|(x, y, _)| (x as i32, y as i32))
                .collect()
        });
        list.iter()
            .map(|&(ex, ey)| i64::from(ex - x).pow(2) + i64::from(ey - y).pow(2))
            .min()
            .map_or(f32::INFINITY, |d2| edge_distance(d2 as f64))
    }

    /// The partial distance over `points` (pixels): the `⌈fraction·n⌉`-th smallest distance.
    /// When enough points have an edge within the ring search, the rank falls among them
    /// (every other point is farther) and no edge pixel list is built.
    fn partial(&self, points: &[(i32, i32)], fraction: f32) -> f32 {
        let near: Vec<Option<f32>> = points.iter().map(|&(x, y)| self.near(x, y)).collect();
        let k = ((fraction * points.len() as f32).ceil() as usize).clamp(1, points.len().max(1));
        let finite = near.iter().flatten().filter(|d| d.is_finite()).count();
        let d = near
            .iter()
            .zip(points)
            .map(|(n, &(x, y))| match n {
                Some(d) => *d,
                None if finite >= k => f32::INFINITY,
                None => self.far(x, y),
            })
            .collect();
        ranked(d, fraction)
    }
}

/// The offsets on the square ring of Chebyshev radius `r` (the origin for `r = 0`).
fn ring(r: i32) -> impl Iterator<Item = (i32, i32)> {
    (-r..=r).flat_map(move |dy| {
        let xs: Vec<i32> = if dy.abs() == r {
            (-r..=r).collect()
        } else {
            vec![-r, r]
        };
        xs.into_iter().map(move |dx| (dx, dy))
    })
}

/// The Sobel edges of a grey frame (ga-circle's kernel), thresholded on the gradient magnitude,
/// as a 0/255 image. A step of `h` grey levels has magnitude `4h`.
///
/// # Errors
/// [`Error::BadFrame`] for an empty frame.
pub fn edge_image(frame: &GrayImage, threshold: f32) -> Result<GrayImage> {
    let g = ga_circle::sobel_edges(frame).map_err(|e| Error::BadFrame {
        reason: e.to_string(),
    })?;
    // Squared magnitudes are exact in i32 (≤ 2 · 1020²): compare them with ⌊t²⌋.
    let t2 = (f64::from(threshold.max(0.0)).powi(2)).min(f64::from(i32::MAX)) as i32;
    let data = g
        .gx()
        .iter()
        .zip(g.gy())
        .map(|(&a, &b)| {
            let (a, b) = (i32::from(a), i32::from(b));
            if a * a + b * b > t2 {
                255
            } else {
                0
            }
        })
        .collect();
    GrayImage::from_raw(g.width(), g.height(), data).ok_or_else(|| Error::BadFrame {
        reason: "edge image size".into(),
    })
}

/// The exact directed Hausdorff distance `max_{a∈A} min_{b∈B} |a − b|` (what SciPy's
/// `scipy.spatial.distance.directed_hausdorff` computes), by brute force with the early break of
/// Taha and Hanbury (2015). `f64::INFINITY` when `b` is empty and `a` is not; 0 for an empty `a`.
pub fn directed_hausdorff(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    let mut cmax = 0.0f64;
    for p in a {
        let mut cmin = f64::INFINITY;
        for q in b {
            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            if d < cmax {
                // This point cannot raise the maximum any more.
                cmin = d;
                break;
            }
            cmin = cmin.min(d);
        }
        if cmin > cmax && cmin.is_finite() {
            cmax = cmin;
        } else if !cmin.is_finite() {
            return f64::INFINITY;
        }
    }
    cmax.sqrt()
}

/// The partial directed Hausdorff distance of `model` placed at `(x, y)` and `scale` to the
/// edges behind `distance`: the `⌈fraction·n⌉`-th smallest of the model points' distances
/// (`fraction = 1` is the full directed distance). Points off the frame count as infinitely far.
///
/// # Errors
/// [`Error::InvalidParameter`] unless `0 < fraction ≤ 1` and `scale > 0`.
pub fn partial_hausdorff(
    model: &EdgeModel,
    distance: &DistanceImage,
    x: i32,
    y: i32,
    scale: f32,
    fraction: f32,
) -> Result<f32> {
    if !(fraction > 0.0 && fraction <= 1.0) {
        return Err(Error::invalid(
            "fraction",
            format!("must be in (0, 1], got {fraction}"),
        ));
    }
    if !(scale.is_finite() && scale > 0.0) {
        return Err(Error::invalid("scale", format!("must be > 0, got {scale}")));
    }
    Ok(ranked(
        model
            .offsets(scale)
            .map(|(dx, dy)| distance.get(x + dx, y + dy))
            .collect(),
        fraction,
    ))
}

/// The `⌈fraction·n⌉`-th smallest of `d` (non-empty; `0 < fraction ≤ 1`).
fn ranked(mut d: Vec<f32>, fraction: f32) -> f32 {
    if d.is_empty() {
        return f32::INFINITY;
    }
    let k = ((fraction * d.len() as f32).ceil() as usize).clamp(1, d.len()) - 1;
    let (_, kth, _) = d.select_nth_unstable_by(k, f32::total_cmp);
    *kth
}

/// The matcher's knobs; every field's default is in [`MatcherConfig::default`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct MatcherConfig {
    /// Distance (pixels) within which a model point counts as matched. Default 1: the
    /// fraction is flat over shifts up to `tau` along a straight edge, so `tau` is also the
    /// localisation tolerance.
    pub tau: f32,
    /// Fraction `f` of the reported partial Hausdorff distance. Default 0.7 (30 % of the
    /// model may be missing).
    pub fraction: f32,
    /// A match needs at least this share of model points within `tau`; below it the target is
    /// reported not found. Default 0.5.
    pub min_inlier_fraction: f32,
    /// Model points sampled per frame by the Monte Carlo search (at most [`MAX_SAMPLE_SIZE`]).
    /// Default 48 (with 16 peaks: the exhaustive search's placement on 800/800 seeded
    /// scenes).
    pub sample_size: usize,
    /// Peaks the Monte Carlo stage hands to the full-model re-scoring. Default 16.
    pub candidates: usize,
    /// Scales searched, each > 0. Default `[0.9, 1.0, 1.1]`.
    pub scales: Vec<f32>,
    /// Sobel magnitude threshold of the edge image ([`edge_image`]). Default 120 (a step of 30
    /// grey levels).
    pub edge_threshold: f32,
    /// Seed of the point sampling. Default 0.
    pub seed: u64,
}

impl Default for MatcherConfig {
    fn default() -> Self {
        Self {
            tau: 1.0,
            fraction: 0.7,
            min_inlier_fraction: 0.5,
            sample_size: 48,
            candidates: 16,
            scales: vec![0.9, 1.0, 1.1],
            edge_threshold: 120.0,
            seed: 0,
        }
    }
}

impl MatcherConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        if !(self.tau.is_finite() && self.tau > 0.0) {
            return Err(Error::invalid(
                "tau",
                format!("must be > 0, got {}", self.tau),
            ));
        }
        if !(self.fraction > 0.0 && self.fraction <= 1.0) {
            return Err(Error::invalid(
                "fraction",
                format!("must be in (0, 1], got {}", self.fraction),
            ));
        }
        if !(0.0..=1.0).contains(&self.min_inlier_fraction) {
            return Err(Error::invalid(
                "min_inlier_fraction",
                format!("must be in [0, 1], got {}", self.min_inlier_fraction),
            ));
        }
        if !(1..=MAX_SAMPLE_SIZE).contains(&self.sample_size) {
            return Err(Error::invalid(
                "sample_size",
                format!("must be in 1..={MAX_SAMPLE_SIZE}, got {}", self.sample_size),
            ));
        }
        if self.candidates == 0 {
            return Err(Error::invalid("candidates", "must be >= 1"));
        }
        if self.scales.is_empty() {
            return Err(Error::invalid("scales", "must hold at least one scale"));
        }
        if let Some(s) = self
            .scales
            .iter()
            .find(|s| !(s.is_finite() && **s > 0.0 && **s <= 64.0))
        {
            return Err(Error::invalid(
                "scales",
                format!("each must be in (0, 64], got {s}"),
            ));
        }
        if !(self.edge_threshold.is_finite() && self.edge_threshold >= 0.0) {
            return Err(Error::invalid(
                "edge_threshold",
                format!("must be >= 0, got {}", self.edge_threshold),
            ));
        }
        Ok(())
    }
}

/// Where the model was found.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Match {
    /// Whether enough of the model matched ([`MatcherConfig::min_inlier_fraction`]).
    pub found: bool,
    /// Column of the model origin (integer pixel centre).
    pub center_x: f32,
    /// Row of the model origin.
    pub center_y: f32,
    /// The scale of the best placement.
    pub scale: f32,
    /// Share of model points within `tau` of an edge there.
    pub inlier_fraction: f32,
    /// Partial Hausdorff distance `h_f` there, pixels.
    pub partial_hausdorff: f32,
    /// Summed cost of the whole model there (the ranking criterion; lower is better).
    pub cost: u64,
}

/// Columns the row kernels sum in registers at once (a block of accumulators stays in vector
/// registers while every model point's shifted cost row is added to it).
const BLOCK: usize = 32;
/// Inlier levels of the sampled stage's `u8` costs: `SAMPLED_LEVELS · k < SAMPLED_OUTLIER`, so
/// for samples of up to 36 points its sums order placements by (outliers, closeness) too.
const SAMPLED_LEVELS: f32 = 7.0;
/// Cost of an outlier in the sampled stage; a sum of up to 257 of them fits its `u16`
/// accumulators.
const SAMPLED_OUTLIER: u8 = u8::MAX;
/// Largest sample the sampled stage's `u16` sums can hold.
pub const MAX_SAMPLE_SIZE: usize = (u16::MAX / SAMPLED_OUTLIER as u16) as usize;

/// The cost images: the distance transform quantised to per-point costs, padded so that every
/// model point at every placement (and every column of a kernel's last block) reads inside.
#[derive(Debug, Clone)]
struct CostImage {
    width: usize,
    height: usize,
    pad: usize,
    stride: usize,
    /// The ranking cost: inlier `round(15·D/tau)`, outlier [`OUTLIER_COST`].
    full: Vec<u16>,
    /// The sampled stage's cost: inlier `round(7·D/tau)`, outlier [`SAMPLED_OUTLIER`]; half
    /// the bytes and twice the vector lanes of `full`.
    sampled: Vec<u8>,
}

/// The sampled costs pooled for the coarse grid: at padded pixel `(X, Y)` the least of the 2×2
/// pixels from it, so a model point's pooled cost at placement `(2i, 2j)` bounds its cost at
/// all four placements `(2i + {0,1}, 2j + {0,1})`. Stored as two planes of the even and odd
/// columns (`X = 2c + q` at `q·plane_len + Y·half_stride + c`) so that consecutive coarse
/// placements read consecutive bytes.
#[derive(Debug, Clone)]
struct Pooled {
    data: Vec<u8>,
    pad: usize,
    half_stride: usize,
    plane_len: usize,
}

impl Pooled {
    fn new(costs: &CostImage) -> Self {
        let stride = costs.stride;
        let rows = costs.sampled.len() / stride;
        let half_stride = stride.div_ceil(2) + BLOCK;
        let plane_len = half_stride * rows;
        let mut data = vec![SAMPLED_OUTLIER; 2 * plane_len];
        // One more outlier column so that every pixel has a right-hand neighbour.
        let mut v = vec![SAMPLED_OUTLIER; stride + 2];
        let mut h = vec![SAMPLED_OUTLIER; stride + 1];
        for r in 0..rows {
            let row = &costs.sampled[r * stride..][..stride];
            // Below the last row lies padding (outliers): the row alone is the least there.
            match costs.sampled.get((r + 1) * stride..(r + 2) * stride) {
                Some(next) => {
                    for ((m, &a), &b) in v.iter_mut().zip(row).zip(next) {
                        *m = a.min(b);
                    }
                }
                None => v[..stride].copy_from_slice(row),
            }
            // The horizontal least of each pixel and its right neighbour (a vector min), then
            // split into the even and odd columns' planes.
            for (m, w) in h.iter_mut().zip(v.windows(2)) {
                *m = w[0].min(w[1]);
            }
            let (even, odd) = data.split_at_mut(plane_len);
            let even = &mut even[r * half_stride..][..stride.div_ceil(2)];
            let odd = &mut odd[r * half_stride..][..stride.div_ceil(2)];
            for ((e, o), pair) in even.iter_mut().zip(odd.iter_mut()).zip(h.chunks_exact(2)) {
                *e = pair[0];
                *o = pair[1];
            }
        }
        Self {
            data,
            pad: costs.pad,
            half_stride,
            plane_len,
        }
    }

    /// Offsets of the model points at `scale` into the pooled planes, relative to
    /// [`Self::coarse_base`].
    fn coarse_offsets(&self, model: &EdgeModel, scale: f32) -> Vec<isize> {
        model
            .offsets(scale)
            .map(|(dx, dy)| {
                // `pad` exceeds the model's reach: the padded column is never negative.
                let x = (self.pad as i32 + dx) as usize;
                ((x % 2) * self.plane_len) as isize
                    + dy as isize * self.half_stride as isize
                    + (x / 2) as isize
            })
            .collect()
    }

    /// Index in the pooled planes of the coarse placement `(2i, 2j)`, before the offset.
    fn coarse_base(&self, i: usize, j: usize) -> usize {
        (2 * j + self.pad) * self.half_stride + i
    }

    /// For the coarse placements `i0..i0 + acc.len()` of coarse row `j` (`acc.len()` a
    /// multiple of [`BLOCK`]), the summed pooled cost of `offsets`: a lower bound of the
    /// sampled cost over each 2×2 block of placements.
    fn sum_coarse(&self, i0: usize, j: usize, offsets: &[isize], acc: &mut [u16]) {
        sum_blocks(&self.data, self.coarse_base(i0, j), offsets, acc);
    }
}

impl CostImage {
    fn new(distance: &DistanceImage, tau: f32, pad: usize) -> Self {
        let (width, height) = (distance.width as usize, distance.height as usize);
        let stride = width + BLOCK + 2 * pad;
        let len = stride * (height + 2 * pad);
        let mut full = vec![OUTLIER_COST; len];
        let mut sampled = vec![SAMPLED_OUTLIER; len];
        let (k_full, k_sampled) = (f32::from(INLIER_LEVELS) / tau, SAMPLED_LEVELS / tau);
        for (y, row) in distance.distance.chunks_exact(width).enumerate() {
            let at = (y + pad) * stride + pad;
            let out_full = &mut full[at..][..width];
            let out_sampled = &mut sampled[at..][..width];
            for ((f, s), &d) in out_full.iter_mut().zip(out_sampled.iter_mut()).zip(row) {
                if d <= tau {
                    *f = (d * k_full).round() as u16;
                    *s = (d * k_sampled).round() as u8;
                }
            }
        }
        Self {
            width,
            height,
            pad,
            stride,
            full,
            sampled,
        }
    }

    /// The same costs straight from the edge image: only distances up to `tau` matter to
    /// them, so each pixel takes the least cost over the few edge offsets within `tau` — no
    /// distance transform of the whole frame. Equal to [`Self::new`] of the edges' transform.
    fn from_edges(edges: &GrayImage, tau: f32, pad: usize) -> Self {
        let (width, height) = (edges.width() as usize, edges.height() as usize);
        let stride = width + BLOCK + 2 * pad;
        let len = stride * (height + 2 * pad);
        let mut full = vec![OUTLIER_COST; len];
        let mut sampled = vec![SAMPLED_OUTLIER; len];
        let (k_full, k_sampled) = (f32::from(INLIER_LEVELS) / tau, SAMPLED_LEVELS / tau);
        let r = tau.floor() as i64;
        let raw = edges.as_raw();
        for dy in -r..=r {
            for dx in -r..=r {
                let d = edge_distance((dx * dx + dy * dy) as f64);
                if d > tau {
                    continue;
                }
                let (cf, cs) = ((d * k_full).round() as u16, (d * k_sampled).round() as u8);
                // Pixel (x, y) costs at most (cf, cs) where (x + dx, y + dy) is an edge.
                let (xa, xb) = (
                    (-dx).max(0) as usize,
                    (width as i64 - dx.max(0)).max(0) as usize,
                );
                if xa >= xb {
                    continue;
                }
                for y in 0..height {
                    let sy = y as i64 + dy;
                    if sy < 0 || sy >= height as i64 {
                        continue;
                    }
                    let from = (sy as usize * width + xa) as i64 + dx;
                    let src = &raw[from as usize..][..xb - xa];
                    let at = (y + pad) * stride + pad + xa;
                    // Branch-free selects, so each loop is a vector min.
                    for (f, &e) in full[at..][..xb - xa].iter_mut().zip(src) {
                        *f = (*f).min(if e != 0 { cf } else { OUTLIER_COST });
                    }
                    for (c, &e) in sampled[at..][..xb - xa].iter_mut().zip(src) {
                        *c = (*c).min(if e != 0 { cs } else { SAMPLED_OUTLIER });
                    }
                }
            }
        }
        Self {
            width,
            height,
            pad,
            stride,
            full,
            sampled,
        }
    }

    /// Flat offsets of the model points at `scale`.
    fn offsets(&self, model: &EdgeModel, scale: f32) -> Vec<isize> {
        model
            .offsets(scale)
            .map(|(dx, dy)| dy as isize * self.stride as isize + dx as isize)
            .collect()
    }

    /// Index of the placement `(x, y)` (origin at that pixel).
    fn base(&self, x: usize, y: usize) -> usize {
        (y + self.pad) * self.stride + x + self.pad
    }

    /// For the columns `x0..x0 + acc.len()` of row `y` (`acc.len()` a multiple of [`BLOCK`]),
    /// the summed full cost of `offsets`.
    fn sum_full(&self, x0: usize, y: usize, offsets: &[isize], acc: &mut [u32]) {
        sum_blocks(&self.full, self.base(x0, y), offsets, acc);
    }

    /// The placement's full cost, or `None` as soon as it exceeds `bound` (it cannot win; a
    /// placement of cost exactly `bound` still can, on the tie-break).
    fn cost_at_most(&self, x: usize, y: usize, offsets: &[isize], bound: u64) -> Option<u64> {
        let base = self.base(x, y) as isize;
        let cost = &self.full[..];
        let mut sum = 0u64;
        for chunk in offsets.chunks(16) {
            sum += chunk
                .iter()
                .map(|&off| u64::from(cost[(base + off) as usize]))
                .sum::<u64>();
            if sum > bound {
                return None;
            }
        }
        Some(sum)
    }
}

/// `acc[i] = Σ_off cost[base + off + i]`, a block of [`BLOCK`] columns at a time so the block's
/// sums stay in registers across all offsets (`acc.len()` is a multiple of `BLOCK`; the
/// padding keeps every read inside `cost`). `A` is wide enough for the sum by the callers'
/// bounds (≤ 257 sampled points of ≤ 255; ≤ 65 537 full points of ≤ 65 535).
fn sum_blocks<C, A>(cost: &[C], base: usize, offsets: &[isize], acc: &mut [A])
where
    C: Copy,
    A: Copy + Default + From<C> + std::ops::AddAssign,
{
    for (b, out) in acc.chunks_exact_mut(BLOCK).enumerate() {
        let mut sums = [A::default(); BLOCK];
        let at = (base + b * BLOCK) as isize;
        for &off in offsets {
            let start = (at + off) as usize;
            for (s, &c) in sums.iter_mut().zip(&cost[start..start + BLOCK]) {
                *s += A::from(c);
            }
        }
        out.copy_from_slice(&sums);
    }
}

/// A placement and its cost; ordered by (cost, scale index, row, column) — the exhaustive
/// scan's order, so both searches break ties the same way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Placement {
    cost: u64,
    scale: usize,
    y: usize,
    x: usize,
}

impl Placement {
    /// No placement at all (an empty frame): it reports "not found".
    const NONE: Placement = Placement {
        cost: u64::MAX,
        scale: 0,
        y: 0,
        x: 0,
    };
}

/// Candidates closer than this (pixels, each axis, same scale) are one peak: only the better is
/// kept, and the re-scoring visits this radius around each, so the suppressed ones are scored.
const SUPPRESSION: i64 = 2;

/// Inserts `p` into the sorted candidate list (at most `cap` long), keeping one placement per
/// peak.
fn insert_candidate(best: &mut Vec<Placement>, p: Placement, cap: usize) {
    let near = |b: &Placement| {
        b.scale == p.scale
            && (b.x as i64 - p.x as i64).abs() <= SUPPRESSION
            && (b.y as i64 - p.y as i64).abs() <= SUPPRESSION
    };
    if let Some(i) = best.iter().position(near) {
        if best[i] <= p {
            return;
        }
        best.remove(i);
    }
    let at = best.partition_point(|b| *b <= p);
    best.insert(at, p);
    best.truncate(cap);
}

/// The Monte Carlo Hausdorff matcher of one edge model.
///
/// ```
/// use xidoobot::hausdorff::{EdgeModel, HausdorffMatcher, MatcherConfig};
/// use image::{GrayImage, Luma};
///
/// // A bright disc of radius 12 at (60, 40) on a dark frame.
/// let frame = GrayImage::from_fn(120, 90, |x, y| {
///     let (dx, dy) = (x as f32 - 60.0, y as f32 - 40.0);
///     Luma([if dx * dx + dy * dy <= 144.0 { 220 } else { 30 }])
/// });
/// let model = EdgeModel::circle(12.0, 200)?;
/// let mut matcher = HausdorffMatcher::new(model, MatcherConfig::default())?;
/// let m = matcher.locate(&frame)?;
/// assert!(m.found);
/// assert!((m.center_x - 60.0).abs() <= 1.0 && (m.center_y - 40.0).abs() <= 1.0);
/// # Ok::<(), xidoobot::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct HausdorffMatcher {
    model: EdgeModel,
    config: MatcherConfig,
    rng: ChaCha8Rng,
}

impl HausdorffMatcher {
    /// A matcher for `model`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad configuration or a model of more than
    /// [`MAX_MODEL_POINTS`] points.
    pub fn new(model: EdgeModel, config: MatcherConfig) -> Result<Self> {
        config.validate()?;
        if model.len() > MAX_MODEL_POINTS {
            return Err(Error::invalid(
                "model",
                format!(
                    "at most {MAX_MODEL_POINTS} points (the ranking cost's bound), got {}",
                    model.len()
                ),
            ));
        }
        let rng = ChaCha8Rng::seed_from_u64(config.seed);
        Ok(Self { model, config, rng })
    }

    /// The model.
    pub fn model(&self) -> &EdgeModel {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &MatcherConfig {
        &self.config
    }

    /// The Monte Carlo search on a grey frame (its Sobel edges included).
    ///
    /// # Errors
    /// [`Error::BadFrame`] for an empty frame.
    pub fn locate(&mut self, frame: &GrayImage) -> Result<Match> {
        let edges = edge_image(frame, self.config.edge_threshold)?;
        Ok(self.locate_edges(&edges))
    }

    /// The exhaustive search on a grey frame: every model point at every placement.
    ///
    /// # Errors
    /// [`Error::BadFrame`] for an empty frame.
    pub fn locate_exhaustive(&self, frame: &GrayImage) -> Result<Match> {
        let edges = edge_image(frame, self.config.edge_threshold)?;
        Ok(self.locate_exhaustive_edges(&edges))
    }

    /// The exhaustive search on an edge image, its costs built as [`Self::locate_edges`]'s.
    pub fn locate_exhaustive_edges(&self, edges: &GrayImage) -> Match {
        if edges.width() == 0 || edges.height() == 0 {
            return self.report(Placement::NONE, f32::INFINITY);
        }
        let costs = self.costs_of_edges(edges);
        let p = self.search_exhaustive(&costs);
        self.report_edges(p, edges)
    }

    /// Padding of the cost images: the model's reach at the largest scale.
    fn pad(&self) -> usize {
        let max_scale = self.config.scales.iter().copied().fold(0.0, f32::max);
        (self.model.reach() * max_scale).ceil() as usize + 2
    }

    fn costs_of_edges(&self, edges: &GrayImage) -> CostImage {
        CostImage::from_edges(edges, self.config.tau, self.pad())
    }

    /// The Monte Carlo search on an edge image (non-zero pixels are edges), without a
    /// distance transform: the costs need distances up to `tau` only. The same answer as
    /// [`Self::locate_in`] on the edges' [`DistanceImage`].
    pub fn locate_edges(&mut self, edges: &GrayImage) -> Match {
        self.locate_edges_in_window(edges, [0, 0, u32::MAX, u32::MAX])
    }

    /// [`Self::locate_edges`] with the model origin restricted to a window, as
    /// [`Self::locate_in_window`].
    pub fn locate_edges_in_window(&mut self, edges: &GrayImage, window: [u32; 4]) -> Match {
        if edges.width() == 0 || edges.height() == 0 {
            return self.report(Placement::NONE, f32::INFINITY);
        }
        let costs = self.costs_of_edges(edges);
        let p = self.search(&costs, window);
        self.report_edges(p, edges)
    }

    /// The Monte Carlo search on a distance transform; draws the next sample of model points.
    pub fn locate_in(&mut self, distance: &DistanceImage) -> Match {
        self.locate_in_window(distance, [0, 0, u32::MAX, u32::MAX])
    }

    /// [`Self::locate_in`] with the model origin restricted to the columns `window[0]..window[2]`
    /// and rows `window[1]..window[3]` (clamped to the frame): a tracker's search around the
    /// last position.
    pub fn locate_in_window(&mut self, distance: &DistanceImage, window: [u32; 4]) -> Match {
        let costs = CostImage::new(distance, self.config.tau, self.pad());
        let p = self.search(&costs, window);
        self.report_dt(p, distance)
    }

    /// The exhaustive search on a distance transform.
    pub fn locate_exhaustive_in(&self, distance: &DistanceImage) -> Match {
        let costs = CostImage::new(distance, self.config.tau, self.pad());
        let p = self.search_exhaustive(&costs);
        self.report_dt(p, distance)
    }

    /// The Monte Carlo search: the sampled stage over the window, then the full-model
    /// re-scoring of its best peaks.
    fn search(&mut self, costs: &CostImage, window: [u32; 4]) -> Placement {
        let x0 = (window[0] as usize).min(costs.width.saturating_sub(1));
        let y0 = (window[1] as usize).min(costs.height.saturating_sub(1));
        let x1 = (window[2] as usize).clamp(x0 + 1, costs.width);
        let y1 = (window[3] as usize).clamp(y0 + 1, costs.height);
        let n = self.model.len();
        let sample: Vec<usize> = if self.config.sample_size >= n {
            (0..n).collect()
        } else {
            let mut s =
                rand::seq::index::sample(&mut self.rng, n, self.config.sample_size).into_vec();
            // Ascending order keeps the sampled rows' reads in memory order.
            s.sort_unstable();
            s
        };
        // The coarse grid: placement (2i, 2j) stands for its 2×2 block of placements.
        let pooled = Pooled::new(costs);
        let (i0, i1) = (x0 / 2, x1.div_ceil(2));
        let (j0, j1) = (y0 / 2, y1.div_ceil(2));
        let mut acc = vec![0u16; (i1 - i0).div_ceil(BLOCK) * BLOCK];
        let mut best: Vec<Placement> = Vec::with_capacity(self.config.candidates + 1);
        let full: Vec<Vec<isize>> = self
            .config
            .scales
            .iter()
            .map(|&s| costs.offsets(&self.model, s))
            .collect();
        for (si, &scale) in self.config.scales.iter().enumerate() {
            let coarse = pooled.coarse_offsets(&self.model, scale);
            let sampled: Vec<isize> = sample.iter().map(|&i| coarse[i]).collect();
            for j in j0..j1 {
                pooled.sum_coarse(i0, j, &sampled, &mut acc);
                let mut worst = if best.len() < self.config.candidates {
                    u16::MAX
                } else {
                    best[best.len() - 1].cost as u16
                };
                for (b, block) in acc.chunks_exact(BLOCK).enumerate() {
                    // Most blocks hold no placement better than the worst kept one: one vector
                    // min rejects them.
                    if block.iter().copied().min().unwrap_or(u16::MAX) >= worst {
                        continue;
                    }
                    let ib = i0 + b * BLOCK;
                    for (i, &c) in (ib..i1).zip(block) {
                        // Only a row's local minima can be peaks: a better neighbour would
                        // suppress this one (and re-scoring visits its neighbourhood anyway).
                        // Ties go to the lower column.
                        let k = i - i0;
                        let left = k.checked_sub(1).map_or(u16::MAX, |l| acc[l]);
                        let right = if i + 1 < i1 { acc[k + 1] } else { u16::MAX };
                        if c < worst && left > c && right >= c {
                            let p = Placement {
                                cost: u64::from(c),
                                scale: si,
                                y: 2 * j,
                                x: 2 * i,
                            };
                            insert_candidate(&mut best, p, self.config.candidates);
                            if best.len() == self.config.candidates {
                                worst = best[best.len() - 1].cost as u16;
                            }
                        }
                    }
                }
            }
        }
        // Re-score every candidate block and its neighbourhood with the whole model, best
        // bound first so the running winner is good early and most placements are abandoned
        // after a few points (a partial sum only grows).
        let mut winner: Option<Placement> = None;
        let mut consider = |x: i64, y: i64, scale: usize| {
            if x < 0 || y < 0 || x >= costs.width as i64 || y >= costs.height as i64 {
                return;
            }
            let (x, y) = (x as usize, y as usize);
            let bound = winner.map_or(u64::MAX, |w| w.cost);
            if let Some(cost) = costs.cost_at_most(x, y, &full[scale], bound) {
                let p = Placement { cost, scale, y, x };
                if winner.is_none_or(|w| p < w) {
                    winner = Some(p);
                }
            }
        };
        // The blocks' own placements first: the bound is then tight before the neighbourhoods.
        for cand in &best {
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                consider(cand.x as i64 + dx, cand.y as i64 + dy, cand.scale);
            }
        }
        for cand in &best {
            for dy in -SUPPRESSION..=SUPPRESSION + 1 {
                for dx in -SUPPRESSION..=SUPPRESSION + 1 {
                    if !(0..=1).contains(&dx) || !(0..=1).contains(&dy) {
                        consider(cand.x as i64 + dx, cand.y as i64 + dy, cand.scale);
                    }
                }
            }
        }
        // `best` holds at least one placement: the frame is non-empty and candidates ≥ 1.
        winner.unwrap_or(Placement::NONE)
    }

    /// Every model point at every placement, the same kernel on the full costs.
    fn search_exhaustive(&self, costs: &CostImage) -> Placement {
        let mut acc = vec![0u32; costs.width.div_ceil(BLOCK) * BLOCK];
        let mut winner: Option<Placement> = None;
        for (si, &s) in self.config.scales.iter().enumerate() {
            let offsets = costs.offsets(&self.model, s);
            for y in 0..costs.height {
                costs.sum_full(0, y, &offsets, &mut acc);
                for (x, &c) in acc.iter().enumerate().take(costs.width) {
                    let p = Placement {
                        cost: u64::from(c),
                        scale: si,
                        y,
                        x,
                    };
                    if winner.is_none_or(|w| p < w) {
                        winner = Some(p);
                    }
                }
            }
        }
        winner.unwrap_or(Placement::NONE)
    }

    /// The model's pixels placed at `p`.
    fn placed(&self, p: &Placement) -> Vec<(i32, i32)> {
        let (x, y) = (p.x as i32, p.y as i32);
        self.model
            .offsets(self.config.scales[p.scale])
            .map(|(dx, dy)| (x + dx, y + dy))
            .collect()
    }

    /// The match at `p` with its partial distance from the distance transform.
    fn report_dt(&self, p: Placement, distance: &DistanceImage) -> Match {
        let d = self
            .placed(&p)
            .into_iter()
            .map(|(x, y)| distance.get(x, y))
            .collect();
        self.report(p, ranked(d, self.config.fraction))
    }

    /// The match at `p` with its partial distance read from the edge image.
    fn report_edges(&self, p: Placement, edges: &GrayImage) -> Match {
        let partial = EdgeDistances::new(edges).partial(&self.placed(&p), self.config.fraction);
        self.report(p, partial)
    }

    /// The match at `p`, whose partial distance is `partial`.
    fn report(&self, p: Placement, partial: f32) -> Match {
        let scale = self.config.scales[p.scale];
        let n = self.model.len() as u64;
        let outliers = (p.cost / u64::from(OUTLIER_COST)).min(n);
        let inlier_fraction = (n - outliers) as f32 / n as f32;
        let (x, y) = (p.x as i32, p.y as i32);
        Match {
            found: inlier_fraction >= self.config.min_inlier_fraction && p.cost != u64::MAX,
            center_x: x as f32,
            center_y: y as f32,
            scale,
            inlier_fraction,
            partial_hausdorff: partial,
            cost: p.cost,
        }
    }
}

/// A seeded edge-level test scene for the matcher: the model drawn at a random placement with a
/// share of its points missing, plus clutter: random segments, isolated edge pixels, and
/// distractors — copies of the 45 % of the model's points nearest one of them, which score
/// close to the damaged target, so a search that trusts a small sample of points picks them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeSceneConfig {
    /// Frame width. Default 320.
    pub width: u32,
    /// Frame height. Default 240.
    pub height: u32,
    /// Share of the model's points left out. Default 0.3.
    pub missing: f32,
    /// Random straight segments of clutter. Default 40.
    pub clutter_segments: usize,
    /// Random isolated edge pixels. Default 600.
    pub clutter_points: usize,
    /// Partial copies of the model elsewhere in the frame. Default 3.
    pub distractors: usize,
    /// Scale the model is drawn at. Default 1.
    pub scale: f32,
}

impl Default for EdgeSceneConfig {
    fn default() -> Self {
        Self {
            width: 320,
            height: 240,
            missing: 0.3,
            clutter_segments: 40,
            clutter_points: 600,
            distractors: 3,
            scale: 1.0,
        }
    }
}

/// Draws one [`EdgeSceneConfig`] scene of `model` from `seed`: the edge image and the true
/// placement of the origin.
pub fn edge_scene(
    model: &EdgeModel,
    config: &EdgeSceneConfig,
    seed: u64,
) -> (GrayImage, (i32, i32)) {
    use rand::Rng;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (w, h) = (config.width.max(1), config.height.max(1));
    let mut img = GrayImage::new(w, h);
    let reach = (model.reach() * config.scale).ceil() as i32 + 1;
    let (lo_x, hi_x) = (
        reach.min(w as i32 / 2),
        (w as i32 - reach).max(w as i32 / 2 + 1),
    );
    let (lo_y, hi_y) = (
        reach.min(h as i32 / 2),
        (h as i32 - reach).max(h as i32 / 2 + 1),
    );
    let truth = (rng.random_range(lo_x..hi_x), rng.random_range(lo_y..hi_y));
    let put = |img: &mut GrayImage, x: i32, y: i32| {
        if x >= 0 && y >= 0 && x < w as i32 && y < h as i32 {
            img.put_pixel(x as u32, y as u32, Luma([255]));
        }
    };
    let offsets: Vec<(i32, i32)> = model.offsets(config.scale).collect();
    // Missing edges come as an occlusion: the share `missing` of points nearest a random model
    // point is left out (dropping scattered single points would leave every gap within `tau`
    // of a neighbour, which no real occluder does).
    let nearest = |anchor: (i32, i32)| {
        let mut idx: Vec<usize> = (0..offsets.len()).collect();
        idx.sort_by_key(|&i| {
            let (dx, dy) = (offsets[i].0 - anchor.0, offsets[i].1 - anchor.1);
            (dx * dx + dy * dy, i)
        });
        idx
    };
    let anchor = offsets[rng.random_range(0..offsets.len())];
    let gone = (offsets.len() as f32 * config.missing.clamp(0.0, 1.0)).round() as usize;
    let mut keep = vec![true; offsets.len()];
    for i in nearest(anchor).into_iter().take(gone) {
        keep[i] = false;
    }
    for (&(dx, dy), _) in offsets.iter().zip(&keep).filter(|(_, k)| **k) {
        put(&mut img, truth.0 + dx, truth.1 + dy);
    }
    let part = (offsets.len() * 9).div_ceil(20);
    for _ in 0..config.distractors {
        let anchor = offsets[rng.random_range(0..offsets.len())];
        let at = (rng.random_range(lo_x..hi_x), rng.random_range(lo_y..hi_y));
        for i in nearest(anchor).into_iter().take(part) {
            put(&mut img, at.0 + offsets[i].0, at.1 + offsets[i].1);
        }
    }
    for _ in 0..config.clutter_segments {
        let (x0, y0) = (rng.random_range(0..w) as f32, rng.random_range(0..h) as f32);
        let a: f32 = rng.random_range(0.0..std::f32::consts::TAU);
        let len: f32 = rng.random_range(10.0..60.0);
        for i in 0..len as i32 {
            let t = i as f32;
            put(
                &mut img,
                (x0 + t * a.cos()).round() as i32,
                (y0 + t * a.sin()).round() as i32,
            );
        }
    }
    for _ in 0..config.clutter_points {
        put(
            &mut img,
            rng.random_range(0..w) as i32,
            rng.random_range(0..h) as i32,
        );
    }
    (img, truth)
}

/// A 200-point landmark-like edge model (a circle inside a square frame with a notch, so it is
/// neither rotation- nor mirror-symmetric): the benchmark model.
pub fn landmark_model() -> EdgeModel {
    let mut pts = Vec::with_capacity(200);
    // Circle of radius 10: 80 points.
    for i in 0..80 {
        let a = i as f32 * std::f32::consts::TAU / 80.0;
        pts.push([10.0 * a.cos(), 10.0 * a.sin()]);
    }
    // Square of half-side 18 missing part of its top edge: 120 points.
    let side: Vec<f32> = (0..36).map(|i| -18.0 + i as f32).collect();
    for &t in &side {
        pts.push([t, 18.0]);
        pts.push([-18.0, t]);
        pts.push([18.0, -t]);
    }
    for &t in side.iter().take(12) {
        pts.push([t, -18.0]);
    }
    EdgeModel { points: pts }
}
