//! Case files: a TOML description of one run, defaulting to the paper's.
//!
//! Every field is optional; the defaults reproduce the paper's run
//! (Appendix A/E):
//!
//! ```toml
//! model = "lag_flap"                 # any model of the registry
//! [parameters]                       # overrides, numbers (SI) or text with units
//! gamma = "-45 deg"
//! [initial]                          # 2 entries each; numbers (rad, rad/s) or text with units
//! q = [0.15707963267948966, -0.15707963267948966]   # pi/20, -pi/20
//! qdot = [1, -1]
//! [[excitation]]                     # default: one chirp on the first coordinate (Q1);
//! coordinate = "zeta"                # `excitation = []` means free vibration
//! amplitude = 60                     # N m
//! rate = 2                           # rad/s^2: Q = amplitude sin(rate t^2)
//! [solver]
//! method = "ode45"                   # rtol 1e-3, atol 1e-6 (MATLAB); "dop853": 1e-10, 1e-12
//! [time]
//! start = 0                          # s
//! end = 55                           # s
//! samples = 2000                     # output points, linspace(start, end, samples)
//! [outputs]
//! plots = ["png", "svg"]             # formats of the plots; [] for none
//! ```
//!
//! Errors name the file, `line:column` and the field.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::ops::Range;
use std::path::Path;

use blade_core::{Model, Registry};
use serde::Deserialize;
use toml::Spanned;

use crate::excitation::{Chirp, Excitation, PAPER_AMPLITUDE, PAPER_RATE};
pub use crate::ode::Integrator;
use crate::output::PlotFormat;

/// Solver settings of a run: the method and its tolerances (the other
/// [`crate::ode::Options`] keep their defaults).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Solver {
    /// Method.
    pub method: Integrator,
    /// Relative tolerance (dimensionless).
    pub rtol: f64,
    /// Absolute tolerance (rad, rad/s).
    pub atol: f64,
}

impl Solver {
    /// `method` with its default tolerances ([`Integrator::default_options`]).
    pub fn defaults(method: Integrator) -> Self {
        let o = method.default_options();
        Solver { method, rtol: o.rtol, atol: o.atol_scalar().unwrap_or(1e-6) }
    }

    /// The integrator options of these settings.
    pub fn options(&self) -> crate::ode::Options {
        crate::ode::Options { rtol: self.rtol, atol: crate::ode::Tolerance::Scalar(self.atol), ..self.method.default_options() }
    }
}

/// Output times: `linspace(start, end, samples)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TimeGrid {
    /// First time, s.
    pub start: f64,
    /// Last time, s.
    pub end: f64,
    /// Number of points (≥ 2).
    pub samples: usize,
}

/// Largest number of output samples of a run.
pub const MAX_SAMPLES: usize = 10_000_000;

/// Largest memory one run may need for its solution, spectra and files (4 GiB);
/// [`check_memory`] refuses a case above it before anything is allocated.
pub const MAX_RUN_MEMORY: u64 = 4 << 30;

/// An upper estimate of the memory one run of `case` needs, in bytes: the
/// solution and its copy as a table (`samples (2N + 1)` values each), the two
/// spectra of every coordinate (`3` vectors of `next_pow2(samples)/2` and
/// `next_pow2(2 samples)/2` bins) and one FFT buffer of complex values.
pub fn memory_estimate(case: &Case) -> u64 {
    let s = case.time.samples as u64;
    let n = case.model.info().dof() as u64;
    let pow2 = |x: u64| x.max(1).next_power_of_two();
    let solution = s * (2 * n + 1) * 8;
    let spectra = n * 3 * 8 * (pow2(s) / 2 + pow2(2 * s) / 2 + 1);
    let fft = pow2(2 * s) * 16;
    2 * solution + spectra + fft
}

/// Refuses a case whose run would need more than [`MAX_RUN_MEMORY`]
/// ([`memory_estimate`]); the message says how many samples fit.
pub fn check_memory(case: &Case) -> Result<(), String> {
    let need = memory_estimate(case);
    if need <= MAX_RUN_MEMORY {
        return Ok(());
    }
    let mut fit = case.clone();
    while fit.time.samples > 2 && memory_estimate(&fit) > MAX_RUN_MEMORY {
        fit.time.samples /= 2;
    }
    Err(format!(
        "{} samples of the {} coordinates of `{}` need about {:.1} GiB, more than the {} GiB one run may use; use at most about {} samples",
        case.time.samples,
        case.model.info().dof(),
        case.model.info().name,
        need as f64 / f64::from(1u32 << 30),
        MAX_RUN_MEMORY >> 30,
        fit.time.samples
    ))
}

impl TimeGrid {
    /// Checks the grid: finite times, `end > start`, `2 <= samples <=`
    /// [`MAX_SAMPLES`], and output times that are strictly increasing in
    /// floating point. `Err` names the field (`start`, `end`, `samples`) and says why.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        for (key, v) in [("start", self.start), ("end", self.end)] {
            if !v.is_finite() {
                return Err((key, format!("must be finite, got {v}")));
            }
        }
        if self.end <= self.start {
            return Err(("end", format!("must be greater than the start time ({} s), got {} s", blade_core::Num(self.start), blade_core::Num(self.end))));
        }
        if !(2..=MAX_SAMPLES).contains(&self.samples) {
            return Err(("samples", format!("must be between 2 and {MAX_SAMPLES}, got {}", self.samples)));
        }
        let dt = self.dt();
        let step_lost = |i: usize| self.start + (i + 1) as f64 * dt <= self.start + i as f64 * dt;
        if dt.is_nan() || dt <= 0.0 || (0..self.samples - 1).any(step_lost) {
            return Err(("samples", format!("{} samples between {} s and {} s are closer than the resolution of the time values", self.samples, blade_core::Num(self.start), blade_core::Num(self.end))));
        }
        Ok(())
    }

    /// The output times, s.
    pub fn times(&self) -> Vec<f64> {
        let n = self.samples;
        let dt = (self.end - self.start) / (n - 1) as f64;
        (0..n).map(|i| if i + 1 == n { self.end } else { self.start + i as f64 * dt }).collect()
    }
    /// Sample interval, s.
    pub fn dt(&self) -> f64 {
        (self.end - self.start) / (self.samples - 1) as f64
    }
}

/// What to write besides the time series, spectra and summary (always written).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Outputs {
    /// Formats of the run's plots (none for `[]`).
    pub plots: Vec<PlotFormat>,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs { plots: vec![PlotFormat::Png, PlotFormat::Svg] }
    }
}

/// A fully resolved run description.
#[derive(Debug, Clone)]
pub struct Case {
    /// The model with its parameters.
    pub model: Box<dyn Model>,
    /// Initial state `[q, q']` (rad, rad/s).
    pub initial: Vec<f64>,
    /// External force.
    pub excitation: Excitation,
    /// Solver.
    pub solver: Solver,
    /// Output times.
    pub time: TimeGrid,
    /// Outputs.
    pub outputs: Outputs,
}

impl Case {
    /// The paper's run for `model` (Appendix A/E parameters, Q1 on the first
    /// coordinate, ode45 at MATLAB tolerances, 2000 samples over 55 s).
    pub fn paper(model: Box<dyn Model>) -> Case {
        let n = model.info().dof();
        let mut initial = vec![0.0; 2 * n];
        paper_initial(&mut initial, n);
        Case {
            model,
            initial,
            excitation: Excitation::paper(0),
            solver: Solver::defaults(Integrator::Ode45),
            time: TimeGrid { start: 0.0, end: 55.0, samples: 2000 },
            outputs: Outputs::default(),
        }
    }
}

/// Appendix A initial conditions: `q = [pi/20, -pi/20]`, `q' = [1, -1]`
/// (alternating signs for more coordinates).
fn paper_initial(x: &mut [f64], n: usize) {
    for i in 0..n {
        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
        x[i] = s * PI / 20.0;
        x[n + i] = s;
    }
}

/// An error in a case file, with its place.
pub type CaseError = blade_schema::FileError;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawCase {
    model: Option<Spanned<String>>,
    #[serde(default)]
    parameters: BTreeMap<String, Spanned<toml::Value>>,
    initial: Option<RawInitial>,
    excitation: Option<Vec<RawChirp>>,
    solver: Option<RawSolver>,
    time: Option<RawTime>,
    outputs: Option<RawOutputs>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    q: Option<Spanned<Vec<Spanned<toml::Value>>>>,
    qdot: Option<Spanned<Vec<Spanned<toml::Value>>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChirp {
    coordinate: Spanned<String>,
    amplitude: Option<Spanned<toml::Value>>,
    rate: Option<Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    method: Option<Spanned<String>>,
    rtol: Option<Spanned<f64>>,
    atol: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTime {
    start: Option<Spanned<f64>>,
    end: Option<Spanned<f64>>,
    samples: Option<Spanned<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutputs {
    plots: Option<Spanned<Vec<String>>>,
}

struct Ctx<'a> {
    src: blade_schema::Source<'a>,
    registry: &'a Registry,
}

impl Ctx<'_> {
    fn err(&self, span: Option<Range<usize>>, field: &str, message: impl Into<String>) -> CaseError {
        CaseError {
            file: self.src.file.to_owned(),
            position: span.map(|s| blade_schema::line_col(self.src.text, s.start)),
            field: (!field.is_empty()).then(|| field.to_owned()),
            message: message.into(),
        }
    }

    /// A number or a string with a unit, in `unit`.
    fn value(&self, v: &Spanned<toml::Value>, unit: &str, field: &str) -> Result<f64, CaseError> {
        let x = match v.get_ref() {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            toml::Value::String(s) => blade_schema::units::parse_value(s, unit).map_err(|e| self.err(Some(v.span()), field, e.to_string()))?,
            other => return Err(self.err(Some(v.span()), field, format!("expected a number or a string with a unit, got {}", other.type_str()))),
        };
        if !x.is_finite() {
            return Err(self.err(Some(v.span()), field, "must be finite"));
        }
        Ok(x)
    }
}

/// A case read from a file.
#[derive(Debug, Clone)]
pub struct LoadedCase {
    /// The case.
    pub case: Case,
    /// The model the file names, if it names one (else the case is of the default model).
    pub model_named: Option<String>,
}

/// Reads a case file; its `model` (or, when it names none, `default_model`) is looked up in
/// `registry`.
pub fn load(path: &Path, registry: &Registry, default_model: &str) -> Result<LoadedCase, CaseError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| CaseError { file: file.clone(), position: None, field: None, message: format!("cannot read: {e}") })?;
    parse(&text, &file, registry, default_model)
}

/// Parses case-file text; `file` names it in errors; `default_model` is the model of a file that
/// names none.
pub fn parse(text: &str, file: &str, registry: &Registry, default_model: &str) -> Result<LoadedCase, CaseError> {
    let ctx = Ctx { src: blade_schema::Source::new(file, text), registry };
    let raw: RawCase = toml::from_str(text).map_err(|e| ctx.err(e.span(), "", e.message().to_owned()))?;

    let model_named = raw.model.as_ref().map(|m| m.get_ref().clone());
    let model_name = model_named.as_deref().unwrap_or(default_model);
    let mut model = ctx.registry.model(model_name).map_err(|e| ctx.err(raw.model.as_ref().map(|m| m.span()), "model", e.to_string()))?;
    for (name, v) in &raw.parameters {
        let field = format!("parameters.{name}");
        let info = model.info();
        let i = crate::params::parameter_index(model.as_ref(), name).map_err(|e| ctx.err(Some(v.span()), &field, e.to_string()))?;
        let x = ctx.value(v, info.parameters[i].unit, &field)?;
        model.set_param_by_index(i, x);
    }
    let mut case = Case::paper(model);
    let info = case.model.info();
    let n = info.dof();

    if let Some(init) = &raw.initial {
        for (key, list, offset, rate) in [("q", &init.q, 0, false), ("qdot", &init.qdot, n, true)] {
            let Some(list) = list else { continue };
            let field = format!("initial.{key}");
            if list.get_ref().len() != n {
                return Err(ctx.err(Some(list.span()), &field, format!("model `{}` has {n} coordinates ({}), got {} values", info.name, coord_names(info), list.get_ref().len())));
            }
            for (i, v) in list.get_ref().iter().enumerate() {
                // Each coordinate in its own unit (`rad`, or `m` for a prismatic joint), rates per second.
                let unit = info.coordinates[i].unit;
                let unit = if rate { format!("{unit}/s") } else { unit.to_owned() };
                case.initial[offset + i] = ctx.value(v, &unit, &format!("{field}[{i}]"))?;
            }
        }
    }

    if let Some(list) = &raw.excitation {
        let mut terms = Vec::new();
        for (k, c) in list.iter().enumerate() {
            let field = format!("excitation[{k}]");
            let name = c.coordinate.get_ref();
            let Some(index) = info.coordinate_index(name) else {
                let hint = blade_schema::did_you_mean(blade_schema::closest(name, info.coordinates.iter().map(|c| c.name)));
                return Err(ctx.err(Some(c.coordinate.span()), &format!("{field}.coordinate"), format!("model `{}` has no coordinate `{name}`{hint}; its coordinates: {}", info.name, coord_names(info))));
            };
            if !info.coordinates[index].forcible {
                return Err(ctx.err(Some(c.coordinate.span()), &format!("{field}.coordinate"), format!("coordinate `{name}` is not forcible")));
            }
            let amplitude = c.amplitude.as_ref().map_or(Ok(PAPER_AMPLITUDE), |v| ctx.value(v, "N m", &format!("{field}.amplitude")))?;
            let rate = c.rate.as_ref().map_or(Ok(PAPER_RATE), |v| ctx.value(v, "rad/s^2", &format!("{field}.rate")))?;
            terms.push(Chirp { coordinate: index, amplitude, rate });
        }
        case.excitation = Excitation { terms };
    }

    if let Some(s) = &raw.solver {
        if let Some(m) = &s.method {
            case.solver.method = Integrator::parse(m.get_ref()).ok_or_else(|| ctx.err(Some(m.span()), "solver.method", format!("unknown method `{}`; use `ode45` or `dop853`", m.get_ref())))?;
        }
        case.solver = Solver::defaults(case.solver.method);
        for (key, v, slot) in [("rtol", &s.rtol, &mut case.solver.rtol), ("atol", &s.atol, &mut case.solver.atol)] {
            if let Some(v) = v {
                let x = *v.get_ref();
                case.solver.method.check_tolerance(key, x).map_err(|m| ctx.err(Some(v.span()), &format!("solver.{key}"), m))?;
                *slot = x;
            }
        }
    }

    if let Some(t) = &raw.time {
        if let Some(v) = &t.start {
            case.time.start = *v.get_ref();
        }
        if let Some(v) = &t.end {
            case.time.end = *v.get_ref();
        }
        for (key, v) in [("start", &t.start), ("end", &t.end)] {
            if let Some(v) = v
                && !v.get_ref().is_finite()
            {
                return Err(ctx.err(Some(v.span()), &format!("time.{key}"), "must be finite"));
            }
        }
        if case.time.end <= case.time.start {
            let span = t.end.as_ref().or(t.start.as_ref()).map(|v| v.span());
            return Err(ctx.err(span, "time.end", format!("must be greater than time.start ({} s), got {} s", blade_core::Num(case.time.start), blade_core::Num(case.time.end))));
        }
        if let Some(v) = &t.samples {
            let s = *v.get_ref();
            if s < 2 {
                return Err(ctx.err(Some(v.span()), "time.samples", format!("must be at least 2, got {s}")));
            }
            case.time.samples = usize::try_from(s).map_err(|_| ctx.err(Some(v.span()), "time.samples", "too large"))?;
        }
        if let Err((key, message)) = case.time.check() {
            let span = match key {
                "start" => t.start.as_ref().map(|v| v.span()),
                "samples" => t.samples.as_ref().map(|v| v.span()),
                _ => t.end.as_ref().map(|v| v.span()),
            };
            return Err(ctx.err(span.or(t.end.as_ref().map(|v| v.span())), &format!("time.{key}"), message));
        }
    }

    if let Some(o) = &raw.outputs
        && let Some(p) = &o.plots
    {
        let mut plots = Vec::new();
        for f in p.get_ref() {
            let Some(format) = PlotFormat::parse(f) else {
                return Err(ctx.err(Some(p.span()), "outputs.plots", format!("unknown plot format `{f}`; use \"png\" and/or \"svg\"")));
            };
            if !plots.contains(&format) {
                plots.push(format);
            }
        }
        case.outputs.plots = plots;
    }
    Ok(LoadedCase { case, model_named })
}

fn coord_names(info: &blade_core::ModelInfo) -> String {
    info.coordinates.iter().map(|c| c.name).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, file: &str) -> Result<Case, CaseError> {
        super::parse(text, file, &crate::test_models::REGISTRY, "lag_flap").map(|l| l.case)
    }

    #[test]
    fn defaults_are_the_paper() {
        let c = parse("", "case.toml").unwrap();
        assert_eq!(c.model.info().name, "lag_flap");
        assert_eq!(c.time, TimeGrid { start: 0.0, end: 55.0, samples: 2000 });
        assert_eq!(c.solver.method, Integrator::Ode45);
        assert_eq!(c.excitation, Excitation::paper(0));
        assert!((c.initial[0] - PI / 20.0).abs() < 1e-15 && c.initial[3] == -1.0);
    }

    #[test]
    fn full_case() {
        let text = "model = \"flap_flap\"\n[parameters]\ngamma = \"-45 deg\"\nkb = 2900\n[initial]\nq = [\"9 deg\", 0]\n[[excitation]]\ncoordinate = \"beta\"\n[solver]\nmethod = \"dop853\"\n[time]\nend = 5\nsamples = 100\n";
        let c = parse(text, "c.toml").unwrap();
        assert!((c.model.param("gamma").unwrap() + PI / 4.0).abs() < 1e-12);
        assert_eq!(c.model.param("kb").unwrap(), 2900.0);
        assert!((c.initial[0] - PI / 20.0).abs() < 1e-12);
        assert_eq!(c.excitation.terms[0].coordinate, 1);
        assert_eq!(c.solver.rtol, 1e-10);
        assert_eq!(c.time.samples, 100);
        let free = parse("excitation = []\n", "c.toml").unwrap();
        assert!(free.excitation.is_empty());
    }

    #[test]
    fn errors_name_place_and_field() {
        let e = parse("[time]\nstart = 0\nend = -1\n", "case.toml").unwrap_err().to_string();
        assert_eq!(e, "case.toml:3:7: field `time.end`: must be greater than time.start (0 s), got -1 s");
        let e = parse("[time]\nsamples = 1\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("c.toml:2:11: field `time.samples`"), "{e}");
        let e = parse("[solver]\nrtol = -1e-3\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("field `solver.rtol`"), "{e}");
        let e = parse("[initial]\nq = [1, 2, 3]\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("c.toml:2:5: field `initial.q`") && e.contains("2 coordinates"), "{e}");
        let e = parse("[[excitation]]\ncoordinate = \"zetta\"\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("did you mean `zeta`"), "{e}");
        let e = parse("[parameters]\ngama = 1\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("c.toml:2:8") && e.contains("did you mean `gamma`"), "{e}");
        let e = parse("[parameters]\ngamma = \"3 furlongs\"\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("field `parameters.gamma`") && e.contains("furlongs"), "{e}");
        let e = parse("[time]\nende = 3\n", "c.toml").unwrap_err().to_string();
        assert!(e.starts_with("c.toml:2:1") && e.contains("ende"), "{e}");
    }
}
