//! Formulas of the `Function` term: `lt(x, 0.333) * (x - 0) / 0.333 + sin(inputX) / inputX`.
//!
//! The grammar and precedences are fuzzylite's, so every formula fuzzylite reads parses here to
//! the same tree: `!`/`~` (100, prefix), `^`/`**` (90, right-associative), `.-`/`.+` (90,
//! prefix), `*` `/` `%` (80), `+` `-` (70), `and` (60), `or` (50), and the functions `gt ge eq
//! neq le lt` (comparisons with fuzzylite's 1e-5 tolerance, giving 0 or 1), `min max pow atan2
//! fmod`, `acos asin atan ceil cos cosh exp abs fabs floor log log10 round sin sinh sqrt tan tanh
//! log1p acosh asinh atanh`, and `pi`. Two extensions, both rejected by fuzzylite so no fuzzylite
//! formula changes meaning: a leading `-` is unary minus, and numbers may use exponents (`1e-3`).
//!
//! The variable `x` is the point the term is evaluated at; any other name is an engine variable,
//! resolved to an index when the engine is built ([`Formula::resolve`]) so evaluation is a walk of
//! the tree with no lookups and no allocation.

use crate::Error;

/// fuzzylite's tolerance for comparisons (`fl::lib.abs_tolerance`).
pub(crate) const TOLERANCE: f64 = 1e-5;

/// A rule fires when its activation degree is above this: fuzzylite 7 and pyfuzzylite 8 fire
/// every rule of positive degree. The reference datasets tell it from a tolerance: with 1e-5
/// (the comparisons above) twelve of them lose rules of degree between 1e-6 and 1e-5, with 1e-6
/// four still lose rules of degree ≈ 5e-7 (a far Gaussian tail).
pub(crate) const FIRING_THRESHOLD: f64 = 0.0;

/// Whether a rule of activation degree `d` fires (false for NaN).
#[inline(always)]
pub(crate) fn fires(d: f64) -> bool {
    d > FIRING_THRESHOLD
}

pub(crate) fn op_eq(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() < TOLERANCE || (a.is_nan() && b.is_nan())
}
pub(crate) fn op_gt(a: f64, b: f64) -> bool {
    !op_eq(a, b) && a > b
}
pub(crate) fn op_lt(a: f64, b: f64) -> bool {
    !op_eq(a, b) && a < b
}
pub(crate) fn op_ge(a: f64, b: f64) -> bool {
    op_eq(a, b) || a > b
}
pub(crate) fn op_le(a: f64, b: f64) -> bool {
    op_eq(a, b) || a < b
}

fn truth(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

#[derive(Debug, Clone, Copy)]
enum Unary {
    Not,
    Negate,
    Plus,
    Func(fn(f64) -> f64),
}

#[derive(Debug, Clone, Copy)]
enum Binary {
    Func(fn(f64, f64) -> f64),
}

#[derive(Debug, Clone)]
enum Node {
    Constant(f64),
    X,
    Variable { name: String, index: usize },
    Unary(Unary, Box<Node>),
    Binary(Binary, Box<Node>, Box<Node>),
}

const UNRESOLVED: usize = usize::MAX;

fn python_mod(a: f64, b: f64) -> f64 {
    let m = a % b;
    if m != 0.0 && ((b < 0.0) != (m < 0.0)) {
        m + b
    } else {
        m
    }
}

fn unary_function(name: &str) -> Option<fn(f64) -> f64> {
    Some(match name {
        "acos" => f64::acos,
        "asin" => f64::asin,
        "atan" => f64::atan,
        "ceil" => f64::ceil,
        "cos" => f64::cos,
        "cosh" => f64::cosh,
        "exp" => f64::exp,
        "abs" | "fabs" => f64::abs,
        "floor" => f64::floor,
        "log" => f64::ln,
        "log10" => f64::log10,
        "round" => f64::round_ties_even, // Python's round() rounds half to even
        "sin" => f64::sin,
        "sinh" => f64::sinh,
        "sqrt" => f64::sqrt,
        "tan" => f64::tan,
        "tanh" => f64::tanh,
        "log1p" => f64::ln_1p,
        "acosh" => f64::acosh,
        "asinh" => f64::asinh,
        "atanh" => f64::atanh,
        _ => return None,
    })
}

fn binary_function(name: &str) -> Option<fn(f64, f64) -> f64> {
    Some(match name {
        "gt" => |a, b| truth(op_gt(a, b)),
        "ge" => |a, b| truth(op_ge(a, b)),
        "eq" => |a, b| truth(op_eq(a, b)),
        "neq" => |a, b| truth(!op_eq(a, b)),
        "le" => |a, b| truth(op_le(a, b)),
        "lt" => |a, b| truth(op_lt(a, b)),
        // Python's min/max keep the first argument unless the second is strictly better.
        "min" => |a, b| if b < a { b } else { a },
        "max" => |a, b| if b > a { b } else { a },
        "pow" => f64::powf,
        "atan2" => f64::atan2,
        "fmod" => |a, b| a % b,
        _ => return None,
    })
}

type BinaryFn = fn(f64, f64) -> f64;

fn binary_operator(token: &str) -> Option<(u8, bool, BinaryFn)> {
    // (precedence, right-associative, function)
    Some(match token {
        "^" | "**" => (90, true, f64::powf as fn(f64, f64) -> f64),
        "*" => (80, false, |a, b| a * b),
        "/" => (80, false, |a, b| a / b),
        "%" => (80, false, python_mod),
        "+" => (70, false, |a, b| a + b),
        "-" => (70, false, |a, b| a - b),
        "and" => (60, false, |a, b| truth(op_eq(a, 1.0) && op_eq(b, 1.0))),
        "or" => (50, false, |a, b| truth(op_eq(a, 1.0) || op_eq(b, 1.0))),
        _ => return None,
    })
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Symbol(&'static str),
}

const SYMBOLS: [&str; 14] = [
    "**", ".-", ".+", "^", "*", "/", "%", "+", "-", "!", "~", "(", ")", ",",
];

fn tokenize(text: &str) -> Result<Vec<(Token, usize)>, Error> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let starts_number =
            c.is_ascii_digit() || (c == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts_number {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
                let mut j = i + 1;
                if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
                    j += 1;
                }
                if j < bytes.len() && bytes[j].is_ascii_digit() {
                    while j < bytes.len() && bytes[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            let s = &text[start..i];
            let v: f64 = s.parse().map_err(|_| {
                Error::parse(1, start + 1, format!("'{s}' is not a number in formula"))
            })?;
            out.push((Token::Number(v), start));
            continue;
        }
        if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < bytes.len()
                && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_' || bytes[i] == b'.')
            {
                // `.-` and `.+` are operators, not part of a name
                if bytes[i] == b'.' && matches!(bytes.get(i + 1), Some(b'-' | b'+')) {
                    break;
                }
                i += 1;
            }
            out.push((Token::Name(text[start..i].to_string()), start));
            continue;
        }
        match SYMBOLS.iter().find(|s| text[i..].starts_with(**s)) {
            Some(s) => {
                out.push((Token::Symbol(s), i));
                i += s.len();
            }
            None => {
                let ch = text[i..].chars().next().unwrap_or('?');
                return Err(Error::parse(
                    1,
                    i + 1,
                    format!("unexpected character '{ch}' in formula"),
                ));
            }
        }
    }
    Ok(out)
}

struct Parser<'t> {
    tokens: &'t [(Token, usize)],
    pos: usize,
    end: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos).map(|t| &t.0)
    }
    fn column(&self) -> usize {
        self.tokens.get(self.pos).map_or(self.end, |t| t.1) + 1
    }
    fn error(&self, message: impl Into<String>) -> Error {
        Error::parse(1, self.column(), message)
    }
    fn expect(&mut self, symbol: &'static str) -> Result<(), Error> {
        if self.peek() == Some(&Token::Symbol(symbol)) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.error(format!("expected '{symbol}' in formula")))
        }
    }

    fn expression(&mut self, min_precedence: u8) -> Result<Node, Error> {
        let mut lhs = self.prefix()?;
        loop {
            let op = match self.peek() {
                Some(Token::Symbol(s)) => binary_operator(s),
                Some(Token::Name(n)) => binary_operator(n),
                _ => None,
            };
            let Some((precedence, right, f)) = op else {
                break;
            };
            if precedence < min_precedence || (precedence == min_precedence && !right) {
                break;
            }
            self.pos += 1;
            let rhs = self.expression(precedence)?;
            lhs = Node::Binary(Binary::Func(f), Box::new(lhs), Box::new(rhs));
        }
        Ok(lhs)
    }

    fn prefix(&mut self) -> Result<Node, Error> {
        let Some(token) = self.peek().cloned() else {
            return Err(self.error("formula ends where a value was expected"));
        };
        self.pos += 1;
        match token {
            Token::Number(v) => Ok(Node::Constant(v)),
            Token::Symbol("(") => {
                let inner = self.expression(0)?;
                self.expect(")")?;
                Ok(inner)
            }
            Token::Symbol(s @ ("!" | "~" | ".-" | ".+" | "-" | "+")) => {
                let (op, precedence) = match s {
                    "!" => (Unary::Not, 100),
                    "~" => (Unary::Negate, 100),
                    ".-" | "-" => (Unary::Negate, 90),
                    _ => (Unary::Plus, 90),
                };
                let operand = self.expression(precedence)?;
                Ok(Node::Unary(op, Box::new(operand)))
            }
            Token::Symbol(s) => {
                self.pos -= 1;
                Err(self.error(format!("unexpected '{s}' in formula")))
            }
            Token::Name(name) => self.name(name),
        }
    }

    fn name(&mut self, name: String) -> Result<Node, Error> {
        let call = self.peek() == Some(&Token::Symbol("("));
        if name == "pi" {
            if call {
                self.pos += 1;
                self.expect(")")?;
            }
            return Ok(Node::Constant(std::f64::consts::PI));
        }
        if let Some(f) = unary_function(&name) {
            self.expect("(")?;
            let a = self.expression(0)?;
            self.expect(")")?;
            return Ok(Node::Unary(Unary::Func(f), Box::new(a)));
        }
        if let Some(f) = binary_function(&name) {
            self.expect("(")?;
            let a = self.expression(0)?;
            self.expect(",")?;
            let b = self.expression(0)?;
            self.expect(")")?;
            return Ok(Node::Binary(Binary::Func(f), Box::new(a), Box::new(b)));
        }
        if call {
            self.pos -= 1;
            return Err(self.error(format!("unknown function '{name}' in formula")));
        }
        if name == "x" {
            return Ok(Node::X);
        }
        Ok(Node::Variable {
            name,
            index: UNRESOLVED,
        })
    }
}

/// A parsed formula: the text as written and its expression tree.
#[derive(Debug, Clone)]
pub struct Formula {
    text: String,
    root: Node,
}

/// Formulas are equal when their texts are (the tree is a function of the text).
impl PartialEq for Formula {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

impl Formula {
    /// Parses `text`. Errors carry the 1-based column within `text` (line 1).
    pub fn parse(text: &str) -> Result<Self, Error> {
        let tokens = tokenize(text)?;
        let mut parser = Parser {
            tokens: &tokens,
            pos: 0,
            end: text.len(),
        };
        let root = parser.expression(0)?;
        if parser.pos != tokens.len() {
            return Err(parser.error("unexpected token after the end of the formula"));
        }
        Ok(Self {
            text: text.trim().to_string(),
            root,
        })
    }

    /// The formula as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Names of the engine variables the formula reads (not `x`), in order of appearance.
    pub fn variables(&self) -> Vec<&str> {
        fn walk<'a>(n: &'a Node, out: &mut Vec<&'a str>) {
            match n {
                Node::Variable { name, .. } => {
                    if !out.contains(&name.as_str()) {
                        out.push(name);
                    }
                }
                Node::Unary(_, a) => walk(a, out),
                Node::Binary(_, a, b) => {
                    walk(a, out);
                    walk(b, out);
                }
                Node::Constant(_) | Node::X => {}
            }
        }
        let mut out = Vec::new();
        walk(&self.root, &mut out);
        out
    }

    /// Binds every variable name to its index in `names` (the engine's inputs then outputs).
    pub fn resolve(&mut self, names: &[&str]) -> Result<(), Error> {
        fn walk(n: &mut Node, names: &[&str], text: &str) -> Result<(), Error> {
            match n {
                Node::Variable { name, index } => {
                    *index = names.iter().position(|v| v == name).ok_or_else(|| {
                        Error::UnknownVariable {
                            name: name.clone(),
                            context: format!("formula '{text}'"),
                            known: names.join(", "),
                        }
                    })?;
                    Ok(())
                }
                Node::Unary(_, a) => walk(a, names, text),
                Node::Binary(_, a, b) => {
                    walk(a, names, text)?;
                    walk(b, names, text)
                }
                Node::Constant(_) | Node::X => Ok(()),
            }
        }
        let text = self.text.clone();
        walk(&mut self.root, names, &text)
    }

    /// Evaluates at `x` with the engine's variable values `values` (indexed as resolved).
    ///
    /// An unresolved variable evaluates to NaN.
    pub fn evaluate(&self, x: f64, values: &[f64]) -> f64 {
        fn eval(n: &Node, x: f64, values: &[f64]) -> f64 {
            match n {
                Node::Constant(c) => *c,
                Node::X => x,
                Node::Variable { index, .. } => values.get(*index).copied().unwrap_or(f64::NAN),
                Node::Unary(op, a) => {
                    let a = eval(a, x, values);
                    match op {
                        Unary::Not => truth(a == 0.0),
                        Unary::Negate => -a,
                        Unary::Plus => a,
                        Unary::Func(f) => f(a),
                    }
                }
                Node::Binary(Binary::Func(f), a, b) => f(eval(a, x, values), eval(b, x, values)),
            }
        }
        eval(&self.root, x, values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(text: &str, x: f64) -> f64 {
        Formula::parse(text).unwrap().evaluate(x, &[])
    }

    #[test]
    fn precedence_matches_fuzzylite() {
        assert_eq!(eval("1 + 2 * 3", 0.0), 7.0);
        assert_eq!(eval("2 ^ 3 ^ 2", 0.0), 512.0);
        assert_eq!(eval("10 - 4 - 3", 0.0), 3.0);
        assert_eq!(eval("~x ^ 2", 3.0), 9.0);
        assert_eq!(eval(".-x ^ 2", 3.0), -9.0);
        assert_eq!(eval("-7 % 3", 0.0), 2.0);
        assert_eq!(eval("(x - 0) / (0.333 - 0)", 0.333), 1.0);
        assert_eq!(eval("lt(x, 0.333) + eq(x, 0.333)", 0.333), 1.0);
        assert_eq!(eval("pi", 0.0), std::f64::consts::PI);
        assert_eq!(eval("max(1, 2) * min(3, 4) + 1e-1", 0.0), 6.1);
        assert_eq!(eval("round(2.5)", 0.0), 2.0);
    }

    #[test]
    fn variables_resolve_by_name() {
        let mut f = Formula::parse("sin(inputX)/inputX").unwrap();
        assert_eq!(f.variables(), vec!["inputX"]);
        f.resolve(&["inputX"]).unwrap();
        assert!((f.evaluate(0.0, &[2.0]) - 2f64.sin() / 2.0).abs() < 1e-15);
        assert!(matches!(
            Formula::parse("y + 1").unwrap().resolve(&["a"]),
            Err(Error::UnknownVariable { .. })
        ));
    }

    #[test]
    fn errors_say_where() {
        let e = Formula::parse("1 + * 2").unwrap_err();
        assert_eq!(e.position(), Some((1, 5)));
        assert!(Formula::parse("foo(1)").is_err());
        assert!(Formula::parse("(1 + 2").is_err());
        assert!(Formula::parse("1 $ 2").is_err());
    }
}
