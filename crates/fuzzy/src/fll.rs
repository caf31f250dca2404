//! The FuzzyLite Language (FLL): fuzzylite's text format, read and written.
//!
//! ```text
//! Engine: servo
//! InputVariable: Error
//!   enabled: true
//!   range: -160 160
//!   lock-range: false
//!   term: NL Triangle -160 -160 -107
//! OutputVariable: Correction
//!   range: -40 40
//!   aggregation: none
//!   defuzzifier: WeightedAverage TakagiSugeno
//!   default: nan
//!   lock-previous: false
//!   term: NL Constant -40
//! RuleBlock: servo
//!   conjunction: Minimum
//!   disjunction: Maximum
//!   implication: none
//!   activation: General
//!   rule: if Error is NL then Correction is NL
//! ```
//!
//! Reading accepts everything fuzzylite's `FllImporter` does (comments after `#`, any
//! indentation, keys in any order, `none` for a missing operator). Every error is an
//! [`Error::Parse`] with the 1-based line and column of the offending text — including rule and
//! term errors and duplicate names found while the engine is built. Writing produces fuzzylite's
//! layout with numbers in Rust's shortest round-trip form, so `from_fll(to_fll(e))` gives the same
//! engine and the same text again.

use crate::engine::Engine;
use crate::formula::Formula;
use crate::norm::{SNorm, TNorm};
use crate::rule::Rule;
use crate::term::Term;
use crate::variable::{
    Activation, Comparator, Defuzzifier, InputVariable, NamedTerm, OutputVariable, RuleBlock,
};
use crate::Error;

/// A number as FLL writes it: shortest round-trip decimal, `nan`, `inf`, `-inf`.
pub fn format_number(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x == f64::INFINITY {
        "inf".into()
    } else if x == f64::NEG_INFINITY {
        "-inf".into()
    } else if x == 0.0 {
        "0".into() // also for -0.0, which fuzzylite cannot tell apart
    } else {
        format!("{x}")
    }
}

pub(crate) fn parse_number(s: &str) -> Option<f64> {
    match s {
        "nan" | "NaN" | "-nan" => Some(f64::NAN),
        "inf" | "+inf" | "Inf" | "infinity" => Some(f64::INFINITY),
        "-inf" | "-Inf" | "-infinity" => Some(f64::NEG_INFINITY),
        _ => s.parse::<f64>().ok().filter(|v| v.is_finite()),
    }
}

#[derive(Debug, Clone, Copy)]
struct Line<'a> {
    number: usize,
    key: &'a str,
    value: &'a str,
    /// 1-based column where `value` starts.
    value_column: usize,
}

fn lines(text: &str) -> Result<Vec<Line<'_>>, Error> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let number = i + 1;
        let content = match raw.find('#') {
            Some(k) => &raw[..k],
            None => raw,
        };
        if content.trim().is_empty() {
            continue;
        }
        let Some(colon) = content.find(':') else {
            let col = content.len() - content.trim_start().len() + 1;
            return Err(Error::parse(
                number,
                col,
                format!("expected 'key: value', found '{}'", content.trim()),
            ));
        };
        let key = content[..colon].trim();
        let after = &content[colon + 1..];
        let value = after.trim();
        let lead = after.len() - after.trim_start().len();
        out.push(Line {
            number,
            key,
            value,
            value_column: colon + 2 + lead,
        });
    }
    Ok(out)
}

fn boolean(l: &Line<'_>) -> Result<bool, Error> {
    match l.value {
        "true" => Ok(true),
        "false" => Ok(false),
        v => Err(Error::parse(
            l.number,
            l.value_column,
            format!("'{}' must be true or false, found '{v}'", l.key),
        )),
    }
}

/// Splits `value` into words with their 1-based columns (offset by `column`).
fn words(value: &str, column: usize) -> Vec<(&str, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in value.char_indices() {
        if c.is_whitespace() {
            if let Some(s) = start.take() {
                out.push((&value[s..i], column + s));
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push((&value[s..], column + s));
    }
    out
}

fn number(l: &Line<'_>, word: (&str, usize)) -> Result<f64, Error> {
    parse_number(word.0)
        .ok_or_else(|| Error::parse(l.number, word.1, format!("'{}' is not a number", word.0)))
}

fn range(l: &Line<'_>) -> Result<(f64, f64), Error> {
    let w = words(l.value, l.value_column);
    if w.len() != 2 {
        return Err(Error::parse(
            l.number,
            l.value_column,
            format!("range needs two numbers, found '{}'", l.value),
        ));
    }
    Ok((number(l, w[0])?, number(l, w[1])?))
}

fn tnorm(l: &Line<'_>) -> Result<Option<TNorm>, Error> {
    if l.value == "none" || l.value.is_empty() {
        return Ok(None);
    }
    TNorm::from_name(l.value).map(Some).ok_or_else(|| {
        let known: Vec<_> = TNorm::ALL.iter().map(|t| t.name()).collect();
        Error::parse(
            l.number,
            l.value_column,
            format!(
                "unknown t-norm '{}'; use one of {} or none",
                l.value,
                known.join(", ")
            ),
        )
    })
}

fn snorm(l: &Line<'_>) -> Result<Option<SNorm>, Error> {
    if l.value == "none" || l.value.is_empty() {
        return Ok(None);
    }
    SNorm::from_name(l.value).map(Some).ok_or_else(|| {
        let known: Vec<_> = SNorm::ALL.iter().map(|t| t.name()).collect();
        Error::parse(
            l.number,
            l.value_column,
            format!(
                "unknown s-norm '{}'; use one of {} or none",
                l.value,
                known.join(", ")
            ),
        )
    })
}

fn defuzzifier(l: &Line<'_>) -> Result<Option<Defuzzifier>, Error> {
    let w = words(l.value, l.value_column);
    match w.as_slice() {
        [] | [("none", _)] => Ok(None),
        [(name, _)] => Defuzzifier::from_name(name, None).map(Some),
        [(name, _), (p, _)] => Defuzzifier::from_name(name, Some(p)).map(Some),
        _ => Err("a defuzzifier takes at most one parameter".to_string()),
    }
    .map_err(|m| Error::parse(l.number, l.value_column, m))
}

fn activation(l: &Line<'_>) -> Result<Activation, Error> {
    let w = words(l.value, l.value_column);
    let err = |m: String| Error::parse(l.number, l.value_column, m);
    let int = |s: &(&str, usize)| {
        s.0.parse::<usize>()
            .map_err(|_| Error::parse(l.number, s.1, format!("'{}' is not a rule count", s.0)))
    };
    Ok(match w.as_slice() {
        [] | [("General", _)] => Activation::General,
        [("Proportional", _)] => Activation::Proportional,
        [("First", _)] => Activation::First {
            rules: 1,
            threshold: 0.0,
        },
        [("Last", _)] => Activation::Last {
            rules: 1,
            threshold: 0.0,
        },
        [("First", _), n, t] => Activation::First {
            rules: int(n)?,
            threshold: number(l, *t)?,
        },
        [("Last", _), n, t] => Activation::Last {
            rules: int(n)?,
            threshold: number(l, *t)?,
        },
        [("Highest", _)] => Activation::Highest { rules: 1 },
        [("Lowest", _)] => Activation::Lowest { rules: 1 },
        [("Highest", _), n] => Activation::Highest { rules: int(n)? },
        [("Lowest", _), n] => Activation::Lowest { rules: int(n)? },
        [("Threshold", _)] => Activation::Threshold {
            comparator: Comparator::GreaterThanOrEqualTo,
            threshold: 0.0,
        },
        [("Threshold", _), c, t] => Activation::Threshold {
            comparator: Comparator::from_symbol(c.0).ok_or_else(|| {
                Error::parse(l.number, c.1, format!("unknown comparator '{}'", c.0))
            })?,
            threshold: number(l, *t)?,
        },
        _ => return Err(err(format!("unknown activation '{}'", l.value))),
    })
}

fn term(l: &Line<'_>) -> Result<NamedTerm, Error> {
    let w = words(l.value, l.value_column);
    if w.len() < 2 {
        return Err(Error::parse(
            l.number,
            l.value_column,
            "expected 'term: NAME Type parameters…'",
        ));
    }
    let (name, type_name) = (w[0].0.to_string(), w[1]);
    if type_name.0 == "Function" {
        let start = w.get(2).map_or(l.value.len(), |p| p.1 - l.value_column);
        let formula = Formula::parse(&l.value[start..])
            .map_err(|e| shift(e, l.number, l.value_column + start))?;
        return Ok(NamedTerm {
            name,
            term: Term::Function(formula),
        });
    }
    let params = w[2..]
        .iter()
        .map(|p| number(l, *p))
        .collect::<Result<Vec<_>, _>>()?;
    let term = Term::from_parameters(type_name.0, &params)
        .map_err(|m| Error::parse(l.number, type_name.1, format!("term '{name}': {m}")))?;
    Ok(NamedTerm { name, term })
}

/// Moves a line-1 parse error of a sub-text to its place in the file.
fn shift(e: Error, line: usize, column: usize) -> Error {
    match e {
        Error::Parse {
            column: c, message, ..
        } => Error::parse(line, column + c - 1, message),
        other => Error::parse(line, column, other.to_string()),
    }
}

struct Located<'a> {
    /// (kind, name, line) of every variable and term declaration, for blaming build errors.
    declarations: Vec<(&'static str, String, String, usize)>,
    rules: Vec<(String, Line<'a>)>,
}

impl Engine {
    /// Reads an engine from FLL text.
    ///
    /// # Errors
    /// [`Error::Parse`] with line and column for anything wrong, including unknown variables
    /// or terms in rules, duplicate names and terms outside their range.
    pub fn from_fll(text: &str) -> Result<Engine, Error> {
        Self::from_fll_with(text, false)
    }

    /// Reads FLL as fuzzylite does where the two differ: fuzzylite accepts a variable with two
    /// terms of the same name and its rules then refer to the *last* one (one of its own
    /// examples, `takagi_sugeno/matlab/juggler.fll`, relies on this). Here the earlier,
    /// unreachable terms are renamed `NAME_1`, `NAME_2`, … so the engine stays unambiguous and
    /// evaluates as fuzzylite does. Everything else is as strict as [`Engine::from_fll`].
    pub fn from_fll_fuzzylite(text: &str) -> Result<Engine, Error> {
        Self::from_fll_with(text, true)
    }

    fn from_fll_with(text: &str, rename_shadowed: bool) -> Result<Engine, Error> {
        let all = lines(text)?;
        if all.is_empty() {
            return Err(Error::NoEngine);
        }
        let mut name = String::new();
        let mut description = String::new();
        let mut inputs: Vec<InputVariable> = Vec::new();
        let mut outputs: Vec<OutputVariable> = Vec::new();
        let mut blocks: Vec<RuleBlock> = Vec::new();
        let mut located = Located {
            declarations: Vec::new(),
            rules: Vec::new(),
        };
        #[derive(PartialEq)]
        enum Section {
            None,
            Engine,
            Input,
            Output,
            Block,
        }
        let mut section = Section::None;
        for l in &all {
            let unexpected =
                || Error::parse(l.number, 1, format!("'{}' is not a valid key here", l.key));
            match l.key {
                "Engine" => {
                    section = Section::Engine;
                    name = l.value.to_string();
                    continue;
                }
                "InputVariable" => {
                    section = Section::Input;
                    inputs.push(InputVariable::new(
                        l.value,
                        f64::NEG_INFINITY,
                        f64::INFINITY,
                    ));
                    located.declarations.push((
                        "variable",
                        l.value.to_string(),
                        String::new(),
                        l.number,
                    ));
                    continue;
                }
                "OutputVariable" => {
                    section = Section::Output;
                    let mut o = OutputVariable::new(l.value, f64::NEG_INFINITY, f64::INFINITY);
                    o.aggregation = None;
                    o.defuzzifier = None;
                    outputs.push(o);
                    located.declarations.push((
                        "variable",
                        l.value.to_string(),
                        String::new(),
                        l.number,
                    ));
                    continue;
                }
                "RuleBlock" => {
                    section = Section::Block;
                    let mut b = RuleBlock::new(l.value);
                    b.conjunction = None;
                    b.disjunction = None;
                    b.implication = None;
                    blocks.push(b);
                    continue;
                }
                _ => {}
            }
            match section {
                Section::None => return Err(unexpected()),
                Section::Engine => match l.key {
                    "description" => description = l.value.to_string(),
                    _ => return Err(unexpected()),
                },
                Section::Input => {
                    let v = inputs.last_mut().ok_or_else(unexpected)?;
                    match l.key {
                        "description" => v.description = l.value.to_string(),
                        "enabled" => v.enabled = boolean(l)?,
                        "range" => (v.minimum, v.maximum) = range(l)?,
                        "lock-range" => v.lock_range = boolean(l)?,
                        "term" => {
                            let t = term(l)?;
                            located.declarations.push((
                                "term",
                                v.name.clone(),
                                t.name.clone(),
                                l.number,
                            ));
                            v.terms.push(t);
                        }
                        _ => return Err(unexpected()),
                    }
                }
                Section::Output => {
                    let v = outputs.last_mut().ok_or_else(unexpected)?;
                    match l.key {
                        "description" => v.description = l.value.to_string(),
                        "enabled" => v.enabled = boolean(l)?,
                        "range" => (v.minimum, v.maximum) = range(l)?,
                        "lock-range" => v.lock_range = boolean(l)?,
                        "aggregation" => v.aggregation = snorm(l)?,
                        "defuzzifier" => v.defuzzifier = defuzzifier(l)?,
                        "default" => {
                            v.default_value = parse_number(l.value).ok_or_else(|| {
                                Error::parse(
                                    l.number,
                                    l.value_column,
                                    format!("default '{}' is not a number", l.value),
                                )
                            })?
                        }
                        "lock-previous" => v.lock_previous = boolean(l)?,
                        "term" => {
                            let t = term(l)?;
                            located.declarations.push((
                                "term",
                                v.name.clone(),
                                t.name.clone(),
                                l.number,
                            ));
                            v.terms.push(t);
                        }
                        _ => return Err(unexpected()),
                    }
                }
                Section::Block => {
                    let b = blocks.last_mut().ok_or_else(unexpected)?;
                    match l.key {
                        "description" => b.description = l.value.to_string(),
                        "enabled" => b.enabled = boolean(l)?,
                        "conjunction" => b.conjunction = tnorm(l)?,
                        "disjunction" => b.disjunction = snorm(l)?,
                        "implication" => b.implication = tnorm(l)?,
                        "activation" => b.activation = activation(l)?,
                        "rule" => {
                            b.rules.push(l.value.to_string());
                            located.rules.push((l.value.to_string(), *l));
                        }
                        _ => return Err(unexpected()),
                    }
                }
            }
        }
        if rename_shadowed {
            for terms in inputs
                .iter_mut()
                .map(|v| &mut v.terms)
                .chain(outputs.iter_mut().map(|v| &mut v.terms))
            {
                rename_shadowed_terms(terms);
            }
            located.declarations.retain(|d| d.0 == "variable");
        }
        // duplicate names at their second declaration
        for (k, d) in located.declarations.iter().enumerate() {
            let earlier = &located.declarations[..k];
            let dup = match d.0 {
                "variable" => earlier.iter().any(|e| e.0 == "variable" && e.1 == d.1),
                _ => earlier
                    .iter()
                    .any(|e| e.0 == "term" && e.1 == d.1 && e.2 == d.2),
            };
            if dup {
                let (kind, name) = if d.0 == "variable" {
                    ("variable", d.1.clone())
                } else {
                    ("term", format!("{}.{}", d.1, d.2))
                };
                return Err(Error::parse(
                    d.3,
                    1,
                    Error::Duplicate { kind, name }.to_string(),
                ));
            }
        }
        // rule errors with their place in the file
        for (text, l) in &located.rules {
            if let Err(e) = Rule::parse(text, &inputs, &outputs) {
                let word_column = |w: &str| {
                    words(text, l.value_column)
                        .into_iter()
                        .find(|(t, _)| *t == w)
                        .map_or(l.value_column, |(_, c)| c)
                };
                let col = match &e {
                    Error::Parse { column, .. } => l.value_column + column - 1,
                    Error::UnknownVariable { name, .. } => word_column(name),
                    Error::UnknownTerm { term, .. } => word_column(term),
                    _ => l.value_column,
                };
                let message = match e {
                    Error::Parse { message, .. } => message,
                    other => other.to_string(),
                };
                return Err(Error::parse(l.number, col, message));
            }
        }
        let engine = Engine::new(name, inputs, outputs, blocks).map_err(|e| blame(e, &located))?;
        Ok(engine.with_description(description))
    }

    /// Writes the engine as FLL (fuzzylite's layout).
    pub fn to_fll(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let num = |x: f64| format_number(x);
        let _ = writeln!(s, "Engine: {}", self.name());
        if !self.description().is_empty() {
            let _ = writeln!(s, "  description: {}", self.description());
        }
        let terms = |s: &mut String, terms: &[NamedTerm]| {
            for t in terms {
                let params = match &t.term {
                    Term::Function(f) => f.text().to_string(),
                    other => other
                        .parameters()
                        .into_iter()
                        .map(num)
                        .collect::<Vec<_>>()
                        .join(" "),
                };
                let _ = writeln!(s, "  term: {} {} {}", t.name, t.term.type_name(), params);
            }
        };
        for v in self.inputs() {
            let _ = writeln!(s, "InputVariable: {}", v.name);
            if !v.description.is_empty() {
                let _ = writeln!(s, "  description: {}", v.description);
            }
            let _ = writeln!(s, "  enabled: {}", v.enabled);
            let _ = writeln!(s, "  range: {} {}", num(v.minimum), num(v.maximum));
            let _ = writeln!(s, "  lock-range: {}", v.lock_range);
            terms(&mut s, &v.terms);
        }
        for v in self.outputs() {
            let _ = writeln!(s, "OutputVariable: {}", v.name);
            if !v.description.is_empty() {
                let _ = writeln!(s, "  description: {}", v.description);
            }
            let _ = writeln!(s, "  enabled: {}", v.enabled);
            let _ = writeln!(s, "  range: {} {}", num(v.minimum), num(v.maximum));
            let _ = writeln!(s, "  lock-range: {}", v.lock_range);
            let _ = writeln!(
                s,
                "  aggregation: {}",
                v.aggregation.map_or("none", |a| a.name())
            );
            let d = match v.defuzzifier {
                None => "none".to_string(),
                Some(d @ (Defuzzifier::WeightedAverage(k) | Defuzzifier::WeightedSum(k))) => {
                    format!("{} {}", d.name(), k.name())
                }
                Some(d) => format!(
                    "{} {}",
                    d.name(),
                    d.resolution().unwrap_or(Defuzzifier::DEFAULT_RESOLUTION)
                ),
            };
            let _ = writeln!(s, "  defuzzifier: {d}");
            let _ = writeln!(s, "  default: {}", num(v.default_value));
            let _ = writeln!(s, "  lock-previous: {}", v.lock_previous);
            terms(&mut s, &v.terms);
        }
        for b in self.rule_blocks() {
            let _ = writeln!(s, "RuleBlock: {}", b.name);
            if !b.description.is_empty() {
                let _ = writeln!(s, "  description: {}", b.description);
            }
            let _ = writeln!(s, "  enabled: {}", b.enabled);
            let _ = writeln!(
                s,
                "  conjunction: {}",
                b.conjunction.map_or("none", |t| t.name())
            );
            let _ = writeln!(
                s,
                "  disjunction: {}",
                b.disjunction.map_or("none", |t| t.name())
            );
            let _ = writeln!(
                s,
                "  implication: {}",
                b.implication.map_or("none", |t| t.name())
            );
            let a = match b.activation {
                Activation::First { rules, threshold } | Activation::Last { rules, threshold } => {
                    format!("{} {rules} {}", b.activation.name(), num(threshold))
                }
                Activation::Highest { rules } | Activation::Lowest { rules } => {
                    format!("{} {rules}", b.activation.name())
                }
                Activation::Threshold {
                    comparator,
                    threshold,
                } => {
                    format!("Threshold {} {}", comparator.symbol(), num(threshold))
                }
                other => other.name().to_string(),
            };
            let _ = writeln!(s, "  activation: {a}");
            for r in &b.rules {
                let _ = writeln!(s, "  rule: {r}");
            }
        }
        s
    }
}

/// Renames every term shadowed by a later one of the same name to `NAME_k` (k = 1, 2, …,
/// skipping names in use).
pub(crate) fn rename_shadowed_terms(terms: &mut [NamedTerm]) {
    for i in 0..terms.len() {
        if terms[i + 1..].iter().any(|t| t.name == terms[i].name) {
            let base = terms[i].name.clone();
            let mut k = 1;
            let name = loop {
                let candidate = format!("{base}_{k}");
                if !terms.iter().any(|t| t.name == candidate) {
                    break candidate;
                }
                k += 1;
            };
            terms[i].name = name;
        }
    }
}

/// Gives an engine-building error the line of the declaration it is about.
fn blame(e: Error, located: &Located<'_>) -> Error {
    let line = match &e {
        Error::Duplicate {
            kind: "variable",
            name,
        } => located
            .declarations
            .iter()
            .filter(|d| d.0 == "variable" && &d.1 == name)
            .nth(1)
            .map(|d| d.3),
        Error::Duplicate { kind: "term", name } => located
            .declarations
            .iter()
            .filter(|d| d.0 == "term" && format!("{}.{}", d.1, d.2) == *name)
            .nth(1)
            .map(|d| d.3),
        Error::TermOutsideRange { variable, term, .. } => located
            .declarations
            .iter()
            .find(|d| d.0 == "term" && &d.1 == variable && &d.2 == term)
            .map(|d| d.3),
        Error::InvalidEngine { reason } => located
            .declarations
            .iter()
            .find(|d| d.0 == "variable" && reason.contains(&format!("'{}'", d.1)))
            .map(|d| d.3),
        _ => None,
    };
    Error::parse(line.unwrap_or(1), 1, e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TIPPER: &str = "Engine: tipper
InputVariable: service
  enabled: true
  range: 0.000 10.000
  lock-range: false
  term: poor Gaussian 0.000 1.500
  term: good Gaussian 5.000 1.500
  term: excellent Gaussian 10.000 1.500
InputVariable: food
  enabled: true
  range: 0.000 10.000
  lock-range: false
  term: rancid Trapezoid 0.000 0.000 1.000 3.000
  term: delicious Trapezoid 7.000 9.000 10.000 10.000
OutputVariable: tip
  enabled: true
  range: 0.000 30.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 200
  default: nan
  lock-previous: false
  term: cheap Triangle 0.000 5.000 10.000
  term: average Triangle 10.000 15.000 20.000
  term: generous Triangle 20.000 25.000 30.000
RuleBlock: mamdani
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if service is poor or food is rancid then tip is cheap
  rule: if service is good then tip is average
  rule: if service is excellent or food is delicious then tip is generous
";

    #[test]
    fn round_trip_is_stable() {
        let e = Engine::from_fll(TIPPER).unwrap();
        let once = e.to_fll();
        let twice = Engine::from_fll(&once).unwrap().to_fll();
        assert_eq!(once, twice);
        let a = e.evaluate_once(&[3.0, 8.0]).unwrap();
        let b = Engine::from_fll(&once)
            .unwrap()
            .evaluate_once(&[3.0, 8.0])
            .unwrap();
        assert_eq!(a, b);
        assert!(a[0] > 10.0 && a[0] < 25.0);
    }

    fn bad_dup() -> String {
        TIPPER
            .replace("term: average", "term: cheap")
            .replace("then tip is average", "then tip is cheap")
    }

    #[test]
    fn errors_carry_line_and_column() {
        let bad = TIPPER.replace(
            "term: good Gaussian 5.000 1.500",
            "term: good Gaussian 5.000 x",
        );
        assert_eq!(
            Engine::from_fll(&bad).unwrap_err().position(),
            Some((7, 29))
        );
        let bad = TIPPER.replace("service is good then", "service is great then");
        let e = Engine::from_fll(&bad).unwrap_err();
        assert_eq!(e.position().map(|p| p.0), Some(33));
        assert!(e.to_string().contains("great"), "{e}");
        let bad = TIPPER.replace("term: average", "term: cheap");
        let e = Engine::from_fll(&bad).unwrap_err();
        assert_eq!(e.position().map(|p| p.0), Some(24), "{e}");
        let bad = TIPPER.replace("range: 0.000 30.000", "range: 0.000 3.000");
        let e = Engine::from_fll(&bad).unwrap_err();
        assert!(e.to_string().contains("outside"), "{e}");
        assert!(Engine::from_fll("Engine: x\n  bogus line\n").is_err());
        let renamed = Engine::from_fll_fuzzylite(&bad_dup()).unwrap();
        let names: Vec<_> = renamed.outputs()[0]
            .terms
            .iter()
            .map(|t| t.name.as_str())
            .collect();
        assert_eq!(names, ["cheap_1", "cheap", "generous"]);
        assert!(
            Engine::from_fll("InputVariable: a\n  enabled: maybe\n")
                .unwrap_err()
                .position()
                == Some((2, 12))
        );
    }
}
