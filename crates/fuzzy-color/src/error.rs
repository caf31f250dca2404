//! The crate's one error type.

/// Everything that can go wrong in this crate.
///
/// Every variant carries the evidence (sizes, the rectangle, the line of a bad file) so the
/// message says what to fix.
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
    /// A region of interest with zero width or height.
    #[error("empty region of interest {roi}: width and height must be at least 1")]
    EmptyRoi {
        /// The rectangle as given.
        roi: crate::Rect,
    },
    /// A region of interest that does not lie inside the frame.
    #[error("region of interest {roi} is not inside the {width}x{height} frame")]
    RoiOutsideFrame {
        /// The rectangle as given.
        roi: crate::Rect,
        /// Frame width in pixels.
        width: u32,
        /// Frame height in pixels.
        height: u32,
    },
    /// A selection (mask, region) that contains no pixels to learn a colour from.
    #[error("{what} selects no pixels; select at least one pixel of the target")]
    NoPixels {
        /// What was empty, e.g. `"mask"`.
        what: &'static str,
    },
    /// A mask whose size differs from the image's.
    #[error("mask is {got_width}x{got_height} but the image is {width}x{height}")]
    MaskSize {
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
        /// Mask width.
        got_width: u32,
        /// Mask height.
        got_height: u32,
    },
    /// A frame with no pixels.
    #[error("the frame is empty ({width}x{height})")]
    EmptyFrame {
        /// Frame width.
        width: u32,
        /// Frame height.
        height: u32,
    },
    /// A frame whose size differs from the sequence's first frame.
    #[error(
        "frame size changed mid-sequence: the tracker was started on {width}x{height} frames, \
         got {got_width}x{got_height}; start a new tracker for the new size"
    )]
    FrameSizeChanged {
        /// Width the tracker expects.
        width: u32,
        /// Height the tracker expects.
        height: u32,
        /// Width of the frame passed.
        got_width: u32,
        /// Height of the frame passed.
        got_height: u32,
    },
    /// A frame that is not 3-channel RGB (e.g. grayscale).
    #[error(
        "frames must be 8-bit RGB with 3 channels, got {channels} channel(s); \
         the colour tracker cannot work on grayscale"
    )]
    NotRgb {
        /// Channels per pixel of the frame passed.
        channels: usize,
    },
    /// A parameter outside its valid range.
    #[error("invalid {name}: {reason}")]
    InvalidParameter {
        /// The parameter's name as the caller spells it, e.g. `"alpha"`.
        name: &'static str,
        /// What is wrong and what range is valid.
        reason: String,
    },
    /// A membership function could not be built or fitted.
    #[error("membership function: {0}")]
    Membership(#[from] fuzzy::Error),
    /// A saved model that does not parse or does not describe a valid model.
    #[error("cannot read the fuzzy colour model at line {line}, column {column}: {reason}")]
    ModelParse {
        /// What is wrong.
        reason: String,
        /// 1-based line (0 when the problem is not at one place in the text).
        line: usize,
        /// 1-based column (0 when the problem is not at one place in the text).
        column: usize,
    },
}
