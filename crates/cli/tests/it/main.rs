//! The integration tests of texfrac, one module a file, in one test binary: cargo
//! compiles and links them once rather than once a file.

mod cli;
mod common;
mod conveniences;
mod interrupt;
mod limits;
mod mutations;
mod progress;
mod tiles;
