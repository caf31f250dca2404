//! A deterministic stand-in for the paper's OpenGL test (§2.3): a shaded red ball on a circular
//! path under a changing light, with ground truth.
//!
//! The scene, for frame `i` of `n` (`s = i / (n − 1)`):
//!
//! - **Ball**: albedo sRGB (210, 25, 30), radius 30 px at 640×480, Lambertian shading with 30 %
//!   ambient under a light from the viewer's side, slightly up and left (OpenGL's default light
//!   looks along the view axis; the offset makes one rim darker than the other), anti-aliased
//!   edge. It goes once round a circle of radius 150 px about the frame centre, starting at the
//!   left, clockwise on screen.
//! - **Background** (static): a beige value-noise texture; a brick wall of *desaturated red*
//!   (sRGB ≈ (150, 75, 72): the ball's hue at half its saturation) under the lower-right quarter
//!   of the path; distractors in blue, green, yellow and orange next to the path.
//! - **Light** (scene-wide): intensity falls smoothly from 1 to 0.5 (s = 0 → 0.4), rises to 1.15
//!   (s → 0.8) and stays; a cloud cuts it suddenly to 55 % at s = 0.62, recovering linearly by
//!   s = 0.74. Its colour drifts from white to warm (1, 0.85, 0.62) at s = 0.5 and on to cool
//!   (0.88, 0.95, 1.1) at s = 1. Light multiplies albedo in linear sRGB.
//! - **Sensor noise**: after encoding to 8-bit sRGB, each channel gets zero-mean noise of standard
//!   deviation `noise_sigma` levels (Irwin–Hall sum of four uniforms: near-Gaussian, bounded by
//!   ±3.5σ), from `ChaCha8Rng` seeded with `seed` on stream `i`: same seed, same frames, in any
//!   order.
//!
//! Ground truth per frame: the exact sub-pixel centre (pixel centres at integer coordinates, as
//! the tracker reports and the workspace uses throughout), the radius, and the number of pixels
//! whose centre lies on the ball.

use crate::{Error, Rect};
use image::{Rgb, RgbImage};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f32::consts::PI;

/// The scene's parameters. [`Default`] is the paper-sized 640×480, 100-frame sequence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BallSceneConfig {
    /// Frame width in pixels (≥ 32). The default is 640.
    pub width: u32,
    /// Frame height in pixels (≥ 32). The default is 480.
    pub height: u32,
    /// Number of frames (≥ 2). The default is 100.
    pub frames: usize,
    /// Seed of the sensor noise. The default is 0.
    pub seed: u64,
    /// Ball radius in pixels (> 1). The default is 30.
    pub ball_radius: f32,
    /// Radius of the ball's circular path in pixels (≥ 0). The default is 150.
    pub path_radius: f32,
    /// Sensor noise standard deviation in 8-bit levels (≥ 0). The default is 2.5.
    pub noise_sigma: f32,
    /// Whether the light changes (intensity, colour, cloud); `false` keeps it white at 1. The
    /// default is true.
    pub light_changes: bool,
}

impl Default for BallSceneConfig {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            frames: 100,
            seed: 0,
            ball_radius: 30.0,
            path_radius: 150.0,
            noise_sigma: 2.5,
            light_changes: true,
        }
    }
}

impl BallSceneConfig {
    /// The default scene scaled to a `width × height` frame (ball and path scale with height).
    pub fn scaled(width: u32, height: u32) -> Self {
        let k = height as f32 / 480.0;
        Self {
            width,
            height,
            ball_radius: 30.0 * k,
            path_radius: 150.0 * k,
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<(), Error> {
        let bad =
            |name: &'static str, reason: String| Err(Error::InvalidParameter { name, reason });
        if self.width < 32 || self.height < 32 || self.width > 8192 || self.height > 8192 {
            return bad(
                "size",
                format!(
                    "width and height must be in 32..=8192, got {}x{}",
                    self.width, self.height
                ),
            );
        }
        if self.frames < 2 {
            return bad(
                "frames",
                format!("need at least 2 frames, got {}", self.frames),
            );
        }
        if !(self.ball_radius.is_finite() && self.ball_radius > 1.0) {
            return bad(
                "ball_radius",
                format!("must be > 1 pixel, got {}", self.ball_radius),
            );
        }
        if !(self.path_radius.is_finite() && self.path_radius >= 0.0) {
            return bad(
                "path_radius",
                format!("must be >= 0, got {}", self.path_radius),
            );
        }
        if !(self.noise_sigma.is_finite() && (0.0..=64.0).contains(&self.noise_sigma)) {
            return bad(
                "noise_sigma",
                format!("must be in [0, 64] levels, got {}", self.noise_sigma),
            );
        }
        Ok(())
    }
}

/// What is known about frame `frame` of the scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// 0-based frame index.
    pub frame: usize,
    /// Ball centre x (pixel centres at integer coordinates).
    pub center_x: f32,
    /// Ball centre y.
    pub center_y: f32,
    /// Ball radius in pixels.
    pub radius: f32,
    /// Pixels whose centre lies on the ball and inside the frame.
    pub visible_pixels: usize,
    /// Light intensity (1 = the first frame's).
    pub light_intensity: f32,
    /// Light colour, linear RGB gains.
    pub light_color: [f32; 3],
}

impl GroundTruth {
    /// The ball's bounding square, clipped to a `width × height` frame — a natural ROI.
    pub fn roi(&self, width: u32, height: u32) -> Rect {
        Rect::around(
            self.center_x,
            self.center_y,
            self.radius,
            self.radius,
            width,
            height,
        )
    }
}

/// The scene: its static background, precomputed once, and a renderer for any frame.
#[derive(Debug, Clone)]
pub struct BallScene {
    config: BallSceneConfig,
    /// Linear-light albedo of the background, row-major.
    background: Vec<[f32; 3]>,
    encode: Vec<f32>,
}

fn srgb_decode(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

fn srgb_encode(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

fn linear(rgb: [u8; 3]) -> [f32; 3] {
    rgb.map(|c| srgb_decode(f32::from(c) / 255.0))
}

/// A hash of a lattice point to [0, 1) (SplitMix64 finaliser).
fn hash01(ix: i64, iy: i64, salt: u64) -> f32 {
    let mut z = (ix as u64)
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((iy as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F))
        .wrapping_add(salt.wrapping_mul(0x1656_67B1_9E37_79F9));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 40) as f32 / (1u64 << 24) as f32
}

/// Smooth value noise in [0, 1) at lattice spacing `cell`.
fn value_noise(x: f32, y: f32, cell: f32, salt: u64) -> f32 {
    let (gx, gy) = (x / cell, y / cell);
    let (ix, iy) = (gx.floor(), gy.floor());
    let (fx, fy) = (gx - ix, gy - iy);
    let s = |t: f32| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (s(fx), s(fy));
    let (ix, iy) = (ix as i64, iy as i64);
    let v00 = hash01(ix, iy, salt);
    let v10 = hash01(ix + 1, iy, salt);
    let v01 = hash01(ix, iy + 1, salt);
    let v11 = hash01(ix + 1, iy + 1, salt);
    let top = v00 + (v10 - v00) * sx;
    let bottom = v01 + (v11 - v01) * sx;
    top + (bottom - top) * sy
}

fn lerp3(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

/// The ball's albedo (sRGB 210, 25, 30).
pub const BALL_SRGB: [u8; 3] = [210, 25, 30];
const AMBIENT: f32 = 0.3;

impl BallScene {
    /// Builds the scene (renders the static background once).
    pub fn new(config: BallSceneConfig) -> Result<Self, Error> {
        config.validate()?;
        let (w, h) = (config.width, config.height);
        let (wf, hf) = (w as f32, h as f32);
        let k = hf / 480.0;
        let beige = linear([150, 140, 122]);
        let brick = [150u8, 75, 72];
        let mortar = linear([172, 166, 160]);
        let blue = linear([45, 62, 170]);
        let green = linear([50, 140, 70]);
        let yellow = linear([225, 200, 50]);
        let orange = linear([225, 115, 40]);
        let mut background = Vec::with_capacity(w as usize * h as usize);
        for y in 0..h {
            for x in 0..w {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let (u, v) = (px / wf, py / hf);
                let n = 0.55 * value_noise(px, py, 48.0 * k, 1)
                    + 0.3 * value_noise(px, py, 14.0 * k, 2)
                    + 0.15 * value_noise(px, py, 4.0, 3);
                let mut c = beige.map(|c| c * (0.7 + 0.6 * n));
                let inside_disc = |cu: f32, cv: f32, r: f32| {
                    let (dx, dy) = (px - cu * wf, py - cv * hf);
                    dx * dx + dy * dy <= (r * hf) * (r * hf)
                };
                if u >= 0.52 && v >= 0.56 {
                    // Brick wall: 40×16 px bricks in staggered rows, 2 px mortar.
                    let (bw, bh) = (40.0 * k, 16.0 * k);
                    let row = (py / bh).floor();
                    let shift = if row as i64 % 2 == 0 { 0.0 } else { bw / 2.0 };
                    let col = ((px + shift) / bw).floor();
                    let in_mortar = py - row * bh < 2.0 * k || (px + shift) - col * bw < 2.0 * k;
                    c = if in_mortar {
                        mortar
                    } else {
                        let tone = 0.85 + 0.3 * hash01(col as i64, row as i64, 7);
                        let grain = 0.92 + 0.16 * value_noise(px, py, 3.0, 4);
                        linear(brick).map(|b| b * tone * grain)
                    };
                }
                if inside_disc(0.25, 0.2, 0.08) {
                    c = blue;
                }
                if (0.1..0.22).contains(&u) && (0.6..0.85).contains(&v) {
                    c = green;
                }
                if (0.55..0.7).contains(&u) && (0.06..0.16).contains(&v) {
                    c = yellow;
                }
                if inside_disc(0.8, 0.3, 0.07) {
                    c = orange;
                }
                background.push(c);
            }
        }
        let encode = (0..=4096)
            .map(|i| 255.0 * srgb_encode(i as f32 / 4096.0))
            .collect();
        Ok(Self {
            config,
            background,
            encode,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &BallSceneConfig {
        &self.config
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.config.frames
    }

    /// Always false (a scene has at least two frames).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Light intensity and colour (linear gains) at frame `i`.
    pub fn light(&self, i: usize) -> (f32, [f32; 3]) {
        if !self.config.light_changes {
            return (1.0, [1.0; 3]);
        }
        let s = (i as f32 / (self.config.frames - 1) as f32).min(1.0);
        let ease = |t: f32| 0.5 - 0.5 * (PI * t.clamp(0.0, 1.0)).cos();
        let mut intensity = if s < 0.4 {
            1.0 - 0.5 * ease(s / 0.4)
        } else if s < 0.8 {
            0.5 + 0.65 * ease((s - 0.4) / 0.4)
        } else {
            1.15
        };
        if (0.62..0.74).contains(&s) {
            intensity *= 0.55 + 0.45 * (s - 0.62) / 0.12;
        }
        let (white, warm, cool) = ([1.0, 1.0, 1.0], [1.0, 0.85, 0.62], [0.88, 0.95, 1.1]);
        let color = if s < 0.5 {
            lerp3(white, warm, s / 0.5)
        } else {
            lerp3(warm, cool, (s - 0.5) / 0.5)
        };
        (intensity, color)
    }

    /// The ground truth of frame `i` (no rendering).
    pub fn truth(&self, i: usize) -> GroundTruth {
        let c = &self.config;
        let theta = PI + 2.0 * PI * i as f32 / c.frames as f32;
        let cx = c.width as f32 / 2.0 + c.path_radius * theta.cos();
        let cy = c.height as f32 / 2.0 + c.path_radius * theta.sin();
        let r = c.ball_radius;
        let mut visible = 0;
        let (y0, y1) = (
            (cy - r).floor().max(0.0) as u32,
            (((cy + r).floor().max(-1.0) + 1.0) as u32).min(c.height),
        );
        let (x0, x1) = (
            (cx - r).floor().max(0.0) as u32,
            (((cx + r).floor().max(-1.0) + 1.0) as u32).min(c.width),
        );
        for y in y0..y1 {
            for x in x0..x1 {
                let (dx, dy) = (x as f32 - cx, y as f32 - cy);
                if dx * dx + dy * dy <= r * r {
                    visible += 1;
                }
            }
        }
        let (light_intensity, light_color) = self.light(i);
        GroundTruth {
            frame: i,
            center_x: cx,
            center_y: cy,
            radius: r,
            visible_pixels: visible,
            light_intensity,
            light_color,
        }
    }

    #[inline]
    fn encode(&self, v: f32) -> f32 {
        let s = v.clamp(0.0, 1.0) * 4096.0;
        let i = (s as usize).min(4095);
        let (a, b) = (self.encode[i], self.encode[i + 1]);
        a + (b - a) * (s - i as f32)
    }

    /// Renders frame `i` (`i` beyond the sequence continues the path with the last light).
    pub fn render(&self, i: usize) -> (RgbImage, GroundTruth) {
        let mut img = RgbImage::new(self.config.width, self.config.height);
        let t = self.render_into(i, &mut img);
        (img, t)
    }

    /// Renders frame `i` into `img`, which is resized if it is not the scene's size.
    pub fn render_into(&self, i: usize, img: &mut RgbImage) -> GroundTruth {
        let c = &self.config;
        if img.dimensions() != (c.width, c.height) {
            *img = RgbImage::new(c.width, c.height);
        }
        let truth = self.truth(i);
        let gain = truth.light_color.map(|g| g * truth.light_intensity);
        let ball = linear(BALL_SRGB);
        let light_dir = {
            let l = [-0.3f32, -0.35, 1.0];
            let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
            l.map(|v| v / n)
        };
        let mut rng = ChaCha8Rng::seed_from_u64(c.seed);
        rng.set_stream(i as u64);
        let sigma = c.noise_sigma;
        let (r, cx, cy) = (truth.radius, truth.center_x, truth.center_y);
        let w = c.width as usize;
        for (idx, (albedo, px)) in self.background.iter().zip(img.pixels_mut()).enumerate() {
            let (x, y) = ((idx % w) as f32, (idx / w) as f32);
            let mut lin = [
                albedo[0] * gain[0],
                albedo[1] * gain[1],
                albedo[2] * gain[2],
            ];
            let (dx, dy) = (x - cx, y - cy);
            let d2 = dx * dx + dy * dy;
            if d2 < (r + 1.0) * (r + 1.0) {
                let d = d2.sqrt();
                let coverage = (r + 0.5 - d).clamp(0.0, 1.0);
                if coverage > 0.0 {
                    let (nx, ny) = (dx / r, dy / r);
                    let nz = (1.0 - (nx * nx + ny * ny).min(1.0)).sqrt();
                    let lambert =
                        (nx * light_dir[0] + ny * light_dir[1] + nz * light_dir[2]).max(0.0);
                    let shade = AMBIENT + (1.0 - AMBIENT) * lambert;
                    for k in 0..3 {
                        let b = ball[k] * gain[k] * shade;
                        lin[k] = lin[k] * (1.0 - coverage) + b * coverage;
                    }
                }
            }
            let mut out = [0u8; 3];
            for k in 0..3 {
                // One draw per channel: its four 16-bit lanes are the four uniforms.
                let bits = rng.next_u64();
                let u = |j: u32| ((bits >> (16 * j)) & 0xFFFF) as f32 / 65536.0;
                let noise = (u(0) + u(1) + u(2) + u(3) - 2.0) * 3f32.sqrt() * sigma;
                out[k] = (self.encode(lin[k]) + noise).round().clamp(0.0, 255.0) as u8;
            }
            *px = Rgb(out);
        }
        truth
    }
}

/// Renders the whole sequence: frames and their ground truth.
pub fn ball_sequence(config: BallSceneConfig) -> Result<(Vec<RgbImage>, Vec<GroundTruth>), Error> {
    let scene = BallScene::new(config)?;
    Ok((0..scene.len()).map(|i| scene.render(i)).unzip())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> BallSceneConfig {
        BallSceneConfig {
            frames: 10,
            ..BallSceneConfig::scaled(160, 120)
        }
    }

    #[test]
    fn same_seed_same_frames_other_seed_other_noise() {
        let a = BallScene::new(small()).unwrap();
        let b = BallScene::new(small()).unwrap();
        assert_eq!(a.render(3).0, b.render(3).0);
        let c = BallScene::new(BallSceneConfig { seed: 9, ..small() }).unwrap();
        assert_ne!(a.render(3).0, c.render(3).0);
    }

    #[test]
    fn ground_truth_is_on_the_ball() {
        let s = BallScene::new(small()).unwrap();
        let (img, t) = s.render(0);
        let px = img.get_pixel(t.center_x as u32, t.center_y as u32).0;
        assert!(px[0] > 120 && px[1] < 60, "{px:?}");
        let area = PI * t.radius * t.radius;
        assert!((t.visible_pixels as f32 - area).abs() < 0.1 * area);
        // Once round the circle.
        let end = s.truth(10);
        assert!((end.center_x - t.center_x).abs() < 1e-3);
    }

    #[test]
    fn the_light_dims_shifts_colour_and_drops_suddenly() {
        let s = BallScene::new(BallSceneConfig {
            frames: 101,
            ..small()
        })
        .unwrap();
        assert_eq!(s.light(0), (1.0, [1.0; 3]));
        assert!((s.light(40).0 - 0.5).abs() < 1e-3);
        let before = s.light(61).0;
        let after = s.light(62).0;
        assert!(after < 0.7 * before, "{before} -> {after}");
        assert!(s.light(50).1[2] < 0.7 && s.light(100).1[2] > 1.0);
    }

    #[test]
    fn bad_configs_are_errors() {
        for c in [
            BallSceneConfig {
                width: 4,
                ..small()
            },
            BallSceneConfig {
                frames: 1,
                ..small()
            },
            BallSceneConfig {
                ball_radius: f32::NAN,
                ..small()
            },
            BallSceneConfig {
                noise_sigma: -1.0,
                ..small()
            },
        ] {
            assert!(BallScene::new(c).is_err(), "{c:?}");
        }
    }
}
