//! `blade simulate`: one run (the paper's by default): time series, spectra,
//! peaks, sampling warnings and plots.

use blade_core::Fixed;
use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::anyhow;
use blade_core::Registry;

use super::{input, runtime, warn, CliError};
use crate::case::{Case, CaseSpec};
use crate::output::{OutputDir, PlotFormat};
use crate::run::{run, write, RunError, RunOptions, RunStatus};

/// The run options shared by `blade simulate` and `blade sweep`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Case file (TOML); without it, the paper's run of `--model`.
    #[arg(long)]
    pub case: Option<PathBuf>,
    /// Model name (default `lag_flap`); with `--case`, it must be the case file's model.
    #[arg(long)]
    pub model: Option<String>,
    /// Parameter override `name=value[unit]`, repeatable (applied after the case file).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Integrator: `ode45` or `dop853` (with that method's default tolerances).
    #[arg(long)]
    pub method: Option<String>,
    /// Relative tolerance (after `--method`, which resets both tolerances to its defaults).
    #[arg(long, allow_hyphen_values = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance, rad and rad/s.
    #[arg(long, allow_hyphen_values = true)]
    pub atol: Option<f64>,
    /// Number of output samples over the time span (2 to 10,000,000).
    #[arg(long, allow_hyphen_values = true)]
    pub samples: Option<String>,
    /// End time, s.
    #[arg(long, allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Plot formats, comma-separated (`png,svg`; empty for none). Default: the case
    /// file's `[outputs] plots`, or `png,svg`.
    #[arg(long)]
    pub plots: Option<String>,
}

impl RunArgs {
    /// The library's description of the case these options give.
    pub fn spec(&self) -> CaseSpec {
        CaseSpec {
            case: self.case.clone(),
            model: self.model.clone(),
            set: self.set.clone(),
            method: self.method.clone(),
            rtol: self.rtol,
            atol: self.atol,
            samples: self.samples.clone(),
            t_end: self.t_end,
        }
    }

    /// The case these options describe, validated.
    pub fn case(&self, registry: &Registry) -> Result<Case, CliError> {
        self.spec().resolve(registry).map_err(input)
    }

    /// The plot formats: `--plots`, else the case's.
    pub fn plots(&self, case: &Case) -> Result<Vec<PlotFormat>, CliError> {
        match &self.plots {
            Some(p) => plot_formats(p),
            None => Ok(case.outputs.plots.clone()),
        }
    }
}

/// Arguments of `blade simulate`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub run: RunArgs,
    /// Output directory.
    #[arg(long, default_value = "out/simulate")]
    pub out: PathBuf,
}

/// Parses `png,svg` (each format once, in the order given).
pub fn plot_formats(text: &str) -> Result<Vec<PlotFormat>, CliError> {
    let mut out = Vec::new();
    for s in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let f = PlotFormat::parse(s).ok_or_else(|| input(anyhow!("--plots: unknown format `{}`; use png and/or svg", s.to_lowercase())))?;
        if !out.contains(&f) {
            out.push(f);
        }
    }
    Ok(out)
}

/// Runs `blade simulate`.
pub fn run_cmd(args: Args, registry: &Registry) -> Result<String, CliError> {
    let case = args.run.case(registry)?;
    let options = RunOptions::full(args.run.plots(&case)?);
    let out = OutputDir::open(&args.out, &super::command_line()).map_err(runtime)?;
    crate::interrupt::install();
    let cancel = Some(crate::interrupt::flag());
    let interrupted = || CliError::Interrupted(anyhow!("interrupted before the run finished; nothing was written to {}", args.out.display()));
    let result = match run(&case, &options, cancel) {
        Ok(r) => r,
        Err(RunError::Interrupted) => return Err(interrupted()),
        Err(e) => return Err(input(e)),
    };
    let files = match write(&result, &case, &options, out.path(), cancel) {
        Ok(f) => f,
        Err(crate::output::OutputError::Interrupted { .. }) => return Err(interrupted()),
        Err(e) => return Err(runtime(e)),
    };
    let info = case.model.info();
    let mut s = String::new();
    let _ = writeln!(s, "{}: {} samples, {} rhs evaluations ({} steps, {} rejected)", info.name, result.solution.len(), result.solution.stats.rhs_evals, result.solution.stats.steps, result.solution.stats.rejected);
    for m in &result.modes {
        let _ = writeln!(s, "  mode {} Hz ({}), appears at {} Hz at this sampling", Fixed(m.damped_hz, 3), m.dominant, Fixed(m.alias_hz, 3));
    }
    for a in &result.analyses {
        let peaks: Vec<String> = a.peaks.iter().map(|p| Fixed(p.frequency_hz, 3).to_string()).collect();
        let _ = writeln!(s, "  {}: peaks [Hz] {} (Nyquist {} Hz, resolution {} Hz)", a.coordinate, peaks.join(", "), Fixed(a.paper.nyquist_hz, 2), Fixed(a.paper.resolution_hz, 4));
        for w in &a.warnings {
            warn(&format!("warning: {}: {w}", a.coordinate));
        }
    }
    if let Some(advice) = crate::run::sampling_advice(&result, case.time.end - case.time.start) {
        warn(&format!("warning: {advice}"));
    }
    warn(&format!("wrote {} files to {}", files.len(), args.out.display()));
    match result.status {
        RunStatus::Complete => Ok(s),
        RunStatus::Partial(e) => {
            super::print(&s)?;
            Err(runtime(anyhow!("the integration stopped early ({e}); the partial result was written to {}", args.out.display())))
        }
    }
}
