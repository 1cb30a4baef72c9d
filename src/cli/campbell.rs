//! `blade campbell`: natural frequencies against rotor speed (the fan plot), the
//! per-rev lines and their crossings, as CSV, JSON, PNG and SVG.

use std::path::PathBuf;

use anyhow::anyhow;
use blade_core::Registry;

use super::{input, runtime, CliError};
use crate::modal::report::{campbell_text, write_campbell};
use crate::modal::{campbell, NewtonOptions};
use crate::output::OutputDir;

/// Arguments of `blade campbell`.
#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `blade models`).
    #[arg(long, default_value = "lag_flap")]
    pub model: String,
    /// Parameter override `name=value[unit]`, repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Rotor speeds FROM:TO:STEP (rad/s unless `--unit`), e.g. `0:120:2`.
    #[arg(long)]
    pub omega: String,
    /// Unit of `--omega`: `rad/s`, `rpm` or `Hz`.
    #[arg(long)]
    pub unit: Option<String>,
    /// Highest per-rev line (1 to 100).
    #[arg(long, default_value_t = 6, allow_negative_numbers = true)]
    pub per_rev: i64,
    /// Output directory.
    #[arg(long, default_value = "out/campbell")]
    pub out: PathBuf,
}

/// Runs `blade campbell`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let mut model = crate::params::model_by_name(registry, &args.model).map_err(input)?;
    crate::params::apply_overrides(model.as_mut(), &args.set).map_err(input)?;
    super::modes::refuse_rotor(model.as_ref())?;
    let omegas = crate::units::parse_range(&args.omega, args.unit.as_deref(), "rad/s").map_err(|e| input(anyhow!("--omega: {e}")))?;
    let per_rev = crate::modal::campbell::check(model.as_ref(), args.per_rev).map_err(input)?;
    let out = OutputDir::open(&args.out, &super::command_line()).map_err(runtime)?;
    let c = campbell(model.as_ref(), &omegas, per_rev, &NewtonOptions::default()).map_err(input)?;
    let info = model.info();
    write_campbell(&c, info, out.path()).map_err(runtime)?;
    let failed: Vec<f64> = c.points.iter().filter(|p| p.modes.is_err()).map(|p| p.omega).collect();
    if !failed.is_empty() {
        super::warn(&format!("warning: no equilibrium/modes at Omega = {failed:?} rad/s (left blank)"));
    }
    super::warn(&format!("wrote {}/campbell.csv, crossings.csv, campbell.json, campbell.png, campbell.svg", args.out.display()));
    Ok(campbell_text(&c, info))
}
