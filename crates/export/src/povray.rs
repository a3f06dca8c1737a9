//! Writing a scene for POV-Ray 3.7: geometry, Phong finishes, lights, camera, textures
//! and height tables (as 16-bit PNGs beside the scene) and Blinn bumps.
//!
//! Conventions: POV-Ray's world is left-handed, ours right-handed; the exporter mirrors
//! the z axis (every point, direction and placement `M` becomes `S M S`, `S = diag(1, 1,
//! -1)`), which leaves the rendered image unmirrored. POV-Ray's `angle` is the horizontal
//! field of view; ours is vertical, so `angle = 2 atan(tan(fov / 2) * width / height)`
//! with `right x * width / height`. Output is linear (`assumed_gamma 1.0`; render with
//! `File_Gamma=1.0`).

use std::collections::HashMap;
use std::fmt::Write as _;
use std::sync::Arc;

use glam::{DAffine3, DMat3, DVec2, DVec3};
use texfrac_framebuffer::{FramebufferError, write_bytes_atomically};
use texfrac_geometry::{Caps, Part, Transform};
use texfrac_scene::{Object, Scene, SceneMaterial, ShapeSpec};
use texfrac_shading::Light;

use crate::bundle::{SideFile, write_bundle};
use crate::{ExportError, Refusal};

/// Mirrors a point or direction across z = 0.
fn m(v: DVec3) -> DVec3 {
    DVec3::new(v.x, v.y, -v.z)
}

fn v3(v: DVec3) -> String {
    format!("<{}, {}, {}>", v.x, v.y, v.z)
}

/// POV-Ray's `matrix` for placement `a` conjugated by the mirror (row-vector convention:
/// the rows are the images of x, y, z, then the translation).
fn matrix(a: DAffine3) -> String {
    let s = DMat3::from_diagonal(DVec3::new(1.0, 1.0, -1.0));
    let l = s * a.matrix3 * s;
    let t = m(a.translation);
    let (x, y, z) = (l.x_axis, l.y_axis, l.z_axis);
    format!(
        "matrix <{}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}>",
        x.x, x.y, x.z, y.x, y.y, y.z, z.x, z.y, z.z, t.x, t.y, t.z
    )
}

/// Why a tile set is not exported: it may be larger than any one file the peers read.
pub(crate) const TILE_SET_REFUSAL: &str =
    "a terrain tile set (write its tiles as meshes with `texfrac terrain --tile --format ply`)";

/// The refusal of what POV-Ray cannot show of `o`.
fn unsupported(o: &Object, what: &str) -> Refusal {
    Refusal {
        renderer: "POV-Ray",
        object: o.name.clone(),
        origin: o.origin.clone(),
        what: what.into(),
    }
}

/// The scene as a POV-Ray 3.7 file plus the images it reads; `prefix` starts their file
/// names. Instances are written as instances: each prototype once, as a `#declare`, and
/// an `object { }` of it under its placement for each instance. Fails with every object's
/// refusal at once.
pub fn to_povray(scene: &Scene, prefix: &str) -> Result<PovExport, ExportError> {
    let mut s = header(scene);
    lights(scene, &mut s);
    let mut images = Vec::new();
    let mut refusals = Vec::new();
    let mut declared = Declared::new();
    for (k, o) in scene.objects.iter().enumerate() {
        let statement = match &o.instance {
            None => object_statement(scene, k, o, prefix, &mut s, &mut images),
            Some(i) => {
                let first = scene.objects.len();
                let id = declared.id(&i.of, |id| {
                    let body =
                        object_statement(scene, first + id, &i.of, prefix, &mut s, &mut images)?;
                    let _ = writeln!(
                        s,
                        "#declare TEXFRAC_P{id} = union {{ {body} }} // {}",
                        i.of.name
                    );
                    Ok(())
                });
                id.map(|id| {
                    format!(
                        "object {{ TEXFRAC_P{id} {} }}",
                        matrix(i.placement.affine())
                    )
                })
            }
        };
        match statement {
            Ok(body) => {
                let _ = writeln!(s, "{body} // {}", o.name);
            }
            // A prototype's refusal is its instances' one.
            Err(r) if !refusals.contains(&r) => refusals.push(r),
            Err(_) => {}
        }
    }
    if refusals.is_empty() {
        Ok(PovExport { text: s, images })
    } else {
        Err(ExportError::Unsupported(refusals))
    }
}

/// The prototypes of instances written so far, each by its number in the order first
/// met, or the refusal it met.
pub(crate) struct Declared(HashMap<*const Object, Result<usize, Refusal>>);

impl Declared {
    pub(crate) fn new() -> Declared {
        Declared(HashMap::new())
    }

    /// The number of prototype `of`, calling `declare` with it the first time it is met.
    pub(crate) fn id(
        &mut self,
        of: &Arc<Object>,
        declare: impl FnOnce(usize) -> Result<(), Refusal>,
    ) -> Result<usize, Refusal> {
        let next = self.0.len();
        self.0
            .entry(Arc::as_ptr(of))
            .or_insert_with(|| declare(next).map(|()| next))
            .clone()
    }
}

/// Object `o` (the `k`-th) as a POV-Ray statement wearing its material; pattern
/// declarations go to `s`, images to `images`.
///
/// A transmitting material is shaded as texfrac shades it: its Phong terms, plus `reflect`
/// times the mirror ray and `transmit` times the refracted one, and an opaque shadow.
/// POV-Ray 3.7 (trace.cpp, ComputeLightedTexture) scales a surface's ambient and diffuse,
/// not its highlight, by the pigment's opacity `1 - t`, weights the refracted ray by `t`
/// and lets shadow rays through by `t`. So its colours are `rgbt <c, t>`, its ambient and
/// diffuse are divided by `1 - t`, it has `interior { ior }` and `no_shadow`, and an
/// opaque copy with `no_image no_reflection` (invisible to camera, refracted and reflected
/// rays) casts the shadow.
fn object_statement(
    scene: &Scene,
    k: usize,
    o: &Object,
    prefix: &str,
    s: &mut String,
    images: &mut Vec<PovImage>,
) -> Result<String, Refusal> {
    if matches!(o.spec, ShapeSpec::TileSet { .. }) {
        return Err(unsupported(o, TILE_SET_REFUSAL));
    }
    let mat = &scene.materials[o.material];
    let p = &mat.phong;
    let t = transmittance(p);
    let (local_pigment, local_normal) = body_pattern(o, k, mat, prefix, s, images)?;
    let local_pigment = local_pigment.map(|lp| format!("{lp} "));
    let pigment = match &mat.ramp {
        None => format!("pigment {{ {} }}", rgb(p.color, t)),
        Some(r) => ramp_pigment(o, r, t),
    };
    let mut finish = finish(p, 1.0 - t);
    let colored = match &o.spec {
        ShapeSpec::Spheres {
            colors: Some(colors),
            ..
        } => Some(ColoredSet {
            texture: format!("TEXFRAC_L{k}"),
            declared: format!("texture {{ {local_normal} {finish} }}"),
            interior: (t > 0.0).then(|| format!("interior {{ ior {} }}", p.ior)),
            colors,
            t,
        }),
        _ => None,
    };
    if t > 0.0 {
        let _ = write!(finish, " interior {{ ior {} }}", p.ior);
    }
    // What the body (not the caps) wears, in the frame the pattern expressions use.
    let looks = Looks {
        colored,
        body: format!(
            "{} {local_normal} {finish}",
            local_pigment.as_deref().unwrap_or(&pigment)
        ),
        plain: format!("{pigment} {finish}"),
        patterned: local_pigment.is_some() || !local_normal.is_empty(),
        bump: mat.bump.as_ref(),
    };
    if t == 0.0 {
        return Ok(object(o, &looks));
    }
    let shadow = Looks {
        colored: None,
        body: "pigment { rgb 0 }".into(),
        plain: "pigment { rgb 0 }".into(),
        patterned: false,
        bump: None,
    };
    Ok(format!(
        "{} {}",
        with_flags(&object(o, &looks), "no_shadow"),
        with_flags(&object(o, &shadow), "no_image no_reflection")
    ))
}

/// Colour `c` with transmittance `t` (`rgb` when `t` is 0).
fn rgb(c: DVec3, t: f64) -> String {
    if t == 0.0 {
        format!("rgb {}", v3(c))
    } else {
        format!("rgbt <{}, {}, {}, {t}>", c.x, c.y, c.z)
    }
}

/// The Phong finish of `p` with ambient and diffuse divided by `opacity`.
fn finish(p: &texfrac_shading::Material, opacity: f64) -> String {
    format!(
        "finish {{ ambient {} diffuse {} brilliance 1 phong {} phong_size {} reflection {} }}",
        p.ka / opacity,
        p.kd / opacity,
        p.ks,
        p.shininess,
        p.reflect
    )
}

/// Largest transmittance written: POV-Ray scales ambient and diffuse by `1 - t`, which
/// the finish undoes by dividing, so `t` must stay below 1.
const MAX_TRANSMIT: f64 = 1.0 - 1e-6;

/// The transmittance `t` written for material `p`'s colours.
fn transmittance(p: &texfrac_shading::Material) -> f64 {
    p.transmit.min(MAX_TRANSMIT)
}

/// `statement` (ending in its closing brace) with object modifiers `flags` added.
fn with_flags(statement: &str, flags: &str) -> String {
    let body = statement.strip_suffix('}').unwrap_or(statement);
    format!("{body} {flags} }}")
}

/// What the spheres of a set that colours each of them wear: a declared texture without
/// pigment (their normal pattern and finish) and each its own `pigment`.
struct ColoredSet<'a> {
    /// The texture's identifier.
    texture: String,
    /// What it is declared as.
    declared: String,
    /// A transmitting material's interior, which every sphere carries.
    interior: Option<String>,
    /// The spheres' colours, in the set's order.
    colors: &'a [[f32; 3]],
    /// Their transmittance.
    t: f64,
}

/// What an object wears: on its body (texture and bump patterns included) and where
/// patterns do not go (caps, meshes, patches).
struct Looks<'a> {
    /// For a set of spheres with a colour each, what they wear instead of `body`.
    colored: Option<ColoredSet<'a>>,
    body: String,
    plain: String,
    /// Whether the body has a texture or bump pattern.
    patterned: bool,
    /// The bump function, which Bezier patches carry in their vertex normals.
    bump: Option<&'a texfrac_texture::Bump>,
}

/// The version, global settings, background and camera.
fn header(scene: &Scene) -> String {
    let mut s = String::new();
    let st = scene.settings;
    let c = scene.camera;
    let aspect = f64::from(st.width) / f64::from(st.height);
    let hfov = 2.0 * ((0.5 * c.fov_deg.to_radians()).tan() * aspect).atan();
    let _ = writeln!(
        s,
        "// Exported by texfrac from its scene model (z mirrored: POV-Ray is left-handed).\n\
         #version 3.7;\n\
         global_settings {{ assumed_gamma 1.0 ambient_light rgb {} max_trace_level {} }}\n\
         background {{ rgb {} }}\n\
         camera {{ perspective location {} look_at {} sky {} right x*{aspect} up y angle {} }}",
        v3(scene.ambient),
        st.max_depth + 1,
        v3(scene.background),
        v3(m(c.eye)),
        v3(m(c.look_at)),
        v3(m(c.up)),
        hfov.to_degrees()
    );
    s
}

/// One `light_source` a light (a directional light as a parallel one far away).
fn lights(scene: &Scene, s: &mut String) {
    let shadowless = if scene.settings.shadows {
        ""
    } else {
        " shadowless"
    };
    for l in &scene.lights {
        match *l {
            Light::Point {
                position,
                intensity,
            } => {
                let _ = writeln!(
                    s,
                    "light_source {{ {} color rgb {}{shadowless} }}",
                    v3(m(position)),
                    v3(intensity)
                );
            }
            Light::Directional {
                direction,
                intensity,
            } => {
                let from = m(-direction.normalize() * 1e6);
                let _ = writeln!(
                    s,
                    "light_source {{ {} color rgb {} parallel point_at <0, 0, 0>{shadowless} }}",
                    v3(from),
                    v3(intensity)
                );
            }
        }
    }
}

/// A height ramp as a `gradient y` pigment. POV-Ray's gradient repeats with period 1:
/// it is scaled over a height range covering both the stops and the object, so nothing
/// wraps, and the end colours hold beyond the stops as the ramp's do.
fn ramp_pigment(o: &Object, r: &texfrac_texture::ColorRamp, t: f64) -> String {
    let b = o.bounds();
    let stops = r.stops();
    let lo = stops[0].0.min(b.min.y) - 1e-3;
    let hi = stops[stops.len() - 1].0.max(b.max.y) + 1e-3;
    let span = hi - lo;
    let mut map = format!("[0 {}]", rgb(stops[0].1, t));
    for (h, c) in stops {
        let _ = write!(map, " [{} {}]", (h - lo) / span, rgb(*c, t));
    }
    let _ = write!(map, " [1 {}]", rgb(stops[stops.len() - 1].1, t));
    format!(
        "pigment {{ gradient y color_map {{ {map} }} scale <1, {span}, 1> translate <0, {lo}, 0> }}"
    )
}

/// The object's POV-Ray statement, wearing `looks`.
fn object(o: &Object, looks: &Looks<'_>) -> String {
    let user = o.transform.affine();
    let (body_look, plain_look) = (&looks.body, &looks.plain);
    match &o.spec {
        ShapeSpec::Sphere {
            center,
            radius,
            theta,
        } => {
            let clip = theta_clip(*theta);
            let a = user * DAffine3::from_translation(*center);
            format!(
                "sphere {{ <0, 0, 0>, {radius} {clip} {body_look} {} }}",
                matrix(a)
            )
        }
        ShapeSpec::Cylinder {
            base,
            axis,
            radius,
            caps,
            theta,
        } => {
            let placed = (user * frame(*base, *axis), axis.length());
            revolved(false, placed, (*radius, *radius), *caps, *theta, looks)
        }
        ShapeSpec::Cone {
            base,
            axis,
            radius_base,
            radius_top,
            caps,
            theta,
        } => {
            let placed = (user * frame(*base, *axis), axis.length());
            let r = (*radius_base, *radius_top);
            revolved(true, placed, r, *caps, *theta, looks)
        }
        ShapeSpec::Plane {
            point,
            normal,
            size: None,
        } => {
            // Written in world space, where its patterns' expressions are (param_exprs).
            let n = (o.transform.normal(*normal)).normalize();
            let q = o.transform.point(*point);
            let (n, q) = (m(n), m(q));
            format!("plane {{ {}, {} {body_look} }}", v3(n), n.dot(q))
        }
        ShapeSpec::Plane { size: Some(_), .. } => {
            let [a, b, cc, d] = rectangle_corners(o);
            format!(
                "mesh2 {{ vertex_vectors {{ 4, {}, {}, {}, {} }} face_indices {{ 2, <0, 1, 2>, <0, 2, 3> }} {body_look} }}",
                v3(a),
                v3(b),
                v3(cc),
                v3(d)
            )
        }
        ShapeSpec::Mesh { mesh, .. } | ShapeSpec::Terrain { mesh, .. } => {
            mesh2(o, mesh, plain_look)
        }
        ShapeSpec::Bezier { .. } if looks.patterned || looks.bump.is_some() => {
            uv_patches(o, body_look, looks.bump)
        }
        ShapeSpec::Bezier { patches } => bicubic_patches(o, patches, plain_look),
        ShapeSpec::Spheres { set, .. } => sphere_set(user, set, looks),
        ShapeSpec::TileSet { .. } => unreachable!("object_statement refuses tile sets"),
    }
}

/// A set of spheres placed by `user`: each sphere as a `sphere` object statement would
/// write it when its look has a pattern (which POV-Ray then maps in each sphere's own
/// frame, as texfrac does), else at their centres wearing the look once (a line of about
/// 40 bytes a sphere), in one `union`. A set with a colour a sphere gives each its
/// pigment over a declared texture.
fn sphere_set(user: DAffine3, set: &texfrac_geometry::SphereSet, looks: &Looks<'_>) -> String {
    let mut out = String::with_capacity(48 * set.len() + 256);
    // What sphere k wears of its own in a set with colours: its colour over the declared
    // texture (the others wear the shared look).
    let own = |k: usize| {
        looks.colored.as_ref().map(|c| {
            let [r, g, b] = c.colors[k].map(f64::from);
            let interior = c.interior.as_deref().unwrap_or("");
            let pigment = rgb(DVec3::new(r, g, b), c.t);
            format!(
                "texture {{ {} pigment {{ {pigment} }} }} {interior}",
                c.texture
            )
        })
    };
    if let Some(c) = &looks.colored {
        let _ = writeln!(out, "#declare {} = {}", c.texture, c.declared);
    }
    // One union either way, so that a transmitting set's flags (`with_flags`) cover it.
    if looks.patterned {
        out.push_str("union {\n");
        for (k, &[x, y, z, r]) in set.spheres().iter().enumerate() {
            let a = user * DAffine3::from_translation(DVec3::new(x, y, z));
            let _ = writeln!(
                out,
                "  sphere {{ <0, 0, 0>, {r} {} {} }}",
                own(k).as_deref().unwrap_or(&looks.body),
                matrix(a)
            );
        }
        out.push('}');
        return out;
    }
    out.push_str("union {\n");
    for (k, &[x, y, z, r]) in set.spheres().iter().enumerate() {
        let own = own(k).unwrap_or_default();
        let _ = writeln!(
            out,
            "  sphere {{ {}, {r} {own} }}",
            v3(m(DVec3::new(x, y, z)))
        );
    }
    let shared = if looks.colored.is_some() {
        ""
    } else {
        &looks.body
    };
    let _ = write!(out, "  {shared} {}\n}}", matrix(user));
    out
}

/// Grid cells along each parameter of a patch written as a uv-mapped `mesh2`: as fine as
/// the `bicubic_patch` tessellation (`u_steps 5`, 32 x 32) of unpatterned patches, and
/// four times finer when the vertex normals carry a bump function.
const PATCH_GRID: u32 = 32;
const BUMPED_PATCH_GRID: u32 = 128;

/// Textured or bumped Bezier patches as one `mesh2` sampled at the surface's own
/// `P(u, v)` with its `(u, v)`, wearing `look` through `uv_mapping`, so that the pattern
/// expressions (`x`, `y` there: see [`param_exprs`]) read the patch's `(u, v)` as ours
/// do. The vertex normals are the surface's, perturbed by `bump` as texfrac perturbs them
/// (Blinn's formula over the patch's own tangents): POV-Ray's normal patterns under
/// `uv_mapping` perturb along (u, v) axes, not along the surface.
fn uv_patches(o: &Object, look: &str, bump: Option<&texfrac_texture::Bump>) -> String {
    let shape = o.shape();
    let n = if bump.is_some() {
        BUMPED_PATCH_GRID
    } else {
        PATCH_GRID
    };
    let (mut pos, mut nrm, mut uvs, mut faces) =
        (String::new(), String::new(), String::new(), String::new());
    let (mut count, mut tris) = (0u32, 0u32);
    for part in shape.parts().iter() {
        let first = count;
        for j in 0..=n {
            for i in 0..=n {
                let uv = DVec2::new(f64::from(i) / f64::from(n), f64::from(j) / f64::from(n));
                let sp = shape.surface(part, uv).expect("the part exists");
                let normal = o
                    .bumped_normal(
                        bump,
                        part,
                        (uv, &texfrac_texture::Footprint::POINT),
                        (sp.dpdu, sp.dpdv, sp.n),
                    )
                    .unwrap_or(sp.n);
                let _ = write!(pos, ", {}", v3(m(sp.p)));
                let _ = write!(nrm, ", {}", v3(m(normal)));
                let _ = write!(uvs, ", <{}, {}>", uv.x, uv.y);
                count += 1;
            }
        }
        let w = n + 1;
        for j in 0..n {
            for i in 0..n {
                let a = first + j * w + i;
                let _ = write!(
                    faces,
                    ", <{a}, {}, {}>, <{a}, {}, {}>",
                    a + 1,
                    a + w + 1,
                    a + w + 1,
                    a + w
                );
                tris += 2;
            }
        }
    }
    format!(
        "mesh2 {{ vertex_vectors {{ {count}{pos} }} normal_vectors {{ {count}{nrm} }} \
         uv_vectors {{ {count}{uvs} }} face_indices {{ {tris}{faces} }} \
         texture {{ uv_mapping {look} }} }}"
    )
}

/// A triangle mesh as `mesh2`, with its vertex normals when it has them. Placed by its
/// object's transform, it is written in its own frame with that `matrix`: POV-Ray then
/// interpolates the normals there and maps the result, as texfrac does (interpolating
/// normals mapped and normalised per vertex would weight them otherwise under a
/// non-uniform scale).
fn mesh2(o: &Object, mesh: &texfrac_geometry::TriangleMesh, look: &str) -> String {
    let placed = o.transform.affine() != DAffine3::IDENTITY;
    let point = |q: DVec3| if placed { q } else { o.transform.point(q) };
    let normal = |n: DVec3| {
        if placed {
            n.normalize()
        } else {
            o.transform.normal(n).normalize()
        }
    };
    let mut b = format!("mesh2 {{ vertex_vectors {{ {}", mesh.positions().len());
    for &q in mesh.positions() {
        let _ = write!(b, ", {}", v3(m(point(q))));
    }
    b.push_str(" }");
    if let Some(ns) = mesh.normals() {
        let _ = write!(b, " normal_vectors {{ {}", ns.len());
        for &n in ns {
            let _ = write!(b, ", {}", v3(m(normal(n))));
        }
        b.push_str(" }");
    }
    let _ = write!(b, " face_indices {{ {}", mesh.triangles().len());
    for t in mesh.triangles() {
        let _ = write!(b, ", <{}, {}, {}>", t[0], t[1], t[2]);
    }
    let place = if placed {
        format!(" {}", matrix(o.transform.affine()))
    } else {
        String::new()
    };
    let _ = write!(b, " }} {look}{place} }}");
    b
}

/// Bezier patches as a union of `bicubic_patch`es.
fn bicubic_patches(o: &Object, patches: &[[[DVec3; 4]; 4]], look: &str) -> String {
    let mut b = String::from("union { ");
    for cp in patches {
        b.push_str("bicubic_patch { type 1 flatness 0 u_steps 5 v_steps 5");
        // POV-Ray's 16 points run along u fastest within each row of v: our [i][j] has i
        // along u, so row j lists i = 0..3.
        for j in 0..4 {
            for row in cp {
                let _ = write!(b, ", {}", v3(m(o.transform.point(row[j]))));
            }
        }
        b.push_str(" } ");
    }
    let _ = write!(b, "{look} }}");
    b
}

/// A capped or open cylinder (POV-Ray's `cylinder`) or cone (`cone`): `placed` is its local
/// frame (axis along y) and length, `radii` its base and top radii. Textures and bumps
/// belong to the body only, so a patterned solid with caps, or a solid with one cap, is
/// the open body plus plain discs.
fn revolved(
    cone: bool,
    (place, l): (DAffine3, f64),
    (r0, r1): (f64, f64),
    caps: Caps,
    theta: texfrac_geometry::ThetaRange,
    looks: &Looks,
) -> String {
    let (patterned, body_look, plain_look) = (looks.patterned, &looks.body, &looks.plain);
    // A pointed cone has no top cap: only the base counts.
    let caps = if r1 == 0.0 && caps == Caps::Bottom {
        Caps::Both
    } else {
        caps
    };
    let clip = theta_clip(theta);
    let head = if cone {
        format!("cone {{ <0, 0, 0>, {r0}, <0, {l}, 0>, {r1}")
    } else {
        format!("cylinder {{ <0, 0, 0>, <0, {l}, 0>, {r0}")
    };
    let place = matrix(place);
    if caps == Caps::None {
        return format!("{head} open {clip} {body_look} {place} }}");
    }
    if !patterned && caps == Caps::Both {
        return format!("{head} {clip} {plain_look} {place} }}");
    }
    // The open body plus a plain disc for each cap kept: POV-Ray's solids have both caps
    // or none, and texture patterns belong to the body only.
    let mut u = format!("union {{ {head} open {body_look} }} ");
    if r0 > 0.0 && matches!(caps, Caps::Both | Caps::Bottom) {
        let _ = write!(u, "disc {{ <0, 0, 0>, <0, -1, 0>, {r0} {plain_look} }} ");
    }
    if r1 > 0.0 && matches!(caps, Caps::Both | Caps::Top) {
        let _ = write!(u, "disc {{ <0, {l}, 0>, <0, 1, 0>, {r1} {plain_look} }} ");
    }
    let _ = write!(u, "{clip} {place} }}");
    u
}

/// A plane's points at `(u, v) = (0,0), (1,0), (1,1), (0,1)` (a rectangle's corners),
/// evaluated by the shape itself, mirrored.
fn rectangle_corners(o: &Object) -> [DVec3; 4] {
    let corner = |u: f64, v: f64| {
        m(o.shape()
            .surface(Part::Body, DVec2::new(u, v))
            .expect("a rectangle has a body")
            .p)
    };
    [
        corner(0.0, 0.0),
        corner(1.0, 0.0),
        corner(1.0, 1.0),
        corner(0.0, 1.0),
    ]
}

/// POV-Ray expressions of an object's natural parameters (`theta, phi` on a sphere,
/// `theta, h` on a cylinder or cone, `u, v` on a plane or Bezier patch) in the frame where
/// its patterns are declared: the local, mirrored frame of quadrics (our azimuth
/// `atan2(x, z)` is `atan2(x', -z')` there, brought into `[theta_min, theta_min + 2 pi)`),
/// world space for planes (rectangles are written as meshes without a placement, infinite
/// planes by their world normal and offset), and `uv_mapping`'s `(x, y) = (u, v)` for
/// patches.
fn param_exprs(o: &Object) -> Option<(String, String)> {
    let azimuth = |t0: f64| {
        format!("({t0} + (atan2(x, -z) - {t0} - 2 * pi * floor((atan2(x, -z) - {t0}) / (2 * pi))))")
    };
    match &o.spec {
        // In each sphere's own frame (a set's spheres wear the pattern one by one).
        ShapeSpec::Sphere { .. } | ShapeSpec::Spheres { .. } => Some((
            azimuth(o.spec.azimuths().min()),
            "atan2(y, sqrt(x * x + z * z))".into(),
        )),
        ShapeSpec::Cylinder { theta, .. } | ShapeSpec::Cone { theta, .. } => {
            Some((azimuth(theta.min()), "y".into()))
        }
        ShapeSpec::Bezier { .. } => Some(("x".into(), "y".into())),
        ShapeSpec::Plane { .. } => {
            let [c, b, _, d] = rectangle_corners(o);
            let (eu, ev) = (b - c, d - c);
            let coord = |e: DVec3| {
                let e = e / e.length_squared();
                format!(
                    "((x - {}) * {} + (y - {}) * {} + (z - {}) * {})",
                    c.x, e.x, c.y, e.y, c.z, e.z
                )
            };
            Some((coord(eu), coord(ev)))
        }
        _ => None,
    }
}

/// An image for POV-Ray to read beside the exported scene: 16-bit PNG data, linear.
#[derive(Clone, Debug, PartialEq)]
pub struct PovImage {
    /// File name, relative to the scene file.
    pub file: String,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// 1 (grey) or 3 (RGB) channels.
    pub channels: u8,
    /// Row-major samples, top row first, `channels` per pixel.
    pub data: Vec<u16>,
}

/// A scene exported for POV-Ray: the scene text and the images it reads.
#[derive(Clone, Debug)]
pub struct PovExport {
    /// The `.pov` file's text.
    pub text: String,
    /// Images to write beside it (textures and height tables), named in `text`.
    pub images: Vec<PovImage>,
}

fn u16_of(v: f64) -> u16 {
    (v.clamp(0.0, 1.0) * 65535.0).round() as u16
}

/// Pattern values just under 1: POV-Ray wraps a pattern's value into `[0, 1)`, so an
/// image value of exactly 1 would read as 0. Colour maps end at this value instead.
const TOP: f64 = 0.999_999;

/// The body's texture pigment and bump normal (empty when none), as POV-Ray patterns over
/// [`param_exprs`]. Images and height tables are written as 16-bit linear PNGs read through
/// `function { pigment { image_map { ... gamma 1.0 } } }`, so POV-Ray reads the texels
/// we interpolate; declarations are appended to `s`.
fn body_pattern(
    o: &Object,
    k: usize,
    mat: &SceneMaterial,
    prefix: &str,
    s: &mut String,
    images: &mut Vec<PovImage>,
) -> Result<(Option<String>, String), Refusal> {
    if mat.texture.is_none() && mat.bump.is_none() {
        return Ok((None, String::new()));
    }
    if matches!(o.spec, ShapeSpec::Mesh { .. } | ShapeSpec::Terrain { .. }) {
        // texfrac shows mesh faces in the plain material (Object::surface_for).
        return Ok((None, String::new()));
    }
    let (Some(sm), Some((p1, p2))) = (&o.surface, param_exprs(o)) else {
        return Err(unsupported(o, "a texture or bump on this shape"));
    };
    let lm = sm.map;
    let mut patterns = Patterns {
        transmit: transmittance(&mat.phong),
        k,
        prefix,
        xi: format!("(({p1} - {}) / {})", lm.b, lm.a),
        yi: format!("(({p2} - {}) / {})", lm.d, lm.c),
        p1,
        p2,
        declarations: s,
        images,
    };
    let pigment = mat
        .texture
        .as_ref()
        .map(|layer| patterns.pigment(layer, mat.phong.color));
    // Bezier patches carry their bumps in their vertex normals (see `uv_patches`).
    let normal = match &mat.bump {
        Some(bump) if !matches!(o.spec, ShapeSpec::Bezier { .. }) => patterns.normal(bump),
        _ => String::new(),
    };
    Ok((pigment, normal))
}

/// What the body patterns of object `o` (the `k`-th) are written with: the texture-space
/// coordinates `x_i`, `y_i` and the natural parameters as POV-Ray expressions, and where
/// declarations and images go.
struct Patterns<'a> {
    /// Transmittance of the colours written.
    transmit: f64,
    k: usize,
    prefix: &'a str,
    xi: String,
    yi: String,
    p1: String,
    p2: String,
    declarations: &'a mut String,
    images: &'a mut Vec<PovImage>,
}

impl Patterns<'_> {
    /// Expression `e` wrapped into the texture square.
    fn wrap(e: &str, w: texfrac_texture::Wrap) -> String {
        use texfrac_texture::Wrap;
        match w {
            Wrap::Repeat => format!("({e} - floor({e}))"),
            Wrap::Clamp => format!("min(max({e}, 0), 1)"),
            // Period 2, rising on [0, 1] and falling on [1, 2], as `Wrap::apply`.
            Wrap::Mirror => format!("(1 - abs({e} - 2 * floor({e} / 2) - 1))"),
        }
    }

    /// `(x_i, y_i)` wrapped by `w`.
    fn square(&self, w: texfrac_texture::Wrap) -> (String, String) {
        (Self::wrap(&self.xi, w), Self::wrap(&self.yi, w))
    }

    /// Declares image `image` (16-bit PNG `file`) as the function `name`. POV-Ray's planar
    /// image map puts the image's bottom row at y = 0: ours has row 0 at the top, so
    /// lookups are at `(x_i, 1 - y_i)`. Its bilinear interpolation centres texel i on
    /// `(i + 1/2) / width`, as ours does (imageutil.cpp: Interp).
    fn declare(&mut self, name: &str, image: PovImage, interpolate: bool, once: bool) {
        let _ = writeln!(
            self.declarations,
            "#declare {name} = function {{ pigment {{ image_map {{ png \"{}\" gamma 1.0{}{} }} }} }}",
            image.file,
            if interpolate { " interpolate 2" } else { "" },
            if once { " once" } else { "" }
        );
        self.images.push(image);
    }

    /// The texture `layer` over `base` as a pigment.
    fn pigment(&mut self, layer: &texfrac_texture::TextureLayer, base: DVec3) -> String {
        use texfrac_texture::{Texture, Wrap};
        let (sx, sy) = self.square(layer.wrap);
        let w = layer.weight;
        let two = |f: String, a: DVec3, b: DVec3| {
            format!(
                "pigment {{ function {{ {f} }} color_map {{ [0 {}] [1 {}] }} }}",
                rgb(base.lerp(a, w), self.transmit),
                rgb(base.lerp(b, w), self.transmit)
            )
        };
        match &layer.texture {
            Texture::Grid {
                cells,
                line_width,
                line,
                fill,
                ..
            } => {
                let dist = |v: &str, n: f64| format!("abs({v} * {n} - floor({v} * {n} + 0.5))");
                let f = format!(
                    "select(min({}, {}) - {}, 1, 0)",
                    dist(&sx, cells.x),
                    dist(&sy, cells.y),
                    0.5 * line_width
                );
                two(f, *fill, *line)
            }
            Texture::Checker { cells, a, b, .. } => {
                let f = format!(
                    "mod(floor({sx} * {0}) + floor({sy} * {1}), 2)",
                    cells.x, cells.y
                );
                two(f, *a, *b)
            }
            Texture::Image { image, filter } => {
                let name = format!("TEX{}", self.k);
                let (iw, ih) = (image.width(), image.height());
                let mut data = Vec::with_capacity(iw * ih * 3);
                for j in 0..ih {
                    for i in 0..iw {
                        data.extend(image.texel(i, j).to_array().map(u16_of));
                    }
                }
                let png = PovImage {
                    file: format!("{}-o{}-texture.png", self.prefix, self.k),
                    width: iw as u32,
                    height: ih as u32,
                    channels: 3,
                    data,
                };
                let bilinear = *filter != texfrac_texture::Filter::Nearest;
                self.declare(&name, png, bilinear, layer.wrap != Wrap::Repeat);
                // Three function pigments, one a channel, averaged: each maps its channel
                // to (1 - w) base + 3 w c e_channel, so the average is (1 - w) base + w c.
                let mut map = String::new();
                for (c, unit) in ["red", "green", "blue"]
                    .iter()
                    .zip([DVec3::X, DVec3::Y, DVec3::Z])
                {
                    let _ = write!(
                        map,
                        " [1 function {{ {TOP} * {name}({sx}, 1 - {sy}, 0).{c} }} color_map {{ [0 {}] [{TOP} {}] }}]",
                        rgb(base * (1.0 - w), self.transmit),
                        rgb(base * (1.0 - w) + unit * (3.0 * w), self.transmit)
                    );
                }
                format!("pigment {{ average pigment_map {{{map} }} }}")
            }
        }
    }

    /// The bump function as a `normal`. POV-Ray 3.7 perturbs a normal by a pattern by
    /// sampling it at four tetrahedral offsets `accuracy` away and adding `Amount * -5 *
    /// 0.02 / accuracy` times the values along those directions (its normal.cpp), which
    /// for a smooth pattern is `-(2/15) Amount grad f`. Blinn's normal is, to first
    /// order, `n - grad_s F`; so `Amount = 7.5` is the same perturbation, not a fitted
    /// value. Pattern values wrap into [0, 1), so F is offset by 0.5 (a constant does not
    /// change the gradient).
    fn normal(&mut self, bump: &texfrac_texture::Bump) -> String {
        use texfrac_texture::{Bump, Wrap};
        let (p1, p2) = (&self.p1, &self.p2);
        match bump {
            Bump::Sine { k1, k2, .. } => {
                let (shrink, amount) = wrap_safe(k1.abs());
                // `accuracy 0.001` keeps the finite difference close to the derivative.
                format!(
                    "normal {{ function {{ 0.5 + {} * sin({k2} * {p1}) * sin({k2} * {p2}) }} {amount} accuracy 0.001 }}",
                    k1 * shrink
                )
            }
            Bump::Table {
                table,
                amplitude,
                wrap: w,
                ..
            } => {
                let (tw, th) = (table.width(), table.height());
                let mut vals = Vec::with_capacity(tw * th);
                for j in 0..th {
                    for i in 0..tw {
                        vals.push(table.texel(i, j));
                    }
                }
                let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let span = (hi - lo).max(f64::MIN_POSITIVE);
                let (shrink, amount) = wrap_safe((amplitude * span).abs());
                let scale = amplitude * span * shrink;
                let name = format!("HGT{}", self.k);
                let png = PovImage {
                    file: format!("{}-o{}-height.png", self.prefix, self.k),
                    width: tw as u32,
                    height: th as u32,
                    channels: 1,
                    data: vals.iter().map(|v| u16_of((v - lo) / span)).collect(),
                };
                let (sx, sy) = self.square(*w);
                self.declare(&name, png, true, *w != Wrap::Repeat);
                // The height table's texel in the parameters' units sets the finite
                // difference's reach (see the module notes on table bumps).
                format!(
                    "normal {{ function {{ 0.5 + {scale} * {name}({sx}, 1 - {sy}, 0).red }} {amount} accuracy {TABLE_ACCURACY} }}"
                )
            }
        }
    }
}

/// The factor that keeps a bump function of largest magnitude `peak` inside POV-Ray's
/// pattern range (values wrap at 1, and the function is offset by 0.5), and the normal
/// `Amount` that undoes it: 7.5 (Blinn's first order, see `Patterns::normal`) divided by
/// the factor. Functions already inside keep factor 1.
fn wrap_safe(peak: f64) -> (f64, f64) {
    if peak < 0.45 {
        (1.0, 7.5)
    } else {
        let shrink = 0.4 / peak;
        (shrink, 7.5 / shrink)
    }
}

/// `accuracy` of table bumps' function normals.
const TABLE_ACCURACY: f64 = 0.001;

/// `clipped_by` keeping the azimuths `theta` (ours: from +z toward +x about local +y) of
/// a shape in its local, mirrored frame; empty for a full turn. A point at azimuth phi
/// is kept when sin(phi - theta0) >= 0 and sin(theta1 - phi) >= 0 for a span up to a
/// half turn (the wedge is the intersection of two half-spaces), and when either holds
/// for a longer span (what is cut away is then a wedge under a half turn, where both
/// fail). In POV-Ray's local frame (z' = -z) those are the half-spaces `n . p <= 0` below.
fn theta_clip(theta: texfrac_geometry::ThetaRange) -> String {
    let span = theta.span();
    if span >= std::f64::consts::TAU - 1e-12 {
        return String::new();
    }
    let (t0, t1) = (theta.min(), theta.max());
    let n1 = DVec3::new(-t0.cos(), 0.0, -t0.sin());
    let n2 = DVec3::new(t1.cos(), 0.0, t1.sin());
    let combine = if span > std::f64::consts::PI {
        "union"
    } else {
        "intersection"
    };
    format!(
        "clipped_by {{ {combine} {{ plane {{ {}, 0 }} plane {{ {}, 0 }} }} }}",
        v3(n1),
        v3(n2)
    )
}

fn frame(base: DVec3, axis: DVec3) -> DAffine3 {
    Transform::frame_y_to(base, axis)
        .expect("validated shapes have non-zero axes")
        .affine()
}

impl PovImage {
    /// Writes the image as a 16-bit PNG (grey or RGB), atomically.
    pub fn write_png(&self, path: &std::path::Path) -> Result<(), FramebufferError> {
        use image::{ImageBuffer, ImageFormat, Luma, Rgb};
        let png = |e: image::ImageError| FramebufferError::Png {
            path: path.to_path_buf(),
            reason: e.to_string(),
        };
        let mut bytes = std::io::Cursor::new(Vec::new());
        if self.channels == 1 {
            ImageBuffer::<Luma<u16>, _>::from_raw(self.width, self.height, self.data.clone())
                .expect("width x height samples")
                .write_to(&mut bytes, ImageFormat::Png)
                .map_err(png)?;
        } else {
            ImageBuffer::<Rgb<u16>, _>::from_raw(self.width, self.height, self.data.clone())
                .expect("width x height x 3 samples")
                .write_to(&mut bytes, ImageFormat::Png)
                .map_err(png)?;
        }
        write_bytes_atomically(path, bytes.get_ref())
    }
}

impl SideFile for PovImage {
    fn name(&self) -> &str {
        &self.file
    }
    fn write_to(&self, path: &std::path::Path) -> Result<(), ExportError> {
        Ok(self.write_png(path)?)
    }
}

impl PovExport {
    /// Writes the scene to `pov` and its images beside it (each atomically); returns the
    /// paths written.
    pub fn write(&self, pov: &std::path::Path) -> Result<Vec<std::path::PathBuf>, ExportError> {
        let sides: Vec<&dyn SideFile> = self.images.iter().map(|i| i as &dyn SideFile).collect();
        write_bundle(pov, &self.text, &sides)
    }
}
