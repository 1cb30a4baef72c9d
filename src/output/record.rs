//! What was written: the size and SHA-256 of every output file
//! ([`FileRecord`]), taken while the file is written, and the check that a
//! file on disk is still what was recorded ([`verify`]). A run's
//! `summary.json` lists the records of its files, so `--resume` can tell an
//! intact run from an edited, truncated or partly replaced one.

use std::fs::File;
use std::io::{self, Read, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// One written file: its name (relative to the directory of the record), size
/// and content hash.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileRecord {
    /// File name, relative to the directory holding the record.
    pub name: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256 of the contents, lower-case hexadecimal.
    pub sha256: String,
}

/// A writer that hashes and counts what passes through it.
pub(crate) struct Hashing<W> {
    inner: W,
    hasher: Sha256,
    bytes: u64,
}

impl<W: Write> Hashing<W> {
    pub(crate) fn new(inner: W) -> Self {
        Hashing { inner, hasher: Sha256::new(), bytes: 0 }
    }

    /// The inner writer, the byte count and the hash.
    pub(crate) fn finish(self) -> (W, u64, String) {
        (self.inner, self.bytes, hex(&self.hasher.finalize()))
    }
}

impl<W: Write> Write for Hashing<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hasher.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Size and SHA-256 of the file at `path`.
pub fn hash_file(path: &Path) -> io::Result<(u64, String)> {
    let mut f = File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
        bytes += n as u64;
    }
    Ok((bytes, hex(&hasher.finalize())))
}

/// Size and SHA-256 of `data`.
pub fn hash_bytes(data: &[u8]) -> (u64, String) {
    (data.len() as u64, hex(&Sha256::digest(data)))
}

/// Why a recorded file no longer matches.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Mismatch {
    /// The file is gone (or unreadable).
    Missing(String),
    /// Its size differs: `(name, recorded, found)`.
    Size(String, u64, u64),
    /// Same size, different contents.
    Contents(String),
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Mismatch::Missing(n) => write!(f, "`{n}` is missing"),
            Mismatch::Size(n, want, got) => write!(f, "`{n}` has {got} bytes, {want} were written"),
            Mismatch::Contents(n) => write!(f, "`{n}` was changed after it was written"),
        }
    }
}

/// Checks every record against the files in `dir`; the first mismatch.
pub fn verify(dir: &Path, records: &[FileRecord]) -> Result<(), Mismatch> {
    for r in records {
        let path = dir.join(&r.name);
        let Ok(meta) = std::fs::metadata(&path) else { return Err(Mismatch::Missing(r.name.clone())) };
        if !meta.is_file() {
            return Err(Mismatch::Missing(r.name.clone()));
        }
        if meta.len() != r.bytes {
            return Err(Mismatch::Size(r.name.clone(), r.bytes, meta.len()));
        }
        match hash_file(&path) {
            Ok((_, h)) if h == r.sha256 => {}
            Ok(_) => return Err(Mismatch::Contents(r.name.clone())),
            Err(_) => return Err(Mismatch::Missing(r.name.clone())),
        }
    }
    Ok(())
}

/// A fingerprint (FNV-1a, 64 bits) of a JSON description of inputs: what decides whether an
/// earlier result may be reused (runs, sweeps, shards).
pub fn fingerprint_of(inputs: &serde_json::Value) -> String {
    let text = inputs.to_string();
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
    format!("fnv1a64:{hash:016x}")
}

/// The SHA-256 of a JSON value's compact text, lower-case hexadecimal: the content check of
/// results kept inside a file (a shard manifest's).
pub fn digest_of(value: &serde_json::Value) -> String {
    hash_bytes(value.to_string().as_bytes()).1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_known_text() {
        // FIPS 180-2 test vector.
        assert_eq!(hash_bytes(b"abc").1, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        let mut w = Hashing::new(Vec::new());
        w.write_all(b"ab").unwrap();
        w.write_all(b"c").unwrap();
        let (inner, n, h) = w.finish();
        assert_eq!((inner, n), (b"abc".to_vec(), 3));
        assert_eq!(h, hash_bytes(b"abc").1);
    }
}
