//! A flat world of wall segments for the P3-AT emulator: sonar ray casting and collisions.

/// One wall: a segment from `(ax, ay)` to `(bx, by)`, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Start x, mm.
    pub ax: f64,
    /// Start y, mm.
    pub ay: f64,
    /// End x, mm.
    pub bx: f64,
    /// End y, mm.
    pub by: f64,
}

/// The walls around the robot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct World {
    /// Every wall segment.
    pub walls: Vec<Wall>,
}

impl World {
    /// No walls at all (sonar sees nothing, nothing to bump into).
    pub fn empty() -> Self {
        Self::default()
    }

    /// A closed rectangular room `width_mm × height_mm` centred on the origin (where the robot
    /// starts, facing +x).
    pub fn room(width_mm: f64, height_mm: f64) -> Self {
        Self::empty().with_box(
            -width_mm / 2.0,
            -height_mm / 2.0,
            width_mm / 2.0,
            height_mm / 2.0,
        )
    }

    /// Adds the four sides of an axis-aligned box (an obstacle, or a room's walls).
    pub fn with_box(mut self, x0: f64, y0: f64, x1: f64, y1: f64) -> Self {
        let corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
        for i in 0..4 {
            let (a, b) = (corners[i], corners[(i + 1) % 4]);
            self.walls.push(Wall {
                ax: a.0,
                ay: a.1,
                bx: b.0,
                by: b.1,
            });
        }
        self
    }

    /// Distance along the ray from `(x, y)` in direction `heading_rad` to the first wall, if
    /// any wall is hit.
    pub fn ray(&self, x: f64, y: f64, heading_rad: f64) -> Option<f64> {
        let (dx, dy) = (heading_rad.cos(), heading_rad.sin());
        let mut best: Option<f64> = None;
        for w in &self.walls {
            let (ex, ey) = (w.bx - w.ax, w.by - w.ay);
            let denom = dx * ey - dy * ex;
            if denom.abs() < 1e-12 {
                continue;
            }
            let (fx, fy) = (w.ax - x, w.ay - y);
            let t = (fx * ey - fy * ex) / denom;
            let u = (fx * dy - fy * dx) / denom;
            if t >= 0.0 && (0.0..=1.0).contains(&u) {
                best = Some(best.map_or(t, |b: f64| b.min(t)));
            }
        }
        best
    }

    /// The shortest distance from `(x, y)` to any wall.
    pub fn clearance(&self, x: f64, y: f64) -> f64 {
        self.walls
            .iter()
            .map(|w| {
                let (ex, ey) = (w.bx - w.ax, w.by - w.ay);
                let len2 = ex * ex + ey * ey;
                let t = if len2 == 0.0 {
                    0.0
                } else {
                    (((x - w.ax) * ex + (y - w.ay) * ey) / len2).clamp(0.0, 1.0)
                };
                let (px, py) = (w.ax + t * ex, w.ay + t * ey);
                ((x - px).powi(2) + (y - py).powi(2)).sqrt()
            })
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_hits_room_wall() {
        let w = World::room(4000.0, 2000.0);
        assert!((w.ray(0.0, 0.0, 0.0).unwrap() - 2000.0).abs() < 1e-9);
        assert!((w.ray(0.0, 0.0, std::f64::consts::FRAC_PI_2).unwrap() - 1000.0).abs() < 1e-9);
        assert!((w.clearance(1500.0, 0.0) - 500.0).abs() < 1e-9);
        assert!(World::empty().ray(0.0, 0.0, 1.0).is_none());
    }
}
