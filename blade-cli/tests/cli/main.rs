//! Tests of the `blade` binary, as one test binary: every command run as a
//! user runs it (exit codes, messages, files), bad input, faults and signals.

mod chain_cli;
mod common;
mod errors_cli;
mod faults;
mod interrupt_cli;
mod modes_cli;
mod paper_study;
mod refusals;
mod rhs_cli;
mod run_failures;
mod shard_cli;
mod simulate_cli;
mod sweep_cli;
mod trim_cli;
