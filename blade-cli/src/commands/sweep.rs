//! `blade sweep`: one run per value of a parameter, in parallel, with the
//! spectral peaks and modal frequencies across the values.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::anyhow;
use blade::batch::{BatchDir, BatchError};
use blade::output::OutputDir;
use blade::request::{ParamSweep, Request, SweepRequest, Values};
use blade::run::RunStatus;
use blade::shard::Shard;
use blade::sweep::{run_sweep, write_shard_manifest, write_summary};
use blade_core::{Fixed, Registry};

use super::command_line;
use super::simulate::RunArgs;
use crate::error::{input, runtime, CliError};
use crate::stdio::{print, warn};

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

impl Args {
    /// The request these arguments make.
    pub fn request(&self) -> SweepRequest {
        SweepRequest { run: self.run.request(), sweep: ParamSweep { param: self.param.clone(), values: Values::Text { text: self.values.clone(), unit: self.unit.clone() } } }
    }
}

/// A progress bar on a terminal (hidden otherwise), one step per run.
fn progress(len: usize, what: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs, {elapsed}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(what.to_owned());
    bar
}

/// Runs `blade sweep`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    // Everything is validated before anything is run or written.
    let request = args.request();
    let sweep = request.validate(registry)?;
    let shard = args.shard.unwrap_or(Shard::WHOLE);
    let names: Vec<String> = {
        let all = sweep.dir_names();
        shard.select(all.len()).into_iter().map(|i| all[i].clone()).collect()
    };

    let out = OutputDir::open(&args.out, &command_line()).map_err(runtime)?;
    let cancel = crate::interrupt::install();
    let bar = progress(names.len(), &format!("sweep {}", args.param));
    let files = BatchDir { dir: out.path(), resume: args.resume };
    let outcome = run_sweep(&sweep, shard, files, Some(cancel), &|| bar.inc(1));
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
        Some(shard) => {
            let stored = serde_json::to_value(request.for_manifest()).map_err(runtime)?;
            vec![write_shard_manifest(&sweep, shard, stored, out.path()).map_err(runtime)?]
        }
    };
    let info = sweep.case.model.info();
    let mut s = String::new();
    match args.shard {
        None => {
            let _ = writeln!(s, "{}: sweep of {} over {} values", info.name, args.param, points.len());
        }
        Some(shard) => {
            let _ = writeln!(s, "{}: shard {shard} of the sweep of {} over {} values: {} values", info.name, args.param, sweep.values.len(), points.len());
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
        if let Some(a) = blade::run::sampling_advice(&p.result, p.case.time.end - p.case.time.start) {
            warn(&format!("warning: {name}: {a}"));
        }
    }
    match args.shard {
        None => warn(&format!("wrote the sweep tables ({} files) to {}", tables.len(), args.out.display())),
        Some(shard) => warn(&format!("wrote shard {shard} ({} runs and {}) to {}; join the shards with `blade merge OUT SHARD_DIR...`", points.len(), blade::shard::MANIFEST, args.out.display())),
    }
    if partial.is_empty() {
        Ok(s)
    } else {
        print(&s)?;
        Err(runtime(anyhow!(
            "{} of {} runs stopped early (their partial results were written to {}): {}",
            partial.len(),
            points.len(),
            args.out.display(),
            partial.join("; ")
        )))
    }
}
