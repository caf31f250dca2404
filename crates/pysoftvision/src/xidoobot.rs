//! XidooBot (§4.5): the loop on the emulators (`_xidoobot_run`) or on devices with a Python
//! frame iterator (`_xidoobot_run_devices`), the rendered room's frames (`room_frames`), and the
//! Monte Carlo Hausdorff matcher: `directed_hausdorff`, `partial_hausdorff`,
//! `hausdorff_locate` and the seeded edge scenes its tests use.

use crate::arrays;
use crate::errors::{raise, Kind};
use image::{GrayImage, RgbImage};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use xidoobot::hausdorff::{
    edge_scene, landmark_model, DistanceImage, EdgeModel, EdgeSceneConfig, HausdorffMatcher,
    MatcherConfig,
};

fn to_pyerr(py: Python<'_>, e: xidoobot::Error) -> PyErr {
    match e {
        xidoobot::Error::BadFrame { .. } => raise(py, Kind::InvalidImage, e.to_string()),
        other => raise(py, Kind::InvalidParameter, other.to_string()),
    }
}

fn edges_image(edges: &Bound<'_, PyAny>) -> PyResult<GrayImage> {
    let arr = arrays::gray_u8(edges, "edges")?;
    let view = arr.as_array();
    let (h, w) = (arr.shape()[0] as u32, arr.shape()[1] as u32);
    let data = arrays::contiguous2(view);
    GrayImage::from_raw(w, h, data)
        .ok_or_else(|| raise(edges.py(), Kind::InvalidImage, "edges buffer size"))
}

/// The edge image and the model of a call, checked.
fn edges_and_model(
    edges: &Bound<'_, PyAny>,
    points: Vec<(f32, f32)>,
) -> PyResult<(GrayImage, EdgeModel)> {
    let img = edges_image(edges)?;
    let model = EdgeModel::new(points.into_iter().map(|(x, y)| [x, y]).collect())
        .map_err(|e| to_pyerr(edges.py(), e))?;
    Ok((img, model))
}

/// Exact directed Hausdorff distance max_a min_b |a − b| of two (x, y) point lists (SciPy's
/// `directed_hausdorff` value).
#[pyfunction(name = "directed_hausdorff")]
fn directed_hausdorff_py(a: Vec<(f64, f64)>, b: Vec<(f64, f64)>) -> f64 {
    let a: Vec<[f64; 2]> = a.into_iter().map(|(x, y)| [x, y]).collect();
    let b: Vec<[f64; 2]> = b.into_iter().map(|(x, y)| [x, y]).collect();
    xidoobot::hausdorff::directed_hausdorff(&a, &b)
}

/// Partial directed Hausdorff distance of `model` (points relative to its origin) placed at
/// pixel (x, y) and `scale` to the non-zero pixels of `edges` (`fraction` = 1: the full one),
/// through the exact Euclidean distance transform.
#[pyfunction(name = "partial_hausdorff")]
#[pyo3(signature = (edges, model, x, y, scale = 1.0, fraction = 1.0))]
fn partial_hausdorff_py(
    edges: &Bound<'_, PyAny>,
    model: Vec<(f32, f32)>,
    x: i32,
    y: i32,
    scale: f32,
    fraction: f32,
) -> PyResult<f32> {
    let py = edges.py();
    let (img, model) = edges_and_model(edges, model)?;
    let dt = DistanceImage::from_edges(&img).map_err(|e| to_pyerr(py, e))?;
    xidoobot::hausdorff::partial_hausdorff(&model, &dt, x, y, scale, fraction)
        .map_err(|e| to_pyerr(py, e))
}

/// Locates `model` in the edge image `edges` ((H, W) uint8, non-zero = edge): the Monte Carlo
/// search (default) or the exhaustive one. Returns a dict with found, center_x, center_y,
/// scale, inlier_fraction, partial_hausdorff.
#[pyfunction(name = "hausdorff_locate")]
#[pyo3(signature = (edges, model, *, exhaustive = false, seed = 0, sample_size = 48, candidates = 16, scales = None, tau = 1.0))]
#[allow(clippy::too_many_arguments)]
fn hausdorff_locate_py<'py>(
    edges: &Bound<'py, PyAny>,
    model: Vec<(f32, f32)>,
    exhaustive: bool,
    seed: u64,
    sample_size: usize,
    candidates: usize,
    scales: Option<Vec<f32>>,
    tau: f32,
) -> PyResult<Bound<'py, PyDict>> {
    let py = edges.py();
    let (img, model) = edges_and_model(edges, model)?;
    let config = MatcherConfig {
        seed,
        sample_size,
        candidates,
        tau,
        scales: scales.unwrap_or_else(|| MatcherConfig::default().scales),
        ..MatcherConfig::default()
    };
    let mut matcher = HausdorffMatcher::new(model, config).map_err(|e| to_pyerr(py, e))?;
    let m = py.detach(|| {
        // The frame path: costs straight from the edges, no distance transform.
        if exhaustive {
            matcher.locate_exhaustive_edges(&img)
        } else {
            matcher.locate_edges(&img)
        }
    });
    let d = PyDict::new(py);
    d.set_item("found", m.found)?;
    for (key, value) in [
        ("center_x", m.center_x),
        ("center_y", m.center_y),
        ("scale", m.scale),
        ("inlier_fraction", m.inlier_fraction),
        ("partial_hausdorff", m.partial_hausdorff),
    ] {
        d.set_item(key, value)?;
    }
    Ok(d)
}

/// The 200-point landmark model's points and one seeded 320×240 edge scene of it (30 %
/// occluded, clutter, distractors): `(edges, (x, y), model_points)`.
#[pyfunction(name = "hausdorff_edge_scene")]
#[pyo3(signature = (seed, missing = 0.3))]
#[allow(clippy::type_complexity)]
fn hausdorff_edge_scene_py(
    py: Python<'_>,
    seed: u64,
    missing: f32,
) -> PyResult<(Bound<'_, PyArray2<u8>>, (i32, i32), Vec<(f32, f32)>)> {
    let model = landmark_model();
    let config = EdgeSceneConfig {
        missing,
        ..EdgeSceneConfig::default()
    };
    let (img, truth) = edge_scene(&model, &config, seed);
    let (w, h) = img.dimensions();
    let arr = Array2::from_shape_vec((h as usize, w as usize), img.into_raw())
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    let pts = model.points().iter().map(|p| (p[0], p[1])).collect();
    Ok((arr.into_pyarray(py), truth, pts))
}

/// The closed loop on the emulators and the rendered room, in simulated time: one dict with the
/// run's `summary` and its per-step `steps` as numpy arrays (`pysoftvision.xidoobot.run`).
#[pyfunction(name = "_xidoobot_run")]
#[pyo3(signature = (seconds, motion, controller, detector, loop_rate_hz, seed, settle_s))]
#[allow(clippy::too_many_arguments)]
fn xidoobot_run_py<'py>(
    py: Python<'py>,
    seconds: f64,
    motion: &str,
    controller: &str,
    detector: &str,
    loop_rate_hz: f64,
    seed: u64,
    settle_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let mut config = run_config(py, seconds, motion, controller, detector, loop_rate_hz)?;
    config.scene.seed = seed;
    config.validate().map_err(|e| to_pyerr(py, e))?;
    let stop = std::sync::atomic::AtomicBool::new(false);
    let run = py
        .detach(|| xidoobot::run::run_simulated(&config, &stop))
        .map_err(|e| to_pyerr(py, e))?;
    run_dict(py, &run, settle_s)
}

/// A checked run configuration from the Python arguments (no GIF: Python gets the columns).
fn run_config(
    py: Python<'_>,
    seconds: f64,
    motion: &str,
    controller: &str,
    detector: &str,
    loop_rate_hz: f64,
) -> PyResult<xidoobot::RunConfig> {
    let invalid = |e: String| raise(py, Kind::InvalidParameter, e);
    let config = xidoobot::RunConfig {
        seconds,
        loop_rate_hz,
        motion: motion
            .parse()
            .map_err(|e: geno_fuzzy::Error| invalid(e.to_string()))?,
        controller: xidoobot::run::ControllerChoice::parse(controller)
            .map_err(|e| to_pyerr(py, e))?,
        detector: detector.parse().map_err(|e| to_pyerr(py, e))?,
        gif_every: 0,
        ..xidoobot::RunConfig::default()
    };
    config.validate().map_err(|e| to_pyerr(py, e))?;
    Ok(config)
}

/// A run as `{"summary": {...}, "steps": {column: numpy array}}`.
fn run_dict<'py>(
    py: Python<'py>,
    run: &xidoobot::run::Run,
    settle_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let summary = run.summary(settle_s);
    let out = PyDict::new(py);
    let s = PyDict::new(py);
    s.set_item("steps", summary.steps)?;
    s.set_item("found", summary.found)?;
    s.set_item(
        "max_error_after_settle_px",
        summary.max_error_after_settle_px,
    )?;
    s.set_item(
        "mean_error_after_settle_px",
        summary.mean_error_after_settle_px,
    )?;
    s.set_item(
        "max_truth_error_after_settle_px",
        summary.max_truth_error_after_settle_px,
    )?;
    s.set_item(
        "mean_truth_error_after_settle_px",
        summary.mean_truth_error_after_settle_px,
    )?;
    s.set_item("settle_s", summary.settle_s)?;
    s.set_item("collided", summary.collided)?;
    s.set_item("median_step_us", summary.median_step_us)?;
    s.set_item("controller", run.controller)?;
    s.set_item("motion", run.motion.name())?;
    out.set_item("summary", s)?;
    let steps = PyDict::new(py);
    let column =
        |f: fn(&xidoobot::run::Step) -> f64| -> Vec<f64> { run.steps.iter().map(f).collect() };
    for (name, values) in [
        ("time_s", column(|s| s.time_s)),
        ("error_x_px", column(|s| s.error_x_px)),
        ("error_y_px", column(|s| s.error_y_px)),
        ("truth_error_x_px", column(|s| s.truth_error_x_px)),
        ("truth_error_y_px", column(|s| s.truth_error_y_px)),
        ("pan_command_deg_s", column(|s| s.pan_command_deg_s)),
        ("tilt_command_deg_s", column(|s| s.tilt_command_deg_s)),
        ("base_velocity_mm_s", column(|s| s.base_velocity_mm_s)),
        ("base_rotation_deg_s", column(|s| s.base_rotation_deg_s)),
    ] {
        steps.set_item(name, values.into_pyarray(py))?;
    }
    let found: Vec<bool> = run.steps.iter().map(|s| s.found).collect();
    steps.set_item("found", found.into_pyarray(py))?;
    let collided: Vec<bool> = run.steps.iter().map(|s| s.collided).collect();
    steps.set_item("collided", collided.into_pyarray(py))?;
    out.set_item("steps", steps)?;
    Ok(out)
}

/// Frames from a Python iterator of `(H, W, 3)` uint8 arrays (RGB, or BGR as OpenCV's
/// `VideoCapture` reads them); the run ends when it is exhausted. A Python exception raised by
/// the iterator (Ctrl-C included) or a bad frame ends the run and is kept, to be raised once
/// the loop has stopped the devices.
struct PyFrames {
    frames: Py<PyAny>,
    bgr: bool,
    error: Option<PyErr>,
}

impl PyFrames {
    fn next_image(&self, py: Python<'_>) -> PyResult<Option<RgbImage>> {
        py.check_signals()?;
        let item = match self.frames.bind(py).call_method0("__next__") {
            Ok(item) => item,
            Err(e) if e.is_instance_of::<pyo3::exceptions::PyStopIteration>(py) => return Ok(None),
            Err(e) => return Err(e),
        };
        let arr = arrays::rgb_u8(&item, "frame")?;
        let view = arr.as_array();
        let (h, w, _) = view.dim();
        let mut data = arrays::contiguous3(view);
        if self.bgr {
            for px in data.chunks_exact_mut(3) {
                px.swap(0, 2);
            }
        }
        RgbImage::from_raw(w as u32, h as u32, data)
            .ok_or_else(|| raise(py, Kind::InvalidImage, "frame buffer size"))
            .map(Some)
    }
}

impl xidoobot::run::FrameSource for PyFrames {
    fn next_frame(
        &mut self,
        _context: &xidoobot::run::FrameContext,
    ) -> xidoobot::Result<Option<RgbImage>> {
        Python::attach(|py| match self.next_image(py) {
            Ok(frame) => Ok(frame),
            Err(e) => {
                let message = e.to_string();
                self.error = Some(e);
                Err(xidoobot::Error::FrameSource(message))
            }
        })
    }
}

/// The loop on devices at `camera` and `robot` (serial ports or `tcp://host:port`: the real
/// EVI-D30 and P3-AT, or their emulators) in real time, on the frames of a Python iterator
/// (`pysoftvision.xidoobot.run(frames=...)`).
#[pyfunction(name = "_xidoobot_run_devices")]
#[pyo3(signature = (camera, robot, frames, bgr, seconds, motion, controller, detector, loop_rate_hz, settle_s))]
#[allow(clippy::too_many_arguments)]
fn xidoobot_run_devices_py<'py>(
    py: Python<'py>,
    camera: &str,
    robot: &str,
    frames: &Bound<'py, PyAny>,
    bgr: bool,
    seconds: f64,
    motion: &str,
    controller: &str,
    detector: &str,
    loop_rate_hz: f64,
    settle_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let config = run_config(py, seconds, motion, controller, detector, loop_rate_hz)?;
    let mut source = PyFrames {
        frames: frames.try_iter()?.into_any().unbind(),
        bgr,
        error: None,
    };
    let device = |e: xidoobot::Error| raise(py, Kind::Device, e.to_string());
    let mut head = py
        .detach(|| xidoobot::devices::ViscaHead::open(camera))
        .map_err(&device)?;
    let mut base = py
        .detach(|| xidoobot::devices::ArcosBase::connect(robot))
        .map_err(&device)?;
    let stop = std::sync::atomic::AtomicBool::new(false);
    let result = py.detach(|| {
        let pacer = xidoobot::run::Pacer::RealTime {
            start: std::time::Instant::now(),
        };
        xidoobot::run_loop(
            &config,
            &mut head,
            &mut base,
            &mut source,
            &pacer,
            &stop,
            &|| false,
        )
    });
    // The iterator's own exception (or a bad frame's error) first: it is the cause.
    if let Some(e) = source.error.take() {
        return Err(e);
    }
    let run = result.map_err(|e| match e {
        xidoobot::Error::Device { .. } => device(e),
        other => to_pyerr(py, other),
    })?;
    run_dict(py, &run, settle_s)
}

/// Frames of the rendered room seen from the robot's rest pose (head and base at zero), the
/// ball on `motion`: what a fixed camera would record, for feeding the loop from Python.
#[pyfunction(name = "room_frames")]
#[pyo3(signature = (count, motion = "sine", *, loop_rate_hz = 4.0, seed = 0))]
fn room_frames_py<'py>(
    py: Python<'py>,
    count: usize,
    motion: &str,
    loop_rate_hz: f64,
    seed: u64,
) -> PyResult<Vec<Bound<'py, PyArray3<u8>>>> {
    use xidoobot::run::FrameSource;
    let mut config = run_config(py, 1.0, motion, "fuzzy", "color", loop_rate_hz)?;
    config.seconds = (count.max(1) as f64) / loop_rate_hz;
    config.scene.seed = seed;
    let mut room = xidoobot::run::RenderedRoom::new(&config).map_err(|e| to_pyerr(py, e))?;
    let mut out = Vec::with_capacity(count);
    for step in 0..count {
        let context = xidoobot::run::FrameContext {
            step,
            time_s: step as f64 / loop_rate_hz,
            head: Default::default(),
            base: Default::default(),
            head_rate_deg_s: [0.0, 0.0],
        };
        let Some(frame) = room.next_frame(&context).map_err(|e| to_pyerr(py, e))? else {
            break;
        };
        let (w, h) = frame.dimensions();
        let arr = Array3::from_shape_vec((h as usize, w as usize, 3), frame.into_raw())
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        out.push(arr.into_pyarray(py));
    }
    Ok(out)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(xidoobot_run_py, m)?)?;
    m.add_function(wrap_pyfunction!(xidoobot_run_devices_py, m)?)?;
    m.add_function(wrap_pyfunction!(room_frames_py, m)?)?;
    m.add_function(wrap_pyfunction!(directed_hausdorff_py, m)?)?;
    m.add_function(wrap_pyfunction!(partial_hausdorff_py, m)?)?;
    m.add_function(wrap_pyfunction!(hausdorff_locate_py, m)?)?;
    m.add_function(wrap_pyfunction!(hausdorff_edge_scene_py, m)?)?;
    Ok(())
}
