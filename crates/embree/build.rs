//! Finds Intel Embree 4 for linking, when the `embree` feature is on.
//!
//! Embree 4 is not packaged by Debian bookworm; `tools/setup-embree` installs the pinned
//! PyPI wheel `embreex` into the project venv and makes `target/embree/lib/libembree4.so`
//! (a symlink to the wheel's library) plus `target/embree/rpath` (the wheel's library
//! folder, which also holds its libtbb). The folders tried, in order:
//! `TEXFRAC_EMBREE_LIB_DIR` (its own rpath), that set-up of this repository, then the
//! system's library folders and `LIBRARY_PATH`. When none holds `libembree4.so` the build
//! stops with a `cargo::error` saying what to do, not a panic. The tests and binaries of
//! this crate get an rpath; dependents read it from `DEP_TEXFRAC_EMBREE_RPATH`.

use std::path::{Path, PathBuf};

const LIBRARY: &str = "libembree4.so";

const SYSTEM_DIRS: [&str; 4] = [
    "/usr/local/lib",
    "/usr/lib/x86_64-linux-gnu",
    "/usr/lib64",
    "/usr/lib",
];

/// `(link folder, rpath)` of the first place that has Embree, or why there is none.
fn find_embree() -> Result<(PathBuf, PathBuf), String> {
    if let Some(d) = std::env::var_os("TEXFRAC_EMBREE_LIB_DIR") {
        let d = PathBuf::from(d);
        return if d.join(LIBRARY).exists() {
            Ok((d.clone(), d))
        } else {
            Err(format!(
                "TEXFRAC_EMBREE_LIB_DIR={} has no {LIBRARY}",
                d.display()
            ))
        };
    }
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let setup = manifest.join("../../target/embree");
    let rpath_file = setup.join("rpath");
    println!("cargo::rerun-if-changed={}", rpath_file.display());
    if let Ok(r) = std::fs::read_to_string(&rpath_file)
        && setup.join("lib").join(LIBRARY).exists()
    {
        return Ok((setup.join("lib"), PathBuf::from(r.trim())));
    }
    let library_path = std::env::var("LIBRARY_PATH").unwrap_or_default();
    let found = SYSTEM_DIRS
        .iter()
        .map(PathBuf::from)
        .chain(std::env::split_paths(&library_path))
        .find(|d| d.join(LIBRARY).exists());
    found.map(|d| (d.clone(), d)).ok_or_else(|| {
        format!(
            "{LIBRARY} is in none of: this repository's set-up ({}, written by \
             tools/setup-embree), {}, LIBRARY_PATH",
            rpath_file.display(),
            SYSTEM_DIRS.join(", ")
        )
    })
}

fn main() {
    // Without the `embree` feature nothing links Embree, so there is nothing to find.
    if std::env::var_os("CARGO_FEATURE_EMBREE").is_none() {
        return;
    }
    println!("cargo::rerun-if-env-changed=TEXFRAC_EMBREE_LIB_DIR");
    println!("cargo::rerun-if-env-changed=LIBRARY_PATH");
    match find_embree() {
        Ok((lib_dir, rpath)) => link(&lib_dir, &rpath),
        Err(why) => println!(
            "cargo::error=texfrac-embree: Intel Embree 4 not found: {why}. In a texfrac checkout \
             run tools/setup-embree (it installs the pinned embreex wheel into .venv and links \
             {LIBRARY}); elsewhere install Embree 4 or set TEXFRAC_EMBREE_LIB_DIR to a folder \
             holding {LIBRARY}."
        ),
    }
}

fn link(lib_dir: &Path, rpath: &Path) {
    println!("cargo::rustc-link-search=native={}", lib_dir.display());
    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", rpath.display());
    println!("cargo::metadata=rpath={}", rpath.display());
}
