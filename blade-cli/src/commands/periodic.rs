//! `blade periodic`: the periodic response of a model whose loads vary with the blade azimuth
//! (forward flight, cyclic pitch) and its Floquet stability, for one configuration or against any
//! parameter, as text, CSV, JSON, PNG and SVG.

use std::path::PathBuf;

use blade::output::OutputDir;
use blade::request::{PeriodicRequest, Request};
use blade::stability::inflow::Inflow;
use blade::stability::periodic::{response_text, write_response};
use blade_core::Registry;

use super::modes::SweepArgs;
use super::{command_line, ModelArgs};
use crate::error::{analysis, runtime, CliError};
use crate::stdio::warn;

/// Arguments of `blade periodic`.
#[derive(clap::Args)]
pub struct Args {
    /// The model: any model with a rotor-speed parameter (`--set mu=0.3`).
    #[command(flatten)]
    pub model: ModelArgs,
    /// A parameter swept over values (e.g. `--param mu --values 0,0.1,0.2,0.3`).
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Harmonics of the response reported per coordinate (1 to 16).
    #[arg(long, default_value_t = PeriodicRequest::DEFAULT_HARMONICS, allow_negative_numbers = true)]
    pub harmonics: i64,
    /// `as-set` (the inflow parameter as given) or `momentum` (found by momentum theory at each
    /// operating point; the model needs `[aerodynamics.momentum]`).
    #[arg(long, default_value_t)]
    pub inflow: Inflow,
    /// Output directory.
    #[arg(long, default_value = "out/periodic")]
    pub out: PathBuf,
}

/// Runs `blade periodic`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let request = PeriodicRequest { model: args.model.spec(PeriodicRequest::DEFAULT_MODEL), sweep: args.sweep.sweep(), harmonics: args.harmonics, inflow: args.inflow };
    let periodic = request.validate(registry)?;
    let out = OutputDir::open(&args.out, &command_line()).map_err(runtime)?;
    let r = periodic.run(Some(crate::interrupt::install())).map_err(|e| analysis(e, &args.out))?;
    let info = periodic.model().info();
    let columns = match (r.parameter, &r.shown) {
        (Some(p), Some((unit, shown))) => Some((p, unit.as_str(), shown.as_slice())),
        _ => None,
    };
    write_response(&r.points, columns, info, r.harmonics, out.path()).map_err(runtime)?;
    for e in r.points.iter().filter_map(|p| p.as_ref().err()) {
        warn(&format!("warning: {e} (left blank)"));
    }
    let plots = if r.parameter.is_some() { ", harmonics.png, harmonics.svg, real_part.png, real_part.svg" } else { "" };
    warn(&format!("wrote {}/periodic.csv, periodic.json{plots}", args.out.display()));
    Ok(response_text(&r.points, info, r.parameter, r.harmonics))
}
