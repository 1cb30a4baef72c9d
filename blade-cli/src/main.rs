//! The `blade` command-line tool; see `blade --help` and `docs/user-guide.md`.
//!
//! This crate is the command line and nothing else: argument parsing ([`commands`]), terminal
//! output ([`stdio`], progress bars), signals ([`interrupt`]) and the words of the command line
//! for the library's typed errors ([`error`]). The computations, their refusals and defaults,
//! and every file are the runtime library's (`blade`); the registry of models is
//! `blade_models::REGISTRY`.

mod commands;
mod error;
mod interrupt;
mod stdio;

use std::process::ExitCode;

use blade::request::{CampbellRequest, LineariseRequest, LoadsRequest, ModesRequest, PeriodicRequest, StabilityRequest, TrimRequest};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use crate::error::CliError;
use crate::stdio::{print, warn};

#[derive(Parser)]
#[command(name = "blade", version, about = "Simulate, excite and analyse rigid-segment helicopter-blade models")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once per process
enum Command {
    /// The paper's study: both models, both forcing cases, the gamma sweep; tables, plots, report.
    Paper(commands::paper::Args),
    #[command(flatten)]
    Tool(commands::Command),
}

/// The command line with each analysis' default model, as its request defines it.
fn command() -> clap::Command {
    let defaults = [
        ("modes", ModesRequest::DEFAULT_MODEL),
        ("campbell", CampbellRequest::DEFAULT_MODEL),
        ("linearise", LineariseRequest::DEFAULT_MODEL),
        ("periodic", PeriodicRequest::DEFAULT_MODEL),
        ("stability", StabilityRequest::DEFAULT_MODEL),
        ("trim", TrimRequest::DEFAULT_MODEL),
        ("loads", LoadsRequest::DEFAULT_MODEL),
    ];
    defaults.into_iter().fold(Cli::command(), |cmd, (name, model)| cmd.mut_subcommand(name, |c| c.mut_arg("model", |a| a.default_value(model))))
}

/// Parses the command line. Help and version go to standard output (through [`print`]), usage
/// errors to standard error; both end the process with the code returned as `Err`.
fn parse() -> Result<Cli, ExitCode> {
    let parsed = command().try_get_matches().and_then(|m| Cli::from_arg_matches(&m));
    match parsed {
        Ok(c) => Ok(c),
        Err(e) => {
            let text = e.render().to_string();
            if e.use_stderr() {
                warn(text.trim_end());
                Err(ExitCode::from(2))
            } else {
                match print(&text) {
                    Ok(()) => Err(ExitCode::SUCCESS),
                    Err(e) => Err(finish(Err(e))),
                }
            }
        }
    }
}

/// Prints a command's standard output (or its error on standard error) and returns the exit
/// code.
fn finish(result: Result<String, CliError>) -> ExitCode {
    let result = result.and_then(|text| print(&text));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let (CliError::Input(err) | CliError::Runtime(err) | CliError::Interrupted(err)) = &e;
            warn(&format!("error: {err:#}"));
            ExitCode::from(e.exit_code())
        }
    }
}

fn main() -> ExitCode {
    let cli = match parse() {
        Ok(c) => c,
        Err(code) => return code,
    };
    let result = match cli.command {
        Command::Paper(a) => commands::paper::run(a),
        Command::Tool(c) => {
            // The built-in models and the plugins `cargo xtask derive --model X` installed
            // (blade_plugin); a plugin that cannot be loaded is named, and the rest work.
            let (registry, refused) = blade_plugin::with_plugins(&blade_models::REGISTRY);
            for e in refused {
                stdio::warn(&format!("warning: model library not loaded: {e}"));
            }
            commands::run(c, registry)
        }
    };
    finish(result)
}
