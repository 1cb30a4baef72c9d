//! Trim (`blade trim`, `blade.trim`): the controls at which a rotor's steady state meets its
//! targets, the trimmed state's Floquet stability and, with held coordinates, its hub loads.

use std::sync::atomic::AtomicBool;

use blade_core::{closest, Registry};
use serde::{Deserialize, Serialize};

use super::{check_cancel, check_inflow, positive_rotor_speed, AnalysisError, Field, ModelSpec, Request, RequestError};
use crate::hold::Held;
use crate::stability::inflow::Inflow;
use crate::stability::trim::{check, trim, Target, Trim, TrimError, TrimOptions};

/// `blade trim`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrimRequest {
    /// The model: one with a rotor-speed parameter and aerodynamic sections for thrust targets. A
    /// rotor on a moving hub has its fixed-frame coordinates held unless [`ModelSpec::hold`] names
    /// others.
    pub model: ModelSpec,
    /// The parameters the trim sets (collective and cyclic pitch, ...), as many as the target
    /// equations.
    pub controls: Vec<String>,
    /// What the trimmed state must meet.
    pub targets: Vec<Target>,
    /// Where the inflow comes from: with `momentum` the inflow parameter is one more unknown.
    #[serde(default)]
    pub inflow: Inflow,
}

impl TrimRequest {
    /// The model of `blade trim` without `--model`.
    pub const DEFAULT_MODEL: &'static str = "articulated_rotor_aero";
}

/// A validated [`TrimRequest`].
#[derive(Debug)]
pub struct TrimAnalysis {
    model: Held,
    controls: Vec<usize>,
    targets: Vec<Target>,
    inflow: Inflow,
    options: TrimOptions,
}

impl Request for TrimRequest {
    type Analysis = TrimAnalysis;

    /// Refuses a model without a rotor speed or with one that is not positive, unknown or repeated
    /// controls, targets that are not finite numbers (a thrust coefficient must be positive), a
    /// flapping target on no coordinate, a load target on a coordinate that is not held, momentum
    /// inflow without the model data, and unknowns that do not match the target equations.
    fn validate(&self, registry: &Registry) -> Result<TrimAnalysis, RequestError> {
        let model = self.model.build_held(registry, true)?;
        positive_rotor_speed(&model, "revolution to trim over")?;
        let info = blade_core::Model::info(&model);
        if self.controls.is_empty() {
            return Err(RequestError::new(Field::Controls, "name at least one parameter to trim (`--controls theta_0,theta_1c,theta_1s`)"));
        }
        let mut controls = Vec::new();
        for c in &self.controls {
            let i = info.parameter_index(c.trim()).ok_or_else(|| RequestError::new(Field::Controls, format!("model `{}` has no parameter `{c}`{}", info.name, blade_schema::did_you_mean(closest(c, info.parameters.iter().map(|p| p.name))))))?;
            if controls.contains(&i) {
                return Err(RequestError::new(Field::Controls, format!("`{c}` is named twice")));
            }
            controls.push(i);
        }
        if self.targets.is_empty() {
            return Err(RequestError::new(Field::Targets, "give at least one target (`--thrust-coefficient`, `--thrust`, `--flapping`, `--load`)"));
        }
        for t in &self.targets {
            let bad = match t {
                Target::Thrust(v) => (!v.is_finite()).then(|| format!("the thrust must be a finite number of N, got {v}")),
                Target::ThrustCoefficient(v) => (!(v.is_finite() && *v > 0.0)).then(|| format!("the thrust coefficient must be positive, got {v}")),
                Target::Flapping { cos, sin, .. } => (!(cos.is_finite() && sin.is_finite())).then(|| format!("the flapping must be finite, got {cos}, {sin}")),
                Target::Load { value, .. } => (!value.is_finite()).then(|| format!("the load must be finite, got {value}")),
                Target::Propulsive { weight, drag, .. } => (!(weight.is_finite() && *weight > 0.0 && drag.is_finite() && *drag >= 0.0)).then(|| format!("the weight must be positive and the drag not negative, got {weight} and {drag} N")),
            };
            if let Some(m) = bad {
                return Err(RequestError::new(Field::Targets, m));
            }
        }
        check_inflow(&model, self.inflow)?;
        check(&model, &controls, &self.targets, self.inflow).map_err(|e| match e {
            TrimError::Count { .. } => RequestError::new(Field::Controls, e),
            _ => RequestError::new(Field::Targets, e),
        })?;
        Ok(TrimAnalysis { model, controls, targets: self.targets.clone(), inflow: self.inflow, options: TrimOptions::default() })
    }
}

impl TrimAnalysis {
    /// The model (with its held coordinates), its parameters as started.
    pub fn model(&self) -> &Held {
        &self.model
    }

    /// Trims a copy of the model.
    ///
    /// # Errors
    /// [`AnalysisError::NothingAnalysed`] when the trim fails (with why and its best point),
    /// [`AnalysisError::Interrupted`].
    pub fn run(&self, cancel: Option<&AtomicBool>) -> Result<Trim, AnalysisError> {
        check_cancel(cancel)?;
        let mut model = self.model.clone();
        let t = trim(&mut model, &self.controls, &self.targets, self.inflow, &self.options).map_err(|e| AnalysisError::NothingAnalysed { what: "trim", first: e.to_string() })?;
        check_cancel(cancel)?;
        Ok(t)
    }
}
