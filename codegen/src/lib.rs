//! The code generator behind `cargo xtask derive`.
//!
//! Data flow (see `docs/ARCHITECTURE.md`):
//!
//! ```text
//! models/*.toml --description::load--> Description (validated, expressions parsed)
//!     --symbolic::derive (Symbolica, one worker thread)--> ir::DerivedModel (CAS-free)
//!     --emit::emit_model (optimize: Horner + CSE; quote/syn/prettyplease)--> Rust source
//! ```
//!
//! [`generate`] runs the whole pipeline in memory and returns the files;
//! [`write_files`] and [`check_files`] compare or write them. Nothing is written
//! unless every model derived successfully.

pub mod description;
pub mod emit;
pub mod error;
pub mod expr;
pub mod hoist;
pub mod ir;
pub mod optimize;
pub mod rational;
pub mod symbolic;

use std::path::{Path, PathBuf};

pub use error::CodegenError;

/// What was derived for one model, for the report `cargo xtask derive` prints.
#[derive(Debug, Clone)]
pub struct ModelReport {
    /// Model name.
    pub name: String,
    /// Number of coordinates.
    pub dof: usize,
    /// Operation counts of all generated functions.
    pub counts: emit::Counts,
    /// Operation counts of one right-side evaluation (`M` and `F` together).
    pub step_counts: emit::Counts,
    /// Symbolic derivation time, s.
    pub derivation_seconds: f64,
    /// Factoring, elimination and printing time, s.
    pub emission_seconds: f64,
    /// Whether the equations depend explicitly on time.
    pub time_dependent: bool,
    /// Size of the generated file, bytes.
    pub bytes: usize,
}

/// A generated file: where it goes and what it contains.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GeneratedFile {
    /// Destination path.
    pub path: PathBuf,
    /// Full contents.
    pub contents: String,
}

/// The result of a generation run.
#[derive(Debug, Clone)]
pub struct Generation {
    /// Files to write (model files and the registry).
    pub files: Vec<GeneratedFile>,
    /// Per-model reports.
    pub reports: Vec<ModelReport>,
    /// Generated model files in the output directory that no description produces any more.
    pub orphans: Vec<PathBuf>,
}

/// Description files in `models_dir`, sorted by name.
pub fn description_files(models_dir: &Path) -> Result<Vec<PathBuf>, CodegenError> {
    let entries = std::fs::read_dir(models_dir)
        .map_err(|source| CodegenError::Io { op: "cannot read the models directory", path: models_dir.to_owned(), source })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}

/// Derives and emits models from `models_dir` into (in memory) `out_dir`.
///
/// With `only = Some(name)`, only that model's file is regenerated (the
/// registry is regenerated from every description). Fails on the first
/// invalid description or failed derivation; nothing is written.
pub fn generate(models_dir: &Path, out_dir: &Path, only: Option<&str>) -> Result<Generation, CodegenError> {
    let mut descriptions = Vec::new();
    for path in description_files(models_dir)? {
        descriptions.push(description::load(&path)?);
    }
    for (i, d) in descriptions.iter().enumerate() {
        if let Some(other) = descriptions[..i].iter().find(|o| o.name == d.name) {
            return Err(description::DescriptionError {
                file: d.path.clone(),
                line: None,
                column: None,
                field: "model.name".into(),
                message: format!("model name `{}` is also used by {}", d.name, other.path.display()),
            }
            .into());
        }
        let stem = d.path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        if stem != d.name {
            return Err(description::DescriptionError {
                file: d.path.clone(),
                line: None,
                column: None,
                field: "model.name".into(),
                message: format!("the model name `{}` must match the file name `{stem}.toml`", d.name),
            }
            .into());
        }
    }
    if let Some(name) = only
        && !descriptions.iter().any(|d| d.name == name)
    {
        let known: Vec<&str> = descriptions.iter().map(|d| d.name.as_str()).collect();
        let hint = description::closest(name, known.iter().copied()).map(|c| format!(" (did you mean `{c}`?)")).unwrap_or_default();
        return Err(description::DescriptionError {
            file: models_dir.to_owned(),
            line: None,
            column: None,
            field: String::new(),
            message: format!("no model named `{name}`{hint}; known: {}", known.join(", ")),
        }
        .into());
    }

    let mut files = Vec::new();
    let mut reports = Vec::new();
    for d in descriptions.iter().filter(|d| only.is_none_or(|n| n == d.name)) {
        let derived = symbolic::derive(d.clone())?;
        let emit_start = std::time::Instant::now();
        let emitted = emit::emit_model(&derived)?;
        let emission_seconds = emit_start.elapsed().as_secs_f64();
        reports.push(ModelReport {
            name: derived.name.clone(),
            dof: derived.dof(),
            counts: emitted.counts,
            step_counts: emitted.step_counts,
            derivation_seconds: derived.derivation_seconds,
            emission_seconds,
            time_dependent: derived.time_dependent,
            bytes: emitted.source.len(),
        });
        files.push(GeneratedFile { path: out_dir.join(format!("{}.rs", d.name)), contents: emitted.source });
    }
    let names: Vec<(String, String)> = descriptions.iter().map(|d| (d.name.clone(), d.summary.clone())).collect();
    files.push(GeneratedFile { path: out_dir.join("mod.rs"), contents: emit::emit_registry(&names)? });

    let expected: Vec<PathBuf> = descriptions.iter().map(|d| out_dir.join(format!("{}.rs", d.name))).collect();
    let mut orphans = Vec::new();
    if let Ok(entries) = std::fs::read_dir(out_dir) {
        for e in entries.flatten() {
            let p = e.path();
            let is_rs = p.extension().is_some_and(|x| x == "rs");
            if is_rs && p.file_name().is_some_and(|f| f != "mod.rs") && !expected.contains(&p) {
                orphans.push(p);
            }
        }
    }
    orphans.sort();
    Ok(Generation { files, reports, orphans })
}

/// Why a checked-in file differs from what the generator produces.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Staleness {
    /// The file does not exist.
    Missing(PathBuf),
    /// The file differs.
    Stale(PathBuf),
    /// The file exists but no description generates it.
    Orphan(PathBuf),
}

impl std::fmt::Display for Staleness {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Staleness::Missing(p) => write!(f, "missing: {}", p.display()),
            Staleness::Stale(p) => write!(f, "stale: {}", p.display()),
            Staleness::Orphan(p) => write!(f, "orphan (no description generates it): {}", p.display()),
        }
    }
}

fn normalise_newlines(s: &str) -> String {
    s.replace("\r\n", "\n")
}

/// Compares generated files with what is on disk (newlines normalised).
pub fn check_files(generation: &Generation) -> Vec<Staleness> {
    let mut out = Vec::new();
    for f in &generation.files {
        match std::fs::read_to_string(&f.path) {
            Err(_) => out.push(Staleness::Missing(f.path.clone())),
            Ok(s) if normalise_newlines(&s) != normalise_newlines(&f.contents) => out.push(Staleness::Stale(f.path.clone())),
            Ok(_) => {}
        }
    }
    out.extend(generation.orphans.iter().cloned().map(Staleness::Orphan));
    out
}

/// Writes every changed file atomically (temporary file, then rename) and
/// removes orphans. Returns the paths written or removed.
pub fn write_files(generation: &Generation) -> Result<Vec<PathBuf>, CodegenError> {
    let mut changed = Vec::new();
    for f in &generation.files {
        let same = std::fs::read_to_string(&f.path).is_ok_and(|s| normalise_newlines(&s) == normalise_newlines(&f.contents));
        if same {
            continue;
        }
        if let Some(dir) = f.path.parent() {
            std::fs::create_dir_all(dir).map_err(|source| CodegenError::Io { op: "cannot create", path: dir.to_owned(), source })?;
        }
        let tmp = f.path.with_extension("rs.tmp");
        std::fs::write(&tmp, &f.contents).map_err(|source| CodegenError::Io { op: "cannot write", path: tmp.clone(), source })?;
        std::fs::rename(&tmp, &f.path).map_err(|source| CodegenError::Io { op: "cannot replace", path: f.path.clone(), source })?;
        changed.push(f.path.clone());
    }
    for o in &generation.orphans {
        std::fs::remove_file(o).map_err(|source| CodegenError::Io { op: "cannot remove", path: o.clone(), source })?;
        changed.push(o.clone());
    }
    Ok(changed)
}
