//! One run (`blade simulate`, `blade.simulate`): a case file or the paper's run of a model, then
//! overrides; validated into a [`Case`] and the [`RunOptions`] of its files.

use std::path::PathBuf;

use blade_core::{Num, Registry};
use serde::{Deserialize, Serialize};

use super::{apply, check_physics, Field, Request, RequestError, Setting};
use crate::case::{check_memory, Case, Integrator, Solver, MAX_SAMPLES};
use crate::output::PlotFormat;
use crate::run::RunOptions;

/// A run as `blade simulate` and `blade sweep` (and the Python package) describe it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SimulateRequest {
    /// Case file (TOML); without it, the paper's run of `model`.
    pub case: Option<PathBuf>,
    /// Model name (default [`SimulateRequest::DEFAULT_MODEL`]); with a case file that names a
    /// model, it must be that model; with one that names none, it is the case's model.
    pub model: Option<String>,
    /// Parameter overrides, applied after the case file.
    #[serde(default)]
    pub set: Vec<Setting>,
    /// Integrator (with its default tolerances, before `rtol` and `atol`).
    pub integrator: Option<Integrator>,
    /// Relative tolerance (after `integrator`).
    pub rtol: Option<f64>,
    /// Absolute tolerance.
    pub atol: Option<f64>,
    /// Number of output samples.
    pub samples: Option<i64>,
    /// End time, s.
    pub t_end: Option<f64>,
    /// Plot formats of the run's files; default the case file's `[outputs] plots`.
    pub plots: Option<Vec<PlotFormat>>,
}

impl SimulateRequest {
    /// The model of a run that names neither a model nor a case file.
    pub const DEFAULT_MODEL: &'static str = "lag_flap";

    /// The same request with a case file's path made absolute (a shard manifest stores it, and
    /// the merge may run in another directory).
    pub fn with_absolute_paths(&self) -> Self {
        let case = self.case.as_ref().map(|p| std::path::absolute(p).unwrap_or_else(|_| p.clone()));
        SimulateRequest { case, ..self.clone() }
    }
}

impl Request for SimulateRequest {
    type Analysis = (Case, RunOptions);

    /// The case, validated: model, overrides, integrator, samples, end time, tolerances, time
    /// grid, memory, physical sense, and that the excitation fits the model; and the run options
    /// (every file of a run, the plots asked for).
    fn validate(&self, registry: &Registry) -> Result<(Case, RunOptions), RequestError> {
        let default_model = self.model.as_deref().unwrap_or(Self::DEFAULT_MODEL);
        let mut c = match &self.case {
            Some(path) => {
                let loaded = crate::case::load(path, registry, default_model).map_err(|e| RequestError::new(Field::Case, e))?;
                if let (Some(model), Some(named)) = (&self.model, loaded.model_named.as_deref())
                    && model != named
                {
                    return Err(RequestError::new(Field::Model, format!("the model `{model}` disagrees with the case file `{}`, whose model is `{named}`; leave the model out or change the case file", path.display())));
                }
                loaded.case
            }
            None => Case::paper(registry.model(default_model).map_err(|e| RequestError::new(Field::Model, e))?),
        };
        apply(c.model.as_mut(), &self.set)?;
        check_physics(c.model.as_ref())?;
        if let Some(m) = self.integrator {
            c.solver = Solver::defaults(m);
        }
        if let Some(n) = self.samples {
            if n < 2 || n as u64 > MAX_SAMPLES as u64 {
                return Err(RequestError::new(Field::Samples, format!("must be between 2 and {MAX_SAMPLES}, got {n}")));
            }
            c.time.samples = n as usize;
        }
        if let Some(t) = self.t_end {
            if !(t.is_finite() && t > c.time.start) {
                return Err(RequestError::new(Field::TEnd, format!("must be a finite time after the start ({} s), got {}", Num(c.time.start), Num(t))));
            }
            c.time.end = t;
        }
        for (field, key, v) in [(Field::Rtol, "rtol", self.rtol), (Field::Atol, "atol", self.atol)] {
            if let Some(x) = v {
                c.solver.method.check_tolerance(key, x).map_err(|m| RequestError::new(field, m))?;
                if field == Field::Rtol {
                    c.solver.rtol = x;
                } else {
                    c.solver.atol = x;
                }
            }
        }
        if let Err((key, m)) = c.time.check() {
            return Err(match key {
                "samples" => RequestError::new(Field::Samples, m),
                _ if self.t_end.is_some() => RequestError::new(Field::TEnd, m),
                _ => RequestError::general(format!("the time grid: {m}")),
            });
        }
        check_memory(&c).map_err(|m| RequestError::new(Field::Samples, m))?;
        check_span(&c)?;
        // The excitation must fit the model (e.g. the default Q1 needs a forcible first coordinate).
        crate::system::ModelSystem::new(c.model.as_ref(), &c.excitation).map_err(|e| {
            RequestError::general(format!("{}excitation: {e}", self.case.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default()))
        })?;
        let plots = self.plots.clone().unwrap_or_else(|| c.outputs.plots.clone());
        Ok((c, RunOptions::full(plots)))
    }
}

/// Refuses a run that could not finish: its span holding more cycles of the model's fastest
/// mode (estimated at the initial state, [`crate::stability::orbit::spectral_radius`]) than the
/// integrator may take steps ([`crate::ode::Options::max_steps`]; every cycle takes several).
fn check_span(c: &Case) -> Result<(), RequestError> {
    let Ok(a) = crate::stability::orbit::state_jacobian(c.model.as_ref(), c.time.start, &c.initial) else { return Ok(()) };
    let rate = crate::stability::orbit::spectral_radius(&a);
    let cycles = (c.time.end - c.time.start) * rate / (2.0 * std::f64::consts::PI);
    let steps = c.solver.options().max_steps as f64;
    if cycles > steps {
        return Err(RequestError::new(
            Field::TEnd,
            format!(
                "the run over {} s spans about {cycles:.1e} cycles of the model's fastest mode ({} Hz), more than the {steps:.0e} steps a run may take (each cycle takes several); shorten the span",
                Num(c.time.end - c.time.start),
                blade_core::Fixed(rate / (2.0 * std::f64::consts::PI), 3)
            ),
        ));
    }
    Ok(())
}
