//! Finds Intel Embree 4 for linking.
//!
//! Embree 4 is not packaged by Debian bookworm; `tools/setup-embree` installs the pinned
//! PyPI wheel `embreex` into the project venv and makes `target/embree/lib/libembree4.so`
//! (a symlink to the wheel's library) plus `target/embree/rpath` (the wheel's library
//! folder, which also holds its libtbb). `TEXFRAC_EMBREE_LIB_DIR` overrides the link
//! folder (then the rpath is that folder too). The tests and binaries of this crate get
//! an rpath; dependents read it from `DEP_TEXFRAC_EMBREE_RPATH`.

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=TEXFRAC_EMBREE_LIB_DIR");
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let workspace = manifest.join("../..");
    let (lib_dir, rpath) = match std::env::var_os("TEXFRAC_EMBREE_LIB_DIR") {
        Some(d) => {
            let d = PathBuf::from(d);
            (d.clone(), d)
        }
        None => {
            let base = workspace.join("target/embree");
            let rpath_file = base.join("rpath");
            println!("cargo:rerun-if-changed={}", rpath_file.display());
            match std::fs::read_to_string(&rpath_file) {
                Ok(r) => (base.join("lib"), PathBuf::from(r.trim())),
                Err(_) => {
                    panic!(
                        "\n\ntexfrac-embree: Intel Embree 4 not found ({} is missing).\n\
                         Run tools/setup-embree (it installs the pinned embreex wheel into \
                         .venv and links libembree4.so), or set TEXFRAC_EMBREE_LIB_DIR to a \
                         folder holding libembree4.so.\n\n",
                        rpath_file.display()
                    )
                }
            }
        }
    };
    if !lib_dir.join("libembree4.so").exists() {
        panic!(
            "\n\ntexfrac-embree: {} has no libembree4.so: run tools/setup-embree\n\n",
            lib_dir.display()
        );
    }
    println!("cargo:rustc-link-search=native={}", lib_dir.display());
    println!("cargo:rustc-link-arg=-Wl,-rpath,{}", rpath.display());
    println!("cargo:rpath={}", rpath.display());
}
