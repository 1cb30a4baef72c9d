//! `docs/ARCHITECTURE.md`'s code map names every source file of the repository (generated model
//! crates by their directory pattern), so that a newcomer finds every file there.

use std::path::{Path, PathBuf};

/// Source files below `dir` (relative to `root`), skipping build output, VCS data, the
/// generated model crates and test fixtures.
fn sources(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        let rel = p.strip_prefix(root).unwrap().to_path_buf();
        let name = rel.to_string_lossy().replace('\\', "/");
        let skip = ["target", ".git", "out", "blade-models/generated", "codegen/tests/fixtures", "python/build"];
        if skip.iter().any(|s| name == *s) || name.starts_with('.') && name != ".ci" || name.contains("__pycache__") || name.ends_with(".egg-info") {
            continue;
        }
        if p.is_dir() {
            sources(root, &p, out);
        } else if ["rs", "py", "pyi", "sh", "sbatch"].iter().any(|x| name.ends_with(&format!(".{x}"))) || name == ".ci/run" {
            out.push(rel);
        }
    }
}

#[test]
fn every_source_file_is_in_the_code_map() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let map = std::fs::read_to_string(root.join("docs/ARCHITECTURE.md")).unwrap();
    let mut files = Vec::new();
    sources(root, root, &mut files);
    files.sort();
    assert!(files.len() > 150, "found only {} source files", files.len());
    let missing: Vec<String> = files
        .iter()
        .map(|f| f.to_string_lossy().replace('\\', "/"))
        .filter(|f| {
            // A file is named by its whole path, or by its own name in a row that names its
            // folder (`blade-cli/src/commands/mod.rs`, ..., `rhs.rs`).
            let name = f.rsplit('/').next().unwrap_or(f);
            let folder = &f[..f.len() - name.len()];
            !map.lines().any(|row| row.contains(&format!("`{f}`")) || (row.contains(&format!("`{folder}")) && row.contains(&format!("`{name}`"))))
        })
        .collect();
    assert!(missing.is_empty(), "files missing from docs/ARCHITECTURE.md's code map: {missing:?}");
}
