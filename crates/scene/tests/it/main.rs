//! The integration tests of texfrac-scene, one module a file, in one binary.

mod scene_errors;
mod scene_format;
