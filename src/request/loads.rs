//! Hub loads (`blade loads`, `blade.loads`): the loads a rotor puts on its held hub along its
//! steady state (the equilibrium in hover, the periodic orbit in forward flight).

use std::sync::atomic::AtomicBool;

use blade_core::{Model, Registry};
use serde::{Deserialize, Serialize};

use super::{check_cancel, check_inflow, positive_rotor_speed, AnalysisError, Field, ModelSpec, Request, RequestError};
use crate::hold::Held;
use crate::stability::inflow::{momentum_inflow, Inflow, MomentumOptions};
use crate::stability::loads::{hub_loads, HubLoads, LoadOptions};
use crate::stability::orbit::ShootingOptions;
use crate::stability::Periodic;
use crate::modal::NewtonOptions;

/// Most harmonics of the hub loads.
pub const MAX_LOAD_HARMONICS: i64 = 60;

/// `blade loads`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadsRequest {
    /// The model: a rotor speed and held coordinates (a rotor on a moving hub has its fixed-frame
    /// coordinates held unless [`ModelSpec::hold`] names others).
    pub model: ModelSpec,
    /// Harmonics reported per load, 1 to [`MAX_LOAD_HARMONICS`].
    pub harmonics: i64,
    /// Where the inflow comes from.
    #[serde(default)]
    pub inflow: Inflow,
}

impl LoadsRequest {
    /// The model of `blade loads` without `--model`.
    pub const DEFAULT_MODEL: &'static str = "articulated_rotor_aero";
    /// Harmonics without `--harmonics` (12/rev: the 4p and 8p of a four-bladed rotor and their neighbours).
    pub const DEFAULT_HARMONICS: i64 = LoadOptions::DEFAULT_HARMONICS as i64;
}

/// A validated [`LoadsRequest`].
#[derive(Debug)]
pub struct LoadsAnalysis {
    model: Held,
    inflow: Inflow,
    options: LoadOptions,
}

impl Request for LoadsRequest {
    type Analysis = LoadsAnalysis;

    /// Refuses a model without a rotor speed or with one that is not positive, no held coordinate,
    /// harmonics out of range, and momentum inflow without the model data.
    fn validate(&self, registry: &Registry) -> Result<LoadsAnalysis, RequestError> {
        let model = self.model.build_held(registry, true)?;
        positive_rotor_speed(&model, "revolution to load the hub over")?;
        if model.held().is_empty() {
            return Err(RequestError::new(Field::Hold, format!("model `{}` is not a rotor on a moving hub, so hold the coordinates whose reactions are the loads (`--hold`)", model.info().name)));
        }
        if !(1..=MAX_LOAD_HARMONICS).contains(&self.harmonics) {
            return Err(RequestError::new(Field::LoadHarmonics, format!("must be between 1 and {MAX_LOAD_HARMONICS}, got {}", self.harmonics)));
        }
        check_inflow(&model, self.inflow)?;
        let h = self.harmonics as usize;
        Ok(LoadsAnalysis { model, inflow: self.inflow, options: LoadOptions { harmonics: h, samples: LoadOptions::default().samples.max(10 * h) } })
    }
}

impl LoadsAnalysis {
    /// The model with its held coordinates.
    pub fn model(&self) -> &Held {
        &self.model
    }

    /// The hub loads along the steady state (after the momentum inflow, if asked).
    ///
    /// # Errors
    /// [`AnalysisError::NothingAnalysed`] when no steady state is found or the loads cannot be
    /// evaluated, [`AnalysisError::Interrupted`].
    pub fn run(&self, cancel: Option<&AtomicBool>) -> Result<HubLoads, AnalysisError> {
        check_cancel(cancel)?;
        let failed = |e: String| AnalysisError::NothingAnalysed { what: "steady state", first: e };
        let mut model = self.model.clone();
        let (newton, shooting) = (NewtonOptions::default(), ShootingOptions::default());
        if self.inflow == Inflow::Momentum {
            momentum_inflow(&mut model, &MomentumOptions::default(), &newton, &shooting).map_err(|e| failed(e.to_string()))?;
        }
        let omega = model.params()[model.info().roles.rotor_speed.expect("validated")];
        let p = Periodic::with_shooting(&model, omega, &newton, &shooting).map_err(|e| failed(e.to_string()))?;
        let loads = hub_loads(&model, &p.steady, omega, &self.options, &shooting).map_err(|e| failed(e.to_string()))?;
        check_cancel(cancel)?;
        Ok(loads)
    }
}
