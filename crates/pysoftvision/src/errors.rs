//! Python exceptions.
//!
//! The classes are defined in Python (`pysoftvision/errors.py`) because each needs two bases —
//! `SoftvisionError` and the builtin a generic handler catches — which `create_exception!` cannot
//! express. Rust raises them through [`raise`]; if the package is not importable (the native module
//! loaded on its own) the matching builtin is raised instead, so a message is never lost.

use pyo3::exceptions::{PyOSError, PyTimeoutError, PyValueError};
use pyo3::prelude::*;

/// Which Python exception class to raise.
#[derive(Debug, Clone, Copy)]
#[allow(dead_code)] // variants are used as each area's bindings land
pub(crate) enum Kind {
    InvalidImage,
    InvalidParameter,
    Parse,
    Device,
    Protocol,
    DeviceTimeout,
}

impl Kind {
    fn class_name(self) -> &'static str {
        match self {
            Kind::InvalidImage => "InvalidImageError",
            Kind::InvalidParameter => "InvalidParameterError",
            Kind::Parse => "ParseError",
            Kind::Device => "DeviceError",
            Kind::Protocol => "ProtocolError",
            Kind::DeviceTimeout => "DeviceTimeoutError",
        }
    }

    fn fallback(self, msg: String) -> PyErr {
        match self {
            Kind::InvalidImage | Kind::InvalidParameter | Kind::Parse => PyValueError::new_err(msg),
            Kind::Device | Kind::Protocol => PyOSError::new_err(msg),
            Kind::DeviceTimeout => PyTimeoutError::new_err(msg),
        }
    }
}

/// The exception of class `kind` carrying `msg`.
pub(crate) fn raise(py: Python<'_>, kind: Kind, msg: impl Into<String>) -> PyErr {
    raise_with_args(py, kind, msg.into(), None)
}

/// A [`Kind::Parse`] error with its 1-based line and column.
#[allow(dead_code)]
pub(crate) fn parse_error(
    py: Python<'_>,
    msg: impl Into<String>,
    line: usize,
    column: usize,
) -> PyErr {
    raise_with_args(py, Kind::Parse, msg.into(), Some((line, column)))
}

fn raise_with_args(py: Python<'_>, kind: Kind, msg: String, at: Option<(usize, usize)>) -> PyErr {
    let class = py
        .import("pysoftvision.errors")
        .and_then(|m| m.getattr(kind.class_name()));
    let Ok(class) = class else {
        return kind.fallback(msg);
    };
    let instance = match at {
        Some((line, column)) => class.call1((msg.as_str(), line, column)),
        None => class.call1((msg.as_str(),)),
    };
    match instance {
        Ok(instance) => PyErr::from_value(instance),
        Err(_) => kind.fallback(msg),
    }
}
