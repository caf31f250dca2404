//! `pysoftvision.servo`: the geno-fuzzy visual servo of `crates/geno-fuzzy` (paper §4).
//!
//! Scenarios cross the boundary as JSON (the Python `Scenario` class holds the dict), so the one
//! definition of every field and its default stays in Rust.

use crate::errors::{parse_error, raise, Kind};
use geno_fuzzy::{
    Controller, FuzzyController, Gains, Motion, Pid, Proportional, Response, RuleTable, Scenario,
    TuneConfig,
};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

fn to_pyerr(py: Python<'_>, e: geno_fuzzy::Error) -> PyErr {
    match e {
        geno_fuzzy::Error::Fuzzy(fuzzy::Error::Parse {
            line,
            column,
            message,
        }) => parse_error(
            py,
            format!("line {line}, column {column}: {message}"),
            line,
            column,
        ),
        other => raise(py, Kind::InvalidParameter, other.to_string()),
    }
}

fn scenario(py: Python<'_>, json: Option<&str>) -> PyResult<Scenario> {
    match json {
        None => Ok(Scenario::default()),
        Some(text) => Scenario::from_json(text).map_err(|e| to_pyerr(py, e)),
    }
}

fn motion(py: Python<'_>, name: &str) -> PyResult<Motion> {
    name.parse().map_err(|e| to_pyerr(py, e))
}

/// The documented default scenario as JSON.
#[pyfunction]
fn _servo_default_scenario() -> String {
    Scenario::default().to_json()
}

/// Validates a scenario JSON (missing fields default) and returns it complete.
#[pyfunction]
fn _servo_check_scenario(py: Python<'_>, json: &str) -> PyResult<String> {
    Ok(scenario(py, Some(json))?.to_json())
}

/// Case I: Corke's proportional controller, the camera turning by `k` of the error per period.
#[pyclass(name = "Proportional", module = "pysoftvision.servo", frozen)]
#[derive(Clone)]
pub(crate) struct PyProportional {
    inner: Proportional,
}

#[pymethods]
impl PyProportional {
    /// `k` defaults to the paper's 0.15. Raises `InvalidParameterError` for a negative or NaN k.
    #[new]
    #[pyo3(signature = (k = 0.15))]
    fn new(py: Python<'_>, k: f64) -> PyResult<Self> {
        Ok(Self {
            inner: Proportional::new(k).map_err(|e| to_pyerr(py, e))?,
        })
    }
    /// The gain.
    #[getter]
    fn k(&self) -> f64 {
        self.inner.k
    }
    fn __repr__(&self) -> String {
        format!("Proportional(k={})", self.inner.k)
    }
    /// Pickles as `Proportional(k)`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (f64,))> {
        Ok((slf.get_type().into_any(), (slf.get().inner.k,)))
    }
}

/// A PID with velocity feed-forward (the beyond-paper baseline), in Case I's units.
#[pyclass(name = "Pid", module = "pysoftvision.servo", frozen)]
#[derive(Clone)]
pub(crate) struct PyPid {
    inner: Pid,
}

#[pymethods]
impl PyPid {
    /// Raises `InvalidParameterError` for a negative or non-finite gain.
    #[new]
    #[pyo3(signature = (kp, ki = 0.0, kd = 0.0, kff = 0.0))]
    fn new(py: Python<'_>, kp: f64, ki: f64, kd: f64, kff: f64) -> PyResult<Self> {
        Ok(Self {
            inner: Pid::new(kp, ki, kd, kff).map_err(|e| to_pyerr(py, e))?,
        })
    }
    /// (kp, ki, kd, kff).
    #[getter]
    fn gains(&self) -> (f64, f64, f64, f64) {
        (self.inner.kp, self.inner.ki, self.inner.kd, self.inner.kff)
    }
    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!("Pid(kp={}, ki={}, kd={}, kff={})", c.kp, c.ki, c.kd, c.kff)
    }
    /// Pickles as `Pid(kp, ki, kd, kff)`.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (f64, f64, f64, f64))> {
        let c = &slf.get().inner;
        Ok((slf.get_type().into_any(), (c.kp, c.ki, c.kd, c.kff)))
    }
}

/// The fuzzy visual servo controller (Cases II–IV): camera speed = estimated target velocity +
/// gain_output · F(gain_error · e, gain_velocity · speed).
#[pyclass(name = "FuzzyController", module = "pysoftvision.servo", frozen)]
#[derive(Clone)]
pub(crate) struct PyFuzzyController {
    inner: FuzzyController,
}

#[pymethods]
impl PyFuzzyController {
    /// The paper's variables with `rules` (7 rows of 4 labels among NL NM NS ZE PS PM PL; default
    /// Table 2 as printed) and `gains` (error, velocity, output; default 1, 1, 1). Raises
    /// `InvalidParameterError` for a BIOFAM of the wrong shape, an unknown label or a bad gain.
    #[new]
    #[pyo3(signature = (rules = None, gains = (1.0, 1.0, 1.0), scenario = None))]
    fn new(
        py: Python<'_>,
        rules: Option<Vec<Vec<String>>>,
        gains: (f64, f64, f64),
        scenario: Option<&str>,
    ) -> PyResult<Self> {
        let s = self::scenario(py, scenario)?;
        let table = match rules {
            None => RuleTable::paper(),
            Some(r) => RuleTable::from_labels(&r).map_err(|e| to_pyerr(py, e))?,
        };
        let gains = Gains {
            error: gains.0,
            velocity: gains.1,
            output: gains.2,
        };
        Ok(Self {
            inner: FuzzyController::with_rules(&s, &table, gains).map_err(|e| to_pyerr(py, e))?,
        })
    }

    /// Case II: Table 2 as printed, unit gains.
    #[staticmethod]
    #[pyo3(signature = (scenario = None))]
    fn paper(py: Python<'_>, scenario: Option<&str>) -> PyResult<Self> {
        let s = self::scenario(py, scenario)?;
        Ok(Self {
            inner: FuzzyController::paper(&s).map_err(|e| to_pyerr(py, e))?,
        })
    }

    /// Reads a controller from FLL text (a two-input, one-output engine). Raises `ParseError`
    /// for unreadable FLL, `InvalidParameterError` for another shape.
    #[staticmethod]
    fn from_fll(py: Python<'_>, text: &str) -> PyResult<Self> {
        Ok(Self {
            inner: FuzzyController::from_fll(text).map_err(|e| to_pyerr(py, e))?,
        })
    }

    /// The controller as FLL, its gains folded into the terms.
    fn to_fll(&self, py: Python<'_>) -> PyResult<String> {
        self.inner.to_fll().map_err(|e| to_pyerr(py, e))
    }

    /// (error, velocity, output) gains.
    #[getter]
    fn gains(&self) -> (f64, f64, f64) {
        let g = self.inner.gains();
        (g.error, g.velocity, g.output)
    }

    /// (plant_compensation, velocity_lead, velocity_smoothing, error_integral) of the
    /// feed-forward (all 0: none, as Cases II–IV; see `geno_fuzzy::Feedforward`).
    #[getter]
    fn feedforward(&self) -> (f64, f64, f64, f64) {
        let f = self.inner.feedforward();
        (
            f.plant_compensation,
            f.velocity_lead,
            f.velocity_smoothing,
            f.error_integral,
        )
    }

    /// The BIOFAM as 7 rows of 4 labels, or None for an engine without the paper's variables.
    #[getter]
    fn rules(&self) -> Option<Vec<Vec<String>>> {
        self.inner.rules().map(|r| {
            r.labels()
                .iter()
                .map(|row| row.iter().map(|s| s.to_string()).collect())
                .collect()
        })
    }

    fn __repr__(&self) -> String {
        let (e, v, o) = self.gains();
        if self.inner.feedforward() == geno_fuzzy::Feedforward::NONE {
            format!("FuzzyController(gains=({e}, {v}, {o}))")
        } else {
            let (k, l, sm, i) = self.feedforward();
            format!("FuzzyController(gains=({e}, {v}, {o}), feedforward=({k}, {l}, {sm}, {i}))")
        }
    }

    /// Pickles as its engine's FLL (unscaled, which reads back to the same engine, with the
    /// feed-forward comment line if it has one) and its gains, so an unpickled controller has the
    /// same rules, gains, feed-forward and outputs; its state starts fresh, as a copy's does.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, (f64, f64, f64)))> {
        let this = slf.get();
        Ok((
            slf.get_type().getattr("_from_pickle")?,
            (
                this.inner
                    .with_gains(Gains::UNIT)
                    .and_then(|c| c.to_fll())
                    .unwrap_or_else(|_| this.inner.engine().to_fll()),
                this.gains(),
            ),
        ))
    }

    /// The inverse of `__reduce__`.
    #[staticmethod]
    fn _from_pickle(py: Python<'_>, engine_fll: &str, gains: (f64, f64, f64)) -> PyResult<Self> {
        let gains = Gains {
            error: gains.0,
            velocity: gains.1,
            output: gains.2,
        };
        // from_fll reads the feed-forward comment (if any) with unit gains; the gains go back on.
        let inner = FuzzyController::from_fll(engine_fll)
            .and_then(|c| c.with_gains(gains))
            .map_err(|e| to_pyerr(py, e))?;
        Ok(Self { inner })
    }
}

fn extract_controller(obj: &Bound<'_, PyAny>) -> PyResult<Box<dyn Controller>> {
    if let Ok(c) = obj.cast::<PyProportional>() {
        return Ok(Box::new(c.get().inner));
    }
    if let Ok(c) = obj.cast::<PyFuzzyController>() {
        return Ok(Box::new(c.get().inner.clone()));
    }
    if let Ok(c) = obj.cast::<PyPid>() {
        return Ok(Box::new(c.get().inner.clone()));
    }
    Err(PyTypeError::new_err(format!(
        "controller must be a Proportional, FuzzyController or Pid, got {}",
        obj.get_type().name()?
    )))
}

/// One simulated run. Arrays: `time` (N,), `error`, `measured_error`, `command`, `camera`,
/// `target` (N, 2) with columns (x, y) / (pan, tilt).
#[pyclass(name = "Response", module = "pysoftvision.servo", frozen)]
pub(crate) struct PyResponse {
    inner: Response,
    scenario: Scenario,
}

fn pairs<'py>(py: Python<'py>, v: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    Array2::from_shape_vec((v.len(), 2), flat)
        .unwrap_or_else(|_| Array2::zeros((0, 2)))
        .into_pyarray(py)
}

#[pymethods]
impl PyResponse {
    /// Sample times, s.
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.inner.time_s.clone()).into_pyarray(py)
    }
    /// True image error (x, y), pixels (target minus image centre).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pairs(py, &self.inner.error_px)
    }
    /// The error the controller saw (with measurement noise), pixels.
    #[getter]
    fn measured_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pairs(py, &self.inner.measured_error_px)
    }
    /// Speed commands (pan, tilt) after the head's limits, °/s.
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pairs(py, &self.inner.command_deg_s)
    }
    /// Camera angles (pan, tilt), degrees.
    #[getter]
    fn camera<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pairs(py, &self.inner.camera_deg)
    }
    /// Target position in rest pixels.
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pairs(py, &self.inner.target_px)
    }
    /// When the target left the image (s), or None.
    #[getter]
    fn lost_at(&self) -> Option<f64> {
        self.inner.lost_at_s
    }
    /// The motion's name.
    #[getter]
    fn motion(&self) -> &'static str {
        self.inner.motion.name()
    }
    /// Table 3's measures of this run (max_error_px, settling_time_s, steady_state_error_px,
    /// rms_error_px, q, lost_at_s) as a dict, in the scenario it ran in.
    fn metrics(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let m = geno_fuzzy::metrics(&self.inner, &self.scenario);
        let json = serde_json::to_string(&m).unwrap_or_default();
        let loads = py.import("json")?.getattr("loads")?;
        Ok(loads.call1((json,))?.unbind())
    }
    fn __len__(&self) -> usize {
        self.inner.time_s.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "Response(motion='{}', samples={})",
            self.inner.motion,
            self.inner.time_s.len()
        )
    }

    /// Pickles as the run's JSON and its scenario's.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let this = slf.get();
        let run = serde_json::to_string(&this.inner).map_err(|e| {
            raise(
                slf.py(),
                Kind::InvalidParameter,
                format!("pickling a Response: {e}"),
            )
        })?;
        Ok((
            slf.get_type().getattr("_from_pickle")?,
            (run, this.scenario.to_json()),
        ))
    }

    /// The inverse of `__reduce__`.
    #[staticmethod]
    fn _from_pickle(py: Python<'_>, run: &str, scenario: &str) -> PyResult<Self> {
        let inner = serde_json::from_str(run)
            .map_err(|e| raise(py, Kind::Parse, format!("pickled Response: {e}")))?;
        Ok(Self {
            inner,
            scenario: self::scenario(py, Some(scenario))?,
        })
    }
}

/// Runs `controller` on `motion` (step, ramp, sine, random) in the scenario (JSON).
#[pyfunction]
#[pyo3(signature = (controller, motion, scenario = None))]
fn _servo_simulate(
    py: Python<'_>,
    controller: &Bound<'_, PyAny>,
    motion: &str,
    scenario: Option<&str>,
) -> PyResult<PyResponse> {
    let mut c = extract_controller(controller)?;
    let m = self::motion(py, motion)?;
    let s = self::scenario(py, scenario)?;
    let r = geno_fuzzy::simulate(c.as_mut(), m, &s).map_err(|e| to_pyerr(py, e))?;
    Ok(PyResponse {
        inner: r,
        scenario: s,
    })
}

/// The angles of one axis's plant driven by `commands` (°/s per period), from rest.
#[pyfunction]
#[pyo3(signature = (commands, scenario = None, axis = "pan"))]
fn _servo_plant_response<'py>(
    py: Python<'py>,
    commands: Vec<f64>,
    scenario: Option<&str>,
    axis: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let s = self::scenario(py, scenario)?;
    let axis = match axis {
        "pan" => geno_fuzzy::Axis::Pan,
        "tilt" => geno_fuzzy::Axis::Tilt,
        other => {
            return Err(raise(
                py,
                Kind::InvalidParameter,
                format!("axis must be 'pan' or 'tilt', got '{other}'"),
            ))
        }
    };
    Ok(Array1::from(geno_fuzzy::plant_response(&s, axis, &commands)).into_pyarray(py))
}

/// A GA run's result.
#[pyclass(name = "Tuned", module = "pysoftvision.servo", frozen)]
pub(crate) struct PyTuned {
    /// The tuned controller.
    #[pyo3(get)]
    controller: Py<PyFuzzyController>,
    /// Its q over the training motions, pixels.
    #[pyo3(get)]
    q: f64,
    /// q of the hand-tuned starting point.
    #[pyo3(get)]
    initial_q: f64,
    /// What the GA minimised: "q" (eq. 23) or "q_and_max_error" (the default of "both").
    #[pyo3(get)]
    fitness: String,
    /// The minimised figure of the tuned controller, pixels (= q for fitness "q").
    #[pyo3(get)]
    figure: f64,
    /// Best minimised figure of each generation (q for fitness "q").
    #[pyo3(get)]
    best_q_per_generation: Vec<f64>,
    /// Fitness evaluations.
    #[pyo3(get)]
    evaluations: u64,
}

#[pymethods]
impl PyTuned {
    fn __repr__(&self) -> String {
        format!(
            "Tuned(q={:.4}, initial_q={:.4}, generations={})",
            self.q,
            self.initial_q,
            self.best_q_per_generation.len()
        )
    }

    /// Pickles as its fields (the controller pickles itself), so a GA sweep's results come
    /// back from Dask workers.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (Py<PyFuzzyController>, f64, f64, String, f64, Vec<f64>, u64),
    )> {
        let t = slf.get();
        Ok((
            slf.get_type().getattr("_from_pickle")?,
            (
                t.controller.clone_ref(slf.py()),
                t.q,
                t.initial_q,
                t.fitness.clone(),
                t.figure,
                t.best_q_per_generation.clone(),
                t.evaluations,
            ),
        ))
    }

    /// The inverse of `__reduce__`.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _from_pickle(
        controller: Py<PyFuzzyController>,
        q: f64,
        initial_q: f64,
        fitness: String,
        figure: f64,
        best_q_per_generation: Vec<f64>,
        evaluations: u64,
    ) -> Self {
        Self {
            controller,
            q,
            initial_q,
            fitness,
            figure,
            best_q_per_generation,
            evaluations,
        }
    }
}

/// GA-tunes `case` (rules, gains, both, predictive) on step + ramp; the GIL is released.
#[pyfunction]
#[pyo3(signature = (case, generations, seed, population, scenario = None, training_noise_px = None))]
fn _servo_tune(
    py: Python<'_>,
    case: &str,
    generations: usize,
    seed: u64,
    population: usize,
    scenario: Option<&str>,
    training_noise_px: Option<f64>,
) -> PyResult<PyTuned> {
    let case: geno_fuzzy::Case = case.parse().map_err(|e| to_pyerr(py, e))?;
    let s = self::scenario(py, scenario)?;
    let config = TuneConfig {
        population,
        generations,
        seed,
        training_noise_px,
        ..TuneConfig::default()
    };
    let t = py
        .detach(|| geno_fuzzy::tune(case, &s, &config, |_| {}))
        .map_err(|e| to_pyerr(py, e))?;
    Ok(PyTuned {
        controller: Py::new(
            py,
            PyFuzzyController {
                inner: t.controller,
            },
        )?,
        q: t.q,
        initial_q: t.initial_q,
        fitness: t.fitness.name().to_string(),
        figure: t.figure,
        best_q_per_generation: t.best_q_per_generation,
        evaluations: t.evaluations,
    })
}

/// Table 3 (the same JSON as `softvision servo table --json`); the GIL is released.
#[pyfunction]
#[pyo3(signature = (seed = 0))]
fn _servo_table3(py: Python<'_>, seed: u64) -> PyResult<String> {
    let report = py
        .detach(|| geno_fuzzy::experiments::table3(seed))
        .map_err(|e| to_pyerr(py, e))?;
    Ok(report.to_json())
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyProportional>()?;
    m.add_class::<PyPid>()?;
    m.add_class::<PyFuzzyController>()?;
    m.add_class::<PyResponse>()?;
    m.add_class::<PyTuned>()?;
    m.add_function(wrap_pyfunction!(_servo_default_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(_servo_check_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(_servo_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(_servo_plant_response, m)?)?;
    m.add_function(wrap_pyfunction!(_servo_tune, m)?)?;
    m.add_function(wrap_pyfunction!(_servo_table3, m)?)?;
    Ok(())
}
