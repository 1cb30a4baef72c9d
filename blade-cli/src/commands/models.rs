//! `blade models`: what models exist, their coordinates, parameters, how their
//! equations were formed and their tree of bodies and joints.

use std::fmt::Write as _;

use blade_core::{ModelInfo, Registry};

use blade::output::format_float;

use crate::error::CliError;

/// Arguments of `blade models`.
#[derive(clap::Args)]
pub struct Args {
    /// Show only this model.
    pub model: Option<String>,
}

/// The table of models.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let infos: Vec<&'static ModelInfo> = match &args.model {
        Some(name) => vec![registry.model(name).map_err(crate::error::input)?.info()],
        None => registry.infos().collect(),
    };
    Ok(describe(&infos))
}

/// The text `blade models` prints for these models.
pub fn describe(infos: &[&'static ModelInfo]) -> String {
    let mut s = String::new();
    for info in infos {
        let _ = writeln!(s, "{} - {}", info.name, info.summary);
        let _ = writeln!(s, "  coordinates:");
        for c in info.coordinates {
            let _ = writeln!(s, "    {:<8} [{}] {}{}", c.name, c.unit, c.label, if c.forcible { " (forcible)" } else { "" });
        }
        let _ = writeln!(s, "  parameters:");
        for (i, p) in info.parameters.iter().enumerate() {
            let role = if info.roles.rotor_speed == Some(i) { " (rotor speed)" } else { "" };
            let _ = writeln!(s, "    {:<8} = {:<10} [{}] {}{role}", p.name, format_float(p.default), p.unit, p.meaning);
        }
        let form = match (info.derivation, info.joints.is_empty()) {
            (blade_core::Derivation::Recursive, _) => "recursive (kinematics, composite inertias and Newton-Euler over the tree)",
            (blade_core::Derivation::Closed, true) => "closed form (Lagrange's equations of the explicit points)",
            (blade_core::Derivation::Closed, false) => "closed form (Lagrange's equations of the chain in compound angles)",
            (blade_core::Derivation::Interpreted, _) => "interpreted (the description evaluated numerically, not derived)",
        };
        let _ = writeln!(s, "  equations: {form}");
        if !info.joints.is_empty() {
            let _ = writeln!(s, "  tree ({} bodies, {} joints; parent -> child):", info.bodies.len(), info.joints.len());
            let width = info.joints.iter().map(|j| j.name.len()).max().unwrap_or(0);
            let link = info.joints.iter().map(|j| j.parent.len() + j.child.len()).max().unwrap_or(0) + 4;
            for (j, b) in info.joints.iter().zip(info.bodies) {
                let motion = if j.motion.is_empty() { String::new() } else { format!(", {}", j.motion) };
                let axis = if j.axis.is_empty() { String::new() } else { format!(" {}", j.axis) };
                let pair = format!("{} -> {}", j.parent, j.child);
                let _ = writeln!(s, "    {:<width$}  {pair:<link$}  {}{axis}{motion}; {} is a {}", j.name, j.kind, b.name, b.kind);
            }
        }
        let _ = writeln!(s);
    }
    s
}
