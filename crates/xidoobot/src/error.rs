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
    /// A frame or edge image with no pixels, or of a size the stage cannot take.
    #[error("bad frame: {reason}")]
    BadFrame {
        /// What is wrong with it.
        reason: String,
    },
    /// An edge model with no points.
    #[error("the edge model has no points")]
    EmptyModel,
    /// The camera or the robot failed (I/O, protocol, timeout).
    #[error("{device}: {source}")]
    Device {
        /// `camera` or `robot`.
        device: &'static str,
        /// What robot-io reported.
        #[source]
        source: robot_io::Error,
    },
    /// The fuzzy colour tracker refused a frame or a model.
    #[error("tracker: {0}")]
    Tracker(#[from] fuzzy_color::Error),
    /// The servo controller could not be built or evaluated.
    #[error("controller: {0}")]
    Controller(#[from] geno_fuzzy::Error),
    /// The frame source failed or ran dry before the run was over.
    #[error("frame source: {0}")]
    FrameSource(String),
    /// Writing a log, plot or animation failed.
    #[error("cannot write {path}: {reason}")]
    Output {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// The run was interrupted (Ctrl-C or the caller's stop flag); the devices were stopped.
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> Self {
        Self::InvalidParameter {
            name,
            reason: reason.into(),
        }
    }
    pub(crate) fn camera(source: robot_io::Error) -> Self {
        Self::Device {
            device: "camera",
            source,
        }
    }
    pub(crate) fn robot(source: robot_io::Error) -> Self {
        Self::Device {
            device: "robot",
            source,
        }
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
