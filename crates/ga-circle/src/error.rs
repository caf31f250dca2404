//! The crate's one error type.

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is outside the range it must lie in.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The parameter's name as the API spells it.
        name: &'static str,
        /// What is wrong and what would be accepted.
        reason: String,
    },
    /// The image has no pixels.
    #[error("the image is empty ({width}x{height}); circle detection needs at least one pixel")]
    EmptyImage {
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
}

impl Error {
    pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> Self {
        Error::InvalidParameter {
            name,
            reason: reason.into(),
        }
    }
}

impl From<genetic::Error> for Error {
    fn from(e: genetic::Error) -> Self {
        match e {
            genetic::Error::InvalidParameter { name, reason } => {
                Error::InvalidParameter { name, reason }
            }
            other => Error::InvalidParameter {
                name: "ga",
                reason: other.to_string(),
            },
        }
    }
}
