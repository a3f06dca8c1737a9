#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! Phong's illumination model, lights, materials and the rules for secondary rays.
//!
//! `texfrac-shading` owns [`Material`], [`Light`], the Phong model of the paper
//!
//! `I = ka Ia Od + sum_lights Il [kd Od max(N.L, 0) + ks max(R.V, 0)^n]`
//!
//! (with `R` the light direction mirrored about the normal, `V` the direction to the eye,
//! `Od` the object's colour, white highlights), shadow rays that never re-hit their own
//! surface, and optional mirror reflection and refraction with a depth limit
//! ([`Whitted`]). It sees the scene only through the [`World`] trait and knows nothing of
//! files or scene formats.
//!
//! Conventions: colour is linear RGB (`DVec3`); point lights do not fall off with
//! distance (as in the paper and POV-Ray's default); surfaces are shaded two-sided (the
//! normal is turned toward the viewer), and a light on the far side of the surface from
//! the viewer contributes nothing. Shadow rays treat every object as opaque.

#![warn(missing_docs)]

mod light;
mod material;
mod phong;
mod whitted;

// The integration tests (tests/it) build into this crate's one test binary beside its unit
// tests, and reach the crate by its name, as a user's code does.
#[cfg(test)]
extern crate self as texfrac_shading;
#[cfg(test)]
#[path = "../tests/it/main.rs"]
mod it;

pub use light::Light;
pub use material::{Material, MaterialError};
pub use phong::{BumpShading, bump_shadowing, phong, reflect, refract};
pub use whitted::{Whitted, World};

/// The vector types of this crate's API, re-exported so that users need not match
/// glam's version themselves.
pub use glam;
/// The crate of the rays and hits this crate's [`World`] trait speaks in.
pub use texfrac_geometry as geometry;
