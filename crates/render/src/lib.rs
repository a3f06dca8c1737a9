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
//! its settings name, reporting progress and stopping on request through a [`Control`],
//! which can also ask for a [`Window`] of the image alone (its pixels bit for bit those
//! of the whole image, so an image can be drawn in tiles on many machines).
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
    /// The [`Window`] asked for is empty or reaches outside the image.
    #[error("window {window}: {reason}")]
    Window {
        /// The window asked for.
        window: Window,
        /// What is wrong with it, with the image's size where that matters.
        reason: String,
    },
    /// [`Cancel::cancel`] was called while rendering.
    #[error("interrupted")]
    Cancelled,
}

/// A rectangle of pixels of the image: columns `x .. x + width`, rows `y .. y + height`,
/// row 0 at the top, in the whole image's pixel coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Window {
    /// The first column.
    pub x: u32,
    /// The first row.
    pub y: u32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

impl Window {
    /// The whole of a `width x height` image.
    pub const fn whole(width: u32, height: u32) -> Self {
        Window {
            x: 0,
            y: 0,
            width,
            height,
        }
    }

    /// Pixels in the window.
    pub fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// The index of image pixel `(x, y)` (which must lie in the window) in the window's
    /// own row-major pixels.
    pub(crate) fn index(&self, x: i64, y: i64) -> u32 {
        ((y - i64::from(self.y)) * i64::from(self.width) + (x - i64::from(self.x))) as u32
    }

    /// The window's pixel at `index` of its row-major pixels, in image coordinates.
    pub(crate) fn pixel(&self, index: usize) -> (u32, u32) {
        let w = self.width as usize;
        (self.x + (index % w) as u32, self.y + (index / w) as u32)
    }

    /// The window itself when it is a non-empty part of a `width x height` image, else
    /// [`RenderError::Window`] saying what is wrong.
    fn within(self, width: u32, height: u32) -> Result<Self, RenderError> {
        let refuse = |reason: String| RenderError::Window {
            window: self,
            reason,
        };
        if self.width == 0 || self.height == 0 {
            return Err(refuse("must hold at least one pixel".into()));
        }
        let ends = |start: u32, len: u32| u64::from(start) + u64::from(len);
        if ends(self.x, self.width) > u64::from(width) {
            return Err(refuse(format!(
                "columns {} to {} reach past the image's width {width}",
                self.x,
                ends(self.x, self.width) - 1
            )));
        }
        if ends(self.y, self.height) > u64::from(height) {
            return Err(refuse(format!(
                "rows {} to {} reach past the image's height {height}",
                self.y,
                ends(self.y, self.height) - 1
            )));
        }
        Ok(self)
    }
}

impl std::fmt::Display for Window {
    /// `x = X, y = Y, W x H`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "x = {}, y = {}, {} x {}",
            self.x, self.y, self.width, self.height
        )
    }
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
    window: Option<Window>,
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
            window: None,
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

    /// Draws only `window` of the image: the framebuffer is the window's size, and its
    /// pixels are bit for bit those the same pixels have in the whole image (a pixel's
    /// rays, jitter and pieces depend on its place in the whole image alone). A window
    /// that is empty or reaches outside the image is refused with
    /// [`RenderError::Window`].
    pub fn window(self, window: Window) -> Self {
        Control {
            window: Some(window),
            ..self
        }
    }

    /// The pixels to draw of `settings`' image: the window asked for, checked, or the
    /// whole image.
    fn pixels(&self, settings: &texfrac_scene::RenderSettings) -> Result<Window, RenderError> {
        let (w, h) = (settings.width, settings.height);
        self.window
            .map_or(Ok(Window::whole(w, h)), |win| win.within(w, h))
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
/// the same scene gives the same bits on every run and any number of threads, and a
/// [`Control::window`] of the image the same bits as those pixels of the whole.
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
