//! `detect_circles`: edges, then one GA run per circle, then refinement.

use crate::edges::{binomial_blur, sobel_edges, EdgeMap, Gradients};
use crate::geometry::{circle_through, circumference_fitness, refine};
use crate::Error;
use genetic::rand::Rng;
use genetic::{ChaCha8Rng, Crossover, GaConfig, GenomeLayout, Mutation, Problem, Selection};
use image::{DynamicImage, GrayImage};

/// A detected circle. Coordinates: `center_x` is the column, `center_y` the row, pixel centres at
/// integer coordinates (the OpenCV and scikit-image convention); `radius` in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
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
#[derive(Debug, Clone, PartialEq)]
pub struct CircleOptions {
    /// Smallest radius searched, px, > 0. The default is 5.
    pub min_radius: f32,
    /// Largest radius searched, px, ≥ `min_radius`; `None` means half the image's smaller side
    /// (at least `min_radius`); values beyond the image diagonal (∞ included) are clamped to it.
    /// The default is `None`.
    pub max_radius: Option<f32>,
    /// Most circles returned, ≥ 1. The default is 1.
    pub max_circles: usize,
    /// Sobel-magnitude threshold of an edge pixel, in [0, 1443]; a step of `h` grey levels has
    /// magnitude `4h`. Sensible: 60–300. The default is 128 (a 32-level step).
    pub edge_threshold: f32,
    /// Blur with a 5-tap binomial (σ ≈ 1 px) before Sobel: recommended for noisy images (it
    /// costs ~0.1 ms on 256 × 256). The default is `false`.
    pub presmooth: bool,
    /// Stop looking for more circles when the best fitness falls below this, in [0, 1]. The
    /// default is 0.5.
    pub min_score: f32,
    /// How far outside the image a centre may lie, px (≥ 0; 0 keeps centres inside the image).
    /// The default is 0.
    pub center_margin: f32,
    /// Count a circumference sample as an edge hit only if the edge pixel's gradient points
    /// roughly along the radius (within ~40°) — beyond the paper's plain E(x, y), it keeps
    /// straight edges, corners and noise from scoring as arcs. The default is `true`.
    pub oriented_edges: bool,
    /// Refine each circle by least squares on the sub-pixel edge points near it — beyond the
    /// paper, which takes the three-point circle as is. The default is `true`.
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
    /// Stop a circle's GA as soon as a circle scores at least this (1 = every sample on an edge).
    /// The default is 1.0.
    pub target_fitness: f32,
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
            edge_threshold: 128.0,
            presmooth: false,
            min_score: 0.5,
            center_margin: 0.0,
            refine: true,
            oriented_edges: true,
            completeness_weight: 0.0,
            preferred_radius: None,
            size_weight: 1.0,
            population_size: 64,
            max_generations: 60,
            stall_generations: 8,
            stall_tolerance: 0.01,
            target_fitness: 1.0,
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
        /// Set [`CircleOptions::edge_threshold`].
        edge_threshold: f32,
        /// Set [`CircleOptions::presmooth`].
        presmooth: bool,
        /// Set [`CircleOptions::min_score`].
        min_score: f32,
        /// Set [`CircleOptions::center_margin`].
        center_margin: f32,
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
        /// Set [`CircleOptions::parallel`].
        parallel: bool,
        /// Set [`CircleOptions::seed`].
        seed: u64,
    }

    /// Set [`CircleOptions::max_radius`].
    #[must_use]
    pub fn max_radius(mut self, max_radius: f32) -> Self {
        self.max_radius = Some(max_radius);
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
    /// [`Error::InvalidParameter`] for a non-positive or non-finite `min_radius`, or
    /// `min_radius > max_radius`.
    pub fn radius_range(&self, width: u32, height: u32) -> Result<(f32, f32), Error> {
        let min = self.min_radius;
        if !(min.is_finite() && min > 0.0) {
            return Err(Error::invalid(
                "min_radius",
                format!("must be a positive number of pixels, got {min}"),
            ));
        }
        // No circle that touches the image is larger than its diagonal, so an infinite
        // `max_radius` means "unbounded" and is clamped there.
        let diagonal = (width as f32).hypot(height as f32).max(min);
        let max = match self.max_radius {
            Some(max) if max.is_nan() => max,
            Some(max) => max.min(diagonal),
            None => (0.5 * width.min(height) as f32).max(min),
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
        check(
            "edge_threshold",
            self.edge_threshold.is_finite() && self.edge_threshold >= 0.0,
            format!(
                "must be a Sobel magnitude in [0, 1443], got {}",
                self.edge_threshold
            ),
        )?;
        check(
            "min_score",
            (0.0..=1.0).contains(&self.min_score),
            format!("must be in [0, 1], got {}", self.min_score),
        )?;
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
        Ok(())
    }
}

/// Detect up to `options.max_circles` circles in a grey image, best score first.
///
/// Fewer than three edge points is not an error: the result is empty.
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
    options.validate()?;
    let (w, h) = image.dimensions();
    if w == 0 || h == 0 {
        return Err(Error::EmptyImage {
            width: w,
            height: h,
        });
    }
    let radii = options.radius_range(w, h)?;
    let gradients = if options.presmooth {
        sobel_edges(&binomial_blur(image))?
    } else {
        sobel_edges(image)?
    };
    let mut edges = gradients.threshold(options.edge_threshold);
    detect_in_edges(&mut edges, &gradients, radii, options)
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
    options.validate()?;
    if !(r_min.is_finite() && r_max.is_finite() && r_min > 0.0 && r_min <= r_max) {
        return Err(Error::invalid(
            "radius range",
            format!("needs finite 0 < r_min <= r_max, got [{r_min}, {r_max}]"),
        ));
    }
    let mut found = Vec::new();
    for round in 0..options.max_circles {
        if edges.len() < 3 {
            break;
        }
        let problem = CircleProblem::new(edges, r_min, r_max, options)?;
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
                    .wrapping_add((round as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)),
            );
        let outcome = genetic::evolve(&problem, &config)?;
        let Some(ga_circle) = problem.circle(&outcome.best_genome) else {
            break;
        };
        if outcome.best_fitness < f64::from(options.min_score) {
            break;
        }
        let mut circle = ga_circle;
        if options.refine {
            if let Some(refined) = refine(edges, gradients, circle, 3.0) {
                // Keep the refinement only if it stays a feasible circle near the GA's.
                let moved = (refined.0 - circle.0).hypot(refined.1 - circle.1)
                    + (refined.2 - circle.2).abs();
                if problem.feasible(refined) && moved <= 3.0 {
                    circle = refined;
                }
            }
        }
        let score = problem.score(circle);
        found.push(Circle {
            center_x: circle.0,
            center_y: circle.1,
            radius: circle.2,
            score,
        });
        // Remove the edge points this circle explains (the thresholded Sobel band is ~3 px wide).
        let (cx, cy, cr) = circle;
        edges.remove(|x, y| ((x - cx).hypot(y - cy) - cr).abs() <= 3.0);
    }
    found.sort_by(|a, b| b.score.total_cmp(&a.score));
    Ok(found)
}

/// Individuals are three indices into V (eq. 16).
struct CircleProblem<'a> {
    edges: &'a EdgeMap,
    layout: GenomeLayout,
    r_min: f32,
    r_max: f32,
    x_range: (f32, f32),
    y_range: (f32, f32),
    completeness_weight: f32,
    preferred: Option<(f32, f32)>,
    oriented: bool,
}

impl<'a> CircleProblem<'a> {
    fn new(edges: &'a EdgeMap, r_min: f32, r_max: f32, o: &CircleOptions) -> Result<Self, Error> {
        let n = u32::try_from(edges.len())
            .map_err(|_| Error::invalid("image", "more than 2^32 edge points"))?;
        let m = o.center_margin;
        Ok(Self {
            edges,
            layout: GenomeLayout::bounded_integers(3, n)?,
            r_min,
            r_max,
            x_range: (-m, edges.width() as f32 - 1.0 + m),
            y_range: (-m, edges.height() as f32 - 1.0 + m),
            completeness_weight: o.completeness_weight,
            preferred: o.preferred_radius.map(|p| (p, o.size_weight)),
            oriented: o.oriented_edges,
        })
    }

    /// T(i, j, k) of eq. 16, or `None` for an infeasible triple.
    #[inline]
    fn circle(&self, g: &[u32]) -> Option<(f32, f32, f32)> {
        let p = |i: u32| self.edges.point(i as usize);
        let c = circle_through(p(g[0]), p(g[1]), p(g[2]))?;
        self.feasible(c).then_some(c)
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

    fn score(&self, (x, y, r): (f32, f32, f32)) -> f32 {
        let sectors = if self.completeness_weight > 0.0 {
            16
        } else {
            0
        };
        let (f, completeness) = circumference_fitness(self.edges, x, y, r, sectors, self.oriented);
        let mut score =
            f * (1.0 - self.completeness_weight + self.completeness_weight * completeness);
        if let Some((p, weight)) = self.preferred {
            score *= (-weight * ((r - p) / p).powi(2)).exp();
        }
        score
    }
}

impl Problem for CircleProblem<'_> {
    fn layout(&self) -> &GenomeLayout {
        &self.layout
    }

    fn fitness(&self, g: &[u32]) -> f64 {
        // Infeasible triples are rejected before any sampling.
        match self.circle(g) {
            Some(c) => f64::from(self.score(c)),
            None => f64::NEG_INFINITY,
        }
    }

    /// Three edge points within one diameter of each other for a random radius ρ in
    /// [r_min, r_max] (so each scale gets its share of local triples), redrawn up to 16 times
    /// until feasible: a random triple from the whole of V rarely lies on one circle when the
    /// image holds several circles or clutter, and infeasible ones are wasted individuals.
    fn initialize(&self, rng: &mut ChaCha8Rng, genome: &mut [u32]) {
        let n = self.edges.len() as u32;
        for _ in 0..16 {
            let rho = if self.r_max > self.r_min {
                rng.random_range(self.r_min..=self.r_max)
            } else {
                self.r_min
            };
            let reach2 = (2.0 * rho).powi(2);
            let i = rng.random_range(0..n);
            let (xi, yi) = self.edges.point(i as usize);
            let mut near = || {
                let mut j = rng.random_range(0..n);
                for _ in 0..32 {
                    let (x, y) = self.edges.point(j as usize);
                    if (x - xi).powi(2) + (y - yi).powi(2) <= reach2 && j != i {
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
