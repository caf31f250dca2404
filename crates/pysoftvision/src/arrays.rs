//! Checked conversions from numpy arrays, with errors that name what was expected and what came.

use numpy::ndarray::{ArrayView2, ArrayView3};
use numpy::{
    PyArrayDescrMethods, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A shape as Python prints it: `(4, 4)`, `(3,)`.
pub(crate) fn shape_str(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn describe(arr: &Bound<'_, PyUntypedArray>) -> String {
    format!("dtype {} and shape {}", arr.dtype(), shape_str(arr.shape()))
}

fn as_array<'a, 'py>(
    obj: &'a Bound<'py, PyAny>,
    what: &str,
) -> PyResult<&'a Bound<'py, PyUntypedArray>> {
    obj.cast::<PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} must be a numpy.ndarray, got {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "?".into())
        ))
    })
}

/// An `(H, W, 3)` uint8 array of any strides.
pub(crate) fn rgb_u8<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<PyReadonlyArray3<'py, u8>> {
    let arr = as_array(obj, what)?;
    if !arr.dtype().is_equiv_to(&numpy::dtype::<u8>(obj.py())) {
        return Err(PyTypeError::new_err(format!(
            "{what} must have dtype uint8, got {}",
            describe(arr)
        )));
    }
    let shape = arr.shape();
    if shape.len() != 3 || shape[2] != 3 {
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (H, W, 3), got shape {}",
            shape_str(shape)
        )));
    }
    obj.extract()
}

/// An `(H, W, 3)` float32 array of any strides.
pub(crate) fn lab_f32<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<PyReadonlyArray3<'py, f32>> {
    let arr = as_array(obj, what)?;
    if !arr.dtype().is_equiv_to(&numpy::dtype::<f32>(obj.py())) {
        return Err(PyTypeError::new_err(format!(
            "{what} must have dtype float32, got {}",
            describe(arr)
        )));
    }
    let shape = arr.shape();
    if shape.len() != 3 || shape[2] != 3 {
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (H, W, 3), got shape {}",
            shape_str(shape)
        )));
    }
    obj.extract()
}

/// An `(H, W)` uint8 array of any strides.
#[allow(dead_code)] // used by the circle and edge bindings as they land
pub(crate) fn gray_u8<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<PyReadonlyArray2<'py, u8>> {
    let arr = as_array(obj, what)?;
    if !arr.dtype().is_equiv_to(&numpy::dtype::<u8>(obj.py())) {
        return Err(PyTypeError::new_err(format!(
            "{what} must have dtype uint8, got {}",
            describe(arr)
        )));
    }
    if arr.shape().len() != 2 {
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (H, W), got shape {}",
            shape_str(arr.shape())
        )));
    }
    obj.extract()
}

/// The pixels of an `(H, W, C)` view as one contiguous row-major buffer (copied only when the
/// view is not already contiguous, e.g. a slice or a `[..., ::-1]` view).
pub(crate) fn contiguous3<T: Clone>(view: ArrayView3<'_, T>) -> Vec<T> {
    match view.as_slice() {
        Some(s) => s.to_vec(),
        None => view.iter().cloned().collect(),
    }
}

/// The pixels of an `(H, W)` view as one contiguous row-major buffer.
#[allow(dead_code)]
pub(crate) fn contiguous2<T: Clone>(view: ArrayView2<'_, T>) -> Vec<T> {
    match view.as_slice() {
        Some(s) => s.to_vec(),
        None => view.iter().cloned().collect(),
    }
}
