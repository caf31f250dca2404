//! The crate's one error type.

/// Everything that can go wrong when building or evaluating fuzzy objects.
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
}
