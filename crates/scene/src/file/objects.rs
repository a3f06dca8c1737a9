//! `[[object]]` tables: shapes, their files, terrains and transforms.

use std::collections::{HashMap, HashSet};
use std::io::Read as _;
use std::sync::Arc;

use glam::{DVec2, DVec3};
use texfrac_geometry::{Caps, ThetaRange, Transform};

use super::locate::{Ctx, FieldPath, file_bytes, file_reader};
use super::materials::unknown_material;
use super::model::{FileInstance, FileObject, FileTransform};
use super::schema::keys_of;
use crate::scene::{
    DEFAULT_MATERIAL, MappingError, MappingParam, Object, RenderSettings, Renderer, SceneMaterial,
    ShapeSpec, default_material,
};
use crate::{SceneError, SurfaceMap, limits};

/// Every object drawn: the `[[object]]` tables in file order (but templates), then the
/// `[[instance]]` tables in theirs. Objects that name no material get the default one,
/// added to `materials` on first use.
pub(super) fn objects(
    ctx: &Ctx<'_>,
    root: &FieldPath,
    (list, instances): (&[toml::Spanned<FileObject>], &[toml::Spanned<FileInstance>]),
    settings: &RenderSettings,
    materials: &mut Vec<SceneMaterial>,
) -> Result<Vec<Object>, SceneError> {
    const FEWER: &str = "merge small objects into a mesh";
    ctx.at_most(
        &root.key("object"),
        "objects",
        (list.len(), limits::MAX_OBJECTS),
        FEWER,
    )?;
    let total = list.len() + instances.len();
    ctx.at_most(
        &root
            .key("instance")
            .index(instances.len().saturating_sub(1)),
        "objects and instances",
        (total, limits::MAX_OBJECTS),
        FEWER,
    )?;
    let placed: HashSet<&str> = instances
        .iter()
        .map(|i| i.get_ref().object.as_str())
        .collect();
    let mut prototypes = Prototypes::default();
    let mut objects = Vec::with_capacity(total);
    let mut by_name = MaterialsByName::new(materials);
    // Reported after the instances, whose own errors (a misspelt name) come first.
    let mut unplaced = None;
    for (i, spanned) in list.iter().enumerate() {
        let (o, at) = (spanned.get_ref(), spanned.span().start);
        let op = root.key("object").index(i);
        let mut obj = object(ctx, (root, &op), o, settings, (&mut by_name, materials))?;
        obj.origin = Some(ctx.origin_at(at));
        let template = o.template == Some(true);
        match o.name.as_deref() {
            Some(name) if placed.contains(name) => prototypes.add(name, i, &obj),
            Some(name) if template => {
                unplaced = unplaced.or(Some((op.key("template"), name)));
            }
            None if template => {
                return Err(ctx.err(
                    &op.key("template"),
                    "a template needs a `name`, by which instances place it",
                ));
            }
            _ => {}
        }
        if !template {
            objects.push(obj);
        }
    }
    for (k, spanned) in instances.iter().enumerate() {
        let ip = root.key("instance").index(k);
        let mut obj = instance(ctx, &ip, k, spanned.get_ref(), &prototypes)?;
        obj.origin = Some(ctx.origin_at(spanned.span().start));
        objects.push(obj);
    }
    if let Some((path, name)) = unplaced {
        return Err(ctx.err(
            &path,
            format!(
                "template `{name}` is placed by no `[[instance]]` (a template is drawn only \
                 where instances place it): add one, or drop `template`"
            ),
        ));
    }
    Ok(objects)
}

/// Object `o` at `op` (under `root`), wearing its material.
fn object(
    ctx: &Ctx<'_>,
    (root, op): (&FieldPath, &FieldPath),
    o: &FileObject,
    settings: &RenderSettings,
    (by_name, materials): (&mut MaterialsByName, &mut Vec<SceneMaterial>),
) -> Result<Object, SceneError> {
    let material = by_name.index(ctx, op, o, materials)?;
    let spec = shape_spec(ctx, op, o)?;
    if let ShapeSpec::Spheres {
        colors: Some(_),
        path,
        ..
    } = &spec
        && let Some(why) = materials[material].clash_with_colors()
    {
        let at = op.key(if o.material.is_some() {
            "material"
        } else {
            "path"
        });
        return Err(ctx.err(&at, format!("{path} gives each sphere its colour: {why}")));
    }
    if settings.renderer == Renderer::Priority
        && let Some((key, why)) = spec.priority_refusal()
    {
        return Err(ctx.err(&op.key(key), why));
    }
    let transform = transform(ctx, &op.key("transform"), o.transform.as_ref())?;
    let name = o.name.clone().unwrap_or_else(|| op.render());
    let surface = surface_map(ctx, root, &materials[material], &spec, &name)?;
    let kind = spec.kind();
    Object::new(name, spec, transform, material, surface)
        .map_err(|e| ctx.err(op, format!("invalid {kind}: {e}")))
}

/// The objects that instances place, by name, each with its table's index; a name given
/// to two objects is kept as ambiguous, refused only when an instance names it.
#[derive(Default)]
struct Prototypes(HashMap<String, Named>);

/// The object a name gives, with its table's index, or the first two tables giving it.
enum Named {
    Once(usize, Arc<Object>),
    Twice(usize, usize),
}

impl Prototypes {
    fn add(&mut self, name: &str, i: usize, o: &Object) {
        let entry = match self.0.remove(name) {
            None => Named::Once(i, Arc::new(o.clone())),
            Some(Named::Once(first, _)) => Named::Twice(first, i),
            Some(twice) => twice,
        };
        self.0.insert(name.to_owned(), entry);
    }
}

/// Instance `k` (`i`, at `ip`) of a prototype in `prototypes`.
fn instance(
    ctx: &Ctx<'_>,
    ip: &FieldPath,
    k: usize,
    i: &FileInstance,
    prototypes: &Prototypes,
) -> Result<Object, SceneError> {
    let of = match prototypes.0.get(&i.object) {
        Some(Named::Once(_, of)) => of.clone(),
        Some(Named::Twice(a, b)) => {
            return Err(ctx.err(
                &ip.key("object"),
                format!(
                    "object[{a}] and object[{b}] are both named `{}`: an instance places one \
                     object, so give them different names",
                    i.object
                ),
            ));
        }
        None => {
            return Err(ctx.err(
                &ip.key("object"),
                format!(
                    "no `[[object]]` is named `{}` (an instance places an object by its `name`)",
                    i.object
                ),
            ));
        }
    };
    let placement = transform(ctx, &ip.key("transform"), i.transform.as_ref())?;
    let name = i.name.clone().unwrap_or_else(|| format!("instance[{k}]"));
    Object::instance(name, of, placement)
        .map_err(|e| ctx.err(&ip.key("transform"), format!("with the object's own: {e}")))
}

/// Materials by name, so that each object finds its own in constant time however many
/// materials the scene defines.
struct MaterialsByName(std::collections::HashMap<String, usize>);

impl MaterialsByName {
    fn new(materials: &[SceneMaterial]) -> MaterialsByName {
        let names = materials.iter().enumerate();
        MaterialsByName(names.map(|(i, m)| (m.name.clone(), i)).collect())
    }

    /// The index of the material object `o` names, or of the default material (added to
    /// `materials` on first use).
    fn index(
        &mut self,
        ctx: &Ctx<'_>,
        op: &FieldPath,
        o: &FileObject,
        materials: &mut Vec<SceneMaterial>,
    ) -> Result<usize, SceneError> {
        let Some(name) = &o.material else {
            if let Some(&i) = self.0.get(DEFAULT_MATERIAL) {
                return Ok(i);
            }
            let i = default_material(materials);
            self.0.insert(DEFAULT_MATERIAL.to_owned(), i);
            return Ok(i);
        };
        self.0
            .get(name.as_str())
            .copied()
            .ok_or_else(|| ctx.err(&op.key("material"), unknown_material(name, materials)))
    }
}

/// The key of a `[material.NAME.mapping]` table that sets `param`.
fn mapping_key(param: MappingParam) -> &'static str {
    match param {
        MappingParam::Theta => "theta_deg",
        MappingParam::Phi => "phi_deg",
        MappingParam::H => "h",
        MappingParam::U => "u",
        MappingParam::V => "v",
    }
}

/// Where material `m`'s texture square lies on the object `name` of shape `spec`, when
/// `m` has a texture or a bump function.
fn surface_map(
    ctx: &Ctx<'_>,
    root: &FieldPath,
    m: &SceneMaterial,
    spec: &ShapeSpec,
    name: &str,
) -> Result<Option<SurfaceMap>, SceneError> {
    m.surface_on(spec).map_err(|e| {
        let mapping = root.key("material").key(&m.name).key("mapping");
        let path = match e {
            MappingError::NotAParameter { param, .. } => mapping.key(mapping_key(param)),
            MappingError::Degenerate(_) => mapping,
        };
        ctx.err(&path, format!("{e} (used by {name})"))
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
    let options = [
        ("both", Caps::Both),
        ("none", Caps::None),
        ("bottom", Caps::Bottom),
        ("top", Caps::Top),
    ];
    ctx.choice(path, "caps", c.as_deref(), &options, Caps::Both)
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
            texfrac_meshio::read_patches(&text)
                .map_err(|e| ctx.err(&pp, format!("{}: {e}", full.display())))?
        }
    };
    Ok(ShapeSpec::Bezier {
        patches: Arc::new(patches),
    })
}

/// The file an object's `path` names (a mesh or point file, `what` in errors, at most
/// the mesh cap), opened: the key's path, the name as given, the reader, the resolved path
/// and its extension in lower case.
type DataFile<'o> = (
    FieldPath,
    &'o str,
    Box<dyn std::io::Read>,
    std::path::PathBuf,
    String,
);

fn data_file<'o>(
    ctx: &Ctx<'_>,
    op: &FieldPath,
    o: &'o FileObject,
    what: &str,
) -> Result<DataFile<'o>, SceneError> {
    let pp = op.key("path");
    let name = ctx.required(op, o.path.as_deref(), "path")?;
    let (reader, full) = file_reader(ctx, &pp, name, limits::MAX_MESH_BYTES, what)?;
    let ext = full
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    Ok((pp, name, reader, full, ext))
}

/// A point set: centres (and radii) from a PLY, CSV or `.npy` file, or one `radius` for
/// every point.
fn spheres_spec(ctx: &Ctx<'_>, op: &FieldPath, o: &FileObject) -> Result<ShapeSpec, SceneError> {
    let (pp, name, mut reader, full, ext) = data_file(ctx, op, o, "point file")?;
    let in_file = |e: &dyn std::fmt::Display| ctx.err(&pp, format!("{}: {e}", full.display()));
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|e| in_file(&format!("cannot read: {e}")))?;
    let points = texfrac_meshio::read_points(&bytes, &ext).map_err(|e| in_file(&e))?;
    drop(bytes);
    let radii = match (points.radii, o.radius) {
        (Some(_), Some(_)) => {
            return Err(ctx.err(
                &op.key("radius"),
                format!(
                    "{} gives every point's radius: drop `radius`",
                    full.display()
                ),
            ));
        }
        (Some(radii), None) => radii,
        (None, Some(r)) => vec![ctx.positive(&op.key("radius"), r)?; points.centres.len()],
        (None, None) => {
            return Err(ctx.err(
                op,
                format!(
                    "missing field `radius` ({} has no `radius` column)",
                    full.display()
                ),
            ));
        }
    };
    let spheres: Vec<[f64; 4]> = (points.centres.iter().zip(&radii))
        .map(|(c, &r)| [c[0], c[1], c[2], r])
        .collect();
    for (k, s) in spheres.iter().enumerate() {
        if let Some(why) = super::sphere_problem(s) {
            return Err(in_file(&format!("point {k}: {why}")));
        }
    }
    // Held in f32, and checked so, as colours from memory are.
    let colors: Option<Vec<[f32; 3]>> =
        (points.colors).map(|c| c.iter().map(|c| c.map(|v| v as f32)).collect());
    for (k, c) in colors.iter().flatten().enumerate() {
        if let Some(why) = super::color_problem(c) {
            return Err(in_file(&format!("point {k}: colour: {why}")));
        }
    }
    let (set, order) = texfrac_geometry::SphereSet::new(&spheres).map_err(|e| in_file(&e))?;
    let colors = colors.map(|c| Arc::new(order.iter().map(|&i| c[i as usize]).collect()));
    Ok(ShapeSpec::Spheres {
        path: name.to_owned(),
        set: Arc::new(set),
        colors,
    })
}

fn shape_spec(ctx: &Ctx<'_>, op: &FieldPath, o: &FileObject) -> Result<ShapeSpec, SceneError> {
    let kind = o.shape.as_str();
    if keys_of("object", kind).is_none() {
        let kinds: Vec<&str> = super::schema::TABLES
            .iter()
            .filter(|t| t.path == "object")
            .filter_map(|t| t.kind.map(|k| k.1))
            .collect();
        return Err(ctx.err(
            &op.key("shape"),
            format!(
                "unknown shape `{kind}`, expected one of {}",
                kinds.join(", ")
            ),
        ));
    }
    match kind {
        "bezier" => return bezier_spec(ctx, op, o),
        "terrain" => return terrain_spec(ctx, op, o),
        "spheres" => return spheres_spec(ctx, op, o),
        "mesh" => {
            let (pp, name, reader, full, ext) = data_file(ctx, op, o, "mesh")?;
            let mesh = texfrac_meshio::read_mesh_from(reader, &ext)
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
            axis: ctx.nonzero3(&op.key("axis"), ctx.required(op, o.axis, "axis")?)?,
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
                axis: ctx.nonzero3(&op.key("axis"), ctx.required(op, o.axis, "axis")?)?,
                radius_base,
                radius_top,
                caps,
                theta,
            }
        }
        _ => ShapeSpec::Plane {
            point: ctx.finite3(&op.key("point"), o.point.unwrap_or(zero))?,
            normal: ctx.nonzero3(&op.key("normal"), o.normal.unwrap_or([0.0, 1.0, 0.0]))?,
            size: o
                .size
                .map(|s| ctx.positive2(&op.key("size"), s))
                .transpose()?,
        },
    })
}

/// A fractal terrain object: generated here, so its errors point at its keys.
fn terrain_spec(ctx: &Ctx<'_>, op: &FieldPath, o: &FileObject) -> Result<ShapeSpec, SceneError> {
    if let Some(dir) = &o.tiles {
        return tile_set_spec(ctx, op, o, dir);
    }
    if let Some(level) = o.level {
        return Err(ctx.err(
            &op.key("level"),
            format!("level = {level} chooses a level of `tiles`, and there is no `tiles`"),
        ));
    }
    let levels = ctx.required(op, o.levels, "levels")?;
    if levels > limits::MAX_TERRAIN_LEVELS {
        return Err(ctx.err(
            &op.key("levels"),
            format!(
                "{levels} is over the cap of {} for terrain in scenes (2 x 4^levels triangles \
                 in memory): use fewer levels, or render a tile set written by `texfrac \
                 terrain --tile` (`tiles`), which reaches level {}",
                limits::MAX_TERRAIN_LEVELS,
                texfrac_fractal::MAX_TILE_LEVELS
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
        Some(s) => ctx.positive2(&op.key("size"), s)?,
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

/// A terrain object naming a tile set: only `tiles` and `level` describe it.
fn tile_set_spec(
    ctx: &Ctx<'_>,
    op: &FieldPath,
    o: &FileObject,
    dir: &str,
) -> Result<ShapeSpec, SceneError> {
    let generator_keys = [
        ("center", o.center.is_some()),
        ("size", o.size.is_some()),
        ("h", o.h.is_some()),
        ("levels", o.levels.is_some()),
        ("seed", o.seed.is_some()),
        ("sigma", o.sigma.is_some()),
        ("schedule", o.schedule.is_some()),
        ("sea_level", o.sea_level.is_some()),
    ];
    if let Some((key, _)) = generator_keys.iter().find(|k| k.1) {
        return Err(ctx.err(
            &op.key(key),
            "a terrain from `tiles` takes its terrain from the tile set's tiles.json: remove this key (place it with `transform`)",
        ));
    }
    let full = ctx.base_dir.join(dir);
    let shape =
        texfrac_tiles::TileSetShape::open(&full, o.level, texfrac_tiles::DEFAULT_TILE_BUDGET)
            .map_err(|e| match e {
                // The field is the scene's `level`, which the error names already.
                texfrac_tiles::TileError::Spec { reason, .. } => ctx.err(&op.key("level"), reason),
                e => ctx.err(&op.key("tiles"), e.to_string()),
            })?;
    ctx.inputs.borrow_mut().push(full.join("tiles.json"));
    Ok(ShapeSpec::TileSet {
        path: dir.to_owned(),
        shape: Arc::new(shape),
    })
}

/// `translate * rotate_z * rotate_y * rotate_x * scale` (scale first, then the rotations
/// about x, y and z in that order, angles in degrees, then the translation), or `matrix`;
/// the identity when there is no transform table.
fn transform(
    ctx: &Ctx<'_>,
    tp: &FieldPath,
    t: Option<&FileTransform>,
) -> Result<Transform, SceneError> {
    let Some(t) = t else {
        return Ok(Transform::IDENTITY);
    };
    let bad = |key: &str, e: texfrac_geometry::GeometryError| ctx.err(&tp.key(key), e.to_string());
    if let Some(rows) = t.matrix {
        if t.scale.is_some() || t.rotate_deg.is_some() || t.translate.is_some() {
            return Err(ctx.err(
                &tp.key("matrix"),
                "give `matrix` or `translate`, `rotate_deg` and `scale`, not both",
            ));
        }
        return matrix(ctx, &tp.key("matrix"), rows);
    }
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

/// A 4 x 4 matrix given row by row, acting on column vectors `(x, y, z, 1)`: affine (its
/// last row `[0, 0, 0, 1]`), finite and invertible.
fn matrix(ctx: &Ctx<'_>, mp: &FieldPath, rows: [[f64; 4]; 4]) -> Result<Transform, SceneError> {
    for (r, row) in rows.iter().enumerate() {
        if let Some(v) = row.iter().find(|v| !v.is_finite()) {
            return Err(ctx.err(&mp.index(r), format!("must be finite, got {v}")));
        }
    }
    if rows[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(ctx.err(
            &mp.index(3),
            format!(
                "must be [0.0, 0.0, 0.0, 1.0] (texfrac places objects by affine maps), got {:?}",
                rows[3]
            ),
        ));
    }
    let column = |c: usize| DVec3::new(rows[0][c], rows[1][c], rows[2][c]);
    let a = glam::DAffine3::from_cols(column(0), column(1), column(2), column(3));
    Transform::from_affine(a).map_err(|e| ctx.err(mp, e.to_string()))
}
