//! What to draw: texfrac's scene model, its TOML format, and the paper's figures.
//!
//! `texfrac-scene` owns the validated scene model ([`Scene`]: camera, render settings,
//! lights, materials with their textures, bumps and mappings, and objects of seven shape
//! kinds: sphere, cylinder, cone, plane, Bezier surface, triangle mesh and fractal
//! terrain), the TOML scene format that is parsed and validated into it (every error names
//! the file, line, column, field and reason; `docs/scene-format.md` lists every key), mesh
//! and patch file IO ([`write_mesh`] and the loaders behind `path` keys), the built-in
//! assets (`builtin:` images and patch files), and the built-in figures and plots
//! ([`FIGURES`], [`PLOTS`]).
//!
//! It must not depend on the renderers (`texfrac-render`), the exporters
//! (`texfrac-export`) or the command line: they read this model, never the other way.
//!
//! # Example
//! ```
//! let text = r#"
//! [camera]
//! eye = [0.0, 0.0, 5.0]
//! look_at = [0.0, 0.0, 0.0]
//! fov_deg = 40.0
//! [render]
//! width = 16
//! height = 16
//! [[light]]
//! type = "point"
//! position = [3.0, 3.0, 5.0]
//! [[object]]
//! shape = "sphere"
//! radius = 1.0
//! "#;
//! let scene = texfrac_scene::parse_scene(text, "example.toml").unwrap();
//! assert_eq!(scene.objects[0].spec.kind(), "sphere");
//! assert_eq!(scene.settings.width, 16);
//!
//! let err = texfrac_scene::parse_scene(&text.replace("radius = 1.0", "radius = -1.0"), "bad.toml")
//!     .unwrap_err();
//! assert_eq!(err.to_string(), "bad.toml:14:10: object[0].radius: must be positive and finite, got -1");
//! ```

#![warn(missing_docs)]

mod assets;
mod error;
mod figures;
mod file;
pub mod limits;
mod meshio;
mod plots;
mod scene;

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
    PRIORITY_NEEDS_BOUNDS, RenderSettings, Renderer, Scene, SceneMaterial, ShapeSpec, VERIFY_LIMITS,
    VerifyLimit,
};
pub use texfrac_texture::{SurfaceMap, SurfaceParams};

/// The vector types of this crate's API, re-exported so that users need not match
/// glam's version themselves.
pub use glam;
