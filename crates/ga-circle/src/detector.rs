//! `detect_circles`: edges, then one GA run per circle, then refinement.

use crate::edges::{binomial_blur, estimate_noise, sobel_edges, EdgeMap, Gradients};
use crate::geometry::{
    circle_through, circumference_fitness_within, curved_fitness, prepare_tables, refine_with,
    SubpixelCache, ORIENTATION_TOLERANCE,
};
use crate::Error;
use genetic::rand::Rng;
use genetic::{ChaCha8Rng, Crossover, GaConfig, GenomeLayout, Mutation, Problem, Selection};
use image::{DynamicImage, GrayImage};
use serde::Serialize;
use std::ops::ControlFlow;
use std::sync::Mutex;

/// A detected circle. Coordinates: `center_x` is the column, `center_y` the row, pixel centres at
/// integer coordinates (the OpenCV and scikit-image convention); `radius` in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Circle {
    /// Column of the centre, px.
    pub center_x: f32,
    /// Row of the centre, px.
    pub center_y: f32,
    /// Radius, px; always within `[min_radius, max_radius]`.
    pub radius: f32,
    /// Eq. 19 fitness of the returned circle in [0, 1]: the fraction of its circumference samples
    /// on edge pixels (times the optional completeness and size factors).
    pub score: f32,
}

/// Options of [`detect_circles`]. Build with [`CircleOptions::default`] and the setters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CircleOptions {
    /// Smallest radius searched, px, in (0, image diagonal + `center_margin`]. The default is 5.
    pub min_radius: f32,
    /// Largest radius searched, px, ≥ `min_radius`; `None` means half the image's smaller side
    /// (or, when `min_radius` is larger, the largest circle that can cross the image); values
    /// beyond that largest circle (∞ included) are clamped to it. The default is `None`.
    pub max_radius: Option<f32>,
    /// Most circles returned, ≥ 1. The default is 1.
    pub max_circles: usize,
    /// Sobel-magnitude threshold of an edge pixel, in [0, 1443]; a step of `h` grey levels has
    /// magnitude `4h`. `None` (the default) lets the detector choose it from the image: see
    /// [`EdgeChoice`] for how.
    pub edge_threshold: Option<f32>,
    /// Blur with a 5-tap binomial (σ ≈ 1 px) before Sobel, for noisy images. `None` (the
    /// default) lets the detector decide from its noise estimate: see [`EdgeChoice`].
    pub presmooth: Option<bool>,
    /// Stop looking for more circles when the best fitness falls below this, in [0, 1]. The
    /// default is 0.3 (so a circle of which 40 % of the rim shows is still found).
    pub min_score: f32,
    /// Smallest distance between two returned circles' centres, px (as OpenCV's `minDist`): a
    /// circle centred closer than this to a better one — the inner rim of a coin, a second fit
    /// of the same disc — is dropped and its edge points removed. `None` (the default) means
    /// `min_radius`; `Some(0.0)` keeps concentric circles.
    pub min_distance: Option<f32>,
    /// How far outside the image a centre may lie, px (≥ 0; 0 keeps centres inside the image).
    /// The default is 0.
    pub center_margin: f32,
    /// Count a circumference sample as an edge hit only if the edge pixel's gradient points
    /// along the radius, with one polarity all round — beyond the paper's plain E(x, y), it
    /// keeps straight edges, corners and noise from scoring as arcs. The GA's fitness allows
    /// ~8° ([`ORIENTATION_TOLERANCE`](crate::ORIENTATION_TOLERANCE)); the rescoring of its refined
    /// candidates allows ~34° and drops runs of hits that lie on a straight edge
    /// ([`curved_fitness`](crate::curved_fitness)). The default is `true`.
    pub oriented_edges: bool,
    /// Score the circles the GA proposes on the edge map thinned to one pixel (non-maximum
    /// suppression along the gradient, as Canny): the GA searches the thick thresholded band
    /// (which forgives its three-point circles a pixel), then its best few distinct circles are
    /// refined and rescored on the ridge, where a circle must lie on the edges' crest to score,
    /// so tangents to straight edges and arcs grazing a thick band score half as much (the
    /// candidates are taken best first, and one that rescores at least 0.95 ends the list).
    /// The reported `score` is then the ridge score. The default is `true`.
    pub thin_edges: bool,
    /// Refine each circle by least squares on the sub-pixel edge points near it — beyond the
    /// paper, which takes the three-point circle as is. The default is `true`. Without it the
    /// GA's circle is returned as it is, so set `target_fitness` to 1.0 as well to let the GA
    /// polish it (the default target stops at the first circle good enough to refine).
    pub refine: bool,
    /// Weight in [0, 1] of the completeness factor: fitness × (1 − w + w · C), C the fraction of
    /// 16 arcs at least half covered by edges. The default is 0 (the paper's plain eq. 19).
    pub completeness_weight: f32,
    /// A preferred radius, px: fitness × exp(−size_weight · ((r − preferred) / preferred)²).
    /// The default is `None`.
    pub preferred_radius: Option<f32>,
    /// Strength of the preferred-size factor, ≥ 0. The default is 1.
    pub size_weight: f32,
    /// GA population per circle, 2 ..= 2^20. The default is 64.
    pub population_size: usize,
    /// GA generations per circle at most, ≥ 1. The default is 60.
    pub max_generations: usize,
    /// Stop a circle's GA when its best fitness has not improved for this many generations.
    /// The default is 8.
    pub stall_generations: usize,
    /// Improvements of the best fitness by at most this much do not reset the stall count, in
    /// [0, 1]. The default is 0.01 (about one circumference sample of a 15 px circle).
    pub stall_tolerance: f32,
    /// Stop a circle's GA as soon as a circle scores at least this (1 = every sample on an edge),
    /// after the wave of eight individuals that holds it (see `genetic::TARGET_WAVE`). The
    /// default is 0.95: a circle with 95 % of its circumference on radial edges of the thick
    /// band lies on a rim of the image, and the refinement and ridge rescoring that follow
    /// settle its last pixel (on the benchmark's clean, noisy, occluded and multi-disc subsets
    /// the returned circles are the same bit for bit as with 1.0, which took about three times
    /// as many evaluations on a clean disc); a partly hidden rim scores below it.
    pub target_fitness: f32,
    /// A best fitness of at least this, unimproved (beyond `stall_tolerance`) for
    /// `confirm_generations` generations, is confirmed: the GA stops then instead of waiting
    /// `stall_generations` for it. In [0, 1]; at or above `target_fitness` it confirms nothing
    /// the target does not already stop at. The default is 0.8: a rim that covers 80 % of a
    /// candidate's circumference with radial edges is found, and the refinement and rescoring
    /// that follow settle the last pixel, so the wait only costs time; partly hidden circles
    /// (40 % of the rim showing, or less) score below it and keep the full stall rule.
    pub confirm_fitness: f32,
    /// Generations without improvement that confirm a best fitness of at least
    /// `confirm_fitness`, ≥ 1. The default is 3.
    pub confirm_generations: usize,
    /// Evaluate fitness on the rayon pool (same result; slower for small images, where one
    /// evaluation is ~0.1 µs). The default is `false`.
    pub parallel: bool,
    /// Seed of the GA (same seed, same circles). The default is 0.
    pub seed: u64,
}

impl Default for CircleOptions {
    fn default() -> Self {
        Self {
            min_radius: 5.0,
            max_radius: None,
            max_circles: 1,
            edge_threshold: None,
            presmooth: None,
            min_score: 0.3,
            min_distance: None,
            center_margin: 0.0,
            refine: true,
            thin_edges: true,
            oriented_edges: true,
            completeness_weight: 0.0,
            preferred_radius: None,
            size_weight: 1.0,
            population_size: 64,
            max_generations: 60,
            stall_generations: 8,
            stall_tolerance: 0.01,
            target_fitness: 0.95,
            confirm_fitness: 0.8,
            confirm_generations: 3,
            parallel: false,
            seed: 0,
        }
    }
}

macro_rules! setters {
    ($($(#[$doc:meta])* $name:ident: $ty:ty),* $(,)?) => {$(
        $(#[$doc])*
        #[must_use]
        pub fn $name(mut self, $name: $ty) -> Self {
            self.$name = $name;
            self
        }
    )*};
}

impl CircleOptions {
    setters! {
        /// Set [`CircleOptions::min_radius`].
        min_radius: f32,
        /// Set [`CircleOptions::max_circles`].
        max_circles: usize,
        /// Set [`CircleOptions::min_score`].
        min_score: f32,
        /// Set [`CircleOptions::center_margin`].
        center_margin: f32,
        /// Set [`CircleOptions::thin_edges`].
        thin_edges: bool,
        /// Set [`CircleOptions::refine`].
        refine: bool,
        /// Set [`CircleOptions::oriented_edges`].
        oriented_edges: bool,
        /// Set [`CircleOptions::completeness_weight`].
        completeness_weight: f32,
        /// Set [`CircleOptions::size_weight`].
        size_weight: f32,
        /// Set [`CircleOptions::population_size`].
        population_size: usize,
        /// Set [`CircleOptions::max_generations`].
        max_generations: usize,
        /// Set [`CircleOptions::stall_generations`].
        stall_generations: usize,
        /// Set [`CircleOptions::stall_tolerance`].
        stall_tolerance: f32,
        /// Set [`CircleOptions::target_fitness`].
        target_fitness: f32,
        /// Set [`CircleOptions::confirm_fitness`].
        confirm_fitness: f32,
        /// Set [`CircleOptions::confirm_generations`].
        confirm_generations: usize,
        /// Set [`CircleOptions::parallel`].
        parallel: bool,
        /// Set [`CircleOptions::seed`].
        seed: u64,
    }

    /// Fix [`CircleOptions::edge_threshold`] (no automatic choice).
    #[must_use]
    pub fn edge_threshold(mut self, threshold: f32) -> Self {
        self.edge_threshold = Some(threshold);
        self
    }

    /// Fix [`CircleOptions::presmooth`] (no automatic choice).
    #[must_use]
    pub fn presmooth(mut self, presmooth: bool) -> Self {
        self.presmooth = Some(presmooth);
        self
    }

    /// Set [`CircleOptions::max_radius`].
    #[must_use]
    pub fn max_radius(mut self, max_radius: f32) -> Self {
        self.max_radius = Some(max_radius);
        self
    }

    /// Set [`CircleOptions::min_distance`].
    #[must_use]
    pub fn min_distance(mut self, distance: f32) -> Self {
        self.min_distance = Some(distance);
        self
    }

    /// Set [`CircleOptions::preferred_radius`].
    #[must_use]
    pub fn preferred_radius(mut self, radius: f32) -> Self {
        self.preferred_radius = Some(radius);
        self
    }

    /// The radius range these options search in an image of `width × height`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-positive or non-finite `min_radius`, a `min_radius`
    /// larger than any circle that can cross the image (its diagonal, plus `center_margin`), or
    /// `min_radius > max_radius`.
    pub fn radius_range(&self, width: u32, height: u32) -> Result<(f32, f32), Error> {
        let min = self.min_radius;
        if !(min.is_finite() && min > 0.0) {
            return Err(Error::invalid(
                "min_radius",
                format!("must be a positive number of pixels, got {min}"),
            ));
        }
        // A circle whose centre lies within `center_margin` of the image and whose rim crosses
        // it is no larger than this; an infinite `max_radius` means "unbounded" and is clamped
        // here, a `min_radius` beyond it could never find anything.
        let m = self.center_margin.max(0.0);
        let largest = (width as f32 + m).hypot(height as f32 + m);
        if min > largest {
            return Err(Error::invalid(
                "min_radius",
                format!(
                    "must be in (0, {largest:.0}] px for a {width}x{height} image (no larger \
                     circle centred in it crosses it), got {min}"
                ),
            ));
        }
        let max = match self.max_radius {
            Some(max) if max.is_nan() => max,
            Some(max) => max.min(largest),
            None if min <= 0.5 * width.min(height) as f32 => 0.5 * width.min(height) as f32,
            None => largest,
        };
        if max.is_nan() || min > max {
            return Err(Error::invalid(
                "max_radius",
                format!("must be >= min_radius ({min}), got {max}"),
            ));
        }
        Ok((min, max))
    }

    fn validate(&self) -> Result<(), Error> {
        let check = |name: &'static str, ok: bool, what: String| {
            if ok {
                Ok(())
            } else {
                Err(Error::invalid(name, what))
            }
        };
        check(
            "max_circles",
            self.max_circles >= 1,
            format!("must be >= 1, got {}", self.max_circles),
        )?;
        if let Some(t) = self.edge_threshold {
            check(
                "edge_threshold",
                t.is_finite() && (0.0..=1443.0).contains(&t),
                format!("must be a Sobel magnitude in [0, 1443], got {t}"),
            )?;
        }
        check(
            "min_score",
            (0.0..=1.0).contains(&self.min_score),
            format!("must be in [0, 1], got {}", self.min_score),
        )?;
        if let Some(d) = self.min_distance {
            check(
                "min_distance",
                d.is_finite() && d >= 0.0,
                format!("must be >= 0 px, got {d}"),
            )?;
        }
        check(
            "center_margin",
            self.center_margin.is_finite() && self.center_margin >= 0.0,
            format!("must be >= 0 px, got {}", self.center_margin),
        )?;
        check(
            "completeness_weight",
            (0.0..=1.0).contains(&self.completeness_weight),
            format!("must be in [0, 1], got {}", self.completeness_weight),
        )?;
        check(
            "size_weight",
            self.size_weight.is_finite() && self.size_weight >= 0.0,
            format!("must be >= 0, got {}", self.size_weight),
        )?;
        if let Some(p) = self.preferred_radius {
            check(
                "preferred_radius",
                p.is_finite() && p > 0.0,
                format!("must be a positive radius, got {p}"),
            )?;
        }
        check(
            "population_size",
            (2..=1 << 20).contains(&self.population_size),
            format!("must be in [2, 2^20], got {}", self.population_size),
        )?;
        check(
            "max_generations",
            self.max_generations >= 1,
            format!("must be >= 1, got {}", self.max_generations),
        )?;
        check(
            "target_fitness",
            !self.target_fitness.is_nan(),
            "must not be NaN".into(),
        )?;
        check(
            "confirm_fitness",
            (0.0..=1.0).contains(&self.confirm_fitness),
            format!("must be in [0, 1], got {}", self.confirm_fitness),
        )?;
        check(
            "confirm_generations",
            self.confirm_generations >= 1,
            format!("must be >= 1, got {}", self.confirm_generations),
        )?;
        Ok(())
    }
}

/// How [`detect`] made its edge map: the smoothing and the threshold, chosen from the image
/// (the default) or given in [`CircleOptions`].
///
/// The automatic choice:
/// 1. **Noise.** σ̂ = [`estimate_noise`]: the median absolute response of Immerkær's 3 × 3
///    second-difference operator, scaled to a Gaussian σ (edges are a minority of pixels, so they
///    barely move the median; fine texture counts as noise).
/// 2. **Smoothing.** The 5-tap binomial blur (σ ≈ 1 px) is applied when σ̂ ≥
///    [`SMOOTHING_NOISE`] grey levels. It cuts the Sobel response to noise by 3.2× and to a
///    step by only 1.6×.
/// 3. **Threshold.** The larger of a noise floor and a contrast floor capped at 64 (the
///    magnitude of a 16-level step):
///    * noise floor: the Sobel magnitude of pure Gaussian noise is Rayleigh-distributed with
///      scale σ̂ · g (g = √12 ≈ 3.46 raw, ≈ 1.09 after the blur: the ℓ² norm of the combined
///      kernel), so 3.5 scales leave ~0.2 % of flat pixels above it;
///    * contrast floor: 35 % of the 99.9th percentile of the magnitude (the strongest edges
///      present), so a faint disc is not thresholded away by a floor meant for strong ones.
///
///    The cap does not bind the noise floor: in heavy noise the threshold rises above 64.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EdgeChoice {
    /// Whether the detector chose at least one of the two itself.
    pub automatic: bool,
    /// The noise σ estimate, grey levels, when it was needed (an automatic choice).
    pub noise_sigma: Option<f32>,
    /// Whether the image was blurred before Sobel.
    pub presmooth: bool,
    /// The Sobel-magnitude threshold used.
    pub edge_threshold: f32,
}

/// Noise σ (grey levels) from which the automatic mode blurs before Sobel.
pub const SMOOTHING_NOISE: f32 = 1.0;

/// The contrast floor's cap (see [`EdgeChoice`]).
const CONTRAST_CAP: f32 = 64.0;

/// The circles [`detect`] found and how it made its edge map.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// The circles, best score first.
    pub circles: Vec<Circle>,
    /// The smoothing and threshold used.
    pub edges: EdgeChoice,
}

/// Detect up to `options.max_circles` circles in a grey image, best score first.
///
/// Fewer than three edge points is not an error: the result is empty. [`detect`] also says
/// which smoothing and threshold were used.
///
/// # Errors
/// [`Error::EmptyImage`] for a zero-sized image; [`Error::InvalidParameter`] for options out of
/// range (e.g. `min_radius > max_radius`).
///
/// ```
/// use ga_circle::{detect_circles, synthetic, CircleOptions};
/// let image = synthetic::Scene::new(128, 128).disk(60.3, 70.8, 21.4).render();
/// let found = detect_circles(&image, &CircleOptions::default().max_radius(40.0))?;
/// let c = found[0];
/// assert!((c.center_x - 60.3).abs() < 0.2 && (c.center_y - 70.8).abs() < 0.2);
/// assert!((c.radius - 21.4).abs() < 0.2 && c.score > 0.9);
/// # Ok::<(), ga_circle::Error>(())
/// ```
pub fn detect_circles(image: &GrayImage, options: &CircleOptions) -> Result<Vec<Circle>, Error> {
    detect(image, options).map(|d| d.circles)
}

/// [`detect_circles`], with the edge map's [`EdgeChoice`].
///
/// # Errors
/// As [`detect_circles`].
///
/// ```
/// use ga_circle::{detect, synthetic, CircleOptions};
/// let noisy = synthetic::Scene::new(128, 128).disk(60.3, 70.8, 21.4).noise(30.0).render();
/// let d = detect(&noisy, &CircleOptions::default().max_radius(40.0))?;
/// assert!(d.edges.automatic && d.edges.presmooth);
/// assert!((d.edges.noise_sigma.unwrap() - 30.0).abs() < 5.0);
/// assert!((d.circles[0].center_x - 60.3).abs() < 0.5);
/// # Ok::<(), ga_circle::Error>(())
/// ```
pub fn detect(image: &GrayImage, options: &CircleOptions) -> Result<Detection, Error> {
    options.validate()?;
    let (w, h) = image.dimensions();
    if w == 0 || h == 0 {
        return Err(Error::EmptyImage {
            width: w,
            height: h,
        });
    }
    let radii = options.radius_range(w, h)?;
    let (gradients, choice) = edge_gradients(image, options)?;
    // The ridge is made in the threshold's pass, and the edge map is dropped after the search,
    // so the last round's circle need not be removed from it.
    let circles = if options.thin_edges {
        let (mut edges, ridge) = gradients.threshold_and_ridge(choice.edge_threshold);
        search(&mut edges, Some(ridge), &gradients, radii, options, false)?
    } else {
        let mut edges = gradients.threshold(choice.edge_threshold);
        search(&mut edges, None, &gradients, radii, options, false)?
    };
    Ok(Detection {
        circles,
        edges: choice,
    })
}

/// The gradients the detector thresholds and the [`EdgeChoice`] that made them.
///
/// # Errors
/// [`Error::EmptyImage`] for a zero-sized image.
pub fn edge_gradients(
    image: &GrayImage,
    options: &CircleOptions,
) -> Result<(Gradients, EdgeChoice), Error> {
    let automatic = options.presmooth.is_none() || options.edge_threshold.is_none();
    let noise = automatic.then(|| estimate_noise(image));
    let presmooth = options
        .presmooth
        .unwrap_or_else(|| noise.is_some_and(|n| n >= SMOOTHING_NOISE));
    let gradients = if presmooth {
        sobel_edges(&binomial_blur(image))?
    } else {
        sobel_edges(image)?
    };
    let edge_threshold = match options.edge_threshold {
        Some(t) => t,
        None => {
            // The ℓ² norm of the Sobel kernel, alone or convolved with the binomial blur.
            let gain = if presmooth { 1.088 } else { 12f32.sqrt() };
            let noise_floor = 3.5 * gain * noise.unwrap_or(0.0);
            let contrast_floor = 0.35 * gradients.magnitude_quantile(0.999);
            noise_floor.max(contrast_floor.min(CONTRAST_CAP)).max(1.0)
        }
    };
    Ok((
        gradients,
        EdgeChoice {
            automatic,
            noise_sigma: noise,
            presmooth,
            edge_threshold,
        },
    ))
}

/// [`detect_circles`] for any image: colour is converted to luma (Rec. 709 weights, as
/// `image::DynamicImage::to_luma8`).
///
/// # Errors
/// As [`detect_circles`].
pub fn detect_circles_dynamic(
    image: &DynamicImage,
    options: &CircleOptions,
) -> Result<Vec<Circle>, Error> {
    detect_circles(&image.to_luma8(), options)
}

/// The GA search on a prepared edge map, removing each found circle's edge points from `edges`.
///
/// # Errors
/// [`Error::InvalidParameter`] for options out of range.
pub fn detect_in_edges(
    edges: &mut EdgeMap,
    gradients: &Gradients,
    (r_min, r_max): (f32, f32),
    options: &CircleOptions,
) -> Result<Vec<Circle>, Error> {
    let ridge = options.thin_edges.then(|| edges.ridge(gradients));
    search(edges, ridge, gradients, (r_min, r_max), options, true)
}

/// [`detect_in_edges`] with the ridge of `edges` given (`Some` exactly when
/// `options.thin_edges`). With `remove_last`, the last round's circle is removed from `edges`
/// too (the contract of [`detect_in_edges`]); without it, `edges` is left as the last round
/// found it (the circles are the same either way: no round follows).
fn search(
    edges: &mut EdgeMap,
    mut ridge: Option<EdgeMap>,
    gradients: &Gradients,
    (r_min, r_max): (f32, f32),
    options: &CircleOptions,
    remove_last: bool,
) -> Result<Vec<Circle>, Error> {
    options.validate()?;
    if !(r_min.is_finite() && r_max.is_finite() && r_min > 0.0 && r_min <= r_max) {
        return Err(Error::invalid(
            "radius range",
            format!("needs finite 0 < r_min <= r_max, got [{r_min}, {r_max}]"),
        ));
    }
    // Refined circles may grow by up to REFINE_MOVE beyond the GA's range.
    prepare_tables(r_max + REFINE_MOVE);
    let mut found = Vec::new();
    let min_distance = options.min_distance.unwrap_or(r_min);
    // Dropped duplicates use up rounds too, but at most as many again as `max_circles`. A
    // round's retries (see `RESTARTS`) do not.
    let (mut round, mut restarts) = (0, 0);
    while round < 2 * options.max_circles {
        if edges.len() < 3 || found.len() == options.max_circles {
            break;
        }
        // A retry draws its triples from the strongest edges only, and still scores on all.
        let strong = (restarts > 0).then(|| strongest(edges, gradients));
        if strong.as_ref().is_some_and(|s| s.len() < 3) {
            break;
        }
        let problem = CircleProblem::new(
            strong.as_ref().unwrap_or(edges),
            r_min,
            r_max,
            options,
            ORIENTATION_TOLERANCE,
        )?
        .scoring(edges);
        let judge = CircleProblem::new(
            ridge.as_ref().unwrap_or(edges),
            r_min,
            r_max,
            options,
            RESCORE_TOLERANCE,
        )?;
        let config = GaConfig::default()
            .population_size(options.population_size)
            .max_generations(options.max_generations)
            .stall_generations(options.stall_generations)
            .stall_tolerance(f64::from(options.stall_tolerance))
            .target_fitness(f64::from(options.target_fitness))
            .selection(Selection::Tournament { size: 2 })
            .crossover(Crossover::Uniform)
            .crossover_rate(0.8)
            .mutation(Mutation::RandomReset)
            .mutation_rate(0.1)
            .elitism(2)
            .parallel(options.parallel)
            // Each circle of the image gets its own stream of the seed.
            .seed(
                options
                    .seed
                    .wrapping_add((round as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
                    .wrapping_add((restarts as u64).wrapping_mul(0xD1B5_4A32_D192_ED03)),
            );
        // The confirmation rule, beside the engine's stall rule: the run's best fitness and the
        // generations since it last rose by more than the stall tolerance (as the engine counts).
        let (mut reference, mut unimproved) = (f64::NEG_INFINITY, 0usize);
        let confirm = f64::from(options.confirm_fitness);
        let tolerance = f64::from(options.stall_tolerance);
        genetic::evolve_observed(&problem, &config, |g| {
            if g.run_best_fitness > reference + tolerance {
                (reference, unimproved) = (g.run_best_fitness, 0);
            } else {
                unimproved += 1;
            }
            if g.run_best_fitness >= confirm && unimproved >= options.confirm_generations {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })?;
        // The GA's three-point circles are a pixel or so off, which on a thin edge map costs
        // them much of their score; so the best few distinct circles it saw are refined and
        // rescored, and the best refined one wins (a partly hidden circle's three-point fit can
        // rank below a tangent-to-straight-edges impostor and still win here).
        let mut best: Option<((f32, f32, f32), f32)> = None;
        let mut subpixel = SubpixelCache::default();
        let mut scored: Vec<(f32, f32, f32)> = Vec::with_capacity(CANDIDATES);
        for ga_circle in problem.candidates() {
            // A refined circle on the ridge over `SURE_SCORE` of its circumference is a rim of
            // the image, and a later candidate could at best be the same rim refined from
            // another start: the remaining candidates are neither refined nor rescored.
            if best.is_some_and(|(_, s)| s >= SURE_SCORE) {
                break;
            }
            let mut circle = ga_circle;
            if options.refine {
                if let Some(refined) =
                    refine_with(edges, gradients, circle, REFINE_BAND, &mut subpixel)
                {
                    // Keep the refinement only if it stays a feasible circle near the GA's.
                    let moved = (refined.0 - circle.0).hypot(refined.1 - circle.1)
                        + (refined.2 - circle.2).abs();
                    if problem.feasible(refined) && moved <= REFINE_MOVE {
                        circle = refined;
                    }
                }
            }
            // Candidates often refine to the very same circle; its score is the same and, not
            // being higher, would not replace the earlier one, so it is scored once.
            if scored.contains(&circle) {
                continue;
            }
            scored.push(circle);
            let score = judge.curved_score(circle, gradients);
            if best.is_none_or(|(_, s)| score > s) {
                best = Some((circle, score));
            }
        }
        // A run that found nothing scoring `min_score` ends the search (when every genome was
        // infeasible, no candidate was recorded and `best` is `None`), unless the edge map is
        // dense: then the round is retried, and a retry's circle must also score
        // `RETRY_MIN_SCORE`.
        let bar = if restarts > 0 {
            options.min_score.max(RETRY_MIN_SCORE)
        } else {
            options.min_score
        };
        let Some((circle, score)) = best.filter(|&(_, s)| s >= bar) else {
            let dense = edges.len() as f64
                >= DENSE_EDGES * f64::from(edges.width()) * f64::from(edges.height());
            if dense && restarts < RESTARTS {
                restarts += 1;
                continue;
            }
            break;
        };
        let duplicate = found
            .iter()
            .any(|c: &Circle| (c.center_x - circle.0).hypot(c.center_y - circle.1) < min_distance);
        if !duplicate {
            found.push(Circle {
                center_x: circle.0,
                center_y: circle.1,
                radius: circle.2,
                score,
            });
        }
        // Remove the edge points this circle explains (the thresholded Sobel band is ~3 px wide).
        // After the last round the maps are not searched again.
        let last = found.len() == options.max_circles || round + 1 >= 2 * options.max_circles;
        if remove_last || !last {
            edges.remove(explained_by(circle));
        }
        if !last {
            if let Some(ridge) = &mut ridge {
                ridge.remove(explained_by(circle));
            }
        }
        (round, restarts) = (round + 1, 0);
    }
    found.sort_by(|a, b| b.score.total_cmp(&a.score));
    Ok(found)
}

/// Whether an edge point at (x, y) lies within 3 px of circle `(cx, cy, cr)`: the band of the
/// thresholded Sobel edge it explains. Points whose squared distance is clearly outside
/// [(cr − 3)², (cr + 3)²] are decided without `hypot` (the margin covers f32 rounding of
/// both), so the answer is that of the exact test.
fn explained_by((cx, cy, cr): (f32, f32, f32)) -> impl Fn(f32, f32) -> bool {
    let outer = (cr + 3.0) * (1.0 + 1e-4);
    let inner = (cr - 3.0) * (1.0 - 1e-4);
    let (outer2, inner2) = (
        outer * outer,
        if inner > 0.0 { inner * inner } else { -1.0 },
    );
    move |x, y| {
        let d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
        if d2 > outer2 || d2 < inner2 {
            return false;
        }
        ((x - cx).hypot(y - cy) - cr).abs() <= 3.0
    }
}

/// An edge map with at least this fraction of the image's pixels on edges is *dense* — a
/// textured background (brick, gravel, grass, print) thresholded at the contrast cap, where the
/// edges of the circles are a few percent of V, three random points rarely lie on one circle, and
/// a run of `population_size` can settle on texture below `min_score` while circles remain. The
/// benchmark subsets' edge maps (clutter included) stay below it.
const DENSE_EDGES: f64 = 0.1;

/// Times a round whose run found no circle scoring `min_score` is retried on a dense edge map,
/// each with its own stream of the seed; only a failing round is retried, so an image whose
/// circles are found pays nothing.
const RESTARTS: usize = 2;

/// Least score of a circle found by a retry (or `min_score`, if higher). A retry searches a
/// texture where the first run found nothing; the texture's own roundish blobs (a head, a stone,
/// a letter's bowl) score 0.3–0.45 on the thinned edges, a disc that stands out from it mostly
/// 0.5 or more.
const RETRY_MIN_SCORE: f32 = 0.4;

/// A retry draws its three points from the edge points whose Sobel magnitude is in this top
/// fraction of the image's pixels (as a hysteresis' high threshold): a circle that stands out
/// from the texture keeps much of its rim there while most of the texture's edges drop out, and
/// its fitness still counts every edge point of V.
const STRONG_FRACTION: f64 = 0.05;

/// The points of `edges` whose magnitude is in the top [`STRONG_FRACTION`] of `gradients`.
fn strongest(edges: &EdgeMap, gradients: &Gradients) -> EdgeMap {
    let t = gradients.magnitude_quantile(1.0 - STRONG_FRACTION);
    let mut strong = edges.clone();
    strong.remove(|x, y| gradients.magnitude(x as i32, y as i32) < t);
    strong
}

/// Largest angle, rad, between an edge point's gradient and the radius of the circle through it
/// and two other points for the triple to be feasible (when `oriented_edges` is on).
const TRIPLE_TOLERANCE: f32 = 0.35;

/// Orientation tolerance, bins of 360° / [`ORIENTATION_BINS`](crate::ORIENTATION_BINS), of a hit
/// when the refined candidates are rescored (12 bins, about 34°): looser than the GA's
/// [`ORIENTATION_TOLERANCE`] (3 bins, about 8°), so that the reported score of a real rim, whose
/// gradient wanders more than a synthetic one's, stays the fraction of its circumference on
/// edges; the straight-edge support the looser tolerance lets in is removed by
/// [`curved_fitness`] instead.
const RESCORE_TOLERANCE: u8 = 12;

/// A refined candidate scoring at least this on the ridge ends the refinement of the round's
/// candidates (see [`detect_in_edges`]): 95 % of its circumference lies on one-pixel edges
/// whose gradients run along its radii and turn with it, which only a rim of the image does; a
/// partly hidden rim scores below it, so every candidate is refined there.
const SURE_SCORE: f32 = 0.95;

/// The least-squares refinement looks at edge points within this many px of the GA's circle.
const REFINE_BAND: f32 = 3.0;

/// A refined circle is kept only if its centre and radius moved by at most this much in all
/// (|Δcentre| + |Δr|, px): its first pass admits points within `REFINE_BAND` + 1 px of the
/// GA's circle, so a fit that moved further was pulled by something else.
const REFINE_MOVE: f32 = REFINE_BAND + 1.0;

/// Individuals are three indices into V (eq. 16).
struct CircleProblem<'a> {
    /// The edge points the triples are drawn from.
    edges: &'a EdgeMap,
    /// The edge map circles are scored on: `edges`, or a superset of it of the same size
    /// ([`CircleProblem::scoring`]).
    scoring: &'a EdgeMap,
    layout: GenomeLayout,
    r_min: f32,
    r_max: f32,
    x_range: (f32, f32),
    y_range: (f32, f32),
    completeness_weight: f32,
    preferred: Option<(f32, f32)>,
    oriented: bool,
    /// Orientation tolerance of a circumference hit, bins.
    tolerance: u8,
    /// The best [`KEPT`] circles evaluated so far, best first (see [`CircleProblem::record`]).
    candidates: Mutex<Vec<Candidate>>,
}

/// A circle the GA evaluated: fitness, genome, circle.
type Candidate = (f32, [u32; 3], (f32, f32, f32));

/// Distinct circles refined after each GA run.
const CANDIDATES: usize = 6;

/// Evaluated circles kept to pick the [`CANDIDATES`] from.
const KEPT: usize = 128;

impl<'a> CircleProblem<'a> {
    fn new(
        edges: &'a EdgeMap,
        r_min: f32,
        r_max: f32,
        o: &CircleOptions,
        tolerance: u8,
    ) -> Result<Self, Error> {
        let n = u32::try_from(edges.len())
            .map_err(|_| Error::invalid("image", "more than 2^32 edge points"))?;
        let m = o.center_margin;
        Ok(Self {
            edges,
            scoring: edges,
            layout: GenomeLayout::bounded_integers(3, n)?,
            r_min,
            r_max,
            x_range: (-m, edges.width() as f32 - 1.0 + m),
            y_range: (-m, edges.height() as f32 - 1.0 + m),
            completeness_weight: o.completeness_weight,
            preferred: o.preferred_radius.map(|p| (p, o.size_weight)),
            oriented: o.oriented_edges,
            tolerance,
            candidates: Mutex::new(Vec::with_capacity(KEPT + 1)),
        })
    }

    /// Score circles on `scoring` instead of the map the triples are drawn from.
    fn scoring(mut self, scoring: &'a EdgeMap) -> Self {
        self.scoring = scoring;
        self
    }

    /// T(i, j, k) of eq. 16, or `None` for an infeasible triple.
    #[inline]
    fn circle(&self, g: &[u32]) -> Option<(f32, f32, f32)> {
        let p = |i: u32| self.edges.point(i as usize);
        let c = circle_through(p(g[0]), p(g[1]), p(g[2]))?;
        if !self.feasible(c) {
            return None;
        }
        if self.oriented {
            // All three radial, with one polarity.
            let d = [
                self.radial(g[0], c)?,
                self.radial(g[1], c)?,
                self.radial(g[2], c)?,
            ];
            if !(d[0] == d[1] && d[1] == d[2]) {
                return None;
            }
        }
        Some(c)
    }

    /// Whether edge point `i`'s gradient runs along the radius of circle `c` (within
    /// [`TRIPLE_TOLERANCE`]), and if so whether it points outward: a triple whose points are not
    /// on edges crossing the circle squarely — a chord of an occluder, a corner, a straight edge
    /// tangent to it — or that mixes polarities is no circle of the image.
    #[inline]
    fn radial(&self, i: u32, (cx, cy, r): (f32, f32, f32)) -> Option<bool> {
        let (x, y) = self.edges.point(i as usize);
        let (nx, ny) = self.edges.normal(i as usize);
        let cross = (x - cx) * ny - (y - cy) * nx;
        (cross.abs() <= TRIPLE_TOLERANCE.sin() * r).then_some((x - cx) * nx + (y - cy) * ny > 0.0)
    }

    /// Offer an evaluated circle to the candidate list: the best [`KEPT`] by (fitness, then
    /// genome) — a top-k by a total order, so the list is the same whatever the order (or the
    /// threads) the genomes were evaluated in.
    fn record(&self, score: f32, c: (f32, f32, f32), g: &[u32]) {
        let entry = (score, [g[0], g[1], g[2]], c);
        let better =
            |a: &Candidate, b: &Candidate| a.0.total_cmp(&b.0).then_with(|| b.1.cmp(&a.1)).is_gt();
        let Ok(mut list) = self.candidates.lock() else {
            return;
        };
        if list.len() == KEPT && !better(&entry, &list[KEPT - 1]) {
            return;
        }
        // The list is sorted best first by a total order: the entries `entry` beats are a
        // suffix, and it goes before the first of them.
        let at = list.partition_point(|e| !better(&entry, e));
        list.insert(at, entry);
        list.truncate(KEPT);
    }

    /// Up to [`CANDIDATES`] distinct circles of the list, best first: a circle within 2 px
    /// (centre and radius) of a better one is the same circle.
    fn candidates(&self) -> Vec<(f32, f32, f32)> {
        let list = self
            .candidates
            .lock()
            .map(|l| l.clone())
            .unwrap_or_default();
        let mut out: Vec<(f32, f32, f32)> = Vec::with_capacity(CANDIDATES);
        for (_, _, c) in list {
            let same = |d: &(f32, f32, f32)| {
                (d.0 - c.0).hypot(d.1 - c.1) <= 2.0 && (d.2 - c.2).abs() <= 2.0
            };
            if !out.iter().any(same) {
                out.push(c);
                if out.len() == CANDIDATES {
                    break;
                }
            }
        }
        out
    }

    #[inline]
    fn feasible(&self, (x, y, r): (f32, f32, f32)) -> bool {
        r >= self.r_min
            && r <= self.r_max
            && x >= self.x_range.0
            && x <= self.x_range.1
            && y >= self.y_range.0
            && y <= self.y_range.1
    }

    /// [`CircleProblem::score`] without the support of straight edges ([`curved_fitness`]).
    fn curved_score(&self, (x, y, r): (f32, f32, f32), gradients: &Gradients) -> f32 {
        let sectors = if self.completeness_weight > 0.0 {
            16
        } else {
            0
        };
        let (f, completeness) = curved_fitness(
            self.edges,
            gradients,
            (x, y, r),
            sectors,
            self.oriented.then_some(self.tolerance),
        );
        self.weigh(f, completeness, r)
    }

    fn weigh(&self, f: f32, completeness: f32, r: f32) -> f32 {
        let mut score =
            f * (1.0 - self.completeness_weight + self.completeness_weight * completeness);
        if let Some((p, weight)) = self.preferred {
            score *= (-weight * ((r - p) / p).powi(2)).exp();
        }
        score
    }

    fn score(&self, (x, y, r): (f32, f32, f32)) -> f32 {
        let sectors = if self.completeness_weight > 0.0 {
            16
        } else {
            0
        };
        let (f, completeness) = circumference_fitness_within(
            self.scoring,
            x,
            y,
            r,
            sectors,
            self.oriented.then_some(self.tolerance),
        );
        self.weigh(f, completeness, r)
    }
}

impl Problem for CircleProblem<'_> {
    fn layout(&self) -> &GenomeLayout {
        &self.layout
    }

    fn fitness(&self, g: &[u32]) -> f64 {
        // Infeasible triples are rejected before any sampling.
        match self.circle(g) {
            Some(c) => {
                let score = self.score(c);
                self.record(score, c, g);
                f64::from(score)
            }
            None => f64::NEG_INFINITY,
        }
    }

    /// Three edge points within one diameter of each other for a random radius ρ in
    /// [r_min, r_max] (so each scale gets its share of local triples), redrawn up to 16 times
    /// until feasible: a random triple from the whole of V rarely lies on one circle when the
    /// image holds several circles or clutter, and infeasible ones are wasted individuals.
    fn initialize(&self, rng: &mut ChaCha8Rng, genome: &mut [u32]) {
        let n = self.edges.len() as u32;
        for attempt in 0..32 {
            let rho = if self.r_max > self.r_min {
                rng.random_range(self.r_min..=self.r_max)
            } else {
                self.r_min
            };
            let i = rng.random_range(0..n);
            let (xi, yi) = self.edges.point(i as usize);
            // With oriented edges, half the attempts aim: the centre a distance ρ along point
            // i's gradient (either way), and j, k drawn among points about ρ from it whose own
            // gradients agree (a randomised Hough vote); the other half draw j, k anywhere within
            // one diameter of i.
            let aim = self.oriented && attempt % 2 == 0;
            let (nx, ny) = self.edges.normal(i as usize);
            let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
            let (cx, cy) = (xi + sign * rho * nx, yi + sign * rho * ny);
            let band = (0.25 * rho).max(2.0);
            let reach2 = (2.0 * rho).powi(2);
            // Squared distances clearly outside [(ρ − band)², (ρ + band)²] fail the exact test
            // below (the margin covers f32 rounding), so they skip its `hypot`.
            let (outer, inner) = ((rho + band) * (1.0 + 1e-4), (rho - band) * (1.0 - 1e-4));
            let (outer2, inner2) = (
                outer * outer,
                if inner > 0.0 { inner * inner } else { -1.0 },
            );
            let mut near = || {
                let mut j = rng.random_range(0..n);
                for _ in 0..48 {
                    let (x, y) = self.edges.point(j as usize);
                    let ok = if aim {
                        let (dx, dy) = (x - cx, y - cy);
                        let d2 = dx * dx + dy * dy;
                        if d2 > outer2 || d2 < inner2 {
                            false
                        } else {
                            // √ in f64 of an exact f64 sum of squares, rounded once to f32.
                            let d = (f64::from(dx).powi(2) + f64::from(dy).powi(2)).sqrt() as f32;
                            let (mx, my) = self.edges.normal(j as usize);
                            // Same polarity as i: i's gradient points along −sign · (i − c).
                            (d - rho).abs() <= band
                                && -sign * (dx * mx + dy * my) >= TRIPLE_TOLERANCE.cos() * d
                        }
                    } else {
                        (x - xi).powi(2) + (y - yi).powi(2) <= reach2
                    };
                    if ok && j != i {
                        break;
                    }
                    j = rng.random_range(0..n);
                }
                j
            };
            genome[0] = i;
            genome[1] = near();
            genome[2] = near();
            if self.circle(genome).is_some() {
                return;
            }
        }
    }
}
