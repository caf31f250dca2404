//! Deterministic synthetic scenes for the experiments: anti-aliased disks and rings at any real
//! centre and radius, occlusion, clutter and Gaussian noise (same seed, same pixels).
//!
//! Drawing: a pixel is the unit square around its integer centre; its coverage by a shape is
//! estimated with 8 × 8 sub-samples wherever the shape's boundary passes within one pixel, and is
//! exact (0 or 1) elsewhere. The pixel value is `background + coverage · (foreground −
//! background)`, plus `N(0, σ²)` noise, rounded and clamped to 0..=255.

use genetic::rand::{Rng, SeedableRng};
use genetic::ChaCha8Rng;
use image::GrayImage;

/// One circle of a [`Scene`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneCircle {
    /// Column of the centre, px.
    pub center_x: f32,
    /// Row of the centre, px.
    pub center_y: f32,
    /// Outer radius, px.
    pub radius: f32,
    /// `None` for a filled disk; `Some(w)` for a ring of width `w` px inside `radius`.
    pub ring_width: Option<f32>,
}

/// A synthetic image description; [`Scene::render`] draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Background grey level. The default is 64.
    pub background: u8,
    /// Circle grey level. The default is 192.
    pub foreground: u8,
    /// The circles, drawn in order over the clutter.
    pub circles: Vec<SceneCircle>,
    /// Standard deviation of additive Gaussian noise, grey levels (0–255 scale). The default is 0.
    pub noise_sigma: f32,
    /// Fraction in [0, 1) of each circle's circumference hidden: a wedge of that angle, at a
    /// seeded random orientation, is painted with the background (a "Pac-Man"). The default is 0.
    pub occlusion: f32,
    /// Number of clutter shapes (random rectangles and thick line segments of random grey levels)
    /// drawn under the circles. The default is 0.
    pub clutter: usize,
    /// Fraction in [0, 1) of each circle's circumference hidden behind a straight-edged
    /// occluder: a rectangle of grey level [`Scene::occluder_level`] in front of the circle,
    /// whose edge is a chord of the circle (at a seeded random angle) and runs a radius past the
    /// circle on both sides. The default is 0.
    pub cut: f32,
    /// Grey level of the [`Scene::cut`] occluder. The default is 128.
    pub occluder_level: u8,
    /// Seed of the noise, occlusion angles and clutter. The default is 0.
    pub seed: u64,
}

impl Scene {
    /// An empty `width × height` scene with the defaults above.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            background: 64,
            foreground: 192,
            circles: Vec::new(),
            noise_sigma: 0.0,
            occlusion: 0.0,
            clutter: 0,
            cut: 0.0,
            occluder_level: 128,
            seed: 0,
        }
    }

    /// Set the fraction of each circumference behind a straight-edged occluder.
    #[must_use]
    pub fn cut(mut self, fraction: f32) -> Self {
        self.cut = fraction;
        self
    }

    /// Add a filled disk.
    #[must_use]
    pub fn disk(mut self, center_x: f32, center_y: f32, radius: f32) -> Self {
        self.circles.push(SceneCircle {
            center_x,
            center_y,
            radius,
            ring_width: None,
        });
        self
    }

    /// Add a ring of width `ring_width` inside `radius`.
    #[must_use]
    pub fn ring(mut self, center_x: f32, center_y: f32, radius: f32, ring_width: f32) -> Self {
        self.circles.push(SceneCircle {
            center_x,
            center_y,
            radius,
            ring_width: Some(ring_width),
        });
        self
    }

    /// Set the noise σ.
    #[must_use]
    pub fn noise(mut self, sigma: f32) -> Self {
        self.noise_sigma = sigma;
        self
    }

    /// Set the occluded fraction.
    #[must_use]
    pub fn occlusion(mut self, fraction: f32) -> Self {
        self.occlusion = fraction;
        self
    }

    /// Set the number of clutter shapes.
    #[must_use]
    pub fn clutter(mut self, shapes: usize) -> Self {
        self.clutter = shapes;
        self
    }

    /// Set the seed.
    #[must_use]
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Set the grey levels.
    #[must_use]
    pub fn levels(mut self, background: u8, foreground: u8) -> Self {
        self.background = background;
        self.foreground = foreground;
        self
    }

    /// Draw the scene.
    pub fn render(&self) -> GrayImage {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut canvas = vec![f32::from(self.background); w * h];
        for _ in 0..self.clutter {
            draw_clutter(&mut canvas, w, h, &mut rng);
        }
        let fg = f32::from(self.foreground);
        let occlusion = self.occlusion.clamp(0.0, 0.999);
        let bg = f32::from(self.background);
        for c in &self.circles {
            let wedge_start = rng.random::<f32>() * std::f32::consts::TAU;
            let wedge = occlusion * std::f32::consts::TAU;
            let inside = |x: f32, y: f32| {
                let (dx, dy) = (x - c.center_x, y - c.center_y);
                let d2 = dx * dx + dy * dy;
                if d2 > c.radius * c.radius {
                    return false;
                }
                if let Some(rw) = c.ring_width {
                    let inner = (c.radius - rw).max(0.0);
                    if d2 < inner * inner {
                        return false;
                    }
                }
                if wedge > 0.0 {
                    let a = (dy.atan2(dx) - wedge_start).rem_euclid(std::f32::consts::TAU);
                    if a < wedge {
                        return false;
                    }
                }
                true
            };
            let r = c.radius + 1.5;
            let (x0, x1) = (
                (c.center_x - r).floor().max(0.0) as usize,
                ((c.center_x + r).ceil().max(0.0) as usize).min(w),
            );
            let (y0, y1) = (
                (c.center_y - r).floor().max(0.0) as usize,
                ((c.center_y + r).ceil().max(0.0) as usize).min(h),
            );
            for y in y0..y1 {
                for x in x0..x1 {
                    let (fx, fy) = (x as f32, y as f32);
                    let d = (fx - c.center_x).hypot(fy - c.center_y);
                    let near_outer = (d - c.radius).abs() < 1.0;
                    let near_inner = c
                        .ring_width
                        .is_some_and(|rw| (d - (c.radius - rw)).abs() < 1.0);
                    // Wedge sides are straight lines through the centre: sub-sample near them too.
                    let near_wedge = wedge > 0.0 && d <= c.radius + 1.0 && {
                        let a = |t: f32| (fy - c.center_y) * t.cos() - (fx - c.center_x) * t.sin();
                        a(wedge_start).abs() < 1.0 || a(wedge_start + wedge).abs() < 1.0
                    };
                    let coverage = if near_outer || near_inner || near_wedge {
                        let mut n = 0;
                        for sy in 0..8 {
                            for sx in 0..8 {
                                let px = fx - 0.5 + (sx as f32 + 0.5) / 8.0;
                                let py = fy - 0.5 + (sy as f32 + 0.5) / 8.0;
                                n += usize::from(inside(px, py));
                            }
                        }
                        n as f32 / 64.0
                    } else if inside(fx, fy) {
                        1.0
                    } else {
                        0.0
                    };
                    if coverage > 0.0 {
                        let p = &mut canvas[y * w + x];
                        *p += coverage * (fg - *p);
                    }
                }
            }
            let _ = bg;
            if self.cut > 0.0 {
                let angle = rng.random::<f32>() * std::f32::consts::TAU;
                draw_occluder(
                    &mut canvas,
                    w,
                    h,
                    c,
                    self.cut,
                    angle,
                    f32::from(self.occluder_level),
                );
            }
        }
        if self.noise_sigma > 0.0 {
            for p in canvas.iter_mut() {
                *p += self.noise_sigma * gaussian(&mut rng);
            }
        }
        let data = canvas
            .iter()
            .map(|&v| v.round().clamp(0.0, 255.0) as u8)
            .collect();
        GrayImage::from_raw(self.width, self.height, data).unwrap_or_default()
    }
}

/// The [`Scene::cut`] occluder of circle `c`: a rectangle whose near side is the chord at
/// distance `r cos(π · cut)` from the centre along direction `angle` (so the arc beyond it is
/// `cut` of the circumference), 3r long along the chord and reaching r past the circle.
fn draw_occluder(
    canvas: &mut [f32],
    w: usize,
    h: usize,
    c: &SceneCircle,
    cut: f32,
    angle: f32,
    level: f32,
) {
    let cut = cut.clamp(0.0, 0.999);
    let (u, v) = ((angle.cos(), angle.sin()), (-angle.sin(), angle.cos()));
    let r = c.radius;
    let near = r * (std::f32::consts::PI * cut).cos();
    let (far, half) = (2.0 * r, 1.5 * r);
    // Signed distances inside the rectangle are all positive.
    let sides = |x: f32, y: f32| {
        let (dx, dy) = (x - c.center_x, y - c.center_y);
        let (a, b) = (dx * u.0 + dy * u.1, dx * v.0 + dy * v.1);
        [a - near, far - a, half - b, half + b]
    };
    let reach = far.max(half) * std::f32::consts::SQRT_2 + 2.0;
    let (x0, x1) = (
        (c.center_x - reach).floor().max(0.0) as usize,
        ((c.center_x + reach).ceil().max(0.0) as usize).min(w),
    );
    let (y0, y1) = (
        (c.center_y - reach).floor().max(0.0) as usize,
        ((c.center_y + reach).ceil().max(0.0) as usize).min(h),
    );
    for y in y0..y1 {
        for x in x0..x1 {
            let (fx, fy) = (x as f32, y as f32);
            let d = sides(fx, fy).into_iter().fold(f32::INFINITY, f32::min);
            let coverage = if d.abs() < 1.0 {
                let mut n = 0;
                for sy in 0..8 {
                    for sx in 0..8 {
                        let px = fx - 0.5 + (sx as f32 + 0.5) / 8.0;
                        let py = fy - 0.5 + (sy as f32 + 0.5) / 8.0;
                        n += usize::from(sides(px, py).iter().all(|&s| s >= 0.0));
                    }
                }
                n as f32 / 64.0
            } else if d > 0.0 {
                1.0
            } else {
                0.0
            };
            if coverage > 0.0 {
                let p = &mut canvas[y * w + x];
                *p += coverage * (level - *p);
            }
        }
    }
}

/// A standard normal draw (Box–Muller; one of the pair is discarded for simplicity).
fn gaussian(rng: &mut ChaCha8Rng) -> f32 {
    let u1 = (f64::from(rng.random::<u32>()) + 1.0) / 4_294_967_296.0;
    let u2 = rng.random::<f64>();
    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
}

fn draw_clutter(canvas: &mut [f32], w: usize, h: usize, rng: &mut ChaCha8Rng) {
    let level = rng.random_range(0.0f32..255.0);
    let (fw, fh) = (w as f32, h as f32);
    if rng.random::<bool>() {
        // An axis-aligned rectangle, 4–30 px a side.
        let (rw, rh) = (
            rng.random_range(4.0f32..30.0),
            rng.random_range(4.0f32..30.0),
        );
        let (x0, y0) = (
            rng.random_range(0.0..fw.max(1.0)),
            rng.random_range(0.0..fh.max(1.0)),
        );
        for y in (y0 as usize)..((y0 + rh) as usize).min(h) {
            for x in (x0 as usize)..((x0 + rw) as usize).min(w) {
                canvas[y * w + x] = level;
            }
        }
    } else {
        // A line segment 20–80 px long, 2 px thick.
        let (x0, y0) = (
            rng.random_range(0.0..fw.max(1.0)),
            rng.random_range(0.0..fh.max(1.0)),
        );
        let len = rng.random_range(20.0f32..80.0);
        let t = rng.random_range(0.0..std::f32::consts::PI);
        let (dx, dy) = (t.cos(), t.sin());
        let steps = (len * 2.0) as usize;
        for s in 0..=steps {
            let (cx, cy) = (x0 + dx * s as f32 * 0.5, y0 + dy * s as f32 * 0.5);
            for oy in -1i32..=1 {
                for ox in -1i32..=1 {
                    let (x, y) = (
                        (cx + ox as f32 * 0.5).round() as i64,
                        (cy + oy as f32 * 0.5).round() as i64,
                    );
                    if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                        canvas[y as usize * w + x as usize] = level;
                    }
                }
            }
        }
    }
}

/// `n` non-overlapping circles with radii in `[r_min, r_max]` and real centres at least 2 px
/// inside a `width × height` image (seeded; fewer than `n` if they do not fit in 1000 tries each).
pub fn random_circles(
    width: u32,
    height: u32,
    n: usize,
    r_min: f32,
    r_max: f32,
    seed: u64,
) -> Vec<(f32, f32, f32)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out: Vec<(f32, f32, f32)> = Vec::new();
    let (fw, fh) = (width as f32, height as f32);
    for _ in 0..n {
        for _ in 0..1000 {
            let r = if r_max > r_min {
                rng.random_range(r_min..r_max)
            } else {
                r_min
            };
            let (lo_x, hi_x) = (r + 2.0, fw - 1.0 - r - 2.0);
            let (lo_y, hi_y) = (r + 2.0, fh - 1.0 - r - 2.0);
            if lo_x >= hi_x || lo_y >= hi_y {
                continue;
            }
            let (x, y) = (rng.random_range(lo_x..hi_x), rng.random_range(lo_y..hi_y));
            if out
                .iter()
                .all(|&(ox, oy, or)| (ox - x).hypot(oy - y) > or + r + 4.0)
            {
                out.push((x, y, r));
                break;
            }
        }
    }
    out
}

/// The ten circles (x, y, r) of the paper's Table 1.
pub const TABLE1: [(f32, f32, f32); 10] = [
    (90.0, 198.0, 10.0),
    (35.0, 28.0, 17.0),
    (167.0, 14.0, 10.0),
    (38.0, 221.0, 28.0),
    (76.0, 44.0, 28.0),
    (184.0, 82.0, 24.0),
    (133.0, 38.0, 10.0),
    (233.0, 108.0, 11.0),
    (120.0, 126.0, 69.0),
    (217.0, 82.0, 20.0),
];

/// Side of the experiments' square images, px (the paper does not say; 256 is the smallest size
/// that holds every Table 1 circle).
pub const EXPERIMENT_SIZE: u32 = 256;

/// One synthetic test image and its ground truth.
#[derive(Debug, Clone)]
pub struct Case {
    /// The image.
    pub image: GrayImage,
    /// The circles drawn, (x, y, r), outer radius.
    pub truth: Vec<(f32, f32, f32)>,
}

/// The experiment sets of BENCHMARKS.md, all 256 × 256, background 64, disks 192.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExperimentSet {
    /// The ten Table 1 disks (integer centres and radii), no noise.
    Table1,
    /// Single disks at uniformly random real centres, radii uniform in [10, 60].
    Subpixel,
    /// Table 1's disks with Gaussian noise of this σ.
    Noise(f32),
    /// Table 1's disks with this fraction of the circumference occluded.
    Occlusion(f32),
    /// This many non-overlapping disks, radii in [10, 40], real centres.
    Multi(usize),
    /// One random real-centred disk over this many clutter shapes, plus σ = 10 noise.
    Clutter(usize),
}

/// Case `index` of `set` (deterministic; Table 1-based sets cycle through the ten circles and use
/// `index` as the noise / occlusion seed).
pub fn experiment_case(set: ExperimentSet, index: usize) -> Case {
    let s = EXPERIMENT_SIZE;
    let seed = index as u64;
    let t1 = TABLE1[index % TABLE1.len()];
    let random_one = |seed: u64, lo: f32, hi: f32| random_circles(s, s, 1, lo, hi, seed)[0];
    let (scene, truth) = match set {
        ExperimentSet::Table1 => (Scene::new(s, s).disk(t1.0, t1.1, t1.2), vec![t1]),
        ExperimentSet::Noise(sigma) => (
            Scene::new(s, s)
                .disk(t1.0, t1.1, t1.2)
                .noise(sigma)
                .seed(seed),
            vec![t1],
        ),
        ExperimentSet::Occlusion(f) => (
            Scene::new(s, s)
                .disk(t1.0, t1.1, t1.2)
                .occlusion(f)
                .seed(seed),
            vec![t1],
        ),
        ExperimentSet::Subpixel => {
            let c = random_one(1000 + seed, 10.0, 60.0);
            (Scene::new(s, s).disk(c.0, c.1, c.2), vec![c])
        }
        ExperimentSet::Multi(n) => {
            let cs = random_circles(s, s, n, 10.0, 40.0, 2000 + seed);
            let mut scene = Scene::new(s, s);
            for c in &cs {
                scene = scene.disk(c.0, c.1, c.2);
            }
            (scene, cs)
        }
        ExperimentSet::Clutter(n) => {
            let c = random_one(3000 + seed, 10.0, 50.0);
            (
                Scene::new(s, s)
                    .disk(c.0, c.1, c.2)
                    .clutter(n)
                    .noise(10.0)
                    .seed(seed),
                vec![c],
            )
        }
    };
    Case {
        image: scene.render(),
        truth,
    }
}

/// The benchmark subsets of BENCHMARKS.md ("GA circle detection", defaults): 256 × 256 grey,
/// real-valued centres and radii, discs of level 208 on 48 (contrast 160) unless the subset says
/// otherwise. Single-disc subsets share their truth: case `i` of each is the same disc
/// (r ∈ [8, 60]), so the subsets differ only in what is done to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Benchmark {
    /// The disc alone.
    Clean,
    /// With Gaussian noise of this σ, grey levels.
    Noise(f32),
    /// This fraction of the circumference behind a straight-edged occluder ([`Scene::cut`]).
    Occlusion(f32),
    /// Over this many clutter shapes (rectangles and thick lines of random grey levels), plus
    /// σ = 10 noise.
    Clutter(usize),
    /// A disc of only this many grey levels of contrast (108 ± levels / 2), plus σ = 5 noise.
    Contrast(u8),
    /// This many non-overlapping discs of radii in [8, 40], plus σ = 10 noise.
    Multi(usize),
    /// Three non-overlapping discs of radii in [10, 45], each dark (30) or bright (225), on a
    /// seeded procedural [`Texture`], plus σ = 5 noise.
    Texture(Texture),
}

/// A seeded procedural background of [`Benchmark::Texture`]: a scene whose edges are mostly
/// not circles, dense enough that the automatic threshold keeps a third or more of the pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Texture {
    /// A running-bond brick wall at a seeded angle: bricks 9 × 30 px of random grey levels in
    /// [80, 150] (with σ = 8 grain) between 2 px mortar lines of level 175.
    Brick,
    /// Gravel: a mosaic of stones about 8 px across (a jittered-grid Voronoi tessellation) of
    /// random levels in [80, 190], each up to 20 % darker towards its rim, with 1 px dark gaps
    /// (level 60).
    Gravel,
}

impl Texture {
    /// `brick` or `gravel`.
    pub fn name(self) -> &'static str {
        match self {
            Texture::Brick => "brick",
            Texture::Gravel => "gravel",
        }
    }

    /// The `width × height` texture, grey levels row-major (same seed, same values).
    pub fn render(self, width: u32, height: u32, seed: u64) -> Vec<f32> {
        let (w, h) = (width as usize, height as usize);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let key = rng.random::<u64>();
        // A uniform draw in [0, 1) for an integer cell of the pattern.
        let cell = |a: i64, b: i64, salt: u64| {
            let mut z = key
                ^ (a as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                ^ (b as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
                ^ salt.wrapping_mul(0x1656_67B1_9E37_79F9);
            // splitmix64's finaliser.
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f32 / (1u64 << 53) as f32
        };
        let mut out = vec![0f32; w * h];
        match self {
            Texture::Brick => {
                let angle = rng.random_range(0.0f32..std::f32::consts::PI);
                let (c, s) = (angle.cos(), angle.sin());
                let (course, length, mortar) = (11.0f32, 32.0f32, 2.0f32);
                // 2 × 2 sub-samples per pixel.
                let level = |x: f32, y: f32| {
                    let (u, v) = (x * c + y * s, -x * s + y * c);
                    let row = (v / course).floor();
                    let shift = if (row as i64).rem_euclid(2) == 1 {
                        0.5 * length
                    } else {
                        0.0
                    };
                    let col = ((u + shift) / length).floor();
                    let (du, dv) = (u + shift - col * length, v - row * course);
                    if du < mortar || dv < mortar {
                        175.0
                    } else {
                        80.0 + 70.0 * cell(row as i64, col as i64, 1)
                    }
                };
                for y in 0..h {
                    for x in 0..w {
                        let (fx, fy) = (x as f32, y as f32);
                        let mut v = 0.0;
                        for (ox, oy) in [(-0.25, -0.25), (0.25, -0.25), (-0.25, 0.25), (0.25, 0.25)]
                        {
                            v += 0.25 * level(fx + ox, fy + oy);
                        }
                        out[y * w + x] = v + 8.0 * gaussian(&mut rng);
                    }
                }
            }
            Texture::Gravel => {
                let size = 8.0f32;
                let site = |i: i64, j: i64| {
                    (
                        (i as f32 + 0.15 + 0.7 * cell(i, j, 2)) * size,
                        (j as f32 + 0.15 + 0.7 * cell(i, j, 3)) * size,
                    )
                };
                for y in 0..h {
                    for x in 0..w {
                        let (fx, fy) = (x as f32, y as f32);
                        let (ci, cj) = ((fx / size).floor() as i64, (fy / size).floor() as i64);
                        // The nearest and second-nearest sites among the 5 × 5 cells around.
                        let (mut d1, mut d2, mut best) = (f32::INFINITY, f32::INFINITY, (0, 0));
                        for j in cj - 2..=cj + 2 {
                            for i in ci - 2..=ci + 2 {
                                let (sx, sy) = site(i, j);
                                let d = (fx - sx).hypot(fy - sy);
                                if d < d1 {
                                    (d2, d1, best) = (d1, d, (i, j));
                                } else if d < d2 {
                                    d2 = d;
                                }
                            }
                        }
                        // The bisector between two stones is (d2 − d1) / 2 away: gaps about 1 px wide.
                        out[y * w + x] = if d2 - d1 < 1.0 {
                            60.0
                        } else {
                            let base = 80.0 + 110.0 * cell(best.0, best.1, 4);
                            base * (1.0 - 0.2 * (d1 / size).min(1.0))
                        };
                    }
                }
            }
        }
        out
    }
}

impl Benchmark {
    /// Every subset of BENCHMARKS.md, in its order.
    pub const ALL: [Benchmark; 13] = [
        Benchmark::Clean,
        Benchmark::Noise(10.0),
        Benchmark::Noise(20.0),
        Benchmark::Noise(40.0),
        Benchmark::Occlusion(0.2),
        Benchmark::Occlusion(0.4),
        Benchmark::Occlusion(0.6),
        Benchmark::Clutter(20),
        Benchmark::Contrast(80),
        Benchmark::Contrast(40),
        Benchmark::Multi(4),
        Benchmark::Texture(Texture::Brick),
        Benchmark::Texture(Texture::Gravel),
    ];

    /// A short name: `clean`, `noise20`, `occlusion40`, `clutter20`, `contrast40`, `multi4`,
    /// `brick`, `gravel`.
    pub fn name(self) -> String {
        match self {
            Benchmark::Clean => "clean".into(),
            Benchmark::Noise(s) => format!("noise{s}"),
            Benchmark::Occlusion(f) => format!("occlusion{}", (f * 100.0).round()),
            Benchmark::Clutter(n) => format!("clutter{n}"),
            Benchmark::Contrast(c) => format!("contrast{c}"),
            Benchmark::Multi(n) => format!("multi{n}"),
            Benchmark::Texture(t) => t.name().into(),
        }
    }

    /// The subset named by [`Benchmark::name`], if any.
    pub fn from_name(name: &str) -> Option<Benchmark> {
        Benchmark::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The radius range a user who knows the scene gives (the truth's range with a margin).
    pub fn radius_range(self) -> (f32, f32) {
        match self {
            Benchmark::Multi(_) => (6.0, 44.0),
            Benchmark::Texture(_) => (8.0, 50.0),
            _ => (6.0, 64.0),
        }
    }

    /// Circles per image (the `max_circles` a user gives).
    pub fn circles_per_image(self) -> usize {
        match self {
            Benchmark::Multi(n) => n,
            Benchmark::Texture(_) => 3,
            _ => 1,
        }
    }

    /// Case `index` (deterministic).
    pub fn case(self, index: usize) -> Case {
        let s = EXPERIMENT_SIZE;
        if let Benchmark::Texture(texture) = self {
            return textured_case(texture, index);
        }
        let seed = 7000 + index as u64;
        let one = || random_circles(s, s, 1, 8.0, 60.0, 5000 + index as u64);
        let mut scene = Scene::new(s, s).levels(48, 208).seed(seed);
        let truth = match self {
            Benchmark::Multi(n) => random_circles(s, s, n, 8.0, 40.0, 6000 + index as u64),
            _ => one(),
        };
        for &(x, y, r) in &truth {
            scene = scene.disk(x, y, r);
        }
        scene = match self {
            Benchmark::Clean => scene,
            Benchmark::Noise(sigma) => scene.noise(sigma),
            Benchmark::Occlusion(f) => scene.cut(f),
            Benchmark::Clutter(n) => scene.clutter(n).noise(10.0),
            Benchmark::Contrast(c) => {
                let lo = 108u8.saturating_sub(c / 2);
                scene.levels(lo, lo.saturating_add(c)).noise(5.0)
            }
            Benchmark::Multi(_) => scene.noise(10.0),
            // Drawn by `textured_case` (above).
            Benchmark::Texture(_) => scene,
        };
        Case {
            image: scene.render(),
            truth,
        }
    }
}

/// Case `index` of [`Benchmark::Texture`]: the texture, then each disc blended over it by its
/// anti-aliased coverage (a [`Scene`] of levels 0 → 255), then σ = 5 noise.
fn textured_case(texture: Texture, index: usize) -> Case {
    let s = EXPERIMENT_SIZE;
    let seed = 8000 + index as u64;
    let truth = random_circles(s, s, 3, 10.0, 45.0, 9000 + index as u64);
    let mut canvas = texture.render(s, s, seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED);
    for &(x, y, r) in &truth {
        let level = if rng.random::<bool>() { 30.0 } else { 225.0 };
        let coverage = Scene::new(s, s).levels(0, 255).disk(x, y, r).render();
        for (p, &c) in canvas.iter_mut().zip(coverage.as_raw()) {
            let c = f32::from(c) / 255.0;
            *p += c * (level - *p);
        }
    }
    let data = canvas
        .iter()
        .map(|&v| (v + 5.0 * gaussian(&mut rng)).round().clamp(0.0, 255.0) as u8)
        .collect();
    Case {
        image: GrayImage::from_raw(s, s, data).unwrap_or_default(),
        truth,
    }
}
