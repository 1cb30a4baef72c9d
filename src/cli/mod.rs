//! The `blade` command line: argument parsing and dispatch.
//!
//! Exit codes: 0 success; 1 a run failed (divergence, a singular mass matrix,
//! a step-size underflow, an output directory or file that cannot be
//! written); 2 a usage or input error (unknown model or parameter, malformed
//! file, bad value); 130 interrupted by Ctrl-C (`simulate`, `sweep`, `paper`:
//! finished runs are kept, nothing half-written). Errors are printed on
//! stderr as `error: ...` with the file, field or argument at fault.

mod campbell;
mod chain;
mod models;
mod modes;
mod paper;
mod rhs;
mod simulate;
mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A failure with its exit code.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: exit code 2.
    Input(anyhow::Error),
    /// A run that failed: exit code 1.
    Runtime(anyhow::Error),
    /// Interrupted by Ctrl-C: exit code 130.
    Interrupted(anyhow::Error),
}

impl CliError {
    /// The process exit code for this failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Runtime(_) => 1,
            CliError::Interrupted(_) => crate::interrupt::EXIT_CODE,
        }
    }
}

/// Shorthand for input errors.
pub fn input(e: impl Into<anyhow::Error>) -> CliError {
    CliError::Input(e.into())
}

/// Shorthand for runtime errors.
pub fn runtime(e: impl Into<anyhow::Error>) -> CliError {
    CliError::Runtime(e.into())
}

#[derive(Parser)]
#[command(name = "blade", version, about = "Simulate, excite and analyse rigid-segment helicopter-blade models")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the models with their coordinates and parameters.
    Models(models::Args),
    /// Evaluate M, F and q'' of a model at states read from a JSON file.
    Rhs(rhs::Args),
    /// The paper's study: both models, both forcing cases, the gamma sweep; tables, plots, report.
    Paper(paper::Args),
    /// One run (the paper's by default): time series, spectra, peaks and plots.
    Simulate(simulate::Args),
    /// One run per value of a parameter (in parallel): each run's files, peaks and modal frequencies across the values.
    Sweep(sweep::Args),
    /// Natural modes at the steady equilibrium (one configuration or a parameter sweep).
    Modes(modes::Args),
    /// Campbell diagram: frequencies against rotor speed with the per-rev lines and crossings.
    Campbell(campbell::Args),
    /// Write a chain description (model description) from blade properties: the discretiser.
    Chain(chain::Args),
}

/// Parses the command line, runs the command and returns the exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match cli.command {
        Command::Models(a) => models::run(a),
        Command::Rhs(a) => rhs::run(a),
        Command::Paper(a) => paper::run(a),
        Command::Simulate(a) => simulate::run_cmd(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Modes(a) => modes::run(a),
        Command::Campbell(a) => campbell::run(a),
        Command::Chain(a) => chain::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let (CliError::Input(err) | CliError::Runtime(err) | CliError::Interrupted(err)) = &e;
            eprintln!("error: {err:#}");
            ExitCode::from(e.exit_code())
        }
    }
}
