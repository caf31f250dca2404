//! The crate's one error type.

/// Everything that can go wrong when building, reading or evaluating fuzzy objects.
///
/// Every variant names its culprit (the variable, term, rule or line) so the message says what
/// to fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A membership function's parameters are not in the order or range it needs.
    #[error("invalid {shape} parameters: {reason}")]
    InvalidParameters {
        /// The shape being built, e.g. `"triangular"`.
        shape: &'static str,
        /// What is wrong, in words that say how to fix it.
        reason: String,
    },
    /// A text (FLL, FIS, a rule, a formula) that does not parse; `line` and `column` are 1-based.
    #[error("line {line}, column {column}: {message}")]
    Parse {
        /// 1-based line of the offending token.
        line: usize,
        /// 1-based column of the offending token.
        column: usize,
        /// What was expected and what was found.
        message: String,
    },
    /// A rule or formula names a variable the engine does not have.
    #[error("unknown variable '{name}' in {context}; the engine has: {known}")]
    UnknownVariable {
        /// The name that was not found.
        name: String,
        /// Where it was used (the rule text, the formula).
        context: String,
        /// The names that do exist, comma-separated.
        known: String,
    },
    /// A rule names a term its variable does not have.
    #[error(
        "unknown term '{term}' of variable '{variable}' in {context}; '{variable}' has: {known}"
    )]
    UnknownTerm {
        /// The variable whose term was asked for.
        variable: String,
        /// The name that was not found.
        term: String,
        /// Where it was used.
        context: String,
        /// The terms that do exist, comma-separated.
        known: String,
    },
    /// Two variables, two terms of one variable, or two rule blocks share a name.
    #[error("duplicate {kind} name '{name}'")]
    Duplicate {
        /// `"variable"`, `"term"` or `"rule block"`.
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A term whose support lies entirely outside its variable's range, so it can never fire.
    #[error("term '{term}' of variable '{variable}' lies outside the range [{minimum}, {maximum}]: its support is [{support_low}, {support_high}]")]
    TermOutsideRange {
        /// The variable.
        variable: String,
        /// The term.
        term: String,
        /// The variable's range minimum.
        minimum: f64,
        /// The variable's range maximum.
        maximum: f64,
        /// Lowest value with non-zero membership.
        support_low: f64,
        /// Highest value with non-zero membership.
        support_high: f64,
    },
    /// An input value that is NaN.
    #[error("input '{variable}' is NaN; give every input a number")]
    NanInput {
        /// The input variable.
        variable: String,
    },
    /// An input or output buffer of the wrong length.
    #[error("expected {expected} {what}, got {got}")]
    WrongWidth {
        /// What the buffer holds, e.g. `"input values per row"`.
        what: &'static str,
        /// The length the engine needs.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A picture could not be drawn or written (feature `plot`).
    #[error("plot failed: {message}")]
    Plot {
        /// What went wrong (from plotters or the file system).
        message: String,
    },
    /// An engine file (FLL or FIS) that is empty or holds only comments and blank lines: there
    /// is nothing to build, which is an error rather than an engine with no variables.
    #[error("no engine: the text is empty or holds only comments")]
    NoEngine,
    /// An engine that is structurally unusable (e.g. an output with rules but no defuzzifier).
    #[error("invalid engine: {reason}")]
    InvalidEngine {
        /// What is wrong and how to fix it.
        reason: String,
    },
}

impl Error {
    pub(crate) fn parse(line: usize, column: usize, message: impl Into<String>) -> Self {
        Error::Parse {
            line,
            column,
            message: message.into(),
        }
    }

    pub(crate) fn invalid_engine(reason: impl Into<String>) -> Self {
        Error::InvalidEngine {
            reason: reason.into(),
        }
    }

    /// `(line, column)` for [`Error::Parse`], `None` otherwise.
    pub fn position(&self) -> Option<(usize, usize)> {
        match self {
            Error::Parse { line, column, .. } => Some((*line, *column)),
            _ => None,
        }
    }
}
