//! The crate's one error type.

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is outside the range it must lie in (a scenario field, a gain, a BIOFAM of the
    /// wrong shape or with an unknown label, a GA setting).
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The parameter's name as the API spells it.
        name: &'static str,
        /// What is wrong and what would be accepted.
        reason: String,
    },
    /// An engine that cannot serve as a servo controller (e.g. an FLL file that is not a
    /// two-input, one-output controller).
    #[error("not a servo controller: {0}")]
    NotAController(String),
    /// The fuzzy engine refused (e.g. unreadable FLL).
    #[error(transparent)]
    Fuzzy(#[from] fuzzy::Error),
    /// The GA engine refused its configuration.
    #[error(transparent)]
    Genetic(#[from] genetic::Error),
}

impl Error {
    pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> Self {
        Error::InvalidParameter {
            name,
            reason: reason.into(),
        }
    }
}
