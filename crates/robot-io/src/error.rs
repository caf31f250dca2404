//! The crate's one error type.

use std::time::Duration;

/// A VISCA error code as the camera sends it in `z0 6y <code> FF`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ViscaErrorCode {
    /// `01`: the message was longer than 14 bytes.
    MessageLength,
    /// `02`: unknown command, wrong length or illegal parameter.
    Syntax,
    /// `03`: both command buffers (sockets) are busy.
    BufferFull,
    /// `04`: the command in that socket was cancelled.
    Cancelled,
    /// `05`: cancel named a socket with nothing running.
    NoSocket,
    /// `41`: a valid command that cannot run in the current state.
    NotExecutable,
    /// Any other code.
    Other(u8),
}

impl ViscaErrorCode {
    /// The code byte on the wire.
    pub fn byte(self) -> u8 {
        match self {
            Self::MessageLength => 0x01,
            Self::Syntax => 0x02,
            Self::BufferFull => 0x03,
            Self::Cancelled => 0x04,
            Self::NoSocket => 0x05,
            Self::NotExecutable => 0x41,
            Self::Other(b) => b,
        }
    }

    /// The code for a byte from the wire.
    pub fn from_byte(b: u8) -> Self {
        match b {
            0x01 => Self::MessageLength,
            0x02 => Self::Syntax,
            0x03 => Self::BufferFull,
            0x04 => Self::Cancelled,
            0x05 => Self::NoSocket,
            0x41 => Self::NotExecutable,
            other => Self::Other(other),
        }
    }
}

impl std::fmt::Display for ViscaErrorCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let text = match self {
            Self::MessageLength => "message length error",
            Self::Syntax => "syntax error",
            Self::BufferFull => "command buffer full",
            Self::Cancelled => "command cancelled",
            Self::NoSocket => "no such socket",
            Self::NotExecutable => "command not executable",
            Self::Other(b) => return write!(f, "error code 0x{b:02X}"),
        };
        f.write_str(text)
    }
}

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
    /// The port or socket failed. Its `Display` names what was being done; the operating
    /// system's text is the `source` (printed by `{:#}` chains and [`Error::full_message`]),
    /// never repeated in the message itself.
    #[error("i/o error on {context}")]
    Io {
        /// What was being done (`"tcp://127.0.0.1:8101"`, `"opening /dev/ttyUSB0"`).
        context: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The device did not answer in time.
    #[error("timeout: {what} (waited {waited:?})")]
    Timeout {
        /// What we were waiting for.
        what: String,
        /// How long we waited.
        waited: Duration,
    },
    /// A frame whose checksum does not match its contents.
    #[error("bad checksum: expected 0x{expected:04X}, got 0x{got:04X}")]
    BadChecksum {
        /// The checksum computed over the frame.
        expected: u16,
        /// The checksum the frame carried.
        got: u16,
    },
    /// Bytes that break the protocol (wrong length, wrong type, bad field).
    #[error("protocol error: {0}")]
    Protocol(String),
    /// The camera answered a command with a VISCA error.
    #[error("camera error on socket {socket}: {code}")]
    Camera {
        /// The socket (command buffer) the error names; 0 for syntax / buffer-full errors.
        socket: u8,
        /// What went wrong.
        code: ViscaErrorCode,
    },
    /// The other end closed the connection.
    #[error("disconnected: {0}")]
    Disconnected(String),
    /// An address this build cannot open (e.g. a serial port without the `serial` feature).
    #[error("unsupported address `{address}`: {reason}")]
    Unsupported {
        /// The address as given.
        address: String,
        /// Why it cannot be opened and what would work.
        reason: String,
    },
}

impl Error {
    pub(crate) fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        Self::Io {
            context: context.into(),
            source,
        }
    }

    pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> Self {
        Self::InvalidParameter {
            name,
            reason: reason.into(),
        }
    }

    /// The message followed by every source's, joined by `": "` (what `anyhow`'s `{:#}`
    /// prints), for callers that show one string.
    pub fn full_message(&self) -> String {
        let mut text = self.to_string();
        let mut source = std::error::Error::source(self);
        while let Some(e) = source {
            text.push_str(": ");
            text.push_str(&e.to_string());
            source = e.source();
        }
        text
    }

    /// The reason a link died, as a [`Error::Disconnected`] payload: the inner text of a
    /// disconnection (so the prefix does not repeat), the full message of anything else.
    pub(crate) fn disconnect_reason(&self) -> String {
        match self {
            Self::Disconnected(reason) => reason.clone(),
            other => other.full_message(),
        }
    }

    /// Whether this error means the device fell silent (a [`Error::Timeout`]).
    pub fn is_timeout(&self) -> bool {
        matches!(self, Self::Timeout { .. })
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;
