//! Fuzzy logic operators: t-norms (conjunction, implication), s-norms (disjunction,
//! aggregation) and hedges — fuzzylite's full set, with fuzzylite's names and formulas.

/// A t-norm: fuzzy `and`, and the implication that clips or scales an output term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum TNorm {
    /// `min(a, b)` (Zadeh; Mamdani's implication).
    Minimum,
    /// `a · b` (Larsen's implication).
    AlgebraicProduct,
    /// `max(0, a + b - 1)` (Łukasiewicz).
    BoundedDifference,
    /// `min(a, b)` if `max(a, b) = 1`, else 0.
    DrasticProduct,
    /// `ab / (2 - (a + b - ab))`.
    EinsteinProduct,
    /// `ab / (a + b - ab)` (0 if `a + b = 0`).
    HamacherProduct,
    /// `min(a, b)` if `a + b > 1`, else 0.
    NilpotentMinimum,
}

/// An s-norm: fuzzy `or`, and the aggregation that unites activated output terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SNorm {
    /// `max(a, b)` (Zadeh).
    Maximum,
    /// `a + b - ab` (probabilistic sum; fuzzylite's `AlgebraicSum`).
    AlgebraicSum,
    /// `min(1, a + b)`.
    BoundedSum,
    /// `max(a, b)` if `min(a, b) = 0`, else 1.
    DrasticSum,
    /// `(a + b) / (1 + ab)`.
    EinsteinSum,
    /// `(a + b - 2ab) / (1 - ab)` (1 if `ab = 1`).
    HamacherSum,
    /// `max(a, b)` if `a + b < 1`, else 1.
    NilpotentMaximum,
    /// `(a + b) / max(1, a + b)`.
    NormalizedSum,
    /// `a + b` (the aggregation of additive systems).
    UnboundedSum,
}

impl TNorm {
    /// Every t-norm, for parsers and tests.
    pub const ALL: [TNorm; 7] = [
        TNorm::Minimum,
        TNorm::AlgebraicProduct,
        TNorm::BoundedDifference,
        TNorm::DrasticProduct,
        TNorm::EinsteinProduct,
        TNorm::HamacherProduct,
        TNorm::NilpotentMinimum,
    ];

    /// `T(a, b)`.
    #[inline]
    pub fn compute(self, a: f64, b: f64) -> f64 {
        match self {
            TNorm::Minimum => py_min(a, b),
            TNorm::AlgebraicProduct => a * b,
            TNorm::BoundedDifference => py_max(0.0, a + b - 1.0),
            TNorm::DrasticProduct => {
                if py_max(a, b) == 1.0 {
                    py_min(a, b)
                } else {
                    0.0
                }
            }
            TNorm::EinsteinProduct => (a * b) / (2.0 - (a + b - a * b)),
            TNorm::HamacherProduct => {
                if a + b != 0.0 {
                    (a * b) / (a + b - a * b)
                } else {
                    0.0
                }
            }
            TNorm::NilpotentMinimum => {
                if a + b > 1.0 {
                    py_min(a, b)
                } else {
                    0.0
                }
            }
        }
    }

    /// fuzzylite's class name (as FLL writes it).
    pub fn name(self) -> &'static str {
        match self {
            TNorm::Minimum => "Minimum",
            TNorm::AlgebraicProduct => "AlgebraicProduct",
            TNorm::BoundedDifference => "BoundedDifference",
            TNorm::DrasticProduct => "DrasticProduct",
            TNorm::EinsteinProduct => "EinsteinProduct",
            TNorm::HamacherProduct => "HamacherProduct",
            TNorm::NilpotentMinimum => "NilpotentMinimum",
        }
    }

    /// The t-norm called `name` (fuzzylite's class name).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

impl SNorm {
    /// Every s-norm, for parsers and tests.
    pub const ALL: [SNorm; 9] = [
        SNorm::Maximum,
        SNorm::AlgebraicSum,
        SNorm::BoundedSum,
        SNorm::DrasticSum,
        SNorm::EinsteinSum,
        SNorm::HamacherSum,
        SNorm::NilpotentMaximum,
        SNorm::NormalizedSum,
        SNorm::UnboundedSum,
    ];

    /// `S(a, b)`.
    #[inline]
    pub fn compute(self, a: f64, b: f64) -> f64 {
        match self {
            SNorm::Maximum => py_max(a, b),
            SNorm::AlgebraicSum => a + b - (a * b),
            SNorm::BoundedSum => py_min(1.0, a + b),
            SNorm::DrasticSum => {
                if py_min(a, b) == 0.0 {
                    py_max(a, b)
                } else {
                    1.0
                }
            }
            SNorm::EinsteinSum => (a + b) / (1.0 + a * b),
            SNorm::HamacherSum => {
                if a * b != 1.0 {
                    (a + b - 2.0 * a * b) / (1.0 - a * b)
                } else {
                    1.0
                }
            }
            SNorm::NilpotentMaximum => {
                if a + b < 1.0 {
                    py_max(a, b)
                } else {
                    1.0
                }
            }
            SNorm::NormalizedSum => (a + b) / py_max(1.0, a + b),
            SNorm::UnboundedSum => a + b,
        }
    }

    /// fuzzylite's class name (as FLL writes it).
    pub fn name(self) -> &'static str {
        match self {
            SNorm::Maximum => "Maximum",
            SNorm::AlgebraicSum => "AlgebraicSum",
            SNorm::BoundedSum => "BoundedSum",
            SNorm::DrasticSum => "DrasticSum",
            SNorm::EinsteinSum => "EinsteinSum",
            SNorm::HamacherSum => "HamacherSum",
            SNorm::NilpotentMaximum => "NilpotentMaximum",
            SNorm::NormalizedSum => "NormalizedSum",
            SNorm::UnboundedSum => "UnboundedSum",
        }
    }

    /// The s-norm called `name` (fuzzylite's class name).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// Python's `min(a, b)`: `a` unless `b < a` (matters only for NaN).
#[inline]
fn py_min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// Python's `max(a, b)`: `a` unless `b > a`.
#[inline]
fn py_max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// A linguistic hedge, modifying a membership degree: `Error is very NL`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Hedge {
    /// Always 1 (`Error is any`; takes no term).
    Any,
    /// `1 - x`.
    Not,
    /// `2x²` below 0.5, `1 - 2(1 - x)²` above (contrast intensification).
    Extremely,
    /// `√(x/2)` below 0.5, `1 - √((1 - x)/2)` above.
    Seldom,
    /// `√x`.
    Somewhat,
    /// `x²`.
    Very,
}

impl Hedge {
    /// Every hedge.
    pub const ALL: [Hedge; 6] = [
        Hedge::Any,
        Hedge::Not,
        Hedge::Extremely,
        Hedge::Seldom,
        Hedge::Somewhat,
        Hedge::Very,
    ];

    /// The hedged degree.
    #[inline]
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Hedge::Any => 1.0,
            Hedge::Not => 1.0 - x,
            Hedge::Extremely => {
                if x <= 0.5 {
                    2.0 * x * x
                } else {
                    1.0 - 2.0 * (1.0 - x) * (1.0 - x)
                }
            }
            Hedge::Seldom => {
                if x <= 0.5 {
                    (0.5 * x).sqrt()
                } else {
                    1.0 - (0.5 * (1.0 - x)).sqrt()
                }
            }
            Hedge::Somewhat => x.sqrt(),
            Hedge::Very => x * x,
        }
    }

    /// The word in rules (`any`, `not`, `extremely`, `seldom`, `somewhat`, `very`).
    pub fn name(self) -> &'static str {
        match self {
            Hedge::Any => "any",
            Hedge::Not => "not",
            Hedge::Extremely => "extremely",
            Hedge::Seldom => "seldom",
            Hedge::Somewhat => "somewhat",
            Hedge::Very => "very",
        }
    }

    /// The hedge written `word`.
    pub fn from_name(word: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|h| h.name() == word)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norms_have_their_identities() {
        for t in TNorm::ALL {
            for a in [0.0, 0.3, 0.7, 1.0] {
                assert!((t.compute(a, 1.0) - a).abs() < 1e-12, "{t:?}");
                assert_eq!(TNorm::from_name(t.name()), Some(t));
            }
        }
        for s in SNorm::ALL {
            for a in [0.0, 0.3, 0.7, 1.0] {
                assert!((s.compute(a, 0.0) - a).abs() < 1e-12, "{s:?}");
                assert_eq!(SNorm::from_name(s.name()), Some(s));
            }
        }
    }

    #[test]
    fn hedges() {
        assert_eq!(Hedge::Very.apply(0.5), 0.25);
        assert_eq!(Hedge::Not.apply(0.25), 0.75);
        assert_eq!(Hedge::Any.apply(f64::NAN), 1.0);
        assert_eq!(Hedge::from_name("somewhat"), Some(Hedge::Somewhat));
    }
}
