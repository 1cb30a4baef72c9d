//! Failures of a command with their exit codes, and the library's typed errors in the words of
//! the command line: a [`RequestError`]'s field becomes the flag that set it.

use std::path::Path;

use blade::request::{AnalysisError, Field, RequestError};

/// Exit code of an interrupted command (128 + SIGINT, as shells report it).
pub const INTERRUPTED: u8 = 130;

/// A failure with its exit code.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: exit code 2.
    Input(anyhow::Error),
    /// A run that failed: exit code 1.
    Runtime(anyhow::Error),
    /// Interrupted by Ctrl-C or SIGTERM: exit code 130.
    Interrupted(anyhow::Error),
}

impl CliError {
    /// The process exit code for this failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Runtime(_) => 1,
            CliError::Interrupted(_) => INTERRUPTED,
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

/// The flag that sets a field of a request, if the message does not already name its place
/// (a parameter, a model, a case file's `file:line:column`).
pub fn flag(field: Field) -> Option<&'static str> {
    Some(match field {
        Field::Model | Field::Set | Field::Case => return None,
        Field::Param => "--param",
        Field::Values => "--values",
        Field::Unit => "--unit",
        Field::Omega => "--omega",
        Field::Method | Field::Integrator => "--method",
        Field::Inflow => "--inflow",
        Field::Harmonics => "--harmonics",
        Field::PerRev => "--per-rev",
        Field::Rtol => "--rtol",
        Field::Atol => "--atol",
        Field::Samples => "--samples",
        Field::TEnd => "--t-end",
        Field::Plots => "--plots",
        Field::Shard => "--shard",
        Field::Blade => "--blade",
        Field::Segments => "--segments",
        Field::Richardson => "--richardson",
        Field::Azimuths => "--azimuths",
        Field::Hold => "--hold",
        Field::Controls => "--controls",
        Field::Targets => "--thrust/--thrust-coefficient/--flapping/--load/--weight",
        Field::LoadHarmonics => "--harmonics",
    })
}

impl From<RequestError> for CliError {
    /// An input error: `--omega: every rotor speed must be positive ...`.
    fn from(e: RequestError) -> Self {
        match e.field.and_then(flag) {
            Some(f) => input(anyhow::anyhow!("{f}: {}", e.message)),
            None => input(anyhow::anyhow!("{}", e.message)),
        }
    }
}

/// An analysis that did not finish: interrupted (nothing was written to `out`) or failed.
pub fn analysis(e: AnalysisError, out: &Path) -> CliError {
    match e {
        AnalysisError::Interrupted => CliError::Interrupted(anyhow::anyhow!("interrupted before the analysis finished; nothing was written to {}", out.display())),
        other => runtime(other),
    }
}
