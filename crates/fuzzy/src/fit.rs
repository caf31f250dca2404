//! Membership functions fitted to a normalised histogram (paper §2.2.1, step 4).
//!
//! The paper says only "adjust a membership function to each histogram"; the rule used here is:
//!
//! 1. The histogram is normalised (its bins sum to 1) and read as a distribution with linear
//!    interpolation inside each bin, so quantiles are continuous.
//! 2. The **peak** (centre) is the histogram's **mean** — more stable than the mode, whose bin
//!    jumps with noise, and it is the statistic the tracker's adaptation (eqs. 6–11) moves the
//!    centre toward, so a freshly fitted model is already at its own fixed point.
//! 3. The **robust support** is the `[tail, 1 - tail]` quantile range (default 2 % … 98 %): a few
//!    outliers (noise, a stray background pixel) cannot widen the set.
//! 4. The shape is scaled so that membership at the two robust quantiles equals
//!    `edge_membership` (default ½): the bulk of the data sits well inside the set and the feet
//!    leave a margin for the colour to drift before adaptation catches up.
//!    - triangular: feet at `peak - wₗ / (1 - m)` and `peak + wᵣ / (1 - m)`, where `wₗ`, `wᵣ`
//!      are the distances from the peak to the lower and upper robust quantiles and `m` is
//!      `edge_membership`;
//!    - trapezoidal: plateau on the interquartile range (widened to contain the mean), feet
//!      placed like the triangle's from the plateau ends;
//!    - Gaussian: mean as above, `σ = w / √(−2 ln m)` with `w` the larger of `wₗ`, `wᵣ`.
//! 5. Every half-width is at least `min_half_width` (and at least one bin), so a constant
//!    channel (a flat synthetic colour) still gives a usable set, never a spike.
//!
//! ```
//! use fuzzy::fit::{FitOptions, Histogram, ShapeKind};
//! use fuzzy::membership::Membership;
//!
//! let samples: Vec<f32> = (0..1000).map(|i| 40.0 + (i % 21) as f32 * 0.5).collect(); // 40..50
//! let hist = Histogram::from_samples(&samples, 0.0, 100.0, 200)?;
//! let mf = ShapeKind::Triangular.fit(&hist, &FitOptions::default())?;
//! assert!((mf.center() - 45.0).abs() < 0.3);
//! assert!(mf.membership(45.0) > 0.95 && mf.membership(40.5) > 0.4 && mf.membership(60.0) == 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::membership::{Gaussian, Shape, Trapezoidal, Triangular};
use crate::Error;
use serde::{Deserialize, Serialize};

/// A histogram over `[min, max)` with equal-width bins, normalised so its bins sum to 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    min: f32,
    bin_width: f32,
    /// Probability mass per bin; sums to 1.
    mass: Vec<f64>,
    /// The exact sample mean when built from samples (binning would shift it by up to half a bin).
    sample_mean: Option<f64>,
}

fn invalid(reason: String) -> Error {
    Error::InvalidParameters {
        shape: "histogram",
        reason,
    }
}

impl Histogram {
    /// Bins `samples` into `bins` equal bins over `[min, max]`; values outside are clamped into
    /// the end bins, NaN values are skipped.
    ///
    /// Needs finite `min < max`, `bins >= 1` and at least one non-NaN sample.
    pub fn from_samples(samples: &[f32], min: f32, max: f32, bins: usize) -> Result<Self, Error> {
        Self::check_range(min, max, bins)?;
        let mut counts = vec![0f64; bins];
        let scale = bins as f32 / (max - min);
        let (mut sum, mut n) = (0f64, 0usize);
        for &s in samples {
            if s.is_nan() {
                continue;
            }
            let i = ((s - min) * scale).floor().clamp(0.0, (bins - 1) as f32) as usize;
            counts[i] += 1.0;
            sum += f64::from(s.clamp(min, max));
            n += 1;
        }
        let mut h = Self::from_counts(min, max, &counts)?;
        h.sample_mean = Some(sum / n.max(1) as f64);
        Ok(h)
    }

    /// A histogram from raw (unnormalised, non-negative) bin counts over `[min, max]`.
    pub fn from_counts(min: f32, max: f32, counts: &[f64]) -> Result<Self, Error> {
        Self::check_range(min, max, counts.len())?;
        if counts.iter().any(|c| !c.is_finite() || *c < 0.0) {
            return Err(invalid("bin counts must be finite and >= 0".into()));
        }
        let total: f64 = counts.iter().sum();
        if total <= 0.0 {
            return Err(invalid(
                "the histogram is empty: no samples to fit a membership function to".into(),
            ));
        }
        Ok(Self {
            min,
            bin_width: (max - min) / counts.len() as f32,
            mass: counts.iter().map(|c| c / total).collect(),
            sample_mean: None,
        })
    }

    fn check_range(min: f32, max: f32, bins: usize) -> Result<(), Error> {
        if !(min.is_finite() && max.is_finite() && min < max) {
            return Err(invalid(format!("need finite min < max, got {min}, {max}")));
        }
        if bins == 0 {
            return Err(invalid("need at least one bin".into()));
        }
        Ok(())
    }

    /// The normalised bin masses (they sum to 1).
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// Width of one bin.
    pub fn bin_width(&self) -> f32 {
        self.bin_width
    }

    /// Centre of bin `i`.
    pub fn bin_center(&self, i: usize) -> f32 {
        self.min + (i as f32 + 0.5) * self.bin_width
    }

    /// The mean: the exact sample mean for [`Histogram::from_samples`] (clamped samples), else
    /// each bin's mass taken at its centre.
    pub fn mean(&self) -> f32 {
        if let Some(m) = self.sample_mean {
            return m as f32;
        }
        let m: f64 = self
            .mass
            .iter()
            .enumerate()
            .map(|(i, p)| p * f64::from(self.bin_center(i)))
            .sum();
        m as f32
    }

    /// The centre of the fullest bin (the first one on ties).
    pub fn mode(&self) -> f32 {
        let mut best = 0;
        for (i, p) in self.mass.iter().enumerate() {
            if *p > self.mass[best] {
                best = i;
            }
        }
        self.bin_center(best)
    }

    /// The standard deviation, taking each bin's mass at its centre.
    pub fn std_dev(&self) -> f32 {
        let mean: f64 = self
            .mass
            .iter()
            .enumerate()
            .map(|(i, p)| p * f64::from(self.bin_center(i)))
            .sum();
        let var: f64 = self
            .mass
            .iter()
            .enumerate()
            .map(|(i, p)| p * (f64::from(self.bin_center(i)) - mean).powi(2))
            .sum();
        var.sqrt() as f32
    }

    /// The `q`-quantile (`q` clamped to [0, 1]), with mass spread uniformly inside each bin.
    pub fn quantile(&self, q: f32) -> f32 {
        let q = f64::from(q.clamp(0.0, 1.0));
        let mut below = 0.0;
        for (i, &p) in self.mass.iter().enumerate() {
            if p > 0.0 && below + p >= q {
                let inside = ((q - below) / p).clamp(0.0, 1.0) as f32;
                return self.min + (i as f32 + inside) * self.bin_width;
            }
            below += p;
        }
        self.min + self.mass.len() as f32 * self.bin_width
    }
}

/// The knobs of the fitting rule (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FitOptions {
    /// Mass left out on each side when taking the robust support, in [0, 0.5).
    /// The default is 0.02 (the 2 % and 98 % quantiles).
    pub tail: f32,
    /// Membership at the robust quantiles, in (0, 1). The default is 0.5.
    pub edge_membership: f32,
    /// Smallest half-width of any set, in the data's units (≥ 0; one bin is always the floor).
    /// The default is 0.
    pub min_half_width: f32,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            tail: 0.02,
            edge_membership: 0.5,
            min_half_width: 0.0,
        }
    }
}

impl FitOptions {
    fn validate(&self) -> Result<(), Error> {
        if !(0.0..0.5).contains(&self.tail) {
            return Err(invalid(format!(
                "tail must be in [0, 0.5), got {}",
                self.tail
            )));
        }
        if !(self.edge_membership > 0.0 && self.edge_membership < 1.0) {
            return Err(invalid(format!(
                "edge_membership must be in (0, 1), got {}",
                self.edge_membership
            )));
        }
        if !(self.min_half_width.is_finite() && self.min_half_width >= 0.0) {
            return Err(invalid(format!(
                "min_half_width must be finite and >= 0, got {}",
                self.min_half_width
            )));
        }
        Ok(())
    }
}

/// Which membership shape to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeKind {
    /// [`Triangular`] — the paper's choice (Fig. 3).
    #[default]
    Triangular,
    /// [`Trapezoidal`].
    Trapezoidal,
    /// [`Gaussian`].
    Gaussian,
}

impl ShapeKind {
    /// Parses `"triangular"`, `"trapezoidal"` or `"gaussian"` (ASCII case-insensitive).
    pub fn from_name(name: &str) -> Result<Self, Error> {
        match name.to_ascii_lowercase().as_str() {
            "triangular" => Ok(Self::Triangular),
            "trapezoidal" => Ok(Self::Trapezoidal),
            "gaussian" => Ok(Self::Gaussian),
            _ => Err(Error::InvalidParameters {
                shape: "shape name",
                reason: format!(
                    "unknown shape {name:?}; use \"triangular\", \"trapezoidal\" or \"gaussian\""
                ),
            }),
        }
    }

    /// Fits this shape to `hist` with the rule in the [module docs](self).
    pub fn fit(self, hist: &Histogram, options: &FitOptions) -> Result<Shape, Error> {
        match self {
            Self::Triangular => fit_triangular(hist, options).map(Shape::Triangular),
            Self::Trapezoidal => fit_trapezoidal(hist, options).map(Shape::Trapezoidal),
            Self::Gaussian => fit_gaussian(hist, options).map(Shape::Gaussian),
        }
    }
}

/// Peak, and the floored distances from it to the lower and upper robust quantiles.
fn robust_widths(hist: &Histogram, options: &FitOptions) -> Result<(f32, f32, f32), Error> {
    options.validate()?;
    let peak = hist.mean();
    let floor = options.min_half_width.max(hist.bin_width());
    let lo = hist.quantile(options.tail);
    let hi = hist.quantile(1.0 - options.tail);
    Ok((peak, (peak - lo).max(floor), (hi - peak).max(floor)))
}

/// Fits a [`Triangular`] set: peak at the mean, membership `edge_membership` at the robust
/// quantiles.
pub fn fit_triangular(hist: &Histogram, options: &FitOptions) -> Result<Triangular, Error> {
    let (peak, wl, wr) = robust_widths(hist, options)?;
    let k = 1.0 / (1.0 - options.edge_membership);
    Triangular::new(peak - wl * k, peak, peak + wr * k)
}

/// Fits a [`Trapezoidal`] set: plateau on the interquartile range (widened to contain the mean),
/// membership `edge_membership` at the robust quantiles.
pub fn fit_trapezoidal(hist: &Histogram, options: &FitOptions) -> Result<Trapezoidal, Error> {
    let (peak, wl, wr) = robust_widths(hist, options)?;
    let b = hist.quantile(0.25).min(peak);
    let c = hist.quantile(0.75).max(peak);
    let floor = options.min_half_width.max(hist.bin_width());
    let (lo, hi) = (peak - wl, peak + wr);
    let k = 1.0 / (1.0 - options.edge_membership);
    let a = b - ((b - lo).max(floor)) * k;
    let d = c + ((hi - c).max(floor)) * k;
    Trapezoidal::new(a, b, c, d)
}

/// Fits a [`Gaussian`] set: mean as centre, `σ` so that membership at the farther robust quantile
/// is `edge_membership`.
pub fn fit_gaussian(hist: &Histogram, options: &FitOptions) -> Result<Gaussian, Error> {
    let (peak, wl, wr) = robust_widths(hist, options)?;
    let sigma = wl.max(wr) / (-2.0 * options.edge_membership.ln()).sqrt();
    Gaussian::new(peak, sigma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::membership::Membership;

    fn uniform(lo: f32, hi: f32, n: usize) -> Vec<f32> {
        (0..n)
            .map(|i| lo + (hi - lo) * (i as f32 + 0.5) / n as f32)
            .collect()
    }

    #[test]
    fn quantiles_mean_mode() {
        let h = Histogram::from_samples(&uniform(10.0, 20.0, 10_000), 0.0, 100.0, 1000).unwrap();
        assert!((h.quantile(0.5) - 15.0).abs() < 0.05);
        assert!((h.quantile(0.02) - 10.2).abs() < 0.05);
        assert!((h.mean() - 15.0).abs() < 0.05);
        assert!((h.std_dev() - 10.0 / 12f32.sqrt()).abs() < 0.05);
        let s = [1.0, 2.0, 2.0, 3.0];
        let h = Histogram::from_samples(&s, 0.0, 4.0, 4).unwrap();
        assert_eq!(h.mode(), 2.5);
        assert!((h.mass().iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn triangle_is_half_at_the_robust_quantiles() {
        let h = Histogram::from_samples(&uniform(10.0, 20.0, 10_000), 0.0, 100.0, 1000).unwrap();
        let o = FitOptions::default();
        let t = fit_triangular(&h, &o).unwrap();
        assert!((t.peak() - 15.0).abs() < 0.05);
        assert!((t.membership(h.quantile(0.02)) - 0.5).abs() < 0.01);
        assert!((t.membership(h.quantile(0.98)) - 0.5).abs() < 0.01);
        let g = fit_gaussian(&h, &o).unwrap();
        assert!((g.membership(h.quantile(0.98)) - 0.5).abs() < 0.01);
        let z = fit_trapezoidal(&h, &o).unwrap();
        assert_eq!(z.membership(15.0), 1.0);
        assert!((z.membership(h.quantile(0.02)) - 0.5).abs() < 0.01);
    }

    #[test]
    fn outliers_do_not_widen_the_set() {
        let mut s = uniform(10.0, 20.0, 1000);
        s.extend([90.0; 5]);
        let h = Histogram::from_samples(&s, 0.0, 100.0, 1000).unwrap();
        let t = fit_triangular(&h, &FitOptions::default()).unwrap();
        assert!(t.right() < 30.0, "{t:?}");
    }

    #[test]
    fn constant_data_gives_a_usable_set() {
        let h = Histogram::from_samples(&[50.0; 100], 0.0, 100.0, 100).unwrap();
        let o = FitOptions {
            min_half_width: 2.0,
            ..FitOptions::default()
        };
        let t = fit_triangular(&h, &o).unwrap();
        assert!(t.right() - t.left() >= 7.9, "{t:?}");
        assert!(t.membership(50.5) > 0.8);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(Histogram::from_samples(&[], 0.0, 1.0, 10).is_err());
        assert!(Histogram::from_samples(&[f32::NAN], 0.0, 1.0, 10).is_err());
        assert!(Histogram::from_samples(&[0.5], 1.0, 1.0, 10).is_err());
        assert!(Histogram::from_samples(&[0.5], 0.0, 1.0, 0).is_err());
        assert!(Histogram::from_counts(0.0, 1.0, &[1.0, -1.0]).is_err());
        let h = Histogram::from_samples(&[0.5], 0.0, 1.0, 10).unwrap();
        let bad = FitOptions {
            edge_membership: 1.0,
            ..FitOptions::default()
        };
        assert!(fit_triangular(&h, &bad).is_err());
        assert!(ShapeKind::from_name("round").is_err());
        assert_eq!(
            ShapeKind::from_name("Gaussian").unwrap(),
            ShapeKind::Gaussian
        );
    }
}
