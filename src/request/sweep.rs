//! A sweep of runs (`blade sweep`): one run per value of a parameter, validated into a
//! [`RunSweep`].

use blade_core::Registry;
use serde::{Deserialize, Serialize};

use super::{Field, ParamSweep, Request, RequestError, SimulateRequest};
use crate::sweep::RunSweep;

/// A sweep as `blade sweep` describes it: the run of every point, and the swept parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRequest {
    /// The run every point starts from.
    pub run: SimulateRequest,
    /// The swept parameter and its values.
    pub sweep: ParamSweep,
}

impl SweepRequest {
    /// The request as a shard manifest stores it (paths absolute).
    pub fn for_manifest(&self) -> Self {
        SweepRequest { run: self.run.with_absolute_paths(), sweep: self.sweep.clone() }
    }
}

impl Request for SweepRequest {
    type Analysis = RunSweep;

    /// The base case and run options ([`SimulateRequest::validate`]), the values, and the memory
    /// of one run (each runs on its own).
    fn validate(&self, registry: &Registry) -> Result<RunSweep, RequestError> {
        let (case, options) = self.run.validate(registry)?;
        let values = self.sweep.validate(case.model.as_ref())?;
        crate::case::check_memory(&case).map_err(|m| RequestError::new(Field::Samples, m))?;
        // Every point must make physical sense, not only the base case.
        for &v in &values.si {
            let mut m = case.model.boxed_clone();
            m.set_param_by_index(values.index, v);
            super::check_physics(m.as_ref()).map_err(|e| RequestError::new(Field::Values, format!("at {} = {}: {}", case.model.info().parameters[values.index].name, values.display.text(v), e.message)))?;
        }
        Ok(RunSweep { case, param_index: values.index, values: values.si, display: values.display, options })
    }
}
