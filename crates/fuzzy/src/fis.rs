//! MATLAB / Octave Fuzzy Inference System (`.fis`) files, read and written.
//!
//! The format has one rule base with one `and`, `or`, implication, aggregation and defuzzifier
//! for the whole system, and rules as index rows `1 -2 0, 3 (0.5) : 1` (input terms, 0 = not
//! mentioned, negative = `not`; output terms; weight; 1 = and, 2 = or). Membership functions use
//! MATLAB's names and parameter orders (`gaussmf [σ c]`, `gbellmf [a b c]`, …); fuzzylite's extra
//! terms are written with fuzzylite's extension names (`rectmf`, `cosinemf`, `spikemf`,
//! `concavemf`, `rampmf`, `binarymf`, `discretemf`, `function`), terms with no such name (Arc,
//! SemiEllipse) with their class name, which fuzzylite's importer hands to its term factory, and
//! a term height other than 1 is an extra last parameter, as fuzzylite reads it.
//!
//! # Dialects read
//! Every file MATLAB, Octave's fuzzy-logic-toolkit and fuzzylite write, as fuzzylite 7's
//! `FisImporter` reads them where the readers differ:
//! * comments: a line starting with `%` or `#`, and anything after `#` or `//`;
//! * `Key = value` with or without spaces and quotes; `NumMFs` in `[System]`; section headers
//!   `[Input 1]` as Octave accepts;
//! * rule indices as decimals (`1.000 , 3.000 (1.000) : 1`), the fraction a hedge: `.01`
//!   seldom, `.05` somewhat, `.2` very, `.3` extremely, `.4` very very, `0.99` any (so `-2.3`
//!   is `not extremely` the second term); a rule with no input index (fuzzylite's export of a
//!   rule that reads only outputs) never fires in fuzzylite and is skipped;
//! * operator names `min`, `prod`, `max`, `probor`, `sum`, fuzzylite's `bounded_difference`,
//!   `drastic_product`, `einstein_product`, `hamacher_product`, `nilpotent_minimum`,
//!   `bounded_sum`, `drastic_sum`, `einstein_sum`, `hamacher_sum`, `nilpotent_maximum`,
//!   `normalized_sum`, Octave's `algebraic_product`/`algebraic_sum`, fuzzylite class names, and
//!   `''` for none;
//! * MATLAB's zero-padded parameter lists (`'gaussmf',[0.2 0.5 0 0]`): zeros past what the type
//!   takes are padding, so a height of 0 cannot be written;
//! * repeated term names: a rule index becomes the term's name, which reaches the *last* term of
//!   that name (fuzzylite 7; MATLAB would take the indexed one); the earlier ones are renamed
//!   `NAME_1`, … as [`Engine::from_fll_fuzzylite`] does; names no rule could spell (spaces) are
//!   made fuzzylite's valid names (letters, digits, `_`, `.`).
//!
//! Without a resolution, integral defuzzifiers use fuzzylite 7's default,
//! [`Defuzzifier::DEFAULT_RESOLUTION`].
//!
//! # What is written
//! Exactly the keys MATLAB's format has, in the order Octave's `readfis` requires, with `''` for
//! no operator. Settings with no `.fis` key go in comments that MATLAB, Octave and fuzzylite
//! skip and this reader takes back, so round trips are exact:
//! `% softvision: Resolution=200` in `[System]`; `LockRange=1` and `Enabled=0` per variable,
//! `Default=` and `LockPrevious=1` per output.
//!
//! Two keys hold what Octave's `evalfis` computes the engine's way rather than the engine's
//! setting, which follows in a comment: `AndMethod='min'` for a block with no conjunction (its
//! rules have one input each, and `''` makes `evalfis` fail), then `% softvision: AndMethod=''`;
//! and `AggMethod='sum'` for every Sugeno system (weighted defuzzifiers count every rule, as
//! MATLAB's Sugeno `sum` does; Octave merges rules at one location with AggMethod, and fails
//! on `''`), then `% softvision: AggMethod='…'` with the engine's aggregation if it differs.
//!
//! What `.fis` cannot hold makes [`Engine::to_fis`] fail with a message naming it: several rule
//! blocks, an activation other than General, per-output defuzzifiers or aggregations that
//! differ, rules other than a flat `and` (or flat `or`) of input propositions, hedges other than
//! the ones above (after an optional `not`), and a term height of 0.

use crate::engine::Engine;
use crate::fll::{format_number, parse_number, rename_shadowed_terms};
use crate::formula::Formula;
use crate::norm::{Hedge, SNorm, TNorm};
use crate::rule::{Expression, Rule, VariableRef};
use crate::term::Term;
use crate::variable::{
    Activation, Defuzzifier, InputVariable, OutputVariable, RuleBlock, WeightedKind,
};
use crate::Error;

/// `.fis` names of the t-norms (MATLAB's `min`/`prod`, fuzzylite's and Octave's others);
/// none is `''`.
const TNORM_NAMES: [(TNorm, &str); 7] = [
    (TNorm::Minimum, "min"),
    (TNorm::AlgebraicProduct, "prod"),
    (TNorm::BoundedDifference, "bounded_difference"),
    (TNorm::DrasticProduct, "drastic_product"),
    (TNorm::EinsteinProduct, "einstein_product"),
    (TNorm::HamacherProduct, "hamacher_product"),
    (TNorm::NilpotentMinimum, "nilpotent_minimum"),
];

/// `.fis` names of the s-norms.
const SNORM_NAMES: [(SNorm, &str); 9] = [
    (SNorm::Maximum, "max"),
    (SNorm::AlgebraicSum, "probor"),
    (SNorm::BoundedSum, "bounded_sum"),
    (SNorm::DrasticSum, "drastic_sum"),
    (SNorm::EinsteinSum, "einstein_sum"),
    (SNorm::HamacherSum, "hamacher_sum"),
    (SNorm::NilpotentMaximum, "nilpotent_maximum"),
    (SNorm::NormalizedSum, "normalized_sum"),
    (SNorm::UnboundedSum, "sum"),
];

fn tnorm_name(t: Option<TNorm>) -> &'static str {
    TNORM_NAMES
        .iter()
        .find(|(n, _)| Some(*n) == t)
        .map_or("", |(_, name)| name)
}

fn snorm_name(s: Option<SNorm>) -> &'static str {
    SNORM_NAMES
        .iter()
        .find(|(n, _)| Some(*n) == s)
        .map_or("", |(_, name)| name)
}

/// A `.fis` t-norm name, Octave's `algebraic_product`, or fuzzylite's class name (its importer
/// passes unknown names on to the factory); `''` and `none` are no t-norm.
fn parse_tnorm(s: &str) -> Option<Option<TNorm>> {
    match s {
        "" | "none" => Some(None),
        "algebraic_product" => Some(Some(TNorm::AlgebraicProduct)),
        _ => TNORM_NAMES
            .iter()
            .find(|(_, name)| *name == s)
            .map(|(t, _)| *t)
            .or_else(|| TNorm::from_name(s))
            .map(Some),
    }
}

/// As [`parse_tnorm`], for s-norms (Octave's `algebraic_sum` too).
fn parse_snorm(s: &str) -> Option<Option<SNorm>> {
    match s {
        "" | "none" => Some(None),
        "algebraic_sum" => Some(Some(SNorm::AlgebraicSum)),
        _ => SNORM_NAMES
            .iter()
            .find(|(_, name)| *name == s)
            .map(|(t, _)| *t)
            .or_else(|| SNorm::from_name(s))
            .map(Some),
    }
}

/// `(MATLAB name, parameters in MATLAB order, whether the height is 0)` of a term.
fn term_to_fis(t: &Term) -> (&'static str, String, bool) {
    let zero_height = std::cell::Cell::new(false);
    let nums = |v: &[f64]| {
        v.iter()
            .map(|x| format_number(*x))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let h = |height: f64, mut v: Vec<f64>| {
        zero_height.set(zero_height.get() || height == 0.0);
        if height != 1.0 {
            v.push(height);
        }
        nums(&v)
    };
    let (kind, parameters) = match t {
        Term::Triangle {
            left,
            top,
            right,
            height,
        } => ("trimf", h(*height, vec![*left, *top, *right])),
        Term::Trapezoid { a, b, c, d, height } => ("trapmf", h(*height, vec![*a, *b, *c, *d])),
        Term::PiShape { a, b, c, d, height } => ("pimf", h(*height, vec![*a, *b, *c, *d])),
        Term::Gaussian {
            mean,
            sigma,
            height,
        } => ("gaussmf", h(*height, vec![*sigma, *mean])),
        Term::GaussianProduct {
            mean_a,
            sigma_a,
            mean_b,
            sigma_b,
            height,
        } => (
            "gauss2mf",
            h(*height, vec![*sigma_a, *mean_a, *sigma_b, *mean_b]),
        ),
        Term::Bell {
            center,
            width,
            slope,
            height,
        } => ("gbellmf", h(*height, vec![*width, *slope, *center])),
        Term::Sigmoid {
            inflection,
            slope,
            height,
        } => ("sigmf", h(*height, vec![*slope, *inflection])),
        Term::SigmoidDifference {
            left,
            rising,
            falling,
            right,
            height,
        } => ("dsigmf", h(*height, vec![*rising, *left, *falling, *right])),
        Term::SigmoidProduct {
            left,
            rising,
            falling,
            right,
            height,
        } => ("psigmf", h(*height, vec![*rising, *left, *falling, *right])),
        Term::SShape { start, end, height } => ("smf", h(*height, vec![*start, *end])),
        Term::ZShape { start, end, height } => ("zmf", h(*height, vec![*start, *end])),
        Term::Rectangle { start, end, height } => ("rectmf", h(*height, vec![*start, *end])),
        Term::Cosine {
            center,
            width,
            height,
        } => ("cosinemf", h(*height, vec![*center, *width])),
        Term::Spike {
            center,
            width,
            height,
        } => ("spikemf", h(*height, vec![*center, *width])),
        Term::Concave {
            inflection,
            end,
            height,
        } => ("concavemf", h(*height, vec![*inflection, *end])),
        Term::Ramp { start, end, height } => ("rampmf", h(*height, vec![*start, *end])),
        // no MATLAB name, and none in fuzzylite's FisExporter: the class name, which
        // fuzzylite's FisImporter hands to its term factory
        Term::Arc { start, end, height } => ("Arc", h(*height, vec![*start, *end])),
        Term::SemiEllipse { start, end, height } => ("SemiEllipse", h(*height, vec![*start, *end])),
        Term::Binary {
            start,
            direction,
            height,
        } => ("binarymf", h(*height, vec![*start, *direction])),
        Term::Discrete { points, height } => (
            "discretemf",
            h(*height, points.iter().flat_map(|&(x, y)| [x, y]).collect()),
        ),
        Term::Constant { value } => ("constant", nums(&[*value])),
        Term::Linear { coefficients } => ("linear", nums(coefficients)),
        Term::Function(f) => ("function", f.text().to_string()),
    };
    (kind, parameters, zero_height.get())
}

/// How many parameters (before the optional height) a membership function of type `kind`
/// takes; `None` for a variable count or an unknown type.
fn fixed_parameters(kind: &str) -> Option<usize> {
    Some(match kind {
        "trimf" | "gbellmf" => 3,
        "trapmf" | "pimf" | "gauss2mf" | "dsigmf" | "psigmf" => 4,
        "gaussmf" | "sigmf" | "smf" | "zmf" | "rectmf" | "cosinemf" | "spikemf" | "concavemf"
        | "rampmf" | "arcmf" | "semiellipsemf" | "binarymf" => 2,
        _ => return None,
    })
}

/// The term for MATLAB name `kind` and parameters `p` (MATLAB order, optional height last).
fn term_from_fis(kind: &str, p: &[f64]) -> Result<Term, String> {
    let reorder = |order: &[usize], n: usize| -> Result<Vec<f64>, String> {
        if p.len() != n && p.len() != n + 1 {
            return Err(format!(
                "{kind} takes {n} parameters (plus an optional height), got {}",
                p.len()
            ));
        }
        let mut v: Vec<f64> = order.iter().map(|&i| p[i]).collect();
        if p.len() == n + 1 {
            v.push(p[n]);
        }
        Ok(v)
    };
    let (name, params) = match kind {
        "trimf" => ("Triangle", reorder(&[0, 1, 2], 3)?),
        "trapmf" => ("Trapezoid", reorder(&[0, 1, 2, 3], 4)?),
        "pimf" => ("PiShape", reorder(&[0, 1, 2, 3], 4)?),
        "gaussmf" => ("Gaussian", reorder(&[1, 0], 2)?),
        "gauss2mf" => ("GaussianProduct", reorder(&[1, 0, 3, 2], 4)?),
        "gbellmf" => ("Bell", reorder(&[2, 0, 1], 3)?),
        "sigmf" => ("Sigmoid", reorder(&[1, 0], 2)?),
        "dsigmf" => ("SigmoidDifference", reorder(&[1, 0, 2, 3], 4)?),
        "psigmf" => ("SigmoidProduct", reorder(&[1, 0, 2, 3], 4)?),
        "smf" => ("SShape", reorder(&[0, 1], 2)?),
        "zmf" => ("ZShape", reorder(&[0, 1], 2)?),
        "rectmf" => ("Rectangle", reorder(&[0, 1], 2)?),
        "cosinemf" => ("Cosine", reorder(&[0, 1], 2)?),
        "spikemf" => ("Spike", reorder(&[0, 1], 2)?),
        "concavemf" => ("Concave", reorder(&[0, 1], 2)?),
        "rampmf" => ("Ramp", reorder(&[0, 1], 2)?),
        "arcmf" => ("Arc", reorder(&[0, 1], 2)?),
        "semiellipsemf" => ("SemiEllipse", reorder(&[0, 1], 2)?),
        "binarymf" => ("Binary", reorder(&[0, 1], 2)?),
        "discretemf" => ("Discrete", p.to_vec()),
        "constant" => ("Constant", p.to_vec()),
        "linear" => ("Linear", p.to_vec()),
        // fuzzylite passes other names to its term factory: a class name, FLL's parameters
        other => {
            return Term::from_parameters(other, p).map_err(|e| {
                if e.starts_with("unknown") {
                    format!("unknown membership function '{other}'")
                } else {
                    e
                }
            })
        }
    };
    Term::from_parameters(name, &params)
}

/// A proposition as a rule index: the term's 1-based index, a fraction for the hedge
/// ([`FRACTION_HEDGES`]), a minus sign for a leading `not`; `None` for hedges .fis cannot write.
fn fis_code(hedges: &[Hedge], term: Option<usize>) -> Option<String> {
    let (not, rest) = match hedges {
        [Hedge::Not, rest @ ..] => ("-", rest),
        rest => ("", rest),
    };
    let Some(term) = term else {
        return matches!(rest, [Hedge::Any]).then(|| format!("{not}0.99"));
    };
    let fraction = match rest {
        [] => "",
        [Hedge::Seldom] => ".01",
        [Hedge::Somewhat] => ".05",
        [Hedge::Very] => ".2",
        [Hedge::Extremely] => ".3",
        [Hedge::Very, Hedge::Very] => ".4",
        _ => return None,
    };
    Some(format!("{not}{}{fraction}", term + 1))
}

fn defuzzifier_name(d: &Defuzzifier) -> &'static str {
    match d {
        Defuzzifier::Centroid { .. } => "centroid",
        Defuzzifier::Bisector { .. } => "bisector",
        Defuzzifier::MeanOfMaximum { .. } => "mom",
        Defuzzifier::LargestOfMaximum { .. } => "lom",
        Defuzzifier::SmallestOfMaximum { .. } => "som",
        Defuzzifier::WeightedAverage(_) => "wtaver",
        Defuzzifier::WeightedSum(_) => "wtsum",
    }
}

fn not_fis(what: impl Into<String>) -> Error {
    Error::invalid_engine(format!("cannot write .fis: {}", what.into()))
}

impl Engine {
    /// Writes the engine as a MATLAB/Octave `.fis` file.
    ///
    /// # Errors
    /// [`Error::InvalidEngine`] naming what `.fis` cannot express (see the [module docs](crate::fis)).
    pub fn to_fis(&self) -> Result<String, Error> {
        use std::fmt::Write;
        let blocks = self.rule_blocks();
        if blocks.len() > 1 {
            return Err(not_fis(format!(
                "the engine has {} rule blocks; .fis holds one",
                blocks.len()
            )));
        }
        let empty = RuleBlock::new("");
        let block = blocks.first().unwrap_or(&empty);
        if block.activation != Activation::General {
            return Err(not_fis(format!(
                "activation {} (only General)",
                block.activation.name()
            )));
        }
        let outputs = self.outputs();
        let first = outputs.first();
        let defuzzifier = first.and_then(|o| o.defuzzifier);
        let aggregation = first.and_then(|o| o.aggregation);
        for o in outputs {
            if o.defuzzifier != defuzzifier {
                return Err(not_fis(format!(
                    "output '{}' has a different defuzzifier than the first output",
                    o.name
                )));
            }
            if o.aggregation != aggregation {
                return Err(not_fis(format!(
                    "output '{}' has a different aggregation than the first output",
                    o.name
                )));
            }
        }
        let sugeno = matches!(
            defuzzifier,
            Some(Defuzzifier::WeightedAverage(_) | Defuzzifier::WeightedSum(_))
        );
        // `.fis` has no weighted-defuzzifier type: it reads back as Automatic, which equals
        // TakagiSugeno when every term is Constant/Linear/Function and Tsukamoto when none is
        if let Some(Defuzzifier::WeightedAverage(k) | Defuzzifier::WeightedSum(k)) = defuzzifier {
            for o in outputs {
                let ts = o.terms.iter().filter(|t| t.term.is_takagi_sugeno()).count();
                let ok = match k {
                    WeightedKind::Automatic => true,
                    WeightedKind::TakagiSugeno => ts == o.terms.len(),
                    WeightedKind::Tsukamoto => ts == 0,
                };
                if !ok {
                    return Err(not_fis(format!(
                        "output '{}' forces the {} weighted type on terms that would read back as the other type",
                        o.name,
                        k.name()
                    )));
                }
            }
        }
        let mut s = String::new();
        let _ = writeln!(s, "[System]");
        let _ = writeln!(s, "Name='{}'", self.name());
        let _ = writeln!(s, "Type='{}'", if sugeno { "sugeno" } else { "mamdani" });
        let _ = writeln!(s, "Version=2.0");
        let _ = writeln!(s, "NumInputs={}", self.inputs().len());
        let _ = writeln!(s, "NumOutputs={}", outputs.len());
        let _ = writeln!(s, "NumRules={}", block.rules.len());
        // Octave's `evalfis` calls AndMethod for every rule of connection 1 (an `and`, or one
        // input) and merges the Sugeno singletons at one location with AggMethod; `''` there is
        // an error ("str2func: invalid function name"). The key names what this engine computes
        // instead (`min` of one degree is that degree, and a block with no conjunction has only
        // one-input rules; a weighted defuzzifier counts every rule, which is MATLAB's Sugeno
        // `sum`) and a `% softvision:` comment after the keys gives this crate's setting back.
        // A Mamdani block always has an implication; Octave ignores a Sugeno ImpMethod.
        let and = tnorm_name(block.conjunction);
        let and = if and.is_empty() && !block.rules.is_empty() {
            "min"
        } else {
            and
        };
        let agg = if sugeno {
            "sum"
        } else {
            snorm_name(aggregation)
        };
        let _ = writeln!(s, "AndMethod='{and}'");
        let _ = writeln!(s, "OrMethod='{}'", snorm_name(block.disjunction));
        let _ = writeln!(s, "ImpMethod='{}'", tnorm_name(block.implication));
        let _ = writeln!(s, "AggMethod='{agg}'");
        let _ = writeln!(
            s,
            "DefuzzMethod='{}'",
            defuzzifier.as_ref().map_or("", defuzzifier_name)
        );
        for (key, written, ours) in [
            ("AndMethod", and, tnorm_name(block.conjunction)),
            ("AggMethod", agg, snorm_name(aggregation)),
        ] {
            if written != ours {
                let _ = writeln!(s, "% {EXTENSION} {key}='{ours}'");
            }
        }
        // settings MATLAB has no key for go in `% softvision:` comments, which MATLAB, Octave
        // and fuzzylite skip (Octave reads the keys in a fixed order; fuzzylite refuses keys
        // it does not know)
        if let Some(r) = defuzzifier.and_then(|d| d.resolution()) {
            if r != Defuzzifier::DEFAULT_RESOLUTION {
                let _ = writeln!(s, "% {EXTENSION} Resolution={r}");
            }
        }
        let write_terms = |s: &mut String, terms: &[crate::variable::NamedTerm]| {
            let _ = writeln!(s, "NumMFs={}", terms.len());
            for (j, t) in terms.iter().enumerate() {
                let (kind, p, _) = term_to_fis(&t.term);
                let _ = writeln!(s, "MF{}='{}':'{}',[{}]", j + 1, t.name, kind, p);
            }
        };
        for v in self
            .inputs()
            .iter()
            .map(|v| &v.terms)
            .chain(outputs.iter().map(|v| &v.terms))
        {
            for t in v {
                if term_to_fis(&t.term).2 {
                    return Err(not_fis(format!(
                        "term '{}' has height 0, which .fis reads as MATLAB's zero padding",
                        t.name
                    )));
                }
            }
        }
        for (k, v) in self.inputs().iter().enumerate() {
            let _ = writeln!(s, "\n[Input{}]", k + 1);
            let _ = writeln!(s, "Name='{}'", v.name);
            let _ = writeln!(
                s,
                "Range=[{} {}]",
                format_number(v.minimum),
                format_number(v.maximum)
            );
            if v.lock_range {
                let _ = writeln!(s, "% {EXTENSION} LockRange=1");
            }
            if !v.enabled {
                let _ = writeln!(s, "% {EXTENSION} Enabled=0");
            }
            write_terms(&mut s, &v.terms);
        }
        for (k, v) in outputs.iter().enumerate() {
            let _ = writeln!(s, "\n[Output{}]", k + 1);
            let _ = writeln!(s, "Name='{}'", v.name);
            let _ = writeln!(
                s,
                "Range=[{} {}]",
                format_number(v.minimum),
                format_number(v.maximum)
            );
            if v.lock_range {
                let _ = writeln!(s, "% {EXTENSION} LockRange=1");
            }
            if !v.enabled {
                let _ = writeln!(s, "% {EXTENSION} Enabled=0");
            }
            if !v.default_value.is_nan() {
                let _ = writeln!(
                    s,
                    "% {EXTENSION} Default={}",
                    format_number(v.default_value)
                );
            }
            if v.lock_previous {
                let _ = writeln!(s, "% {EXTENSION} LockPrevious=1");
            }
            write_terms(&mut s, &v.terms);
        }
        let _ = writeln!(s, "\n[Rules]");
        for (rule, text) in self.rules(0).iter().zip(&block.rules) {
            let mut ins = vec![String::from("0"); self.inputs().len()];
            let mut connective = 1;
            let mut props = Vec::new();
            fn flatten<'a>(
                e: &'a Expression,
                op: &mut Option<bool>,
                out: &mut Vec<&'a crate::rule::Proposition>,
            ) -> bool {
                match e {
                    Expression::Proposition(p) => {
                        out.push(p);
                        true
                    }
                    Expression::And(a, b) | Expression::Or(a, b) => {
                        let is_and = matches!(e, Expression::And(..));
                        if op.is_some_and(|o| o != is_and)
                            || matches!(**b, Expression::And(..) | Expression::Or(..))
                        {
                            return false;
                        }
                        *op = Some(is_and);
                        flatten(a, op, out) && flatten(b, op, out)
                    }
                }
            }
            let mut op = None;
            if !flatten(&rule.antecedent, &mut op, &mut props) {
                return Err(not_fis(format!(
                    "rule '{text}' mixes 'and' and 'or' or uses parentheses"
                )));
            }
            if op == Some(false) {
                connective = 2;
            }
            for p in props {
                let VariableRef::Input(i) = p.variable else {
                    return Err(not_fis(format!("rule '{text}' reads an output variable")));
                };
                let code = fis_code(&p.hedges, p.term).ok_or_else(|| {
                    not_fis(format!(
                        "rule '{text}' uses hedges .fis cannot write (one of seldom, somewhat, \
                         very, extremely, very very, any, each after an optional not)"
                    ))
                })?;
                if ins[i] != "0" {
                    return Err(not_fis(format!(
                        "rule '{text}' mentions input '{}' twice",
                        self.inputs()[i].name
                    )));
                }
                ins[i] = code;
            }
            let mut outs = vec![String::from("0"); outputs.len()];
            for c in &rule.consequent {
                let code = fis_code(&c.hedges, Some(c.term)).ok_or_else(|| {
                    not_fis(format!(
                        "rule '{text}' has hedges in its consequent that .fis cannot write"
                    ))
                })?;
                if outs[c.output] != "0" {
                    return Err(not_fis(format!(
                        "rule '{text}' concludes output '{}' twice",
                        outputs[c.output].name
                    )));
                }
                outs[c.output] = code;
            }
            let _ = writeln!(
                s,
                "{}, {} ({}) : {}",
                ins.join(" "),
                outs.join(" "),
                format_number(rule.weight),
                connective
            );
        }
        Ok(s)
    }

    /// Reads a MATLAB/Octave or fuzzylite `.fis` file (the dialects are in the
    /// [module docs](crate::fis)).
    ///
    /// # Errors
    /// [`Error::Parse`] with the line and column of what is wrong; [`Error::NoEngine`] for a
    /// file with nothing but comments.
    pub fn from_fis(text: &str) -> Result<Engine, Error> {
        let mut sys = FisSystem {
            name: String::new(),
            and: Some(TNorm::Minimum),
            or: Some(SNorm::Maximum),
            imp: Some(TNorm::Minimum),
            agg: Some(SNorm::Maximum),
            defuzz: ("centroid".into(), 1, 1),
            resolution: Defuzzifier::DEFAULT_RESOLUTION,
        };
        let mut section = Section::None;
        let mut inputs: Vec<InputVariable> = Vec::new();
        let mut outputs: Vec<OutputVariable> = Vec::new();
        // (variable name, line of its section header) for errors Engine::new finds later
        let mut variable_lines: Vec<(String, usize)> = Vec::new();
        let mut rule_lines: Vec<(usize, &str, &str)> = Vec::new();
        let mut any = false;
        for (i, raw) in text.lines().enumerate() {
            let n = i + 1;
            let err = |part: &str, m: String| Error::parse(n, column_of(raw, part), m);
            let Some((line, extension)) = fis_content(raw) else {
                continue;
            };
            any = true;
            if line.starts_with('[') {
                if extension {
                    return Err(err(line, "a section cannot be written in a comment".into()));
                }
                let header: String = line.chars().filter(|c| !c.is_whitespace()).collect();
                let index = |prefix: &str, have: usize| -> Result<usize, Error> {
                    let k: usize = header[prefix.len()..header.len() - 1]
                        .parse()
                        .map_err(|_| err(line, format!("bad section '{line}'")))?;
                    if k != have + 1 {
                        return Err(err(
                            line,
                            format!("expected {prefix}{}], found {line}", have + 1),
                        ));
                    }
                    Ok(k)
                };
                section = match header.as_str() {
                    "[System]" => Section::System,
                    "[Rules]" => Section::Rules,
                    h if h.starts_with("[Input") && h.ends_with(']') => {
                        let k = index("[Input", inputs.len())?;
                        inputs.push(InputVariable::new(format!("input{k}"), 0.0, 1.0));
                        variable_lines.push((String::new(), n));
                        Section::Input(k - 1)
                    }
                    h if h.starts_with("[Output") && h.ends_with(']') => {
                        let k = index("[Output", outputs.len())?;
                        outputs.push(OutputVariable::new(format!("output{k}"), 0.0, 1.0));
                        variable_lines.push((String::new(), n));
                        Section::Output(k - 1)
                    }
                    _ => return Err(err(line, format!("unknown section '{line}'"))),
                };
                continue;
            }
            if let Section::Rules = section {
                if !extension {
                    rule_lines.push((n, raw, line));
                }
                continue;
            }
            let Some((key, value)) = line.split_once('=') else {
                return Err(err(line, format!("expected 'Key=value', found '{line}'")));
            };
            let key = key.trim();
            let value = value.trim();
            let unquoted = unquote(value);
            let verr = |m: String| err(value, m);
            let flag = |v: &str| -> Result<bool, Error> {
                match parse_number(v) {
                    Some(x) if x == 0.0 || x == 1.0 => Ok(x == 1.0),
                    _ => Err(verr(format!("{key} must be 0 or 1, got '{v}'"))),
                }
            };
            let numbers = |v: &str| -> Result<Vec<f64>, Error> { fis_numbers(raw, n, v) };
            // keys only this crate writes (in `% softvision:` comments) or reads for
            // compatibility with files it wrote before
            let extension_key = matches!(
                (&section, key),
                (
                    Section::System,
                    "Resolution" | "AndMethod" | "OrMethod" | "ImpMethod" | "AggMethod"
                ) | (
                    Section::Input(_) | Section::Output(_),
                    "LockRange" | "Enabled"
                ) | (Section::Output(_), "Default" | "LockPrevious")
            );
            if extension && !extension_key {
                return Err(err(key, format!("unknown softvision setting '{key}'")));
            }
            match section {
                Section::None => {
                    return Err(err(line, "expected the [System] section first".into()))
                }
                Section::Rules => {}
                Section::System => match key {
                    "Name" => sys.name = unquoted.to_string(),
                    "Type" | "Version" | "NumInputs" | "NumOutputs" | "NumRules" | "NumMFs" => {}
                    "AndMethod" => {
                        sys.and = parse_tnorm(unquoted)
                            .ok_or_else(|| verr(format!("unknown AndMethod '{unquoted}'")))?
                    }
                    "OrMethod" => {
                        sys.or = parse_snorm(unquoted)
                            .ok_or_else(|| verr(format!("unknown OrMethod '{unquoted}'")))?
                    }
                    "ImpMethod" => {
                        sys.imp = parse_tnorm(unquoted)
                            .ok_or_else(|| verr(format!("unknown ImpMethod '{unquoted}'")))?
                    }
                    "AggMethod" => {
                        sys.agg = parse_snorm(unquoted)
                            .ok_or_else(|| verr(format!("unknown AggMethod '{unquoted}'")))?
                    }
                    "DefuzzMethod" => {
                        sys.defuzz = (unquoted.to_string(), n, column_of(raw, value));
                    }
                    "Resolution" => {
                        sys.resolution = unquoted
                            .parse::<usize>()
                            .ok()
                            .filter(|r| *r > 0)
                            .ok_or_else(|| {
                                verr(format!(
                                    "Resolution must be a positive integer, got '{unquoted}'"
                                ))
                            })?
                    }
                    _ => return Err(err(key, format!("unknown [System] key '{key}'"))),
                },
                Section::Input(k) | Section::Output(k) => {
                    let is_input = matches!(section, Section::Input(_));
                    let input_count = inputs.len();
                    let (name, range, lock, enabled, terms) = if is_input {
                        let v = &mut inputs[k];
                        (
                            &mut v.name,
                            (&mut v.minimum, &mut v.maximum),
                            &mut v.lock_range,
                            &mut v.enabled,
                            &mut v.terms,
                        )
                    } else {
                        let v = &mut outputs[k];
                        (
                            &mut v.name,
                            (&mut v.minimum, &mut v.maximum),
                            &mut v.lock_range,
                            &mut v.enabled,
                            &mut v.terms,
                        )
                    };
                    match key {
                        "Name" => {
                            *name = fis_name(unquoted);
                            if let Some(last) = variable_lines.last_mut() {
                                *last = (name.clone(), n);
                            }
                        }
                        "Range" => {
                            let r = numbers(value)?;
                            if r.len() != 2 {
                                return Err(verr(format!(
                                    "Range needs two numbers, got {}",
                                    r.len()
                                )));
                            }
                            (*range.0, *range.1) = (r[0], r[1]);
                        }
                        "NumMFs" => {}
                        "LockRange" => *lock = flag(unquoted)?,
                        "Enabled" => *enabled = flag(unquoted)?,
                        "Default" if !is_input => {
                            outputs[k].default_value = parse_number(unquoted)
                                .ok_or_else(|| verr(format!("'{unquoted}' is not a number")))?
                        }
                        "LockPrevious" if !is_input => outputs[k].lock_previous = flag(unquoted)?,
                        _ if key.starts_with("MF") && !extension => {
                            let term = fis_term(raw, n, value, input_count)?;
                            terms.push(term);
                        }
                        _ => return Err(err(key, format!("unknown key '{key}'"))),
                    }
                }
            }
        }
        if !any {
            return Err(Error::NoEngine);
        }
        let (defuzz, dline, dcol) = &sys.defuzz;
        let r = sys.resolution;
        let weighted = |k| match defuzz.as_str() {
            "wtsum" => Defuzzifier::WeightedSum(k),
            _ => Defuzzifier::WeightedAverage(k),
        };
        let defuzzifier = match defuzz.as_str() {
            "" | "none" => None,
            "centroid" => Some(Defuzzifier::Centroid { resolution: r }),
            "bisector" => Some(Defuzzifier::Bisector { resolution: r }),
            "mom" => Some(Defuzzifier::MeanOfMaximum { resolution: r }),
            "lom" => Some(Defuzzifier::LargestOfMaximum { resolution: r }),
            "som" => Some(Defuzzifier::SmallestOfMaximum { resolution: r }),
            // Automatic: Takagi-Sugeno for Constant/Linear/Function terms, Tsukamoto otherwise
            "wtaver" | "wtsum" => Some(weighted(WeightedKind::Automatic)),
            other => {
                return Err(Error::parse(
                    *dline,
                    *dcol,
                    format!("unknown DefuzzMethod '{other}'"),
                ))
            }
        };
        for o in &mut outputs {
            o.defuzzifier = defuzzifier;
            o.aggregation = sys.agg; // kept as written, like fuzzylite (weighted defuzzifiers ignore it)
        }
        let mut block = RuleBlock::new("");
        block.conjunction = sys.and;
        block.disjunction = sys.or;
        block.implication = sys.imp;
        // a rule index becomes the name of that term, as in fuzzylite's FisImporter; with a
        // repeated name (MATLAB's juggler.fis) that name reaches the *last* term of the name,
        // as in fuzzylite 7, where MATLAB would take the indexed one
        let mut texts = Vec::with_capacity(rule_lines.len());
        for &(n, raw, line) in &rule_lines {
            if let Some(text) = fis_rule(n, raw, line, &inputs, &outputs)? {
                texts.push((n, raw, line, text));
            }
        }
        for terms in inputs
            .iter_mut()
            .map(|v| &mut v.terms)
            .chain(outputs.iter_mut().map(|v| &mut v.terms))
        {
            rename_shadowed_terms(terms);
        }
        for (n, raw, line, text) in texts {
            // the rule's own errors point at its line
            Rule::parse(&text, &inputs, &outputs)
                .map_err(|e| Error::parse(n, column_of(raw, line), e.to_string()))?;
            block.rules.push(text);
        }
        Engine::new(sys.name, inputs, outputs, vec![block]).map_err(|e| match e {
            Error::Parse { .. } => e,
            other => {
                // point at the variable the message names, else the first line
                let message = other.to_string();
                let line = variable_lines
                    .iter()
                    .find(|(name, _)| !name.is_empty() && message.contains(&format!("'{name}'")))
                    .map_or(1, |(_, line)| *line);
                Error::parse(line, 1, message)
            }
        })
    }
}

struct FisSystem {
    name: String,
    and: Option<TNorm>,
    or: Option<SNorm>,
    imp: Option<TNorm>,
    agg: Option<SNorm>,
    /// (method, line, column) for the error an unknown method gives once the file is read
    defuzz: (String, usize, usize),
    resolution: usize,
}

enum Section {
    None,
    System,
    Input(usize),
    Output(usize),
    Rules,
}

/// 1-based character column of `part`, a slice of `line` (1 if it is not one).
fn column_of(line: &str, part: &str) -> usize {
    let offset = (part.as_ptr() as usize).wrapping_sub(line.as_ptr() as usize);
    line.get(..offset).map_or(1, |s| s.chars().count() + 1)
}

/// The content of a line without comments, trimmed, and whether it came from a
/// `% softvision:` extension comment; `None` for a blank or comment line.
///
/// Comments are the union of the dialects: fuzzylite cuts a line at `#` or `//` and skips lines
/// starting with `%`; MATLAB and Octave skip lines starting with `%` or `#`.
fn fis_content(raw: &str) -> Option<(&str, bool)> {
    let start = raw.trim_start();
    if let Some(rest) = start.strip_prefix('%') {
        let setting = rest.trim_start().strip_prefix(EXTENSION)?.trim();
        return (!setting.is_empty()).then_some((setting, true));
    }
    let cut = [raw.find('#'), raw.find("//")]
        .into_iter()
        .flatten()
        .min()
        .unwrap_or(raw.len());
    let line = raw[..cut].trim();
    (!line.is_empty()).then_some((line, false))
}

/// The comment prefix of settings `.fis` has no key for (see the [module docs](crate::fis)).
const EXTENSION: &str = "softvision:";

/// `value` without the quotes around it (fuzzylite drops every `'` on a line).
fn unquote(value: &str) -> &str {
    value.trim().trim_matches('\'').trim()
}

/// A variable or term name: kept as written when a rule can name it, otherwise what fuzzylite's
/// `Op::validName` makes of it (letters, digits, `_` and `.` only; `unnamed` if none is left).
fn fis_name(written: &str) -> String {
    let word = !written.is_empty()
        && !written
            .chars()
            .any(|c| c.is_whitespace() || matches!(c, '(' | ')' | '#' | '\''));
    if word {
        return written.to_string();
    }
    let valid: String = written
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.'))
        .collect();
    if valid.is_empty() {
        "unnamed".into()
    } else {
        valid
    }
}

/// The numbers of `[a b c]` (spaces or commas between them), each error at its own column.
fn fis_numbers(raw: &str, n: usize, value: &str) -> Result<Vec<f64>, Error> {
    value
        .split(|c: char| c.is_whitespace() || matches!(c, ',' | '[' | ']' | '\''))
        .filter(|w| !w.is_empty())
        .map(|w| {
            parse_number(w)
                .ok_or_else(|| Error::parse(n, column_of(raw, w), format!("'{w}' is not a number")))
        })
        .collect()
}

/// `'name':'type',[parameters]`, the value of an `MFk=` key.
fn fis_term(
    raw: &str,
    n: usize,
    value: &str,
    inputs: usize,
) -> Result<crate::variable::NamedTerm, Error> {
    let shape = || {
        Error::parse(
            n,
            column_of(raw, value),
            "expected 'name':'type',[parameters]",
        )
    };
    let (name, rest) = value.split_once(':').ok_or_else(shape)?;
    let (kind_text, params) = rest.split_once(',').ok_or_else(shape)?;
    let name = fis_name(unquote(name));
    let kind = unquote(kind_text);
    let at = |part: &str, m: String| Error::parse(n, column_of(raw, part), m);
    let term = if kind == "function" {
        let inner = params.trim().trim_start_matches('[').trim_end_matches(']');
        Term::Function(Formula::parse(inner).map_err(|e| at(params, e.to_string()))?)
    } else {
        let mut p = fis_numbers(raw, n, params)?;
        // MATLAB pads every parameter list of a variable with zeros to the longest one
        // (`'gaussmf',[0.2 0.5 0 0]`): zeros past what the type takes are padding
        let takes = match kind {
            "constant" => Some(1),
            "linear" => Some(inputs + 1),
            "discretemf" => None,
            _ => fixed_parameters(kind),
        };
        if let Some(k) = takes {
            while p.len() > k && p.last() == Some(&0.0) {
                p.pop();
            }
        }
        term_from_fis(kind, &p).map_err(|m| at(kind_text, format!("term '{name}': {m}")))?
    };
    Ok(crate::variable::NamedTerm { name, term })
}

/// `1.000 -2.200 0, 3 (0.5) : 1` -> rule text; `None` for a rule with no input index.
fn fis_rule<'a>(
    n: usize,
    raw: &str,
    line: &'a str,
    inputs: &[InputVariable],
    outputs: &[OutputVariable],
) -> Result<Option<String>, Error> {
    let at = |part: &str, m: String| Error::parse(n, column_of(raw, part), m);
    let shape = "expected 'input indices, output indices (weight) : connective'";
    let (lhs, rest) = line.split_once(',').ok_or_else(|| at(line, shape.into()))?;
    let (mid, conn) = rest
        .split_once(':')
        .ok_or_else(|| at(rest, "expected ': 1' (and) or ': 2' (or) at the end".into()))?;
    let (outs, weight) = match mid.split_once('(') {
        Some((o, w)) => (o, w.trim().trim_end_matches(')').trim()),
        None => (mid, ""),
    };
    fn split_codes(s: &str) -> impl Iterator<Item = &str> {
        s.split_whitespace()
    }
    let codes = |s: &'a str| -> Result<Vec<(f64, &'a str)>, Error> {
        split_codes(s)
            .map(|w| {
                parse_number(w)
                    .filter(|v| v.is_finite())
                    .map(|v| (v, w))
                    .ok_or_else(|| at(w, format!("'{w}' is not a term index")))
            })
            .collect()
    };
    let ins = codes(lhs)?;
    let outs_codes = codes(outs)?;
    if ins.len() != inputs.len() || outs_codes.len() != outputs.len() {
        return Err(at(
            line,
            format!(
                "a rule needs {} input and {} output indices, got {} and {}",
                inputs.len(),
                outputs.len(),
                ins.len(),
                outs_codes.len()
            ),
        ));
    }
    let conn = conn.trim();
    let connective = match parse_number(conn) {
        Some(1.0) => "and",
        Some(2.0) => "or",
        _ => {
            return Err(at(
                conn,
                format!("connective must be 1 (and) or 2 (or), got '{conn}'"),
            ))
        }
    };
    // fuzzylite's FisImporter: the integer part is the term, the fraction a hedge, the sign 'not'
    let proposition = |var: &str,
                       terms: &[crate::variable::NamedTerm],
                       (code, token): (f64, &str)|
     -> Result<Option<String>, Error> {
        if code == 0.0 {
            return Ok(None);
        }
        let magnitude = code.abs();
        let index = magnitude.floor();
        let fraction = magnitude - index;
        let hedge = FRACTION_HEDGES
            .iter()
            .find(|(f, _)| (fraction - f).abs() < 1e-6)
            .map(|(_, h)| *h)
            .ok_or_else(|| {
                at(
                    token,
                    format!(
                        "'{token}': no hedge is written as .{}",
                        &format!("{fraction:.3}")[2..]
                    ),
                )
            })?;
        let not = if code < 0.0 { "not " } else { "" };
        if hedge == "any" {
            if index != 0.0 {
                return Err(at(
                    token,
                    format!("'{token}': 'any' takes no term (write 0.99)"),
                ));
            }
            return Ok(Some(format!("{var} is {not}any")));
        }
        // an index past every term is an error below: the cast saturates, never wraps
        let k = index as usize;
        let term = k
            .checked_sub(1)
            .and_then(|k| terms.get(k))
            .ok_or_else(|| at(token, format!("'{var}' has no term {token}")))?;
        let hedge = if hedge.is_empty() {
            String::new()
        } else {
            format!("{hedge} ")
        };
        Ok(Some(format!("{var} is {not}{hedge}{}", term.name)))
    };
    let mut props = Vec::new();
    for (v, &code) in inputs.iter().zip(&ins) {
        props.extend(proposition(&v.name, &v.terms, code)?);
    }
    if props.is_empty() {
        // fuzzylite writes a rule whose antecedent reads only output variables with every
        // input index 0 (`0 0, 0 1 (1) : 2`); its importer keeps the rule unloaded, so it never
        // fires: skipped here likewise
        return Ok(None);
    }
    let mut concl = Vec::new();
    for (v, &code) in outputs.iter().zip(&outs_codes) {
        concl.extend(proposition(&v.name, &v.terms, code)?);
    }
    if concl.is_empty() {
        return Err(at(outs, "a rule needs at least one output".into()));
    }
    let w = if weight.is_empty() {
        1.0
    } else {
        parse_number(weight)
            .filter(|w| w.is_finite())
            .ok_or_else(|| at(weight, format!("weight '{weight}' is not a number")))?
    };
    let mut text = format!(
        "if {} then {}",
        props.join(&format!(" {connective} ")),
        concl.join(" and ")
    );
    if w != 1.0 {
        text.push_str(&format!(" with {}", format_number(w)));
    }
    Ok(Some(text))
}

/// The hedges a rule index's fraction encodes (fuzzylite's `FisImporter`; Octave's
/// fuzzy-logic-toolkit reads .05, .2, .3 and .4 the same way).
const FRACTION_HEDGES: [(f64, &str); 7] = [
    (0.0, ""),
    (0.01, "seldom"),
    (0.05, "somewhat"),
    (0.2, "very"),
    (0.3, "extremely"),
    (0.4, "very very"),
    (0.99, "any"),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fis_round_trip_keeps_answers() {
        let e = crate::examples::paper_servo_controller().unwrap();
        let fis = e.to_fis().unwrap();
        let back = Engine::from_fis(&fis).unwrap();
        assert_eq!(back.to_fis().unwrap(), fis);
        for x in [[-150.0, 2.0], [-12.0, 3.0], [40.0, 25.0]] {
            assert_eq!(
                e.evaluate_once(&x).unwrap(),
                back.evaluate_once(&x).unwrap()
            );
        }
        let m = crate::examples::mamdani_5x5x5(200).unwrap();
        let fis = m.to_fis().unwrap();
        assert!(fis.contains("Resolution=200"));
        let back = Engine::from_fis(&fis).unwrap();
        assert_eq!(back.to_fis().unwrap(), fis);
        assert_eq!(
            m.evaluate_once(&[0.3, -0.2, 0.7]).unwrap(),
            back.evaluate_once(&[0.3, -0.2, 0.7]).unwrap()
        );
    }

    #[test]
    fn reads_matlab_tipper() {
        let text = "[System]\nName='tipper'\nType='mamdani'\nVersion=2.0\nNumInputs=2\nNumOutputs=1\nNumRules=3\nAndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n\n[Input1]\nName='service'\nRange=[0 10]\nNumMFs=3\nMF1='poor':'gaussmf',[1.5 0]\nMF2='good':'gaussmf',[1.5 5]\nMF3='excellent':'gaussmf',[1.5 10]\n\n[Input2]\nName='food'\nRange=[0 10]\nNumMFs=2\nMF1='rancid':'trapmf',[0 0 1 3]\nMF2='delicious':'trapmf',[7 9 10 10]\n\n[Output1]\nName='tip'\nRange=[0 30]\nNumMFs=3\nMF1='cheap':'trimf',[0 5 10]\nMF2='average':'trimf',[10 15 20]\nMF3='generous':'trimf',[20 25 30]\n\n[Rules]\n1 1, 1 (1) : 2\n2 0, 2 (1) : 1\n3 2, 3 (1) : 2\n";
        let e = Engine::from_fis(text).unwrap();
        assert_eq!(
            e.rule_blocks()[0].rules[0],
            "if service is poor or food is rancid then tip is cheap"
        );
        assert_eq!(e.inputs()[0].terms[1].term, Term::gaussian(5.0, 1.5));
        let bad = text.replace("[1.5 5]", "[1.5 x]");
        assert_eq!(
            Engine::from_fis(&bad).unwrap_err().position().map(|p| p.0),
            Some(19)
        );
        let bad = text.replace("2 0, 2 (1) : 1", "2 0, 7 (1) : 1");
        assert_eq!(
            Engine::from_fis(&bad).unwrap_err().position().map(|p| p.0),
            Some(39)
        );
    }

    #[test]
    fn refuses_what_fis_cannot_hold() {
        let e = Engine::from_fll(
            "Engine: x\nInputVariable: a\n  range: 0 1\n  term: lo Triangle 0 0 1\nOutputVariable: y\n  range: 0 1\n  aggregation: Maximum\n  defuzzifier: Centroid 100\n  term: lo Triangle 0 0 1\nRuleBlock: b\n  conjunction: Minimum\n  disjunction: Maximum\n  implication: Minimum\n  activation: General\n  rule: if a is seldom very lo then y is lo\n",
        )
        .unwrap();
        let err = e.to_fis().unwrap_err();
        assert!(err.to_string().contains("hedge"), "{err}");
    }

    /// fuzzylite 6's export of a two-input engine, with MATLAB's and Octave's habits mixed in.
    const FUZZYLITE_DIALECT: &str = "#Code automatically generated with fuzzylite 6.0.\n\n[System]\nName='dialects'\nType='mamdani'\nVersion=6.0\nNumInputs=2\nNumOutputs=1\nNumRules=4\nNumMFs=7\nAndMethod = 'einstein_product'\nOrMethod='einstein_sum'  // fuzzylite's comment\nImpMethod='algebraic_product'\nAggMethod='sum'\nDefuzzMethod='centroid'\n\n## Octave's comment\n[Input 1]\nName='food quality'\nRange=[0.000 10.000]\nNumMFs=3\nMF1='bad':'trimf',[0 0 5 0]\nMF2='good':'gaussmf',[2 10 0 0]\nMF3='bad':'trapmf',[5 6 7 8]\n\n[Input2]\nName='service'\nRange=[0 10]\nNumMFs=2\nMF1='poor':'gaussmf',[1.5 0 0.5]\nMF2='good':'Arc',[5 10]\n\n[Output1]\nName='tip'\nRange=[0 30]\nNumMFs=2\nMF1='low':'binarymf,[10 -1]\nMF2='high':'trimf',[10 20 30]\n\n[Rules]\n1.000 -2.200 , 1.000 (0.500) : 2\n2.050 0.990 , -2.300 (1.000) : 1\n0.000 1.010 , 2.400 (1) : 1\n0.000 0.000 , 1.000 (1.000) : 1\n";

    #[test]
    fn reads_fuzzylite_and_octave_dialects() {
        let e = Engine::from_fis(FUZZYLITE_DIALECT).unwrap();
        let b = &e.rule_blocks()[0];
        assert_eq!(b.conjunction, Some(TNorm::EinsteinProduct));
        assert_eq!(b.disjunction, Some(SNorm::EinsteinSum));
        assert_eq!(b.implication, Some(TNorm::AlgebraicProduct));
        assert_eq!(e.outputs()[0].aggregation, Some(SNorm::UnboundedSum));
        // a name no rule could spell becomes fuzzylite's valid name
        assert_eq!(e.inputs()[0].name, "foodquality");
        // zeros past what the type takes are MATLAB's padding; one more number is a height
        let food = &e.inputs()[0].terms;
        assert_eq!(food[1].term, Term::gaussian(10.0, 2.0));
        assert_eq!(
            e.inputs()[1].terms[0].term,
            Term::from_parameters("Gaussian", &[0.0, 1.5, 0.5]).unwrap()
        );
        assert_eq!(
            e.inputs()[1].terms[1].term,
            Term::from_parameters("Arc", &[5.0, 10.0]).unwrap()
        );
        // the repeated name 'bad' reaches the last term of the name; the first is renamed
        assert_eq!(food[0].name, "bad_1");
        assert_eq!(food[2].name, "bad");
        assert_eq!(
            b.rules,
            [
                "if foodquality is bad or service is not very good then tip is low with 0.5",
                "if foodquality is somewhat good and service is any then tip is not extremely high",
                "if service is seldom poor then tip is very very high",
            ],
            "the rule with no input index never fires in fuzzylite and is skipped"
        );
        // hedges, 'any' and padding survive a round trip through the writer
        let fis = e.to_fis().unwrap();
        let back = Engine::from_fis(&fis).unwrap();
        assert_eq!(back.rule_blocks()[0].rules, b.rules);
        assert_eq!(back.to_fis().unwrap(), fis);
        for x in [[1.0, 2.0], [6.5, 9.0], [9.0, 0.5]] {
            assert_eq!(
                e.evaluate_once(&x).unwrap(),
                back.evaluate_once(&x).unwrap()
            );
        }
    }

    #[test]
    fn the_writer_uses_only_keys_every_reader_knows() {
        let fll = "Engine: w\nInputVariable: a\n  range: 0 1\n  lock-range: true\n  term: lo Triangle 0 0 1\nOutputVariable: y\n  enabled: false\n  range: 0 1\n  lock-range: true\n  aggregation: Maximum\n  defuzzifier: Centroid 250\n  default: 0.5\n  lock-previous: true\n  term: lo Triangle 0 0 1\nRuleBlock:\n  implication: Minimum\n  activation: General\n  rule: if a is lo then y is lo\n";
        let e = Engine::from_fll(fll).unwrap();
        let fis = e.to_fis().unwrap();
        // Octave's readfis reads these keys in this order and no others
        let keys: Vec<&str> = fis
            .lines()
            .filter(|l| !l.starts_with('%') && l.contains('='))
            .map(|l| l.split('=').next().unwrap())
            .collect();
        assert_eq!(
            keys,
            [
                "Name",
                "Type",
                "Version",
                "NumInputs",
                "NumOutputs",
                "NumRules",
                "AndMethod",
                "OrMethod",
                "ImpMethod",
                "AggMethod",
                "DefuzzMethod",
                "Name",
                "Range",
                "NumMFs",
                "MF1",
                "Name",
                "Range",
                "NumMFs",
                "MF1"
            ]
        );
        // Octave's evalfis calls AndMethod for a one-input rule: `min`, with `''` in a comment
        assert!(fis.contains("AndMethod='min'\nOrMethod=''\n"), "{fis}");
        assert!(fis.contains("% softvision: AndMethod=''\n"), "{fis}");
        assert!(fis.contains("% softvision: Resolution=250\n"), "{fis}");
        let back = Engine::from_fis(&fis).unwrap();
        assert_eq!(back.to_fis().unwrap(), fis);
        assert_eq!(back.to_fll(), e.to_fll());
    }

    /// Octave's `evalfis` fails with "str2func: invalid function name" on `''` wherever it
    /// calls the operator: AndMethod for rules of connection 1, AggMethod when two Sugeno rules
    /// give the same singleton (the paper's controller at any input). The writer names what the engine computes there and restores its own
    /// setting from a comment.
    #[test]
    fn operators_octave_calls_are_never_empty() {
        let servo = crate::examples::paper_servo_controller().unwrap();
        let fis = servo.to_fis().unwrap();
        assert!(fis.contains("Type='sugeno'\n"), "{fis}");
        assert!(fis.contains("AndMethod='min'\n"), "{fis}");
        // a weighted defuzzifier counts every rule: MATLAB's Sugeno `sum`; Octave ignores
        // ImpMethod for Sugeno systems, so `''` stays
        assert!(fis.contains("ImpMethod=''\nAggMethod='sum'\n"), "{fis}");
        assert!(fis.contains("% softvision: AggMethod=''\n"), "{fis}");
        let back = Engine::from_fis(&fis).unwrap();
        assert_eq!(back.to_fis().unwrap(), fis);
        // .fis holds no description, block name or weighted type: compare what the keys hold
        assert_eq!(back.outputs()[0].aggregation, None);
        assert_eq!(back.rule_blocks()[0].implication, None);
        assert_eq!(back.rule_blocks()[0].conjunction, Some(TNorm::Minimum));

        // a Mamdani block with no conjunction: its one-input rules evaluate as with `min`
        let fll = "Engine: m\nInputVariable: a\n  range: 0 1\n  term: lo Triangle 0 0.2 1\n  term: hi Triangle 0 0.8 1\nOutputVariable: y\n  range: 0 1\n  aggregation: Maximum\n  defuzzifier: Centroid\n  term: lo Triangle 0 0.2 1\n  term: hi Triangle 0 0.8 1\nRuleBlock:\n  implication: Minimum\n  activation: General\n  rule: if a is lo then y is lo\n  rule: if a is hi then y is hi\n";
        let e = Engine::from_fll(fll).unwrap();
        let fis = e.to_fis().unwrap();
        assert!(
            fis.contains("AndMethod='min'\nOrMethod=''\nImpMethod='min'\nAggMethod='max'\n"),
            "{fis}"
        );
        assert!(
            fis.contains("DefuzzMethod='centroid'\n% softvision: AndMethod=''\n\n"),
            "{fis}"
        );
        let back = Engine::from_fis(&fis).unwrap();
        assert_eq!(back.to_fll(), e.to_fll());
        // the engine with the operators named evaluates as the one without
        let named = Engine::from_fis(&fis.replace("% softvision: ", "% ")).unwrap();
        for x in [0.05, 0.3, 0.5, 0.7, 0.95] {
            assert_eq!(
                named.evaluate_once(&[x]).unwrap(),
                e.evaluate_once(&[x]).unwrap()
            );
        }
        // and a Sugeno engine read with `sum` evaluates as the one with none
        let summed =
            Engine::from_fis(&servo.to_fis().unwrap().replace("% softvision: ", "% ")).unwrap();
        for x in [
            [-150.0, 1.0],
            [-37.0, 13.0],
            [0.0, 0.0],
            [12.5, 29.0],
            [100.0, 17.0],
        ] {
            assert_eq!(
                summed.evaluate_once(&x).unwrap(),
                servo.evaluate_once(&x).unwrap()
            );
        }
    }

    #[test]
    fn errors_carry_line_and_column() {
        let at = |text: &str| Engine::from_fis(text).unwrap_err().position();
        let base = FUZZYLITE_DIALECT;
        // a parameter: line 22 `MF1='bad':'trimf',[0 0 5 0]`, the third number
        let bad = base.replace("[0 0 5 0]", "[0 0 x 0]");
        assert_eq!(at(&bad), Some((22, 24)));
        // a rule index past the terms: line 41, the second token
        let bad = base.replace(
            "1.000 -2.200 , 1.000 (0.500)",
            "1.000 -7.200 , 1.000 (0.500)",
        );
        assert_eq!(at(&bad), Some((41, 7)));
        // a fraction that is no hedge
        let bad = base.replace("2.050 0.990 ,", "2.070 0.990 ,");
        assert_eq!(at(&bad), Some((42, 1)));
        // an unknown key, at the key after the indent
        let bad = base.replace("NumMFs=2\nMF1='poor'", "  Colour=2\nMF1='poor'");
        assert_eq!(at(&bad), Some((29, 3)));
        // an unknown operator, at its value
        let bad = base.replace("ImpMethod='algebraic_product'", "ImpMethod='lukasiewicz'");
        assert_eq!(at(&bad), Some((13, 11)));
        // the connective
        let bad = base.replace("(0.500) : 2", "(0.500) : 3");
        assert_eq!(at(&bad), Some((41, 32)));
    }

    #[test]
    fn empty_and_comment_only_files_are_no_engine() {
        for text in [
            "",
            "\n\n",
            "% only a comment\n",
            "# fuzzylite's header\n  % and more\n",
        ] {
            assert_eq!(
                Engine::from_fis(text).unwrap_err(),
                Error::NoEngine,
                "{text:?}"
            );
        }
        for text in ["", "  \n", "# a comment\n\n# another\n"] {
            assert_eq!(
                Engine::from_fll(text).unwrap_err(),
                Error::NoEngine,
                "{text:?}"
            );
        }
    }
}
