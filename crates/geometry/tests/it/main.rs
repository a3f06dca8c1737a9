//! The integration tests of texfrac-geometry, one module a file, in one test binary: cargo
//! compiles and links them once rather than once a file.

mod acne;
mod bezier_vs_mesh;
mod heightfield;
mod parts;
mod shape_properties;
