//! `blade loads`: the forces and moments a rotor puts on its held hub along its steady state
//! (hover equilibrium or forward-flight orbit): time histories over one revolution and harmonics,
//! as text, CSV, JSON, PNG and SVG.

use std::path::PathBuf;

use blade::output::{OutputDir, StagedSet};
use blade::request::{LoadsRequest, Request};
use blade::stability::inflow::Inflow;
use blade::stability::loads::{loads_text, stage_loads};
use blade_core::{Model, Registry};

use super::{command_line, ModelArgs};
use crate::error::{analysis, runtime, CliError};
use crate::stdio::warn;

/// Arguments of `blade loads`.
#[derive(clap::Args)]
pub struct Args {
    /// The model (`--set mu=0.2 --set theta_1s=-0.05`); a rotor's hub is held unless `--hold`
    /// names the coordinates whose reactions are the loads.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Harmonics per load (per rev, 1 to 60).
    #[arg(long, default_value_t = LoadsRequest::DEFAULT_HARMONICS, allow_negative_numbers = true)]
    pub harmonics: i64,
    /// `as-set` or `momentum` (found by momentum theory first).
    #[arg(long, default_value_t)]
    pub inflow: Inflow,
    /// Output directory.
    #[arg(long, default_value = "out/loads")]
    pub out: PathBuf,
}

/// Runs `blade loads`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let request = LoadsRequest { model: args.model.spec(LoadsRequest::DEFAULT_MODEL), harmonics: args.harmonics, inflow: args.inflow };
    let validated = request.validate(registry)?;
    let out = OutputDir::open(&args.out, &command_line()).map_err(runtime)?;
    let loads = validated.run(Some(crate::interrupt::install())).map_err(|e| analysis(e, &args.out))?;
    let name = validated.model().info().name;
    let mut set = StagedSet::new();
    stage_loads(&loads, name, out.path(), &mut set).map_err(runtime)?;
    set.commit().map_err(runtime)?;
    warn(&format!("wrote {}/loads.csv, loads_harmonics.csv, loads.json, hub_forces.png/.svg, hub_moments.png/.svg", args.out.display()));
    Ok(loads_text(&loads, name))
}
