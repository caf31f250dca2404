//! `FuzzyColorModel`, `ColorTracker`, `Track` and the generated ball sequence (paper §2).

use crate::arrays;
use crate::errors::{parse_error, raise, Kind};
use fuzzy_color::{
    BallScene, BallSceneConfig, ColorTracker, Error, FuzzyColorModel, ModelOptions, Rect,
    Selection, ShapeKind, Track, TrackerConfig,
};
use image::{GrayImage, RgbImage};
use numpy::ndarray::{Array1, Array2, Array4};
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray3, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

fn to_pyerr(py: Python<'_>, e: Error) -> PyErr {
    match e {
        Error::ModelParse { line, column, .. } => parse_error(py, e.to_string(), line, column),
        Error::EmptyRoi { .. }
        | Error::RoiOutsideFrame { .. }
        | Error::NoPixels { .. }
        | Error::InvalidParameter { .. }
        | Error::Membership(_) => raise(py, Kind::InvalidParameter, e.to_string()),
        other => raise(py, Kind::InvalidImage, other.to_string()),
    }
}

/// An `(H, W, 3)` uint8 frame as an owned `RgbImage`; a 2-D array is refused as grayscale with
/// an `InvalidImageError` that says so; a float array in [0, 1] is taken as `round(255 v)`.
fn rgb_image(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<RgbImage> {
    let py = obj.py();
    check_not_gray(obj, what)?;
    let (w, h, data) = match float_rgb(obj, what)? {
        Some(f) => f,
        None => {
            let arr = arrays::rgb_u8(obj, what)?;
            let view = arr.as_array();
            let (h, w, _) = view.dim();
            (w, h, arrays::contiguous3(view))
        }
    };
    RgbImage::from_raw(w as u32, h as u32, data)
        .ok_or_else(|| raise(py, Kind::InvalidImage, format!("{what} is too large")))
}

/// A floating-point `(H, W, 3)` array with every value in [0, 1] (scikit-image's float images)
/// as `(width, height, uint8 pixels)` with `round(255 v)`; `None` for any other dtype. Values
/// outside [0, 1] (or NaN) are an `InvalidImageError` that says how to convert.
fn float_rgb(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Option<(usize, usize, Vec<u8>)>> {
    let py = obj.py();
    let Ok(arr) = obj.cast::<PyUntypedArray>() else {
        return Ok(None);
    };
    let is_float = arr
        .getattr("dtype")
        .and_then(|d| d.getattr("kind"))
        .and_then(|k| k.extract::<String>())
        .map(|k| k == "f")
        .unwrap_or(false);
    if !is_float {
        return Ok(None);
    }
    let shape = arr.shape();
    if shape.len() != 3 || shape[2] != 3 {
        return Err(raise(
            py,
            Kind::InvalidImage,
            format!(
                "{what} must have shape (H, W, 3), got shape {}",
                arrays::shape_str(shape)
            ),
        ));
    }
    let as32 = obj.call_method1("astype", ("float32",))?;
    let f: PyReadonlyArray3<'_, f32> = as32.extract()?;
    let view = f.as_array();
    let (h, w, _) = view.dim();
    let mut out = Vec::with_capacity(h * w * 3);
    for &v in view.iter() {
        if !(0.0..=1.0).contains(&v) {
            return Err(raise(
                py,
                Kind::InvalidImage,
                format!(
                    "{what} is a float image with a value {v} outside [0, 1]; give uint8 \
                     (H, W, 3) sRGB, e.g. skimage.util.img_as_ubyte(img) or \
                     np.clip(img * 255 + 0.5, 0, 255).astype(np.uint8) for a float image in [0, 1]"
                ),
            ));
        }
        out.push((v * 255.0).round() as u8);
    }
    Ok(Some((w, h, out)))
}

/// Refuses a 2-D array as grayscale with an `InvalidImageError` that says so.
fn check_not_gray(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<()> {
    let py = obj.py();
    if let Ok(arr) = obj.cast::<PyUntypedArray>() {
        if arr.shape().len() == 2 {
            return Err(raise(
                py,
                Kind::InvalidImage,
                format!(
                    "{what} is grayscale (shape {:?}); the colour tracker needs an (H, W, 3) \
                     uint8 RGB array",
                    arr.shape()
                ),
            ));
        }
    }
    Ok(())
}

/// `roi=(x, y, w, h)`: four non-negative integers (Python or numpy). Floats — numpy's
/// included — are an `InvalidParameterError` naming `roi` and saying how to convert.
fn parse_roi(roi: &Bound<'_, PyAny>) -> PyResult<Rect> {
    let py = roi.py();
    let bad = |why: &str| {
        raise(
            py,
            Kind::InvalidParameter,
            format!(
                "roi must be (x, y, w, h) with non-negative integers, got {}{why}",
                roi.repr().map(|r| r.to_string()).unwrap_or_default()
            ),
        )
    };
    let items: Vec<Bound<'_, PyAny>> = match roi.try_iter() {
        Ok(it) => it.collect::<PyResult<_>>().map_err(|_| bad(""))?,
        Err(_) => return Err(bad("")),
    };
    if items.len() != 4 {
        return Err(bad(&format!(" ({} values)", items.len())));
    }
    let mut v = [0u32; 4];
    for (slot, item) in v.iter_mut().zip(&items) {
        // `__index__` is what Python and numpy integers have and floats do not.
        if item.is_instance_of::<pyo3::types::PyFloat>() || !item.hasattr("__index__")? {
            return Err(bad(
                "; convert it with tuple(int(round(v)) for v in roi) if it holds floats",
            ));
        }
        let n: i64 = item
            .call_method0("__index__")?
            .extract()
            .map_err(|_| bad(""))?;
        *slot = u32::try_from(n).map_err(|_| bad(""))?;
    }
    Ok(Rect::new(v[0], v[1], v[2], v[3]))
}

/// What `__reduce__` returns: `pysoftvision._native._restore(kind, json)`, so pickle finds the
/// restorer by its importable name.
fn reduce<'py>(py: Python<'py>, kind: &str, json: String) -> PyResult<Bound<'py, PyTuple>> {
    let restore = py.import("pysoftvision._native")?.getattr("_restore")?;
    PyTuple::new(
        py,
        [
            restore,
            PyTuple::new(py, [kind.to_string(), json])?.into_any(),
        ],
    )
}

/// Rebuilds a pickled `FuzzyColorModel`, `ColorTracker` or `Track` from its JSON.
#[pyfunction(name = "_restore")]
fn restore(py: Python<'_>, kind: &str, json: &str) -> PyResult<Py<PyAny>> {
    let parse = |e: serde_json::Error| raise(py, Kind::Parse, format!("pickled {kind}: {e}"));
    Ok(match kind {
        "FuzzyColorModel" => Py::new(
            py,
            PyFuzzyColorModel {
                model: FuzzyColorModel::from_json(json).map_err(|e| to_pyerr(py, e))?,
            },
        )?
        .into_any(),
        "ColorTracker" => Py::new(
            py,
            PyColorTracker {
                tracker: serde_json::from_str(json).map_err(parse)?,
            },
        )?
        .into_any(),
        "Track" => Py::new(
            py,
            PyTrack::from(serde_json::from_str::<Track>(json).map_err(parse)?),
        )?
        .into_any(),
        other => {
            return Err(raise(
                py,
                Kind::InvalidParameter,
                format!("nothing pickled as {other:?}"),
            ))
        }
    })
}

/// A target's fuzzy colour model: one membership function per L, a, b channel for each of its
/// colours (`C_p` = max over colours of the per-colour min, eqs. 3 and 5).
#[pyclass(name = "FuzzyColorModel", module = "pysoftvision", frozen)]
pub(crate) struct PyFuzzyColorModel {
    model: FuzzyColorModel,
}

#[pymethods]
impl PyFuzzyColorModel {
    /// Fit a model to the target in `image`, selected by `roi=(x, y, w, h)` (the ellipse
    /// inscribed in it) or `mask` (an `(H, W)` array, non-zero on the target).
    ///
    /// `shape` is "triangular", "trapezoidal" or "gaussian". `colors=None` fits one colour;
    /// `colors="auto"` finds the colours by mean shift in Lab with kernel radius `bandwidth`
    /// (Lab units).
    #[staticmethod]
    #[pyo3(signature = (image, roi = None, mask = None, shape = "triangular", colors = None, bandwidth = 12.0))]
    fn fit(
        py: Python<'_>,
        image: &Bound<'_, PyAny>,
        roi: Option<&Bound<'_, PyAny>>,
        mask: Option<&Bound<'_, PyAny>>,
        shape: &str,
        colors: Option<&Bound<'_, PyAny>>,
        bandwidth: f32,
    ) -> PyResult<Self> {
        let img = rgb_image(image, "image")?;
        let shape = ShapeKind::from_name(shape)
            .map_err(|e| raise(py, Kind::InvalidParameter, e.to_string()))?;
        let multicolor = match colors {
            None => false,
            Some(c) => {
                if let Ok(s) = c.extract::<String>() {
                    if s == "auto" {
                        true
                    } else {
                        return Err(raise(
                            py,
                            Kind::InvalidParameter,
                            format!("colors must be None (one colour) or \"auto\" (mean shift), got {s:?}"),
                        ));
                    }
                } else if let Ok(1) = c.extract::<i64>() {
                    false
                } else {
                    return Err(raise(
                        py,
                        Kind::InvalidParameter,
                        format!(
                            "colors must be None (one colour) or \"auto\" (mean shift finds how many), got {c}"
                        ),
                    ));
                }
            }
        };
        let mask_img = match (roi, mask) {
            (Some(_), Some(_)) => {
                return Err(raise(
                    py,
                    Kind::InvalidParameter,
                    "give either roi or mask, not both",
                ))
            }
            (None, None) => {
                return Err(raise(
                    py,
                    Kind::InvalidParameter,
                    "give the target as roi=(x, y, w, h) or mask=(H, W) array",
                ))
            }
            (None, Some(m)) => {
                // A bool mask is taken as 0/1.
                let is_bool = m
                    .getattr("dtype")
                    .and_then(|d| d.getattr("kind"))
                    .and_then(|k| k.extract::<String>())
                    .map(|k| k == "b")
                    .unwrap_or(false);
                let m = if is_bool {
                    m.call_method1("astype", ("uint8",))?
                } else {
                    m.clone()
                };
                let arr = arrays::gray_u8(&m, "mask")?;
                let view = arr.as_array();
                let (h, w) = view.dim();
                let data = arrays::contiguous2(view);
                Some(
                    GrayImage::from_raw(w as u32, h as u32, data)
                        .ok_or_else(|| raise(py, Kind::InvalidImage, "mask is too large"))?,
                )
            }
            (Some(_), None) => None,
        };
        let selection = match (&mask_img, roi) {
            (Some(m), _) => Selection::Mask(m),
            (None, Some(r)) => Selection::Roi(parse_roi(r)?),
            (None, None) => unreachable!("checked above"),
        };
        let options = ModelOptions {
            shape,
            bandwidth,
            ..ModelOptions::default()
        };
        let model = py
            .detach(|| {
                if multicolor {
                    FuzzyColorModel::fit_multicolor(&img, selection, &options)
                } else {
                    FuzzyColorModel::fit(&img, selection, &options)
                }
            })
            .map_err(|e| to_pyerr(py, e))?;
        Ok(Self { model })
    }

    /// `C_p` (eq. 5) of every pixel: an `(H, W)` float32 array in [0, 1].
    fn membership<'py>(&self, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let py = image.py();
        let img = rgb_image(image, "image")?;
        let (w, h) = img.dimensions();
        let out = py.detach(|| self.model.membership(&img).into_raw());
        let arr = Array2::from_shape_vec((h as usize, w as usize), out)
            .map_err(|e| raise(py, Kind::InvalidImage, e.to_string()))?;
        Ok(arr.into_pyarray(py))
    }

    /// The α-cut region: `(mask, blob)` with `mask` an `(H, W)` bool array and `blob` a dict
    /// (`pixels`, `center_x`, `center_y`, `bbox`, `confidence`, `mean_lab`) or None if empty.
    #[pyo3(signature = (image, alpha = 0.2))]
    fn alpha_cut<'py>(
        &self,
        image: &Bound<'py, PyAny>,
        alpha: f32,
    ) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyDict>>)> {
        let py = image.py();
        let img = rgb_image(image, "image")?;
        let (w, h) = img.dimensions();
        let region = py
            .detach(|| self.model.alpha_cut(&img, alpha))
            .map_err(|e| to_pyerr(py, e))?;
        let mask: Vec<bool> = region.mask.into_raw().into_iter().map(|v| v != 0).collect();
        let mask = Array2::from_shape_vec((h as usize, w as usize), mask)
            .map_err(|e| raise(py, Kind::InvalidImage, e.to_string()))?
            .into_pyarray(py)
            .into_any();
        let blob = match region.blob {
            None => None,
            Some(b) => {
                let d = PyDict::new(py);
                d.set_item("pixels", b.pixels)?;
                d.set_item("center_x", b.center_x)?;
                d.set_item("center_y", b.center_y)?;
                d.set_item("bbox", (b.bbox.x, b.bbox.y, b.bbox.width, b.bbox.height))?;
                d.set_item("confidence", b.confidence)?;
                d.set_item("mean_lab", b.mean_lab.to_vec())?;
                Some(d)
            }
        };
        Ok((mask, blob))
    }

    /// `C_p` of one Lab colour `(L, a, b)`.
    fn truth(&self, lab: (f32, f32, f32)) -> f32 {
        self.model.truth([lab.0, lab.1, lab.2])
    }

    /// Number of colours in the model.
    #[getter]
    fn n_colors(&self) -> usize {
        self.model.colors().len()
    }

    /// The membership centres `(L, a, b)` of each colour.
    #[getter]
    fn centers(&self) -> Vec<(f32, f32, f32)> {
        self.model
            .colors()
            .iter()
            .map(|c| {
                let [l, a, b] = c.centers();
                (l, a, b)
            })
            .collect()
    }

    /// The model as JSON text.
    fn to_json(&self) -> String {
        self.model.to_json()
    }

    /// A model from JSON written by `to_json`; a `ParseError` (with `line`, `column`) if it does
    /// not parse or describes an invalid model.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        FuzzyColorModel::from_json(text)
            .map(|model| Self { model })
            .map_err(|e| to_pyerr(py, e))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyFuzzyColorModel>()
            .map(|o| o.get().model == self.model)
            .unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        format!(
            "FuzzyColorModel(n_colors={}, centers={:?})",
            self.model.colors().len(),
            self.centers()
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(py, "FuzzyColorModel", self.model.to_json())
    }

    fn __copy__(&self) -> Self {
        Self {
            model: self.model.clone(),
        }
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.__copy__()
    }
}

/// The tracker's answer for one frame. When `found` is False the geometry is the last known
/// position (never NaN), `pixels` is 0 and `confidence` is 0.
#[pyclass(name = "Track", module = "pysoftvision", frozen, get_all)]
pub(crate) struct PyTrack {
    /// 0-based frame index.
    frame: u64,
    /// Whether the target was found.
    found: bool,
    /// Sub-pixel centre x (pixel centres at integer + 0.5).
    center_x: f32,
    /// Sub-pixel centre y.
    center_y: f32,
    /// Pixels in the α-cut.
    pixels: usize,
    /// Bounding box `(x, y, w, h)`.
    bbox: (u32, u32, u32, u32),
    /// Mean region membership of the cut pixels, in [alpha, 1] (0 when lost).
    confidence: f32,
    /// The window classified, `(x, y, w, h)`.
    search_window: (u32, u32, u32, u32),
    /// Whether the whole frame was searched.
    reacquired: bool,
}

impl From<&PyTrack> for Track {
    fn from(t: &PyTrack) -> Self {
        let r = |(x, y, w, h): (u32, u32, u32, u32)| Rect::new(x, y, w, h);
        Self {
            frame: t.frame,
            found: t.found,
            center_x: t.center_x,
            center_y: t.center_y,
            pixels: t.pixels,
            bbox: r(t.bbox),
            confidence: t.confidence,
            search_window: r(t.search_window),
            reacquired: t.reacquired,
        }
    }
}

impl From<Track> for PyTrack {
    fn from(t: Track) -> Self {
        let r = |r: Rect| (r.x, r.y, r.width, r.height);
        Self {
            frame: t.frame,
            found: t.found,
            center_x: t.center_x,
            center_y: t.center_y,
            pixels: t.pixels,
            bbox: r(t.bbox),
            confidence: t.confidence,
            search_window: r(t.search_window),
            reacquired: t.reacquired,
        }
    }
}

#[pymethods]
impl PyTrack {
    fn __repr__(&self) -> String {
        format!(
            "Track(frame={}, found={}, center_x={:.2}, center_y={:.2}, pixels={}, bbox={:?}, confidence={:.3})",
            self.frame,
            if self.found { "True" } else { "False" },
            self.center_x,
            self.center_y,
            self.pixels,
            self.bbox,
            self.confidence
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyTrack>()
            .map(|o| Track::from(o.get()) == Track::from(self))
            .unwrap_or(false)
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let json = serde_json::to_string(&Track::from(self))
            .map_err(|e| raise(py, Kind::InvalidParameter, e.to_string()))?;
        reduce(py, "Track", json)
    }

    fn __copy__(&self) -> Self {
        PyTrack::from(Track::from(self))
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.__copy__()
    }
}

/// The adaptive fuzzy colour tracker: predicts a search window, classifies inside it, measures
/// the blob, re-acquires over the whole frame when lost, and moves the model's centres toward the
/// region's mean colour with smoothing `gamma` (0: fixed model).
#[pyclass(name = "ColorTracker", module = "pysoftvision")]
pub(crate) struct PyColorTracker {
    tracker: ColorTracker,
}

#[pymethods]
impl PyColorTracker {
    /// `ColorTracker(model, alpha=0.2, gamma=0.5, roi=None)`; `roi=(x, y, w, h)` starts the search
    /// there (else the first frame is searched whole).
    #[new]
    #[pyo3(signature = (model, alpha = 0.2, gamma = 0.5, roi = None))]
    fn new(
        py: Python<'_>,
        model: &Bound<'_, PyAny>,
        alpha: f32,
        gamma: f32,
        roi: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let model = model.cast::<PyFuzzyColorModel>().map_err(|_| {
            PyTypeError::new_err(format!(
                "model must be a pysoftvision.FuzzyColorModel, got {}",
                model
                    .get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
        let config = TrackerConfig {
            alpha,
            gamma,
            ..TrackerConfig::default()
        };
        let mut tracker =
            ColorTracker::new(model.get().model.clone(), config).map_err(|e| to_pyerr(py, e))?;
        if let Some(r) = roi {
            tracker = tracker
                .with_start(parse_roi(r)?)
                .map_err(|e| to_pyerr(py, e))?;
        }
        Ok(Self { tracker })
    }

    /// Track the target in the next `(H, W, 3)` uint8 frame (a float frame in [0, 1] is taken as
    /// `round(255 v)`). Errors (grayscale, a size change) leave the tracker unchanged.
    fn update(&mut self, frame: &Bound<'_, PyAny>) -> PyResult<PyTrack> {
        let py = frame.py();
        check_not_gray(frame, "frame")?;
        if let Some((w, h, data)) = float_rgb(frame, "frame")? {
            let (w, h) = (w as u32, h as u32);
            let tracker = &mut self.tracker;
            return py
                .detach(|| tracker.update_raw(&data, w, h, 3))
                .map(PyTrack::from)
                .map_err(|e| to_pyerr(py, e));
        }
        let arr = arrays::rgb_u8(frame, "frame")?;
        let view = arr.as_array();
        let (h, w, _) = view.dim();
        let (w, h) = (
            u32::try_from(w).map_err(|_| raise(py, Kind::InvalidImage, "frame is too wide"))?,
            u32::try_from(h).map_err(|_| raise(py, Kind::InvalidImage, "frame is too tall"))?,
        );
        let tracker = &mut self.tracker;
        // A C-contiguous frame is read in place; any other layout is copied once.
        let result = match view.as_slice() {
            Some(data) => py.detach(|| tracker.update_raw(data, w, h, 3)),
            None => {
                let data = arrays::contiguous3(view);
                py.detach(|| tracker.update_raw(&data, w, h, 3))
            }
        };
        result.map(PyTrack::from).map_err(|e| to_pyerr(py, e))
    }

    /// The current (adapted) model, as a copy.
    #[getter]
    fn model(&self) -> PyFuzzyColorModel {
        PyFuzzyColorModel {
            model: self.tracker.model().clone(),
        }
    }

    /// Forget the position (keep the model); the next frame is searched whole.
    fn reset(&mut self) {
        self.tracker.reset();
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let json = serde_json::to_string(&self.tracker)
            .map_err(|e| raise(py, Kind::InvalidParameter, e.to_string()))?;
        reduce(py, "ColorTracker", json)
    }

    fn __copy__(&self) -> Self {
        Self {
            tracker: self.tracker.clone(),
        }
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.__copy__()
    }
}

/// The generated ball sequence: `(frames, truth)` with `frames` an `(N, H, W, 3)` uint8 array and
/// `truth` a dict of per-frame arrays.
#[pyfunction(name = "_ball_sequence")]
#[pyo3(signature = (frames = 100, width = 640, height = 480, seed = 0, noise_sigma = 2.5, light_changes = true))]
fn ball_sequence_py<'py>(
    py: Python<'py>,
    frames: usize,
    width: u32,
    height: u32,
    seed: u64,
    noise_sigma: f32,
    light_changes: bool,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let config = BallSceneConfig {
        frames,
        seed,
        noise_sigma,
        light_changes,
        ..BallSceneConfig::scaled(width, height)
    };
    let (pixels, truth) = py
        .detach(|| -> Result<_, Error> {
            let scene = BallScene::new(config)?;
            let mut pixels = Vec::with_capacity(frames * width as usize * height as usize * 3);
            let mut truth = Vec::with_capacity(frames);
            let mut img = RgbImage::new(width, height);
            for i in 0..frames {
                truth.push(scene.render_into(i, &mut img));
                pixels.extend_from_slice(img.as_raw());
            }
            Ok((pixels, truth))
        })
        .map_err(|e| to_pyerr(py, e))?;
    let arr = Array4::from_shape_vec((frames, height as usize, width as usize, 3), pixels)
        .map_err(|e| raise(py, Kind::InvalidParameter, e.to_string()))?;
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&fuzzy_color::GroundTruth) -> f32| {
        Array1::from_iter(truth.iter().map(f)).into_pyarray(py)
    };
    d.set_item("center_x", col(&|t| t.center_x))?;
    d.set_item("center_y", col(&|t| t.center_y))?;
    d.set_item("radius", col(&|t| t.radius))?;
    d.set_item("light_intensity", col(&|t| t.light_intensity))?;
    d.set_item(
        "visible_pixels",
        Array1::from_iter(truth.iter().map(|t| t.visible_pixels as i64)).into_pyarray(py),
    )?;
    let colors: Vec<f32> = truth.iter().flat_map(|t| t.light_color).collect();
    d.set_item(
        "light_color",
        Array2::from_shape_vec((frames, 3), colors)
            .map_err(|e| raise(py, Kind::InvalidParameter, e.to_string()))?
            .into_pyarray(py),
    )?;
    Ok((arr.into_pyarray(py).into_any(), d))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFuzzyColorModel>()?;
    m.add_class::<PyColorTracker>()?;
    m.add_class::<PyTrack>()?;
    m.add_function(wrap_pyfunction!(ball_sequence_py, m)?)?;
    m.add_function(wrap_pyfunction!(restore, m)?)?;
    Ok(())
}
