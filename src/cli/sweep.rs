//! `blade sweep`: one run per value of a parameter, in parallel, with the
//! spectral peaks and modal frequencies across the values.

use blade_core::Fixed;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::anyhow;
use blade_core::Registry;

use super::simulate::RunArgs;
use super::{input, runtime, warn, CliError};
use crate::batch::{BatchDir, BatchError};
use crate::output::OutputDir;
use crate::run::{RunOptions, RunStatus};
use crate::case::Case;
use crate::shard::Shard;
use crate::sweep::{run_sweep, write_shard_manifest, write_summary, Sweep, SweepValues};

/// Arguments of `blade sweep`.
#[derive(clap::Args)]
pub struct Args {
    /// The parameter to sweep (see `blade models`).
    #[arg(long)]
    pub param: String,
    /// Comma-separated values (e.g. `--values=-45,0,45 --unit deg`, or `-45deg, 0.1 rad`).
    #[arg(long, allow_hyphen_values = true)]
    pub values: String,
    /// Unit of `--values` entries written without one, and of the swept value in the outputs
    /// (default: the parameter's SI unit).
    #[arg(long)]
    pub unit: Option<String>,
    #[command(flatten)]
    pub run: RunArgs,
    /// Output directory.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Reuse the runs already complete in the output directory (from an interrupted or earlier
    /// sweep of the same inputs; their files are verified) and compute only the missing ones.
    #[arg(long)]
    pub resume: bool,
    /// Compute only shard K of N (the values `i` with `i mod N = K`, from 0) and write its runs
    /// and `shard.json` instead of the sweep tables; `blade merge` joins the shards.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
}

/// The case, run options and values of a sweep's arguments, validated (before anything is run
/// or written); shared by `blade sweep` and `blade merge`.
pub(super) fn prepare(args: &Args, registry: &Registry) -> Result<(Case, RunOptions, SweepValues), CliError> {
    let case = args.run.case(registry)?;
    let options = RunOptions::full(args.run.plots(&case)?);
    let values = SweepValues::parse(case.model.as_ref(), &args.param, &args.values, args.unit.as_deref()).map_err(input)?;
    crate::case::check_memory(&case).map_err(|m| input(anyhow!("--samples: {m}")))?;
    Ok((case, options, values))
}

/// Runs `blade sweep`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    // Everything is validated before anything is run or written.
    let (case, options, values) = prepare(&args, registry)?;
    let sweep = Sweep { case: &case, param_index: values.index, values: &values.si, display: &values.display, options: &options };
    let shard = args.shard.unwrap_or(Shard::WHOLE);
    let names: Vec<String> = {
        let all = sweep.dir_names();
        shard.select(all.len()).into_iter().map(|i| all[i].clone()).collect()
    };

    let out = OutputDir::open(&args.out, &super::command_line()).map_err(runtime)?;
    crate::interrupt::install();

    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(names.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs, {elapsed}") {
            b.set_style(style.progress_chars("=> "));
        }
        b.set_prefix(format!("sweep {}", args.param));
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let files = BatchDir { dir: out.path(), resume: args.resume };
    let outcome = run_sweep(&sweep, shard, files, Some(crate::interrupt::flag()), &|| bar.inc(1));
    bar.finish_and_clear();
    let outcome = match outcome {
        Ok(o) => o,
        Err(BatchError::Interrupted { complete, missing }) => {
            let list = |ks: &[String]| if ks.is_empty() { "none".to_owned() } else { ks.join(", ") };
            return Err(CliError::Interrupted(anyhow!(
                "interrupted: {} of {} runs complete and kept in {} ({}); missing: {}; the sweep tables (or the shard manifest) were not written. \
                 Run the same command with --resume to compute only the missing runs",
                complete.len(),
                names.len(),
                args.out.display(),
                list(&complete),
                list(&missing)
            )));
        }
        // A run that cannot start (the excitation or the solver settings do not fit the case) is an input error.
        Err(e @ BatchError::Run { .. }) => return Err(input(e)),
        Err(e @ BatchError::Output(_)) => return Err(runtime(e)),
    };
    for (name, why) in &outcome.recomputed {
        warn(&format!("warning: {name}: recomputed, not reused: {why}"));
    }
    let points = outcome.points;
    let reused = points.iter().filter(|p| p.reused).count();
    let tables = match args.shard {
        None => write_summary(&sweep, &points, out.path()).map_err(runtime)?,
        Some(shard) => vec![write_shard_manifest(&sweep, shard, super::stored_arguments("sweep"), out.path()).map_err(runtime)?],
    };
    let info = case.model.info();
    let mut s = String::new();
    match args.shard {
        None => {
            let _ = writeln!(s, "{}: sweep of {} over {} values", info.name, args.param, points.len());
        }
        Some(shard) => {
            let _ = writeln!(s, "{}: shard {shard} of the sweep of {} over {} values: {} values", info.name, args.param, values.si.len(), points.len());
        }
    }
    if args.resume {
        let _ = writeln!(s, "  {reused} runs reused from {}, {} computed", args.out.display(), points.len() - reused);
    }
    let mut partial = Vec::new();
    for (p, name) in points.iter().zip(&names) {
        let peaks: Vec<String> = p
            .result
            .analyses
            .iter()
            .map(|a| format!("{} {}", a.coordinate, a.peaks.iter().max_by(|x, y| x.magnitude.total_cmp(&y.magnitude)).map_or("-".into(), |pk| format!("{} Hz", Fixed(pk.frequency_hz, 3)))))
            .collect();
        let status = match &p.result.status {
            RunStatus::Complete => "complete".to_owned(),
            RunStatus::Partial(e) => {
                partial.push(format!("{name}: {e}"));
                "partial".to_owned()
            }
        };
        let _ = writeln!(s, "  {name}: {status}, {} rhs evaluations; strongest peaks: {}", p.result.solution.stats.rhs_evals, peaks.join(", "));
    }
    for (p, name) in points.iter().zip(&names) {
        if let Some(a) = crate::run::sampling_advice(&p.result, p.case.time.end - p.case.time.start) {
            warn(&format!("warning: {name}: {a}"));
        }
    }
    match args.shard {
        None => warn(&format!("wrote the sweep tables ({} files) to {}", tables.len(), args.out.display())),
        Some(shard) => warn(&format!("wrote shard {shard} ({} runs and {}) to {}; join the shards with `blade merge OUT SHARD_DIR...`", points.len(), crate::shard::MANIFEST, args.out.display())),
    }
    if partial.is_empty() {
        Ok(s)
    } else {
        super::print(&s)?;
        Err(runtime(anyhow!(
            "{} of {} runs stopped early (their partial results were written to {}): {}",
            partial.len(),
            points.len(),
            args.out.display(),
            partial.join("; ")
        )))
    }
}
