//! `blade merge OUT SHARD_DIR...`: joins the shards of a sweep (`blade sweep --shard K/N`) or of
//! an analysis (`blade stability`, `campbell`, `modes --param ... --shard K/N`) into exactly the
//! files one unsharded run writes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::anyhow;
use blade::output::OutputDir;
use blade::request::{CampbellAnalysis, ModesAnalysis, StabilityAnalysis, SweepRequest};
use blade::shard::{check_set, read_manifest, stored_request, Manifest, CAMPBELL_KIND, MODES_KIND, STABILITY_KIND};
use blade::sweep::{merge_shards, write_merged};
use blade_core::Registry;

use super::command_line;
use super::shard::{merge, merge_error};
use crate::error::{input, runtime, CliError};
use crate::stdio::warn;

/// Arguments of `blade merge`.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory: receives the files of the whole run.
    pub out: PathBuf,
    /// Every shard's output directory (each holds its `shard.json`), in any order.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
}

/// Runs `blade merge`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let mut shards = Vec::with_capacity(args.shards.len());
    for dir in &args.shards {
        let same = |a: &Path, b: &Path| matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y);
        if same(dir, &args.out) {
            return Err(input(anyhow!("OUT `{}` is also a shard directory; merge into a directory of its own", args.out.display())));
        }
        shards.push((dir.clone(), read_manifest(dir).map_err(|e| merge_error(e, &args.out))?));
    }
    let shards = check_set(shards).map_err(|e| merge_error(e, &args.out))?;
    match shards[0].1.kind.as_str() {
        STABILITY_KIND => merge::<StabilityAnalysis>(&shards, &args.out, registry),
        CAMPBELL_KIND => merge::<CampbellAnalysis>(&shards, &args.out, registry),
        MODES_KIND => merge::<ModesAnalysis>(&shards, &args.out, registry),
        _ => merge_sweep(&shards, &args.out, registry),
    }
}

fn merge_sweep(shards: &[(PathBuf, Manifest)], out: &Path, registry: &Registry) -> Result<String, CliError> {
    let sweep = stored_request::<SweepRequest>(shards, registry).map_err(|e| merge_error(e, out))?;
    let cancel = Some(crate::interrupt::install());
    // Everything is verified before the output directory is touched.
    let merged = merge_shards(&sweep, shards, cancel).map_err(|e| merge_error(e, out))?;
    let points = &merged.points;
    let dir = OutputDir::open(out, &command_line()).map_err(runtime)?;
    write_merged(&sweep, &merged, dir.path()).map_err(runtime)?;
    let mut s = String::new();
    let _ = writeln!(s, "{}: merged {} shards of the sweep of {} over {} values into {}", sweep.case.model.info().name, shards.len(), sweep.param(), points.len(), out.display());
    for (dir, m) in shards {
        let _ = writeln!(s, "  shard {}: {} ({} runs)", m.shard, dir.display(), m.points.len());
    }
    warn(&format!("wrote the runs and the sweep tables to {}", out.display()));
    Ok(s)
}
