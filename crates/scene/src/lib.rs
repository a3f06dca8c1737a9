#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! What to draw: texfrac's scene model, its TOML format, and the paper's figures.
//!
//! `texfrac-scene` owns the validated scene model ([`Scene`]: camera, render settings,
//! lights, materials with their textures, bumps and mappings, and objects of seven shape
//! kinds: sphere, cylinder, cone, plane, Bezier surface, triangle mesh and fractal
//! terrain), the TOML scene format that is parsed and validated into it (every error names
//! the file, line, column, field and reason; `docs/scene-format.md` lists every key), mesh
//! and patch file IO ([`write_mesh`] and the loaders behind `path` keys), the built-in
//! assets (`builtin:` images and patch files), the built-in figures and plots
//! ([`FIGURES`], [`PLOTS`]), and terrain tile sets ([`tiles`]: written in formats GIS
//! tools and game engines read, checked, and ray-traced as one shape).
//!
//! It must not depend on the renderers (`texfrac-render`), the exporters
//! (`texfrac-export`) or the command line: they read this model, never the other way.

#![warn(missing_docs)]

mod assets;
mod error;
mod figures;
mod file;
pub mod limits;
mod meshio;
mod plots;
mod scene;
pub mod tiles;

pub use error::SceneError;
pub use figures::{FIGURES, Figure, figure};
pub use file::{load_scene, parse_scene, parse_scene_in, read_scene};

/// The scene format's schema: every table and key with its type, default, unit and range
/// (what `docs/scene-format.md` is generated from).
pub mod format {
    pub use crate::file::schema::{Key, TABLES, Table, markdown};
}
pub use meshio::{MeshError, MeshFormat, PlyMesh, write_mesh, write_ply};

/// Entry points for the fuzz targets (`fuzz/`) and their corpus replay test: the
/// loaders that take untrusted bytes, with the same caps the scene loader applies.
#[doc(hidden)]
pub mod fuzzing {
    /// Parses a mesh file's bytes as `ext` (`obj` or `ply`).
    pub fn mesh(bytes: &[u8], ext: &str) -> Result<usize, crate::MeshError> {
        crate::meshio::read_mesh(bytes, ext).map(|m| m.triangles().len())
    }
    /// Parses a Bezier patch file.
    pub fn patches(text: &str) -> Result<usize, crate::MeshError> {
        crate::meshio::read_patches(text).map(|p| p.len())
    }
}
pub use plots::{PLOTS, Plot, fbm_traces, mandelbrot, plot};
pub use scene::{
    CameraSpec, FieldError, MappingError, MappingParam, MappingSpec, Object, Origin,
    PRIORITY_NEEDS_BOUNDS, PRIORITY_NO_TILE_SETS, RenderSettings, Renderer, Scene, SceneMaterial,
    ShapeSpec, VERIFY_LIMITS, VerifyLimit,
};
pub use texfrac_texture::{SurfaceMap, SurfaceParams};

/// The vector types of this crate's API, re-exported so that users need not match
/// glam's version themselves.
pub use glam;
/// The crates whose types the scene model holds (shapes, materials, textures and bumps,
/// terrain parameters, framebuffers of the plots), re-exported for users of the model.
pub use {
    texfrac_fractal as fractal, texfrac_framebuffer as framebuffer, texfrac_geometry as geometry,
    texfrac_shading as shading, texfrac_texture as texture,
};
