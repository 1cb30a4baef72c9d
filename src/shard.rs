//! Shards of a sweep: `--shard K/N` computes only the points `i` with `i mod N = K`
//! (round robin, so that points of similar cost spread over the shards), and
//! `blade merge` joins the shards' directories into exactly the files one
//! unsharded run writes.
//!
//! A shard directory holds the shard's run directories and `shard.json`, the
//! manifest: which shard of which sweep it is (the sweep's fingerprint, which
//! covers every run's inputs and the build that computed it), the sweep's
//! arguments (to rebuild the sweep when merging) and the points it holds. The
//! manifest is written last, atomically, when every run of the shard is on
//! disk: a shard directory without one is not finished.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// The manifest's file name.
pub const MANIFEST: &str = "shard.json";

/// What a manifest says it is (`kind`); other JSON files are not manifests.
pub const SWEEP_KIND: &str = "blade sweep shard";

/// Shard `index` of `count` (from 0: Slurm's `SLURM_ARRAY_TASK_ID` of `--array=0-(count-1)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, `0 <= index < count`.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep as one shard.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Whether point `i` (in value order) belongs to this shard.
    pub fn holds(self, i: usize) -> bool {
        i % self.count == self.index
    }

    /// The indices of this shard's points among `n`, in order.
    pub fn select(self, n: usize) -> Vec<usize> {
        (0..n).filter(|&i| self.holds(i)).collect()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Why `--shard` was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{text}`: {why}; write K/N with 0 <= K < N, e.g. `--shard 0/4` (Slurm: `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`)")]
pub struct ShardError {
    text: String,
    why: &'static str,
}

impl FromStr for Shard {
    type Err = ShardError;

    fn from_str(s: &str) -> Result<Shard, ShardError> {
        let err = |why| ShardError { text: s.to_owned(), why };
        let (k, n) = s.trim().split_once('/').ok_or_else(|| err("no `/`"))?;
        let index: usize = k.trim().parse().map_err(|_| err("K is not a whole number"))?;
        let count: usize = n.trim().parse().map_err(|_| err("N is not a whole number"))?;
        if count == 0 {
            return Err(err("N must be at least 1"));
        }
        if index >= count {
            return Err(err("K must be less than N"));
        }
        Ok(Shard { index, count })
    }
}

/// What built the runs of a shard (for the message when shards of different builds meet).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Build {
    /// The program version.
    pub blade: String,
    /// The integrators', ODE system's and excitation's code (see `build.rs`).
    pub solver_code: String,
    /// The model's equations (the generated code's fingerprint).
    pub equations: String,
}

impl Build {
    /// This build, for `model`.
    pub fn of(model: &dyn blade_core::Model) -> Build {
        Build { blade: env!("CARGO_PKG_VERSION").to_owned(), solver_code: env!("BLADE_SOLVER_ID").to_owned(), equations: model.info().fingerprint.to_owned() }
    }
}

/// `shard.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`SWEEP_KIND`].
    pub kind: String,
    /// Which shard.
    pub shard: Shard,
    /// The model.
    pub model: String,
    /// The swept parameter.
    pub parameter: String,
    /// The whole sweep's fingerprint ([`crate::sweep::Sweep::fingerprint`]).
    pub fingerprint: String,
    /// What computed the runs.
    pub build: Build,
    /// The sweep's arguments without `--out`, `--shard` and `--resume` (a `--case` path made
    /// absolute): what `blade merge` rebuilds the sweep from.
    pub arguments: Vec<String>,
    /// Number of points of the whole sweep.
    pub total_points: usize,
    /// The run directories this shard holds, in value order.
    pub points: Vec<String>,
}

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A directory without a readable manifest.
    #[error("{}: {why}", dir.display())]
    NotAShard {
        /// The directory.
        dir: PathBuf,
        /// Why.
        why: String,
    },
    /// Shards of different sweeps or builds, or a set that is not complete.
    #[error("{0}")]
    Incompatible(String),
    /// A shard's run cannot be reused (edited, truncated, other inputs).
    #[error("{}: {why}; rerun that shard", dir.display())]
    Run {
        /// The run directory.
        dir: PathBuf,
        /// Why.
        why: String,
    },
    /// Reading a shard's run failed.
    #[error("{}: {error}", dir.display())]
    Read {
        /// The run directory.
        dir: PathBuf,
        /// Why.
        error: crate::run::RunError,
    },
    /// Writing the merged output failed.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}

/// Reads `dir/shard.json`.
///
/// # Errors
/// [`MergeError::NotAShard`] when it is missing, unreadable or not a sweep shard's manifest.
pub fn read_manifest(dir: &Path) -> Result<Manifest, MergeError> {
    let path = dir.join(MANIFEST);
    let not = |why: String| MergeError::NotAShard { dir: dir.to_owned(), why };
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(not(format!("no {MANIFEST}: not the output of `blade sweep --shard K/N`, or the shard did not finish")));
        }
        Err(e) => return Err(not(format!("cannot read {MANIFEST}: {e}"))),
    };
    let m: Manifest = serde_json::from_str(&text).map_err(|e| not(format!("{MANIFEST} is not a shard manifest: {e}")))?;
    if m.kind != SWEEP_KIND {
        return Err(not(format!("{MANIFEST} is of kind `{}`, not `{SWEEP_KIND}`", m.kind)));
    }
    Ok(m)
}

/// Whether `dir/shard.json` is a manifest blade wrote (so that blade may remove it).
pub fn is_manifest(dir: &Path) -> bool {
    read_manifest(dir).is_ok()
}

/// Checks that the shards are one complete set of one sweep by one build: the same
/// fingerprint and arguments, the same count, every index once, and every point of the
/// sweep in exactly one shard. Returns the shards ordered by index.
///
/// # Errors
/// [`MergeError::Incompatible`] naming the directories that disagree, or the missing shards.
pub fn check_set(shards: Vec<(PathBuf, Manifest)>) -> Result<Vec<(PathBuf, Manifest)>, MergeError> {
    let Some((first_dir, first)) = shards.first().cloned() else {
        return Err(MergeError::Incompatible("no shard directories given".into()));
    };
    for (dir, m) in &shards[1..] {
        let differ = |what: &str| MergeError::Incompatible(format!("{} and {} are shards of different sweeps: {what} differ", first_dir.display(), dir.display()));
        if m.build != first.build {
            let which = if m.build.blade != first.build.blade {
                format!("blade {} and {}", first.build.blade, m.build.blade)
            } else if m.build.equations != first.build.equations {
                format!("the model's equations ({} and {})", first.build.equations, m.build.equations)
            } else {
                format!("the solver code ({} and {})", first.build.solver_code, m.build.solver_code)
            };
            return Err(MergeError::Incompatible(format!("{} and {} were computed by different builds: {which}; rerun the shards with one build", first_dir.display(), dir.display())));
        }
        if m.model != first.model || m.parameter != first.parameter {
            return Err(differ("the model or the swept parameter"));
        }
        if m.arguments != first.arguments || m.fingerprint != first.fingerprint {
            return Err(differ(&format!("the arguments (`{}` and `{}`)", first.arguments.join(" "), m.arguments.join(" "))));
        }
        if m.shard.count != first.shard.count {
            return Err(differ(&format!("the shard counts ({} and {})", first.shard, m.shard)));
        }
    }
    let count = first.shard.count;
    let mut by_index: Vec<Option<(PathBuf, Manifest)>> = vec![None; count];
    for (dir, m) in shards {
        let i = m.shard.index;
        if let Some((other, _)) = &by_index[i] {
            return Err(MergeError::Incompatible(format!("{} and {} are both shard {}", other.display(), dir.display(), m.shard)));
        }
        by_index[i] = Some((dir, m));
    }
    let missing: Vec<String> = (0..count).filter(|&i| by_index[i].is_none()).map(|i| Shard { index: i, count }.to_string()).collect();
    if !missing.is_empty() {
        let (noun, verb) = if missing.len() == 1 { ("shard", "is") } else { ("shards", "are") };
        return Err(MergeError::Incompatible(format!("{noun} {} {verb} missing: merge needs all {count} shards of the sweep", missing.join(", "))));
    }
    let set: Vec<(PathBuf, Manifest)> = by_index.into_iter().flatten().collect();
    let held: usize = set.iter().map(|(_, m)| m.points.len()).sum();
    if held != first.total_points {
        return Err(MergeError::Incompatible(format!("the shards hold {held} points, the sweep has {}", first.total_points)));
    }
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition() {
        assert_eq!("2/3".parse::<Shard>().unwrap(), Shard { index: 2, count: 3 });
        assert_eq!(" 0 / 1 ".parse::<Shard>().unwrap(), Shard::WHOLE);
        for bad in ["3/3", "1/0", "a/2", "2", "-1/2", "1/2/3"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        let n = 10;
        let mut seen = vec![0; n];
        for k in 0..3 {
            for i in (Shard { index: k, count: 3 }).select(n) {
                seen[i] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
        assert_eq!((Shard { index: 1, count: 3 }).select(7), [1, 4]);
    }
}
