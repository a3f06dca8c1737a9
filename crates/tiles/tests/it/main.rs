//! The integration tests of texfrac-tiles, one module a file, in one binary.

mod tiles;
