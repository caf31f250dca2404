//! Membership functions: the degree, in [0, 1], to which a crisp value belongs to a fuzzy set.
//!
//! Each shape is a small `Copy` struct with validated parameters and an `#[inline]`
//! [`Membership::membership`], so hot loops (the colour classifier, the servo controller) can
//! evaluate them without dispatch. [`Shape`] wraps them for places that choose at run time.

use crate::Error;
use serde::{Deserialize, Serialize};

/// A fuzzy set over the real line.
pub trait Membership {
    /// Degree of membership of `x`, in [0, 1]. NaN maps to 0.
    fn membership(&self, x: f32) -> f32;

    /// The value of maximal membership (the centre the paper's eqs. 9–11 move).
    fn center(&self) -> f32;

    /// A copy with the same shape moved so that its centre is `center`.
    fn with_center(&self, center: f32) -> Self
    where
        Self: Sized;

    /// Evaluates [`membership`](Membership::membership) for every value of `xs` into `out`.
    ///
    /// Only the common prefix of the two slices is written.
    fn membership_slice(&self, xs: &[f32], out: &mut [f32]) {
        for (o, &x) in out.iter_mut().zip(xs) {
            *o = self.membership(x);
        }
    }
}

fn check_finite(shape: &'static str, values: &[f32]) -> Result<(), Error> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::InvalidParameters {
            shape,
            reason: format!("all parameters must be finite, got {values:?}"),
        })
    }
}

/// Triangle with feet at `left` and `right` and peak at `peak` (the paper's p0, p1, p2, Fig. 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Triangular {
    left: f32,
    peak: f32,
    right: f32,
}

impl Triangular {
    /// Builds the triangle; needs `left <= peak <= right`, all finite.
    ///
    /// A degenerate side (`left == peak`) is a vertical edge: membership 1 at the peak.
    pub fn new(left: f32, peak: f32, right: f32) -> Result<Self, Error> {
        check_finite("triangular", &[left, peak, right])?;
        if !(left <= peak && peak <= right) {
            return Err(Error::InvalidParameters {
                shape: "triangular",
                reason: format!("need left <= peak <= right, got {left}, {peak}, {right}"),
            });
        }
        Ok(Self { left, peak, right })
    }
    /// Left foot (membership reaches 0 here).
    pub fn left(&self) -> f32 {
        self.left
    }
    /// Peak (membership 1).
    pub fn peak(&self) -> f32 {
        self.peak
    }
    /// Right foot (membership reaches 0 here).
    pub fn right(&self) -> f32 {
        self.right
    }
}

impl Membership for Triangular {
    #[inline]
    fn membership(&self, x: f32) -> f32 {
        if x < self.peak {
            if x > self.left {
                (x - self.left) / (self.peak - self.left)
            } else {
                0.0
            }
        } else if x > self.peak {
            if x < self.right {
                (self.right - x) / (self.right - self.peak)
            } else {
                0.0
            }
        } else if x == self.peak {
            1.0
        } else {
            0.0 // NaN
        }
    }
    fn center(&self) -> f32 {
        self.peak
    }
    fn with_center(&self, center: f32) -> Self {
        let d = center - self.peak;
        Self {
            left: self.left + d,
            peak: center,
            right: self.right + d,
        }
    }
}

/// Trapezoid: 0 below `a`, rising to 1 on `[b, c]`, falling to 0 at `d`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Trapezoidal {
    a: f32,
    b: f32,
    c: f32,
    d: f32,
}

impl Trapezoidal {
    /// Builds the trapezoid; needs `a <= b <= c <= d`, all finite.
    pub fn new(a: f32, b: f32, c: f32, d: f32) -> Result<Self, Error> {
        check_finite("trapezoidal", &[a, b, c, d])?;
        if !(a <= b && b <= c && c <= d) {
            return Err(Error::InvalidParameters {
                shape: "trapezoidal",
                reason: format!("need a <= b <= c <= d, got {a}, {b}, {c}, {d}"),
            });
        }
        Ok(Self { a, b, c, d })
    }
    /// The four corners `(a, b, c, d)`.
    pub fn corners(&self) -> (f32, f32, f32, f32) {
        (self.a, self.b, self.c, self.d)
    }
}

impl Membership for Trapezoidal {
    #[inline]
    fn membership(&self, x: f32) -> f32 {
        if x >= self.b && x <= self.c {
            1.0
        } else if x > self.a && x < self.b {
            (x - self.a) / (self.b - self.a)
        } else if x > self.c && x < self.d {
            (self.d - x) / (self.d - self.c)
        } else {
            0.0
        }
    }
    fn center(&self) -> f32 {
        0.5 * (self.b + self.c)
    }
    fn with_center(&self, center: f32) -> Self {
        let d = center - self.center();
        Self {
            a: self.a + d,
            b: self.b + d,
            c: self.c + d,
            d: self.d + d,
        }
    }
}

/// Gaussian bell `exp(-(x - mean)² / (2 σ²))`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gaussian {
    mean: f32,
    sigma: f32,
}

impl Gaussian {
    /// Builds the bell; needs a finite mean and a finite `sigma > 0`.
    pub fn new(mean: f32, sigma: f32) -> Result<Self, Error> {
        check_finite("gaussian", &[mean, sigma])?;
        if sigma <= 0.0 {
            return Err(Error::InvalidParameters {
                shape: "gaussian",
                reason: format!("sigma must be > 0, got {sigma}"),
            });
        }
        Ok(Self { mean, sigma })
    }
    /// The mean (membership 1).
    pub fn mean(&self) -> f32 {
        self.mean
    }
    /// The standard deviation.
    pub fn sigma(&self) -> f32 {
        self.sigma
    }
}

impl Membership for Gaussian {
    #[inline]
    fn membership(&self, x: f32) -> f32 {
        let z = (x - self.mean) / self.sigma;
        let m = (-0.5 * z * z).exp();
        if m.is_nan() {
            0.0
        } else {
            m
        }
    }
    fn center(&self) -> f32 {
        self.mean
    }
    fn with_center(&self, center: f32) -> Self {
        Self {
            mean: center,
            sigma: self.sigma,
        }
    }
}

/// One of the basic shapes, chosen at run time (from a file, from Python).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum Shape {
    /// See [`Triangular`].
    Triangular(Triangular),
    /// See [`Trapezoidal`].
    Trapezoidal(Trapezoidal),
    /// See [`Gaussian`].
    Gaussian(Gaussian),
}

impl Membership for Shape {
    #[inline]
    fn membership(&self, x: f32) -> f32 {
        match self {
            Shape::Triangular(m) => m.membership(x),
            Shape::Trapezoidal(m) => m.membership(x),
            Shape::Gaussian(m) => m.membership(x),
        }
    }
    fn center(&self) -> f32 {
        match self {
            Shape::Triangular(m) => m.center(),
            Shape::Trapezoidal(m) => m.center(),
            Shape::Gaussian(m) => m.center(),
        }
    }
    fn with_center(&self, center: f32) -> Self {
        match self {
            Shape::Triangular(m) => Shape::Triangular(m.with_center(center)),
            Shape::Trapezoidal(m) => Shape::Trapezoidal(m.with_center(center)),
            Shape::Gaussian(m) => Shape::Gaussian(m.with_center(center)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_values() {
        let t = Triangular::new(0.0, 1.0, 3.0).unwrap();
        assert_eq!(t.membership(-1.0), 0.0);
        assert_eq!(t.membership(0.5), 0.5);
        assert_eq!(t.membership(1.0), 1.0);
        assert_eq!(t.membership(2.0), 0.5);
        assert_eq!(t.membership(f32::NAN), 0.0);
        assert!(Triangular::new(1.0, 0.0, 2.0).is_err());
        assert!(Triangular::new(f32::NAN, 0.0, 2.0).is_err());
    }

    #[test]
    fn degenerate_triangle_is_a_spike() {
        let t = Triangular::new(1.0, 1.0, 1.0).unwrap();
        assert_eq!(t.membership(1.0), 1.0);
        assert_eq!(t.membership(1.0001), 0.0);
    }

    #[test]
    fn trapezoid_and_gaussian() {
        let t = Trapezoidal::new(0.0, 1.0, 2.0, 4.0).unwrap();
        assert_eq!(t.membership(1.5), 1.0);
        assert_eq!(t.membership(3.0), 0.5);
        assert_eq!(t.center(), 1.5);
        let g = Gaussian::new(0.0, 2.0).unwrap();
        assert!((g.membership(2.0) - (-0.5f32).exp()).abs() < 1e-6);
        assert!(Gaussian::new(0.0, 0.0).is_err());
    }

    #[test]
    fn with_center_keeps_widths() {
        let t = Triangular::new(0.0, 1.0, 3.0).unwrap().with_center(5.0);
        assert_eq!((t.left(), t.peak(), t.right()), (4.0, 5.0, 7.0));
        let s = Shape::Trapezoidal(Trapezoidal::new(0.0, 1.0, 2.0, 4.0).unwrap()).with_center(0.0);
        assert_eq!(s.center(), 0.0);
    }
}
