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
use crate::scene::{CameraSpec, Object, RenderSettings, Scene, ShapeSpec};
use crate::{SceneError, limits};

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
        ];
        pairs.iter().filter(|p| p.1).map(|p| p.0).collect()
    }
}

/// Keys each shape accepts, beyond `shape`, `name`, `material` and `transform`.
const SHAPE_KEYS: [(&str, &[&str]); 4] = [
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

    fn at_most(
        &self,
        path: &FieldPath,
        what: &str,
        n: usize,
        cap: usize,
    ) -> Result<(), SceneError> {
        if n > cap {
            return Err(self.err(path, format!("{n} {what} is over the cap of {cap}")));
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

/// Parses and validates a scene from TOML `text`; `file` names it in errors.
pub fn parse_scene(text: &str, file: &str) -> Result<Scene, SceneError> {
    let root = DeTable::parse(text).map_err(|e| toml_error(text, file, &e, None))?;
    let ctx = Ctx {
        file,
        text,
        root: &root,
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
            "file is {} bytes, over the cap of {} bytes for scene files",
            meta.len(),
            limits::MAX_FILE_BYTES
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| fail(format!("not UTF-8 text: {e}")))?;
    parse_scene(&text, &file)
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
    };
    settings
        .check()
        .map_err(|(field, reason)| ctx.err(&rp.key(field), reason))?;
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
        let forbid = |key: &str, present: bool| {
            if present {
                Err(ctx.err(
                    &lp.key(key),
                    format!("does not apply to a {} light", l.kind),
                ))
            } else {
                Ok(())
            }
        };
        lights.push(match l.kind.as_str() {
            "point" => {
                forbid("direction", l.direction.is_some())?;
                let pos = ctx.required(&lp, l.position, "position")?;
                Light::Point {
                    position: ctx.finite3(&lp.key("position"), pos)?,
                    intensity: color * intensity,
                }
            }
            "directional" => {
                forbid("position", l.position.is_some())?;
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
        materials.push((name.clone(), mat));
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
                .position(|(n, _)| n == name)
                .ok_or_else(|| {
                    let known: Vec<&str> = materials.iter().map(|(n, _)| n.as_str()).collect();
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
        let transform = match &o.transform {
            Some(t) => transform(ctx, &op.key("transform"), t)?,
            None => Transform::IDENTITY,
        };
        let name = o.name.clone().unwrap_or_else(|| format!("object[{i}]"));
        let obj = Object::new(name, spec, transform, material)
            .map_err(|e| ctx.err(&op, format!("invalid {}: {e}", spec.kind())))?;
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
fn default_material(materials: &mut Vec<(String, Material)>) -> usize {
    const NAME: &str = "<default>";
    if let Some(i) = materials.iter().position(|(n, _)| n == NAME) {
        return i;
    }
    materials.push((NAME.to_owned(), Material::default()));
    materials.len() - 1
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
