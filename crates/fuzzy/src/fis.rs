//! MATLAB / Octave Fuzzy Inference System (`.fis`) files, read and written.
//!
//! The format has one rule base with one `and`, `or`, implication, aggregation and defuzzifier
//! for the whole system, and rules as index rows `1 -2 0, 3 (0.5) : 1` (input terms, 0 = not
//! mentioned, negative = `not`; output terms; weight; 1 = and, 2 = or). Membership functions use
//! MATLAB's names and parameter orders (`gaussmf [σ c]`, `gbellmf [a b c]`, …); fuzzylite's extra
//! terms are written with fuzzylite's extension names (`rectmf`, `cosinemf`, `spikemf`,
//! `concavemf`, `rampmf`, `binarymf`, `discretemf`, `function`), and a term height other than 1 is
//! an extra last parameter, as fuzzylite does. Settings MATLAB has no key for are written only
//! when they differ from MATLAB's behaviour: `Resolution=` in `[System]` (integral
//! defuzzifiers; default 100), and `LockRange=`, `Enabled=`, `Default=`, `LockPrevious=` per
//! variable.
//!
//! What `.fis` cannot hold makes [`Engine::to_fis`] fail with a message naming it: several rule
//! blocks, an activation other than General, per-output defuzzifiers or aggregations that
//! differ, and rules other than a flat `and` (or flat `or`) of input propositions with at most
//! `not` (other hedges, parentheses, output variables in antecedents, consequent hedges).

use crate::engine::Engine;
use crate::fll::{format_number, parse_number};
use crate::formula::Formula;
use crate::norm::{Hedge, SNorm, TNorm};
use crate::rule::{Expression, VariableRef};
use crate::term::Term;
use crate::variable::{
    Activation, Defuzzifier, InputVariable, OutputVariable, RuleBlock, WeightedKind,
};
use crate::Error;

fn tnorm_name(t: Option<TNorm>) -> String {
    match t {
        None => "none".into(),
        Some(TNorm::Minimum) => "min".into(),
        Some(TNorm::AlgebraicProduct) => "prod".into(),
        Some(other) => other.name().into(),
    }
}

fn snorm_name(s: Option<SNorm>) -> String {
    match s {
        None => "none".into(),
        Some(SNorm::Maximum) => "max".into(),
        Some(SNorm::AlgebraicSum) => "probor".into(),
        Some(SNorm::UnboundedSum) => "sum".into(),
        Some(other) => other.name().into(),
    }
}

fn parse_tnorm(s: &str) -> Option<Option<TNorm>> {
    Some(match s {
        "" | "none" => None,
        "min" => Some(TNorm::Minimum),
        "prod" => Some(TNorm::AlgebraicProduct),
        other => Some(TNorm::from_name(other)?),
    })
}

fn parse_snorm(s: &str) -> Option<Option<SNorm>> {
    Some(match s {
        "" | "none" => None,
        "max" => Some(SNorm::Maximum),
        "probor" => Some(SNorm::AlgebraicSum),
        "sum" => Some(SNorm::UnboundedSum),
        other => Some(SNorm::from_name(other)?),
    })
}

/// `(MATLAB name, parameters in MATLAB order)` of a term.
fn term_to_fis(t: &Term) -> (&'static str, String) {
    let nums = |v: &[f64]| {
        v.iter()
            .map(|x| format_number(*x))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let h = |height: f64, mut v: Vec<f64>| {
        if height != 1.0 {
            v.push(height);
        }
        nums(&v)
    };
    match t {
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
        Term::Arc { start, end, height } => ("arcmf", h(*height, vec![*start, *end])),
        Term::SemiEllipse { start, end, height } => {
            ("semiellipsemf", h(*height, vec![*start, *end]))
        }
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
    }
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
        other => return Err(format!("unknown membership function '{other}'")),
    };
    Term::from_parameters(name, &params)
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
        let _ = writeln!(s, "AndMethod='{}'", tnorm_name(block.conjunction));
        let _ = writeln!(s, "OrMethod='{}'", snorm_name(block.disjunction));
        let _ = writeln!(s, "ImpMethod='{}'", tnorm_name(block.implication));
        let _ = writeln!(s, "AggMethod='{}'", snorm_name(aggregation));
        let _ = writeln!(
            s,
            "DefuzzMethod='{}'",
            defuzzifier.as_ref().map_or("none", defuzzifier_name)
        );
        if let Some(r) = defuzzifier.and_then(|d| d.resolution()) {
            if r != 100 {
                let _ = writeln!(s, "Resolution={r}");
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
                let _ = writeln!(s, "LockRange=1");
            }
            if !v.enabled {
                let _ = writeln!(s, "Enabled=0");
            }
            let _ = writeln!(s, "NumMFs={}", v.terms.len());
            for (j, t) in v.terms.iter().enumerate() {
                let (kind, p) = term_to_fis(&t.term);
                let _ = writeln!(s, "MF{}='{}':'{}',[{}]", j + 1, t.name, kind, p);
            }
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
                let _ = writeln!(s, "LockRange=1");
            }
            if !v.enabled {
                let _ = writeln!(s, "Enabled=0");
            }
            if !v.default_value.is_nan() {
                let _ = writeln!(s, "Default={}", format_number(v.default_value));
            }
            if v.lock_previous {
                let _ = writeln!(s, "LockPrevious=1");
            }
            let _ = writeln!(s, "NumMFs={}", v.terms.len());
            for (j, t) in v.terms.iter().enumerate() {
                let (kind, p) = term_to_fis(&t.term);
                let _ = writeln!(s, "MF{}='{}':'{}',[{}]", j + 1, t.name, kind, p);
            }
        }
        let _ = writeln!(s, "\n[Rules]");
        for (rule, text) in self.rules(0).iter().zip(&block.rules) {
            let mut ins = vec![0i64; self.inputs().len()];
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
                let (negated, index) = match (p.hedges.as_slice(), p.term) {
                    ([], Some(t)) => (false, t as i64 + 1),
                    ([Hedge::Not], Some(t)) => (true, t as i64 + 1),
                    ([Hedge::Any], None) => (false, 0),
                    _ => {
                        return Err(not_fis(format!(
                            "rule '{text}' uses a hedge other than 'not'"
                        )))
                    }
                };
                if ins[i] != 0 {
                    return Err(not_fis(format!(
                        "rule '{text}' mentions input '{}' twice",
                        self.inputs()[i].name
                    )));
                }
                ins[i] = if negated { -index } else { index };
            }
            let mut outs = vec![0i64; outputs.len()];
            for c in &rule.consequent {
                if !c.hedges.is_empty() {
                    return Err(not_fis(format!(
                        "rule '{text}' has a hedge in its consequent"
                    )));
                }
                if outs[c.output] != 0 {
                    return Err(not_fis(format!(
                        "rule '{text}' concludes output '{}' twice",
                        outputs[c.output].name
                    )));
                }
                outs[c.output] = c.term as i64 + 1;
            }
            let join = |v: &[i64]| {
                v.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            let _ = writeln!(
                s,
                "{}, {} ({}) : {}",
                join(&ins),
                join(&outs),
                format_number(rule.weight),
                connective
            );
        }
        Ok(s)
    }

    /// Reads a MATLAB/Octave `.fis` file.
    ///
    /// # Errors
    /// [`Error::Parse`] with the line and column of what is wrong.
    pub fn from_fis(text: &str) -> Result<Engine, Error> {
        #[derive(Default)]
        struct System {
            name: String,
            kind: String,
            and: Option<TNorm>,
            or: Option<SNorm>,
            imp: Option<TNorm>,
            agg: Option<SNorm>,
            defuzz: String,
            resolution: usize,
        }
        let mut sys = System {
            and: Some(TNorm::Minimum),
            or: Some(SNorm::Maximum),
            imp: Some(TNorm::Minimum),
            agg: Some(SNorm::Maximum),
            defuzz: "centroid".into(),
            resolution: 100,
            kind: "mamdani".into(),
            ..Default::default()
        };
        enum Section {
            None,
            System,
            Input(usize),
            Output(usize),
            Rules,
        }
        let mut section = Section::None;
        let mut inputs: Vec<InputVariable> = Vec::new();
        let mut outputs: Vec<OutputVariable> = Vec::new();
        let mut rule_lines: Vec<(usize, String)> = Vec::new();
        let mut any = false;
        for (i, raw) in text.lines().enumerate() {
            let n = i + 1;
            // MATLAB comments with `%`; fuzzylite's exporter starts every file with `#` lines
            let content = match raw.find(['%', '#']) {
                Some(k) => &raw[..k],
                None => raw,
            };
            let line = content.trim();
            if line.is_empty() {
                continue;
            }
            any = true;
            let indent = content.len() - content.trim_start().len();
            let err = |col: usize, m: String| Error::parse(n, indent + col, m);
            if line.starts_with('[') {
                section = match line {
                    "[System]" => Section::System,
                    "[Rules]" => Section::Rules,
                    s if s.starts_with("[Input") && s.ends_with(']') => {
                        let k: usize = s[6..s.len() - 1]
                            .parse()
                            .map_err(|_| err(1, format!("bad section '{s}'")))?;
                        if k != inputs.len() + 1 {
                            return Err(err(
                                1,
                                format!("expected [Input{}], found {s}", inputs.len() + 1),
                            ));
                        }
                        inputs.push(InputVariable::new(format!("input{k}"), 0.0, 1.0));
                        Section::Input(k - 1)
                    }
                    s if s.starts_with("[Output") && s.ends_with(']') => {
                        let k: usize = s[7..s.len() - 1]
                            .parse()
                            .map_err(|_| err(1, format!("bad section '{s}'")))?;
                        if k != outputs.len() + 1 {
                            return Err(err(
                                1,
                                format!("expected [Output{}], found {s}", outputs.len() + 1),
                            ));
                        }
                        outputs.push(OutputVariable::new(format!("output{k}"), 0.0, 1.0));
                        Section::Output(k - 1)
                    }
                    s => return Err(err(1, format!("unknown section '{s}'"))),
                };
                continue;
            }
            if let Section::Rules = section {
                rule_lines.push((n, content.to_string()));
                continue;
            }
            let Some(eq) = line.find('=') else {
                return Err(err(1, format!("expected 'Key=value', found '{line}'")));
            };
            let key = line[..eq].trim();
            let raw_value = line[eq + 1..].trim();
            let vcol = eq + 2 + (line[eq + 1..].len() - line[eq + 1..].trim_start().len());
            let value = raw_value.trim_matches('\'');
            let int = |v: &str| {
                v.parse::<i64>()
                    .map_err(|_| err(vcol, format!("{key} must be an integer, got '{v}'")))
            };
            let flag = |v: &str| -> Result<bool, Error> { Ok(int(v)? != 0) };
            let numbers = |v: &str| -> Result<Vec<f64>, Error> {
                let inner = v.trim().trim_start_matches('[').trim_end_matches(']');
                inner
                    .split(|c: char| c.is_whitespace() || c == ',')
                    .filter(|w| !w.is_empty())
                    .map(|w| {
                        parse_number(w).ok_or_else(|| err(vcol, format!("'{w}' is not a number")))
                    })
                    .collect()
            };
            match section {
                Section::None => return Err(err(1, "expected the [System] section first".into())),
                Section::Rules => {}
                Section::System => match key {
                    "Name" => sys.name = value.to_string(),
                    "Type" => sys.kind = value.to_ascii_lowercase(),
                    "Version" | "NumInputs" | "NumOutputs" | "NumRules" => {}
                    "AndMethod" => {
                        sys.and = parse_tnorm(value)
                            .ok_or_else(|| err(vcol, format!("unknown AndMethod '{value}'")))?
                    }
                    "OrMethod" => {
                        sys.or = parse_snorm(value)
                            .ok_or_else(|| err(vcol, format!("unknown OrMethod '{value}'")))?
                    }
                    "ImpMethod" => {
                        sys.imp = parse_tnorm(value)
                            .ok_or_else(|| err(vcol, format!("unknown ImpMethod '{value}'")))?
                    }
                    "AggMethod" => {
                        sys.agg = parse_snorm(value)
                            .ok_or_else(|| err(vcol, format!("unknown AggMethod '{value}'")))?
                    }
                    "DefuzzMethod" => sys.defuzz = value.to_string(),
                    "Resolution" => {
                        sys.resolution = usize::try_from(int(value)?)
                            .ok()
                            .filter(|r| *r > 0)
                            .ok_or_else(|| err(vcol, "Resolution must be positive".into()))?
                    }
                    _ => return Err(err(1, format!("unknown [System] key '{key}'"))),
                },
                Section::Input(k) | Section::Output(k) => {
                    let is_input = matches!(section, Section::Input(_));
                    match key {
                        "Name" | "Range" | "LockRange" | "Enabled" | "NumMFs" => {}
                        "Default" | "LockPrevious" if !is_input => {}
                        _ if key.starts_with("MF") => {}
                        _ => return Err(err(1, format!("unknown key '{key}'"))),
                    }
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
                        "Name" => *name = value.to_string(),
                        "Range" => {
                            let r = numbers(raw_value)?;
                            if r.len() != 2 {
                                return Err(err(
                                    vcol,
                                    format!("Range needs two numbers, got {}", r.len()),
                                ));
                            }
                            (*range.0, *range.1) = (r[0], r[1]);
                        }
                        "LockRange" => *lock = flag(value)?,
                        "Enabled" => *enabled = flag(value)?,
                        "NumMFs" => {}
                        "Default" => {
                            outputs[k].default_value = parse_number(value)
                                .ok_or_else(|| err(vcol, format!("'{value}' is not a number")))?
                        }
                        "LockPrevious" => outputs[k].lock_previous = flag(value)?,
                        _ => {
                            // MFk='name':'type',[params]
                            let parts: Vec<&str> = raw_value.splitn(2, ':').collect();
                            let rest = parts.get(1).ok_or_else(|| {
                                err(vcol, "expected 'name':'type',[parameters]".into())
                            })?;
                            let (kind, params) = rest.split_once(',').ok_or_else(|| {
                                err(vcol, "expected 'name':'type',[parameters]".into())
                            })?;
                            let term_name = parts[0].trim().trim_matches('\'').to_string();
                            let kind = kind.trim().trim_matches('\'');
                            let term = if kind == "function" {
                                let inner =
                                    params.trim().trim_start_matches('[').trim_end_matches(']');
                                Term::Function(
                                    Formula::parse(inner).map_err(|e| err(vcol, e.to_string()))?,
                                )
                            } else {
                                term_from_fis(kind, &numbers(params)?)
                                    .map_err(|m| err(vcol, format!("term '{term_name}': {m}")))?
                            };
                            terms.push(crate::variable::NamedTerm {
                                name: term_name,
                                term,
                            });
                        }
                    }
                }
            }
        }
        if !any {
            return Err(Error::NoEngine);
        }
        let weighted = |k| match sys.defuzz.as_str() {
            "wtsum" => Defuzzifier::WeightedSum(k),
            _ => Defuzzifier::WeightedAverage(k),
        };
        let defuzzifier = match sys.defuzz.as_str() {
            "centroid" => Defuzzifier::Centroid {
                resolution: sys.resolution,
            },
            "bisector" => Defuzzifier::Bisector {
                resolution: sys.resolution,
            },
            "mom" => Defuzzifier::MeanOfMaximum {
                resolution: sys.resolution,
            },
            "lom" => Defuzzifier::LargestOfMaximum {
                resolution: sys.resolution,
            },
            "som" => Defuzzifier::SmallestOfMaximum {
                resolution: sys.resolution,
            },
            // Automatic: Takagi-Sugeno for Constant/Linear/Function terms, Tsukamoto otherwise
            "wtaver" | "wtsum" => weighted(WeightedKind::Automatic),
            other => {
                return Err(Error::parse(
                    1,
                    1,
                    format!("unknown DefuzzMethod '{other}'"),
                ))
            }
        };
        for o in &mut outputs {
            o.defuzzifier = Some(defuzzifier);
            o.aggregation = sys.agg; // kept as written, like fuzzylite (weighted defuzzifiers ignore it)
        }
        let mut block = RuleBlock::new("");
        block.conjunction = sys.and;
        block.disjunction = sys.or;
        block.implication = sys.imp;
        for (n, line) in &rule_lines {
            block.rules.push(fis_rule(*n, line, &inputs, &outputs)?);
        }
        Engine::new(sys.name, inputs, outputs, vec![block]).map_err(|e| match e {
            Error::Parse { .. } => e,
            other => Error::parse(1, 1, other.to_string()),
        })
    }
}

/// `1 -2 0, 3 (0.5) : 1` -> rule text.
fn fis_rule(
    n: usize,
    line: &str,
    inputs: &[InputVariable],
    outputs: &[OutputVariable],
) -> Result<String, Error> {
    let err = |m: String| Error::parse(n, 1, m);
    let (lhs, rest) = line
        .split_once(',')
        .ok_or_else(|| err("expected 'inputs, outputs (weight) : connective'".into()))?;
    let (mid, conn) = rest
        .split_once(':')
        .ok_or_else(|| err("expected ': 1' (and) or ': 2' (or) at the end".into()))?;
    let (outs, weight) = match mid.split_once('(') {
        Some((o, w)) => (o, w.trim().trim_end_matches(')').trim()),
        None => (mid, "1"),
    };
    let ints = |s: &str| -> Result<Vec<i64>, Error> {
        s.split_whitespace()
            .map(|w| {
                w.parse::<i64>()
                    .map_err(|_| err(format!("'{w}' is not a term index")))
            })
            .collect()
    };
    let ins = ints(lhs)?;
    let outs = ints(outs)?;
    if ins.len() != inputs.len() || outs.len() != outputs.len() {
        return Err(err(format!(
            "a rule needs {} input and {} output indices, got {} and {}",
            inputs.len(),
            outputs.len(),
            ins.len(),
            outs.len()
        )));
    }
    let connective = match conn.trim() {
        "1" => "and",
        "2" => "or",
        c => {
            return Err(err(format!(
                "connective must be 1 (and) or 2 (or), got '{c}'"
            )))
        }
    };
    let term = |terms: &[crate::variable::NamedTerm], var: &str, k: i64| -> Result<String, Error> {
        let idx = k.unsigned_abs() as usize;
        terms
            .get(idx - 1)
            .map(|t| t.name.clone())
            .ok_or_else(|| err(format!("'{var}' has no term {idx}")))
    };
    let mut props = Vec::new();
    for (v, &k) in inputs.iter().zip(&ins) {
        if k == 0 {
            continue;
        }
        let t = term(&v.terms, &v.name, k)?;
        props.push(format!(
            "{} is {}{}",
            v.name,
            if k < 0 { "not " } else { "" },
            t
        ));
    }
    if props.is_empty() {
        let v = inputs
            .first()
            .ok_or_else(|| err("a rule needs an input".into()))?;
        props.push(format!("{} is any", v.name));
    }
    let mut concl = Vec::new();
    for (v, &k) in outputs.iter().zip(&outs) {
        if k == 0 {
            continue;
        }
        let t = term(&v.terms, &v.name, k)?;
        concl.push(format!(
            "{} is {}{}",
            v.name,
            if k < 0 { "not " } else { "" },
            t
        ));
    }
    if concl.is_empty() {
        return Err(err("a rule needs at least one output".into()));
    }
    let w =
        parse_number(weight).ok_or_else(|| err(format!("weight '{weight}' is not a number")))?;
    let mut text = format!(
        "if {} then {}",
        props.join(&format!(" {connective} ")),
        concl.join(" and ")
    );
    if w != 1.0 {
        text.push_str(&format!(" with {}", format_number(w)));
    }
    Ok(text)
}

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
            "Engine: x\nInputVariable: a\n  range: 0 1\n  term: lo Triangle 0 0 1\nOutputVariable: y\n  range: 0 1\n  aggregation: Maximum\n  defuzzifier: Centroid 100\n  term: lo Triangle 0 0 1\nRuleBlock: b\n  conjunction: Minimum\n  disjunction: Maximum\n  implication: Minimum\n  activation: General\n  rule: if a is very lo then y is lo\n",
        )
        .unwrap();
        let err = e.to_fis().unwrap_err();
        assert!(err.to_string().contains("hedge"), "{err}");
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
