//! The integration tests of texfrac-shading, one module a file, in one test binary: cargo
//! compiles and links them once rather than once a file.

mod common;
mod differentials;
mod whitted;
