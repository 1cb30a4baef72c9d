//! `blade paper`: the main job, the paper's section 3 study with its embedded defaults.

use std::path::PathBuf;

use anyhow::anyhow;

use blade::output::OutputDir;
use blade_paper::{write_study, Study, StudyError};

use crate::error::{runtime, CliError};
use crate::stdio::{print, warn};

/// Arguments of `blade paper`.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "out/paper")]
    pub out: PathBuf,
    /// A shortened study (three angles, 10 s) for a quick look or tests.
    #[arg(long)]
    pub quick: bool,
    /// Do not write per-run time series and spectra (tables, plots and report only).
    #[arg(long)]
    pub no_runs: bool,
    /// Reuse the runs already complete in `OUT/runs/` (from an interrupted or earlier
    /// study) and compute only the missing ones.
    #[arg(long, conflicts_with = "no_runs")]
    pub resume: bool,
}

/// Runs `blade paper`.
pub fn run(args: Args) -> Result<String, CliError> {
    let mut study = if args.quick { Study::quick() } else { Study::paper() };
    study.write_runs = !args.no_runs;
    let out = OutputDir::open(&args.out, &super::command_line()).map_err(runtime)?;
    let cancel = crate::interrupt::install();
    let start = std::time::Instant::now();
    let report = match write_study(&study, out.path(), args.resume, Some(cancel)) {
        Ok(r) => r,
        Err(StudyError::Interrupted { complete, missing }) => {
            let kept = if study.write_runs {
                format!("kept in {}: {}", args.out.join("runs").display(), if complete.is_empty() { "none".to_owned() } else { complete.join(", ") })
            } else {
                "not kept (--no-runs)".to_owned()
            };
            return Err(CliError::Interrupted(anyhow!(
                "interrupted: {} of {} runs complete, {kept}; missing: {}; the tables, plots and report were not written.{}",
                complete.len(),
                complete.len() + missing.len(),
                missing.join(", "),
                if study.write_runs { " Run the same command with --resume to compute only the missing runs" } else { "" }
            )));
        }
        Err(StudyError::Output(blade::output::OutputError::Interrupted { .. })) => {
            return Err(CliError::Interrupted(anyhow!(
                "interrupted while writing the tables, plots and report (nothing of them was written){}",
                if study.write_runs { "; every run is complete and kept: run the same command with --resume to write them" } else { "" }
            )));
        }
        // The study's cases are built in; a run that cannot start is not the user's input.
        Err(e @ StudyError::Run(_)) => return Err(runtime(e)),
        Err(e @ StudyError::Output(_)) => return Err(runtime(e)),
    };
    for (name, why) in &report.recomputed {
        warn(&format!("warning: {name}: recomputed, not reused: {why}"));
    }
    let mut text = String::new();
    if args.resume {
        text.push_str(&format!("{} runs reused from {}\n", report.reused, args.out.join("runs").display()));
    }
    text.push_str(&format!("wrote {} ({:.2} s)\n", report.report.display(), start.elapsed().as_secs_f64()));
    if report.incomplete_runs.is_empty() {
        Ok(text)
    } else {
        print(&text)?;
        Err(runtime(anyhow!(
            "{} runs stopped early (listed in {}; their partial results are in the tables): {}",
            report.incomplete_runs.len(),
            report.report.display(),
            report.incomplete_runs.join(", ")
        )))
    }
}
