//! Output files: atomic writes, CSV/JSON tables and PNG/SVG plots.
//!
//! Everything written here replaces its target atomically (temporary file in
//! the same directory, `fsync`, rename; see [`atomic`]), so an interrupted run
//! leaves either the previous file or the complete new one. Output is
//! deterministic: the same data gives byte-identical files. Directories are
//! not created implicitly; call [`ensure_dir`] for the output directory first.
//!
//! * [`atomic`]: [`write_atomic`], [`write_atomic_with`], [`ensure_dir`].
//! * [`table`]: [`Table`] → CSV with `name [unit]` headers and round-trip
//!   exact numbers; [`write_json_atomic`].
//! * [`plot`]: [`Plot`] → PNG or SVG via [`render`].
//!
//! All fallible functions return [`OutputError`], which names the path and
//! the failed operation.

pub mod atomic;
pub mod error;
pub mod plot;
pub mod table;

pub use atomic::{ensure_dir, ensure_writable_dir, remove_if_exists, write_atomic, write_atomic_with};
pub use error::{Operation, OutputError};
pub use plot::{Plot, PlotFormat, Series, SeriesStyle, render};
pub use table::{Cell, Column, RowError, Table, Values, format_float, write_json_atomic};
