//! The integration tests of texfrac-crossval, one module a file, in one test binary: cargo
//! compiles and links them once rather than once a file.

mod baseline;
mod gate;
mod stored;
