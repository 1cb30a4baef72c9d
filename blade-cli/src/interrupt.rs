//! Ctrl-C (SIGINT, and SIGTERM/SIGHUP on Unix): a process-wide flag that the library's long
//! computations take as their cancel flag (checked between runs, before every step, point,
//! coordinate and file).
//!
//! The first signal sets the flag: the command stops starting new work, abandons what is in
//! progress (its files are not written), reports what is complete and what is missing, and exits
//! with [`crate::error::INTERRUPTED`]. A second signal exits at once with the same code; files are still never
//! half-written (every output file is replaced atomically), but temporary files may be left
//! behind (the next run in that directory removes them).

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::INTERRUPTED as EXIT_CODE;
use crate::stdio::warn;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler (once per process; later calls do nothing) and returns the flag set by
/// the first Ctrl-C: the `cancel` argument of the library's computations. If the
/// handler cannot be installed, Ctrl-C keeps its default effect (the process ends at once),
/// which loses no finished file either.
pub fn install() -> &'static AtomicBool {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        let result = ctrlc::set_handler(|| {
            if INTERRUPTED.swap(true, Ordering::SeqCst) {
                warn("\ninterrupted again: stopping now");
                blade::output::lock::release_all();
                std::process::exit(i32::from(EXIT_CODE));
            }
            warn("\ninterrupted: stopping the work in progress; press Ctrl-C again to exit at once");
        });
        if let Err(e) = result {
            warn(&format!("warning: cannot handle Ctrl-C ({e}); an interruption ends the process at once"));
        }
    });
    &INTERRUPTED
}
