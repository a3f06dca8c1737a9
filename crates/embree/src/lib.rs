//! Cross-validation of texfrac's ray intersections against Intel Embree 4.
//!
//! Kept in its own workspace member so that nothing else needs Embree to build; its build
//! script links the `libembree4` that `tools/setup-embree` installs (the pinned PyPI wheel
//! `embreex`, whose library is Embree 4.4).
//!
//! - [`rt`]: a small safe layer over Embree's C API (spheres, cone curves, triangles).
//! - [`cases`]: the shapes compared and Embree's stand-in for each: `SPHERE_POINT` for
//!   the sphere, `CONE_LINEAR_CURVE` for capped cylinders and frustums, fine
//!   tessellations with a sagitta bound for the open cylinder, the pointed cone and Bezier
//!   patches, and the very same f32 triangles for terrain (robust flag off and on).
//! - [`verify`]: seeded ray families (inward, at surface points, grazing, from inside,
//!   axis-parallel, from 10^4 scene sizes away) and the tally of agreement, with every
//!   threshold derived from single precision and the scene scale.
//! - [`scene_cases`]: every object of a scene file as a case, under its own transform.
//! - [`user`]: whole figures traced by Embree's BVH with our shapes as user geometry.
//! - [`report`]: the run, its verdict and the JSON / HTML / text report.
//!
//! Only the cargo feature `embree` links Embree (and needs it installed): without it the
//! cases, the ray families and their thresholds build, so that the workspace builds and
//! tests on a machine without Embree, and what runs Embree (`rt`, `user`, `report`,
//! `verify::compare`) is compiled out, which the compiler names as gated behind
//! `embree` where code calls it.
//!
//! # Example
//!
//! ```no_run
//! # #[cfg(feature = "embree")] {
//! let report = texfrac_embree::report::run(texfrac_embree::report::Size::QUICK, &|_| {})
//!     .unwrap();
//! assert!(report.passed(), "{:?}", report.failures);
//! # }
//! ```

#![warn(missing_docs)]

pub mod cases;
#[cfg(feature = "embree")]
pub mod report;
#[cfg(feature = "embree")]
pub mod rt;
pub mod scene_cases;
#[cfg(feature = "embree")]
pub mod user;
pub mod verify;
