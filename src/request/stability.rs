//! Rotor stability against rotor speed (`blade stability`, `blade.stability`): multiblade
//! coordinates or Floquet analysis at each speed, MAC-tracked modes, unstable ranges.

use std::sync::atomic::AtomicBool;

use blade_core::{Model, Registry};
use serde::{Deserialize, Serialize};

use super::{check_cancel, check_inflow, each, none_analysed, positive_speeds, rotor_speed, AnalysisError, Field, ModelSpec, Request, RequestError, Speeds};
use crate::shard::{analysis_inputs, ShardedAnalysis, STABILITY_KIND};
use crate::stability::inflow::Inflow;
use crate::stability::{analyse, finish, restore, store, Point, StabilityError, StabilityMethod, StabilityOptions, StabilitySweep};

/// `blade stability`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StabilityRequest {
    /// The model: a rotor (`[rotor]`) for multiblade coordinates, any model with a rotor-speed
    /// parameter for Floquet analysis.
    pub model: ModelSpec,
    /// The rotor speeds, every one positive.
    pub speeds: Speeds,
    /// Multiblade coordinates, Floquet, or MBC where it is exact.
    #[serde(default)]
    pub method: StabilityMethod,
    /// Where the inflow comes from.
    #[serde(default)]
    pub inflow: Inflow,
}

impl StabilityRequest {
    /// The model of `blade stability` without `--model`: Hammond's four-bladed rotor.
    pub const DEFAULT_MODEL: &'static str = "ground_resonance_hammond";
}

/// A validated [`StabilityRequest`].
#[derive(Debug)]
pub struct StabilityAnalysis {
    request: StabilityRequest,
    model: Box<dyn Model>,
    omegas: Vec<f64>,
    options: StabilityOptions,
}

impl Request for StabilityRequest {
    type Analysis = StabilityAnalysis;

    /// Refuses speeds that are not positive, a model without a rotor-speed parameter, multiblade
    /// coordinates for a model that is not a rotor or has fewer than three blades (its
    /// multiblade equations stay periodic), and momentum inflow without the model data.
    fn validate(&self, registry: &Registry) -> Result<StabilityAnalysis, RequestError> {
        let model = self.model.build(registry)?;
        let omegas = self.speeds.resolve()?;
        positive_speeds(&omegas, Field::Omega)?;
        rotor_speed(model.as_ref(), "stability against rotor speed")?;
        let info = model.info();
        if self.method == StabilityMethod::Mbc {
            match info.rotor {
                None => return Err(RequestError::new(Field::Method, format!("`mbc`: model `{}` is not described as a rotor ([rotor]); use the method `floquet`", info.name))),
                Some(r) if r.blades < 3 => {
                    return Err(RequestError::new(Field::Method, format!("`mbc`: model `{}` has {} blades; multiblade coordinates leave a rotor of fewer than three blades periodic; use the method `floquet` (or `auto`)", info.name, r.blades)));
                }
                Some(_) => {}
            }
        }
        check_inflow(model.as_ref(), self.inflow)?;
        let options = StabilityOptions { method: self.method, inflow: self.inflow, ..StabilityOptions::default() };
        Ok(StabilityAnalysis { request: self.clone(), model, omegas, options })
    }
}

impl StabilityAnalysis {
    /// Every speed, the tracks and the unstable ranges.
    ///
    /// # Errors
    /// [`AnalysisError::NothingAnalysed`] when no speed could be analysed,
    /// [`AnalysisError::Interrupted`].
    pub fn run(&self, cancel: Option<&AtomicBool>) -> Result<StabilitySweep, AnalysisError> {
        self.run_all(cancel)
    }

    /// The model.
    pub fn model(&self) -> &dyn Model {
        self.model.as_ref()
    }

    /// The speeds (rad/s).
    pub fn omegas(&self) -> &[f64] {
        &self.omegas
    }
}

impl ShardedAnalysis for StabilityAnalysis {
    type Request = StabilityRequest;
    type Point = Result<Point, StabilityError>;
    type Output = StabilitySweep;
    const KIND: &'static str = STABILITY_KIND;
    const POINTS: &'static str = "speeds";

    fn request(&self) -> &StabilityRequest {
        &self.request
    }

    fn model(&self) -> &dyn Model {
        self.model.as_ref()
    }

    fn parameter(&self) -> &str {
        "Omega"
    }

    fn point_count(&self) -> usize {
        self.omegas.len()
    }

    fn labels(&self) -> Vec<String> {
        self.omegas.iter().map(|w| format!("Omega={w}")).collect()
    }

    fn fingerprint_inputs(&self) -> serde_json::Value {
        analysis_inputs(STABILITY_KIND, self.model.as_ref(), &self.omegas, serde_json::json!({ "method": self.options.method, "inflow": self.options.inflow }))
    }

    /// Each speed on its own, in parallel (so that a shard gives the points of the whole sweep).
    fn compute(&self, indices: &[usize], cancel: Option<&AtomicBool>) -> Result<Vec<Self::Point>, AnalysisError> {
        each(indices, cancel, |i| analyse(self.model.as_ref(), self.omegas[i], &self.options))
    }

    fn store(&self, point: &Self::Point) -> serde_json::Value {
        store(point)
    }

    fn restore(&self, stored: &serde_json::Value) -> Result<Self::Point, String> {
        restore(stored)
    }

    /// The tracks and the unstable ranges, boundaries refined by bisection.
    fn finish(&self, points: Vec<Self::Point>, cancel: Option<&AtomicBool>) -> Result<StabilitySweep, AnalysisError> {
        if let Some(e) = none_analysed(&points, "rotor speed") {
            return Err(e);
        }
        let s = finish(self.model.as_ref(), &self.omegas, points, &self.options, cancel);
        check_cancel(cancel)?;
        Ok(s)
    }
}
