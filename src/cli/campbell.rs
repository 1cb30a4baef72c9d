//! `blade campbell`: natural frequencies against rotor speed (the fan plot), the
//! per-rev lines and their crossings, as CSV, JSON, PNG and SVG.

use std::path::{Path, PathBuf};

use anyhow::anyhow;
use blade_core::Registry;

use super::{input, runtime, CliError};
use crate::modal::report::{campbell_text, write_campbell};
use crate::modal::campbell::{campbell_points, finish, restore, store};
use crate::modal::{Campbell, NewtonOptions};
use crate::shard::{analysis_inputs, analysis_manifest, AnalysisRun, fingerprint_of, gather, write_manifest, Manifest, Shard, CAMPBELL_KIND};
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
    /// Analyse only shard K of N of the speeds (`i mod N = K`, from 0) and write `shard.json`
    /// instead of the files; `blade merge` joins the shards.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
}

/// Runs `blade campbell`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let p = prepare(&args, registry)?;
    let out = OutputDir::open(&args.out, &super::command_line()).map_err(runtime)?;
    if let Some(shard) = args.shard {
        let selected: Vec<f64> = shard.select(p.omegas.len()).into_iter().map(|i| p.omegas[i]).collect();
        let points = campbell_points(p.model.as_ref(), &selected, &NewtonOptions::default()).map_err(input)?;
        let labels: Vec<String> = p.omegas.iter().map(|w| format!("Omega={w}")).collect();
        let manifest = analysis_manifest(AnalysisRun { kind: CAMPBELL_KIND, parameter: "Omega", labels: &labels, fingerprint: p.fingerprint(), arguments: super::stored_arguments("campbell") }, shard, p.model.as_ref(), points.iter().map(store).collect());
        write_manifest(&manifest, out.path()).map_err(runtime)?;
        super::warn(&format!("wrote shard {shard} ({} of {} speeds, {}) to {}; join the shards with `blade merge OUT SHARD_DIR...`", selected.len(), p.omegas.len(), crate::shard::MANIFEST, args.out.display()));
        return Ok(format!("{}: shard {shard} of the Campbell diagram over {} speeds: {} speeds\n", p.model.info().name, p.omegas.len(), selected.len()));
    }
    let c = finish(campbell_points(p.model.as_ref(), &p.omegas, &NewtonOptions::default()).map_err(input)?, p.per_rev);
    report(&c, p.model.info(), out.path(), &args.out)
}

/// A checked `blade campbell` request.
pub(super) struct Prepared {
    model: Box<dyn blade_core::Model>,
    omegas: Vec<f64>,
    per_rev: u32,
}

impl Prepared {
    fn fingerprint(&self) -> String {
        fingerprint_of(&analysis_inputs(CAMPBELL_KIND, self.model.as_ref(), &self.omegas, serde_json::json!({ "per_rev": self.per_rev })))
    }
}

/// Parses and checks the arguments (before anything is computed or written).
fn prepare(args: &Args, registry: &Registry) -> Result<Prepared, CliError> {
    let mut model = crate::params::model_by_name(registry, &args.model).map_err(input)?;
    crate::params::apply_overrides(model.as_mut(), &args.set).map_err(input)?;
    super::modes::refuse_rotor(model.as_ref())?;
    let omegas = crate::units::parse_range(&args.omega, args.unit.as_deref(), "rad/s").map_err(|e| input(anyhow!("--omega: {e}")))?;
    let per_rev = crate::modal::campbell::check(model.as_ref(), args.per_rev).map_err(input)?;
    if omegas.len() < 2 || omegas.iter().any(|w| !w.is_finite()) {
        return Err(input(crate::modal::CampbellError::TooFewSpeeds));
    }
    Ok(Prepared { model, omegas, per_rev })
}

/// Writes the files of a diagram and returns what the command prints.
fn report(c: &Campbell, info: &'static blade_core::ModelInfo, dir: &Path, shown: &Path) -> Result<String, CliError> {
    write_campbell(c, info, dir).map_err(runtime)?;
    let failed: Vec<f64> = c.points.iter().filter(|p| p.modes.is_err()).map(|p| p.omega).collect();
    if !failed.is_empty() {
        super::warn(&format!("warning: no equilibrium/modes at Omega = {failed:?} rad/s (left blank)"));
    }
    super::warn(&format!("wrote {}/campbell.csv, crossings.csv, campbell.json, campbell.png, campbell.svg", shown.display()));
    Ok(campbell_text(c, info))
}

/// `blade merge` of Campbell shards: the points read back, tracked and crossed with the per-rev
/// lines as the unsharded run does; the files of one unsharded run.
pub(super) fn merge(shards: &[(PathBuf, Manifest)], out: &Path, registry: &Registry) -> Result<String, CliError> {
    #[derive(clap::Parser)]
    #[command(name = "blade campbell", no_binary_name = true)]
    struct Stored {
        #[command(flatten)]
        args: Args,
    }
    let (dir, manifest) = &shards[0];
    let stored = <Stored as clap::Parser>::try_parse_from(&manifest.arguments).map_err(|e| input(anyhow!("{}: the stored arguments `{}` do not parse: {}", dir.display(), manifest.arguments.join(" "), e.render().to_string().trim())))?;
    let p = prepare(&stored.args, registry)?;
    super::merge::check_build(shards, p.model.as_ref(), &p.fingerprint())?;
    let info = p.model.info();
    let points = gather(shards).map_err(input)?.iter().map(|v| restore(v, info)).collect::<Result<Vec<_>, String>>().map_err(|e| input(anyhow!("{}: {e}", dir.display())))?;
    let c = finish(points, p.per_rev);
    let od = OutputDir::open(out, &super::command_line()).map_err(runtime)?;
    report(&c, info, od.path(), out)
}
