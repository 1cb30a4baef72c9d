//! The commands of the `blade` tool: for each, its arguments, then parse -> typed request ->
//! library call -> writer -> text. Nothing here computes; every refusal and default is the
//! request's (`blade::request`), every file is written by the library's writers.
//!
//! Exit codes: 0 success; 1 a run failed (divergence, a singular mass matrix, a step-size
//! underflow, an output directory or file that cannot be written, an output directory in use by
//! another blade process, standard output that cannot be written, an analysis of which no point
//! could be computed); 2 a usage or input error (unknown model or parameter, malformed file, bad
//! value); 130 interrupted by Ctrl-C or SIGTERM (finished runs are kept, nothing half-written). A
//! closed standard output (`| head`) ends the process as a closed pipe ends any Unix tool
//! (SIGPIPE, status 141 in the shell), after every file was written. Errors are printed on
//! stderr as `error: ...` with the file, field or argument at fault.

mod campbell;
mod chain;
mod linearise;
mod loads;
mod merge;
mod models;
mod modes;
pub mod paper;
mod periodic;
mod rhs;
mod shard;
mod simulate;
mod stability;
mod sweep;
mod trim;

use blade::request::{BladeSpec, ModelSpec, Setting, Speeds};
use std::path::PathBuf;
use blade_core::Registry;
use clap::Subcommand;

use anyhow::anyhow;
use blade::output::FileOutput;

use crate::error::{runtime, CliError};

/// The commands that need only a registry of models (the binary adds `paper`).
#[derive(Subcommand)]
pub enum Command {
    /// List the models with their coordinates and parameters.
    Models(models::Args),
    /// Evaluate M, F and q'' of a model at states read from a JSON file.
    Rhs(rhs::Args),
    /// One run (the paper's by default): time series, spectra, peaks and plots.
    Simulate(simulate::Args),
    /// One run per value of a parameter (in parallel): each run's files, peaks and modal frequencies across the values.
    Sweep(sweep::Args),
    /// Natural modes at the steady equilibrium (one configuration or a parameter sweep).
    Modes(modes::Args),
    /// Campbell diagram: frequencies against rotor speed with the per-rev lines and crossings.
    Campbell(campbell::Args),
    /// Periodic response (forward flight, cyclic pitch) and its Floquet stability, one configuration or against a parameter.
    Periodic(periodic::Args),
    /// Rotor stability against rotor speed: fixed-frame frequencies and damping by multiblade coordinates or Floquet analysis, unstable ranges.
    Stability(stability::Args),
    /// Write a chain description (model description) from blade properties: the discretiser.
    Chain(chain::Args),
    /// The state-space model (A, B, C, D) at the equilibrium, as JSON or NumPy .npz.
    Linearise(linearise::Args),
    /// Trim a rotor: the controls (collective, cyclic) for a thrust, zero flapping or hub moments, with the trimmed state's stability and hub loads.
    Trim(trim::Args),
    /// Hub loads along the steady state: the forces and moments a rotor puts on its held hub, their time histories and harmonics.
    Loads(loads::Args),
    /// Join the shards of a sweep or an analysis (`--shard K/N`) into the files of one unsharded run.
    Merge(merge::Args),
}

/// Runs a command; returns what it prints on standard output (printed by
/// [`crate::finish`] after every file was written).
pub fn run(command: Command, registry: &Registry) -> Result<String, CliError> {
    match command {
        Command::Models(a) => models::run(a, registry),
        Command::Rhs(a) => rhs::run(a, registry),
        Command::Simulate(a) => simulate::run(a, registry),
        Command::Sweep(a) => sweep::run(a, registry),
        Command::Modes(a) => modes::run(a, registry),
        Command::Campbell(a) => campbell::run(a, registry),
        Command::Periodic(a) => periodic::run(a, registry),
        Command::Stability(a) => stability::run(a, registry),
        Command::Chain(a) => chain::run(a),
        Command::Linearise(a) => linearise::run(a, registry),
        Command::Trim(a) => trim::run(a, registry),
        Command::Loads(a) => loads::run(a, registry),
        Command::Merge(a) => merge::run(a, registry),
    }
}

/// The model of an analysis: `--model` (default: the command's) and `--set` overrides.
#[derive(clap::Args)]
pub struct ModelArgs {
    /// Model name (see `blade models`).
    #[arg(long, conflicts_with = "blade")]
    pub model: Option<String>,
    /// A blade file (`docs/model-description.md`, "Blade files"), discretised and evaluated at run
    /// time in place of a model of the registry (nothing to derive or build).
    #[arg(long, value_name = "FILE")]
    pub blade: Option<PathBuf>,
    /// With `--blade`: the chain's segments (the file's `segments` without it).
    #[arg(long, value_name = "N", requires = "blade")]
    pub segments: Option<u32>,
    /// Parameter override `name=value[unit]`, repeatable (`--set kb=2900 --set gamma=-45deg`).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<Setting>,
    /// Coordinates held at zero, comma-separated (a support that does not move; `hub`: a rotor's
    /// fixed-frame coordinates). `blade trim` and `blade loads` hold a rotor's hub without it.
    #[arg(long, value_name = "COORDINATES", value_delimiter = ',')]
    pub hold: Vec<String>,
}

impl ModelArgs {
    /// The model, or `default` without `--model`.
    pub fn spec(&self, default: &str) -> ModelSpec {
        match &self.blade {
            Some(file) => ModelSpec { hold: self.hold.clone(), ..ModelSpec::of_blade(BladeSpec { file: file.clone(), segments: self.segments }, self.set.clone()) },
            None => ModelSpec { name: self.model.clone().unwrap_or_else(|| default.to_owned()), set: self.set.clone(), blade: None, hold: self.hold.clone() },
        }
    }
}

/// Rotor speeds: `--omega FROM:TO:STEP` and its `--unit`.
#[derive(clap::Args)]
pub struct SpeedArgs {
    /// Rotor speeds FROM:TO:STEP (rad/s unless `--unit`), e.g. `1:40:0.5`.
    #[arg(long)]
    pub omega: String,
    /// Unit of `--omega`: `rad/s`, `rpm` or `Hz`.
    #[arg(long)]
    pub unit: Option<String>,
}

impl SpeedArgs {
    /// The speeds these arguments give.
    pub fn speeds(&self) -> Speeds {
        Speeds::Range { text: self.omega.clone(), unit: self.unit.clone() }
    }
}

/// A command-line word as a shell would need it (quoted when it has to be).
pub fn shell_word(w: &str) -> String {
    if !w.is_empty() && w.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=:+,".contains(c)) {
        w.to_owned()
    } else {
        format!("'{}'", w.replace('\'', r"'\''"))
    }
}

/// A short description of this process's command line for lock files
/// (`blade sweep --param gamma ...`), at most 200 characters.
pub fn command_line() -> String {
    let args: Vec<String> = std::env::args().collect();
    let mut text = String::from("blade");
    for a in args.iter().skip(1) {
        text.push(' ');
        text.push_str(&shell_word(a));
    }
    if text.chars().count() > 200 {
        text = text.chars().take(197).collect::<String>() + "...";
    }
    text
}

/// Writes `text` to a single output file given as `flag` (see
/// [`FileOutput`]): standard output for `-` and `/dev/stdout`
/// (the text is returned, to be printed), written through for a device or a
/// FIFO, replaced atomically otherwise. Returns what is left to print.
pub fn write_file_output(path: &std::path::Path, bytes: &[u8], flag: &str) -> Result<String, CliError> {
    let at = |e: blade::output::OutputError| runtime(anyhow!("argument `{flag}`: {e}"));
    match blade::output::file_output(path).map_err(at)? {
        FileOutput::Stdout => Ok(String::from_utf8_lossy(bytes).into_owned()),
        FileOutput::WriteThrough(p) => blade::output::write_through(&p, bytes).map(|()| String::new()).map_err(at),
        FileOutput::Replace(p) => blade::output::write_atomic(&p, bytes).map(|_| String::new()).map_err(at),
    }
}
