//! Natural modes at the steady equilibrium (`blade modes`, `blade.modes`): one configuration or
//! a sweep of any parameter, with the inflow as set or found by momentum theory.

use std::sync::atomic::AtomicBool;

use blade_core::{Model, Registry};
use serde::{Deserialize, Serialize};

use super::{check_cancel, check_inflow, refuse_rotor, AnalysisError, Field, ModelSpec, ParamSweep, Request, RequestError};
use crate::modal::report::{modes_row, restore_row, store_row};
use crate::modal::richardson::Extrapolated;
use crate::modal::{ModesRow, ModesTable, NewtonOptions};
use crate::shard::{analysis_inputs, ShardedAnalysis, MODES_KIND};
use crate::stability::inflow::{momentum_inflow, Inflow, InflowTrim, MomentumOptions};
use super::SweepValues;

/// `blade modes`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModesRequest {
    /// The model.
    pub model: ModelSpec,
    /// A parameter swept over values, if any.
    pub sweep: Option<ParamSweep>,
    /// Where the inflow comes from.
    #[serde(default)]
    pub inflow: Inflow,
    /// Also analyse the chain at twice the segments and extrapolate each mode's frequency
    /// (Richardson, [`crate::modal::richardson`]): a blade file's model, or a registry model of a
    /// discretised blade whose refined partner is in the registry.
    #[serde(default)]
    pub richardson: bool,
}

impl ModesRequest {
    /// The model of `blade modes` without `--model`.
    pub const DEFAULT_MODEL: &'static str = "lag_flap";

    /// The modes of `model` as set, inflow as set.
    pub fn of(model: ModelSpec) -> Self {
        ModesRequest { model, sweep: None, inflow: Inflow::AsSet, richardson: false }
    }
}

/// A validated [`ModesRequest`].
#[derive(Debug)]
pub struct ModesAnalysis {
    request: ModesRequest,
    model: Box<dyn Model>,
    values: Option<SweepValues>,
    newton: NewtonOptions,
    /// The chain at twice the segments, with `--richardson`.
    fine: Option<Box<dyn Model>>,
}

/// The modes and, with momentum inflow, the inflow found at each configuration.
#[derive(Debug, Clone)]
pub struct ModesOutput {
    /// One row per configuration.
    pub table: ModesTable,
    /// The momentum inflow of each row (empty with the inflow as set).
    pub trims: Vec<InflowTrim>,
    /// With `--richardson`: each row's modes extrapolated from the chain and its refinement.
    pub richardson: Vec<Extrapolated>,
}

impl Request for ModesRequest {
    type Analysis = ModesAnalysis;

    /// Refuses rotors (their equations are periodic: `blade stability`), momentum inflow for a
    /// model without `[aerodynamics.momentum]`, and the sweep's values that are not the parameter's.
    fn validate(&self, registry: &Registry) -> Result<ModesAnalysis, RequestError> {
        let model = self.model.build(registry)?;
        refuse_rotor(model.as_ref())?;
        check_inflow(model.as_ref(), self.inflow)?;
        let values = self.sweep.as_ref().map(|s| s.validate(model.as_ref())).transpose()?;
        let fine = if self.richardson { Some(self.fine_model(model.as_ref(), registry)?) } else { None };
        Ok(ModesAnalysis { request: self.clone(), model, values, newton: NewtonOptions::default(), fine })
    }
}

impl ModesRequest {
    /// The refined partner of `model` for the Richardson extrapolation: the blade file at twice the
    /// segments, or the registry's model of the same blade (equal
    /// [`blade_core::DiscretisationInfo::fingerprint`]) at twice the segments.
    fn fine_model(&self, model: &dyn Model, registry: &Registry) -> Result<Box<dyn Model>, RequestError> {
        if self.model.blade.is_some() {
            return self.model.build_refined(registry, 2);
        }
        let info = model.info();
        let Some(d) = info.discretisation else {
            return Err(RequestError::new(Field::Richardson, format!("model `{}` is not a discretised blade (it has no [model.discretisation]); give a blade file (--blade FILE --segments N) to extrapolate", info.name)));
        };
        // Read from the entries' static descriptions: only the partner is built.
        let partner = registry.entries().iter().find(|e| e.info.discretisation.is_some_and(|p| p.fingerprint == d.fingerprint && p.segments == 2 * d.segments)).map(|e| (e.new)());
        let Some(mut fine) = partner else {
            return Err(RequestError::new(
                Field::Richardson,
                format!("no model of blade `{}` at {} segments in the registry to pair with `{}` ({} segments); analyse the blade file instead (--blade FILE --segments {})", d.blade, 2 * d.segments, info.name, d.segments, d.segments),
            ));
        };
        // The same parameters where the names agree (the rotor speed, the overrides).
        for (p, v) in info.parameters.iter().zip(model.params()) {
            if let Ok(i) = crate::params::parameter_index(fine.as_ref(), p.name) {
                fine.set_param_by_index(i, v);
            }
        }
        Ok(fine)
    }
}

impl ModesAnalysis {
    /// The refined chain of `--richardson`.
    pub fn fine_model(&self) -> Option<&dyn Model> {
        self.fine.as_deref()
    }

    /// The model.
    pub fn model(&self) -> &dyn Model {
        self.model.as_ref()
    }

    /// The swept values, if any.
    pub fn values(&self) -> Option<&SweepValues> {
        self.values.as_ref()
    }

    /// The configurations: `(parameter, value)` of each swept value, or the model as set.
    fn configurations(&self) -> Vec<Option<(usize, f64)>> {
        match &self.values {
            Some(v) => v.si.iter().map(|&x| Some((v.index, x))).collect(),
            None => vec![None],
        }
    }

    /// One configuration's row, with the momentum inflow when asked for.
    fn row(&self, at: Option<(usize, f64)>) -> Result<(ModesRow, Option<InflowTrim>), AnalysisError> {
        let info = self.model.info();
        let mut m = self.model.boxed_clone();
        if let Some((i, x)) = at {
            m.set_param_by_index(i, x);
        }
        let trim = match self.request.inflow {
            Inflow::AsSet => None,
            Inflow::Momentum => Some(momentum_inflow(m.as_mut(), &MomentumOptions::default(), &self.newton, &Default::default()).map_err(|e| match at {
                Some((i, x)) => AnalysisError::Failed(format!("{} = {x}: {e}", info.parameters[i].name)),
                None => AnalysisError::Failed(e.to_string()),
            })?),
        };
        let row = modes_row(m.as_ref(), at, &self.newton).map_err(|e| AnalysisError::Failed(e.to_string()))?;
        Ok((row, trim))
    }

    /// The refined chain's row at one configuration (its inflow and swept value as the coarse
    /// row's), extrapolated with the coarse row.
    fn extrapolate(&self, coarse: &ModesRow, at: Option<(usize, f64)>, trim: Option<&InflowTrim>) -> Result<Option<Extrapolated>, AnalysisError> {
        let Some(fine) = &self.fine else { return Ok(None) };
        let info = self.model.info();
        let mut m = fine.boxed_clone();
        if let Some((i, x)) = at {
            let j = crate::params::parameter_index(m.as_ref(), info.parameters[i].name).map_err(|e| AnalysisError::Failed(e.to_string()))?;
            m.set_param_by_index(j, x);
        }
        if let (Some(t), Some(k)) = (trim, info.roles.inflow) {
            let j = crate::params::parameter_index(m.as_ref(), info.parameters[k].name).map_err(|e| AnalysisError::Failed(e.to_string()))?;
            m.set_param_by_index(j, t.value);
        }
        let row = modes_row(m.as_ref(), at, &self.newton).map_err(|e| AnalysisError::Failed(format!("the refined chain: {e}")))?;
        let order = self.model.info().discretisation.map_or(2, |d| d.order);
        Ok(Some(crate::modal::richardson::extrapolate(coarse, &row, order)))
    }

    /// The modes of every configuration (the first failure fails the analysis: its message
    /// names the configuration).
    ///
    /// # Errors
    /// [`AnalysisError::Failed`], [`AnalysisError::Interrupted`].
    pub fn run(&self, cancel: Option<&AtomicBool>) -> Result<ModesOutput, AnalysisError> {
        let mut rows = Vec::new();
        let mut trims = Vec::new();
        let mut richardson = Vec::new();
        for at in self.configurations() {
            check_cancel(cancel)?;
            let (row, trim) = self.row(at)?;
            richardson.extend(self.extrapolate(&row, at, trim.as_ref())?);
            rows.push(row);
            trims.extend(trim);
        }
        Ok(ModesOutput { table: self.table(rows), trims, richardson })
    }

    fn table(&self, rows: Vec<ModesRow>) -> ModesTable {
        let info = self.model.info();
        ModesTable { info, parameter: self.values.as_ref().map(|v| info.parameters[v.index].name), rows }
    }
}

impl ShardedAnalysis for ModesAnalysis {
    type Request = ModesRequest;
    type Point = ModesRow;
    type Output = ModesTable;
    const KIND: &'static str = MODES_KIND;
    const POINTS: &'static str = "values";

    fn request(&self) -> &ModesRequest {
        &self.request
    }

    fn model(&self) -> &dyn Model {
        self.model.as_ref()
    }

    fn check_sharded(&self) -> Result<(), RequestError> {
        if self.values.is_none() {
            return Err(RequestError::new(Field::Shard, "shards split a sweep's values: give the parameter and its values"));
        }
        if self.request.richardson {
            return Err(RequestError::new(Field::Richardson, "the Richardson extrapolation is not sharded; run the sweep unsharded"));
        }
        if self.request.inflow == Inflow::Momentum {
            return Err(RequestError::new(Field::Inflow, "momentum inflow is not found in shards (each configuration's inflow is found in one process); run the sweep unsharded"));
        }
        Ok(())
    }

    fn parameter(&self) -> &str {
        self.values.as_ref().map_or("", |v| self.model.info().parameters[v.index].name)
    }

    fn point_count(&self) -> usize {
        self.configurations().len()
    }

    fn labels(&self) -> Vec<String> {
        match &self.values {
            Some(v) => v.si.iter().map(|&x| format!("{}={}", self.parameter(), v.display.text(x))).collect(),
            None => Vec::new(),
        }
    }

    fn fingerprint_inputs(&self) -> serde_json::Value {
        let (si, settings) = match &self.values {
            Some(v) => (v.si.as_slice(), serde_json::json!({ "parameter": v.index, "unit": v.display.unit })),
            None => (&[][..], serde_json::Value::Null),
        };
        analysis_inputs(MODES_KIND, self.model.as_ref(), si, settings)
    }

    fn compute(&self, indices: &[usize], cancel: Option<&AtomicBool>) -> Result<Vec<ModesRow>, AnalysisError> {
        let configurations = self.configurations();
        indices
            .iter()
            .map(|&i| {
                check_cancel(cancel)?;
                self.row(configurations[i]).map(|(row, _)| row)
            })
            .collect()
    }

    fn store(&self, point: &ModesRow) -> serde_json::Value {
        store_row(point)
    }

    fn restore(&self, stored: &serde_json::Value) -> Result<ModesRow, String> {
        restore_row(stored, self.model.info())
    }

    fn finish(&self, points: Vec<ModesRow>, _cancel: Option<&AtomicBool>) -> Result<ModesTable, AnalysisError> {
        Ok(self.table(points))
    }
}
