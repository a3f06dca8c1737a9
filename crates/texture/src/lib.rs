#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! Texture mapping and Blinn bump mapping (section 3 of the paper).
//!
//! `texfrac-texture` owns texture samples ([`Texture`]: grid, checker, image with
//! nearest or bilinear filtering, sRGB decoded to linear), the paper's linear maps between
//! texture space `[0, 1]^2` and a surface's parameters ([`LinearMap`]), wrap modes
//! ([`Wrap`]), the blend of texture and surface colour ([`TextureLayer`]), perturbation
//! functions `F` ([`Bump`]: closed form, lookup table) and Blinn's perturbed normal
//! ([`blinn_normal`]). It sees a surface only through its parameters, `P_u`, `P_v` and its
//! outward normal, never through a shape's internals, and depends on no other texfrac
//! crate.

#![warn(missing_docs)]

mod bump;
mod error;
mod footprint;
mod grid;
mod mapping;
mod mip;
mod pattern;
mod placement;
mod polygon;
mod ramp;
mod sample;
mod table;

// The integration tests (tests/it) build into this crate's one test binary beside its unit
// tests, and reach the crate by its name, as a user's code does.
#[cfg(test)]
extern crate self as texfrac_texture;
#[cfg(test)]
#[path = "../tests/it/main.rs"]
mod it;

pub use bump::{Bump, SineFilter, TableFilter, blinn_normal, paper_sphere_d};
pub use error::TextureError;
pub use footprint::Footprint;
pub use mapping::{LinearMap, Wrap};
pub use mip::MAX_ANISOTROPY;
pub use placement::{SurfaceMap, SurfaceParams};
pub use ramp::ColorRamp;
pub use sample::{Filter, ImageTexture, PatternFilter, Texture};
pub use table::HeightTable;

/// The vector types of this crate's API, re-exported so that users need not match
/// glam's version themselves.
pub use glam;

use glam::{DVec2, DVec3};

/// A texture laid on a surface: its colour is blended with the surface's own colour by a
/// weighted average, `(1 - weight) Od + weight T`, so the surface still reads as smooth
/// (the paper's texture mapping of smooth surfaces).
#[derive(Clone, Debug, PartialEq)]
pub struct TextureLayer {
    /// The sample.
    pub texture: Texture,
    /// Weight of the texture colour, in `[0, 1]`.
    pub weight: f64,
    /// What happens outside the texture square.
    pub wrap: Wrap,
}

impl TextureLayer {
    /// Surface colour `base` with the texture at texture point `xy` blended in.
    pub fn blend(&self, base: DVec3, xy: DVec2) -> DVec3 {
        base.lerp(self.texture.sample(xy, self.wrap), self.weight)
    }

    /// [`TextureLayer::blend`] with the texture read over the footprint `fp` (in texture
    /// space) by its filter.
    pub fn blend_filtered(&self, base: DVec3, xy: DVec2, fp: &Footprint) -> DVec3 {
        base.lerp(self.texture.filtered(xy, fp, self.wrap), self.weight)
    }
}
