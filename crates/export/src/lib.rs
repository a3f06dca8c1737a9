#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! Other renderers' scene files from texfrac's scene model: POV-Ray 3.7 and Mitsuba 3.
//!
//! `texfrac-export` writes what a [`texfrac_scene::Scene`] describes for two independent
//! renderers, so that the cross-validation can compare their images with texfrac's:
//! [`to_povray`] (POV-Ray's scene language: analytic quadrics clipped to their azimuth
//! ranges, Bezier patches and meshes as `mesh2`, Phong finishes, textures and height
//! tables as 16-bit linear PNGs read through function patterns, Blinn bumps as function
//! normals) and [`to_mitsuba`] (Mitsuba's XML: an AOV scene and a diffuse-only scene with
//! tessellated parts as PLY files carrying our `(u, v)`, bumps as `bumpmap` bitmaps).
//! Each export is a main file plus side files, written together by one bundle writer
//! (each file atomically). What a renderer cannot show faithfully is refused with an
//! [`ExportError::Unsupported`] listing every [`Refusal`] of the scene with the object's
//! name and place in its file, never approximated.
//!
//! It reads the scene model only: it must not depend on the renderers or the command line.

#![warn(missing_docs)]

mod bundle;
mod mitsuba;
mod povray;

pub use mitsuba::{
    ExportBitmap, ExportMesh, MITSUBA_NEAR_CLIP, MitsubaExport, MitsubaMode, MitsubaOptions,
    analytic_sphere, to_mitsuba, written_as_analytic_spheres,
};
pub use povray::{PovExport, PovImage, to_povray};

/// The vector types of this crate's API, re-exported so that users need not match
/// glam's version themselves.
pub use glam;
/// The crate of the scene model the exporters read.
pub use texfrac_scene as scene;

use texfrac_framebuffer::FramebufferError;

/// Something in a scene that a renderer cannot show faithfully, and where it is.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}{object}: {what} cannot be exported to {renderer}", origin.as_ref().map(|o| format!("{o}: ")).unwrap_or_default())]
pub struct Refusal {
    /// The renderer (`POV-Ray`, `Mitsuba`).
    pub renderer: &'static str,
    /// The object's name.
    pub object: String,
    /// Where the scene file describes the object.
    pub origin: Option<texfrac_scene::Origin>,
    /// What it has.
    pub what: String,
}

/// Why a scene could not be exported or written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// What the renderer cannot show faithfully: every refusal of the scene, in file
    /// order, one a line.
    #[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n"))]
    Unsupported(Vec<Refusal>),
    /// A file could not be written.
    #[error(transparent)]
    Write(#[from] FramebufferError),
}
