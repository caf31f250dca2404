//! Checked conversions from numpy arrays and Python numbers, with errors that name the
//! parameter, what was expected and what came.
//!
//! **Images.** Where a function takes a uint8 image it also takes a float32/float64 image of
//! intensities in [0, 1] (what scikit-image and matplotlib produce), converted exactly as
//! `skimage.util.img_as_ubyte` does: `rint(v * 255)` computed in the array's own float type.
//! A float image with a value outside [0, 1] (or NaN) is refused with an `InvalidImageError`
//! that says how to convert it; other dtypes are a `TypeError` that says the same.
//!
//! **Integers.** [`Roi`] and [`Int`] take Python ints and numpy integers (anything with
//! `__index__`), and refuse floats — numpy floats included, even integral ones, since an ROI
//! computed in floats is usually off by the fraction it dropped — with a `TypeError` naming the
//! parameter. pyo3 prefixes an argument's `TypeError` with `argument 'roi': `, so the names here
//! are the user's parameter names.

use numpy::ndarray::{Array, ArrayView, ArrayView2, ArrayView3, Dimension};
use numpy::{
    IntoPyArray, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray, PyReadonlyArray2,
    PyReadonlyArray3, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::errors::{raise, Kind};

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

/// An `(H, W, 3)` uint8 array of any strides, or a float one in [0, 1] converted to uint8
/// (module doc).
pub(crate) fn rgb_u8<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<PyReadonlyArray3<'py, u8>> {
    let arr = as_array(obj, what)?;
    let shape = arr.shape();
    if shape.len() != 3 || shape[2] != 3 {
        // The dtype is checked first when it is the problem too: that message is the more useful.
        if !is_image_dtype(arr) {
            return Err(dtype_error(arr, what));
        }
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (H, W, 3), got shape {}",
            shape_str(shape)
        )));
    }
    if let Some(converted) = float_image_as_u8(obj, arr, what)? {
        return Ok(converted);
    }
    if !arr.dtype().is_equiv_to(&numpy::dtype::<u8>(obj.py())) {
        return Err(dtype_error(arr, what));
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

/// An `(H, W)` uint8 array of any strides, or a float one in [0, 1] converted to uint8
/// (module doc).
pub(crate) fn gray_u8<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<PyReadonlyArray2<'py, u8>> {
    let arr = as_array(obj, what)?;
    if arr.shape().len() != 2 {
        if !is_image_dtype(arr) {
            return Err(dtype_error(arr, what));
        }
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (H, W), got shape {}",
            shape_str(arr.shape())
        )));
    }
    if let Some(converted) = float_image_as_u8(obj, arr, what)? {
        return Ok(converted);
    }
    if !arr.dtype().is_equiv_to(&numpy::dtype::<u8>(obj.py())) {
        return Err(dtype_error(arr, what));
    }
    obj.extract()
}

fn is_image_dtype(arr: &Bound<'_, PyUntypedArray>) -> bool {
    let py = arr.py();
    let dtype = arr.dtype();
    dtype.is_equiv_to(&numpy::dtype::<u8>(py))
        || dtype.is_equiv_to(&numpy::dtype::<f32>(py))
        || dtype.is_equiv_to(&numpy::dtype::<f64>(py))
}

fn dtype_error(arr: &Bound<'_, PyUntypedArray>, what: &str) -> PyErr {
    PyTypeError::new_err(format!(
        "{what} must have dtype uint8 (0-255) or float32/float64 (0-1), got {}; convert with \
         {what}.astype(numpy.uint8) if its values are 0-255",
        describe(arr)
    ))
}

/// `Some(uint8 copy)` of a float32/float64 image in [0, 1] (`rint(v * 255)` in its own float
/// type, as `skimage.util.img_as_ubyte`), `None` for any other dtype, an `InvalidImageError`
/// for a value outside [0, 1] or NaN.
fn float_image_as_u8<'py, D: Dimension>(
    obj: &Bound<'py, PyAny>,
    arr: &Bound<'py, PyUntypedArray>,
    what: &str,
) -> PyResult<Option<PyReadonlyArray<'py, u8, D>>> {
    let py = obj.py();
    let dtype = arr.dtype();
    let converted = if dtype.is_equiv_to(&numpy::dtype::<f32>(py)) {
        let floats: PyReadonlyArray<'py, f32, D> = obj.extract()?;
        unit_to_u8(py, floats.as_array(), what, "float32", |v| {
            (v * 255.0).round_ties_even() as u8
        })?
    } else if dtype.is_equiv_to(&numpy::dtype::<f64>(py)) {
        let floats: PyReadonlyArray<'py, f64, D> = obj.extract()?;
        unit_to_u8(py, floats.as_array(), what, "float64", |v| {
            (v * 255.0).round_ties_even() as u8
        })?
    } else {
        return Ok(None);
    };
    Ok(Some(converted.into_pyarray(py).readonly()))
}

fn unit_to_u8<T, D>(
    py: Python<'_>,
    view: ArrayView<'_, T, D>,
    what: &str,
    dtype: &str,
    to_u8: impl Fn(T) -> u8,
) -> PyResult<Array<u8, D>>
where
    T: Copy + Into<f64>,
    D: Dimension,
{
    let in_unit = |v: T| (0.0..=1.0).contains(&v.into());
    if !view.iter().all(|&v| in_unit(v)) {
        let (lo, hi, nan) = view.iter().fold(
            (f64::INFINITY, f64::NEG_INFINITY, false),
            |(lo, hi, nan), &v| {
                let v: f64 = v.into();
                (lo.min(v), hi.max(v), nan || v.is_nan())
            },
        );
        let found = if nan {
            "NaN".to_string()
        } else {
            format!("values in [{lo}, {hi}]")
        };
        let hint = if !nan && lo >= 0.0 && hi <= 255.0 {
            format!("; for 0-255 values pass {what}.astype(numpy.uint8)")
        } else {
            "; rescale it to [0, 1] or convert it to uint8 first".to_string()
        };
        return Err(raise(
            py,
            Kind::InvalidImage,
            format!(
                "{what} has dtype {dtype} with {found}: a float image must hold intensities in \
                 [0, 1] (read as round(255 * v)){hint}"
            ),
        ));
    }
    Ok(view.mapv(to_u8))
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

/// The type name of a Python object as a user reads it (`float`, `numpy.float64`).
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    let ty = obj.get_type();
    let name = ty
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    match ty.module().map(|m| m.to_string()) {
        Ok(module) if module != "builtins" => format!("{module}.{name}"),
        _ => name,
    }
}

/// One integer from a Python int or numpy integer (`__index__`); a float (numpy's too) or
/// anything else is a `TypeError` naming `what`.
pub(crate) fn integer(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<i64> {
    let refuse = || {
        let hint = match obj.extract::<f64>() {
            Ok(v) if v.fract() == 0.0 => format!("; pass int({v})"),
            Ok(_) => "; round it first, e.g. int(round(v))".to_string(),
            Err(_) => String::new(),
        };
        PyTypeError::new_err(format!(
            "{what} must be an integer, got {} {}{hint}",
            type_name(obj),
            obj.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    };
    // `__index__` is the protocol for "usable as an integer": int, bool, numpy.int64, ... but
    // not float or numpy.float64, which `int()` would silently truncate.
    if obj.hasattr("__index__").unwrap_or(false) {
        obj.call_method0("__index__")
            .and_then(|i| i.extract::<i64>())
            .map_err(|_| {
                PyValueError::new_err(format!(
                    "{what} is out of range for a 64-bit integer: {}",
                    obj.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })
    } else {
        Err(refuse())
    }
}

/// An integer argument that names itself in its error: `max_circles: Int` in a signature, then
/// `.0`. Accepts what [`integer`] accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(dead_code)] // for the bindings' integer parameters as they adopt it
pub(crate) struct Int(pub(crate) i64);

impl<'a, 'py> FromPyObject<'a, 'py> for Int {
    type Error = PyErr;
    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        // pyo3 prefixes the argument's name (`argument 'seed': ...`), so the message says "value".
        integer(&obj.to_owned(), "the value").map(Int)
    }
}

/// A region of interest `(x, y, w, h)` in pixels (pixel centres at integers: the ROI covers
/// columns `x..x+w` and rows `y..y+h`). Accepts any sequence of four integers — a tuple, a list,
/// a numpy integer array of shape (4,) — and refuses floats with a `TypeError` that names `roi`
/// and the offending entry. Use as `roi: Option<Roi>` in a signature, or [`Roi::from_object`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(dead_code)] // for the bindings' `roi` parameters as they adopt it
pub(crate) struct Roi {
    pub(crate) x: i64,
    pub(crate) y: i64,
    pub(crate) w: i64,
    pub(crate) h: i64,
}

impl Roi {
    /// The ROI in `obj`, errors naming `what` (`"roi"`).
    pub(crate) fn from_object(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Roi> {
        let shape_error = || {
            PyTypeError::new_err(format!(
                "{what} must be (x, y, w, h): four integers, got {} {}",
                type_name(obj),
                obj.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        };
        if obj.is_instance_of::<pyo3::types::PyString>() {
            return Err(shape_error());
        }
        let items: Vec<Bound<'_, PyAny>> = match obj.try_iter() {
            Ok(iter) => iter.collect::<PyResult<_>>().map_err(|_| shape_error())?,
            Err(_) => return Err(shape_error()),
        };
        if items.len() != 4 {
            return Err(shape_error());
        }
        let mut v = [0i64; 4];
        for (i, (item, name)) in items.iter().zip(["x", "y", "w", "h"]).enumerate() {
            v[i] = integer(item, &format!("{what}[{i}] ({name})"))?;
        }
        Ok(Roi {
            x: v[0],
            y: v[1],
            w: v[2],
            h: v[3],
        })
    }

    /// As the `(x, y, w, h)` tuple the bindings took before.
    #[allow(dead_code)]
    pub(crate) fn tuple(self) -> (i64, i64, i64, i64) {
        (self.x, self.y, self.w, self.h)
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Roi {
    type Error = PyErr;
    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        Roi::from_object(&obj.to_owned(), "roi")
    }
}
