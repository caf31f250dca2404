//! Linguistic variables, defuzzifiers and rule blocks: the plain data an [`Engine`] is built from.
//!
//! Everything here is a public-field struct with a by-value builder, so an engine can be written
//! in code, read from FLL or `.fis`, edited (a GA changing a term, a BIOFAM cell) and rebuilt.
//!
//! [`Engine`]: crate::Engine

use crate::norm::{SNorm, TNorm};
use crate::term::Term;

/// A term with its name, as a variable holds it (`NL`, `ZE`, …).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedTerm {
    /// The linguistic label.
    pub name: String,
    /// Its membership function.
    pub term: Term,
}

/// An input linguistic variable (`Error`, `Velocity`).
#[derive(Debug, Clone, PartialEq)]
pub struct InputVariable {
    /// Name used in rules.
    pub name: String,
    /// Free text.
    pub description: String,
    /// A disabled input makes every proposition about it 0.
    pub enabled: bool,
    /// Lower end of the universe of discourse.
    pub minimum: f64,
    /// Upper end of the universe of discourse.
    pub maximum: f64,
    /// Clamp input values into `[minimum, maximum]` before fuzzifying. The default is `false`
    /// (fuzzylite's).
    pub lock_range: bool,
    /// The terms, in order.
    pub terms: Vec<NamedTerm>,
}

impl InputVariable {
    /// An enabled input over `[minimum, maximum]` with no terms.
    pub fn new(name: impl Into<String>, minimum: f64, maximum: f64) -> Self {
        Self {
            name: name.into(),
            description: String::new(),
            enabled: true,
            minimum,
            maximum,
            lock_range: false,
            terms: Vec::new(),
        }
    }
    /// Adds a term.
    pub fn term(mut self, name: impl Into<String>, term: Term) -> Self {
        self.terms.push(NamedTerm {
            name: name.into(),
            term,
        });
        self
    }
    /// Sets `lock_range`.
    pub fn lock_range(mut self, lock: bool) -> Self {
        self.lock_range = lock;
        self
    }
    /// Index of the term called `name`.
    pub fn term_index(&self, name: &str) -> Option<usize> {
        self.terms.iter().position(|t| t.name == name)
    }
}

/// How the weighted defuzzifiers read an activated term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WeightedKind {
    /// Takagi–Sugeno if the first activated term is Constant, Linear or Function, else Tsukamoto
    /// (fuzzylite's rule).
    Automatic,
    /// `z = term(w)`: the term's value (a Constant's value, a Linear's combination).
    TakagiSugeno,
    /// `z = term⁻¹(w)`: the point where a monotonic term reaches the activation degree.
    Tsukamoto,
}

impl WeightedKind {
    /// fuzzylite's name.
    pub fn name(self) -> &'static str {
        match self {
            WeightedKind::Automatic => "Automatic",
            WeightedKind::TakagiSugeno => "TakagiSugeno",
            WeightedKind::Tsukamoto => "Tsukamoto",
        }
    }
}

/// Turns an output's fuzzy set into a crisp value.
///
/// The integral defuzzifiers sample the aggregated set at `resolution` midpoints
/// `minimum + (i + ½)·(maximum − minimum)/resolution`, exactly as fuzzylite does. The weighted
/// ones combine each fired rule's activation `wᵢ` with its term's value `zᵢ`:
/// **[`Defuzzifier::WeightedAverage`] over [`Term::Constant`] output terms is the paper's
/// centre-of-average (COA) defuzzifier** (§4.3: singleton fuzzifier, COA), `Σ wᵢ zᵢ / Σ wᵢ` with
/// `zᵢ` the centre of rule i's output set.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Defuzzifier {
    /// Centre of gravity `Σ x μ(x) / Σ μ(x)`.
    Centroid {
        /// Number of samples ([`Defuzzifier::DEFAULT_RESOLUTION`] when FLL names none).
        resolution: usize,
    },
    /// The `x` that splits the area in half.
    Bisector {
        /// Number of samples.
        resolution: usize,
    },
    /// Smallest `x` of maximal membership.
    SmallestOfMaximum {
        /// Number of samples.
        resolution: usize,
    },
    /// Mean of the first plateau of maximal membership.
    MeanOfMaximum {
        /// Number of samples.
        resolution: usize,
    },
    /// Largest `x` of maximal membership.
    LargestOfMaximum {
        /// Number of samples.
        resolution: usize,
    },
    /// `Σ wᵢ zᵢ / Σ wᵢ` — with Constant terms, the paper's centre-of-average.
    WeightedAverage(WeightedKind),
    /// `Σ wᵢ zᵢ`.
    WeightedSum(WeightedKind),
}

impl Defuzzifier {
    /// The paper's centre-of-average: a weighted average of the fired rules' output centres
    /// (use it with [`Term::Constant`] output terms).
    pub const CENTER_OF_AVERAGE: Defuzzifier =
        Defuzzifier::WeightedAverage(WeightedKind::TakagiSugeno);

    /// The resolution of an integral defuzzifier that names none: fuzzylite 7's (and
    /// pyfuzzylite 8's) 1000 midpoints — its reference datasets need it (at 100 the centroid of
    /// a ramp is off by 1.6e-5).
    pub const DEFAULT_RESOLUTION: usize = 1000;

    /// fuzzylite's class name.
    pub fn name(&self) -> &'static str {
        match self {
            Defuzzifier::Centroid { .. } => "Centroid",
            Defuzzifier::Bisector { .. } => "Bisector",
            Defuzzifier::SmallestOfMaximum { .. } => "SmallestOfMaximum",
            Defuzzifier::MeanOfMaximum { .. } => "MeanOfMaximum",
            Defuzzifier::LargestOfMaximum { .. } => "LargestOfMaximum",
            Defuzzifier::WeightedAverage(_) => "WeightedAverage",
            Defuzzifier::WeightedSum(_) => "WeightedSum",
        }
    }

    /// The sampling resolution of an integral defuzzifier, `None` for the weighted ones.
    pub fn resolution(&self) -> Option<usize> {
        match *self {
            Defuzzifier::Centroid { resolution }
            | Defuzzifier::Bisector { resolution }
            | Defuzzifier::SmallestOfMaximum { resolution }
            | Defuzzifier::MeanOfMaximum { resolution }
            | Defuzzifier::LargestOfMaximum { resolution } => Some(resolution),
            _ => None,
        }
    }

    /// Builds the defuzzifier called `name` (fuzzylite's class name) with an optional parameter
    /// (a resolution, or a [`WeightedKind`] name).
    pub fn from_name(name: &str, parameter: Option<&str>) -> Result<Self, String> {
        let resolution = || -> Result<usize, String> {
            match parameter {
                None => Ok(Self::DEFAULT_RESOLUTION),
                Some(p) => match p.parse::<usize>() {
                    Ok(r) if r > 0 => Ok(r),
                    _ => Err(format!("resolution must be a positive integer, got '{p}'")),
                },
            }
        };
        let kind = || -> Result<WeightedKind, String> {
            match parameter {
                None | Some("Automatic") => Ok(WeightedKind::Automatic),
                Some("TakagiSugeno") => Ok(WeightedKind::TakagiSugeno),
                Some("Tsukamoto") => Ok(WeightedKind::Tsukamoto),
                Some(p) => Err(format!(
                    "weighted defuzzifier type must be Automatic, TakagiSugeno or Tsukamoto, got '{p}'"
                )),
            }
        };
        Ok(match name {
            "Centroid" => Defuzzifier::Centroid {
                resolution: resolution()?,
            },
            "Bisector" => Defuzzifier::Bisector {
                resolution: resolution()?,
            },
            "SmallestOfMaximum" => Defuzzifier::SmallestOfMaximum {
                resolution: resolution()?,
            },
            "MeanOfMaximum" => Defuzzifier::MeanOfMaximum {
                resolution: resolution()?,
            },
            "LargestOfMaximum" => Defuzzifier::LargestOfMaximum {
                resolution: resolution()?,
            },
            "WeightedAverage" => Defuzzifier::WeightedAverage(kind()?),
            "WeightedSum" => Defuzzifier::WeightedSum(kind()?),
            other => return Err(format!("unknown defuzzifier '{other}'")),
        })
    }
}

/// An output linguistic variable (`Correction`).
#[derive(Debug, Clone, PartialEq)]
pub struct OutputVariable {
    /// Name used in rules.
    pub name: String,
    /// Free text.
    pub description: String,
    /// A disabled output is neither activated nor defuzzified (its value stays as it was).
    pub enabled: bool,
    /// Lower end of the universe of discourse (the integral defuzzifiers' sampling range).
    pub minimum: f64,
    /// Upper end of the universe of discourse.
    pub maximum: f64,
    /// Clamp the crisp output into `[minimum, maximum]`. The default is `false`.
    pub lock_range: bool,
    /// Unites the activated terms (needed by the integral defuzzifiers). The default is
    /// [`SNorm::Maximum`].
    pub aggregation: Option<SNorm>,
    /// Turns the fuzzy output into a number.
    pub defuzzifier: Option<Defuzzifier>,
    /// The value when no rule fires (fuzzylite's `default`; NaN allowed, and the default).
    pub default_value: f64,
    /// When no rule fires, keep the previous valid value instead of `default_value`.
    pub lock_previous: bool,
    /// The terms, in order.
    pub terms: Vec<NamedTerm>,
}

impl OutputVariable {
    /// An enabled output over `[minimum, maximum]`, Maximum aggregation, centroid at
    /// [`Defuzzifier::DEFAULT_RESOLUTION`], default NaN.
    pub fn new(name: impl Into<String>, minimum: f64, maximum: f64) -> Self {
        Self {
            name: name.into(),
            description: String::new(),
            enabled: true,
            minimum,
            maximum,
            lock_range: false,
            aggregation: Some(SNorm::Maximum),
            defuzzifier: Some(Defuzzifier::Centroid {
                resolution: Defuzzifier::DEFAULT_RESOLUTION,
            }),
            default_value: f64::NAN,
            lock_previous: false,
            terms: Vec::new(),
        }
    }
    /// Adds a term.
    pub fn term(mut self, name: impl Into<String>, term: Term) -> Self {
        self.terms.push(NamedTerm {
            name: name.into(),
            term,
        });
        self
    }
    /// Sets the defuzzifier.
    pub fn defuzzifier(mut self, defuzzifier: Defuzzifier) -> Self {
        self.defuzzifier = Some(defuzzifier);
        self
    }
    /// Sets (or removes, with `None`) the aggregation.
    pub fn aggregation(mut self, aggregation: Option<SNorm>) -> Self {
        self.aggregation = aggregation;
        self
    }
    /// Sets the value used when no rule fires.
    pub fn default_value(mut self, value: f64) -> Self {
        self.default_value = value;
        self
    }
    /// Sets `lock_previous`.
    pub fn lock_previous(mut self, lock: bool) -> Self {
        self.lock_previous = lock;
        self
    }
    /// Sets `lock_range`.
    pub fn lock_range(mut self, lock: bool) -> Self {
        self.lock_range = lock;
        self
    }
    /// Index of the term called `name`.
    pub fn term_index(&self, name: &str) -> Option<usize> {
        self.terms.iter().position(|t| t.name == name)
    }
}

/// How a rule block chooses which rules fire (fuzzylite's activation methods).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Activation {
    /// Every rule with a non-zero activation fires.
    General,
    /// The first `rules` rules (in order) with activation ≥ `threshold` fire.
    First {
        /// How many may fire.
        rules: usize,
        /// Minimum activation.
        threshold: f64,
    },
    /// The last `rules` rules with activation ≥ `threshold` fire.
    Last {
        /// How many may fire.
        rules: usize,
        /// Minimum activation.
        threshold: f64,
    },
    /// The `rules` most activated rules fire.
    Highest {
        /// How many may fire.
        rules: usize,
    },
    /// The `rules` least (but non-zero) activated rules fire.
    Lowest {
        /// How many may fire.
        rules: usize,
    },
    /// Every rule fires with its activation divided by the block's total.
    Proportional,
    /// Rules whose activation compares true against `threshold` fire.
    Threshold {
        /// The comparison.
        comparator: Comparator,
        /// The threshold.
        threshold: f64,
    },
}

/// Comparison of [`Activation::Threshold`] (with fuzzylite's 1e-5 tolerance).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Comparator {
    /// `<`
    LessThan,
    /// `<=`
    LessThanOrEqualTo,
    /// `==`
    EqualTo,
    /// `!=`
    NotEqualTo,
    /// `>=`
    GreaterThanOrEqualTo,
    /// `>`
    GreaterThan,
}

impl Comparator {
    /// The symbol FLL writes.
    pub fn symbol(self) -> &'static str {
        match self {
            Comparator::LessThan => "<",
            Comparator::LessThanOrEqualTo => "<=",
            Comparator::EqualTo => "==",
            Comparator::NotEqualTo => "!=",
            Comparator::GreaterThanOrEqualTo => ">=",
            Comparator::GreaterThan => ">",
        }
    }
    /// The comparator written `symbol`.
    pub fn from_symbol(symbol: &str) -> Option<Self> {
        use Comparator::*;
        [
            LessThan,
            LessThanOrEqualTo,
            EqualTo,
            NotEqualTo,
            GreaterThanOrEqualTo,
            GreaterThan,
        ]
        .into_iter()
        .find(|c| c.symbol() == symbol)
    }
    pub(crate) fn compare(self, a: f64, b: f64) -> bool {
        use crate::formula::{op_eq, op_ge, op_gt, op_le, op_lt};
        match self {
            Comparator::LessThan => op_lt(a, b),
            Comparator::LessThanOrEqualTo => op_le(a, b),
            Comparator::EqualTo => op_eq(a, b),
            Comparator::NotEqualTo => !op_eq(a, b),
            Comparator::GreaterThanOrEqualTo => op_ge(a, b),
            Comparator::GreaterThan => op_gt(a, b),
        }
    }
}

impl Activation {
    /// The resolution of an integral defuzzifier that names none: fuzzylite 7's (and
    /// pyfuzzylite 8's) 1000 midpoints — its reference datasets need it (at 100 the centroid of
    /// a ramp is off by 1.6e-5).
    pub const DEFAULT_RESOLUTION: usize = 1000;

    /// fuzzylite's class name.
    pub fn name(&self) -> &'static str {
        match self {
            Activation::General => "General",
            Activation::First { .. } => "First",
            Activation::Last { .. } => "Last",
            Activation::Highest { .. } => "Highest",
            Activation::Lowest { .. } => "Lowest",
            Activation::Proportional => "Proportional",
            Activation::Threshold { .. } => "Threshold",
        }
    }
}

/// A block of rules with its operators. Rules are text, parsed when the engine is built.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBlock {
    /// Name (may be empty).
    pub name: String,
    /// Free text.
    pub description: String,
    /// A disabled block fires no rules.
    pub enabled: bool,
    /// The t-norm of `and` (needed if a rule uses `and`). The default is Minimum.
    pub conjunction: Option<TNorm>,
    /// The s-norm of `or` (needed if a rule uses `or`). The default is Maximum.
    pub disjunction: Option<SNorm>,
    /// The t-norm that shapes an output term by the rule's activation (needed by the integral
    /// defuzzifiers). The default is Minimum (Mamdani).
    pub implication: Option<TNorm>,
    /// Which rules fire. The default is General.
    pub activation: Activation,
    /// Rules, e.g. `if Error is NL and Velocity is ZE then Correction is NS with 0.5`.
    pub rules: Vec<String>,
}

impl RuleBlock {
    /// An enabled block with Minimum / Maximum / Minimum and General activation.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            description: String::new(),
            enabled: true,
            conjunction: Some(TNorm::Minimum),
            disjunction: Some(SNorm::Maximum),
            implication: Some(TNorm::Minimum),
            activation: Activation::General,
            rules: Vec::new(),
        }
    }
    /// Adds a rule.
    pub fn rule(mut self, text: impl Into<String>) -> Self {
        self.rules.push(text.into());
        self
    }
    /// Sets the conjunction.
    pub fn conjunction(mut self, t: Option<TNorm>) -> Self {
        self.conjunction = t;
        self
    }
    /// Sets the disjunction.
    pub fn disjunction(mut self, s: Option<SNorm>) -> Self {
        self.disjunction = s;
        self
    }
    /// Sets the implication.
    pub fn implication(mut self, t: Option<TNorm>) -> Self {
        self.implication = t;
        self
    }
    /// Sets the activation method.
    pub fn activation(mut self, a: Activation) -> Self {
        self.activation = a;
        self
    }
}
