//! `srgb_to_lab`, `lab_to_srgb` and (as they land) the fuzzy colour model and tracker.

use crate::arrays;
use crate::errors::{raise, Kind};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Convert an sRGB image to CIELab (D65, 2° observer).
///
/// `image` is an `(H, W, 3)` uint8 array of any strides; the result is a new `(H, W, 3)` float32
/// array with L in [0, 100] and a, b roughly in [-128, 127].
#[pyfunction(name = "srgb_to_lab")]
#[pyo3(signature = (image, /))]
fn srgb_to_lab_py<'py>(image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let py = image.py();
    let arr = arrays::rgb_u8(image, "image")?;
    let view = arr.as_array();
    let (h, w, _) = view.dim();
    let out = py.detach(|| {
        // A C-contiguous array is converted in place; only strided views are copied first
        // (the copy would cost a good fraction of the conversion itself).
        let copied;
        let rgb = match view.as_slice() {
            Some(s) => s,
            None => {
                copied = arrays::contiguous3(view);
                &copied[..]
            }
        };
        // Written once into a fresh buffer: zeroing it first would cost a third of the work.
        fuzzy_color::srgb_to_lab_vec_parallel(rgb)
    });
    let lab = out.map_err(|e| raise(py, Kind::InvalidImage, e.to_string()))?;
    let lab =
        Array3::from_shape_vec((h, w, 3), lab).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(lab.into_pyarray(py))
}

/// Convert a CIELab image back to sRGB, rounding and clamping out-of-gamut colours.
///
/// `image` is an `(H, W, 3)` float32 array of any strides; the result is `(H, W, 3)` uint8.
#[pyfunction(name = "lab_to_srgb")]
#[pyo3(signature = (image, /))]
fn lab_to_srgb_py<'py>(image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let py = image.py();
    let arr = arrays::lab_f32(image, "image")?;
    let view = arr.as_array();
    let (h, w, _) = view.dim();
    let out = py.detach(|| {
        let lab = arrays::contiguous3(view);
        let mut rgb = vec![0u8; lab.len()];
        fuzzy_color::lab_to_srgb_slice(&lab, &mut rgb).map(|_| rgb)
    });
    let rgb = out.map_err(|e| raise(py, Kind::InvalidImage, e.to_string()))?;
    let rgb =
        Array3::from_shape_vec((h, w, 3), rgb).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(rgb.into_pyarray(py))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(srgb_to_lab_py, m)?)?;
    m.add_function(wrap_pyfunction!(lab_to_srgb_py, m)?)?;
    Ok(())
}
