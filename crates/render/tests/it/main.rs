//! The integration tests of texfrac-render, one module a file. They are compiled into the
//! crate's test harness with its unit tests (`src/lib.rs` includes this file under
//! `cfg(test)`), so cargo links one test binary for the crate, and they use the crate only
//! by its name and public API, as a user's code does.

mod instances;
mod renderers;
mod sphere_sets;
mod windows;
