//! `blade._blade`: the Python extension of the blade runtime (PyO3).
//!
//! Thin: every function turns its Python arguments into the runtime's typed request
//! (`blade::request`), validates it, runs the analysis with Ctrl-C watched, and returns NumPy
//! arrays or the same JSON the command line writes (decoded into dicts and lists by
//! `blade/__init__.py`). A request's refusal is a `ValueError` naming the Python argument
//! (`omega: every rotor speed must be positive ...`), an analysis that fails a `RuntimeError`,
//! Ctrl-C a `KeyboardInterrupt` within a tenth of a second. The Python-facing documentation is in
//! `blade/__init__.py` and the stubs.
#![allow(missing_docs)]

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::time::Duration;

use blade::modal::report::{campbell_json, modes_json, state_space_json};
use blade::request::{
    AnalysisError, BladeSpec, CampbellRequest, Field, LineariseRequest, LoadsRequest, ModelSpec, ModesRequest, ParamSweep, ParamValue, PeriodicRequest, Request, RequestError, Setting, SimulateRequest, Speeds, StabilityRequest, TrimRequest, Values,
};
use blade::run::RunStatus;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// The built-in models and the plugins `cargo xtask derive --model X` installed, read once per
/// process ([`blade_plugin::with_plugins`]); a plugin that cannot be loaded is reported as a Python
/// warning on first use.
fn registry() -> &'static blade_core::Registry {
    static REGISTRY: std::sync::OnceLock<(&'static blade_core::Registry, Vec<String>)> = std::sync::OnceLock::new();
    let (registry, refused) = REGISTRY.get_or_init(|| {
        let (r, e) = blade_plugin::with_plugins(&blade_models::REGISTRY);
        (r, e.iter().map(ToString::to_string).collect())
    });
    static WARNED: std::sync::Once = std::sync::Once::new();
    WARNED.call_once(|| {
        if !refused.is_empty() {
            Python::with_gil(|py| {
                for e in refused {
                    let _ = PyErr::warn(py, &py.get_type::<pyo3::exceptions::PyRuntimeWarning>(), &std::ffi::CString::new(format!("model library not loaded: {e}")).unwrap_or_default(), 1);
                }
            });
        }
    });
    registry
}

/// The Python argument that sets a field of a request.
fn argument(field: Field) -> Option<&'static str> {
    Some(match field {
        Field::Model | Field::Set => return None,
        Field::Case => "case",
        Field::Param => "param",
        Field::Values => "values",
        Field::Unit => "unit",
        Field::Omega => "omega",
        Field::Method | Field::Integrator => "method",
        Field::Inflow => "inflow",
        Field::Harmonics => "harmonics",
        Field::PerRev => "per_rev",
        Field::Rtol => "rtol",
        Field::Atol => "atol",
        Field::Samples => "samples",
        Field::TEnd => "t_end",
        Field::Plots => "plots",
        Field::Shard => "shard",
        Field::Blade => "blade",
        Field::Segments => "segments",
        Field::Richardson => "richardson",
        Field::Azimuths => "azimuths",
        Field::Hold => "hold",
        Field::Controls => "controls",
        Field::Targets => "targets",
        Field::LoadHarmonics => "harmonics",
    })
}

/// A refused request as a `ValueError` naming the argument.
fn refused(e: RequestError) -> PyErr {
    match e.field.and_then(argument) {
        Some(a) => PyValueError::new_err(format!("{a}: {}", e.message)),
        None => PyValueError::new_err(e.message),
    }
}

fn input(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

fn failed(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// Runs `work` on a thread of its own while this (the main) thread watches for signals: on
/// Ctrl-C the work's cancel flag is set, the work stops at its next check, and the
/// `KeyboardInterrupt` is raised.
fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let (tx, rx) = channel();
    // Waited on without the GIL: shared with the closure that releases it.
    let rx = std::sync::Mutex::new(rx);
    let wait = |timeout: Option<Duration>| -> Result<T, RecvTimeoutError> {
        let rx = rx.lock().map_err(|_| RecvTimeoutError::Disconnected)?;
        match timeout {
            Some(t) => rx.recv_timeout(t),
            None => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
        }
    };
    std::thread::scope(|scope| {
        let flag = &cancel;
        scope.spawn(move || {
            let _ = tx.send(work(flag));
        });
        loop {
            match py.allow_threads(|| wait(Some(Duration::from_millis(100)))) {
                Ok(v) => return Ok(v),
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        cancel.store(true, Ordering::SeqCst);
                        let _ = py.allow_threads(|| wait(None));
                        return Err(e);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => return Err(PyRuntimeError::new_err("the computation stopped without a result (a bug: please report it)")),
            }
        }
    })
}

/// An analysis' result, or its failure as a Python exception (`KeyboardInterrupt` was raised by
/// [`interruptible`] already when it was interrupted).
fn analysed<T>(r: Result<T, AnalysisError>) -> PyResult<T> {
    r.map_err(|e| match e {
        AnalysisError::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"),
        e => failed(e),
    })
}

/// Parameter overrides from keyword arguments: a number as it is (SI), a string with its unit
/// (`"20deg"`).
fn settings(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Setting>> {
    let mut out = Vec::new();
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let name: String = k.extract()?;
            let value = if v.is_instance_of::<PyString>() {
                ParamValue::Text(v.extract()?)
            } else if let Ok(x) = v.extract::<f64>() {
                ParamValue::Number(x)
            } else {
                return Err(input(format!("parameter `{name}`: expected a number or a string such as \"20deg\", got {}", v.get_type().name()?)));
            };
            out.push(Setting { name, value });
        }
    }
    Ok(out)
}

/// A 1-D vector of `n` numbers from any array-like (float64 arrays without a copy; lists,
/// integer and float32 arrays converted).
fn vector(v: &Bound<'_, PyAny>, what: &str, n: usize, model: &str, unit: &str) -> PyResult<Vec<f64>> {
    match v.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
        Ok(a) => {
            let data: Vec<f64> = match a.as_slice() {
                Ok(s) => s.to_vec(),
                Err(_) => a.as_array().iter().copied().collect(),
            };
            if data.len() != n {
                return Err(input(format!("{what}: model `{model}` has {n} {unit}, got an array of {}", data.len())));
            }
            Ok(data)
        }
        Err(_) => {
            let shape = v.py().import("numpy").and_then(|np| np.call_method1("shape", (v,))).and_then(|s| s.str().map(|s| s.to_string())).unwrap_or_else(|_| "?".to_owned());
            Err(input(format!("{what}: expected a 1-D array of {n} numbers (model `{model}` has {n} {unit}), got a {} of shape {shape}", v.get_type().name()?)))
        }
    }
}

/// A model with its parameters: the generated equations of one shipped model.
#[pyclass(module = "blade._blade", name = "Model", subclass)]
struct Model {
    inner: Box<dyn blade_core::Model>,
    n: usize,
    /// The blade file a model from `Model.from_blade` was discretised from.
    blade: Option<BladeSpec>,
}

impl Model {
    fn vector(&self, v: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        vector(v, what, self.n, self.inner.info().name, "coordinates")
    }

    /// The request form of this model: its name and every parameter's current value (exact).
    fn spec(&self) -> ModelSpec {
        let info = self.inner.info();
        ModelSpec { name: info.name.to_owned(), set: info.parameters.iter().zip(self.inner.params()).map(|(p, v)| Setting::number(p.name, v)).collect(), blade: self.blade.clone(), hold: Vec::new() }
    }

    fn matrix<'py>(&self, py: Python<'py>, column_major: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        // Column-major n x n into a C-order array: the transpose's row-major data.
        let n = self.n;
        let mut rows = vec![0.0; n * n];
        for j in 0..n {
            for i in 0..n {
                rows[i * n + j] = column_major[j * n + i];
            }
        }
        PyArray1::from_vec(py, rows).reshape([n, n])
    }
}

#[pymethods]
impl Model {
    /// `Model("lag_flap", gamma=0.3)`, or `Model(blade="blade.toml", segments=16)`: a blade file
    /// (`docs/model-description.md`, "Blade files") discretised into `segments` segments (the
    /// file's own without it) and evaluated at run time, nothing derived or built.
    #[new]
    #[pyo3(signature = (name = None, *, blade = None, segments = None, **params))]
    fn new(name: Option<&str>, blade: Option<std::path::PathBuf>, segments: Option<u32>, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let (spec, blade) = match (name, blade) {
            (Some(name), None) => (ModelSpec { name: name.to_owned(), set: settings(params)?, blade: None, hold: Vec::new() }, None),
            (None, Some(file)) => {
                let b = BladeSpec { file, segments };
                (ModelSpec::of_blade(b.clone(), settings(params)?), Some(b))
            }
            (Some(_), Some(_)) => return Err(input("give a model name or blade=FILE, not both")),
            (None, None) => return Err(input("give a model name (see blade.models()) or blade=FILE")),
        };
        if segments.is_some() && blade.is_none() {
            return Err(input("segments: only with blade=FILE"));
        }
        let inner = spec.build(registry()).map_err(refused)?;
        let n = inner.info().dof();
        Ok(Model { inner, n, blade })
    }

    /// The blade file of a model made with `blade=`, and its segments.
    #[getter]
    fn _blade(&self) -> Option<(std::path::PathBuf, Option<u32>)> {
        self.blade.as_ref().map(|b| (b.file.clone(), b.segments))
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> &'static str {
        self.inner.info().name
    }

    /// Number of coordinates.
    #[getter]
    fn dof(&self) -> usize {
        self.n
    }

    /// JSON of the model's description (coordinates, parameters with current values).
    fn _info_json(&self) -> PyResult<String> {
        Ok(blade::params::describe(self.inner.info(), Some(&self.inner.params())).to_string())
    }

    /// Sets parameters: `m.set(gamma=0.3, kz="2900 N m/rad")`.
    #[pyo3(signature = (**params))]
    fn set(&mut self, params: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        // Applied to a copy first, so that a bad override leaves the model as it was.
        let mut copy = self.inner.boxed_clone();
        blade::request::apply(copy.as_mut(), &settings(params)?).map_err(refused)?;
        blade::request::check_physics(copy.as_ref()).map_err(refused)?;
        self.inner = copy;
        Ok(())
    }

    /// The value of one parameter (SI).
    fn param(&self, name: &str) -> PyResult<f64> {
        self.inner.param(name).map_err(input)
    }

    /// `M(t, q)`, `n x n`.
    #[pyo3(signature = (q, t = 0.0))]
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, t: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.vector(q, "q")?;
        let mut m = vec![0.0; self.n * self.n];
        self.inner.mass_matrix(t, &q, &mut m);
        self.matrix(py, m)
    }

    /// `F(t, q, q')` without external forces.
    #[pyo3(signature = (q, qd, t = 0.0))]
    fn forces<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, t: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (self.vector(q, "q")?, self.vector(qd, "qd")?);
        let mut f = vec![0.0; self.n];
        self.inner.forces(t, &q, &qd, &mut f);
        Ok(PyArray1::from_vec(py, f))
    }

    /// `q''` solving `M q'' = F + qext`.
    #[pyo3(signature = (q, qd, t = 0.0, qext = None))]
    fn acceleration<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, t: f64, qext: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (self.vector(q, "q")?, self.vector(qd, "qd")?);
        let ext = match qext {
            Some(e) => self.vector(e, "qext")?,
            None => vec![0.0; self.n],
        };
        let mut a = vec![0.0; self.n];
        self.inner.acceleration(t, &q, &qd, &ext, &mut a).map_err(failed)?;
        Ok(PyArray1::from_vec(py, a))
    }

    /// `dF/dq`, `n x n`.
    #[pyo3(signature = (q, qd, t = 0.0))]
    fn jacobian_q<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, t: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, qd) = (self.vector(q, "q")?, self.vector(qd, "qd")?);
        let mut j = vec![0.0; self.n * self.n];
        self.inner.forces_jacobian_q(t, &q, &qd, &mut j);
        self.matrix(py, j)
    }

    /// `dF/dq'`, `n x n`.
    #[pyo3(signature = (q, qd, t = 0.0))]
    fn jacobian_qd<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, t: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, qd) = (self.vector(q, "q")?, self.vector(qd, "qd")?);
        let mut j = vec![0.0; self.n * self.n];
        self.inner.forces_jacobian_qdot(t, &q, &qd, &mut j);
        self.matrix(py, j)
    }

    /// `(kinetic, potential, jacobi)` energies (J).
    #[pyo3(signature = (q, qd, t = 0.0))]
    fn energies(&self, q: &Bound<'_, PyAny>, qd: &Bound<'_, PyAny>, t: f64) -> PyResult<(f64, f64, f64)> {
        let (q, qd) = (self.vector(q, "q")?, self.vector(qd, "qd")?);
        let e = self.inner.energies(t, &q, &qd);
        Ok((e.kinetic, e.potential, e.jacobi))
    }

    /// The unforced first-order system `y' = [q', q'']` at `y = [q, q']`, with SciPy's
    /// `solve_ivp(fun(t, y))` signature.
    fn rhs<'py>(&self, py: Python<'py>, t: f64, y: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.n;
        let y = vector(y, "y", 2 * n, self.inner.info().name, "states ([q, q'])")?;
        let mut out = vec![0.0; 2 * n];
        out[..n].copy_from_slice(&y[n..]);
        let zero = vec![0.0; n];
        self.inner.acceleration(t, &y[..n], &y[n..], &zero, &mut out[n..]).map_err(failed)?;
        Ok(PyArray1::from_vec(py, out))
    }

    fn __repr__(&self) -> String {
        format!("blade.Model({:?}, dof={})", self.inner.info().name, self.n)
    }
}

/// JSON list of every model's description.
#[pyfunction]
fn _models_json() -> String {
    serde_json::Value::Array(registry().infos().map(|info| blade::params::describe(info, None)).collect()).to_string()
}

/// Times, states (samples x 2 dof) and the summary JSON of a run.
type Run<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, String);

/// The JSON of a Campbell diagram with its frequency and damping-ratio tables.
type Tables<'py> = (String, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// One run of `blade simulate` (no files): returns `(times, states, summary JSON)`.
#[pyfunction]
#[pyo3(signature = (model = None, case = None, method = None, rtol = None, atol = None, samples = None, t_end = None, **params))]
#[allow(clippy::too_many_arguments)]
fn _simulate<'py>(
    py: Python<'py>,
    model: Option<String>,
    case: Option<std::path::PathBuf>,
    method: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
    samples: Option<i64>,
    t_end: Option<f64>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Run<'py>> {
    let integrator = method.map(str::parse).transpose().map_err(|e: String| refused(RequestError::new(Field::Integrator, e)))?;
    let request = SimulateRequest { case, model, set: settings(params)?, integrator, rtol, atol, samples, t_end, plots: Some(Vec::new()) };
    let (case, options) = request.validate(registry()).map_err(refused)?;
    let result = interruptible(py, |cancel| blade::run::run(&case, &options, Some(cancel)))?.map_err(|e| match e {
        blade::run::RunError::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"),
        e => failed(e),
    })?;
    let sol = &result.solution;
    let summary = serde_json::json!({
        "model": case.model.info().name,
        "status": match &result.status { RunStatus::Complete => "complete".to_owned(), RunStatus::Partial(e) => format!("partial: {e}") },
        "samples_computed": sol.len(),
        "stats": { "rhs_evals": sol.stats.rhs_evals, "steps": sol.stats.steps, "rejected": sol.stats.rejected, "switches": sol.stats.switches },
        "modes": result.modes,
        "peaks_hz": result.analyses.iter().map(|a| serde_json::json!({ "coordinate": a.coordinate, "peaks": a.peaks.iter().map(|p| p.frequency_hz).collect::<Vec<_>>() })).collect::<Vec<_>>(),
        "dt": result.dt,
    });
    let times = PyArray1::from_vec(py, sol.times.clone());
    let states = PyArray1::from_vec(py, sol.states.clone()).reshape([sol.len(), sol.dim])?;
    Ok((times, states, summary.to_string()))
}

/// Rotor speeds from `omega`: `"FROM:TO:STEP"` text (in `unit`), or numbers in rad/s.
fn speeds(omega: &Bound<'_, PyAny>, unit: Option<String>) -> PyResult<Speeds> {
    if omega.is_instance_of::<PyString>() {
        return Ok(Speeds::Range { text: omega.extract()?, unit });
    }
    if unit.is_some() {
        return Err(input("unit: give the speeds in rad/s as numbers, or as text FROM:TO:STEP with a unit"));
    }
    match omega.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
        Ok(a) => Ok(Speeds::List(a.as_array().iter().copied().collect())),
        Err(_) => Err(input(format!("omega: expected \"FROM:TO:STEP\" or a 1-D sequence of speeds in rad/s, got a {}", omega.get_type().name()?))),
    }
}

/// A parameter sweep from `param` and `values` (SI numbers), if both are given.
fn sweep(param: Option<String>, values: Option<&Bound<'_, PyAny>>) -> PyResult<Option<ParamSweep>> {
    match (param, values) {
        (None, None) => Ok(None),
        (Some(param), Some(v)) => match v.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
            Ok(a) => Ok(Some(ParamSweep { param, values: Values::Numbers(a.as_array().iter().copied().collect()) })),
            Err(_) => Err(input(format!("values: expected a 1-D sequence of numbers (SI), got a {}", v.get_type().name()?))),
        },
        _ => Err(input("param and values go together")),
    }
}

fn parsed<T: std::str::FromStr<Err = String>>(text: Option<&str>, field: Field) -> PyResult<Option<T>> {
    text.map(str::parse).transpose().map_err(|e| refused(RequestError::new(field, e)))
}

/// `blade modes` at the model's parameters (or against `param` over `values`): the JSON of
/// `modes.json`.
#[pyfunction]
#[pyo3(signature = (model, param = None, values = None, inflow = None, richardson = false, hold = None))]
fn _modes(py: Python<'_>, model: &Model, param: Option<String>, values: Option<&Bound<'_, PyAny>>, inflow: Option<&str>, richardson: bool, hold: Option<Vec<String>>) -> PyResult<String> {
    let request = ModesRequest { model: ModelSpec { hold: hold.unwrap_or_default(), ..model.spec() }, sweep: sweep(param, values)?, inflow: parsed(inflow, Field::Inflow)?.unwrap_or_default(), richardson };
    let modes = request.validate(registry()).map_err(refused)?;
    let output = analysed(interruptible(py, |cancel| modes.run(Some(cancel)))?)?;
    let mut json = modes_json(&output.table);
    json["mode_shapes"] = blade::modal::report::mode_shapes_json(&output.table)["rows"].take();
    if richardson {
        json["richardson"] = serde_json::json!(output.richardson);
    }
    Ok(json.to_string())
}

/// `blade campbell`: the JSON of `campbell.json` and the frequency table (speeds x modes, Hz and
/// damping ratios, NaN where a speed failed).
#[pyfunction]
#[pyo3(signature = (model, omega, unit = None, per_rev = None))]
fn _campbell<'py>(py: Python<'py>, model: &Model, omega: &Bound<'py, PyAny>, unit: Option<String>, per_rev: Option<i64>) -> PyResult<Tables<'py>> {
    let request = CampbellRequest { model: model.spec(), speeds: speeds(omega, unit)?, per_rev: per_rev.unwrap_or(CampbellRequest::DEFAULT_PER_REV) };
    let campbell = request.validate(registry()).map_err(refused)?;
    let c = analysed(interruptible(py, |cancel| campbell.run(Some(cancel)))?)?;
    let n = model.n;
    let pick = |f: &dyn Fn(&blade::modal::Mode) -> f64| -> Vec<f64> { c.points.iter().flat_map(|p| (0..n).map(move |k| p.modes.as_ref().ok().and_then(|m| m.get(k)).map_or(f64::NAN, f))).collect() };
    let hz = PyArray1::from_vec(py, pick(&|m| m.natural_hz)).reshape([c.points.len(), n])?;
    let zeta = PyArray1::from_vec(py, pick(&|m| m.damping_ratio)).reshape([c.points.len(), n])?;
    Ok((campbell_json(&c, model.inner.info()).to_string(), hz, zeta))
}

/// `blade stability`: the JSON of `stability.json`.
#[pyfunction]
#[pyo3(signature = (model, omega, unit = None, method = None, inflow = None, hold = None))]
fn _stability(py: Python<'_>, model: &Model, omega: &Bound<'_, PyAny>, unit: Option<String>, method: Option<&str>, inflow: Option<&str>, hold: Option<Vec<String>>) -> PyResult<String> {
    let request = StabilityRequest { model: ModelSpec { hold: hold.unwrap_or_default(), ..model.spec() }, speeds: speeds(omega, unit)?, method: parsed(method, Field::Method)?.unwrap_or_default(), inflow: parsed(inflow, Field::Inflow)?.unwrap_or_default() };
    let stability = request.validate(registry()).map_err(refused)?;
    let s = analysed(interruptible(py, |cancel| stability.run(Some(cancel)))?)?;
    Ok(blade::stability::report::stability_json(&s, model.inner.info()).to_string())
}

/// `blade periodic`: the JSON of `periodic.json`, for the model as set or against one parameter.
#[pyfunction]
#[pyo3(signature = (model, param = None, values = None, inflow = None, harmonics = None))]
fn _periodic(py: Python<'_>, model: &Model, param: Option<String>, values: Option<&Bound<'_, PyAny>>, inflow: Option<&str>, harmonics: Option<i64>) -> PyResult<String> {
    let request = PeriodicRequest {
        model: model.spec(),
        sweep: sweep(param, values)?,
        harmonics: harmonics.unwrap_or(PeriodicRequest::DEFAULT_HARMONICS),
        inflow: parsed(inflow, Field::Inflow)?.unwrap_or_default(),
    };
    let periodic = request.validate(registry()).map_err(refused)?;
    let r = analysed(interruptible(py, |cancel| periodic.run(Some(cancel)))?)?;
    Ok(blade::stability::periodic::response_json(&r.points, periodic.model().info(), r.parameter, r.harmonics).to_string())
}

/// `blade linearise`: the JSON of the state-space model.
#[pyfunction]
fn _linearise(model: &Model) -> PyResult<String> {
    let linearise = LineariseRequest { model: model.spec(), azimuths: None }.validate(registry()).map_err(refused)?;
    let ss = linearise.run().map_err(failed)?;
    Ok(state_space_json(&ss, linearise.model()).to_string())
}

/// `blade trim`: the JSON of `trim.json`. `flapping` maps a coordinate to its wanted
/// `(beta_1c, beta_1s)`, `loads` a held coordinate to its wanted mean reaction.
#[pyfunction]
#[pyo3(signature = (model, controls, thrust = None, thrust_coefficient = None, flapping = None, loads = None, propulsive = None, inflow = None, hold = None))]
#[allow(clippy::too_many_arguments)]
fn _trim(py: Python<'_>, model: &Model, controls: Vec<String>, thrust: Option<f64>, thrust_coefficient: Option<f64>, flapping: Option<Vec<(String, f64, f64)>>, loads: Option<Vec<(String, f64)>>, propulsive: Option<(f64, f64, String)>, inflow: Option<&str>, hold: Option<Vec<String>>) -> PyResult<String> {
    use blade::stability::trim::Target;
    let mut targets = Vec::new();
    targets.extend(thrust.map(Target::Thrust));
    targets.extend(thrust_coefficient.map(Target::ThrustCoefficient));
    targets.extend(flapping.unwrap_or_default().into_iter().map(|(coordinate, cos, sin)| Target::Flapping { coordinate, cos, sin }));
    targets.extend(loads.unwrap_or_default().into_iter().map(|(coordinate, value)| Target::Load { coordinate, value }));
    targets.extend(propulsive.map(|(weight, drag, tilt)| Target::Propulsive { weight, drag, tilt }));
    let request = TrimRequest { model: ModelSpec { hold: hold.unwrap_or_default(), ..model.spec() }, controls, targets, inflow: parsed(inflow, Field::Inflow)?.unwrap_or_default() };
    let trim = request.validate(registry()).map_err(refused)?;
    let t = analysed(interruptible(py, |cancel| trim.run(Some(cancel)))?)?;
    Ok(blade::stability::trim::trim_json(&t, blade_core::Model::info(trim.model())).to_string())
}

/// `blade loads`: the JSON of `loads.json`.
#[pyfunction]
#[pyo3(signature = (model, harmonics = None, inflow = None, hold = None))]
fn _loads(py: Python<'_>, model: &Model, harmonics: Option<i64>, inflow: Option<&str>, hold: Option<Vec<String>>) -> PyResult<String> {
    let request = LoadsRequest { model: ModelSpec { hold: hold.unwrap_or_default(), ..model.spec() }, harmonics: harmonics.unwrap_or(LoadsRequest::DEFAULT_HARMONICS), inflow: parsed(inflow, Field::Inflow)?.unwrap_or_default() };
    let loads = request.validate(registry()).map_err(refused)?;
    let l = analysed(interruptible(py, |cancel| loads.run(Some(cancel)))?)?;
    Ok(blade::stability::loads::loads_json(&l, blade_core::Model::info(loads.model()).name).to_string())
}

/// The library's defaults, for the docstrings and stubs (one place defines each).
#[pyfunction]
fn _defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("simulate_model", SimulateRequest::DEFAULT_MODEL)?;
    d.set_item("modes_model", ModesRequest::DEFAULT_MODEL)?;
    d.set_item("campbell_model", CampbellRequest::DEFAULT_MODEL)?;
    d.set_item("stability_model", StabilityRequest::DEFAULT_MODEL)?;
    d.set_item("periodic_model", PeriodicRequest::DEFAULT_MODEL)?;
    d.set_item("linearise_model", LineariseRequest::DEFAULT_MODEL)?;
    d.set_item("trim_model", TrimRequest::DEFAULT_MODEL)?;
    d.set_item("loads_model", LoadsRequest::DEFAULT_MODEL)?;
    d.set_item("load_harmonics", LoadsRequest::DEFAULT_HARMONICS)?;
    d.set_item("per_rev", CampbellRequest::DEFAULT_PER_REV)?;
    d.set_item("harmonics", PeriodicRequest::DEFAULT_HARMONICS)?;
    Ok(d)
}

#[pymodule]
fn _blade(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Load NumPy's C API now, while no signal can be pending: loaded lazily, a Ctrl-C during its
    // import would surface later as a panic instead of a KeyboardInterrupt.
    let _ = PyArray1::<f64>::zeros(m.py(), 0, false).len();
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(_models_json, m)?)?;
    m.add_function(wrap_pyfunction!(_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(_modes, m)?)?;
    m.add_function(wrap_pyfunction!(_campbell, m)?)?;
    m.add_function(wrap_pyfunction!(_stability, m)?)?;
    m.add_function(wrap_pyfunction!(_linearise, m)?)?;
    m.add_function(wrap_pyfunction!(_periodic, m)?)?;
    m.add_function(wrap_pyfunction!(_trim, m)?)?;
    m.add_function(wrap_pyfunction!(_loads, m)?)?;
    m.add_function(wrap_pyfunction!(_defaults, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
