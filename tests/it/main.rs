//! The workspace's cross-crate tests, one module a file, in one test binary: cargo
//! compiles and links them once rather than once a file.

mod bump_first_order;
mod figure_properties;
mod fuzz_corpus;
mod golden;
mod harnesses;
mod numerics;
mod packaging;
mod readme_example;
mod renderer_agreement;
// The one switch for the long tests, shared with texfrac-texture's tests (this crate is
// not published, so it may read a file of another crate).
#[path = "../../crates/texture/tests/it/slow.rs"]
mod slow;
mod tidy;
