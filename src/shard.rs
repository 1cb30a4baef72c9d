//! Shards of a sweep or an analysis: `--shard K/N` computes only the points `i` with
//! `i mod N = K` (round robin, so that points of similar cost spread over the shards), and
//! `blade merge` joins the shards into exactly the files one unsharded run writes.
//!
//! Every shard writes `shard.json`, the manifest: which shard of which command's run it is,
//! a fingerprint of the inputs and of the build that computed it, the typed request the run was
//! validated from (`blade merge` validates it again to rebuild the run) and the points it holds.
//! A sweep's shard directory also holds the shard's run directories (each with its records of
//! sizes and hashes); an analysis' (`blade stability`, `campbell`, `modes --param`) keeps its
//! results in the manifest (every number, so that they read back exactly) with their SHA-256, so
//! that an edited result is refused. The manifest is written last, atomically: a shard directory
//! without one is not finished. Nothing a manifest says of itself is trusted before it is
//! checked: indices, counts and sizes are bounded before anything is allocated.
//!
//! An analysis is sharded by implementing [`ShardedAnalysis`] (its points, one point's result
//! as data, how the points finish into the result); [`shard_manifest`] computes one shard and
//! [`merge`] joins a complete set into the result the unsharded run computes.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::AtomicBool;

use blade_core::{Model, Registry};
use serde::{Deserialize, Serialize};

use crate::request::{AnalysisError, Request, RequestError};

/// Most shards of one run (and most points: [`blade_schema::units::MAX_POINTS`]).
pub const MAX_SHARDS: usize = blade_schema::units::MAX_POINTS;

/// Most missing shards a message lists by name.
const LISTED: usize = 10;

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
        (self.index..n).step_by(self.count).collect()
    }

    /// How many of `n` points this shard holds.
    pub fn len(self, n: usize) -> usize {
        if self.index >= n { 0 } else { (n - self.index).div_ceil(self.count) }
    }

    /// Whether this shard holds no point of `n`.
    pub fn is_empty(self, n: usize) -> bool {
        self.len(n) == 0
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Why `--shard` was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{text}`: {why}; write K/N with 0 <= K < N, e.g. `0/4` (on Slurm: `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`)")]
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
        if count > MAX_SHARDS {
            return Err(err("N is more than the most points of a run (100000)"));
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
    /// The request the run was validated from (paths absolute): what `blade merge` rebuilds
    /// the run from.
    pub request: serde_json::Value,
    /// Number of points of the whole sweep.
    pub total_points: usize,
    /// The points this shard holds, in order: run directories of a sweep, speeds or values of an
    /// analysis.
    pub points: Vec<String>,
    /// An analysis shard's results (`{"index": i, "point": ...}` per point it holds); a sweep
    /// shard's results are its run directories.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub results: Option<serde_json::Value>,
    /// The SHA-256 of `results` ([`crate::output::digest_of`]): an edited result is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub results_digest: Option<String>,
}

/// The inputs of an analysis that a shard's fingerprint covers: this build, the model's
/// equations and parameters, the points and the analysis' own settings.
pub fn analysis_inputs(kind: &str, model: &dyn blade_core::Model, points: &[f64], settings: serde_json::Value) -> serde_json::Value {
    let info = model.info();
    let params: Vec<serde_json::Value> = info.parameters.iter().zip(model.params()).map(|(p, v)| serde_json::json!([p.name, v])).collect();
    serde_json::json!({ "kind": kind, "build": Build::of(model), "model": info.name, "parameters": params, "points": points, "settings": settings })
}

/// An analysis that can be computed in shards: its points (rotor speeds, parameter values), one
/// point's result as data that reads back exactly, and how the points finish into the result.
/// The unsharded run is `finish(compute(every point))`; a shard computes some points
/// ([`shard_manifest`]); [`merge`] restores every point and finishes, so the result is the same.
pub trait ShardedAnalysis: Sized + Sync {
    /// The request the analysis is validated from (stored in the manifest).
    type Request: Request<Analysis = Self>;
    /// One point's result.
    type Point: Send;
    /// The finished result.
    type Output;
    /// The manifest's `kind`.
    const KIND: &'static str;
    /// What the points are, for messages (`speeds`, `values`).
    const POINTS: &'static str;

    /// The request.
    fn request(&self) -> &Self::Request;
    /// The model.
    fn model(&self) -> &dyn Model;
    /// Refuses a request that cannot be sharded (before anything is computed).
    ///
    /// # Errors
    /// The [`RequestError`] naming the field.
    fn check_sharded(&self) -> Result<(), RequestError> {
        Ok(())
    }
    /// The swept quantity (`Omega`, or the swept parameter).
    fn parameter(&self) -> &str;
    /// The number of points of the whole run.
    fn point_count(&self) -> usize;
    /// One label per point of the whole run (`Omega=12.5`).
    fn labels(&self) -> Vec<String>;
    /// What the fingerprint covers ([`analysis_inputs`]).
    fn fingerprint_inputs(&self) -> serde_json::Value;
    /// The results of the points with these indices, in order.
    ///
    /// # Errors
    /// [`AnalysisError`].
    fn compute(&self, indices: &[usize], cancel: Option<&AtomicBool>) -> Result<Vec<Self::Point>, AnalysisError>;
    /// A point as the manifest stores it (every number, exactly).
    fn store(&self, point: &Self::Point) -> serde_json::Value;
    /// Reads back a point written by [`ShardedAnalysis::store`].
    ///
    /// # Errors
    /// A message when `stored` is not such a point.
    fn restore(&self, stored: &serde_json::Value) -> Result<Self::Point, String>;
    /// The result from every point, in order.
    ///
    /// # Errors
    /// [`AnalysisError`] (no point analysed, interrupted).
    fn finish(&self, points: Vec<Self::Point>, cancel: Option<&AtomicBool>) -> Result<Self::Output, AnalysisError>;

    /// The fingerprint of the run's inputs.
    fn fingerprint(&self) -> String {
        crate::output::fingerprint_of(&self.fingerprint_inputs())
    }

    /// The unsharded run: every point, finished.
    ///
    /// # Errors
    /// [`AnalysisError`].
    fn run_all(&self, cancel: Option<&AtomicBool>) -> Result<Self::Output, AnalysisError> {
        let all: Vec<usize> = (0..self.point_count()).collect();
        self.finish(self.compute(&all, cancel)?, cancel)
    }
}

/// Computes shard `shard` of `analysis` and returns its manifest (which the caller writes).
///
/// # Errors
/// [`AnalysisError`] of the points.
pub fn shard_manifest<A: ShardedAnalysis>(analysis: &A, shard: Shard, cancel: Option<&AtomicBool>) -> Result<Manifest, AnalysisError> {
    let labels = analysis.labels();
    let selected = shard.select(labels.len());
    let points = analysis.compute(&selected, cancel)?;
    let stored: Vec<serde_json::Value> = selected.iter().zip(&points).map(|(&i, p)| serde_json::json!({ "index": i, "point": analysis.store(p) })).collect();
    let results = serde_json::Value::Array(stored);
    let model = analysis.model();
    Ok(Manifest {
        kind: A::KIND.to_owned(),
        shard,
        model: model.info().name.to_owned(),
        parameter: analysis.parameter().to_owned(),
        fingerprint: analysis.fingerprint(),
        build: Build::of(model),
        request: serde_json::to_value(analysis.request()).map_err(|e| AnalysisError::Failed(format!("the request cannot be stored: {e}")))?,
        total_points: labels.len(),
        points: selected.iter().map(|&i| labels[i].clone()).collect(),
        results_digest: Some(crate::output::digest_of(&results)),
        results: Some(results),
    })
}

/// The request a set of shards was computed from, validated again by this build.
///
/// # Errors
/// [`MergeError::Request`] when it does not read or no longer validates.
pub fn stored_request<R: Request>(shards: &[(PathBuf, Manifest)], registry: &Registry) -> Result<R::Analysis, MergeError> {
    let (dir, manifest) = shards.first().ok_or_else(|| MergeError::Incompatible("no shard directories given".into()))?;
    let request: R = serde_json::from_value(manifest.request.clone()).map_err(|e| MergeError::Request { dir: dir.clone(), why: format!("its stored request does not read: {e}") })?;
    request.validate(registry).map_err(|e| MergeError::Request { dir: dir.clone(), why: format!("its stored request is refused: {e}") })
}

/// Joins a complete set of shards (checked by [`check_set`]) of one analysis into its result:
/// the request validated again, every shard checked against this build and the inputs, every
/// point restored, then finished as the unsharded run finishes.
///
/// # Errors
/// [`MergeError`]; [`MergeError::Analysis`] when finishing fails or is interrupted.
pub fn merge<A: ShardedAnalysis>(shards: &[(PathBuf, Manifest)], registry: &Registry, cancel: Option<&AtomicBool>) -> Result<(A, A::Output), MergeError> {
    let analysis: A = stored_request::<A::Request>(shards, registry)?;
    check_build(shards, &Build::of(analysis.model()), &analysis.fingerprint())?;
    let dir = &shards[0].0;
    let points = gather(shards)?.iter().map(|v| analysis.restore(v)).collect::<Result<Vec<_>, String>>().map_err(|e| MergeError::Incompatible(format!("{}: {e}", dir.display())))?;
    let output = analysis.finish(points, cancel).map_err(MergeError::Analysis)?;
    Ok((analysis, output))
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
        let value = m.results.as_ref().ok_or_else(|| bad("no results"))?;
        if m.results_digest.as_deref() != Some(crate::output::digest_of(value).as_str()) {
            return Err(bad("its results are not those the shard computed (their SHA-256 differs from the one recorded: edited?); rerun that shard"));
        }
        let results = value.as_array().ok_or_else(|| bad("no results"))?;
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
/// stored request gives now (`fingerprint`, computed from it by this build).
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
            return Err(MergeError::Incompatible(format!("{}: its inputs are not those its request gives now (was a case file edited?)", dir.display())));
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
    /// The stored request does not read, or is refused by this build.
    #[error("{}: {why}", dir.display())]
    Request {
        /// The shard directory.
        dir: PathBuf,
        /// Why.
        why: String,
    },
    /// Finishing the merged analysis failed or was interrupted.
    #[error(transparent)]
    Analysis(AnalysisError),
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
            return Err(not(format!("no {MANIFEST}: not the output directory of a shard (`--shard K/N`), or the shard did not finish")));
        }
        Err(e) => return Err(not(format!("cannot read {MANIFEST}: {e}"))),
    };
    let m: Manifest = serde_json::from_str(&text).map_err(|e| not(format!("{MANIFEST} is not a shard manifest: {e}")))?;
    if !KINDS.contains(&m.kind.as_str()) {
        return Err(not(format!("{MANIFEST} is of kind `{}`, not a shard of `blade sweep`, `stability`, `campbell` or `modes`", m.kind)));
    }
    // Nothing the manifest says of itself is used before it is checked.
    let Shard { index, count } = m.shard;
    if count == 0 || count > MAX_SHARDS || index >= count {
        return Err(not(format!("{MANIFEST} says it is shard {index} of {count}; a shard is K of N with 0 <= K < N <= {MAX_SHARDS} (edited?)")));
    }
    if m.total_points > blade_schema::units::MAX_POINTS {
        return Err(not(format!("{MANIFEST} says the run has {} points; at most {} (edited?)", m.total_points, blade_schema::units::MAX_POINTS)));
    }
    if m.points.len() != m.shard.len(m.total_points) {
        return Err(not(format!("{MANIFEST} lists {} points; shard {} of {} points holds {} (edited?)", m.points.len(), m.shard, m.total_points, m.shard.len(m.total_points))));
    }
    Ok(m)
}

/// Whether `dir/shard.json` is a manifest blade wrote (so that blade may remove it).
pub fn is_manifest(dir: &Path) -> bool {
    read_manifest(dir).is_ok()
}

/// Checks that the shards are one complete set of one sweep by one build: the same
/// fingerprint and request, the same count, every index once, and every point of the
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
        if m.request != first.request || m.fingerprint != first.fingerprint {
            return Err(differ("the requests"));
        }
        if m.shard.count != first.shard.count {
            return Err(differ(&format!("the shard counts ({} and {})", first.shard, m.shard)));
        }
        if m.total_points != first.total_points {
            return Err(differ(&format!("the number of points ({} and {})", first.total_points, m.total_points)));
        }
    }
    let count = first.shard.count;
    // Every index once; the slots are the directories given, never one per shard of `count`.
    let mut by_index: std::collections::BTreeMap<usize, (PathBuf, Manifest)> = std::collections::BTreeMap::new();
    for (dir, m) in shards {
        let i = m.shard.index;
        if let Some((other, _)) = by_index.get(&i) {
            return Err(MergeError::Incompatible(format!("{} and {} are both shard {}", other.display(), dir.display(), m.shard)));
        }
        by_index.insert(i, (dir, m));
    }
    let missing = count - by_index.len();
    if missing > 0 {
        let names: Vec<String> = (0..count).filter(|i| !by_index.contains_key(i)).take(LISTED).map(|i| Shard { index: i, count }.to_string()).collect();
        let more = if missing > names.len() { format!(" and {} more", missing - names.len()) } else { String::new() };
        let (noun, verb) = if missing == 1 { ("shard", "is") } else { ("shards", "are") };
        return Err(MergeError::Incompatible(format!("{noun} {}{more} {verb} missing: merge needs all {count} shards", names.join(", "))));
    }
    let set: Vec<(PathBuf, Manifest)> = by_index.into_values().collect();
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
