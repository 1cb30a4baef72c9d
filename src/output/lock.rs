//! One writer per output directory: an advisory lock ([`OutputDir`]).
//!
//! Every command that writes into an output directory first opens it with
//! [`OutputDir::open`]: the directory is created if needed, the lock file
//! `.blade-lock` in it is locked exclusively (`flock`, released when the
//! process ends, however it ends), and the holder's command, process id and
//! start time are written into it. A second blade process that opens the same
//! directory fails at once with [`OutputError::Locked`], naming the holder,
//! before it has written anything. While the lock is held no other blade
//! process writes there, so the temporary files a killed run left behind are
//! removed ([`super::atomic::remove_stale_temps`]).

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use super::atomic::{ensure_dir, remove_stale_temps};
use super::error::{Operation, OutputError};

/// The name of the lock file in every output directory.
pub const LOCK_FILE: &str = ".blade-lock";

/// An output directory this process holds the lock of (released on drop,
/// when the holder text is cleared from the lock file, so that a finished
/// command leaves the same empty `.blade-lock` whoever ran it). A directory
/// that [`OutputDir::open`] created and that holds nothing but the lock file
/// when it is dropped (a command that committed nothing: refused, failed or
/// interrupted) is removed again, with the parents it created.
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    lock: File,
    /// The directories `open` created, the output directory first.
    created: Vec<PathBuf>,
}

/// The lock files this process holds, for [`release_all`].
static HELD: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

impl Drop for OutputDir {
    fn drop(&mut self) {
        // Best effort; the lock itself is released when the file is closed.
        let _ = self.lock.set_len(0);
        let lock_path = self.path.join(LOCK_FILE);
        if let Ok(mut held) = HELD.lock() {
            held.retain(|p| p != &lock_path);
        }
        if self.created.is_empty() {
            return;
        }
        let only_the_lock = std::fs::read_dir(&self.path).is_ok_and(|entries| entries.flatten().all(|e| e.file_name() == LOCK_FILE));
        if only_the_lock && std::fs::remove_file(&lock_path).is_ok() {
            for dir in &self.created {
                if std::fs::remove_dir(dir).is_err() {
                    break;
                }
            }
        }
    }
}

/// Clears the holder text of every lock this process holds: for an exit that runs no
/// destructors (a second Ctrl-C), so that the lock files are left as a finished command leaves
/// them.
pub fn release_all() {
    if let Ok(held) = HELD.lock() {
        for path in held.iter() {
            if let Ok(f) = OpenOptions::new().write(true).open(path) {
                let _ = f.set_len(0);
            }
        }
    }
}

impl OutputDir {
    /// Creates `path` (and its parents) if missing, locks it for `command` (a
    /// short description such as `blade sweep --param gamma`) and removes the
    /// temporary files a killed run left in it.
    ///
    /// # Errors
    /// [`OutputError::Locked`] when another process holds the lock;
    /// [`OutputError::NotADirectory`] and the other errors of
    /// [`ensure_dir`]; [`OutputError::Io`] when the lock file cannot be
    /// created or locked.
    pub fn open(path: &Path, command: &str) -> Result<OutputDir, OutputError> {
        let created: Vec<PathBuf> = path.ancestors().take_while(|a| !a.as_os_str().is_empty() && std::fs::symlink_metadata(a).is_err()).map(Path::to_path_buf).collect();
        ensure_dir(path)?;
        let lock_path = path.join(LOCK_FILE);
        super::target::replaceable_file(&lock_path)?;
        let mut file = OpenOptions::new().read(true).write(true).create(true).truncate(false).open(&lock_path).map_err(|e| OutputError::io(Operation::Lock, path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                let holder = if holder.is_empty() { "another blade process".to_owned() } else { holder.to_owned() };
                return Err(OutputError::Locked { path: path.to_owned(), holder });
            }
            Err(TryLockError::Error(e)) => return Err(OutputError::io(Operation::Lock, path, e)),
        }
        let holder = format!("{command} (pid {}, since {})", std::process::id(), utc_now());
        let written = file.set_len(0).and_then(|()| file.seek(SeekFrom::Start(0))).and_then(|_| file.write_all(holder.as_bytes())).and_then(|()| file.flush());
        written.map_err(|e| OutputError::io(Operation::Lock, path, e))?;
        let dir = OutputDir { path: path.to_owned(), lock: file, created };
        if let Ok(mut held) = HELD.lock() {
            held.push(path.join(LOCK_FILE));
        }
        remove_stale_temps(path)?;
        Ok(dir)
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// The current time as `YYYY-MM-DD hh:mm:ss UTC`.
fn utc_now() -> String {
    let secs = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC", rem / 3600, rem % 3600 / 60, rem % 60)
}

/// Proleptic Gregorian date of a day count since 1970-01-01 (H. Hinnant's
/// `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_from_day_counts() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(20_438), (2025, 12, 16));
        assert_eq!(civil_from_days(-1), (1969, 12, 31));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
    }

    /// `release_all` acts on every lock of the process: the tests that hold locks take turns.
    static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

    #[test]
    fn a_second_lock_names_the_holder() {
        let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let dir = std::env::temp_dir().join(format!("blade-lock-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let first = OutputDir::open(&dir, "blade test").unwrap();
        let second = OutputDir::open(&dir, "blade other").unwrap_err();
        let msg = second.to_string();
        assert!(msg.contains("in use by blade test (pid"), "{msg}");
        drop(first);
        assert!(!dir.exists(), "a directory it created and left holding only the lock is removed");
        std::fs::create_dir_all(&dir).unwrap();
        let again = OutputDir::open(&dir, "blade other").unwrap();
        std::fs::write(dir.join("result.txt"), "kept").unwrap();
        drop(again);
        assert_eq!(std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap(), "", "released: the holder text is cleared");
        let again = OutputDir::open(&dir, "blade third").unwrap();
        drop(again);
        assert!(dir.join("result.txt").exists() && dir.join(LOCK_FILE).exists(), "a directory it did not create stays, with its lock file");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn release_all_clears_the_holders() {
        let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let dir = std::env::temp_dir().join(format!("blade-lock-release-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let held = OutputDir::open(&dir, "blade held").unwrap();
        assert!(std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap().starts_with("blade held (pid"));
        release_all();
        assert_eq!(std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap(), "");
        drop(held);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
