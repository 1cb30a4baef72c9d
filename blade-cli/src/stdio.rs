//! Standard output and standard error that never panic.
//!
//! `println!` panics when standard output is a closed pipe or a full device,
//! and `eprintln!` when standard error is. Every line `blade` prints goes
//! through [`print`] (standard output: a closed pipe ends the process the way
//! it ends any Unix tool, by SIGPIPE; any other write error is returned as an
//! error, exit code 1) or [`warn`] (standard error: write errors are ignored,
//! there is nowhere left to report them). Commands print only after their
//! files are written, so `blade ... --out DIR | head -1` never loses a file.

use std::io::{self, Write};

use crate::error::CliError;

/// Exit status of a process killed by SIGPIPE, as shells report it (128 + 13).
pub const SIGPIPE_STATUS: i32 = 141;

/// Writes `text` to standard output and flushes it.
///
/// # Errors
/// [`CliError::Runtime`] naming the cause when standard output cannot be
/// written (a full device). A closed pipe does not return: the process ends
/// as if killed by SIGPIPE.
pub fn print(text: &str) -> Result<(), CliError> {
    if text.is_empty() {
        return Ok(());
    }
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => closed_pipe(),
        Err(e) => Err(CliError::Runtime(anyhow::anyhow!("cannot write to standard output: {}", describe(&e)))),
    }
}

/// Writes `text` and a newline to standard error, ignoring errors.
pub fn warn(text: &str) {
    let mut err = io::stderr().lock();
    let _ = writeln!(err, "{text}");
    let _ = err.flush();
}

fn describe(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::StorageFull => "no space left on device".to_owned(),
        _ => e.to_string(),
    }
}

/// Ends the process the way a closed pipe ends a Unix tool: by the default
/// action of SIGPIPE (Rust ignores the signal, so it is raised here with its
/// default disposition restored), or with status 141 where that is not possible.
fn closed_pipe() -> ! {
    #[cfg(unix)]
    {
        let _ = signal_hook::low_level::emulate_default_handler(signal_hook::consts::SIGPIPE);
    }
    std::process::exit(SIGPIPE_STATUS)
}
