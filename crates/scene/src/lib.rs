//! Scenes, the paper's figures as built-in scenes, and the renderer.
//!
//! `texfrac-scene` owns the scene description (a TOML file format with serde, validated
//! into a [`Scene`] with errors that name the file, line, column, field and reason), the
//! built-in figure scenes ([`FIGURES`]) and the ray-tracing renderer ([`render`]). It
//! ties the other crates together but knows nothing of command lines or terminals: the
//! renderer reports progress through a callback.
//!
//! # Scene files
//! ```toml
//! [camera]
//! eye = [0.0, 2.0, 8.0]
//! look_at = [0.0, 1.0, 0.0]
//! fov_deg = 40.0                 # vertical field of view, degrees
//!
//! [render]                       # all optional
//! width = 320
//! height = 240
//! spp = 4
//!
//! [[light]]
//! type = "point"                 # or "directional" with `direction`
//! position = [-5.0, 8.0, 6.0]
//!
//! [material.red]
//! color = [0.8, 0.1, 0.1]        # linear RGB; also ka kd ks shininess reflect transmit ior
//!
//! [[object]]
//! shape = "sphere"               # sphere, cylinder, cone, plane
//! center = [0.0, 1.0, 0.0]
//! radius = 1.0
//! material = "red"
//! transform = { rotate_deg = [0.0, 30.0, 0.0] }   # also translate, scale
//! ```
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
//! let (fb, stats) = texfrac_scene::render(&scene, &|_, _| {}).unwrap();
//! assert_eq!(fb.get(8, 8).id, 1); // the sphere covers the centre
//! assert_eq!(fb.get(0, 0).id, 0); // background in the corner
//! assert_eq!(stats.non_finite, 0);
//!
//! let err = texfrac_scene::parse_scene(&text.replace("radius = 1.0", "radius = -1.0"), "bad.toml")
//!     .unwrap_err();
//! assert_eq!(err.to_string(), "bad.toml:14:10: object[0].radius: must be positive and finite, got -1");
//! ```

#![warn(missing_docs)]

mod assets;
mod error;
mod export;
mod figures;
mod file;
pub mod limits;
mod meshio;
mod mitsuba;
mod plots;
mod priority;
mod render;
mod scene;

pub use error::SceneError;
pub use export::{ExportError, PovExport, PovImage, to_povray};
pub use figures::{FIGURES, Figure, figure};
pub use file::{load_scene, parse_scene, parse_scene_in};
pub use meshio::{MeshFormat, write_mesh};
pub use mitsuba::{
    ExportBitmap, ExportMesh, MITSUBA_NEAR_CLIP, MitsubaExport, MitsubaMode, MitsubaOptions,
    to_mitsuba,
};

/// Entry points for the fuzz targets (`fuzz/`) and their corpus replay test: the
/// loaders that take untrusted bytes, with the same caps the scene loader applies.
#[doc(hidden)]
pub mod fuzzing {
    /// Parses a mesh file's bytes as `ext` (`obj` or `ply`).
    pub fn mesh(bytes: &[u8], ext: &str) -> Result<usize, String> {
        crate::meshio::read_mesh(bytes, ext).map(|m| m.triangles().len())
    }
    /// Parses a Bezier patch file.
    pub fn patches(text: &str) -> Result<usize, String> {
        crate::meshio::read_patches(text).map(|p| p.len())
    }
}
pub use plots::{PLOTS, Plot, fbm_traces, mandelbrot, plot};
pub use priority::{render_priority, render_priority_cancellable};

/// Renders `scene` with the renderer its settings name ([`Renderer`]).
pub fn render_scene(
    scene: &Scene,
    progress: &(dyn Fn(u32, u32) + Sync),
) -> Result<(texfrac_framebuffer::Framebuffer, RenderStats), RenderError> {
    render_scene_cancellable(scene, progress, &Cancel::new())
}

/// [`render_scene`] that stops early, with [`RenderError::Cancelled`], once `cancel` is
/// set (the CLI sets it on Ctrl-C).
pub fn render_scene_cancellable(
    scene: &Scene,
    progress: &(dyn Fn(u32, u32) + Sync),
    cancel: &Cancel,
) -> Result<(texfrac_framebuffer::Framebuffer, RenderStats), RenderError> {
    match scene.settings.renderer {
        Renderer::Raytrace => render_cancellable(scene, progress, cancel),
        Renderer::Priority => render_priority_cancellable(scene, progress, cancel),
    }
}
pub use render::{Cancel, RenderError, RenderStats, render, render_cancellable, strata};
pub use scene::{
    CameraSpec, MappingSpec, Object, RenderSettings, Renderer, Scene, SceneMaterial, ShapeSpec,
    SurfaceMap, SurfaceParams,
};
