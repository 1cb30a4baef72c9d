//! The state-space model at the equilibrium (`blade linearise`, `blade.linearise`).

use blade_core::{Model, Registry};
use serde::{Deserialize, Serialize};

use super::{refuse_rotor, AnalysisError, ModelSpec, Request, RequestError};
use crate::modal::{linearise, state_space, NewtonOptions, StateSpace};

/// `blade linearise`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineariseRequest {
    /// The model (not a rotor: its linearisation has periodic coefficients).
    pub model: ModelSpec,
}

impl LineariseRequest {
    /// The model of `blade linearise` without `--model`.
    pub const DEFAULT_MODEL: &'static str = "lag_flap";
}

/// A validated [`LineariseRequest`].
#[derive(Debug)]
pub struct LineariseAnalysis {
    model: Box<dyn Model>,
}

impl Request for LineariseRequest {
    type Analysis = LineariseAnalysis;

    fn validate(&self, registry: &Registry) -> Result<LineariseAnalysis, RequestError> {
        let model = self.model.build(registry)?;
        refuse_rotor(model.as_ref())?;
        Ok(LineariseAnalysis { model })
    }
}

impl LineariseAnalysis {
    /// The model.
    pub fn model(&self) -> &dyn Model {
        self.model.as_ref()
    }

    /// `A`, `B`, `C`, `D` at the equilibrium.
    ///
    /// # Errors
    /// [`AnalysisError::Failed`] when no equilibrium is found or the mass matrix is singular there.
    pub fn run(&self) -> Result<StateSpace, AnalysisError> {
        let lin = linearise(self.model.as_ref(), &NewtonOptions::default()).map_err(|e| AnalysisError::Failed(e.to_string()))?;
        state_space(&lin, self.model.info()).map_err(|e| AnalysisError::Failed(e.to_string()))
    }
}
