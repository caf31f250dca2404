//! The crate's one error type.

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Two buffers that must describe the same pixels do not.
    #[error("buffer size mismatch: {what}: expected {expected} values, got {got}")]
    BufferSize {
        /// Which buffer, e.g. `"lab output"`.
        what: &'static str,
        /// The length that would fit.
        expected: usize,
        /// The length that was passed.
        got: usize,
    },
}
