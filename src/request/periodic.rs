//! The periodic response and its Floquet stability (`blade periodic`, `blade.periodic`): one
//! configuration or against any parameter.

use std::sync::atomic::AtomicBool;

use blade_core::{Model, Registry};
use serde::{Deserialize, Serialize};

use super::{check_inflow, each, none_analysed, positive_speeds, rotor_speed, AnalysisError, Field, ModelSpec, ParamSweep, Request, RequestError};
use crate::stability::inflow::Inflow;
use crate::stability::periodic::{response, Response, ResponseOptions};
use crate::stability::StabilityError;
use super::SweepValues;

/// Most harmonics reported per coordinate.
pub const MAX_HARMONICS: i64 = 16;

/// `blade periodic`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeriodicRequest {
    /// The model: any model with a rotor-speed parameter.
    pub model: ModelSpec,
    /// A parameter swept over values, if any.
    pub sweep: Option<ParamSweep>,
    /// Harmonics reported per coordinate, 1 to [`MAX_HARMONICS`].
    pub harmonics: i64,
    /// Where the inflow comes from.
    #[serde(default)]
    pub inflow: Inflow,
}

impl PeriodicRequest {
    /// The model of `blade periodic` without `--model`.
    pub const DEFAULT_MODEL: &'static str = "flap_blade_aero";
    /// Harmonics reported per coordinate without `--harmonics`.
    pub const DEFAULT_HARMONICS: i64 = crate::stability::periodic::DEFAULT_HARMONICS as i64;
}

/// A validated [`PeriodicRequest`].
#[derive(Debug)]
pub struct PeriodicAnalysis {
    model: Box<dyn Model>,
    values: Option<SweepValues>,
    options: ResponseOptions,
}

/// The responses, one per configuration, and how to label them.
#[derive(Debug, Clone)]
pub struct PeriodicOutput {
    /// One response per configuration (or why it failed).
    pub points: Vec<Result<Response, StabilityError>>,
    /// The swept parameter, if any.
    pub parameter: Option<&'static str>,
    /// The unit the swept values are shown in, and the values in it.
    pub shown: Option<(String, Vec<f64>)>,
    /// Harmonics per coordinate.
    pub harmonics: usize,
}

impl Request for PeriodicRequest {
    type Analysis = PeriodicAnalysis;

    /// Refuses a model without a rotor-speed parameter (it has no revolution), a rotor speed that
    /// is not positive (as set, or any swept value of it), harmonics out of range, and momentum
    /// inflow without the model data.
    fn validate(&self, registry: &Registry) -> Result<PeriodicAnalysis, RequestError> {
        let model = self.model.build(registry)?;
        let speed = rotor_speed(model.as_ref(), "revolution to be periodic over")?;
        if !(1..=MAX_HARMONICS).contains(&self.harmonics) {
            return Err(RequestError::new(Field::Harmonics, format!("must be between 1 and {MAX_HARMONICS}, got {}", self.harmonics)));
        }
        let values = self.sweep.as_ref().map(|s| s.validate(model.as_ref())).transpose()?;
        match &values {
            Some(v) if v.index == speed => positive_speeds(&v.si, Field::Values)?,
            _ => positive_speeds(&[model.params()[speed]], Field::Set).map_err(|e| RequestError::new(Field::Set, format!("the rotor speed `{}`: {}", model.info().parameters[speed].name, e.message)))?,
        }
        check_inflow(model.as_ref(), self.inflow)?;
        let options = ResponseOptions { harmonics: self.harmonics as usize, inflow: self.inflow, ..ResponseOptions::default() };
        Ok(PeriodicAnalysis { model, values, options })
    }
}

impl PeriodicAnalysis {
    /// The model.
    pub fn model(&self) -> &dyn Model {
        self.model.as_ref()
    }

    /// The response at every configuration (in parallel).
    ///
    /// # Errors
    /// [`AnalysisError::NothingAnalysed`] when no configuration could be analysed,
    /// [`AnalysisError::Interrupted`].
    pub fn run(&self, cancel: Option<&AtomicBool>) -> Result<PeriodicOutput, AnalysisError> {
        let configurations: Vec<Option<f64>> = match &self.values {
            Some(v) => v.si.iter().copied().map(Some).collect(),
            None => vec![None],
        };
        let all: Vec<usize> = (0..configurations.len()).collect();
        let points = each(&all, cancel, |i| {
            let at = configurations[i];
            let mut m = self.model.boxed_clone();
            if let (Some(v), Some(x)) = (&self.values, at) {
                m.set_param_by_index(v.index, x);
            }
            response(m.as_ref(), &self.options).map(|r| Response { value: at, ..r })
        })?;
        if let Some(e) = none_analysed(&points, "configuration") {
            return Err(e);
        }
        let info = self.model.info();
        Ok(PeriodicOutput {
            points,
            parameter: self.values.as_ref().map(|v| info.parameters[v.index].name),
            shown: self.values.as_ref().map(|v| (v.display.unit.clone(), v.si.iter().map(|&x| v.display.show(x)).collect())),
            harmonics: self.options.harmonics,
        })
    }
}
