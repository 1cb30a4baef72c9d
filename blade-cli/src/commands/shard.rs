//! The command line of every sharded analysis, written once: `--shard K/N` computes one shard
//! and writes its manifest; `blade merge` joins the shards into the files of the unsharded run.
//! A sharded command implements [`Report`] (what it writes and prints) on the library's
//! [`ShardedAnalysis`].

use std::path::{Path, PathBuf};

use blade::output::OutputDir;
use blade::shard::{shard_manifest, write_manifest, Manifest, MergeError, Shard, ShardedAnalysis, MANIFEST};
use blade_core::Registry;

use super::command_line;
use crate::error::{analysis, input, runtime, CliError};
use crate::stdio::warn;

/// What a sharded command writes and prints.
pub trait Report: ShardedAnalysis {
    /// What the run is, in the shard's message (`stability sweep`).
    const TITLE: &'static str;

    /// `n` points, in words (`40 speeds`, `3 values of gamma`).
    fn count(&self, n: usize) -> String {
        format!("{n} {}", Self::POINTS)
    }

    /// Writes the files of a finished result into `dir` (shown as `shown`) and returns what the
    /// command prints.
    ///
    /// # Errors
    /// [`CliError::Runtime`] when a file cannot be written.
    fn report(&self, output: &Self::Output, dir: &Path, shown: &Path) -> Result<String, CliError>;
}

/// The run of a sharded command into `out` (opened first, so that a locked directory is refused
/// before anything is computed): one shard, or the whole analysis.
pub fn run<A: Report>(analysis: &A, shard: Option<Shard>, out: &Path) -> Result<String, CliError> {
    if shard.is_some() {
        analysis.check_sharded()?;
    }
    let dir = OutputDir::open(out, &command_line()).map_err(runtime)?;
    let cancel = Some(crate::interrupt::install());
    let Some(shard) = shard else {
        let output = analysis.run_all(cancel).map_err(|e| crate::error::analysis(e, out))?;
        return analysis.report(&output, dir.path(), out);
    };
    let manifest = shard_manifest(analysis, shard, cancel).map_err(|e| crate::error::analysis(e, out))?;
    write_manifest(&manifest, dir.path()).map_err(runtime)?;
    let (held, total) = (manifest.points.len(), manifest.total_points);
    let points = A::POINTS;
    warn(&format!("wrote shard {shard} ({held} of {total} {points}, {MANIFEST}) to {}; join the shards with `blade merge OUT SHARD_DIR...`", out.display()));
    Ok(format!("{}: shard {shard} of the {} over {}: {held} {points}\n", manifest.model, A::TITLE, analysis.count(total)))
}

/// `blade merge` of a sharded analysis: the shards joined into the files of one unsharded run.
pub fn merge<A: Report>(shards: &[(PathBuf, Manifest)], out: &Path, registry: &Registry) -> Result<String, CliError> {
    let cancel = Some(crate::interrupt::install());
    let (a, output) = blade::shard::merge::<A>(shards, registry, cancel).map_err(|e| merge_error(e, out))?;
    let dir = OutputDir::open(out, &command_line()).map_err(runtime)?;
    a.report(&output, dir.path(), out)
}

/// A merge error in the words of the command line: unreadable or mismatched shards are the
/// user's input; a failed write, a failed or interrupted analysis are not.
pub fn merge_error(e: MergeError, out: &Path) -> CliError {
    match e {
        MergeError::Output(e) => runtime(e),
        MergeError::Read { error: blade::run::RunError::Interrupted, .. } => CliError::Interrupted(anyhow::anyhow!("interrupted while reading the shards; nothing was written")),
        MergeError::Analysis(e) => analysis(e, out),
        e => input(e),
    }
}
