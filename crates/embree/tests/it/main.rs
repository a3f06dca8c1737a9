//! The integration tests of texfrac-embree, one module a file, in one test binary: cargo
//! compiles and links them once rather than once a file.

mod embree;
