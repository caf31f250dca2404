//! `detect_circles`, `sobel_edges`, `Circle` and the synthetic circle scenes (paper section 3).

use crate::arrays;
use crate::errors::{raise, Kind};
use ga_circle::synthetic::{experiment_case, Benchmark, ExperimentSet, Scene};
use ga_circle::{CircleOptions, Error};
use image::{DynamicImage, GrayImage, RgbImage};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// A detected circle: `center_x` is the column, `center_y` the row (pixel centres at integer
/// coordinates), `radius` in pixels, `score` the eq. 19 fitness in [0, 1].
#[pyclass(name = "Circle", module = "pysoftvision", frozen, eq)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PyCircle {
    #[pyo3(get)]
    center_x: f32,
    #[pyo3(get)]
    center_y: f32,
    #[pyo3(get)]
    radius: f32,
    #[pyo3(get)]
    score: f32,
}

#[pymethods]
impl PyCircle {
    #[new]
    #[pyo3(signature = (center_x, center_y, radius, score = 1.0))]
    fn new(center_x: f32, center_y: f32, radius: f32, score: f32) -> Self {
        Self {
            center_x,
            center_y,
            radius,
            score,
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Circle(center_x={:.3}, center_y={:.3}, radius={:.3}, score={:.3})",
            self.center_x, self.center_y, self.radius, self.score
        )
    }

    /// `(center_x, center_y, radius)`.
    fn as_tuple(&self) -> (f32, f32, f32) {
        (self.center_x, self.center_y, self.radius)
    }

    /// Pickling and `copy`: a circle is rebuilt from its four numbers.
    fn __getnewargs__(&self) -> (f32, f32, f32, f32) {
        (self.center_x, self.center_y, self.radius, self.score)
    }

    fn __copy__(&self) -> Self {
        *self
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        *self
    }
}

/// The Python class of `detect_circles`' result: a `list` of `Circle` that also carries the
/// edge map's choice (`automatic`, `noise_sigma`, `presmooth`, `edge_threshold`) as
/// attributes. Plain Python, so it pickles and copies as a list with a `__dict__`.
const CIRCLE_LIST: &std::ffi::CStr = c"
class CircleList(list):
    \"\"\"The circles ``detect_circles`` found (a ``list`` of ``Circle``, best score first) and how
    it made its edge map: ``automatic`` (whether it chose the smoothing or the threshold itself),
    ``noise_sigma`` (its noise estimate in grey levels, ``None`` when both were given),
    ``presmooth`` (whether it blurred before Sobel) and ``edge_threshold`` (the Sobel-magnitude
    threshold used).\"\"\"

    def __repr__(self):
        return (f'CircleList({list.__repr__(self)}, presmooth={self.presmooth}, '
                f'edge_threshold={self.edge_threshold:.1f}, noise_sigma={self.noise_sigma})')
";

/// A float image with values in [0, 1] as uint8 (`round(255 · v)`), any other array unchanged;
/// floats outside [0, 1] (or NaN) are an `InvalidImageError` that says how to convert.
fn as_uint8<'py>(image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = image.py();
    let Ok(dtype) = image.getattr("dtype") else {
        return Ok(image.clone());
    };
    let kind: String = dtype.getattr("kind")?.extract()?;
    if kind != "f" {
        return Ok(image.clone());
    }
    let size: usize = image.getattr("size")?.extract()?;
    if size > 0 {
        let lo: f64 = image.call_method0("min")?.extract()?;
        let hi: f64 = image.call_method0("max")?.extract()?;
        if !(lo >= 0.0 && hi <= 1.0) {
            return Err(raise(
                py,
                Kind::InvalidImage,
                format!(
                    "a float image must have values in [0, 1], got [{lo}, {hi}]; pass uint8 \
                     (e.g. np.clip(image, 0, 255).astype(np.uint8)) or scale it to [0, 1]"
                ),
            ));
        }
    }
    image
        .call_method1("__mul__", (255.0,))?
        .call_method0("round")?
        .call_method1("astype", ("uint8",))
}

fn to_pyerr(py: Python<'_>, e: Error) -> PyErr {
    match e {
        Error::EmptyImage { .. } => raise(py, Kind::InvalidImage, e.to_string()),
        other => raise(py, Kind::InvalidParameter, other.to_string()),
    }
}

/// A grey or RGB uint8 array as an image (`(H, W)` or `(H, W, 3)`, any strides).
enum Input {
    Gray(GrayImage),
    Rgb(RgbImage),
}

impl Input {
    fn extract(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let ndim = obj.cast::<PyUntypedArray>().map(|a| a.ndim()).unwrap_or(2);
        let size_error = |h: usize, w: usize| {
            raise(
                obj.py(),
                Kind::InvalidImage,
                format!("image of {h}x{w} pixels is too large"),
            )
        };
        if ndim == 3 {
            let arr = arrays::rgb_u8(obj, "image")?;
            let view = arr.as_array();
            let (h, w, _) = view.dim();
            let (hh, ww) = (u32::try_from(h), u32::try_from(w));
            let (Ok(hh), Ok(ww)) = (hh, ww) else {
                return Err(size_error(h, w));
            };
            RgbImage::from_raw(ww, hh, arrays::contiguous3(view))
                .map(Input::Rgb)
                .ok_or_else(|| size_error(h, w))
        } else {
            if ndim != 2 {
                let shape = obj
                    .cast::<PyUntypedArray>()
                    .map(|a| a.shape().to_vec())
                    .unwrap_or_default();
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "image must have shape (H, W) or (H, W, 3), got shape {}",
                    crate::arrays::shape_str(&shape)
                )));
            }
            let arr = arrays::gray_u8(obj, "image")?;
            let view = arr.as_array();
            let (h, w) = view.dim();
            let (hh, ww) = (u32::try_from(h), u32::try_from(w));
            let (Ok(hh), Ok(ww)) = (hh, ww) else {
                return Err(size_error(h, w));
            };
            GrayImage::from_raw(ww, hh, arrays::contiguous2(view))
                .map(Input::Gray)
                .ok_or_else(|| size_error(h, w))
        }
    }

    fn into_gray(self) -> GrayImage {
        match self {
            Input::Gray(g) => g,
            // Rec. 709 luma, as `image` converts (the conversion lives in the image crate).
            Input::Rgb(rgb) => DynamicImage::ImageRgb8(rgb).to_luma8(),
        }
    }
}

/// Detect circles with the genetic algorithm of the paper's section 3.
///
/// `image` is an `(H, W)` or `(H, W, 3)` uint8 array, or a float array with values in [0, 1]
/// (scaled by 255). Returns a `CircleList`: up to `max_circles` `Circle`s, best score first (an
/// image with fewer than three edge points gives an empty one), with the edge map's choice as
/// attributes (`presmooth`, `edge_threshold`, `noise_sigma`, `automatic`). Radii in pixels;
/// `max_radius=None` means half the image's smaller side.
///
/// `presmooth=None` and `edge_threshold=None` (the defaults) let the detector choose them from
/// the image: it estimates the noise σ (the median response of Immerkær's second-difference
/// operator), blurs with a 5-tap binomial when σ ≥ 1 grey level, and thresholds the Sobel
/// magnitude at the larger of 3.5 noise scales and 35 % of its 99.9th percentile (capped at 64).
/// The GA searches that band; its best few circles are refined by least squares on sub-pixel
/// edge points whose gradient agrees with the radius, and rescored on the edges thinned by
/// non-maximum suppression, counting only samples whose gradient points along the radius with
/// one polarity, so straight occluding edges neither pull the fit nor score as arcs.
///
/// Each circle's GA stops as soon as a circle scores `target_fitness` (not NaN; default 0.95,
/// a rim of the image, which the refinement then settles — with `refine=False` the GA's own
/// circle is returned, so pass 1.0 to let it polish that one); when its best fitness has not
/// improved for `stall_generations` generations; or sooner, after `confirm_generations` (≥ 1,
/// default 3) generations without improvement, once that best scores at least
/// `confirm_fitness` (in [0, 1], default 0.8; 1 waits for the full stall rule).
///
/// Raises `InvalidParameterError` (a `ValueError`) for options out of range, e.g. `min_radius >
/// max_radius` or a `min_radius` no circle in the image can have, and `InvalidImageError` for an
/// empty image or floats outside [0, 1]. The GIL is released while detecting.
#[pyfunction(name = "detect_circles")]
#[pyo3(signature = (
    image, max_circles = 1, min_radius = 5.0, max_radius = None, seed = 0, *,
    edge_threshold = None, presmooth = None, refine = true, oriented_edges = true,
    min_score = 0.3, min_distance = None, thin_edges = true, center_margin = 0.0, completeness_weight = 0.0, preferred_radius = None,
    size_weight = 1.0, population_size = 64, max_generations = 60, stall_generations = 8,
    parallel = false, confirm_fitness = 0.8, confirm_generations = 3, target_fitness = 0.95,
))]
#[allow(clippy::too_many_arguments)] // the Python keyword interface
fn detect_circles_py<'py>(
    image: &Bound<'py, PyAny>,
    max_circles: usize,
    min_radius: f32,
    max_radius: Option<f32>,
    seed: u64,
    edge_threshold: Option<f32>,
    presmooth: Option<bool>,
    refine: bool,
    oriented_edges: bool,
    min_score: f32,
    min_distance: Option<f32>,
    thin_edges: bool,
    center_margin: f32,
    completeness_weight: f32,
    preferred_radius: Option<f32>,
    size_weight: f32,
    population_size: usize,
    max_generations: usize,
    stall_generations: usize,
    parallel: bool,
    confirm_fitness: f32,
    confirm_generations: i64,
    target_fitness: f32,
) -> PyResult<Bound<'py, PyAny>> {
    let py = image.py();
    // A negative count is out of range like 0 (not an overflow of the unsigned option).
    let confirm_generations = usize::try_from(confirm_generations)
        .ok()
        .filter(|&g| g >= 1)
        .ok_or_else(|| {
            raise(
                py,
                Kind::InvalidParameter,
                format!(
                    "invalid parameter `confirm_generations`: must be >= 1, got \
                     {confirm_generations}"
                ),
            )
        })?;
    let input = Input::extract(&as_uint8(image)?)?;
    let options = CircleOptions {
        min_radius,
        max_radius,
        max_circles,
        edge_threshold,
        presmooth,
        min_score,
        min_distance,
        thin_edges,
        center_margin,
        oriented_edges,
        refine,
        completeness_weight,
        preferred_radius,
        size_weight,
        population_size,
        max_generations,
        stall_generations,
        confirm_fitness,
        confirm_generations,
        target_fitness,
        parallel,
        seed,
        ..CircleOptions::default()
    };
    let found = py
        .detach(|| ga_circle::detect(&input.into_gray(), &options))
        .map_err(|e| to_pyerr(py, e))?;
    let circles: Vec<PyCircle> = found
        .circles
        .into_iter()
        .map(|c| PyCircle {
            center_x: c.center_x,
            center_y: c.center_y,
            radius: c.radius,
            score: c.score,
        })
        .collect();
    let class = py.import("pysoftvision._native")?.getattr("CircleList")?;
    let list = class.call1((circles,))?;
    let e = found.edges;
    list.setattr("automatic", e.automatic)?;
    list.setattr("noise_sigma", e.noise_sigma)?;
    list.setattr("presmooth", e.presmooth)?;
    list.setattr("edge_threshold", e.edge_threshold)?;
    Ok(list)
}

/// The Sobel gradient magnitude `√(gx² + gy²)` of an `(H, W)` or `(H, W, 3)` uint8 image as
/// `(H, W)` float32 (3×3 kernels, replicated borders; a step of h grey levels gives 4h).
/// Threshold it (`sobel_edges(img) > 128`) for the edge map the detector uses.
#[pyfunction(name = "sobel_edges")]
#[pyo3(signature = (image, /))]
fn sobel_edges_py<'py>(image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let py = image.py();
    let gray = Input::extract(&as_uint8(image)?)?.into_gray();
    let (w, h) = gray.dimensions();
    if w == 0 || h == 0 {
        return Ok(Array2::<f32>::zeros((h as usize, w as usize)).into_pyarray(py));
    }
    let mag = py
        .detach(|| ga_circle::sobel_edges(&gray).map(|g| g.magnitude_image().into_raw()))
        .map_err(|e| to_pyerr(py, e))?;
    let arr = Array2::from_shape_vec((h as usize, w as usize), mag)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

/// Native half of `pysoftvision.synthetic.circle_image` (which documents the arguments).
#[pyfunction(name = "_circle_image")]
#[pyo3(signature = (circles, width, height, background, foreground, noise_sigma, occlusion, clutter, seed))]
#[allow(clippy::too_many_arguments)]
fn circle_image_py<'py>(
    py: Python<'py>,
    circles: Vec<(f32, f32, f32, Option<f32>)>,
    width: u32,
    height: u32,
    background: u8,
    foreground: u8,
    noise_sigma: f32,
    occlusion: f32,
    clutter: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<u8>>> {
    if !(noise_sigma.is_finite() && noise_sigma >= 0.0) {
        return Err(raise(
            py,
            Kind::InvalidParameter,
            format!("noise_sigma must be >= 0, got {noise_sigma}"),
        ));
    }
    if !(0.0..1.0).contains(&occlusion) {
        return Err(raise(
            py,
            Kind::InvalidParameter,
            format!("occlusion must be in [0, 1), got {occlusion}"),
        ));
    }
    if u64::from(width) * u64::from(height) > 1 << 28 {
        return Err(raise(
            py,
            Kind::InvalidParameter,
            format!("{width}x{height} is too large"),
        ));
    }
    let mut scene = Scene::new(width, height)
        .levels(background, foreground)
        .noise(noise_sigma)
        .occlusion(occlusion)
        .clutter(clutter)
        .seed(seed);
    for (x, y, r, ring) in circles {
        if !(r.is_finite() && r > 0.0 && x.is_finite() && y.is_finite()) {
            return Err(raise(
                py,
                Kind::InvalidParameter,
                format!("circle ({x}, {y}, {r}): needs finite coordinates and radius > 0"),
            ));
        }
        scene = match ring {
            Some(w) => scene.ring(x, y, r, w),
            None => scene.disk(x, y, r),
        };
    }
    let img = py.detach(|| scene.render());
    let arr = Array2::from_shape_vec((height as usize, width as usize), img.into_raw())
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

/// An experiment image and its circles (x, y, r).
type ImageAndTruth<'py> = (Bound<'py, PyArray2<u8>>, Vec<(f32, f32, f32)>);

/// Native half of `pysoftvision.synthetic.circle_experiment_case`.
#[pyfunction(name = "_circle_experiment_case")]
#[pyo3(signature = (set, index, parameter = None))]
fn circle_experiment_case_py<'py>(
    py: Python<'py>,
    set: &str,
    index: usize,
    parameter: Option<f64>,
) -> PyResult<ImageAndTruth<'py>> {
    let set = match (set, parameter) {
        ("table1", _) => ExperimentSet::Table1,
        ("subpixel", _) => ExperimentSet::Subpixel,
        ("noise", p) => ExperimentSet::Noise(p.unwrap_or(40.0) as f32),
        ("occlusion", p) => ExperimentSet::Occlusion(p.unwrap_or(0.4) as f32),
        ("multi", p) => ExperimentSet::Multi(p.unwrap_or(5.0) as usize),
        ("clutter", p) => ExperimentSet::Clutter(p.unwrap_or(20.0) as usize),
        (other, _) => {
            return Err(raise(
                py,
                Kind::InvalidParameter,
                format!("unknown experiment set {other:?}; expected table1, subpixel, noise, occlusion, multi or clutter"),
            ))
        }
    };
    let case = py.detach(|| experiment_case(set, index));
    let (w, h) = case.image.dimensions();
    let arr = Array2::from_shape_vec((h as usize, w as usize), case.image.into_raw())
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    Ok((arr.into_pyarray(py), case.truth))
}

/// An image of a benchmark subset, its circles, the radius range and circle count a user gives.
type BenchmarkCase<'py> = (
    Bound<'py, PyArray2<u8>>,
    Vec<(f32, f32, f32)>,
    (f32, f32),
    usize,
);

/// Case `index` of the benchmark subset `name` (`clean`, `noise10`, `noise20`, `noise40`,
/// `occlusion20`, `occlusion40`, `occlusion60`, `clutter20`, `contrast80`, `contrast40`,
/// `multi4`, `brick`, `gravel`): `(image, truth, (min_radius, max_radius), max_circles)`.
#[pyfunction(name = "_circle_benchmark_case")]
fn circle_benchmark_case_py<'py>(
    py: Python<'py>,
    name: &str,
    index: usize,
) -> PyResult<BenchmarkCase<'py>> {
    let Some(set) = Benchmark::from_name(name) else {
        return Err(unknown_subset(py, name));
    };
    let case = py.detach(|| set.case(index));
    let (w, h) = case.image.dimensions();
    let arr = Array2::from_shape_vec((h as usize, w as usize), case.image.into_raw())
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    Ok((
        arr.into_pyarray(py),
        case.truth,
        set.radius_range(),
        set.circles_per_image(),
    ))
}

/// The paper's Table 1 (`ga_circle::experiments::table1`) with `runs` seeds per image, as JSON.
#[pyfunction(name = "_circle_table1")]
fn circle_table1_py(py: Python<'_>, runs: u64) -> PyResult<String> {
    let report = py
        .detach(|| ga_circle::experiments::table1(runs))
        .map_err(|e| to_pyerr(py, e))?;
    Ok(report.to_json())
}

/// The paper's Fig. 9 (`ga_circle::experiments::fig9`) with `seeds` seeds per radius, as JSON.
#[pyfunction(name = "_circle_fig9")]
fn circle_fig9_py(py: Python<'_>, seeds: u64) -> PyResult<String> {
    let report = py
        .detach(|| ga_circle::experiments::fig9(seeds))
        .map_err(|e| to_pyerr(py, e))?;
    Ok(report.to_json())
}

/// Images `0..n` of the benchmark subset `name` with the defaults
/// (`ga_circle::experiments::benchmark`), as JSON with the per-subset figures added.
#[pyfunction(name = "_circle_benchmark")]
fn circle_benchmark_py(py: Python<'_>, name: &str, n: usize) -> PyResult<String> {
    use ga_circle::experiments::{benchmark, benchmark_options};
    let Some(set) = Benchmark::from_name(name) else {
        return Err(unknown_subset(py, name));
    };
    let report = py
        .detach(|| benchmark(set, 0..n, &benchmark_options(set)))
        .map_err(|e| to_pyerr(py, e))?;
    let mut value = serde_json::to_value(&report)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    let mean = report.mean_error();
    value["found"] = report.found().into();
    value["circles"] = report.circles().into();
    value["found_fraction"] = report.found_fraction().into();
    value["mean_error"] = serde_json::json!(mean);
    value["false_circles"] = report.false_circles().into();
    value["median_ms"] = report.median_ms().into();
    Ok(value.to_string())
}

fn unknown_subset(py: Python<'_>, name: &str) -> PyErr {
    let names: Vec<String> = Benchmark::ALL.iter().map(|b| b.name()).collect();
    raise(
        py,
        Kind::InvalidParameter,
        format!(
            "unknown benchmark subset {name:?}; expected one of {}",
            names.join(", ")
        ),
    )
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(circle_benchmark_case_py, m)?)?;
    m.add_function(wrap_pyfunction!(circle_table1_py, m)?)?;
    m.add_function(wrap_pyfunction!(circle_fig9_py, m)?)?;
    m.add_function(wrap_pyfunction!(circle_benchmark_py, m)?)?;
    m.add_class::<PyCircle>()?;
    let code = PyModule::from_code(
        m.py(),
        CIRCLE_LIST,
        c"pysoftvision/_circle_list.py",
        c"pysoftvision._circle_list",
    )?;
    let class = code.getattr("CircleList")?;
    // Pickle finds the class where its `__module__` says.
    class.setattr("__module__", "pysoftvision._native")?;
    m.add("CircleList", class)?;
    m.add_function(wrap_pyfunction!(detect_circles_py, m)?)?;
    m.add_function(wrap_pyfunction!(sobel_edges_py, m)?)?;
    m.add_function(wrap_pyfunction!(circle_image_py, m)?)?;
    m.add_function(wrap_pyfunction!(circle_experiment_case_py, m)?)?;
    Ok(())
}
