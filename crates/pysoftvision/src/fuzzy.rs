//! `FuzzyEngine`: the fuzzy inference engine of `crates/fuzzy` (FLL / .fis files, BIOFAM tables).

use std::sync::{Arc, Mutex};

use crate::errors::{parse_error, raise, Kind};
use fuzzy::{Engine, State, Term};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};

fn to_pyerr(py: Python<'_>, e: fuzzy::Error) -> PyErr {
    match e {
        fuzzy::Error::Parse {
            line,
            column,
            message,
        } => parse_error(
            py,
            format!("line {line}, column {column}: {message}"),
            line,
            column,
        ),
        other => raise(py, Kind::InvalidParameter, other.to_string()),
    }
}

/// A fuzzy inference engine (Mamdani, Takagi–Sugeno, Tsukamoto, hybrid), fuzzylite-compatible.
///
/// Build one with `FuzzyEngine.from_fll(text)`, `FuzzyEngine.from_fis(text)`,
/// `FuzzyEngine.biofam(...)` or `FuzzyEngine.paper_servo_controller()`. `evaluate` keeps state
/// between calls (like fuzzylite: `lock-previous` sees the previous call); `evaluate_many` treats
/// rows independently and runs in parallel with the GIL released (threads: `RAYON_NUM_THREADS`).
#[pyclass(name = "FuzzyEngine", module = "pysoftvision", frozen)]
pub(crate) struct PyFuzzyEngine {
    engine: Arc<Engine>,
    state: Mutex<State>,
    input_keys: Vec<Py<PyString>>,
    output_keys: Vec<Py<PyString>>,
}

impl PyFuzzyEngine {
    fn wrap(py: Python<'_>, engine: Engine) -> Self {
        let state = engine.state();
        let input_keys = engine
            .input_names()
            .iter()
            .map(|n| PyString::intern(py, n).unbind())
            .collect();
        let output_keys = engine
            .output_names()
            .iter()
            .map(|n| PyString::intern(py, n).unbind())
            .collect();
        Self {
            engine: Arc::new(engine),
            state: Mutex::new(state),
            input_keys,
            output_keys,
        }
    }
}

fn term_from_tuple(name: &str, spec: &Bound<'_, PyAny>) -> PyResult<Term> {
    let py = spec.py();
    let tuple = spec.cast::<PyTuple>().map_err(|_| {
        PyTypeError::new_err(format!(
            "term '{name}' must be a tuple (\"Triangle\", a, b, c), got {}",
            spec
        ))
    })?;
    if tuple.is_empty() {
        return Err(raise(
            py,
            Kind::InvalidParameter,
            format!("term '{name}' needs a type name"),
        ));
    }
    let type_name: String = tuple.get_item(0)?.extract()?;
    if type_name == "Function" {
        let text: String = tuple.get_item(1)?.extract()?;
        let f = fuzzy::formula::Formula::parse(&text).map_err(|e| to_pyerr(py, e))?;
        return Ok(Term::Function(f));
    }
    let params: Vec<f64> = tuple
        .iter()
        .skip(1)
        .map(|v| v.extract::<f64>())
        .collect::<PyResult<_>>()?;
    Term::from_parameters(&type_name, &params)
        .map_err(|m| raise(py, Kind::InvalidParameter, format!("term '{name}': {m}")))
}

type VariableSpec = (String, f64, f64, Vec<(String, Term)>);

fn variable_from_tuple(what: &str, spec: &Bound<'_, PyAny>) -> PyResult<VariableSpec> {
    let py = spec.py();
    let tuple = spec.cast::<PyTuple>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} must be a tuple (name, minimum, maximum, {{term: (type, *params)}})"
        ))
    })?;
    if tuple.len() != 4 {
        return Err(raise(
            py,
            Kind::InvalidParameter,
            format!(
                "{what} must be (name, minimum, maximum, terms), got {} items",
                tuple.len()
            ),
        ));
    }
    let name: String = tuple.get_item(0)?.extract()?;
    let minimum: f64 = tuple.get_item(1)?.extract()?;
    let maximum: f64 = tuple.get_item(2)?.extract()?;
    let terms_obj = tuple.get_item(3)?;
    let terms = terms_obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "the terms of {what} must be a dict {{name: (type, *params)}}"
        ))
    })?;
    let mut out = Vec::new();
    for (k, v) in terms.iter() {
        let term_name: String = k.extract()?;
        let term = term_from_tuple(&term_name, &v)?;
        out.push((term_name, term));
    }
    Ok((name, minimum, maximum, out))
}

#[pymethods]
impl PyFuzzyEngine {
    /// Read an engine from FuzzyLite Language text. Raises `ParseError` (a `ValueError`) with
    /// `.line` and `.column` for anything wrong, including unknown variables or terms in rules
    /// and duplicate names. `strict=False` reads repeated term names as fuzzylite does (rules
    /// refer to the last; the earlier ones are renamed `NAME_1`, …).
    #[staticmethod]
    #[pyo3(signature = (text, *, strict = true))]
    fn from_fll(py: Python<'_>, text: &str, strict: bool) -> PyResult<Self> {
        let engine = if strict {
            Engine::from_fll(text)
        } else {
            Engine::from_fll_fuzzylite(text)
        };
        let engine = engine.map_err(|e| to_pyerr(py, e))?;
        Ok(Self::wrap(py, engine))
    }

    /// Read an engine from MATLAB/Octave `.fis` text (`ParseError` with line and column).
    #[staticmethod]
    fn from_fis(py: Python<'_>, text: &str) -> PyResult<Self> {
        let engine = Engine::from_fis(text).map_err(|e| to_pyerr(py, e))?;
        Ok(Self::wrap(py, engine))
    }

    /// The paper's 7×4 servo controller (Table 2 BIOFAM, singleton outputs, centre-of-average).
    #[staticmethod]
    fn paper_servo_controller(py: Python<'_>) -> PyResult<Self> {
        let engine = fuzzy::examples::paper_servo_controller().map_err(|e| to_pyerr(py, e))?;
        Ok(Self::wrap(py, engine))
    }

    /// Build a two-input engine from a BIOFAM table (paper Table 2).
    ///
    /// `row`, `column` and `output` are `(name, minimum, maximum, {term: (type, *params)})`;
    /// `table[i][j]` is the output term for row term i and column term j (in the dicts' order),
    /// or `""`/`"-"` for no rule. The defaults use `Minimum` for `and` and, when every output
    /// term is a `("Constant", c)` singleton, the paper's centre-of-average (weighted average);
    /// otherwise Mamdani with centroid at `resolution`.
    #[staticmethod]
    #[pyo3(signature = (row, column, output, table, *, name = "biofam", conjunction = "Minimum", resolution = 100))]
    #[allow(clippy::too_many_arguments)] // the Python signature: three variables, a table, three options
    fn biofam(
        py: Python<'_>,
        row: &Bound<'_, PyAny>,
        column: &Bound<'_, PyAny>,
        output: &Bound<'_, PyAny>,
        table: Vec<Vec<String>>,
        name: &str,
        conjunction: &str,
        resolution: usize,
    ) -> PyResult<Self> {
        let (rn, rmin, rmax, rterms) = variable_from_tuple("row", row)?;
        let (cn, cmin, cmax, cterms) = variable_from_tuple("column", column)?;
        let (on, omin, omax, oterms) = variable_from_tuple("output", output)?;
        let conj = fuzzy::TNorm::from_name(conjunction).ok_or_else(|| {
            raise(
                py,
                Kind::InvalidParameter,
                format!("unknown conjunction '{conjunction}'"),
            )
        })?;
        let mut r = fuzzy::InputVariable::new(rn, rmin, rmax);
        for (n, t) in rterms {
            r = r.term(n, t);
        }
        let mut c = fuzzy::InputVariable::new(cn, cmin, cmax);
        for (n, t) in cterms {
            c = c.term(n, t);
        }
        let singletons = oterms
            .iter()
            .all(|(_, t)| matches!(t, Term::Constant { .. }));
        let mut o = fuzzy::OutputVariable::new(on, omin, omax);
        if singletons {
            o = o
                .defuzzifier(fuzzy::Defuzzifier::CENTER_OF_AVERAGE)
                .aggregation(None);
        } else {
            o = o.defuzzifier(fuzzy::Defuzzifier::Centroid { resolution });
        }
        for (n, t) in oterms {
            o = o.term(n, t);
        }
        let engine =
            fuzzy::biofam::biofam(name, r, c, o, &table, conj).map_err(|e| to_pyerr(py, e))?;
        Ok(Self::wrap(py, engine))
    }

    /// The engine as FLL text.
    fn to_fll(&self) -> String {
        self.engine.to_fll()
    }

    /// The engine as `.fis` text.
    fn to_fis(&self, py: Python<'_>) -> PyResult<String> {
        self.engine.to_fis().map_err(|e| to_pyerr(py, e))
    }

    /// Input variable names, in order (the columns of `evaluate_many`).
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.engine
            .input_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// Output variable names, in order (the columns `evaluate_many` returns).
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.engine
            .output_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// Evaluate one input: `{"Error": -12.0, "Velocity": 3.0}` -> `{"Correction": ...}`.
    ///
    /// Every input must be given, no other key; NaN is refused. State carries over between
    /// calls (fuzzylite's behaviour, for `lock-previous`); `reset()` forgets it.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        inputs: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.input_keys.len();
        let mut values = [0.0f64; 16];
        let mut heap;
        let buf: &mut [f64] = if n <= 16 {
            &mut values[..n]
        } else {
            heap = vec![0.0; n];
            &mut heap
        };
        for (k, key) in self.input_keys.iter().enumerate() {
            match inputs.get_item(key.bind(py))? {
                Some(v) => {
                    buf[k] = v.extract::<f64>().map_err(|_| {
                        PyTypeError::new_err(format!(
                            "input '{}' must be a number, got {}",
                            key.bind(py),
                            v
                        ))
                    })?
                }
                None => {
                    return Err(raise(
                        py,
                        Kind::InvalidParameter,
                        format!(
                            "missing input '{}'; the engine's inputs are {:?}",
                            key.bind(py),
                            self.engine.input_names()
                        ),
                    ))
                }
            }
        }
        if inputs.len() != n {
            for k in inputs.keys() {
                let name: String = k.extract().unwrap_or_else(|_| k.to_string());
                if self.engine.input_index(&name).is_none() {
                    return Err(raise(
                        py,
                        Kind::InvalidParameter,
                        format!(
                            "unknown input variable '{name}'; the engine's inputs are {:?}",
                            self.engine.input_names()
                        ),
                    ));
                }
            }
        }
        let mut state = self
            .state
            .lock()
            .map_err(|_| PyRuntimeError::new_err("engine state poisoned"))?;
        let e = self
            .engine
            .evaluate(buf, &mut state)
            .map_err(|e| to_pyerr(py, e))?;
        let out = PyDict::new(py);
        for (key, v) in self.output_keys.iter().zip(e.outputs) {
            out.set_item(key.bind(py), *v)?;
        }
        Ok(out)
    }

    /// Rule activation degrees of the last `evaluate` call, all rule blocks in order.
    fn rule_activations(&self) -> PyResult<Vec<f64>> {
        let state = self
            .state
            .lock()
            .map_err(|_| PyRuntimeError::new_err("engine state poisoned"))?;
        Ok(state.rule_activations().to_vec())
    }

    /// A copy with its own evaluation state (a copy of this one's).
    fn __copy__(&self, py: Python<'_>) -> PyResult<Self> {
        let state = self
            .state
            .lock()
            .map_err(|_| PyRuntimeError::new_err("engine state poisoned"))?
            .clone();
        Ok(Self {
            engine: Arc::clone(&self.engine),
            state: Mutex::new(state),
            input_keys: self.input_keys.iter().map(|k| k.clone_ref(py)).collect(),
            output_keys: self.output_keys.iter().map(|k| k.clone_ref(py)).collect(),
        })
    }

    /// Engines are immutable, so a deep copy is `__copy__`: the same engine, its own state.
    fn __deepcopy__(&self, py: Python<'_>, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.__copy__(py)
    }

    /// Pickles as its FLL text (which reads back to the same engine); an unpickled engine
    /// starts with a fresh state, like fuzzylite's `restart`.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let cls = py.get_type::<PyFuzzyEngine>();
        Ok((cls.getattr("_from_fll_text")?, (self.engine.to_fll(),)))
    }

    /// `from_fll(text, strict=False)` as one positional call, for unpickling.
    #[staticmethod]
    fn _from_fll_text(py: Python<'_>, text: &str) -> PyResult<Self> {
        Self::from_fll(py, text, false)
    }

    /// Forget the state `evaluate` carries between calls (fuzzylite's `restart`).
    fn reset(&self) -> PyResult<()> {
        self.state
            .lock()
            .map_err(|_| PyRuntimeError::new_err("engine state poisoned"))?
            .reset();
        Ok(())
    }

    /// Evaluate an `(N, n_inputs)` array (any real dtype) into an `(N, n_outputs)` float64 array,
    /// with the GIL released. By default rows are independent (each starts fresh) and run on all
    /// cores. `sequential=True` evaluates them in order with one state carried from row to row,
    /// as fuzzylite produces its datasets (`lock-previous` sees the previous row): for a
    /// recorded signal. It starts from a fresh state and leaves `evaluate`'s state alone.
    #[pyo3(signature = (inputs, *, sequential = false))]
    fn evaluate_many<'py>(
        &self,
        py: Python<'py>,
        inputs: &Bound<'py, PyAny>,
        sequential: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let numpy = py.import("numpy")?;
        let arr = numpy.call_method1("ascontiguousarray", (inputs, "float64"))?;
        let arr = arr.cast::<numpy::PyUntypedArray>()?;
        let shape = arr.shape().to_vec();
        let ni = self.input_keys.len();
        if shape.len() != 2 || shape[1] != ni {
            return Err(raise(
                py,
                Kind::InvalidParameter,
                format!(
                    "inputs must have shape (N, {ni}) with columns {:?}, got shape {shape:?}",
                    self.engine.input_names()
                ),
            ));
        }
        let arr = arr.cast::<PyArray2<f64>>()?.readonly();
        let slice = arr.as_slice()?;
        let rows = shape[0];
        let no = self.output_keys.len();
        let engine = Arc::clone(&self.engine);
        let result = py.detach(|| {
            let mut out = vec![0.0; rows * no];
            if sequential {
                engine
                    .evaluate_sequence(slice, &mut out, &mut engine.state())
                    .map(|_| out)
            } else {
                engine.evaluate_many(slice, &mut out).map(|_| out)
            }
        });
        let out = result.map_err(|e| to_pyerr(py, e))?;
        let out = Array2::from_shape_vec((rows, no), out)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(out.into_pyarray(py))
    }

    /// Input regions where no rule fires, on a grid of `samples` points per input.
    #[pyo3(signature = (samples = 21))]
    fn coverage<'py>(&self, py: Python<'py>, samples: usize) -> PyResult<Bound<'py, PyDict>> {
        let c = self.engine.coverage(samples).map_err(|e| to_pyerr(py, e))?;
        let d = PyDict::new(py);
        d.set_item("samples", c.samples)?;
        d.set_item("covered_fraction", c.covered_fraction)?;
        type Region = (Vec<(f64, f64)>, Vec<String>);
        let regions: Vec<Region> = c
            .uncovered
            .iter()
            .map(|r| (r.bounds.clone(), r.outputs.clone()))
            .collect();
        d.set_item("uncovered", regions)?;
        d.set_item("report", c.to_string())?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "FuzzyEngine(name={:?}, inputs={:?}, outputs={:?}, rules={})",
            self.engine.name(),
            self.engine.input_names(),
            self.engine.output_names(),
            self.engine.rule_count()
        )
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFuzzyEngine>()?;
    Ok(())
}
