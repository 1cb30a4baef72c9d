//! `blade sweep`: one run per value of a parameter, in parallel, with the
//! spectral peaks and modal frequencies across the values.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::anyhow;

use super::simulate::RunArgs;
use super::{input, runtime, CliError};
use crate::output::ensure_writable_dir;
use crate::run::RunStatus;
use crate::sweep::{point_dir_name, run_points, write_summary, PointFiles, SweepError, ValueDisplay};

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
    /// Reuse the runs already complete in the output directory (from an interrupted or
    /// earlier sweep of the same inputs) and compute only the missing ones.
    #[arg(long)]
    pub resume: bool,
}

/// Runs `blade sweep`.
pub fn run(args: Args) -> Result<(), CliError> {
    // Everything is validated before anything is run or written.
    let mut case = args.run.case()?;
    let plots = args.run.plots(&case)?;
    let info = case.model.info();
    let Some(index) = info.parameter_index(&args.param) else {
        let e = crate::params::set_from_text(case.model.as_mut(), &args.param, "0").err().map(|e| e.to_string()).unwrap_or_default();
        return Err(input(anyhow!("--param: {e}")));
    };
    let si_unit = info.parameters[index].unit;
    let display = match &args.unit {
        None => ValueDisplay::si(si_unit),
        Some(u) => {
            let factor = crate::units::parse_value(&format!("1 {u}"), si_unit).map_err(|e| input(anyhow!("--unit: parameter `{}`: {e}", args.param)))?;
            ValueDisplay { unit: u.trim().to_owned(), factor }
        }
    };
    if args.values.split(',').all(|s| s.trim().is_empty()) {
        return Err(input(anyhow!("--values: no values given; write e.g. `--values=-45,0,45 --unit deg`")));
    }
    let values = crate::units::parse_list(&args.values, args.unit.as_deref(), si_unit).map_err(|e| input(anyhow!("--values: parameter `{}`: {e}", args.param)))?;
    let names: Vec<String> = values.iter().map(|&v| point_dir_name(&args.param, &display, v)).collect();
    for (k, name) in names.iter().enumerate() {
        if names[..k].contains(name) {
            return Err(input(anyhow!("--values: `{}` appears more than once", display.text(values[k]))));
        }
    }

    ensure_writable_dir(&args.out).map_err(runtime)?;
    crate::interrupt::install();

    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(values.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs, {elapsed}") {
            b.set_style(style.progress_chars("=> "));
        }
        b.set_prefix(format!("sweep {}", args.param));
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let files = PointFiles { dir: &args.out, display: &display, plots: &plots, resume: args.resume };
    let outcome = run_points(&case, index, &values, &files, Some(crate::interrupt::flag()), &|| bar.inc(1));
    bar.finish_and_clear();
    let points = match outcome {
        Ok(p) => p,
        Err(SweepError::Interrupted { complete, missing }) => {
            let list = |ks: &[usize]| if ks.is_empty() { "none".to_owned() } else { ks.iter().map(|&k| names[k].as_str()).collect::<Vec<_>>().join(", ") };
            return Err(CliError::Interrupted(anyhow!(
                "interrupted: {} of {} runs complete and kept in {} ({}); missing: {}; the sweep tables were not written. \
                 Run the same command with --resume to compute only the missing runs",
                complete.len(),
                values.len(),
                args.out.display(),
                list(&complete),
                list(&missing)
            )));
        }
        // A run that cannot start (the excitation or the solver settings do not fit the case) is an input error.
        Err(SweepError::Run(e)) => return Err(input(e)),
        Err(e @ SweepError::Output(_)) => return Err(runtime(e)),
    };

    let reused = points.iter().filter(|p| p.reused).count();
    let files = write_summary(&points, index, &display, &args.out, &plots).map_err(runtime)?;
    println!("{}: sweep of {} over {} values", info.name, args.param, points.len());
    if args.resume {
        println!("  {reused} runs reused from {}, {} computed", args.out.display(), points.len() - reused);
    }
    let mut partial = Vec::new();
    for (p, name) in points.iter().zip(&names) {
        let peaks: Vec<String> = p
            .result
            .analyses
            .iter()
            .map(|a| format!("{} {}", a.coordinate, a.peaks.iter().max_by(|x, y| x.magnitude.total_cmp(&y.magnitude)).map_or("-".into(), |pk| format!("{:.3} Hz", pk.frequency_hz))))
            .collect();
        let status = match &p.result.status {
            RunStatus::Complete => "complete".to_owned(),
            RunStatus::Partial(e) => {
                partial.push(format!("{name}: {e}"));
                "partial".to_owned()
            }
        };
        println!("  {name}: {status}, {} rhs evaluations; strongest peaks: {}", p.result.solution.stats.rhs_evals, peaks.join(", "));
    }
    let advice: Vec<String> = points
        .iter()
        .zip(&names)
        .filter_map(|(p, name)| crate::run::sampling_advice(&p.result, p.case.time.end - p.case.time.start).map(|a| format!("{name}: {a}")))
        .collect();
    for a in &advice {
        eprintln!("warning: {a}");
    }
    eprintln!("wrote the sweep tables ({} files) to {}", files.len(), args.out.display());
    if partial.is_empty() {
        Ok(())
    } else {
        Err(runtime(anyhow!(
            "{} of {} runs stopped early (their partial results were written to {}): {}",
            partial.len(),
            points.len(),
            args.out.display(),
            partial.join("; ")
        )))
    }
}
