//! Shards of a sweep or an analysis: `--shard K/N` computes only the points `i` with
//! `i mod N = K` (round robin, so that points of similar cost spread over the shards), and
//! `blade merge` joins the shards into exactly the files one unsharded run writes.
//!
//! Every shard writes `shard.json`, the manifest: which shard of which command's run it is,
//! a fingerprint of the inputs and of the build that computed it, the command's arguments (to
//! rebuild the run when merging) and the points it holds. A sweep's shard directory also holds
//! the shard's run directories; an analysis' (`blade stability`, `campbell`, `modes --param`)
//! keeps its results in the manifest (every number, so that they read back exactly). The
//! manifest is written last, atomically: a shard directory without one is not finished.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// The manifest's file name.
pub const MANIFEST: &str = "shard.json";

/// What a manifest says it is (`kind`); other JSON files are not manifests.
pub const SWEEP_KIND: &str = "blade sweep shard";
/// A shard of `blade stability --shard`.
pub const STABILITY_KIND: &str = "blade stability shard";
/// A shard of `blade campbell --shard`.
pub const CAMPBELL_KIND: &str = "blade campbell shard";
/// A shard of `blade modes --param ... --shard`.
pub const MODES_KIND: &str = "blade modes shard";
/// Every kind of shard.
pub const KINDS: [&str; 4] = [SWEEP_KIND, STABILITY_KIND, CAMPBELL_KIND, MODES_KIND];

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
    /// The points this shard holds, in order: run directories of a sweep, speeds or values of an
    /// analysis.
    pub points: Vec<String>,
    /// An analysis shard's results (`{"index": i, "point": ...}` per point it holds); a sweep
    /// shard's results are its run directories.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub results: Option<serde_json::Value>,
}

/// A fingerprint (FNV-1a, 64 bits) of a JSON description of inputs.
pub fn fingerprint_of(inputs: &serde_json::Value) -> String {
    let text = inputs.to_string();
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
    format!("fnv1a64:{hash:016x}")
}

/// The inputs of an analysis that a shard's fingerprint covers: this build, the model's
/// equations and parameters, the points and the analysis' own settings.
pub fn analysis_inputs(kind: &str, model: &dyn blade_core::Model, points: &[f64], settings: serde_json::Value) -> serde_json::Value {
    let info = model.info();
    let params: Vec<serde_json::Value> = info.parameters.iter().zip(model.params()).map(|(p, v)| serde_json::json!([p.name, v])).collect();
    serde_json::json!({ "kind": kind, "build": Build::of(model), "model": info.name, "parameters": params, "points": points, "settings": settings })
}

/// What an analysis shard's manifest says of its run (besides the shard and its results).
#[derive(Debug, Clone)]
pub struct AnalysisRun<'a> {
    /// [`STABILITY_KIND`], [`CAMPBELL_KIND`] or [`MODES_KIND`].
    pub kind: &'static str,
    /// The swept quantity (`Omega`, or the parameter of `blade modes --param`).
    pub parameter: &'a str,
    /// One label per point of the whole run (`Omega=12.5`).
    pub labels: &'a [String],
    /// The fingerprint of the run's inputs ([`fingerprint_of`] of [`analysis_inputs`]).
    pub fingerprint: String,
    /// The command's arguments (see [`Manifest::arguments`]).
    pub arguments: Vec<String>,
}

/// The manifest of an analysis shard holding `results[k]` for point `shard.select(n)[k]`.
pub fn analysis_manifest(run: AnalysisRun<'_>, shard: Shard, model: &dyn blade_core::Model, results: Vec<serde_json::Value>) -> Manifest {
    let AnalysisRun { kind, parameter, labels, fingerprint, arguments } = run;
    let selected = shard.select(labels.len());
    let stored: Vec<serde_json::Value> = selected.iter().zip(results).map(|(&i, r)| serde_json::json!({ "index": i, "point": r })).collect();
    Manifest {
        kind: kind.to_owned(),
        shard,
        model: model.info().name.to_owned(),
        parameter: parameter.to_owned(),
        fingerprint,
        build: Build::of(model),
        arguments,
        total_points: labels.len(),
        points: selected.iter().map(|&i| labels[i].clone()).collect(),
        results: Some(serde_json::Value::Array(stored)),
    }
}

/// Every point of a complete set of analysis shards, in order (`point` of each stored result).
///
/// # Errors
/// [`MergeError::Incompatible`] when a result is missing, repeated or malformed.
pub fn gather(shards: &[(PathBuf, Manifest)]) -> Result<Vec<serde_json::Value>, MergeError> {
    let total = shards.first().map_or(0, |(_, m)| m.total_points);
    let mut out: Vec<Option<serde_json::Value>> = vec![None; total];
    for (dir, m) in shards {
        let bad = |why: &str| MergeError::Incompatible(format!("{}: {MANIFEST}: {why}", dir.display()));
        let results = m.results.as_ref().and_then(|r| r.as_array()).ok_or_else(|| bad("no results"))?;
        for r in results {
            let i = r.get("index").and_then(serde_json::Value::as_u64).and_then(|i| usize::try_from(i).ok()).filter(|&i| i < total).ok_or_else(|| bad("a result without a valid index"))?;
            if !m.shard.holds(i) || out[i].is_some() {
                return Err(bad(&format!("point {i} does not belong to shard {} or is given twice", m.shard)));
            }
            out[i] = Some(r.get("point").cloned().ok_or_else(|| bad("a result without its point"))?);
        }
    }
    out.into_iter().enumerate().map(|(i, p)| p.ok_or_else(|| MergeError::Incompatible(format!("no shard holds point {i}")))).collect()
}

/// Refuses shards computed by another build than `build`, or whose inputs are not those their
/// stored arguments give now (`fingerprint`, computed from them by this build).
///
/// # Errors
/// [`MergeError::Incompatible`] naming the shard.
pub fn check_build(shards: &[(PathBuf, Manifest)], build: &Build, fingerprint: &str) -> Result<(), MergeError> {
    for (dir, m) in shards {
        if &m.build != build {
            return Err(MergeError::Incompatible(format!(
                "{} was computed by another build (blade {}, equations {}, solver {}) than this one (blade {}, equations {}, solver {}); rerun the shards with this build or merge with theirs",
                dir.display(),
                m.build.blade,
                m.build.equations,
                m.build.solver_code,
                build.blade,
                build.equations,
                build.solver_code
            )));
        }
        if m.fingerprint != fingerprint {
            return Err(MergeError::Incompatible(format!("{}: its inputs are not those its arguments give now (was a case file edited?): `{}`", dir.display(), m.arguments.join(" "))));
        }
    }
    Ok(())
}

/// Writes a manifest into `dir` (atomically).
pub fn write_manifest(manifest: &Manifest, dir: &Path) -> Result<crate::output::FileRecord, crate::output::OutputError> {
    crate::output::write_json_atomic(&dir.join(MANIFEST), manifest)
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
    if !KINDS.contains(&m.kind.as_str()) {
        return Err(not(format!("{MANIFEST} is of kind `{}`, not a shard of `blade sweep`, `stability`, `campbell` or `modes`", m.kind)));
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
        let differ = |what: &str| MergeError::Incompatible(format!("{} and {} are shards of different runs: {what} differ", first_dir.display(), dir.display()));
        if m.kind != first.kind {
            return Err(differ(&format!("the commands (`{}` and `{}`)", first.kind, m.kind)));
        }
        if m.model != first.model || m.parameter != first.parameter {
            return Err(differ(&format!("the models or the swept parameters (`{}` over `{}`, `{}` over `{}`)", first.model, first.parameter, m.model, m.parameter)));
        }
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
