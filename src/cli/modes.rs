//! `blade modes`: natural modes at the steady equilibrium, for one configuration
//! or a sweep of any parameter.

use std::path::PathBuf;

use blade_core::Registry;

use super::{input, runtime, CliError};
use crate::modal::report::{modes_table, modes_text, write_modes};
use crate::modal::NewtonOptions;
use crate::output::OutputDir;
use crate::sweep::SweepValues;

/// Arguments of `blade modes`.
#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `blade models`).
    #[arg(long, default_value = "lag_flap")]
    pub model: String,
    /// Parameter override `name=value[unit]`, repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Sweep this parameter...
    #[arg(long, requires = "values")]
    pub param: Option<String>,
    /// ...over these comma-separated values (e.g. `--values=-45,0,45 --unit deg`).
    #[arg(long, requires = "param", allow_hyphen_values = true)]
    pub values: Option<String>,
    /// Unit of `--values` entries written without one.
    #[arg(long)]
    pub unit: Option<String>,
    /// Also write `modes.csv` and `modes.json` into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `blade modes`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let mut model = crate::params::model_by_name(registry, &args.model).map_err(input)?;
    crate::params::apply_overrides(model.as_mut(), &args.set).map_err(input)?;
    refuse_rotor(model.as_ref())?;
    let values = match (&args.param, &args.values) {
        (Some(p), Some(v)) => Some(SweepValues::parse(model.as_ref(), p, v, args.unit.as_deref()).map_err(input)?),
        _ => None,
    };
    let dir = match &args.out {
        Some(d) => Some(OutputDir::open(d, &super::command_line()).map_err(runtime)?),
        None => None,
    };
    let table = modes_table(model.as_ref(), values.as_ref().map(|v| (v.index, v.si.as_slice())), &NewtonOptions::default()).map_err(runtime)?;
    if let Some(dir) = &dir {
        write_modes(&table, dir.path()).map_err(runtime)?;
        super::warn(&format!("wrote {}/modes.csv and modes.json", dir.path().display()));
    }
    Ok(modes_text(&table))
}

/// `blade modes` and `blade campbell` analyse one frozen instant: a rotor's equations are periodic.
pub(super) fn refuse_rotor(model: &dyn blade_core::Model) -> Result<(), CliError> {
    if model.info().rotor.is_some() {
        return Err(input(crate::modal::ModalError::Periodic { model: model.info().name.to_owned() }));
    }
    Ok(())
}
