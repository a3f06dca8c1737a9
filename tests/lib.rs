//! Helpers shared by texfrac's cross-crate tests: where the reference images live and
//! where failing comparisons leave their evidence.

use std::path::PathBuf;

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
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
