//! `blade merge OUT SHARD_DIR...`: joins the shards of a sweep (`blade sweep --shard K/N`) or of
//! an analysis (`blade stability`, `campbell`, `modes --param ... --shard K/N`) into exactly the
//! files one unsharded run writes.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::anyhow;
use blade_core::Registry;
use clap::Parser;

use super::{input, runtime, warn, CliError};
use crate::output::OutputDir;
use crate::shard::{check_set, read_manifest, Manifest, MergeError};
use crate::sweep::{merge_shards, write_merged, Sweep};

/// Arguments of `blade merge`.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory: receives the runs and the sweep tables of the whole sweep.
    pub out: PathBuf,
    /// Every shard's output directory (each holds its `shard.json`), in any order.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
}

/// A shard's stored sweep arguments, parsed as `blade sweep` parses its own.
#[derive(Parser)]
#[command(name = "blade sweep", no_binary_name = true)]
struct Stored {
    #[command(flatten)]
    sweep: super::sweep::Args,
}

fn merge_error(e: MergeError) -> CliError {
    match e {
        MergeError::Output(e) => runtime(e),
        MergeError::Read { error: crate::run::RunError::Interrupted, .. } => CliError::Interrupted(anyhow!("interrupted while reading the shards; nothing was written")),
        e => input(e),
    }
}

/// Runs `blade merge`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let mut shards = Vec::with_capacity(args.shards.len());
    for dir in &args.shards {
        let same = |a: &std::path::Path, b: &std::path::Path| matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y);
        if same(dir, &args.out) {
            return Err(input(anyhow!("OUT `{}` is also a shard directory; merge into a directory of its own", args.out.display())));
        }
        shards.push((dir.clone(), read_manifest(dir).map_err(merge_error)?));
    }
    let shards = check_set(shards).map_err(merge_error)?;
    crate::interrupt::install();
    match shards[0].1.kind.as_str() {
        crate::shard::STABILITY_KIND => super::stability::merge(&shards, &args.out, registry),
        crate::shard::CAMPBELL_KIND => super::campbell::merge(&shards, &args.out, registry),
        crate::shard::MODES_KIND => super::modes::merge(&shards, &args.out, registry),
        _ => merge_sweep(&shards, &args, registry),
    }
}

/// Refuses shards computed by another build than this one, or whose inputs are not those their
/// stored arguments give now (`fingerprint`, computed from them).
pub(super) fn check_build(shards: &[(PathBuf, Manifest)], model: &dyn blade_core::Model, fingerprint: &str) -> Result<(), CliError> {
    crate::shard::check_build(shards, &crate::shard::Build::of(model), fingerprint).map_err(merge_error)
}

fn merge_sweep(shards: &[(PathBuf, Manifest)], args: &Args, registry: &Registry) -> Result<String, CliError> {
    let manifest = &shards[0].1;
    let stored = Stored::try_parse_from(&manifest.arguments).map_err(|e| input(anyhow!("{}: the stored sweep arguments `{}` do not parse: {}", shards[0].0.display(), manifest.arguments.join(" "), e.render().to_string().trim())))?;
    let (case, options, values) = super::sweep::prepare(&stored.sweep, registry).map_err(|e| match e {
        CliError::Input(err) => input(anyhow!("{}: the shards' sweep `{}`: {err:#}", shards[0].0.display(), manifest.arguments.join(" "))),
        other => other,
    })?;
    let sweep = Sweep { case: &case, param_index: values.index, values: &values.si, display: &values.display, options: &options };
    // Everything is verified before the output directory is touched.
    let merged = merge_shards(&sweep, shards, Some(crate::interrupt::flag())).map_err(merge_error)?;
    let points = &merged.points;
    let out = OutputDir::open(&args.out, &super::command_line()).map_err(runtime)?;
    write_merged(&sweep, &merged, out.path()).map_err(runtime)?;
    let mut s = String::new();
    let _ = writeln!(s, "{}: merged {} shards of the sweep of {} over {} values into {}", case.model.info().name, shards.len(), sweep.param(), points.len(), args.out.display());
    for (dir, m) in shards {
        let _ = writeln!(s, "  shard {}: {} ({} runs)", m.shard, dir.display(), m.points.len());
    }
    warn(&format!("wrote the runs and the sweep tables to {}", args.out.display()));
    Ok(s)
}
