//! Python bindings for softvision: a thin pyo3 layer over the Rust crates.
//!
//! Rules of this crate: no algorithm code here (it lives in the core crates), one Rust module per
//! area of the Python API, every heavy call inside `py.detach` so the GIL is released, and every
//! core error mapped to a Python exception that says what to fix (see the `errors` module).

use pyo3::prelude::*;

mod arrays;
mod circle;
mod color;
mod errors;
mod fuzzy;
mod robot;
mod servo;
mod tracking;
mod xidoobot;

/// The private native module; the public API is the `pysoftvision` package that re-exports it.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    color::register(m)?;
    circle::register(m)?;
    fuzzy::register(m)?;
    robot::register(m)?;
    servo::register(m)?;
    tracking::register(m)?;
    xidoobot::register(m)?;
    Ok(())
}
