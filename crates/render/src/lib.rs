#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! How to draw: texfrac's two renderers over a scene model.
//!
//! `texfrac-render` owns [`SceneWorld`] (the scene's objects in a bounding volume
//! hierarchy, with the shading step's bump mapping and texture lookups: the
//! `texfrac_shading::World` every renderer shades through), the Whitted ray tracer (a ray
//! or several jittered rays through every pixel) and the paper's visible-priority renderer
//! (every surface split through its own `(u, v)` into sub-pixel pieces, nearest piece
//! kept per pixel). [`render`] is the one entry point: it draws a scene with the renderer
//! its settings name, reporting progress and stopping on request through a [`Control`].
//!
//! It reads the scene model of `texfrac-scene` and must not depend on the scene file
//! format's internals, the exporters or the command line.

#![warn(missing_docs)]

mod priority;
mod raytrace;
mod world;

// The integration tests (tests/it) build into this crate's one test binary beside its unit
// tests, and reach the crate by its name, as a user's code does.
#[cfg(test)]
extern crate self as texfrac_render;
#[cfg(test)]
#[path = "../tests/it/main.rs"]
mod it;

use std::sync::atomic::{AtomicBool, Ordering};

use texfrac_framebuffer::Framebuffer;
use texfrac_geometry::{Camera, GeometryError};
use texfrac_scene::Scene;
use texfrac_shading::Whitted;

pub use raytrace::strata;
pub use texfrac_scene::Renderer;
pub use world::SceneWorld;

/// The vector types of this crate's API, re-exported so that users need not match
/// glam's version themselves.
pub use glam;
/// The crates of what a render reads (the scene model) and writes (the framebuffer).
pub use {texfrac_framebuffer as framebuffer, texfrac_scene as scene};

/// What one render did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Rays shot from the camera (ray tracing: one through each pixel centre, plus `spp`
    /// jittered ones a pixel when `spp > 1`; visible priority: none).
    pub primary_rays: u64,
    /// Surface pieces drawn (visible priority: one for each pixel centre each surface
    /// covers, hidden or not; 0 for ray tracing).
    pub pieces: u64,
    /// Samples whose radiance was NaN or infinite and was written as black. Always 0
    /// unless there is a bug; tests assert it.
    pub non_finite: u64,
}

/// Why a render could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The render settings broke a limit.
    #[error("render.{}", .0)]
    Settings(texfrac_scene::FieldError),
    /// The camera could not be built.
    #[error("camera: {0}")]
    Camera(#[from] GeometryError),
    /// The scene holds something this renderer cannot draw.
    #[error("{object}: {reason}")]
    Unsupported {
        /// The object's name.
        object: String,
        /// Why.
        reason: &'static str,
    },
    /// A tile of a terrain tile set could not be read while rendering (the image would
    /// miss it).
    #[error("{object}: {reason}")]
    TileSet {
        /// The object's name.
        object: String,
        /// The tile's error.
        reason: String,
    },
    /// [`Cancel::cancel`] was called while rendering.
    #[error("interrupted")]
    Cancelled,
}

/// A flag that asks a running render to stop (set it from a signal handler or another
/// thread); renderers check it before every pixel (ray tracing) or piece of surface work
/// (visible priority) and return [`RenderError::Cancelled`].
#[derive(Debug, Default)]
pub struct Cancel(AtomicBool);

impl Cancel {
    /// A clear flag.
    pub const fn new() -> Self {
        Cancel(AtomicBool::new(false))
    }

    /// Asks the render to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`Cancel::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// How far long work has come: `done` of `total` steps, the current or last one named by
/// `what`. Renders count rows (ray tracing) or surface tasks (visible priority); the
/// cross-validations count their renders and cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step<'a> {
    /// Steps finished.
    pub done: u64,
    /// Steps in all.
    pub total: u64,
    /// What the steps are, or which one runs.
    pub what: &'a str,
}

/// Where progress goes: one callback shape for renders and the cross-validations alike,
/// called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(Step<'_>) + Sync);

static NEVER: Cancel = Cancel::new();

/// How a caller steers a render: where progress goes, what stops it, and how objects
/// are searched.
#[derive(Clone, Copy)]
pub struct Control<'a> {
    progress: Option<Progress<'a>>,
    cancel: &'a Cancel,
    linear_scan: bool,
    renderer: Option<Renderer>,
}

impl Default for Control<'_> {
    fn default() -> Self {
        Self::new()
    }
}

impl<'a> Control<'a> {
    /// No progress reports, no cancelling, objects in a BVH.
    pub fn new() -> Self {
        Control {
            progress: None,
            cancel: &NEVER,
            linear_scan: false,
            renderer: None,
        }
    }

    /// Reports progress to `progress`.
    pub fn progress(self, progress: Progress<'a>) -> Self {
        Control {
            progress: Some(progress),
            ..self
        }
    }

    /// Stops with [`RenderError::Cancelled`] once `cancel` is set.
    pub fn cancel(self, cancel: &'a Cancel) -> Self {
        Control { cancel, ..self }
    }

    /// Tests every object's bounds in turn instead of walking the BVH: the reference the
    /// BVH must agree with bit for bit (tests and `tools/bench` use it).
    pub fn linear_scan(self, on: bool) -> Self {
        Control {
            linear_scan: on,
            ..self
        }
    }

    /// Draws with `renderer` instead of the one the scene's settings name.
    pub fn renderer(self, renderer: Renderer) -> Self {
        Control {
            renderer: Some(renderer),
            ..self
        }
    }

    fn report(&self, done: u64, total: u64, what: &str) {
        if let Some(p) = self.progress {
            p(Step { done, total, what });
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel.is_cancelled()
    }

    fn world<'s>(&self, scene: &'s Scene) -> SceneWorld<'s> {
        if self.linear_scan {
            SceneWorld::linear(scene)
        } else {
            SceneWorld::new(scene)
        }
    }
}

/// Renders `scene` at its settings with the renderer they name ([`Renderer`]), or the
/// one [`Control::renderer`] chose.
///
/// Both renderers give each pixel linear colour and the AOVs of the surface point it
/// shows (depth, shading normal, `(u, v)`, object id + 1), and both are deterministic:
/// the same scene gives the same bits on every run and any number of threads.
pub fn render(
    scene: &Scene,
    control: &Control<'_>,
) -> Result<(Framebuffer, RenderStats), RenderError> {
    let out = match control.renderer.unwrap_or(scene.settings.renderer) {
        Renderer::Raytrace => raytrace::render(scene, control),
        Renderer::Priority => priority::render(scene, control),
    }?;
    // A tile that could not be read was hit by nothing: the image is not the scene's.
    for o in &scene.objects {
        if let texfrac_scene::ShapeSpec::TileSet { shape, .. } = &o.spec
            && let Some(e) = shape.failure()
        {
            return Err(RenderError::TileSet {
                object: o.name.clone(),
                reason: e.to_string(),
            });
        }
    }
    Ok(out)
}

/// Checks the settings and builds the camera and the tracer both renderers use.
fn prepare(scene: &Scene) -> Result<(Camera, Whitted), RenderError> {
    let s = scene.settings;
    s.check().map_err(RenderError::Settings)?;
    let tracer = Whitted {
        max_depth: s.max_depth,
        shadows: s.shadows,
        bump: s.bump_shading,
    };
    Ok((scene.build_camera()?, tracer))
}
