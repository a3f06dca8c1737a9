//! Rust errors as the exception classes of `texfrac._errors`, with the command line's
//! messages and their parts as attributes.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use texfrac_fractal::FractalError;
use texfrac_scene::SceneError;

/// An instance of `texfrac._errors.CLASS(message, **attributes)` as a `PyErr`.
fn raise(
    class: &str,
    message: String,
    attributes: impl FnOnce(&Bound<'_, PyDict>) -> PyResult<()>,
) -> PyErr {
    Python::attach(|py| {
        let build = || -> PyResult<PyErr> {
            let cls = py.import("texfrac._errors")?.getattr(class)?;
            let kwargs = PyDict::new(py);
            attributes(&kwargs)?;
            Ok(PyErr::from_value(cls.call((message,), Some(&kwargs))?))
        };
        // Only a broken installation (no texfrac._errors) fails here: say that instead.
        build().unwrap_or_else(|e| e)
    })
}

/// A bad argument: `ParameterError("FIELD: REASON", field=FIELD)`, the command line's
/// `--FIELD: REASON` without the dashes.
pub fn parameter(field: &str, reason: &str) -> PyErr {
    raise("ParameterError", format!("{field}: {reason}"), |kw| {
        kw.set_item("field", field)
    })
}

/// A generator's refusal, named by the argument it is about: `renames` maps the
/// library's parameter names to the function's argument names where they differ.
pub fn fractal(e: &FractalError, renames: &[(&str, &'static str)]) -> PyErr {
    let field = e.field();
    let argument = renames
        .iter()
        .find(|(name, _)| *name == field)
        .map_or(field, |(_, argument)| *argument);
    parameter(argument, &e.to_string())
}

/// A bad scene: `SceneError` with the file, line, column, field and reason, and the
/// command line's `FILE:LINE:COLUMN: FIELD: REASON` as its message.
pub fn scene(e: &SceneError) -> PyErr {
    raise("SceneError", e.to_string(), |kw| {
        kw.set_item("file", &e.file)?;
        kw.set_item("line", e.position.map(|(line, _)| line))?;
        kw.set_item("column", e.position.map(|(_, column)| column))?;
        kw.set_item("field", &e.field)?;
        kw.set_item("reason", &e.reason)
    })
}

/// A render that could not finish (a tile set that cannot be read, a renderer that
/// cannot draw the scene).
pub fn render(message: String) -> PyErr {
    raise("RenderError", message, |_| Ok(()))
}

/// A verification that could not run (a peer missing or failing, a report folder that
/// cannot be written): `VerifyError` with the command line's message.
pub fn verify(message: String) -> PyErr {
    raise("VerifyError", message, |_| Ok(()))
}
