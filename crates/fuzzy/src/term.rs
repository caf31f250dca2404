//! Linguistic terms: every membership-function type fuzzylite has, in `f64`.
//!
//! [`Term`] is the engine's term: a shape evaluated at a crisp value. The formulas are
//! fuzzylite's, line for line (including its `height` scaling and its conventions at the edges),
//! so an engine read from an FLL file gives fuzzylite's numbers. The `f32` shapes of
//! [`crate::membership`] are the colour tracker's; [`Term::from_shape`] converts.
//!
//! Three terms depend on the engine rather than only on `x`: [`Term::Constant`] (a Takagi–Sugeno
//! singleton), [`Term::Linear`] (a first-order Takagi–Sugeno output, `c·inputs + k`), and
//! [`Term::Function`] (a [`Formula`] of `x` and engine variables). They read the engine's current
//! values through [`Env`].

use crate::formula::{op_eq, Formula};
use crate::membership::Shape;

/// The engine's current variable values, for the terms that read them.
#[derive(Debug, Clone, Copy)]
pub struct Env<'a> {
    /// Input values, in the engine's input order.
    pub inputs: &'a [f64],
    /// Input values followed by output values (what a [`Formula`]'s variables index).
    pub values: &'a [f64],
}

impl Env<'_> {
    /// No engine: Linear terms see no inputs, formula variables are NaN.
    pub const EMPTY: Env<'static> = Env {
        inputs: &[],
        values: &[],
    };
}

/// A membership function (or Takagi–Sugeno output function).
///
/// Every shape but `Constant`, `Linear` and `Function` has a `height` (default 1) that scales it.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Term {
    /// Triangle with feet `left`, `right` and peak `top`. An infinite foot makes a shoulder.
    Triangle {
        /// Left foot.
        left: f64,
        /// Peak.
        top: f64,
        /// Right foot.
        right: f64,
        /// Height.
        height: f64,
    },
    /// Trapezoid with corners `a <= b <= c <= d`. An infinite outer corner makes a shoulder.
    Trapezoid {
        /// Bottom left.
        a: f64,
        /// Top left.
        b: f64,
        /// Top right.
        c: f64,
        /// Bottom right.
        d: f64,
        /// Height.
        height: f64,
    },
    /// `height` on `[start, end]`, 0 elsewhere.
    Rectangle {
        /// Start.
        start: f64,
        /// End.
        end: f64,
        /// Height.
        height: f64,
    },
    /// Piecewise-linear through the `(x, y)` points (sorted by x), constant beyond the ends.
    Discrete {
        /// The points.
        points: Vec<(f64, f64)>,
        /// Height.
        height: f64,
    },
    /// Generalised bell `1 / (1 + |(x - center) / width|^(2 slope))`.
    Bell {
        /// Centre.
        center: f64,
        /// Width.
        width: f64,
        /// Slope.
        slope: f64,
        /// Height.
        height: f64,
    },
    /// Raised cosine of total width `width` around `center`.
    Cosine {
        /// Centre.
        center: f64,
        /// Width.
        width: f64,
        /// Height.
        height: f64,
    },
    /// Gaussian `exp(-(x - mean)² / 2σ²)`.
    Gaussian {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sigma: f64,
        /// Height.
        height: f64,
    },
    /// Left half of one Gaussian, right half of another, 1 in between.
    GaussianProduct {
        /// Mean of the left Gaussian.
        mean_a: f64,
        /// Standard deviation of the left Gaussian.
        sigma_a: f64,
        /// Mean of the right Gaussian.
        mean_b: f64,
        /// Standard deviation of the right Gaussian.
        sigma_b: f64,
        /// Height.
        height: f64,
    },
    /// S-shape rising over `[a, b]` times Z-shape falling over `[c, d]`.
    PiShape {
        /// Bottom left.
        a: f64,
        /// Top left.
        b: f64,
        /// Top right.
        c: f64,
        /// Bottom right.
        d: f64,
        /// Height.
        height: f64,
    },
    /// `|sigmoid(rising, left) - sigmoid(falling, right)|`.
    SigmoidDifference {
        /// Inflection of the first sigmoid.
        left: f64,
        /// Slope of the first sigmoid.
        rising: f64,
        /// Slope of the second sigmoid.
        falling: f64,
        /// Inflection of the second sigmoid.
        right: f64,
        /// Height.
        height: f64,
    },
    /// `sigmoid(rising, left) · sigmoid(falling, right)`.
    SigmoidProduct {
        /// Inflection of the first sigmoid.
        left: f64,
        /// Slope of the first sigmoid.
        rising: f64,
        /// Slope of the second sigmoid.
        falling: f64,
        /// Inflection of the second sigmoid.
        right: f64,
        /// Height.
        height: f64,
    },
    /// `exp(-|10 / width · (x - center)|)`.
    Spike {
        /// Centre.
        center: f64,
        /// Width.
        width: f64,
        /// Height.
        height: f64,
    },
    /// 1 from `start` towards `direction` (±∞ or any value beyond `start`), 0 elsewhere.
    Binary {
        /// Edge.
        start: f64,
        /// Which side is 1: above `start` if `direction > start`.
        direction: f64,
        /// Height.
        height: f64,
    },
    /// Concave edge reaching 1 at `end`; increasing if `inflection <= end`.
    Concave {
        /// Inflection (membership 0.5).
        inflection: f64,
        /// End (membership 1).
        end: f64,
        /// Height.
        height: f64,
    },
    /// Quarter circle from 0 at `start` to 1 at `end` (either direction), 1 beyond `end`
    /// (fuzzylite 7's `Arc`).
    Arc {
        /// Start (membership 0).
        start: f64,
        /// End (membership 1).
        end: f64,
        /// Height.
        height: f64,
    },
    /// Half ellipse over `[start, end]` (either order), 1 at the middle (fuzzylite 7's
    /// `SemiEllipse`).
    SemiEllipse {
        /// One end (membership 0).
        start: f64,
        /// The other end (membership 0).
        end: f64,
        /// Height.
        height: f64,
    },
    /// Linear edge from 0 at `start` to 1 at `end` (either direction).
    Ramp {
        /// Start (membership 0).
        start: f64,
        /// End (membership 1).
        end: f64,
        /// Height.
        height: f64,
    },
    /// Logistic `1 / (1 + exp(-slope (x - inflection)))`.
    Sigmoid {
        /// Inflection (membership 0.5).
        inflection: f64,
        /// Slope; negative falls.
        slope: f64,
        /// Height.
        height: f64,
    },
    /// Smooth S-edge from 0 at `start` to 1 at `end`.
    SShape {
        /// Start.
        start: f64,
        /// End.
        end: f64,
        /// Height.
        height: f64,
    },
    /// Smooth Z-edge from 1 at `start` to 0 at `end`.
    ZShape {
        /// Start.
        start: f64,
        /// End.
        end: f64,
        /// Height.
        height: f64,
    },
    /// A Takagi–Sugeno singleton: always `value`.
    Constant {
        /// The value.
        value: f64,
    },
    /// First-order Takagi–Sugeno output `c₀ i₀ + c₁ i₁ + … (+ k)` over the engine's inputs.
    Linear {
        /// One coefficient per input, optionally followed by a constant.
        coefficients: Vec<f64>,
    },
    /// A formula of `x` and the engine's variables.
    Function(Formula),
}

fn scale(x: f64, from_min: f64, from_max: f64, to_min: f64, to_max: f64) -> f64 {
    (to_max - to_min) / (from_max - from_min) * (x - from_min) + to_min
}

impl Term {
    /// fuzzylite's name of the term type (`"Triangle"`, `"SShape"`, …), as FLL writes it.
    pub fn type_name(&self) -> &'static str {
        match self {
            Term::Triangle { .. } => "Triangle",
            Term::Trapezoid { .. } => "Trapezoid",
            Term::Rectangle { .. } => "Rectangle",
            Term::Discrete { .. } => "Discrete",
            Term::Bell { .. } => "Bell",
            Term::Cosine { .. } => "Cosine",
            Term::Gaussian { .. } => "Gaussian",
            Term::GaussianProduct { .. } => "GaussianProduct",
            Term::PiShape { .. } => "PiShape",
            Term::SigmoidDifference { .. } => "SigmoidDifference",
            Term::SigmoidProduct { .. } => "SigmoidProduct",
            Term::Spike { .. } => "Spike",
            Term::Binary { .. } => "Binary",
            Term::Concave { .. } => "Concave",
            Term::Ramp { .. } => "Ramp",
            Term::Arc { .. } => "Arc",
            Term::SemiEllipse { .. } => "SemiEllipse",
            Term::Sigmoid { .. } => "Sigmoid",
            Term::SShape { .. } => "SShape",
            Term::ZShape { .. } => "ZShape",
            Term::Constant { .. } => "Constant",
            Term::Linear { .. } => "Linear",
            Term::Function(_) => "Function",
        }
    }

    /// Triangle `left <= top <= right` of height 1.
    pub fn triangle(left: f64, top: f64, right: f64) -> Self {
        Term::Triangle {
            left,
            top,
            right,
            height: 1.0,
        }
    }
    /// Trapezoid `a <= b <= c <= d` of height 1.
    pub fn trapezoid(a: f64, b: f64, c: f64, d: f64) -> Self {
        Term::Trapezoid {
            a,
            b,
            c,
            d,
            height: 1.0,
        }
    }
    /// Gaussian of height 1.
    pub fn gaussian(mean: f64, sigma: f64) -> Self {
        Term::Gaussian {
            mean,
            sigma,
            height: 1.0,
        }
    }
    /// A Takagi–Sugeno singleton (the paper's centre of an output set).
    pub fn constant(value: f64) -> Self {
        Term::Constant { value }
    }

    /// The term of one of the colour tracker's `f32` shapes.
    pub fn from_shape(shape: &Shape) -> Self {
        match shape {
            Shape::Triangular(t) => {
                Term::triangle(t.left().into(), t.peak().into(), t.right().into())
            }
            Shape::Trapezoidal(t) => {
                let (a, b, c, d) = t.corners();
                Term::trapezoid(a.into(), b.into(), c.into(), d.into())
            }
            Shape::Gaussian(g) => Term::gaussian(g.mean().into(), g.sigma().into()),
        }
    }

    /// Parameters as fuzzylite lists them (height last, only if it is not 1).
    pub fn parameters(&self) -> Vec<f64> {
        let with_height = |mut v: Vec<f64>, h: f64| {
            if h != 1.0 {
                v.push(h);
            }
            v
        };
        match self {
            Term::Triangle {
                left,
                top,
                right,
                height,
            } => with_height(vec![*left, *top, *right], *height),
            Term::Trapezoid { a, b, c, d, height } | Term::PiShape { a, b, c, d, height } => {
                with_height(vec![*a, *b, *c, *d], *height)
            }
            Term::Rectangle { start, end, height }
            | Term::Ramp { start, end, height }
            | Term::Arc { start, end, height }
            | Term::SemiEllipse { start, end, height }
            | Term::SShape { start, end, height }
            | Term::ZShape { start, end, height } => with_height(vec![*start, *end], *height),
            Term::Discrete { points, height } => {
                with_height(points.iter().flat_map(|&(x, y)| [x, y]).collect(), *height)
            }
            Term::Bell {
                center,
                width,
                slope,
                height,
            } => with_height(vec![*center, *width, *slope], *height),
            Term::Cosine {
                center,
                width,
                height,
            }
            | Term::Spike {
                center,
                width,
                height,
            } => with_height(vec![*center, *width], *height),
            Term::Gaussian {
                mean,
                sigma,
                height,
            } => with_height(vec![*mean, *sigma], *height),
            Term::GaussianProduct {
                mean_a,
                sigma_a,
                mean_b,
                sigma_b,
                height,
            } => with_height(vec![*mean_a, *sigma_a, *mean_b, *sigma_b], *height),
            Term::SigmoidDifference {
                left,
                rising,
                falling,
                right,
                height,
            }
            | Term::SigmoidProduct {
                left,
                rising,
                falling,
                right,
                height,
            } => with_height(vec![*left, *rising, *falling, *right], *height),
            Term::Binary {
                start,
                direction,
                height,
            } => with_height(vec![*start, *direction], *height),
            Term::Concave {
                inflection,
                end,
                height,
            } => with_height(vec![*inflection, *end], *height),
            Term::Sigmoid {
                inflection,
                slope,
                height,
            } => with_height(vec![*inflection, *slope], *height),
            Term::Constant { value } => vec![*value],
            Term::Linear { coefficients } => coefficients.clone(),
            Term::Function(_) => Vec::new(),
        }
    }

    /// Builds a term from fuzzylite's type name and parameter list (height optional, last).
    pub fn from_parameters(type_name: &str, p: &[f64]) -> Result<Self, String> {
        let n = |k: usize| -> Result<f64, String> {
            match p.len() {
                l if l == k => Ok(1.0),
                l if l == k + 1 => Ok(p[k]),
                l => Err(format!(
                    "{type_name} takes {k} parameters (plus an optional height), got {l}"
                )),
            }
        };
        let t = match type_name {
            "Triangle" => Term::Triangle {
                height: n(3)?,
                left: p[0],
                top: p[1],
                right: p[2],
            },
            "Trapezoid" => Term::Trapezoid {
                height: n(4)?,
                a: p[0],
                b: p[1],
                c: p[2],
                d: p[3],
            },
            "Rectangle" => Term::Rectangle {
                height: n(2)?,
                start: p[0],
                end: p[1],
            },
            "Discrete" => {
                let (pairs, height) = if p.len().is_multiple_of(2) {
                    (p, 1.0)
                } else {
                    (&p[..p.len() - 1], p[p.len() - 1])
                };
                if pairs.is_empty() {
                    return Err("Discrete needs at least one (x, y) pair".into());
                }
                let mut points: Vec<(f64, f64)> = pairs.chunks(2).map(|c| (c[0], c[1])).collect();
                if points.windows(2).any(|w| w[0].0 > w[1].0) {
                    points.sort_by(|a, b| a.0.total_cmp(&b.0));
                }
                Term::Discrete { points, height }
            }
            "Bell" => Term::Bell {
                height: n(3)?,
                center: p[0],
                width: p[1],
                slope: p[2],
            },
            "Cosine" => Term::Cosine {
                height: n(2)?,
                center: p[0],
                width: p[1],
            },
            "Gaussian" => Term::Gaussian {
                height: n(2)?,
                mean: p[0],
                sigma: p[1],
            },
            "GaussianProduct" => Term::GaussianProduct {
                height: n(4)?,
                mean_a: p[0],
                sigma_a: p[1],
                mean_b: p[2],
                sigma_b: p[3],
            },
            "PiShape" => Term::PiShape {
                height: n(4)?,
                a: p[0],
                b: p[1],
                c: p[2],
                d: p[3],
            },
            "SigmoidDifference" => Term::SigmoidDifference {
                height: n(4)?,
                left: p[0],
                rising: p[1],
                falling: p[2],
                right: p[3],
            },
            "SigmoidProduct" => Term::SigmoidProduct {
                height: n(4)?,
                left: p[0],
                rising: p[1],
                falling: p[2],
                right: p[3],
            },
            "Spike" => Term::Spike {
                height: n(2)?,
                center: p[0],
                width: p[1],
            },
            "Binary" => Term::Binary {
                height: n(2)?,
                start: p[0],
                direction: p[1],
            },
            "Concave" => Term::Concave {
                height: n(2)?,
                inflection: p[0],
                end: p[1],
            },
            "Ramp" => Term::Ramp {
                height: n(2)?,
                start: p[0],
                end: p[1],
            },
            "Arc" => Term::Arc {
                height: n(2)?,
                start: p[0],
                end: p[1],
            },
            "SemiEllipse" => Term::SemiEllipse {
                height: n(2)?,
                start: p[0],
                end: p[1],
            },
            "Sigmoid" => Term::Sigmoid {
                height: n(2)?,
                inflection: p[0],
                slope: p[1],
            },
            "SShape" => Term::SShape {
                height: n(2)?,
                start: p[0],
                end: p[1],
            },
            "ZShape" => Term::ZShape {
                height: n(2)?,
                start: p[0],
                end: p[1],
            },
            "Constant" => {
                if p.len() != 1 {
                    return Err(format!("Constant takes 1 parameter, got {}", p.len()));
                }
                Term::Constant { value: p[0] }
            }
            "Linear" => Term::Linear {
                coefficients: p.to_vec(),
            },
            other => return Err(format!("unknown term type '{other}'")),
        };
        t.validate()?;
        Ok(t)
    }

    /// Checks parameter order (triangle feet around the peak, trapezoid corners in order) and
    /// finiteness where fuzzylite's formulas would divide by zero or produce NaN.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |name: &str, v: &[f64]| {
            if v.iter().any(|x| x.is_nan()) {
                Err(format!("{name} parameters must not be NaN, got {v:?}"))
            } else {
                Ok(())
            }
        };
        finite(self.type_name(), &self.parameters())?;
        match self {
            Term::Triangle {
                left, top, right, ..
            } if !(left <= top && top <= right) => Err(format!(
                "Triangle needs left <= top <= right, got {left} {top} {right}"
            )),
            Term::Trapezoid { a, b, c, d, .. } | Term::PiShape { a, b, c, d, .. }
                if !(a <= b && b <= c && c <= d) =>
            {
                Err(format!(
                    "{} needs a <= b <= c <= d, got {a} {b} {c} {d}",
                    self.type_name()
                ))
            }
            Term::Discrete { points, .. } if points.windows(2).any(|w| w[0].0 > w[1].0) => {
                Err("Discrete points must be sorted by x".into())
            }
            Term::Gaussian { sigma, .. } if *sigma == 0.0 => {
                Err("Gaussian needs a non-zero standard deviation".into())
            }
            Term::Bell { width, .. } | Term::Cosine { width, .. } | Term::Spike { width, .. }
                if *width == 0.0 =>
            {
                Err(format!("{} needs a non-zero width", self.type_name()))
            }
            _ => Ok(()),
        }
    }

    /// True for the terms whose value depends on the engine (Constant, Linear, Function): the
    /// Takagi–Sugeno outputs of fuzzylite's weighted defuzzifiers.
    pub fn is_takagi_sugeno(&self) -> bool {
        matches!(
            self,
            Term::Constant { .. } | Term::Linear { .. } | Term::Function(_)
        )
    }

    /// True if the membership depends only on `x` (so it can be tabulated once).
    pub fn is_static(&self) -> bool {
        !matches!(self, Term::Linear { .. } | Term::Function(_))
    }

    /// Membership of `x` for shapes that need no engine (Linear sees no inputs, formula
    /// variables are NaN).
    pub fn membership_at(&self, x: f64) -> f64 {
        self.membership(x, &Env::EMPTY)
    }

    /// Membership of `x` (fuzzylite's formulas; NaN maps to NaN, as fuzzylite).
    #[inline]
    pub fn membership(&self, x: f64, env: &Env<'_>) -> f64 {
        match *self {
            Term::Triangle {
                left,
                top,
                right,
                height,
            } => {
                if x.is_nan() {
                    f64::NAN
                } else if x < left || x > right {
                    0.0
                } else if x < top {
                    if left == f64::NEG_INFINITY {
                        height
                    } else {
                        height * (x - left) / (top - left)
                    }
                } else if x == top || right == f64::INFINITY {
                    height
                } else {
                    height * (right - x) / (right - top)
                }
            }
            Term::Trapezoid { a, b, c, d, height } => {
                if x.is_nan() {
                    f64::NAN
                } else if x < a || x > d {
                    0.0
                } else if x < b {
                    if a == f64::NEG_INFINITY {
                        height
                    } else {
                        height * (x - a) / (b - a)
                    }
                } else if x <= c || d == f64::INFINITY {
                    height
                } else {
                    height * (d - x) / (d - c)
                }
            }
            Term::Rectangle { start, end, height } => {
                if x.is_nan() {
                    f64::NAN
                } else if start <= x && x <= end {
                    height
                } else {
                    0.0
                }
            }
            Term::Discrete { ref points, height } => discrete(points, height, x),
            Term::Bell {
                center,
                width,
                slope,
                height,
            } => height * (1.0 / (1.0 + ((x - center) / width).abs().powf(2.0 * slope))),
            Term::Cosine {
                center,
                width,
                height,
            } => {
                if x.is_nan() {
                    f64::NAN
                } else if x < center - 0.5 * width || x > center + 0.5 * width {
                    0.0
                } else {
                    height * 0.5 * (1.0 + (2.0 / width * std::f64::consts::PI * (x - center)).cos())
                }
            }
            Term::Gaussian {
                mean,
                sigma,
                height,
            } => height * ((-(x - mean) * (x - mean)) / (2.0 * sigma * sigma)).exp(),
            Term::GaussianProduct {
                mean_a,
                sigma_a,
                mean_b,
                sigma_b,
                height,
            } => {
                if x.is_nan() {
                    return f64::NAN;
                }
                let a = if x < mean_a {
                    ((-(x - mean_a) * (x - mean_a)) / (2.0 * sigma_a * sigma_a)).exp()
                } else {
                    1.0
                };
                let b = if x > mean_b {
                    ((-(x - mean_b) * (x - mean_b)) / (2.0 * sigma_b * sigma_b)).exp()
                } else {
                    1.0
                };
                height * a * b
            }
            Term::PiShape { a, b, c, d, height } => {
                if x.is_nan() {
                    return f64::NAN;
                }
                let s = if x <= a {
                    0.0
                } else if x <= 0.5 * (a + b) {
                    2.0 * ((x - a) / (b - a)).powi(2)
                } else if x < b {
                    1.0 - 2.0 * ((x - b) / (b - a)).powi(2)
                } else {
                    1.0
                };
                let z = if x <= c {
                    1.0
                } else if x <= 0.5 * (c + d) {
                    1.0 - 2.0 * ((x - c) / (d - c)).powi(2)
                } else if x < d {
                    2.0 * ((x - d) / (d - c)).powi(2)
                } else {
                    0.0
                };
                height * s * z
            }
            Term::SigmoidDifference {
                left,
                rising,
                falling,
                right,
                height,
            } => {
                let a = 1.0 / (1.0 + (-rising * (x - left)).exp());
                let b = 1.0 / (1.0 + (-falling * (x - right)).exp());
                height * (a - b).abs()
            }
            Term::SigmoidProduct {
                left,
                rising,
                falling,
                right,
                height,
            } => {
                let a = 1.0 + (-rising * (x - left)).exp();
                let b = 1.0 + (-falling * (x - right)).exp();
                height * 1.0 / (a * b)
            }
            Term::Spike {
                center,
                width,
                height,
            } => height * (-(10.0 / width * (x - center)).abs()).exp(),
            Term::Binary {
                start,
                direction,
                height,
            } => {
                if x.is_nan() {
                    f64::NAN
                } else if (direction > start && x >= start) || (direction < start && x <= start) {
                    height
                } else {
                    0.0
                }
            }
            Term::Concave {
                inflection,
                end,
                height,
            } => {
                if x.is_nan() {
                    f64::NAN
                } else if inflection <= end {
                    if x < end {
                        height * (end - inflection) / (2.0 * end - inflection - x)
                    } else {
                        height
                    }
                } else if x > end {
                    height * (inflection - end) / (inflection - 2.0 * end + x)
                } else {
                    height
                }
            }
            Term::Arc { start, end, height } => {
                // a quarter circle of radius |end - start| centred at (end, 0)
                let r = end - start;
                if x.is_nan() {
                    f64::NAN
                } else if (start < end && start <= x && x <= end)
                    || (start > end && end <= x && x <= start)
                {
                    height * (r * r - (x - end) * (x - end)).sqrt() / r.abs()
                } else if (start < end && x > end) || (start > end && x < end) {
                    height
                } else {
                    0.0
                }
            }
            Term::SemiEllipse { start, end, height } => {
                let (s, e) = (start.min(end), start.max(end));
                let r = (e - s) / 2.0;
                let c = s + r;
                if x.is_nan() {
                    f64::NAN
                } else if s <= x && x <= e {
                    height * (r * r - (x - c) * (x - c)).sqrt() / r
                } else {
                    0.0
                }
            }
            Term::Ramp { start, end, height } => {
                if x.is_nan() {
                    f64::NAN
                } else if start == end {
                    0.0
                } else if start < end {
                    if x <= start {
                        0.0
                    } else if x >= end {
                        height
                    } else {
                        height * (x - start) / (end - start)
                    }
                } else if x >= start {
                    0.0
                } else if x <= end {
                    height
                } else {
                    height * (start - x) / (start - end)
                }
            }
            Term::Sigmoid {
                inflection,
                slope,
                height,
            } => height * 1.0 / (1.0 + (-slope * (x - inflection)).exp()),
            Term::SShape { start, end, height } => {
                if x.is_nan() {
                    f64::NAN
                } else if x <= start {
                    0.0
                } else if x <= 0.5 * (start + end) {
                    height * 2.0 * ((x - start) / (end - start)).powi(2)
                } else if x < end {
                    height * (1.0 - 2.0 * ((x - end) / (end - start)).powi(2))
                } else {
                    height
                }
            }
            Term::ZShape { start, end, height } => {
                if x.is_nan() {
                    f64::NAN
                } else if x <= start {
                    height
                } else if x <= 0.5 * (start + end) {
                    height * (1.0 - 2.0 * ((x - start) / (end - start)).powi(2))
                } else if x < end {
                    height * 2.0 * ((x - end) / (end - start)).powi(2)
                } else {
                    0.0
                }
            }
            Term::Constant { value } => value,
            Term::Linear { ref coefficients } => {
                let inputs = env.inputs;
                let mut result = 0.0;
                for (c, v) in coefficients.iter().zip(inputs) {
                    result += c * v;
                }
                if coefficients.len() > inputs.len() {
                    result += coefficients[inputs.len()];
                }
                result
            }
            Term::Function(ref f) => f.evaluate(x, env.values),
        }
    }

    /// fuzzylite's Tsukamoto value: the `x` at which a monotonic term (Arc, Concave, Ramp,
    /// Sigmoid, SShape, ZShape) reaches `degree`, by fuzzylite 7's inverses (its reference
    /// dataset `tsukamoto/tsukamoto.fld` tells them apart from the pre-2024 forms). Other terms
    /// have no Tsukamoto value in fuzzylite (an error there); here it is their membership at
    /// `degree`, NaN for Discrete.
    pub fn tsukamoto(&self, degree: f64, env: &Env<'_>) -> f64 {
        let y = degree;
        match *self {
            Term::Ramp { start, end, height } => {
                if y.is_nan() {
                    f64::NAN
                } else {
                    scale(y, 0.0, height, start, end)
                }
            }
            Term::Arc { start, end, height } => {
                let r = end - start;
                let sign = if start < end { -1.0 } else { 1.0 };
                end + sign * (r * r - (y * r / height) * (y * r / height)).sqrt()
            }
            Term::Concave {
                inflection,
                end,
                height,
            } => height * (inflection - end) / y + 2.0 * end - inflection,
            Term::Sigmoid {
                inflection,
                slope,
                height,
            } => inflection + (height / y - 1.0).ln() / -slope,
            Term::SShape { start, end, height } => {
                if y <= height / 2.0 {
                    start + (end - start) * (y / (2.0 * height)).sqrt()
                } else {
                    end - (end - start) * ((height - y) / (2.0 * height)).sqrt()
                }
            }
            Term::ZShape { start, end, height } => {
                if y <= height / 2.0 {
                    end - (end - start) * (y / (2.0 * height)).sqrt()
                } else {
                    start + (end - start) * ((height - y) / (2.0 * height)).sqrt()
                }
            }
            Term::Discrete { .. } => f64::NAN,
            _ => self.membership(y, env),
        }
    }

    /// The interval outside which the membership is 0, if the shape has one (triangle,
    /// trapezoid, rectangle, cosine, π-shape, discrete with zero ends); `None` for shapes with
    /// unbounded support.
    pub fn support(&self) -> Option<(f64, f64)> {
        match *self {
            Term::Triangle { left, right, .. } => Some((left, right)),
            Term::Trapezoid { a, d, .. } | Term::PiShape { a, d, .. } => Some((a, d)),
            Term::Rectangle { start, end, .. } => Some((start, end)),
            Term::SemiEllipse { start, end, .. } => Some((start.min(end), start.max(end))),
            Term::Cosine { center, width, .. } => {
                Some((center - 0.5 * width.abs(), center + 0.5 * width.abs()))
            }
            Term::Discrete { ref points, .. } => {
                let first = points.first()?;
                let last = points.last()?;
                if first.1 != 0.0 || last.1 != 0.0 {
                    return None;
                }
                let lo = points.iter().find(|p| p.1 != 0.0).map(|p| p.0)?;
                let hi = points.iter().rev().find(|p| p.1 != 0.0).map(|p| p.0)?;
                Some((lo, hi))
            }
            _ => None,
        }
    }

    /// A representative centre (peak, plateau middle, mean, or the value for a Constant), used
    /// by plots and the `.fis` writer's notes; NaN for Linear and Function.
    pub fn center(&self) -> f64 {
        match *self {
            Term::Triangle { top, .. } => top,
            Term::Trapezoid { b, c, .. } | Term::PiShape { b, c, .. } => 0.5 * (b + c),
            Term::Rectangle { start, end, .. } => 0.5 * (start + end),
            Term::Bell { center, .. }
            | Term::Cosine { center, .. }
            | Term::Spike { center, .. } => center,
            Term::Gaussian { mean, .. } => mean,
            Term::GaussianProduct { mean_a, mean_b, .. } => 0.5 * (mean_a + mean_b),
            Term::SigmoidDifference { left, right, .. }
            | Term::SigmoidProduct { left, right, .. } => 0.5 * (left + right),
            Term::Binary { start, .. } => start,
            Term::Concave { end, .. }
            | Term::Ramp { end, .. }
            | Term::Arc { end, .. }
            | Term::SShape { end, .. } => end,
            Term::SemiEllipse { start, end, .. } => 0.5 * (start + end),
            Term::ZShape { start, .. } => start,
            Term::Sigmoid { inflection, .. } => inflection,
            Term::Discrete { ref points, .. } => {
                points
                    .iter()
                    .fold((f64::NAN, f64::NEG_INFINITY), |(bx, by), &(x, y)| {
                        if y > by {
                            (x, y)
                        } else {
                            (bx, by)
                        }
                    })
                    .0
            }
            Term::Constant { value } => value,
            Term::Linear { .. } | Term::Function(_) => f64::NAN,
        }
    }

    /// The term stretched by `gain` about 0 along its universe: `scaled(g).membership(g·x)` is
    /// `membership(x)` (positions and widths × g, slopes ÷ g), and a Constant or Linear output
    /// term's value is multiplied by `g`. This is what scaling a variable's range by a gain
    /// does to its terms (the paper's database adaptation).
    ///
    /// # Errors
    /// A message for a negative, NaN or infinite gain, a Function term (a formula cannot be
    /// rescaled), and a zero gain on a shape with a slope (it would become a step of NaNs).
    ///
    /// ```
    /// use fuzzy::Term;
    /// let t = Term::triangle(-1.0, 0.0, 2.0).scaled(3.0).unwrap();
    /// assert_eq!(t, Term::triangle(-3.0, 0.0, 6.0));
    /// assert_eq!(t.membership_at(3.0), Term::triangle(-1.0, 0.0, 2.0).membership_at(1.0));
    /// assert!(Term::gaussian(0.0, 1.0).scaled(-1.0).is_err());
    /// ```
    pub fn scaled(&self, gain: f64) -> Result<Term, String> {
        if !(gain.is_finite() && gain >= 0.0) {
            return Err(format!("a gain must be finite and >= 0, got {gain}"));
        }
        let g = gain;
        let slope = |s: f64| -> Result<f64, String> {
            if g == 0.0 {
                Err(format!(
                    "{} cannot be scaled by a zero gain",
                    self.type_name()
                ))
            } else {
                Ok(s / g)
            }
        };
        let mut t = self.clone();
        match &mut t {
            Term::Triangle {
                left, top, right, ..
            } => {
                *left *= g;
                *top *= g;
                *right *= g;
            }
            Term::Trapezoid { a, b, c, d, .. } | Term::PiShape { a, b, c, d, .. } => {
                *a *= g;
                *b *= g;
                *c *= g;
                *d *= g;
            }
            Term::Rectangle { start, end, .. }
            | Term::Ramp { start, end, .. }
            | Term::Arc { start, end, .. }
            | Term::SemiEllipse { start, end, .. }
            | Term::SShape { start, end, .. }
            | Term::ZShape { start, end, .. } => {
                *start *= g;
                *end *= g;
            }
            Term::Discrete { points, .. } => {
                for p in points {
                    p.0 *= g;
                }
            }
            Term::Bell { center, width, .. }
            | Term::Cosine { center, width, .. }
            | Term::Spike { center, width, .. } => {
                *center *= g;
                *width *= g;
            }
            Term::Gaussian { mean, sigma, .. } => {
                *mean *= g;
                *sigma *= g;
            }
            Term::GaussianProduct {
                mean_a,
                sigma_a,
                mean_b,
                sigma_b,
                ..
            } => {
                *mean_a *= g;
                *sigma_a *= g;
                *mean_b *= g;
                *sigma_b *= g;
            }
            Term::SigmoidDifference {
                left,
                rising,
                falling,
                right,
                ..
            }
            | Term::SigmoidProduct {
                left,
                rising,
                falling,
                right,
                ..
            } => {
                *left *= g;
                *right *= g;
                *rising = slope(*rising)?;
                *falling = slope(*falling)?;
            }
            Term::Binary {
                start, direction, ..
            } => {
                *start *= g;
                // ±∞ says only which side is 1; ∞ × 0 would be NaN
                if direction.is_finite() {
                    *direction *= g;
                }
            }
            Term::Concave {
                inflection, end, ..
            } => {
                if g == 0.0 {
                    return Err("Concave cannot be scaled by a zero gain".into());
                }
                *inflection *= g;
                *end *= g;
            }
            Term::Sigmoid {
                inflection,
                slope: s,
                ..
            } => {
                *inflection *= g;
                *s = slope(*s)?;
            }
            Term::Constant { value } => *value *= g,
            Term::Linear { coefficients } => {
                for c in coefficients {
                    *c *= g;
                }
            }
            Term::Function(_) => return Err("a Function term cannot be scaled".into()),
        }
        Ok(t)
    }
}

fn discrete(points: &[(f64, f64)], height: f64, x: f64) -> f64 {
    if x.is_nan() || points.is_empty() {
        return f64::NAN;
    }
    let first = points[0];
    let last = points[points.len() - 1];
    if x <= first.0 {
        return height * first.1;
    }
    if x >= last.0 {
        return height * last.1;
    }
    // fuzzylite: bisect.bisect(xy, (x, -inf)) -> first index whose point is > (x, -inf)
    let index = points.partition_point(|p| p.0 < x);
    let upper = points[index];
    if op_eq(x, upper.0) {
        return height * upper.1;
    }
    let lower = points[index.max(1) - 1];
    height * scale(x, lower.0, upper.0, lower.1, upper.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_agree_with_fuzzylite_formulas() {
        let t = Term::triangle(0.0, 1.0, 3.0);
        assert_eq!(t.membership_at(0.5), 0.5);
        assert_eq!(t.membership_at(2.0), 0.5);
        assert_eq!(t.membership_at(4.0), 0.0);
        let r = Term::from_parameters("Ramp", &[1.0, 0.0]).unwrap();
        assert_eq!(r.membership_at(0.25), 0.75);
        let d = Term::from_parameters("Discrete", &[0.0, 0.0, 1.0, 1.0, 2.0, 0.0]).unwrap();
        assert_eq!(d.membership_at(0.5), 0.5);
        assert_eq!(d.membership_at(1.0), 1.0);
        let s = Term::from_parameters("SShape", &[0.0, 1.0]).unwrap();
        assert_eq!(s.membership_at(0.5), 0.5);
        let h = Term::from_parameters("Triangle", &[0.0, 1.0, 2.0, 0.5]).unwrap();
        assert_eq!(h.membership_at(1.0), 0.5);
        assert_eq!(h.parameters(), vec![0.0, 1.0, 2.0, 0.5]);
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(Term::from_parameters("Triangle", &[2.0, 1.0, 3.0]).is_err());
        assert!(Term::from_parameters("Triangle", &[1.0]).is_err());
        assert!(Term::from_parameters("Gaussian", &[0.0, 0.0]).is_err());
        assert!(Term::from_parameters("Nope", &[]).is_err());
        assert!(Term::from_parameters("Bell", &[0.0, f64::NAN, 1.0]).is_err());
    }

    #[test]
    fn tsukamoto_inverts_ramps() {
        let r = Term::from_parameters("Ramp", &[0.0, 10.0]).unwrap();
        assert_eq!(r.tsukamoto(0.3, &Env::EMPTY), 3.0);
    }
}
