//! `texfrac` for Python: the fractal, terrain and rendering libraries as numpy arrays.
//!
//! This crate is the extension module `texfrac._native`, built by maturin
//! (`pip install ./crates/python`) into the `texfrac` package, whose Python half lives in
//! `python/texfrac/` (the public names, the exception classes, type stubs and
//! `texfrac.dask`). Every function calls the same library code as the `texfrac` command
//! line, so the same parameters give the same bits, and every long call runs on a worker
//! thread with the GIL released while the calling thread waits for it and answers Ctrl-C
//! ([`detached`]).
//!
//! # Example
//!
//! ```python
//! import texfrac
//! x = texfrac.fbm(h=0.7, levels=12, seed=1, method="exact")
//! print(x.shape, round(texfrac.hurst_variogram(x), 2))
//! heights = texfrac.terrain_tile(level=20, x0=-3 << 20, z0=7 << 20, n=64, h=0.8)
//! print(heights.shape)
//! ```
//!
//! prints `(4097,) 0.71` and `(65, 65)`; `crates/python/tests/test_docs.py` runs it.

mod args;
mod cache;
mod detached;
mod errors;
mod fractal;
mod render;
mod spheres;
mod verify;

use pyo3::prelude::*;

/// The extension module: the generators, the estimators, the renderer, the
/// cross-validation and the error
/// classes' bridge (the classes themselves are `texfrac._errors`, so they pickle and
/// subclass like any Python exception).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // numpy's C API is looked up when the first array is made; a Ctrl-C pending at that
    // moment (one that arrived just as a call finished) would make the lookup fail for
    // good, so it is made here, at import.
    numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    fractal::register(m)?;
    render::register(m)?;
    spheres::register(m)?;
    verify::register(m)?;
    Ok(())
}
