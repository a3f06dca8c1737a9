//! Helpers shared by texfrac's cross-crate tests: where the reference images live, where
//! failing comparisons leave their evidence, and the source files and manifests that the
//! tidy and packaging tests read.

use std::path::{Path, PathBuf};

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// Every package folder of the workspace: each of `crates/*`, then `tests/`.
pub fn package_dirs() -> Vec<PathBuf> {
    let root = workspace_root();
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    dirs.push(root.join("tests"));
    dirs
}

/// `reference/` at the workspace root.
pub fn reference_dir() -> PathBuf {
    workspace_root().join("reference")
}

/// A directory under `target/` for images written by failing tests, created on demand.
pub fn failure_dir(test: &str) -> PathBuf {
    let d = workspace_root()
        .join("target")
        .join("test-failures")
        .join(test);
    std::fs::create_dir_all(&d).expect("create failure dir");
    d
}

/// `true` when the user asked to rewrite golden images (`TEXFRAC_BLESS=1`).
pub fn blessing() -> bool {
    std::env::var_os("TEXFRAC_BLESS").is_some_and(|v| v == "1")
}

/// The `.rs` files under `dir` (none when it does not exist), skipping `target` and fuzz
/// `corpus` folders.
pub fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for path in entries.map(|e| e.unwrap().path()) {
        if path.is_dir() {
            if !matches!(
                path.file_name().and_then(|n| n.to_str()),
                Some("target" | "corpus")
            ) {
                rust_files(&path, out);
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The manifest of the crate (or workspace) in `dir`.
pub fn manifest(dir: &Path) -> toml::Table {
    let text = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
    text.parse().unwrap()
}

/// Names of a manifest's dependencies of one table (`dependencies`, `dev-dependencies`,
/// `build-dependencies`), target-specific ones included.
pub fn dependency_names(m: &toml::Table, table: &str) -> Vec<String> {
    let mut tables: Vec<&toml::Table> = m
        .get(table)
        .and_then(|t| t.as_table())
        .into_iter()
        .collect();
    if let Some(targets) = m.get("target").and_then(|t| t.as_table()) {
        tables.extend(targets.values().filter_map(|t| t.get(table)?.as_table()));
    }
    tables.iter().flat_map(|t| t.keys().cloned()).collect()
}
