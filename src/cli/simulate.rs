//! `blade simulate`: one run (the paper's by default): time series, spectra,
//! peaks, sampling warnings and plots.

use std::path::PathBuf;

use anyhow::anyhow;

use super::{input, runtime, CliError};
use crate::case::{Case, Method};
use crate::output::ensure_writable_dir;
use crate::run::{run_cancellable, write, RunError, RunStatus};

/// The run options shared by `blade simulate` and `blade sweep`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Case file (TOML); without it, the paper's run of `--model`.
    #[arg(long)]
    pub case: Option<PathBuf>,
    /// Model name when no case file is given.
    #[arg(long, default_value = "lag_flap")]
    pub model: String,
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
    /// Number of output samples over the time span.
    #[arg(long)]
    pub samples: Option<usize>,
    /// End time, s.
    #[arg(long, allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Plot formats, comma-separated (`png,svg`; empty for none). Default: the case
    /// file's `[outputs] plots`, or `png,svg`.
    #[arg(long)]
    pub plots: Option<String>,
}

impl RunArgs {
    /// The case these options describe, validated.
    pub fn case(&self) -> Result<Case, CliError> {
        let mut c = case_from(&self.case, &self.model, &self.set, &self.method, self.samples, self.t_end)?;
        for (key, v, slot) in [("rtol", self.rtol, &mut c.solver.rtol), ("atol", self.atol, &mut c.solver.atol)] {
            if let Some(x) = v {
                c.solver.method.check_tolerance(key, x).map_err(|m| input(anyhow!("--{key}: {m}")))?;
                *slot = x;
            }
        }
        if let Err((key, m)) = c.time.check() {
            let arg = match key {
                "samples" => "--samples",
                _ if self.t_end.is_some() => "--t-end",
                _ => "the time grid",
            };
            return Err(input(anyhow!("{arg}: {m}")));
        }
        // The excitation must fit the model (e.g. the default Q1 needs a forcible first coordinate).
        crate::system::ModelSystem::new(c.model.as_ref(), &c.excitation).map_err(|e| input(anyhow!("{}excitation: {e}", self.case.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())))?;
        Ok(c)
    }

    /// The plot formats: `--plots`, else the case's.
    pub fn plots(&self, case: &Case) -> Result<Vec<String>, CliError> {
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

/// Builds the case from the arguments (shared with `blade sweep`).
fn case_from(case: &Option<PathBuf>, model: &str, set: &[String], method: &Option<String>, samples: Option<usize>, t_end: Option<f64>) -> Result<Case, CliError> {
    let mut c = match case {
        Some(path) => crate::case::load(path).map_err(|e| input(anyhow!("{e}")))?,
        None => Case::paper(crate::params::model_by_name(model).map_err(input)?),
    };
    crate::params::apply_overrides(c.model.as_mut(), set).map_err(input)?;
    if let Some(m) = method {
        let m = Method::parse(m).ok_or_else(|| input(anyhow!("--method: `{m}` is not a method; use `ode45` or `dop853`")))?;
        c.solver.method = m;
        (c.solver.rtol, c.solver.atol) = m.default_tolerances();
    }
    if let Some(n) = samples {
        if n < 2 {
            return Err(input(anyhow!("--samples: need at least 2 samples, got {n}")));
        }
        c.time.samples = n;
    }
    if let Some(t) = t_end {
        if !(t.is_finite() && t > c.time.start) {
            return Err(input(anyhow!("--t-end: must be a finite time after the start ({} s), got {t}", c.time.start)));
        }
        c.time.end = t;
    }
    Ok(c)
}

/// Parses `png,svg`.
fn plot_formats(text: &str) -> Result<Vec<String>, CliError> {
    let v: Vec<String> = text.split(',').map(|s| s.trim().to_lowercase()).filter(|s| !s.is_empty()).collect();
    if let Some(bad) = v.iter().find(|f| *f != "png" && *f != "svg") {
        return Err(input(anyhow!("--plots: unknown format `{bad}`; use png and/or svg")));
    }
    Ok(v)
}

/// Runs `blade simulate`.
pub fn run_cmd(args: Args) -> Result<(), CliError> {
    let case = args.run.case()?;
    let plots = args.run.plots(&case)?;
    ensure_writable_dir(&args.out).map_err(runtime)?;
    crate::interrupt::install();
    let result = match run_cancellable(&case, true, Some(crate::interrupt::flag())) {
        Ok(r) => r,
        Err(RunError::Interrupted) => return Err(CliError::Interrupted(anyhow!("interrupted before the run finished; nothing was written to {}", args.out.display()))),
        Err(e) => return Err(input(e)),
    };
    let files = write(&result, &case, &args.out, &plots).map_err(runtime)?;
    let info = case.model.info();
    println!("{}: {} samples, {} rhs evaluations ({} steps, {} rejected)", info.name, result.solution.len(), result.solution.stats.rhs_evals, result.solution.stats.steps, result.solution.stats.rejected);
    for m in &result.modes {
        println!("  mode {:.3} Hz ({}), appears at {:.3} Hz at this sampling", m.damped_hz, m.dominant, m.alias_hz);
    }
    for a in &result.analyses {
        let peaks: Vec<String> = a.peaks.iter().map(|p| format!("{:.3}", p.frequency_hz)).collect();
        println!("  {}: peaks [Hz] {} (Nyquist {:.2} Hz, resolution {:.4} Hz)", a.coordinate, peaks.join(", "), a.paper.nyquist_hz, a.paper.resolution_hz);
        for w in &a.warnings {
            eprintln!("warning: {}: {w}", a.coordinate);
        }
    }
    if let Some(advice) = crate::run::sampling_advice(&result, case.time.end - case.time.start) {
        eprintln!("warning: {advice}");
    }
    eprintln!("wrote {} files to {}", files.len(), args.out.display());
    match result.status {
        RunStatus::Complete => Ok(()),
        RunStatus::Partial(e) => Err(runtime(anyhow!("the integration stopped early ({e}); the partial result was written to {}", args.out.display()))),
    }
}
