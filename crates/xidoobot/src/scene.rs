//! The room the software robot sees: a ray-cast pinhole view of textured walls, a tiled floor,
//! circular landmarks on the walls and a shaded coloured ball, with sensor noise, motion blur
//! while the head turns fast, and a slowly changing light.
//!
//! World frame: millimetres, x along the robot's starting heading, y to its left, z up, the
//! room centred on the origin (as robot-io's [`robot_io::sim::World::room`]). The camera sits
//! on the robot at `camera_height_mm`; its yaw is the robot heading minus the pan (VISCA's
//! positive pan is to the right) and its pitch the tilt (positive up). Pixel centres are at
//! integer coordinates; the optical axis passes through ((W − 1)/2, (H − 1)/2).
//!
//! Everything is a pure function of the pose, the ball position, the time and the seed.

use crate::error::{Error, Result};
use image::{Rgb, RgbImage};

/// The EVI-D30's horizontal field of view at the wide end, degrees (Sony's data sheet; the
/// servo scenario's default).
pub const WIDE_HFOV_DEG: f64 = 48.8;
/// The EVI-D30's optical zoom ratio.
pub const ZOOM_RATIO: f64 = 12.0;

/// The horizontal field of view at VISCA zoom position `zoom` (0 = wide … 0x3FF = tele),
/// taking the focal length linear in the position (the real lens is not quite).
pub fn hfov_deg_for_zoom(zoom: u16) -> f64 {
    let z = f64::from(zoom.min(robot_io::visca::command::ZOOM_MAX))
        / f64::from(robot_io::visca::command::ZOOM_MAX);
    let f = 1.0 + (ZOOM_RATIO - 1.0) * z;
    2.0 * ((WIDE_HFOV_DEG.to_radians() / 2.0).tan() / f)
        .atan()
        .to_degrees()
}

/// The scene's constants; every field's default is in [`SceneConfig::default`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SceneConfig {
    /// Frame width, pixels. Default 320.
    pub width: u32,
    /// Frame height, pixels. Default 240.
    pub height: u32,
    /// Room size along x, mm. Default 8000.
    pub room_x_mm: f64,
    /// Room size along y, mm. Default 8000.
    pub room_y_mm: f64,
    /// Wall height, mm. Default 2600.
    pub wall_height_mm: f64,
    /// Height of the camera's optical centre above the floor, mm. Default 600.
    pub camera_height_mm: f64,
    /// Ball radius, mm. Default 120.
    pub ball_radius_mm: f64,
    /// Ball colour (sRGB, fully lit). Default red (210, 40, 35).
    pub ball_rgb: [u8; 3],
    /// Circular landmarks per wall. Default 3.
    pub landmarks_per_wall: usize,
    /// Standard deviation of the sensor noise, grey levels. Default 3.
    pub noise_sigma: f64,
    /// Exposure time for the motion blur, s (0: none). Default 1/30.
    pub exposure_s: f64,
    /// Period of the light's slow change, s. Default 30.
    pub light_period_s: f64,
    /// Depth of the light's change: the light runs between 1 − depth and 1. Default 0.3.
    pub light_depth: f64,
    /// Seed of the textures and the noise. Default 0.
    pub seed: u64,
}

impl Default for SceneConfig {
    fn default() -> Self {
        Self {
            width: 320,
            height: 240,
            room_x_mm: 8000.0,
            room_y_mm: 8000.0,
            wall_height_mm: 2600.0,
            camera_height_mm: 600.0,
            ball_radius_mm: 120.0,
            ball_rgb: [210, 40, 35],
            landmarks_per_wall: 3,
            noise_sigma: 3.0,
            exposure_s: 1.0 / 30.0,
            light_period_s: 30.0,
            light_depth: 0.3,
            seed: 0,
        }
    }
}

impl SceneConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        if self.width < 2 || self.height < 2 || self.width > 4096 || self.height > 4096 {
            return Err(Error::invalid(
                "width/height",
                format!(
                    "must be 2..=4096 pixels, got {}x{}",
                    self.width, self.height
                ),
            ));
        }
        for (name, v) in [
            ("room_x_mm", self.room_x_mm),
            ("room_y_mm", self.room_y_mm),
            ("wall_height_mm", self.wall_height_mm),
            ("ball_radius_mm", self.ball_radius_mm),
            ("light_period_s", self.light_period_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(name, format!("must be > 0, got {v}")));
            }
        }
        if !(self.camera_height_mm > 0.0 && self.camera_height_mm < self.wall_height_mm) {
            return Err(Error::invalid(
                "camera_height_mm",
                format!(
                    "must lie between the floor and the ceiling, got {}",
                    self.camera_height_mm
                ),
            ));
        }
        for (name, v) in [
            ("noise_sigma", self.noise_sigma),
            ("exposure_s", self.exposure_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(name, format!("must be >= 0, got {v}")));
            }
        }
        if !(0.0..1.0).contains(&self.light_depth) {
            return Err(Error::invalid(
                "light_depth",
                format!("must lie in [0, 1), got {}", self.light_depth),
            ));
        }
        Ok(())
    }

    /// The room's walls for the robot emulator, so the sonar and the collisions see the room
    /// the camera sees.
    pub fn world(&self) -> robot_io::sim::World {
        robot_io::sim::World::room(self.room_x_mm, self.room_y_mm)
    }
}

/// Where the camera is and where it looks.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CameraPose {
    /// Robot x, mm (world frame).
    pub x_mm: f64,
    /// Robot y, mm.
    pub y_mm: f64,
    /// Robot heading, degrees, counter-clockwise from +x.
    pub heading_deg: f64,
    /// Camera pan, degrees, positive to the right (VISCA).
    pub pan_deg: f64,
    /// Camera tilt, degrees, positive up (VISCA).
    pub tilt_deg: f64,
    /// Horizontal field of view, degrees.
    pub hfov_deg: f64,
}

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The camera's optical centre and basis (forward, right, up) in the world.
struct Frame {
    origin: V3,
    forward: V3,
    right: V3,
    up: V3,
    focal_px: f64,
    cx: f64,
    cy: f64,
}

impl Frame {
    fn new(pose: &CameraPose, config: &SceneConfig) -> Self {
        let yaw = (pose.heading_deg - pose.pan_deg).to_radians();
        let pitch = pose.tilt_deg.to_radians();
        let forward = [
            yaw.cos() * pitch.cos(),
            yaw.sin() * pitch.cos(),
            pitch.sin(),
        ];
        let right = [yaw.sin(), -yaw.cos(), 0.0];
        let up = cross(right, forward);
        let hfov = pose.hfov_deg.clamp(0.5, 170.0);
        Self {
            origin: [pose.x_mm, pose.y_mm, config.camera_height_mm],
            forward,
            right,
            up,
            focal_px: f64::from(config.width) / 2.0 / (hfov.to_radians() / 2.0).tan(),
            cx: (f64::from(config.width) - 1.0) / 2.0,
            cy: (f64::from(config.height) - 1.0) / 2.0,
        }
    }

    fn ray(&self, x: f64, y: f64) -> V3 {
        let (a, b) = (x - self.cx, y - self.cy);
        [
            self.forward[0] * self.focal_px + self.right[0] * a - self.up[0] * b,
            self.forward[1] * self.focal_px + self.right[1] * a - self.up[1] * b,
            self.forward[2] * self.focal_px + self.right[2] * a - self.up[2] * b,
        ]
    }

    fn project(&self, p: V3) -> Option<[f64; 2]> {
        let d = [
            p[0] - self.origin[0],
            p[1] - self.origin[1],
            p[2] - self.origin[2],
        ];
        let z = dot(d, self.forward);
        if z <= 1e-6 {
            return None;
        }
        Some([
            self.cx + self.focal_px * dot(d, self.right) / z,
            self.cy - self.focal_px * dot(d, self.up) / z,
        ])
    }
}

/// A landmark: a dark ring around a light disc on a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Landmark {
    center: V3,
    radius_mm: f64,
}

/// A splitmix64 step: the textures' and the noise's hash.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn unit(h: u64) -> f64 {
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// The rendered room.
#[derive(Debug, Clone)]
pub struct Scene {
    config: SceneConfig,
    landmarks: Vec<Landmark>,
}

impl Scene {
    /// The room of `config`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad configuration.
    pub fn new(config: SceneConfig) -> Result<Self> {
        config.validate()?;
        let (hx, hy) = (config.room_x_mm / 2.0, config.room_y_mm / 2.0);
        let mut landmarks = Vec::new();
        let n = config.landmarks_per_wall;
        for i in 0..n {
            let f = (i as f64 + 0.5) / n as f64;
            let z = config.camera_height_mm + 500.0 + 200.0 * (i % 2) as f64;
            let r = 180.0;
            landmarks.push(Landmark {
                center: [hx, -hy + f * 2.0 * hy, z],
                radius_mm: r,
            });
            landmarks.push(Landmark {
                center: [-hx, -hy + f * 2.0 * hy, z],
                radius_mm: r,
            });
            landmarks.push(Landmark {
                center: [-hx + f * 2.0 * hx, hy, z],
                radius_mm: r,
            });
            landmarks.push(Landmark {
                center: [-hx + f * 2.0 * hx, -hy, z],
                radius_mm: r,
            });
        }
        Ok(Self { config, landmarks })
    }

    /// The configuration.
    pub fn config(&self) -> &SceneConfig {
        &self.config
    }

    /// Where the point `p` (world, mm) appears in the image, if in front of the camera.
    pub fn project(&self, pose: &CameraPose, p: [f64; 3]) -> Option<[f64; 2]> {
        Frame::new(pose, &self.config).project(p)
    }

    /// The ball's image: its centre's projection and its apparent radius, pixels (`None` when
    /// it is behind the camera).
    pub fn ball_image(&self, pose: &CameraPose, ball: [f64; 3]) -> Option<([f64; 2], f64)> {
        let frame = Frame::new(pose, &self.config);
        let c = frame.project(ball)?;
        let d = [
            ball[0] - frame.origin[0],
            ball[1] - frame.origin[1],
            ball[2] - frame.origin[2],
        ];
        let z = dot(d, frame.forward);
        Some((c, frame.focal_px * self.config.ball_radius_mm / z))
    }

    /// The light's level at time `t_s`, in [1 − light_depth, 1].
    pub fn light(&self, t_s: f64) -> f64 {
        let phase = std::f64::consts::TAU * t_s / self.config.light_period_s;
        1.0 - self.config.light_depth * (0.5 - 0.5 * phase.cos())
    }

    /// Renders the view from `pose` with the ball at `ball` at time `t_s`; `frame_index` seeds
    /// the noise, `head_rate_deg_s` (pan, tilt) the motion blur.
    pub fn render(
        &self,
        pose: &CameraPose,
        ball: [f64; 3],
        t_s: f64,
        frame_index: u64,
        head_rate_deg_s: [f64; 2],
    ) -> RgbImage {
        let c = &self.config;
        let frame = Frame::new(pose, c);
        let light = self.light(t_s);
        let lamp = [0.0, 0.0, c.wall_height_mm - 100.0];
        let (w, h) = (c.width as usize, c.height as usize);
        let mut px = vec![[0f32; 3]; w * h];
        for y in 0..h {
            for x in 0..w {
                let d = frame.ray(x as f64, y as f64);
                let rgb = self.shade(&frame, d, ball, lamp);
                px[y * w + x] = [
                    (rgb[0] * light) as f32,
                    (rgb[1] * light) as f32,
                    (rgb[2] * light) as f32,
                ];
            }
        }
        // Motion blur: a box along the image motion the head's rotation causes during the
        // exposure (the ball's own motion is slow beside it).
        let deg_per_px = (1.0 / frame.focal_px).atan().to_degrees();
        let blur_x = (head_rate_deg_s[0].abs() * c.exposure_s / deg_per_px).round() as usize;
        let blur_y = (head_rate_deg_s[1].abs() * c.exposure_s / deg_per_px).round() as usize;
        if blur_x > 1 {
            box_blur(&mut px, w, h, blur_x.min(w), true);
        }
        if blur_y > 1 {
            box_blur(&mut px, w, h, blur_y.min(h), false);
        }
        let seed = mix(c.seed ^ mix(frame_index.wrapping_add(0x5EED)));
        let sigma = c.noise_sigma as f32;
        RgbImage::from_fn(c.width, c.height, |x, y| {
            let i = y as usize * w + x as usize;
            let p = px[i];
            let mut out = [0u8; 3];
            for (k, o) in out.iter_mut().enumerate() {
                // Sum of two uniforms: a triangular noise of the stated standard deviation.
                let hsh = mix(seed ^ ((i as u64) << 2 | k as u64));
                let n = (unit(hsh) + unit(mix(hsh)) - 1.0) as f32 * sigma * 2.449_49;
                *o = (p[k] * 255.0 + n).round().clamp(0.0, 255.0) as u8;
            }
            Rgb(out)
        })
    }

    /// Linear-ish colour in [0, 1] seen along direction `d`.
    fn shade(&self, frame: &Frame, d: V3, ball: V3, lamp: V3) -> [f64; 3] {
        let c = &self.config;
        let o = frame.origin;
        // The ball.
        let oc = [o[0] - ball[0], o[1] - ball[1], o[2] - ball[2]];
        let a = dot(d, d);
        let b = dot(oc, d);
        let cc = dot(oc, oc) - c.ball_radius_mm * c.ball_radius_mm;
        let disc = b * b - a * cc;
        let t_ball = if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            (t > 0.0).then_some(t)
        } else {
            None
        };
        // The room box.
        let (hx, hy) = (c.room_x_mm / 2.0, c.room_y_mm / 2.0);
        let tx = if d[0] > 0.0 {
            (hx - o[0]) / d[0]
        } else if d[0] < 0.0 {
            (-hx - o[0]) / d[0]
        } else {
            f64::INFINITY
        };
        let ty = if d[1] > 0.0 {
            (hy - o[1]) / d[1]
        } else if d[1] < 0.0 {
            (-hy - o[1]) / d[1]
        } else {
            f64::INFINITY
        };
        let tz = if d[2] > 0.0 {
            (c.wall_height_mm - o[2]) / d[2]
        } else if d[2] < 0.0 {
            -o[2] / d[2]
        } else {
            f64::INFINITY
        };
        let t_room = tx.min(ty).min(tz).max(0.0);
        if let Some(t) = t_ball.filter(|&t| t < t_room) {
            let p = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
            let n = [
                (p[0] - ball[0]) / c.ball_radius_mm,
                (p[1] - ball[1]) / c.ball_radius_mm,
                (p[2] - ball[2]) / c.ball_radius_mm,
            ];
            let l = normalize([lamp[0] - p[0], lamp[1] - p[1], lamp[2] - p[2]]);
            let diffuse = dot(n, l).max(0.0);
            let k = 0.35 + 0.65 * diffuse;
            let base = c.ball_rgb.map(|v| f64::from(v) / 255.0);
            return [base[0] * k, base[1] * k, base[2] * k];
        }
        let p = [
            o[0] + t_room * d[0],
            o[1] + t_room * d[1],
            o[2] + t_room * d[2],
        ];
        let (albedo, normal) = if t_room == tz {
            if d[2] < 0.0 {
                // Floor: 500 mm tiles, two greys, each tile a little different.
                let (i, j) = ((p[0] / 500.0).floor() as i64, (p[1] / 500.0).floor() as i64);
                let v = if (i + j).rem_euclid(2) == 0 {
                    0.55
                } else {
                    0.35
                };
                let jit = 0.06 * (unit(mix(c.seed ^ mix((i as u64) << 32 ^ j as u64))) - 0.5);
                ([v + jit, v + jit, v * 0.95 + jit], [0.0, 0.0, 1.0])
            } else {
                ([0.85, 0.85, 0.82], [0.0, 0.0, -1.0])
            }
        } else {
            // A wall: (u along it, z up) coordinates for the bricks and the landmarks.
            let (u, normal) = if t_room == tx {
                (p[1], [-d[0].signum(), 0.0, 0.0])
            } else {
                (p[0], [0.0, -d[1].signum(), 0.0])
            };
            (self.wall(p, u), normal)
        };
        let to_lamp = [lamp[0] - p[0], lamp[1] - p[1], lamp[2] - p[2]];
        let dist2 = dot(to_lamp, to_lamp);
        let l = normalize(to_lamp);
        let diffuse = dot(normal, l).max(0.0) / (1.0 + dist2 / 4.0e7);
        let k = 0.45 + 0.9 * diffuse;
        [albedo[0] * k, albedo[1] * k, albedo[2] * k]
    }

    fn wall(&self, p: V3, u: f64) -> [f64; 3] {
        for lm in &self.landmarks {
            let d2 = (p[0] - lm.center[0]).powi(2)
                + (p[1] - lm.center[1]).powi(2)
                + (p[2] - lm.center[2]).powi(2);
            if d2 <= lm.radius_mm * lm.radius_mm {
                let r = d2.sqrt() / lm.radius_mm;
                return if r > 0.6 {
                    [0.08, 0.08, 0.1]
                } else {
                    [0.95, 0.95, 0.95]
                };
            }
        }
        // Bricks 300 × 100 mm with 12 mm mortar, alternate rows offset by half a brick.
        let row = (p[2] / 100.0).floor();
        let shift = if (row as i64).rem_euclid(2) == 0 {
            0.0
        } else {
            150.0
        };
        let col = ((u + shift) / 300.0).floor();
        let (fu, fz) = ((u + shift) - col * 300.0, p[2] - row * 100.0);
        if fu < 12.0 || fz < 12.0 {
            return [0.78, 0.78, 0.74];
        }
        let h = mix(self.config.seed ^ mix((row as i64 as u64) << 32 ^ col as i64 as u64));
        let v = 0.42 + 0.18 * unit(h);
        // Grey-blue bricks: nothing on the walls shares the ball's hue.
        [v * 0.85, v * 0.9, v]
    }
}

fn normalize(v: V3) -> V3 {
    let n = dot(v, v).sqrt().max(1e-12);
    [v[0] / n, v[1] / n, v[2] / n]
}

/// A running box filter of `len` pixels along rows (`horizontal`) or columns, edges clamped.
fn box_blur(px: &mut [[f32; 3]], w: usize, h: usize, len: usize, horizontal: bool) {
    let (lines, span) = if horizontal { (h, w) } else { (w, h) };
    let at = |line: usize, i: usize| {
        if horizontal {
            line * w + i
        } else {
            i * w + line
        }
    };
    let half = len as isize / 2;
    let mut buf = vec![[0f32; 3]; span];
    for line in 0..lines {
        for (i, out) in buf.iter_mut().enumerate() {
            let mut acc = [0f32; 3];
            for k in 0..len as isize {
                let j = (i as isize + k - half).clamp(0, span as isize - 1) as usize;
                let p = px[at(line, j)];
                acc[0] += p[0];
                acc[1] += p[1];
                acc[2] += p[2];
            }
            *out = acc.map(|v| v / len as f32);
        }
        for (i, v) in buf.iter().enumerate() {
            px[at(line, i)] = *v;
        }
    }
}
