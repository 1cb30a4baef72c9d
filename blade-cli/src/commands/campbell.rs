//! `blade campbell`: natural frequencies against rotor speed (the fan plot), the
//! per-rev lines and their crossings, as CSV, JSON, PNG and SVG.

use std::path::{Path, PathBuf};

use blade::modal::report::{campbell_text, write_campbell};
use blade::modal::Campbell;
use blade::request::{CampbellAnalysis, CampbellRequest, Request};
use blade::shard::Shard;
use blade_core::Registry;

use super::shard::Report;
use super::{ModelArgs, SpeedArgs};
use crate::error::{runtime, CliError};
use crate::stdio::warn;

/// Arguments of `blade campbell`.
#[derive(clap::Args)]
pub struct Args {
    /// The model (any model with a rotor-speed parameter that is not a rotor).
    #[command(flatten)]
    pub model: ModelArgs,
    /// The rotor speeds (at least two).
    #[command(flatten)]
    pub speeds: SpeedArgs,
    /// Highest per-rev line (1 to 100).
    #[arg(long, default_value_t = CampbellRequest::DEFAULT_PER_REV, allow_negative_numbers = true)]
    pub per_rev: i64,
    /// Output directory.
    #[arg(long, default_value = "out/campbell")]
    pub out: PathBuf,
    /// Analyse only shard K of N of the speeds (`i mod N = K`, from 0) and write `shard.json`
    /// instead of the files; `blade merge` joins the shards.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
}

/// Runs `blade campbell`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let request = CampbellRequest { model: args.model.spec(CampbellRequest::DEFAULT_MODEL), speeds: args.speeds.speeds(), per_rev: args.per_rev };
    let analysis = request.validate(registry)?;
    super::shard::run(&analysis, args.shard, &args.out)
}

impl Report for CampbellAnalysis {
    const TITLE: &'static str = "Campbell diagram";

    fn report(&self, c: &Campbell, dir: &Path, shown: &Path) -> Result<String, CliError> {
        let info = self.model().info();
        write_campbell(c, info, dir).map_err(runtime)?;
        let failed: Vec<f64> = c.points.iter().filter(|p| p.modes.is_err()).map(|p| p.omega).collect();
        if !failed.is_empty() {
            warn(&format!("warning: no equilibrium/modes at Omega = {failed:?} rad/s (left blank)"));
        }
        warn(&format!("wrote {}/campbell.csv, crossings.csv, campbell.json, campbell.png, campbell.svg", shown.display()));
        Ok(campbell_text(c, info))
    }
}
