//! The TOML scene format: parsing, validation and precise error locations.
//!
//! Parsing runs in three steps: the TOML is read into a span-keeping syntax tree (so
//! every later error can point at the text it is about), deserialised into the file model
//! with serde (unknown keys are errors), then validated field by field into a [`Scene`].

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use glam::{DVec2, DVec3};
use serde::Deserialize;
use texfrac_geometry::{Caps, ThetaRange, Transform};
use texfrac_shading::{Light, Material};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::line_col;
use crate::scene::{
    CameraSpec, MappingSpec, Object, PRIORITY_NEEDS_BOUNDS, RenderSettings, Renderer, Scene,
    SceneMaterial, ShapeSpec, SurfaceMap,
};
use crate::{SceneError, limits};
use std::path::PathBuf;
use std::sync::Arc;
use texfrac_texture::{
    Bump, ColorRamp, Filter, HeightTable, ImageTexture, Texture, TextureError, TextureLayer, Wrap,
};

// ---- the file model -----------------------------------------------------------------

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileScene {
    camera: FileCamera,
    #[serde(default)]
    render: FileRender,
    #[serde(default)]
    light: Vec<FileLight>,
    #[serde(default)]
    material: BTreeMap<String, FileMaterial>,
    #[serde(default)]
    object: Vec<FileObject>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileCamera {
    eye: [f64; 3],
    look_at: [f64; 3],
    up: Option<[f64; 3]>,
    fov_deg: f64,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct FileRender {
    width: Option<u32>,
    height: Option<u32>,
    spp: Option<u32>,
    max_depth: Option<u32>,
    seed: Option<u64>,
    shadows: Option<bool>,
    renderer: Option<String>,
    background: Option<[f64; 3]>,
    ambient: Option<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileLight {
    #[serde(rename = "type")]
    kind: String,
    position: Option<[f64; 3]>,
    direction: Option<[f64; 3]>,
    color: Option<[f64; 3]>,
    intensity: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileMaterial {
    color: Option<[f64; 3]>,
    ka: Option<f64>,
    kd: Option<f64>,
    ks: Option<f64>,
    shininess: Option<f64>,
    reflect: Option<f64>,
    transmit: Option<f64>,
    ior: Option<f64>,
    texture: Option<FileTexture>,
    bump: Option<FileBump>,
    mapping: Option<FileMapping>,
    ramp: Option<Vec<[f64; 4]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileTexture {
    #[serde(rename = "type")]
    kind: String,
    weight: Option<f64>,
    wrap: Option<String>,
    cells: Option<[f64; 2]>,
    line_width: Option<f64>,
    line_color: Option<[f64; 3]>,
    fill_color: Option<[f64; 3]>,
    colors: Option<[[f64; 3]; 2]>,
    path: Option<String>,
    filter: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileBump {
    #[serde(rename = "type")]
    kind: String,
    k1: Option<f64>,
    k2: Option<f64>,
    amplitude: Option<f64>,
    path: Option<String>,
    wrap: Option<String>,
    seed: Option<u64>,
    h: Option<f64>,
    levels: Option<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileMapping {
    theta_deg: Option<[f64; 2]>,
    phi_deg: Option<[f64; 2]>,
    h: Option<[f64; 2]>,
    u: Option<[f64; 2]>,
    v: Option<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileTransform {
    translate: Option<[f64; 3]>,
    rotate_deg: Option<[f64; 3]>,
    scale: Option<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileObject {
    shape: String,
    name: Option<String>,
    material: Option<String>,
    transform: Option<FileTransform>,
    center: Option<[f64; 3]>,
    radius: Option<f64>,
    theta_deg: Option<[f64; 2]>,
    base: Option<[f64; 3]>,
    axis: Option<[f64; 3]>,
    caps: Option<String>,
    radius_base: Option<f64>,
    radius_top: Option<f64>,
    point: Option<[f64; 3]>,
    normal: Option<[f64; 3]>,
    size: Option<[f64; 2]>,
    patches: Option<Vec<Vec<[f64; 3]>>>,
    path: Option<String>,
    h: Option<f64>,
    levels: Option<u32>,
    seed: Option<u64>,
    sigma: Option<f64>,
    schedule: Option<String>,
    sea_level: Option<f64>,
}

impl FileObject {
    /// Names of the shape-specific keys that are present.
    fn present_keys(&self) -> Vec<&'static str> {
        let pairs = [
            ("center", self.center.is_some()),
            ("radius", self.radius.is_some()),
            ("theta_deg", self.theta_deg.is_some()),
            ("base", self.base.is_some()),
            ("axis", self.axis.is_some()),
            ("caps", self.caps.is_some()),
            ("radius_base", self.radius_base.is_some()),
            ("radius_top", self.radius_top.is_some()),
            ("point", self.point.is_some()),
            ("normal", self.normal.is_some()),
            ("size", self.size.is_some()),
            ("patches", self.patches.is_some()),
            ("path", self.path.is_some()),
            ("h", self.h.is_some()),
            ("levels", self.levels.is_some()),
            ("seed", self.seed.is_some()),
            ("sigma", self.sigma.is_some()),
            ("schedule", self.schedule.is_some()),
            ("sea_level", self.sea_level.is_some()),
        ];
        pairs.iter().filter(|p| p.1).map(|p| p.0).collect()
    }
}

/// Keys each shape accepts, beyond `shape`, `name`, `material` and `transform`.
const SHAPE_KEYS: [(&str, &[&str]); 7] = [
    ("bezier", &["patches", "path"]),
    ("mesh", &["path"]),
    ("sphere", &["center", "radius", "theta_deg"]),
    ("cylinder", &["base", "axis", "radius", "caps", "theta_deg"]),
    (
        "cone",
        &[
            "base",
            "axis",
            "radius_base",
            "radius_top",
            "caps",
            "theta_deg",
        ],
    ),
    ("plane", &["point", "normal", "size"]),
    (
        "terrain",
        &[
            "center",
            "size",
            "h",
            "levels",
            "seed",
            "sigma",
            "schedule",
            "sea_level",
        ],
    ),
];

// ---- locating fields in the text ------------------------------------------------------

/// One step of a field path.
#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Index(usize),
}

/// A dotted field path such as `object[2].radius`.
#[derive(Clone, Debug, Default)]
struct FieldPath(Vec<Seg>);

impl FieldPath {
    fn key(&self, k: &str) -> FieldPath {
        let mut p = self.clone();
        p.0.push(Seg::Key(k.to_owned()));
        p
    }
    fn index(&self, i: usize) -> FieldPath {
        let mut p = self.clone();
        p.0.push(Seg::Index(i));
        p
    }
    fn render(&self) -> String {
        let mut s = String::new();
        for seg in &self.0 {
            match seg {
                Seg::Key(k) if s.is_empty() => s.push_str(k),
                Seg::Key(k) => {
                    let _ = write!(s, ".{k}");
                }
                Seg::Index(i) => {
                    let _ = write!(s, "[{i}]");
                }
            }
        }
        s
    }
}

/// Error context: the file's name and text and its span-keeping syntax tree.
struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
    root: &'a Spanned<DeTable<'a>>,
    /// Directory that relative image paths are resolved against.
    base_dir: &'a Path,
}

fn table_get<'t, 'i>(t: &'t DeTable<'i>, key: &str) -> Option<&'t Spanned<DeValue<'i>>> {
    t.iter()
        .find(|(k, _)| k.get_ref().as_ref() == key)
        .map(|(_, v)| v)
}

impl Ctx<'_> {
    /// Span of the deepest existing prefix of `path`.
    fn span_of(&self, path: &FieldPath) -> std::ops::Range<usize> {
        let mut span = self.root.span();
        let mut cur: Option<&Spanned<DeValue<'_>>> = None;
        for seg in &path.0 {
            let next = match (seg, cur.map(|v| v.get_ref())) {
                (Seg::Key(k), None) => table_get(self.root.get_ref(), k),
                (Seg::Key(k), Some(DeValue::Table(t))) => table_get(t, k),
                (Seg::Index(i), Some(DeValue::Array(a))) => a.get(*i),
                _ => None,
            };
            match next {
                Some(v) => {
                    span = v.span();
                    cur = Some(v);
                }
                None => break,
            }
        }
        span
    }

    /// Field path of the deepest key (or array element) whose key or value text contains
    /// byte `offset`. Every branch is searched: a `[table]` header's span does not cover
    /// the keys under it.
    fn path_at(&self, offset: usize) -> FieldPath {
        fn search_table(t: &DeTable<'_>, offset: usize, path: &mut FieldPath) -> bool {
            t.iter().any(|(k, child)| {
                path.0.push(Seg::Key(k.get_ref().to_string()));
                let found = search(child.get_ref(), offset, path)
                    || k.span().contains(&offset)
                    || child.span().contains(&offset);
                if !found {
                    path.0.pop();
                }
                found
            })
        }
        fn search(v: &DeValue<'_>, offset: usize, path: &mut FieldPath) -> bool {
            match v {
                DeValue::Table(t) => search_table(t, offset, path),
                DeValue::Array(a) => a.iter().enumerate().any(|(i, child)| {
                    path.0.push(Seg::Index(i));
                    let found =
                        search(child.get_ref(), offset, path) || child.span().contains(&offset);
                    if !found {
                        path.0.pop();
                    }
                    found
                }),
                _ => false,
            }
        }
        let mut path = FieldPath::default();
        search_table(self.root.get_ref(), offset, &mut path);
        path
    }

    fn err(&self, path: &FieldPath, reason: impl Into<String>) -> SceneError {
        let span = self.span_of(path);
        SceneError {
            file: self.file.to_owned(),
            position: Some(line_col(self.text, span.start)),
            field: path.render(),
            reason: reason.into(),
        }
    }

    fn finite3(&self, path: &FieldPath, v: [f64; 3]) -> Result<DVec3, SceneError> {
        match v.iter().position(|c| !c.is_finite()) {
            Some(i) => Err(self.err(path, format!("component {i} must be finite, got {}", v[i]))),
            None => Ok(DVec3::from_array(v)),
        }
    }

    fn nonzero3(&self, path: &FieldPath, v: [f64; 3]) -> Result<DVec3, SceneError> {
        let d = self.finite3(path, v)?;
        if d.length_squared() == 0.0 || !d.length_squared().is_finite() {
            return Err(self.err(path, "must be a non-zero vector"));
        }
        Ok(d)
    }

    fn color(&self, path: &FieldPath, v: [f64; 3]) -> Result<DVec3, SceneError> {
        match v.iter().position(|c| !(c.is_finite() && *c >= 0.0)) {
            Some(i) => Err(self.err(
                path,
                format!(
                    "component {i} must be finite and non-negative, got {}",
                    v[i]
                ),
            )),
            None => Ok(DVec3::from_array(v)),
        }
    }

    fn positive(&self, path: &FieldPath, v: f64) -> Result<f64, SceneError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(path, format!("must be positive and finite, got {v}")))
        }
    }

    fn non_negative(&self, path: &FieldPath, v: f64) -> Result<f64, SceneError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(path, format!("must be non-negative and finite, got {v}")))
        }
    }

    /// Fails on the first key of `keys` that is present, saying it does not apply to
    /// `what` (for example "a checker texture").
    fn forbid(
        &self,
        parent: &FieldPath,
        what: &str,
        keys: &[(&str, bool)],
    ) -> Result<(), SceneError> {
        match keys.iter().find(|k| k.1) {
            Some((k, _)) => Err(self.err(&parent.key(k), format!("does not apply to {what}"))),
            None => Ok(()),
        }
    }

    fn at_most(
        &self,
        path: &FieldPath,
        what: &str,
        n: usize,
        cap: usize,
    ) -> Result<(), SceneError> {
        if n > cap {
            return Err(self.err(
                path,
                format!("{n} {what} is over the cap of {cap} {}", limits::RAISE),
            ));
        }
        Ok(())
    }

    fn required<T: Copy>(
        &self,
        path: &FieldPath,
        v: Option<T>,
        what: &str,
    ) -> Result<T, SceneError> {
        v.ok_or_else(|| self.err(path, format!("missing field `{what}`")))
    }
}

// ---- parsing and validation -----------------------------------------------------------

/// Parses and validates a scene from TOML `text`; `file` names it in errors, and relative
/// image paths are resolved against the current directory.
pub fn parse_scene(text: &str, file: &str) -> Result<Scene, SceneError> {
    parse_scene_in(text, file, Path::new("."))
}

/// As [`parse_scene`], resolving relative image paths against `base_dir`.
pub fn parse_scene_in(text: &str, file: &str, base_dir: &Path) -> Result<Scene, SceneError> {
    let root = DeTable::parse(text).map_err(|e| toml_error(text, file, &e, None))?;
    let ctx = Ctx {
        file,
        text,
        root: &root,
        base_dir,
    };
    let raw: FileScene =
        toml::from_str(text).map_err(|e| toml_error(text, file, &e, Some(&ctx)))?;
    validate(&ctx, raw)
}

/// Reads, parses and validates the scene file at `path`.
pub fn load_scene(path: &Path) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let fail = |reason: String| SceneError {
        file: file.clone(),
        position: None,
        field: String::new(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    if meta.len() > limits::MAX_FILE_BYTES {
        return Err(fail(format!(
            "file is {} bytes, over the cap of {} bytes for scene files {}",
            meta.len(),
            limits::MAX_FILE_BYTES,
            limits::RAISE
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| fail(format!("not UTF-8 text: {e}")))?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parse_scene_in(&text, &file, dir)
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

    // Camera.
    let cp = root.key("camera");
    let camera = CameraSpec {
        eye: ctx.finite3(&cp.key("eye"), raw.camera.eye)?,
        look_at: ctx.finite3(&cp.key("look_at"), raw.camera.look_at)?,
        up: ctx.nonzero3(&cp.key("up"), raw.camera.up.unwrap_or([0.0, 1.0, 0.0]))?,
        fov_deg: raw.camera.fov_deg,
    };
    let fov = camera.fov_deg;
    if !(fov > 0.0 && fov < 180.0) {
        return Err(ctx.err(
            &cp.key("fov_deg"),
            format!(
                "vertical field of view must lie strictly between 0 and 180 degrees, got {fov}"
            ),
        ));
    }
    let view = camera.look_at - camera.eye;
    if view.length_squared() == 0.0 {
        return Err(ctx.err(&cp.key("look_at"), "must differ from `eye`"));
    }
    if view.normalize().cross(camera.up.normalize()).length() < 1e-9 {
        return Err(ctx.err(&cp.key("up"), "must not be parallel to the view direction"));
    }

    // Render settings.
    let rp = root.key("render");
    let d = RenderSettings::default();
    let r = &raw.render;
    let settings = RenderSettings {
        width: r.width.unwrap_or(d.width),
        height: r.height.unwrap_or(d.height),
        spp: r.spp.unwrap_or(d.spp),
        max_depth: r.max_depth.unwrap_or(d.max_depth),
        seed: r.seed.unwrap_or(d.seed),
        shadows: r.shadows.unwrap_or(d.shadows),
        renderer: match r.renderer.as_deref() {
            None | Some("raytrace") => Renderer::Raytrace,
            Some("priority") => Renderer::Priority,
            Some(other) => {
                return Err(ctx.err(
                    &rp.key("renderer"),
                    format!("unknown renderer `{other}`, expected `raytrace` or `priority`"),
                ));
            }
        },
    };
    settings
        .check()
        .map_err(|e| ctx.err(&rp.key(e.field), e.reason))?;
    let background = ctx.color(&rp.key("background"), r.background.unwrap_or([0.0; 3]))?;
    let ambient = ctx.color(&rp.key("ambient"), r.ambient.unwrap_or([1.0; 3]))?;

    // Lights.
    ctx.at_most(
        &root.key("light"),
        "lights",
        raw.light.len(),
        limits::MAX_LIGHTS,
    )?;
    let mut lights = Vec::with_capacity(raw.light.len());
    for (i, l) in raw.light.iter().enumerate() {
        let lp = root.key("light").index(i);
        let color = ctx.color(&lp.key("color"), l.color.unwrap_or([1.0; 3]))?;
        let intensity = ctx.non_negative(&lp.key("intensity"), l.intensity.unwrap_or(1.0))?;
        let what = format!("a {} light", l.kind);
        lights.push(match l.kind.as_str() {
            "point" => {
                ctx.forbid(&lp, &what, &[("direction", l.direction.is_some())])?;
                let pos = ctx.required(&lp, l.position, "position")?;
                Light::Point {
                    position: ctx.finite3(&lp.key("position"), pos)?,
                    intensity: color * intensity,
                }
            }
            "directional" => {
                ctx.forbid(&lp, &what, &[("position", l.position.is_some())])?;
                let dir = ctx.required(&lp, l.direction, "direction")?;
                Light::Directional {
                    direction: ctx.nonzero3(&lp.key("direction"), dir)?,
                    intensity: color * intensity,
                }
            }
            other => {
                return Err(ctx.err(
                    &lp.key("type"),
                    format!("unknown light type `{other}`, expected `point` or `directional`"),
                ));
            }
        });
    }

    // Materials: every named one, then a default for objects that name none.
    let mut materials = Vec::with_capacity(raw.material.len() + 1);
    for (name, m) in &raw.material {
        let mp = root.key("material").key(name);
        let def = Material::default();
        let mat = Material {
            color: ctx.color(&mp.key("color"), m.color.unwrap_or(def.color.to_array()))?,
            ka: m.ka.unwrap_or(def.ka),
            kd: m.kd.unwrap_or(def.kd),
            ks: m.ks.unwrap_or(def.ks),
            shininess: m.shininess.unwrap_or(def.shininess),
            reflect: m.reflect.unwrap_or(def.reflect),
            transmit: m.transmit.unwrap_or(def.transmit),
            ior: m.ior.unwrap_or(def.ior),
        };
        mat.validate()
            .map_err(|e| ctx.err(&mp.key(e.field), format!("{}, got {}", e.reason, e.value)))?;
        let texture = match &m.texture {
            Some(t) => Some(texture_layer(ctx, &mp.key("texture"), t)?),
            None => None,
        };
        let bump = match &m.bump {
            Some(b) => Some(bump_fn(ctx, &mp.key("bump"), b)?),
            None => None,
        };
        let mapping = match &m.mapping {
            Some(mm) => mapping_spec(ctx, &mp.key("mapping"), mm)?,
            None => MappingSpec::default(),
        };
        let ramp = match &m.ramp {
            Some(stops) => {
                let rp = mp.key("ramp");
                if m.texture.is_some() {
                    return Err(ctx.err(&rp, "a material takes a texture or a ramp, not both"));
                }
                let mut v = Vec::with_capacity(stops.len());
                for (k, st) in stops.iter().enumerate() {
                    let sp = rp.index(k);
                    if !st[0].is_finite() {
                        return Err(ctx.err(&sp, format!("height must be finite, got {}", st[0])));
                    }
                    if k > 0 && st[0] <= stops[k - 1][0] {
                        return Err(ctx.err(
                            &sp,
                            format!(
                                "heights must increase: {} follows {}",
                                st[0],
                                stops[k - 1][0]
                            ),
                        ));
                    }
                    v.push((st[0], ctx.color(&sp, [st[1], st[2], st[3]])?));
                }
                Some(ColorRamp::new(v).map_err(|e| ctx.err(&rp, e.to_string()))?)
            }
            None => None,
        };
        materials.push(SceneMaterial {
            name: name.clone(),
            phong: mat,
            texture,
            bump,
            mapping,
            ramp,
        });
    }

    // Objects.
    ctx.at_most(
        &root.key("object"),
        "objects",
        raw.object.len(),
        limits::MAX_OBJECTS,
    )?;
    let mut objects = Vec::with_capacity(raw.object.len());
    for (i, o) in raw.object.iter().enumerate() {
        let op = root.key("object").index(i);
        let material = match &o.material {
            Some(name) => materials
                .iter()
                .position(|m| m.name == *name)
                .ok_or_else(|| {
                    let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
                    ctx.err(
                        &op.key("material"),
                        format!(
                            "no material named `{name}` (defined: {})",
                            list_or_none(&known)
                        ),
                    )
                })?,
            None => default_material(&mut materials),
        };
        let spec = shape_spec(ctx, &op, o)?;
        if settings.renderer == Renderer::Priority && !spec.is_bounded() {
            return Err(ctx.err(&op.key("size"), PRIORITY_NEEDS_BOUNDS));
        }
        let transform = match &o.transform {
            Some(t) => transform(ctx, &op.key("transform"), t)?,
            None => Transform::IDENTITY,
        };
        let name = o.name.clone().unwrap_or_else(|| format!("object[{i}]"));
        let m = &materials[material];
        let surface = if m.texture.is_some() || m.bump.is_some() {
            let map = m.mapping.resolve(&spec).map_err(|e| {
                ctx.err(
                    &root
                        .key("material")
                        .key(&m.name)
                        .key("mapping")
                        .key(e.field),
                    format!("{} (used by {name})", e.reason),
                )
            })?;
            Some(SurfaceMap {
                params: spec.params(),
                map,
            })
        } else {
            None
        };
        let kind = spec.kind();
        let obj = Object::new(name, spec, transform, material, surface)
            .map_err(|e| ctx.err(&op, format!("invalid {kind}: {e}")))?;
        objects.push(obj);
    }

    Ok(Scene {
        camera,
        settings,
        background,
        ambient,
        lights,
        materials,
        objects,
    })
}

fn list_or_none(names: &[&str]) -> String {
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    }
}

/// Index of the implicit default material, adding it on first use.
fn default_material(materials: &mut Vec<SceneMaterial>) -> usize {
    const NAME: &str = "<default>";
    if let Some(i) = materials.iter().position(|m| m.name == NAME) {
        return i;
    }
    materials.push(SceneMaterial {
        name: NAME.to_owned(),
        phong: Material::default(),
        texture: None,
        bump: None,
        mapping: MappingSpec::default(),
        ramp: None,
    });
    materials.len() - 1
}

fn wrap_mode(
    ctx: &Ctx<'_>,
    path: &FieldPath,
    w: &Option<String>,
    default: Wrap,
) -> Result<Wrap, SceneError> {
    Ok(match w.as_deref() {
        None => default,
        Some("repeat") => Wrap::Repeat,
        Some("clamp") => Wrap::Clamp,
        Some("mirror") => Wrap::Mirror,
        Some(other) => {
            return Err(ctx.err(
                path,
                format!("unknown wrap `{other}`, expected `repeat`, `clamp` or `mirror`"),
            ));
        }
    })
}

/// Reads the bytes of image `name` (see [`file_bytes`]).
fn image_bytes(
    ctx: &Ctx<'_>,
    path: &FieldPath,
    name: &str,
) -> Result<(Vec<u8>, PathBuf), SceneError> {
    file_bytes(ctx, path, name, limits::MAX_IMAGE_BYTES, "image")
}

/// Reads the bytes of `name`: a built-in asset (`builtin:NAME`) or a file relative to the
/// scene's directory, of at most `cap` bytes. Errors name the resolved path and call it
/// `what`.
fn file_bytes(
    ctx: &Ctx<'_>,
    path: &FieldPath,
    name: &str,
    cap: u64,
    what: &str,
) -> Result<(Vec<u8>, PathBuf), SceneError> {
    if let Some(asset) = name.strip_prefix("builtin:") {
        return match crate::assets::asset(asset) {
            Some(bytes) => Ok((bytes.to_vec(), PathBuf::from(name))),
            None => Err(ctx.err(
                path,
                format!(
                    "no built-in {what} `{asset}` (built in: {})",
                    crate::assets::names().join(", ")
                ),
            )),
        };
    }
    let full = ctx.base_dir.join(name);
    let meta = std::fs::metadata(&full)
        .map_err(|e| ctx.err(path, format!("cannot read {what} {}: {e}", full.display())))?;
    if meta.len() > cap {
        return Err(ctx.err(
            path,
            format!(
                "{what} {} is {} bytes, over the cap of {cap} {}",
                full.display(),
                meta.len(),
                limits::RAISE
            ),
        ));
    }
    let bytes = std::fs::read(&full)
        .map_err(|e| ctx.err(path, format!("cannot read {what} {}: {e}", full.display())))?;
    Ok((bytes, full))
}

fn texture_layer(
    ctx: &Ctx<'_>,
    tp: &FieldPath,
    t: &FileTexture,
) -> Result<TextureLayer, SceneError> {
    let weight = t.weight.unwrap_or(1.0);
    if !(0.0..=1.0).contains(&weight) {
        return Err(ctx.err(
            &tp.key("weight"),
            format!("must lie in [0, 1], got {weight}"),
        ));
    }
    let wrap = wrap_mode(ctx, &tp.key("wrap"), &t.wrap, Wrap::Repeat)?;
    let what = format!("a {} texture", t.kind);
    let forbid = |keys: &[(&str, bool)]| ctx.forbid(tp, &what, keys);
    let cells = |default: [f64; 2]| -> Result<DVec2, SceneError> {
        let c = t.cells.unwrap_or(default);
        if c.iter().all(|v| v.is_finite() && *v > 0.0) {
            Ok(DVec2::from_array(c))
        } else {
            Err(ctx.err(
                &tp.key("cells"),
                format!("must be two positive numbers, got {c:?}"),
            ))
        }
    };
    let bad = |key: &str, e: TextureError| ctx.err(&tp.key(key), e.to_string());
    let texture = match t.kind.as_str() {
        "grid" => {
            forbid(&[
                ("colors", t.colors.is_some()),
                ("path", t.path.is_some()),
                ("filter", t.filter.is_some()),
            ])?;
            let line = ctx.color(
                &tp.key("line_color"),
                t.line_color.unwrap_or([0.8, 0.05, 0.05]),
            )?;
            let fill = ctx.color(&tp.key("fill_color"), t.fill_color.unwrap_or([1.0; 3]))?;
            Texture::grid(cells([8.0, 8.0])?, t.line_width.unwrap_or(0.1), line, fill)
                .map_err(|e| bad("line_width", e))?
        }
        "checker" => {
            forbid(&[
                ("line_width", t.line_width.is_some()),
                ("line_color", t.line_color.is_some()),
                ("fill_color", t.fill_color.is_some()),
                ("path", t.path.is_some()),
                ("filter", t.filter.is_some()),
            ])?;
            let [a, b] = t.colors.unwrap_or([[0.9; 3], [0.1; 3]]);
            let a = ctx.color(&tp.key("colors"), a)?;
            let b = ctx.color(&tp.key("colors"), b)?;
            Texture::checker(cells([8.0, 8.0])?, a, b).map_err(|e| bad("cells", e))?
        }
        "image" => {
            forbid(&[
                ("cells", t.cells.is_some()),
                ("line_width", t.line_width.is_some()),
                ("line_color", t.line_color.is_some()),
                ("fill_color", t.fill_color.is_some()),
                ("colors", t.colors.is_some()),
            ])?;
            let pp = tp.key("path");
            let name = ctx.required(&tp.clone(), t.path.as_deref(), "path")?;
            let (bytes, full) = image_bytes(ctx, &pp, name)?;
            let image =
                ImageTexture::decode(&bytes, &full).map_err(|e| ctx.err(&pp, e.to_string()))?;
            let filter = match t.filter.as_deref() {
                None | Some("bilinear") => Filter::Bilinear,
                Some("nearest") => Filter::Nearest,
                Some(other) => {
                    return Err(ctx.err(
                        &tp.key("filter"),
                        format!("unknown filter `{other}`, expected `bilinear` or `nearest`"),
                    ));
                }
            };
            Texture::Image {
                image: Arc::new(image),
                filter,
            }
        }
        other => {
            return Err(ctx.err(
                &tp.key("type"),
                format!("unknown texture type `{other}`, expected `grid`, `checker` or `image`"),
            ));
        }
    };
    Ok(TextureLayer {
        texture,
        weight,
        wrap,
    })
}

fn bump_fn(ctx: &Ctx<'_>, bp: &FieldPath, b: &FileBump) -> Result<Bump, SceneError> {
    let what = format!("a {} bump", b.kind);
    let forbid = |keys: &[(&str, bool)]| ctx.forbid(bp, &what, keys);
    let finite = |key: &str, v: f64| -> Result<f64, SceneError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ctx.err(&bp.key(key), format!("must be finite, got {v}")))
        }
    };
    match b.kind.as_str() {
        "sine" => {
            forbid(&[
                ("amplitude", b.amplitude.is_some()),
                ("path", b.path.is_some()),
                ("wrap", b.wrap.is_some()),
                ("seed", b.seed.is_some()),
                ("h", b.h.is_some()),
                ("levels", b.levels.is_some()),
            ])?;
            let k1 = finite("k1", ctx.required(bp, b.k1, "k1")?)?;
            let k2 = finite("k2", ctx.required(bp, b.k2, "k2")?)?;
            Ok(Bump::Sine { k1, k2 })
        }
        "image" | "fbm" => {
            forbid(&[("k1", b.k1.is_some()), ("k2", b.k2.is_some())])?;
            let amplitude = finite("amplitude", ctx.required(bp, b.amplitude, "amplitude")?)?;
            let wrap = wrap_mode(ctx, &bp.key("wrap"), &b.wrap, Wrap::Repeat)?;
            let table = if b.kind == "image" {
                forbid(&[
                    ("seed", b.seed.is_some()),
                    ("h", b.h.is_some()),
                    ("levels", b.levels.is_some()),
                ])?;
                let pp = bp.key("path");
                let name = ctx.required(bp, b.path.as_deref(), "path")?;
                let (bytes, full) = image_bytes(ctx, &pp, name)?;
                HeightTable::decode(&bytes, &full).map_err(|e| ctx.err(&pp, e.to_string()))?
            } else {
                forbid(&[("path", b.path.is_some())])?;
                let levels = b.levels.unwrap_or(8);
                let h = b.h.unwrap_or(0.7);
                let z = texfrac_fractal::periodic_midpoint_2d(levels, h, b.seed.unwrap_or(0))
                    .map_err(|e| ctx.err(&bp.key(e.field()), e.to_string()))?;
                let n = 1usize << levels;
                HeightTable::new(n, n, z).map_err(|e| ctx.err(bp, e.to_string()))?
            };
            Ok(Bump::Table {
                table: Arc::new(table),
                amplitude,
                wrap,
            })
        }
        other => Err(ctx.err(
            &bp.key("type"),
            format!("unknown bump type `{other}`, expected `sine`, `image` or `fbm`"),
        )),
    }
}

fn mapping_spec(ctx: &Ctx<'_>, mp: &FieldPath, m: &FileMapping) -> Result<MappingSpec, SceneError> {
    let pair =
        |key: &str, v: Option<[f64; 2]>, degrees: bool| -> Result<Option<[f64; 2]>, SceneError> {
            match v {
                None => Ok(None),
                Some([a, b]) if a.is_finite() && b.is_finite() && a != b => Ok(Some(if degrees {
                    [a.to_radians(), b.to_radians()]
                } else {
                    [a, b]
                })),
                Some(p) => Err(ctx.err(
                    &mp.key(key),
                    format!("must be two different finite numbers, got {p:?}"),
                )),
            }
        };
    Ok(MappingSpec {
        theta: pair("theta_deg", m.theta_deg, true)?,
        phi: pair("phi_deg", m.phi_deg, true)?,
        h: pair("h", m.h, false)?,
        u: pair("u", m.u, false)?,
        v: pair("v", m.v, false)?,
    })
}

fn theta_range(
    ctx: &Ctx<'_>,
    path: &FieldPath,
    t: Option<[f64; 2]>,
) -> Result<ThetaRange, SceneError> {
    match t {
        None => Ok(ThetaRange::FULL),
        Some([a, b]) => ThetaRange::new(a.to_radians(), b.to_radians()).map_err(|_| {
            ctx.err(
                path,
                format!("must be [min, max] with min < max <= min + 360 degrees, got [{a}, {b}]"),
            )
        }),
    }
}

fn caps(ctx: &Ctx<'_>, path: &FieldPath, c: &Option<String>) -> Result<Caps, SceneError> {
    Ok(match c.as_deref() {
        None | Some("both") => Caps::Both,
        Some("none") => Caps::None,
        Some("bottom") => Caps::Bottom,
        Some("top") => Caps::Top,
        Some(other) => {
            return Err(ctx.err(
                path,
                format!("unknown caps `{other}`, expected `both`, `none`, `bottom` or `top`"),
            ));
        }
    })
}

/// Bezier patches given inline (`patches`, 16 points each) or in a patch file (`path`).
fn bezier_spec(ctx: &Ctx<'_>, op: &FieldPath, o: &FileObject) -> Result<ShapeSpec, SceneError> {
    let patches = match (&o.patches, &o.path) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(ctx.err(op, "a bezier needs exactly one of `patches` and `path`"));
        }
        (Some(list), None) => {
            let pp = op.key("patches");
            if list.is_empty() || list.len() > limits::MAX_OBJECTS {
                return Err(ctx.err(
                    &pp,
                    format!(
                        "needs 1 to {} patches, got {}",
                        limits::MAX_OBJECTS,
                        list.len()
                    ),
                ));
            }
            let mut out = Vec::with_capacity(list.len());
            for (k, points) in list.iter().enumerate() {
                let kp = pp.index(k);
                if points.len() != 16 {
                    return Err(ctx.err(
                        &kp,
                        format!("a patch needs 16 control points, got {}", points.len()),
                    ));
                }
                let pts: Vec<DVec3> = points
                    .iter()
                    .map(|&p| ctx.finite3(&kp, p))
                    .collect::<Result<_, _>>()?;
                out.push(std::array::from_fn(|i| {
                    std::array::from_fn(|j| pts[4 * i + j])
                }));
            }
            out
        }
        (None, Some(name)) => {
            let pp = op.key("path");
            let (bytes, full) = file_bytes(ctx, &pp, name, limits::MAX_MESH_BYTES, "patch file")?;
            let text = String::from_utf8(bytes)
                .map_err(|_| ctx.err(&pp, format!("{}: not UTF-8 text", full.display())))?;
            crate::meshio::read_patches(&text)
                .map_err(|e| ctx.err(&pp, format!("{}: {e}", full.display())))?
        }
    };
    Ok(ShapeSpec::Bezier {
        patches: Arc::new(patches),
    })
}

fn shape_spec(ctx: &Ctx<'_>, op: &FieldPath, o: &FileObject) -> Result<ShapeSpec, SceneError> {
    let Some(&(kind, allowed)) = SHAPE_KEYS.iter().find(|(k, _)| *k == o.shape) else {
        let kinds: Vec<&str> = SHAPE_KEYS.iter().map(|(k, _)| *k).collect();
        return Err(ctx.err(
            &op.key("shape"),
            format!(
                "unknown shape `{}`, expected one of {}",
                o.shape,
                kinds.join(", ")
            ),
        ));
    };
    if let Some(bad) = o.present_keys().into_iter().find(|k| !allowed.contains(k)) {
        return Err(ctx.err(
            &op.key(bad),
            format!(
                "does not apply to a {kind} (its keys: {})",
                allowed.join(", ")
            ),
        ));
    }
    match kind {
        "bezier" => return bezier_spec(ctx, op, o),
        "terrain" => return terrain_spec(ctx, op, o),
        "mesh" => {
            let pp = op.key("path");
            let name = ctx.required(op, o.path.as_deref(), "path")?;
            let (bytes, full) = file_bytes(ctx, &pp, name, limits::MAX_MESH_BYTES, "mesh")?;
            let ext = full
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .unwrap_or_default();
            let mesh = crate::meshio::read_mesh(&bytes, &ext)
                .map_err(|e| ctx.err(&pp, format!("{}: {e}", full.display())))?;
            return Ok(ShapeSpec::Mesh {
                path: name.to_owned(),
                mesh: Arc::new(mesh),
            });
        }
        _ => {}
    }
    let zero = [0.0; 3];
    let theta = theta_range(ctx, &op.key("theta_deg"), o.theta_deg)?;
    let caps = caps(ctx, &op.key("caps"), &o.caps)?;
    Ok(match kind {
        "sphere" => ShapeSpec::Sphere {
            center: ctx.finite3(&op.key("center"), o.center.unwrap_or(zero))?,
            radius: ctx.positive(&op.key("radius"), ctx.required(op, o.radius, "radius")?)?,
            theta,
        },
        "cylinder" => ShapeSpec::Cylinder {
            base: ctx.finite3(&op.key("base"), o.base.unwrap_or(zero))?,
            axis: ctx.nonzero3(&op.key("axis"), o.axis.unwrap_or([0.0, 1.0, 0.0]))?,
            radius: ctx.positive(&op.key("radius"), ctx.required(op, o.radius, "radius")?)?,
            caps,
            theta,
        },
        "cone" => {
            let rb = ctx.required(op, o.radius_base, "radius_base")?;
            let radius_base = ctx.non_negative(&op.key("radius_base"), rb)?;
            let radius_top =
                ctx.non_negative(&op.key("radius_top"), o.radius_top.unwrap_or(0.0))?;
            if radius_base == 0.0 && radius_top == 0.0 {
                return Err(ctx.err(
                    &op.key("radius_base"),
                    "radius_base and radius_top cannot both be 0",
                ));
            }
            ShapeSpec::Cone {
                base: ctx.finite3(&op.key("base"), o.base.unwrap_or(zero))?,
                axis: ctx.nonzero3(&op.key("axis"), o.axis.unwrap_or([0.0, 1.0, 0.0]))?,
                radius_base,
                radius_top,
                caps,
                theta,
            }
        }
        _ => ShapeSpec::Plane {
            point: ctx.finite3(&op.key("point"), o.point.unwrap_or(zero))?,
            normal: ctx.nonzero3(&op.key("normal"), o.normal.unwrap_or([0.0, 1.0, 0.0]))?,
            size: match o.size {
                None => None,
                Some([w, d]) => {
                    let sp = op.key("size");
                    Some(DVec2::new(ctx.positive(&sp, w)?, ctx.positive(&sp, d)?))
                }
            },
        },
    })
}

/// A fractal terrain object: generated here, so its errors point at its keys.
fn terrain_spec(ctx: &Ctx<'_>, op: &FieldPath, o: &FileObject) -> Result<ShapeSpec, SceneError> {
    let levels = ctx.required(op, o.levels, "levels")?;
    if levels > limits::MAX_TERRAIN_LEVELS {
        return Err(ctx.err(
            &op.key("levels"),
            format!(
                "{levels} is over the cap of {} for terrain in scenes (2 x 4^levels triangles; \
                 raise MAX_TERRAIN_LEVELS in crates/scene/src/limits.rs)",
                limits::MAX_TERRAIN_LEVELS
            ),
        ));
    }
    if levels == 0 {
        return Err(ctx.err(&op.key("levels"), "must be at least 1"));
    }
    let schedule = match o.schedule.as_deref() {
        None => texfrac_fractal::Schedule::Paper,
        Some(name) => name
            .parse()
            .map_err(|e: String| ctx.err(&op.key("schedule"), e))?,
    };
    let params = texfrac_fractal::TerrainParams {
        levels,
        h: ctx.required(op, o.h, "h")?,
        sigma: o.sigma.unwrap_or(0.25),
        schedule,
        seed: o.seed.unwrap_or(0),
    };
    let center = ctx.finite3(&op.key("center"), o.center.unwrap_or([0.0; 3]))?;
    let size = match o.size {
        None => DVec2::ONE,
        Some([w, d]) => {
            let sp = op.key("size");
            DVec2::new(ctx.positive(&sp, w)?, ctx.positive(&sp, d)?)
        }
    };
    let sea_level = match o.sea_level {
        Some(v) if !v.is_finite() => {
            return Err(ctx.err(&op.key("sea_level"), format!("must be finite, got {v}")));
        }
        v => v,
    };
    let mut t = texfrac_fractal::Terrain::generate(&params)
        .map_err(|e| ctx.err(&op.key(e.field()), e.to_string()))?;
    if let Some(sea) = sea_level {
        t.flood(sea);
    }
    let m = t.mesh(1.0);
    let positions = m
        .positions
        .iter()
        .map(|p| {
            center
                + DVec3::new(
                    f64::from(p[0]) * size.x,
                    f64::from(p[1]),
                    f64::from(p[2]) * size.y,
                )
        })
        .collect();
    // Normals of the scaled surface: scaling x and z by (a, b) maps a normal (nx, ny, nz)
    // to (nx / a, ny, nz / b), renormalised.
    let normals = m
        .normals
        .iter()
        .map(|n| {
            DVec3::new(
                f64::from(n[0]) / size.x,
                f64::from(n[1]),
                f64::from(n[2]) / size.y,
            )
            .normalize()
        })
        .collect();
    let mesh = texfrac_geometry::TriangleMesh::new(positions, m.triangles, Some(normals))
        .map_err(|e| ctx.err(op, e.to_string()))?;
    Ok(ShapeSpec::Terrain {
        params,
        center,
        size,
        sea_level,
        mesh: Arc::new(mesh),
    })
}

/// `translate * rotate_z * rotate_y * rotate_x * scale`: scale first, then the rotations
/// about x, y and z in that order (angles in degrees), then the translation.
fn transform(ctx: &Ctx<'_>, tp: &FieldPath, t: &FileTransform) -> Result<Transform, SceneError> {
    let bad = |key: &str, e: texfrac_geometry::GeometryError| ctx.err(&tp.key(key), e.to_string());
    let mut m = Transform::IDENTITY;
    if let Some(s) = t.scale {
        let s = ctx.finite3(&tp.key("scale"), s)?;
        if s.x == 0.0 || s.y == 0.0 || s.z == 0.0 {
            return Err(ctx.err(&tp.key("scale"), "scale factors must be non-zero"));
        }
        m = Transform::scale(s).map_err(|e| bad("scale", e))?;
    }
    if let Some(r) = t.rotate_deg {
        let r = ctx.finite3(&tp.key("rotate_deg"), r)?;
        for (axis, angle) in [(DVec3::X, r.x), (DVec3::Y, r.y), (DVec3::Z, r.z)] {
            m = Transform::rotate(axis, angle.to_radians()).map_err(|e| bad("rotate_deg", e))? * m;
        }
    }
    if let Some(tr) = t.translate {
        let tr = ctx.finite3(&tp.key("translate"), tr)?;
        m = Transform::translate(tr).map_err(|e| bad("translate", e))? * m;
    }
    Ok(m)
}
