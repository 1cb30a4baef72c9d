//! Parameters by name: finding a model's parameter (with the nearest name when there is none),
//! and a model's description as data.

use blade_core::{closest, Model, ModelInfo};

/// A problem with a parameter name or an override.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// An override without `=`.
    #[error("`{0}` is not an override; write `name=value`, e.g. `kb=2900` or `gamma=-45deg`")]
    NotAnOverride(String),
    /// Unknown parameter name.
    #[error("model `{model}` has no parameter `{name}`{}; its parameters: {}", blade_schema::did_you_mean(*.suggestion), .known.join(", "))]
    UnknownParameter {
        /// Model.
        model: &'static str,
        /// The name asked for.
        name: String,
        /// Closest parameter name.
        suggestion: Option<&'static str>,
        /// Every parameter name.
        known: Vec<&'static str>,
    },
}

/// The index of a parameter by name, or the error naming the closest one.
pub fn parameter_index(model: &dyn Model, name: &str) -> Result<usize, ParamError> {
    let info = model.info();
    info.parameter_index(name).ok_or_else(|| ParamError::UnknownParameter {
        model: info.name,
        name: name.to_owned(),
        suggestion: closest(name, info.parameters.iter().map(|p| p.name)),
        known: info.parameters.iter().map(|p| p.name).collect(),
    })
}

/// A model's description as data (what the Python package's `blade.models()` and
/// `Model.info` return): name, summary, coordinates, parameters with their defaults (and
/// `values`, the current values, when given), the rotor-speed role and whether it is a rotor.
pub fn describe(info: &ModelInfo, values: Option<&[f64]>) -> serde_json::Value {
    let parameters: Vec<serde_json::Value> = info
        .parameters
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut v = serde_json::json!({ "name": p.name, "default": p.default, "unit": p.unit, "meaning": p.meaning });
            if let Some(values) = values {
                v["value"] = serde_json::json!(values[i]);
            }
            v
        })
        .collect();
    serde_json::json!({
        "name": info.name,
        "summary": info.summary,
        "dof": info.dof(),
        "coordinates": info.coordinates.iter().map(|c| serde_json::json!({ "name": c.name, "label": c.label, "unit": c.unit, "forcible": c.forcible })).collect::<Vec<_>>(),
        "parameters": parameters,
        "rotor_speed": info.rotor_speed().map(|p| p.name),
        "rotor": info.rotor.is_some(),
    })
}
