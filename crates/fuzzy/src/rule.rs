//! Rules as text: `if Error is NL and (Velocity is ZE or Velocity is very SM) then Correction is
//! NS with 0.5`.
//!
//! Grammar (fuzzylite's): `if ANTECEDENT then CONSEQUENT [with WEIGHT]`, where the antecedent is
//! propositions `VARIABLE is [HEDGE…] TERM` (or `VARIABLE is [HEDGE…] any`) joined by `and`
//! (binding tighter) and `or`, with parentheses; `not` is a hedge. The consequent is
//! `OUTPUT is [HEDGE…] TERM` joined by `and`. A variable in the antecedent may be an output
//! (chained rules read its activation so far). `#` starts a comment.

use crate::norm::Hedge;
use crate::variable::{InputVariable, OutputVariable};
use crate::Error;

/// Which variable a proposition is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableRef {
    /// Index into the engine's inputs.
    Input(usize),
    /// Index into the engine's outputs.
    Output(usize),
}

/// `VARIABLE is [HEDGE…] TERM`.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposition {
    /// The variable.
    pub variable: VariableRef,
    /// Hedges in written order (applied right to left).
    pub hedges: Vec<Hedge>,
    /// Term index, `None` when the last hedge is `any`.
    pub term: Option<usize>,
}

/// An antecedent expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Expression {
    /// A proposition.
    Proposition(Proposition),
    /// Conjunction (the block's t-norm).
    And(Box<Expression>, Box<Expression>),
    /// Disjunction (the block's s-norm).
    Or(Box<Expression>, Box<Expression>),
}

/// `OUTPUT is [HEDGE…] TERM`.
#[derive(Debug, Clone, PartialEq)]
pub struct Conclusion {
    /// Index into the engine's outputs.
    pub output: usize,
    /// Hedges in written order (applied right to left to the activation).
    pub hedges: Vec<Hedge>,
    /// Term index.
    pub term: usize,
}

/// A parsed rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// The `if` part.
    pub antecedent: Expression,
    /// The `then` part.
    pub consequent: Vec<Conclusion>,
    /// The `with` weight (1 if absent), multiplying the activation.
    pub weight: f64,
}

#[derive(Debug, Clone)]
struct Token<'a> {
    text: &'a str,
    column: usize,
}

fn tokenize(text: &str) -> Vec<Token<'_>> {
    let text = match text.find('#') {
        Some(i) => &text[..i],
        None => text,
    };
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for (i, c) in text.char_indices() {
        let boundary = c.is_whitespace() || c == '(' || c == ')';
        if boundary {
            if let Some(s) = start.take() {
                out.push(Token {
                    text: &text[s..i],
                    column: s + 1,
                });
            }
            if c == '(' || c == ')' {
                out.push(Token {
                    text: &text[i..i + 1],
                    column: i + 1,
                });
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push(Token {
            text: &text[s..],
            column: s + 1,
        });
    }
    out
}

struct Parser<'a, 'v> {
    tokens: Vec<Token<'a>>,
    pos: usize,
    end_column: usize,
    text: &'a str,
    inputs: &'v [InputVariable],
    outputs: &'v [OutputVariable],
}

impl<'a> Parser<'a, '_> {
    fn peek(&self) -> Option<&'a str> {
        self.tokens.get(self.pos).map(|t| t.text)
    }
    fn column(&self) -> usize {
        self.tokens
            .get(self.pos)
            .map_or(self.end_column, |t| t.column)
    }
    fn error(&self, message: impl Into<String>) -> Error {
        Error::parse(
            1,
            self.column(),
            format!("{} in rule '{}'", message.into(), self.text.trim()),
        )
    }
    fn next(&mut self) -> Option<&'a str> {
        let t = self.peek();
        if t.is_some() {
            self.pos += 1;
        }
        t
    }

    fn known_variables(&self) -> String {
        self.inputs
            .iter()
            .map(|v| v.name.as_str())
            .chain(self.outputs.iter().map(|v| v.name.as_str()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn or_expression(&mut self) -> Result<Expression, Error> {
        let mut lhs = self.and_expression()?;
        while self.peek() == Some("or") {
            self.pos += 1;
            let rhs = self.and_expression()?;
            lhs = Expression::Or(Box::new(lhs), Box::new(rhs));
        }
        Ok(lhs)
    }

    fn and_expression(&mut self) -> Result<Expression, Error> {
        let mut lhs = self.primary()?;
        while self.peek() == Some("and") {
            self.pos += 1;
            let rhs = self.primary()?;
            lhs = Expression::And(Box::new(lhs), Box::new(rhs));
        }
        Ok(lhs)
    }

    fn primary(&mut self) -> Result<Expression, Error> {
        if self.peek() == Some("(") {
            self.pos += 1;
            let inner = self.or_expression()?;
            if self.peek() != Some(")") {
                return Err(self.error("expected ')'"));
            }
            self.pos += 1;
            return Ok(inner);
        }
        let column = self.column();
        let Some(name) = self.next() else {
            return Err(self.error("expected a variable"));
        };
        let variable = if let Some(i) = self.inputs.iter().position(|v| v.name == name) {
            VariableRef::Input(i)
        } else if let Some(i) = self.outputs.iter().position(|v| v.name == name) {
            VariableRef::Output(i)
        } else {
            let _ = column;
            return Err(Error::UnknownVariable {
                name: name.to_string(),
                context: format!("rule '{}'", self.text.trim()),
                known: self.known_variables(),
            });
        };
        self.expect_is()?;
        let mut hedges = Vec::new();
        while let Some(h) = self.peek().and_then(Hedge::from_name) {
            self.pos += 1;
            hedges.push(h);
            if h == Hedge::Any {
                return Ok(Expression::Proposition(Proposition {
                    variable,
                    hedges,
                    term: None,
                }));
            }
        }
        let (var_name, names): (&str, Vec<&str>) = match variable {
            VariableRef::Input(i) => (
                &self.inputs[i].name,
                self.inputs[i]
                    .terms
                    .iter()
                    .map(|t| t.name.as_str())
                    .collect(),
            ),
            VariableRef::Output(i) => (
                &self.outputs[i].name,
                self.outputs[i]
                    .terms
                    .iter()
                    .map(|t| t.name.as_str())
                    .collect(),
            ),
        };
        let term = self.term(var_name, &names)?;
        Ok(Expression::Proposition(Proposition {
            variable,
            hedges,
            term: Some(term),
        }))
    }

    fn expect_is(&mut self) -> Result<(), Error> {
        if self.peek() != Some("is") {
            return Err(self.error(format!(
                "expected 'is', found '{}'",
                self.peek().unwrap_or("end of rule")
            )));
        }
        self.pos += 1;
        Ok(())
    }

    fn term(&mut self, variable: &str, names: &[&str]) -> Result<usize, Error> {
        let Some(t) = self.peek() else {
            return Err(self.error(format!("expected a term of '{variable}'")));
        };
        match names.iter().position(|n| *n == t) {
            Some(i) => {
                self.pos += 1;
                Ok(i)
            }
            None => Err(Error::UnknownTerm {
                variable: variable.to_string(),
                term: t.to_string(),
                context: format!("rule '{}'", self.text.trim()),
                known: names.join(", "),
            }),
        }
    }

    fn consequent(&mut self) -> Result<Vec<Conclusion>, Error> {
        let mut out = Vec::new();
        loop {
            let Some(name) = self.peek() else {
                return Err(self.error("expected an output variable"));
            };
            let Some(output) = self.outputs.iter().position(|v| v.name == name) else {
                let known = self
                    .outputs
                    .iter()
                    .map(|v| v.name.as_str())
                    .collect::<Vec<_>>();
                return Err(Error::UnknownVariable {
                    name: name.to_string(),
                    context: format!(
                        "the consequent of rule '{}' (only outputs may be concluded)",
                        self.text.trim()
                    ),
                    known: known.join(", "),
                });
            };
            self.pos += 1;
            self.expect_is()?;
            let mut hedges = Vec::new();
            while let Some(h) = self.peek().and_then(Hedge::from_name) {
                self.pos += 1;
                hedges.push(h);
            }
            let names: Vec<&str> = self.outputs[output]
                .terms
                .iter()
                .map(|t| t.name.as_str())
                .collect();
            let term = self.term(&self.outputs[output].name.clone(), &names)?;
            out.push(Conclusion {
                output,
                hedges,
                term,
            });
            if self.peek() == Some("and") {
                self.pos += 1;
                continue;
            }
            return Ok(out);
        }
    }
}

impl Rule {
    /// Parses `text` against the engine's variables. Errors are [`Error::Parse`] (column within
    /// the rule, line 1), [`Error::UnknownVariable`] or [`Error::UnknownTerm`].
    pub fn parse(
        text: &str,
        inputs: &[InputVariable],
        outputs: &[OutputVariable],
    ) -> Result<Self, Error> {
        let tokens = tokenize(text);
        let end_column = text.find('#').unwrap_or(text.len()) + 1;
        let mut p = Parser {
            tokens,
            pos: 0,
            end_column,
            text,
            inputs,
            outputs,
        };
        if p.next() != Some("if") {
            p.pos = 0;
            return Err(p.error("a rule starts with 'if'"));
        }
        let antecedent = p.or_expression()?;
        if p.peek() != Some("then") {
            return Err(p.error(format!(
                "expected 'and', 'or' or 'then', found '{}'",
                p.peek().unwrap_or("end of rule")
            )));
        }
        p.pos += 1;
        let consequent = p.consequent()?;
        let mut weight = 1.0;
        if p.peek() == Some("with") {
            p.pos += 1;
            let w = p
                .next()
                .ok_or_else(|| p.error("expected the weight after 'with'"))?;
            weight = w.parse::<f64>().map_err(|_| {
                p.pos -= 1;
                p.error(format!("the weight '{w}' is not a number"))
            })?;
            if !weight.is_finite() {
                p.pos -= 1;
                return Err(p.error("the weight must be finite"));
            }
        }
        if let Some(t) = p.peek() {
            return Err(p.error(format!("unexpected '{t}' after the rule")));
        }
        Ok(Rule {
            antecedent,
            consequent,
            weight,
        })
    }

    /// The rule as canonical text (parentheses only where needed), which parses back to `self`.
    pub fn to_text(&self, inputs: &[InputVariable], outputs: &[OutputVariable]) -> String {
        fn hedges(h: &[Hedge], out: &mut String) {
            for h in h {
                out.push_str(h.name());
                out.push(' ');
            }
        }
        fn expr(e: &Expression, i: &[InputVariable], o: &[OutputVariable], out: &mut String) {
            match e {
                Expression::Proposition(p) => {
                    let (name, terms) = match p.variable {
                        VariableRef::Input(k) => (&i[k].name, &i[k].terms),
                        VariableRef::Output(k) => (&o[k].name, &o[k].terms),
                    };
                    out.push_str(name);
                    out.push_str(" is ");
                    hedges(&p.hedges, out);
                    match p.term {
                        Some(t) => out.push_str(&terms[t].name),
                        None => {
                            out.pop();
                        }
                    }
                }
                Expression::And(a, b) => {
                    operand(a, false, i, o, out);
                    out.push_str(" and ");
                    operand(b, true, i, o, out);
                }
                Expression::Or(a, b) => {
                    expr(a, i, o, out);
                    out.push_str(" or ");
                    if matches!(**b, Expression::Or(..)) {
                        out.push('(');
                        expr(b, i, o, out);
                        out.push(')');
                    } else {
                        expr(b, i, o, out);
                    }
                }
            }
        }
        // an operand of `and` needs parentheses if it is an `or`, or a right-hand `and`
        fn operand(
            e: &Expression,
            right: bool,
            i: &[InputVariable],
            o: &[OutputVariable],
            out: &mut String,
        ) {
            let paren =
                matches!(e, Expression::Or(..)) || (right && matches!(e, Expression::And(..)));
            if paren {
                out.push('(');
            }
            expr(e, i, o, out);
            if paren {
                out.push(')');
            }
        }
        let mut out = String::from("if ");
        expr(&self.antecedent, inputs, outputs, &mut out);
        out.push_str(" then ");
        for (k, c) in self.consequent.iter().enumerate() {
            if k > 0 {
                out.push_str(" and ");
            }
            out.push_str(&outputs[c.output].name);
            out.push_str(" is ");
            hedges(&c.hedges, &mut out);
            out.push_str(&outputs[c.output].terms[c.term].name);
        }
        if self.weight != 1.0 {
            out.push_str(" with ");
            out.push_str(&crate::fll::format_number(self.weight));
        }
        out
    }

    /// True if the antecedent uses `and` (`.0`) and `or` (`.1`).
    pub(crate) fn uses_and_or(&self) -> (bool, bool) {
        fn walk(e: &Expression, acc: &mut (bool, bool)) {
            match e {
                Expression::Proposition(_) => {}
                Expression::And(a, b) => {
                    acc.0 = true;
                    walk(a, acc);
                    walk(b, acc);
                }
                Expression::Or(a, b) => {
                    acc.1 = true;
                    walk(a, acc);
                    walk(b, acc);
                }
            }
        }
        let mut acc = (false, false);
        walk(&self.antecedent, &mut acc);
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::term::Term;

    fn vars() -> (Vec<InputVariable>, Vec<OutputVariable>) {
        let e = InputVariable::new("Error", -1.0, 1.0)
            .term("N", Term::triangle(-1.0, -1.0, 0.0))
            .term("Z", Term::triangle(-1.0, 0.0, 1.0));
        let v = InputVariable::new("Velocity", 0.0, 1.0).term("ZE", Term::triangle(0.0, 0.0, 1.0));
        let o = OutputVariable::new("Correction", -1.0, 1.0).term("NS", Term::constant(-0.5));
        (vec![e, v], vec![o])
    }

    #[test]
    fn parses_and_round_trips() {
        let (i, o) = vars();
        for text in [
            "if Error is N and Velocity is ZE then Correction is NS",
            "if Error is very N or Error is not Z and Velocity is ZE then Correction is NS with 0.5",
            "if (Error is N or Error is Z) and Velocity is ZE then Correction is NS",
            "if Error is N and (Velocity is ZE and Error is Z) then Correction is very NS",
            "if Error is any then Correction is NS",
        ] {
            let r = Rule::parse(text, &i, &o).unwrap();
            let back = r.to_text(&i, &o);
            assert_eq!(Rule::parse(&back, &i, &o).unwrap(), r, "{text} -> {back}");
        }
        let r = Rule::parse(
            "if Error is N or Error is Z and Velocity is ZE then Correction is NS",
            &i,
            &o,
        )
        .unwrap();
        assert!(
            matches!(r.antecedent, Expression::Or(..)),
            "and binds tighter than or"
        );
    }

    #[test]
    fn errors_name_the_culprit() {
        let (i, o) = vars();
        let e = Rule::parse("if Eror is N then Correction is NS", &i, &o).unwrap_err();
        assert!(
            matches!(e, Error::UnknownVariable { ref name, .. } if name == "Eror"),
            "{e}"
        );
        let e = Rule::parse("if Error is Q then Correction is NS", &i, &o).unwrap_err();
        assert!(
            matches!(e, Error::UnknownTerm { ref term, .. } if term == "Q"),
            "{e}"
        );
        let e = Rule::parse("if Error N then Correction is NS", &i, &o).unwrap_err();
        assert_eq!(e.position(), Some((1, 10)));
        assert!(Rule::parse("Error is N then Correction is NS", &i, &o).is_err());
        assert!(Rule::parse("if Error is N then Correction is NS with x", &i, &o).is_err());
        assert!(Rule::parse("if Error is N then Error is N", &i, &o).is_err());
        assert!(Rule::parse("if (Error is N then Correction is NS", &i, &o).is_err());
    }
}
