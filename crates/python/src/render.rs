//! Rendering a scene file (or its text) into numpy arrays of colour and AOVs.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{Element, IntoPyArray};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use texfrac_framebuffer::{Framebuffer, Pixel};
use texfrac_render::{Control, RenderError, Step, Window};
use texfrac_scene::{Renderer, Scene};

use crate::args::{self, Arg};
use crate::spheres::Spheres;
use crate::{detached, errors};

/// Adds the functions of this module to `m`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(render_cached, m)?)?;
    m.add_function(wrap_pyfunction!(settings, m)?)?;
    Ok(())
}

/// Loads argument `scene`: the TOML text of a scene (a str with a line break), or a path
/// to a scene file (a str or an os.PathLike).
fn load(scene: Arg<'_, '_>) -> PyResult<Scene> {
    let loaded = if let Ok(text) = scene.cast::<PyString>() {
        load_str(text.to_str()?)
    } else {
        let path: PathBuf = scene.extract().map_err(|_| {
            errors::parameter(
                "scene",
                &format!(
                    "must be a path to a scene file (str or os.PathLike) or a scene's TOML \
                     text, got {}",
                    args::shown(scene)
                ),
            )
        })?;
        texfrac_scene::load_scene(&path)
    };
    loaded.map_err(|e| errors::scene(&e))
}

/// A scene from a str: TOML text when it has a line break, else a path.
fn load_str(text: &str) -> Result<Scene, texfrac_scene::SceneError> {
    if text.contains('\n') {
        texfrac_scene::parse_scene(text, "<string>")
    } else {
        texfrac_scene::load_scene(text.as_ref())
    }
}

fn renderer(name: &str) -> PyResult<Renderer> {
    match name {
        "raytrace" => Ok(Renderer::Raytrace),
        "priority" => Ok(Renderer::Priority),
        other => Err(errors::parameter(
            "renderer",
            &format!("must be raytrace or priority, got {other:?}"),
        )),
    }
}

/// Renders a scene: `scene` is a path to a scene file (str or os.PathLike) or the TOML
/// text of one (any str with a line break; relative paths in it resolve against the
/// working directory, and errors name it "<string>"). width, height, spp and renderer
/// ("raytrace" or "priority") override the scene's [render] table; None keeps it.
/// window = (x, y, width, height), if given, renders only those columns x .. x + width
/// and rows y .. y + height of the image: the arrays are the window's size, and bit for
/// bit those pixels of the whole image. progress, if given, is called as
/// progress(done, total) from the calling thread while the render runs. Returns
/// (color, aovs): color is a (height, width, 3) float32 array of linear RGB, row 0 at
/// the top; aovs holds "depth" (height, width) float32 (0 on a miss), "normal"
/// (height, width, 3) float32, "uv" (height, width, 2) float32 and "id" (height, width)
/// uint32 (object index + 1, 0 for the background): the channels of
/// `texfrac render --exr`, bit for bit. objects, if given, is a list of sets made by
/// texfrac.spheres, added to the scene after its own objects.
#[pyfunction]
#[pyo3(signature = (scene, width=None, height=None, spp=None, renderer=None, *, window=None, progress=None, threads=None, objects=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn render<'py>(
    py: Python<'py>,
    scene: Arg<'_, 'py>,
    width: Option<Arg<'_, 'py>>,
    height: Option<Arg<'_, 'py>>,
    spp: Option<Arg<'_, 'py>>,
    renderer: Option<Arg<'_, 'py>>,
    window: Option<Arg<'_, 'py>>,
    progress: Option<Bound<'py, PyAny>>,
    threads: Option<Arg<'_, 'py>>,
    objects: Option<Arg<'_, 'py>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let window = window.map(self::window).transpose()?;
    let progress = Relay::new(progress)?;
    let threads = args::optional_at_least(threads, "threads", 1)?;
    let mut scene = settled(scene, (width, height, spp), renderer)?;
    if let Some(objects) = objects {
        add_objects(&mut scene, objects)?;
    }
    drawn(py, Arc::new(scene), window, progress, threads)
}

/// `render` of a scene given as texfrac.dask hands it to its tasks (`source` an absolute
/// path or TOML text), the scene kept between calls while its source, the overrides and
/// the files it was read from are unchanged (see `cache.rs`): the windows of one image
/// load it once a worker process.
#[pyfunction]
#[pyo3(name = "_render_cached", signature = (source, width, height, spp, renderer, *, window, threads))]
#[allow(clippy::too_many_arguments)]
fn render_cached<'py>(
    py: Python<'py>,
    source: String,
    width: Option<u32>,
    height: Option<u32>,
    spp: Option<u32>,
    renderer: Option<String>,
    window: Arg<'_, 'py>,
    threads: Arg<'_, 'py>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let window = Some(self::window(window)?);
    let threads = args::optional_at_least(Some(threads), "threads", 1)?;
    let text = source.contains('\n');
    let key = crate::cache::Key {
        source: source.clone(),
        overrides: (width, height, spp, renderer.clone()),
        cwd: text.then(|| std::env::current_dir().ok()).flatten(),
    };
    let file = (!text).then(|| PathBuf::from(&source));
    let scene = crate::cache::scene(key, file, || {
        let given = PyString::new(py, &source);
        let numbers = (width, height, spp).into_pyobject(py)?;
        let (w, h, s) = (
            numbers.get_item(0)?,
            numbers.get_item(1)?,
            numbers.get_item(2)?,
        );
        let r = renderer.map(|r| PyString::new(py, &r).into_any());
        let given = given.into_any();
        settled(&given, (Some(&w), Some(&h), Some(&s)), r.as_ref())
    })?;
    drawn(py, scene, window, Relay::new(None)?, threads)
}

/// Draws `scene` (a `window` of it, if given) on `threads` threads off the interpreter,
/// reporting to `progress`: `render`'s colour and AOV arrays.
fn drawn<'py>(
    py: Python<'py>,
    scene: Arc<Scene>,
    window: Option<Window>,
    progress: Relay<'py>,
    threads: Option<usize>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let steps = progress.steps();
    let fb = detached::run(
        py,
        threads,
        move |cancel| {
            let record = |s: Step<'_>| steps.record(s);
            let mut control = Control::new().progress(&record).cancel(cancel);
            if let Some(w) = window {
                control = control.window(w);
            }
            texfrac_render::render(&scene, &control).map(|(fb, _)| fb)
        },
        progress.ticker(),
    )?
    .map_err(|e| match e {
        RenderError::Cancelled => errors::render("interrupted".into()),
        RenderError::Window { window, reason } => {
            errors::parameter("window", &format!("{window}: {reason}"))
        }
        e => errors::render(e.to_string()),
    })?;
    arrays(py, &fb)
}

/// Adds argument `objects` (a list of `texfrac.spheres` sets) to `scene`, after its own.
fn add_objects(scene: &mut Scene, objects: Arg<'_, '_>) -> PyResult<()> {
    let refuse = |got: String| {
        let wanted = "must be a list of texfrac.spheres(...) sets";
        errors::parameter("objects", &format!("{wanted}, got {got}"))
    };
    let list: Vec<Bound<'_, PyAny>> = objects
        .extract()
        .map_err(|_| refuse(args::shown(objects)))?;
    for item in &list {
        let s = item
            .cast::<Spheres>()
            .map_err(|_| refuse(format!("an item {}", args::shown(item))))?
            .get();
        let material = s.material.as_deref();
        (scene.add_spheres(s.name.clone(), s.set.clone(), s.colors.clone(), material))
            .map_err(|why| errors::parameter("objects", &format!("{}: {why}", s.name)))?;
    }
    Ok(())
}

/// The scene's render settings after the same overrides as `render`: a dict of its
/// "width", "height", "spp" and "renderer". texfrac.dask asks for them to lay out its
/// tiles (and to raise a bad scene's error before building any task).
#[pyfunction]
#[pyo3(name = "_settings", signature = (scene, width=None, height=None, spp=None, renderer=None))]
fn settings<'py>(
    py: Python<'py>,
    scene: Arg<'_, 'py>,
    width: Option<Arg<'_, 'py>>,
    height: Option<Arg<'_, 'py>>,
    spp: Option<Arg<'_, 'py>>,
    renderer: Option<Arg<'_, 'py>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = settled(scene, (width, height, spp), renderer)?.settings;
    let out = PyDict::new(py);
    out.set_item("width", s.width)?;
    out.set_item("height", s.height)?;
    out.set_item("spp", s.spp)?;
    let name = match s.renderer {
        Renderer::Raytrace => "raytrace",
        Renderer::Priority => "priority",
    };
    out.set_item("renderer", name)?;
    Ok(out)
}

/// The scene of argument `scene` with the size, samples and renderer overrides applied,
/// each checked with the error the command line gives.
fn settled(
    scene: Arg<'_, '_>,
    (width, height, spp): (
        Option<Arg<'_, '_>>,
        Option<Arg<'_, '_>>,
        Option<Arg<'_, '_>>,
    ),
    renderer: Option<Arg<'_, '_>>,
) -> PyResult<Scene> {
    let width = args::optional_at_least(width, "width", 1)?;
    let height = args::optional_at_least(height, "height", 1)?;
    let spp = args::optional_at_least(spp, "spp", 1)?;
    let renderer = args::optional_text(renderer, "renderer")?
        .map(|r| self::renderer(&r))
        .transpose()?;
    overridden(load(scene)?, (width, height, spp), renderer)
}

/// `scene` with the size, samples and renderer overrides applied, each checked with the
/// error the command line gives.
fn overridden(
    mut scene: Scene,
    (width, height, spp): (Option<u32>, Option<u32>, Option<u32>),
    renderer: Option<Renderer>,
) -> PyResult<Scene> {
    scene
        .override_settings(width, height, spp)
        .map_err(|e| errors::parameter(e.field, &e.reason))?;
    if let Some(r) = renderer {
        scene.settings.renderer = r;
    }
    Ok(scene)
}

/// Argument `window`: four integers (x, y, width, height) of at least 0. Whether they lie
/// in the image is the renderer's check, which knows the image's size.
fn window(value: Arg<'_, '_>) -> PyResult<Window> {
    let [x, y, width, height] =
        args::integers_exactly::<u32, 4>(value, "window", 0, "(x, y, width, height)")?;
    Ok(Window {
        x,
        y,
        width,
        height,
    })
}

/// How far long work has come, handed from its worker thread to the calling thread:
/// steps done and in all.
#[derive(Default)]
pub struct Steps(AtomicU64, AtomicU64);

impl Steps {
    /// Keeps the work's latest step.
    pub fn record(&self, s: Step<'_>) {
        self.1.store(s.total, Ordering::Relaxed);
        self.0.store(s.done, Ordering::Relaxed);
    }

    fn now(&self) -> (u64, u64) {
        (
            self.0.load(Ordering::Relaxed),
            self.1.load(Ordering::Relaxed),
        )
    }
}

/// A `progress` argument and the steps it is told of: the work records its steps from
/// its thread, and the calling thread calls `progress(done, total)` when they change.
pub struct Relay<'py> {
    callback: Option<Bound<'py, PyAny>>,
    steps: Arc<Steps>,
}

impl<'py> Relay<'py> {
    /// Checks argument `progress` (None or a function).
    pub fn new(progress: Option<Bound<'py, PyAny>>) -> PyResult<Self> {
        if let Some(p) = progress.as_ref().filter(|p| !p.is_callable()) {
            return Err(errors::parameter(
                "progress",
                &format!(
                    "must be a function called as progress(done, total), got {}",
                    args::shown(p)
                ),
            ));
        }
        Ok(Relay {
            callback: progress,
            steps: Arc::default(),
        })
    }

    /// Where the work records its steps.
    pub fn steps(&self) -> Arc<Steps> {
        Arc::clone(&self.steps)
    }

    /// The `tick` of [`detached::run`]: calls `progress` with the latest step when it
    /// changed since the last call.
    pub fn ticker(self) -> impl FnMut(Python<'_>) -> PyResult<()> + 'py {
        let mut last = (0, 0);
        move |_| {
            let Some(callback) = &self.callback else {
                return Ok(());
            };
            let now = self.steps.now();
            if now != last && now.1 > 0 {
                last = now;
                callback.call1(now)?;
            }
            Ok(())
        }
    }
}

/// `values`, one a pixel and channel in row-major order, as an `(h, w)` array (one
/// channel) or an `(h, w, channels)` one that owns their buffer.
fn image<'py, T: Element>(
    py: Python<'py>,
    (h, w): (usize, usize),
    channels: usize,
    values: Vec<T>,
) -> Bound<'py, PyAny> {
    let shape = if channels == 1 {
        IxDyn(&[h, w])
    } else {
        IxDyn(&[h, w, channels])
    };
    ArrayD::from_shape_vec(shape, values)
        .expect("one value a pixel and channel")
        .into_pyarray(py)
        .into_any()
}

/// The framebuffer as a colour array and a dict of AOV arrays.
fn arrays<'py>(
    py: Python<'py>,
    fb: &Framebuffer,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let size = (fb.height() as usize, fb.width() as usize);
    let px = fb.pixels();
    let plane = |channels: usize, take: fn(&Pixel) -> &[f32]| {
        let values = px.iter().flat_map(|p| take(p).iter().copied()).collect();
        image(py, size, channels, values)
    };
    let aovs = PyDict::new(py);
    aovs.set_item("depth", plane(1, |p| std::slice::from_ref(&p.depth)))?;
    aovs.set_item("normal", plane(3, |p| &p.normal))?;
    aovs.set_item("uv", plane(2, |p| &p.uv))?;
    aovs.set_item("id", image(py, size, 1, px.iter().map(|p| p.id).collect()))?;
    Ok((plane(3, |p| &p.color), aovs))
}
