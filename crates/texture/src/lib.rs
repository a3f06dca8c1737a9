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
//!
//! # Example: map, sample, bump
//! ```
//! use std::f64::consts::PI;
//! use glam::{DVec2, DVec3};
//! use texfrac_texture::{blinn_normal, Bump, LinearMap, Texture, TextureLayer, Wrap};
//!
//! // The paper's red-and-white grid on the half cylinder -pi <= theta <= 0, 0 <= h <= 2.
//! let map = LinearMap::paper_cylinder(2.0).unwrap();
//! let red = DVec3::new(0.8, 0.05, 0.05);
//! let grid = Texture::grid(DVec2::new(8.0, 4.0), 0.12, red, DVec3::ONE).unwrap();
//! let layer = TextureLayer { texture: grid, weight: 0.75, wrap: Wrap::Clamp };
//! // A point on a grid line (theta = -pi, the texture's left edge) is mostly red.
//! let xy = map.to_texture(DVec2::new(-PI, 1.3));
//! let c = layer.blend(DVec3::splat(0.5), xy);
//! assert!(c.x > 0.6 && c.y < 0.2);
//!
//! // The paper's bump F = K1 sin(K2 theta) sin(K2 phi) on a sphere of radius 1, seen at
//! // theta = 0.2, phi = 0.3 (paper's coordinates: P = (cos t cos p, sin t cos p, sin p)).
//! let (t, p) = (0.2f64, 0.3f64);
//! let p_theta = DVec3::new(-t.sin() * p.cos(), t.cos() * p.cos(), 0.0);
//! let p_phi = DVec3::new(-t.cos() * p.sin(), -t.sin() * p.sin(), p.cos());
//! let n = p_theta.cross(p_phi).normalize();
//! let (_f, grad) = Bump::Sine { k1: 0.05, k2: 8.0 }.eval(DVec2::new(t, p), &map);
//! let bumped = blinn_normal(p_theta, p_phi, n, grad.x, grad.y);
//! assert!((bumped.length() - 1.0).abs() < 1e-12 && bumped.dot(n) > 0.9);
//! ```

#![warn(missing_docs)]

mod bump;
mod error;
mod grid;
mod mapping;
mod placement;
mod ramp;
mod sample;
mod table;

pub use bump::{Bump, blinn_normal, paper_sphere_d};
pub use error::TextureError;
pub use mapping::{LinearMap, Wrap};
pub use placement::{SurfaceMap, SurfaceParams};
pub use ramp::ColorRamp;
pub use sample::{Filter, ImageTexture, Texture};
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
}
