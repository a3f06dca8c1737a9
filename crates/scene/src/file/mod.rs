//! The TOML scene format: parsing, validation and precise error locations.
//!
//! Parsing runs in four steps: the TOML is read into a span-keeping syntax tree (so
//! every later error can point at the text it is about), every tagged table is checked
//! for keys its kind does not take ([`schema`]), the text is deserialised into the file
//! model with serde ([`model`]: unknown keys and arrays of the wrong length are errors),
//! and the model is validated table by table into a [`Scene`].

mod locate;
pub(crate) mod materials;
mod model;
mod objects;
pub(crate) mod schema;
mod tables;

use std::io::Read;

use serde::Deserialize as _;
use std::path::Path;

use toml::de::DeTable;

use crate::error::line_col;
use crate::scene::Scene;
use crate::{SceneError, limits};
use locate::{Ctx, FieldPath};
use model::FileScene;

/// How to bring a scene file under its cap: what makes one that large is inline data.
const SMALLER_SCENE: &str = "keep large data in mesh and image files that the scene names";

/// What is wrong with a sphere `(x, y, z, radius)` by the limits a scene file's `sphere`
/// is held to (its `center` and `radius` keys), if anything: the check every sphere of a
/// set passes, from a point file or from memory ([`Scene::add_spheres`]).
pub fn sphere_problem(&[x, y, z, r]: &[f64; 4]) -> Option<String> {
    let centre = locate::finite3_problem([x, y, z]).map(|why| format!("centre: {why}"));
    centre.or_else(|| locate::positive_problem(r).map(|why| format!("radius: {why}")))
}

/// What is wrong with a colour of a set of spheres (linear RGB), if anything: each
/// component finite and at least 0, as a material's `color`.
pub fn color_problem(c: &[f32; 3]) -> Option<String> {
    let bad = c.iter().find(|v| !v.is_finite() || **v < 0.0)?;
    Some(format!("{bad} is not a finite number >= 0"))
}

/// Parses and validates a scene from TOML `text`; `file` names it in errors, and relative
/// image paths are resolved against the current directory.
pub fn parse_scene(text: &str, file: &str) -> Result<Scene, SceneError> {
    parse_scene_in(text, file, Path::new("."))
}

/// As [`parse_scene`], resolving relative image paths against `base_dir`.
pub fn parse_scene_in(text: &str, file: &str, base_dir: &Path) -> Result<Scene, SceneError> {
    let root = DeTable::parse(text).map_err(|e| toml_error(text, file, &e, None))?;
    let ctx = Ctx::new(file, text, base_dir);
    schema::check_kinds(root.get_ref()).map_err(|w| SceneError {
        file: file.to_owned(),
        position: Some(ctx.lines.line_col(w.offset)),
        field: w.path,
        reason: w.reason,
    })?;
    // The tree goes into the model as it is read (a second tree, kept for the error
    // messages, doubled the memory a large scene takes to load): errors parse the text
    // again to find their fields.
    let raw = FileScene::deserialize(toml::de::Deserializer::from(root))
        .map_err(|e| toml_error(text, file, &e, Some(&ctx)))?;
    validate(&ctx, raw)
}

/// Reads, parses and validates the scene file at `path`.
pub fn load_scene(path: &Path) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let meta =
        std::fs::metadata(path).map_err(|e| unreadable(&file, format!("cannot read: {e}")))?;
    if meta.len() > limits::MAX_FILE_BYTES {
        return Err(unreadable(
            &file,
            format!(
                "file is {} bytes, over the cap of {} bytes for scene files {}",
                meta.len(),
                limits::MAX_FILE_BYTES,
                limits::within(SMALLER_SCENE)
            ),
        ));
    }
    let reader =
        std::fs::File::open(path).map_err(|e| unreadable(&file, format!("cannot read: {e}")))?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    read_scene(reader, &file, dir)
}

/// Reads a scene from `reader` (at most the cap for scene files), then parses and
/// validates it as [`parse_scene_in`] does; `file` names it in errors (`<stdin>` for
/// standard input, say) and relative paths resolve against `base_dir`.
pub fn read_scene(reader: impl Read, file: &str, base_dir: &Path) -> Result<Scene, SceneError> {
    let cap = limits::MAX_FILE_BYTES;
    let mut bytes = Vec::new();
    reader
        .take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| unreadable(file, format!("cannot read: {e}")))?;
    if bytes.len() as u64 > cap {
        return Err(unreadable(
            file,
            format!(
                "over the cap of {cap} bytes for scene files {}",
                limits::within(SMALLER_SCENE)
            ),
        ));
    }
    let text =
        String::from_utf8(bytes).map_err(|e| unreadable(file, format!("not UTF-8 text: {e}")))?;
    parse_scene_in(&text, file, base_dir)
}

/// An error about `file` as a whole.
fn unreadable(file: &str, reason: String) -> SceneError {
    SceneError {
        file: file.to_owned(),
        position: None,
        field: String::new(),
        reason,
    }
}

fn toml_error(text: &str, file: &str, e: &toml::de::Error, ctx: Option<&Ctx<'_>>) -> SceneError {
    let span = e.span();
    let field = match (ctx, &span) {
        (Some(c), Some(s)) => c.path_at(s.start).render(),
        _ => String::new(),
    };
    SceneError {
        file: file.to_owned(),
        position: span.map(|s| line_col(text, s.start)),
        field,
        reason: e.message().trim().to_owned(),
    }
}

fn validate(ctx: &Ctx<'_>, raw: FileScene) -> Result<Scene, SceneError> {
    let root = FieldPath::default();
    let rp = root.key("render");
    let camera = tables::camera(ctx, &root.key("camera"), &raw.camera)?;
    let settings = tables::render_settings(ctx, &rp, &raw.render)?;
    let (background, ambient) = tables::environment(ctx, &rp, &raw.render)?;
    let lights = tables::lights(ctx, &root.key("light"), &raw.light)?;
    let mut materials = materials::materials(ctx, &root.key("material"), &raw.material)?;
    let tables = (&raw.object[..], &raw.instance[..]);
    let objects = objects::objects(ctx, &root, tables, &settings, &mut materials)?;
    let verify = tables::verify(ctx, &root.key("verify"), &raw.verify)?;
    Ok(Scene {
        camera,
        settings,
        background,
        ambient,
        lights,
        materials,
        objects,
        verify,
        inputs: ctx.inputs.take(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Objects' origins come from the spans serde hands the model; they must be where the
    /// span tree puts each `object[i]`, however the array is written.
    #[test]
    fn origins_are_where_the_tree_puts_each_object() {
        let text = "[camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 40.0\n\
                    \n[[object]]\nshape = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n\
                    \n  [[object]]   # indented\n  shape = \"sphere\"\n  radius = 2.0\n\
                    center = [1.0, 0.0, 0.0]\n";
        let inline = "object = [{ shape = \"sphere\", center = [0.0, 0.0, 0.0], radius = 1.0 },\n  \
                      { shape = \"sphere\", center = [1.0, 0.0, 0.0], radius = 2.0 }]\n\
                      [camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 40.0\n";
        for text in [text, inline] {
            let scene = parse_scene(text, "s.toml").unwrap();
            let ctx = Ctx::new("s.toml", text, Path::new("."));
            let objects = FieldPath::default().key("object");
            for (i, o) in scene.objects.iter().enumerate() {
                let want = ctx.origin(&objects.index(i));
                assert_eq!(o.origin.as_ref(), Some(&want), "object {i} of\n{text}");
            }
        }
    }
}
