//! Campbell diagrams (`blade campbell`, `blade.campbell`): natural frequencies against rotor
//! speed, the per-rev lines and their crossings.

use std::sync::atomic::AtomicBool;

use blade_core::{Model, Registry};
use serde::{Deserialize, Serialize};

use super::{each, none_analysed, refuse_rotor, rotor_speed, AnalysisError, Field, ModelSpec, Request, RequestError, Speeds};
use crate::modal::campbell::{finish, modes_at, restore, store, CampbellPoint, MAX_PER_REV};
use crate::modal::{Campbell, NewtonOptions};
use crate::shard::{analysis_inputs, ShardedAnalysis, CAMPBELL_KIND};

/// `blade campbell`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampbellRequest {
    /// The model (not a rotor; it must name a rotor-speed parameter).
    pub model: ModelSpec,
    /// The rotor speeds (at least two).
    pub speeds: Speeds,
    /// The highest per-rev line, 1 to [`MAX_PER_REV`].
    pub per_rev: i64,
}

impl CampbellRequest {
    /// The model of `blade campbell` without `--model`.
    pub const DEFAULT_MODEL: &'static str = "lag_flap";
    /// The highest per-rev line drawn without `--per-rev`.
    pub const DEFAULT_PER_REV: i64 = 6;
}

/// A validated [`CampbellRequest`].
#[derive(Debug)]
pub struct CampbellAnalysis {
    request: CampbellRequest,
    model: Box<dyn Model>,
    speed: usize,
    omegas: Vec<f64>,
    per_rev: u32,
    newton: NewtonOptions,
}

impl Request for CampbellRequest {
    type Analysis = CampbellAnalysis;

    fn validate(&self, registry: &Registry) -> Result<CampbellAnalysis, RequestError> {
        let model = self.model.build(registry)?;
        refuse_rotor(model.as_ref())?;
        if !(1..=i64::from(MAX_PER_REV)).contains(&self.per_rev) {
            return Err(RequestError::new(Field::PerRev, format!("must be between 1 and {MAX_PER_REV}, got {}", self.per_rev)));
        }
        let speed = rotor_speed(model.as_ref(), "Campbell diagram")?;
        let omegas = self.speeds.resolve()?;
        if omegas.len() < 2 {
            return Err(RequestError::new(Field::Omega, "a Campbell diagram needs at least two rotor speeds"));
        }
        Ok(CampbellAnalysis { request: self.clone(), model, speed, omegas, per_rev: self.per_rev as u32, newton: NewtonOptions::default() })
    }
}

impl CampbellAnalysis {
    /// The diagram.
    ///
    /// # Errors
    /// [`AnalysisError::NothingAnalysed`] when no speed has modes, [`AnalysisError::Interrupted`].
    pub fn run(&self, cancel: Option<&AtomicBool>) -> Result<Campbell, AnalysisError> {
        self.run_all(cancel)
    }

    /// The model.
    pub fn model(&self) -> &dyn Model {
        self.model.as_ref()
    }
}

impl ShardedAnalysis for CampbellAnalysis {
    type Request = CampbellRequest;
    type Point = CampbellPoint;
    type Output = Campbell;
    const KIND: &'static str = CAMPBELL_KIND;
    const POINTS: &'static str = "speeds";

    fn request(&self) -> &CampbellRequest {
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
        analysis_inputs(CAMPBELL_KIND, self.model.as_ref(), &self.omegas, serde_json::json!({ "per_rev": self.per_rev }))
    }

    /// Each speed on its own, in parallel (so that a shard gives the points of the whole diagram).
    fn compute(&self, indices: &[usize], cancel: Option<&AtomicBool>) -> Result<Vec<CampbellPoint>, AnalysisError> {
        each(indices, cancel, |i| {
            let omega = self.omegas[i];
            CampbellPoint { omega, modes: modes_at(self.model.as_ref(), self.speed, omega, &self.newton) }
        })
    }

    fn store(&self, point: &CampbellPoint) -> serde_json::Value {
        store(point)
    }

    fn restore(&self, stored: &serde_json::Value) -> Result<CampbellPoint, String> {
        restore(stored, self.model.info())
    }

    fn finish(&self, points: Vec<CampbellPoint>, _cancel: Option<&AtomicBool>) -> Result<Campbell, AnalysisError> {
        let modes: Vec<_> = points.iter().map(|p| p.modes.as_ref().map(|_| ())).collect();
        if let Some(e) = none_analysed(&modes, "rotor speed") {
            return Err(e);
        }
        Ok(finish(points, self.per_rev))
    }
}
