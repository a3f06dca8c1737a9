//! Gives the benchmark binary an rpath to the folder holding Embree's library (which
//! `texfrac-embree`'s build script found; see `tools/setup-embree`).

fn main() {
    if let Ok(dir) = std::env::var("DEP_TEXFRAC_EMBREE_RPATH") {
        println!("cargo:rustc-link-arg-bins=-Wl,-rpath,{dir}");
    }
}
