//! The image cross-validation of one scene file or built-in figure against POV-Ray and
//! Mitsuba (`texfrac verify --povray --mitsuba`), its report as Python data.

use std::path::PathBuf;

use pyo3::prelude::*;
use texfrac_crossval::{Error, Options, Subject};
use texfrac_render::Step;
use texfrac_scene::FIGURES;

use crate::args::{self, Arg};
use crate::render::Relay;
use crate::{detached, errors};

/// Adds the functions of this module to `m`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    Ok(())
}

/// Verifies one scene against the peers asked for, as `texfrac verify` does: `scene` is
/// a path to a scene file (str or os.PathLike), or figure names a built-in figure
/// instead. povray and mitsuba (False by default) choose the peers, at least one; size is the pixels on
/// the longer side (16 to 2048; None: 512 for a figure, a scene file's own size);
/// out_dir is the report folder, which gets report.json, report.html and a folder of
/// images for the case; strict (False by default) fails what cannot be compared; python is the Python with
/// Mitsuba 3 (None: $TEXFRAC_PYTHON, the nearest .venv, python3); mitsuba_spp (1 by
/// default) Mitsuba's samples a pixel. progress, if given, is called as progress(done, total). Returns the
/// report as report.json holds it (a dict: "cases", "failures", the peers' versions...);
/// it passed when its "failures" list is empty.
#[pyfunction]
#[pyo3(
    signature = (scene=None, *, out_dir, figure=None, povray=None, mitsuba=None, size=None, strict=None, python=None, mitsuba_spp=None, progress=None),
    text_signature = "(scene=None, *, out_dir, figure=None, povray=False, mitsuba=False, size=None, strict=False, python=None, mitsuba_spp=1, progress=None)"
)]
#[allow(clippy::too_many_arguments)]
fn verify<'py>(
    py: Python<'py>,
    scene: Option<Arg<'_, 'py>>,
    out_dir: Arg<'_, 'py>,
    figure: Option<Arg<'_, 'py>>,
    povray: Option<Arg<'_, 'py>>,
    mitsuba: Option<Arg<'_, 'py>>,
    size: Option<Arg<'_, 'py>>,
    strict: Option<Arg<'_, 'py>>,
    python: Option<Arg<'_, 'py>>,
    mitsuba_spp: Option<Arg<'_, 'py>>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut o = Options::full();
    o.subjects = vec![subject(scene, figure)?];
    o.povray = args::optional_flag(povray, "povray")?;
    o.mitsuba = args::optional_flag(mitsuba, "mitsuba")?;
    if !(o.povray || o.mitsuba) {
        return Err(errors::parameter(
            "povray",
            "name the peers to compare with: povray=True and/or mitsuba=True",
        ));
    }
    o.size = size
        .map(|s| args::integer(s, "size", 16..=2048))
        .transpose()?;
    o.strict = args::optional_flag(strict, "strict")?;
    o.python = python.map(|p| path(p, "python")).transpose()?;
    o.mitsuba_spp = args::optional_at_least(mitsuba_spp, "mitsuba_spp", 1)?.unwrap_or(1);
    let dir = path(out_dir, "out_dir")?;
    let progress = Relay::new(progress)?;
    let steps = progress.steps();
    // The peers cannot be stopped half way: on Ctrl-C the run finishes in the background
    // and its report is dropped (see `detached::run`).
    let report = detached::run(
        py,
        None,
        move |_| {
            let record = |s: Step<'_>| steps.record(s);
            let report = texfrac_crossval::run(&o, &dir, &record)?;
            serde_json::to_string(&report).map_err(|e| Error::Io(e.to_string()))
        },
        progress.ticker(),
    )?
    .map_err(|e| failure(&e))?;
    py.import("json")?.call_method1("loads", (report,))
}

/// What to verify: argument `scene` (a path) or `figure` (a built-in figure's name),
/// exactly one of them.
fn subject(scene: Option<Arg<'_, '_>>, figure: Option<Arg<'_, '_>>) -> PyResult<Subject> {
    let figure = figure.map(self::figure).transpose()?;
    match (scene, figure) {
        (Some(scene), None) => {
            if let Ok(text) = args::text(scene, "scene")
                && text.contains('\n')
            {
                return Err(errors::parameter(
                    "scene",
                    &format!(
                        "must be a path to a scene file (the report hashes the file and the \
                         files it reads), got TOML text {}",
                        args::shown(scene)
                    ),
                ));
            }
            Ok(Subject::File(path(scene, "scene")?))
        }
        (None, Some(name)) => Ok(Subject::Figure(name)),
        (Some(_), Some(_)) => Err(errors::parameter(
            "figure",
            "name a scene file or a figure, not both",
        )),
        (None, None) => Err(errors::parameter(
            "scene",
            "name a scene file (scene=PATH) or a built-in figure (figure=NAME)",
        )),
    }
}

/// Argument `figure`: the name of a built-in figure.
fn figure(value: Arg<'_, '_>) -> PyResult<String> {
    let name = args::text(value, "figure")?;
    if texfrac_scene::figure(&name).is_none() {
        let names: Vec<&str> = FIGURES.iter().map(|f| f.name).collect();
        return Err(errors::parameter(
            "figure",
            &format!("no figure named {name:?} (figures: {})", names.join(", ")),
        ));
    }
    Ok(name)
}

/// Argument `field` as a path (a str or an os.PathLike).
fn path(value: Arg<'_, '_>, field: &str) -> PyResult<PathBuf> {
    value.extract().map_err(|_| {
        errors::parameter(
            field,
            &format!(
                "must be a path (str or os.PathLike), got {}",
                args::shown(value)
            ),
        )
    })
}

/// A run that could not finish as the exception Python sees: a bad scene file is a
/// `SceneError`, anything else (a peer missing or failing, a folder that cannot be
/// written) a `VerifyError`, with the command line's message.
fn failure(e: &Error) -> PyErr {
    match e {
        Error::Scene(e) => errors::scene(e),
        e => errors::verify(e.to_string()),
    }
}
