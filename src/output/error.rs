//! The error type of the output layer.
//!
//! Every [`OutputError`] names the file or directory it concerns and the
//! operation that failed, so a message such as
//! ``cannot create output directory `out/run1`: permission denied`` can be
//! shown to the user as it is.

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

/// What the output layer was doing when an I/O error occurred.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Operation {
    /// Creating an output directory (and its parents).
    CreateDir,
    /// Creating the temporary file next to the target.
    CreateTemp,
    /// Writing the contents (into the temporary file).
    Write,
    /// Flushing and `fsync`ing the temporary file.
    Sync,
    /// Renaming the finished temporary file over the target.
    Rename,
    /// Removing a stale file before it is rewritten.
    Remove,
    /// Looking at what is at a path before writing there.
    Examine,
    /// Locking the output directory.
    Lock,
    /// Reading a file back (to verify it).
    Read,
}

impl fmt::Display for Operation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Operation::CreateDir => "create output directory",
            Operation::CreateTemp => "create a temporary file for",
            Operation::Write => "write",
            Operation::Sync => "flush to disk",
            Operation::Rename => "move the finished temporary file onto",
            Operation::Remove => "remove the stale file",
            Operation::Examine => "examine",
            Operation::Lock => "lock the output directory",
            Operation::Read => "read",
        })
    }
}

/// An error while writing an output file.
///
/// The `Display` text is complete on its own (it already contains the
/// description of any underlying I/O error), so the underlying errors are kept
/// as fields rather than exposed through [`std::error::Error::source`]; that
/// way an `anyhow` chain printed with `{:#}` does not repeat them.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// A file-system operation failed.
    #[error("cannot {op} `{path}`: {}", describe_io(.cause))]
    Io {
        /// What was being done.
        op: Operation,
        /// The file or directory concerned (the *target* path, not the
        /// temporary file, except where the temporary file itself is at fault).
        path: PathBuf,
        /// The underlying error.
        cause: io::Error,
    },
    /// The path cannot name an output file (empty, `..`, ends in `/`, …).
    #[error("cannot write `{path}`: the path does not name a file")]
    NotAFilePath {
        /// The offending path.
        path: PathBuf,
    },
    /// A table is malformed (ragged rows, no columns).
    #[error("cannot write table `{path}`: {reason}")]
    InvalidTable {
        /// The target file.
        path: PathBuf,
        /// What is wrong with the table.
        reason: String,
    },
    /// A value could not be serialised to JSON (e.g. a map with non-string keys).
    #[error("cannot write JSON `{path}`: {cause}")]
    Json {
        /// The target file.
        path: PathBuf,
        /// The serialiser's error.
        cause: serde_json::Error,
    },
    /// The plot format could not be chosen from the file extension.
    #[error("cannot render plot `{path}`: unsupported file extension (expected `.png` or `.svg`)")]
    UnsupportedPlotFormat {
        /// The target file.
        path: PathBuf,
    },
    /// The plotting library reported an error while drawing or encoding.
    #[error("cannot render plot `{path}`: {message}")]
    Plot {
        /// The target file.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
    /// The output path is something other than a regular file (a device, a
    /// FIFO, a directory, ...): blade never replaces such a node.
    #[error("cannot write `{path}`: it is {kind}, and blade replaces only regular files; choose another path")]
    NotRegular {
        /// The path given.
        path: PathBuf,
        /// What it is (`a character device`).
        kind: &'static str,
    },
    /// An output directory path names something that is not a directory.
    #[error("cannot use `{path}` as the output directory: it is {kind}, not a directory")]
    NotADirectory {
        /// The path given.
        path: PathBuf,
        /// What it is.
        kind: &'static str,
    },
    /// The path leads into a loop of symbolic links.
    #[error("cannot write `{path}`: too many levels of symbolic links (the links form a loop)")]
    SymlinkLoop {
        /// The path given.
        path: PathBuf,
    },
    /// The path is a symbolic link to nothing.
    #[error("cannot write `{path}`: it is a symbolic link to a file that does not exist; remove the link or point it at a regular file")]
    DanglingLink {
        /// The path given.
        path: PathBuf,
    },
    /// Another process holds the output directory's lock.
    #[error("output directory `{path}` is in use by {holder}; wait for it to finish or choose another output directory")]
    Locked {
        /// The directory.
        path: PathBuf,
        /// Who holds it (`blade sweep (pid 1234, since 2026-12-16 06:10:44 UTC)`).
        holder: String,
    },
    /// Writing stopped because the cancel flag was set (Ctrl-C, SIGTERM).
    #[error("interrupted while writing `{path}`")]
    Interrupted {
        /// The file that was not written.
        path: PathBuf,
    },
}

impl OutputError {
    /// The path this error concerns.
    pub fn path(&self) -> &Path {
        match self {
            OutputError::Io { path, .. }
            | OutputError::NotAFilePath { path }
            | OutputError::InvalidTable { path, .. }
            | OutputError::Json { path, .. }
            | OutputError::UnsupportedPlotFormat { path }
            | OutputError::Plot { path, .. }
            | OutputError::NotRegular { path, .. }
            | OutputError::NotADirectory { path, .. }
            | OutputError::SymlinkLoop { path }
            | OutputError::DanglingLink { path }
            | OutputError::Locked { path, .. }
            | OutputError::Interrupted { path } => path,
        }
    }

    /// The kind of the underlying I/O error, if this is an I/O error.
    pub fn io_kind(&self) -> Option<io::ErrorKind> {
        match self {
            OutputError::Io { cause, .. } => Some(cause.kind()),
            _ => None,
        }
    }

    /// An I/O error of `op` on `path`.
    pub fn io(op: Operation, path: &Path, cause: io::Error) -> Self {
        OutputError::Io {
            op,
            path: path.to_path_buf(),
            cause,
        }
    }
}

/// A short, lower-case description of an I/O error for use after a colon,
/// e.g. "permission denied" rather than "Permission denied (os error 13)".
fn describe_io(err: &io::Error) -> String {
    use io::ErrorKind as K;
    // Errors we constructed ourselves carry their own message.
    if err.raw_os_error().is_none() && err.get_ref().is_some() {
        return err.to_string();
    }
    let text = match err.kind() {
        K::NotFound => "no such file or directory",
        K::PermissionDenied => "permission denied",
        K::AlreadyExists => "already exists",
        K::NotADirectory => "a parent path is not a directory",
        K::IsADirectory => "is a directory",
        K::DirectoryNotEmpty => "directory not empty",
        K::ReadOnlyFilesystem => "read-only file system",
        K::StorageFull => "no space left on device",
        K::QuotaExceeded => "disk quota exceeded",
        K::InvalidFilename => "invalid file name",
        K::CrossesDevices => "cannot rename across file systems",
        K::WriteZero => "write returned zero bytes",
        K::Interrupted => "interrupted",
        _ => return err.to_string(),
    };
    text.to_string()
}
