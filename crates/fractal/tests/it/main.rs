//! The integration tests of texfrac-fractal, one module a file, in one test binary: cargo
//! compiles and links them once rather than once a file.

mod dimension;
mod properties;
mod statistics;
mod terrain;
mod tiles;
