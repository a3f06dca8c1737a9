#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! What to draw: texfrac's scene model, its TOML format, and the paper's figures.
//!
//! `texfrac-scene` owns the validated scene model ([`Scene`]: camera, render settings,
//! lights, materials with their textures, bumps and mappings, and objects of eight shape
//! kinds: sphere, cylinder, cone, plane, Bezier surface, triangle mesh, fractal terrain
//! and terrain tile set), the TOML scene format that is parsed and validated into it
//! (every error names the file, line, column, field and reason; `docs/scene-format.md`
//! lists every key), the built-in assets (`builtin:` images and patch files) and the
//! built-in figures ([`FIGURES`]). Mesh and patch files are read by `texfrac-meshio`, tile
//! sets by `texfrac-tiles`.
//!
//! It must not depend on the renderers (`texfrac-render`), the exporters
//! (`texfrac-export`) or the command line: they read this model, never the other way.
//! What does not need the model (file formats, tile sets) lives below it, in
//! `texfrac-meshio` and `texfrac-tiles`.

#![warn(missing_docs)]

mod assets;
mod error;
mod figures;
mod file;
pub mod limits;
mod scene;

// The integration tests (tests/it) build into this crate's one test binary beside its unit
// tests, and reach the crate by its name, as a user's code does.
#[cfg(test)]
extern crate self as texfrac_scene;
#[cfg(test)]
#[path = "../tests/it/main.rs"]
mod it;

pub use error::SceneError;
pub use figures::{FIGURES, Figure, figure};
pub use file::{
    color_problem, load_scene, parse_scene, parse_scene_in, read_scene, sphere_problem,
};

/// The scene format's schema: every table and key with its type, default, unit and range
/// (what `docs/scene-format.md` is generated from).
pub mod format {
    pub use crate::file::schema::{Key, TABLES, Table, markdown};
}
pub use scene::{
    CameraSpec, FieldError, Instance, MappingError, MappingParam, MappingSpec, Object, Origin,
    PRIORITY_NEEDS_BOUNDS, PRIORITY_NO_SPHERE_SETS, PRIORITY_NO_TILE_SETS, RenderSettings,
    Renderer, Scene, SceneMaterial, ShapeSpec, VERIFY_LIMITS, VerifyLimit,
};
pub use texfrac_texture::{SurfaceMap, SurfaceParams};

/// The vector types of this crate's API, re-exported so that users need not match
/// glam's version themselves.
pub use glam;
/// The crates whose types the scene model holds (shapes, materials, textures and bumps,
/// terrain parameters), re-exported for users of the model.
pub use {
    texfrac_fractal as fractal, texfrac_geometry as geometry, texfrac_shading as shading,
    texfrac_texture as texture,
};
