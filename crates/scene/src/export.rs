//! Writing a scene for POV-Ray 3.7 (work in progress: geometry, Phong finishes, lights and
//! camera; textures and bumps are not exported yet).
//!
//! Conventions: POV-Ray's world is left-handed, ours right-handed; the exporter mirrors
//! the z axis (every point, direction and placement `M` becomes `S M S`, `S = diag(1, 1,
//! -1)`), which leaves the rendered image unmirrored. POV-Ray's `angle` is the horizontal
//! field of view; ours is vertical, so `angle = 2 atan(tan(fov / 2) * width / height)`
//! with `right x * width / height`. Output is linear (`assumed_gamma 1.0`; render with
//! `File_Gamma=1.0`).

use std::fmt::Write as _;

use glam::{DAffine3, DMat3, DVec2, DVec3};
use texfrac_geometry::{Caps, Part, Transform};
use texfrac_shading::Light;

use crate::{Scene, ShapeSpec};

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

/// An error: what cannot be exported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{object}: {what} cannot be exported to POV-Ray yet")]
pub struct ExportError {
    /// The object.
    pub object: String,
    /// What it has.
    pub what: String,
}

/// The scene as a POV-Ray 3.7 file.
pub fn to_povray(scene: &Scene) -> Result<String, ExportError> {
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
    let shadowless = if st.shadows { "" } else { " shadowless" };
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
    for o in &scene.objects {
        let mat = &scene.materials[o.material];
        // The sine bump on a full sphere: a function normal over the sphere's own
        // (theta, phi), evaluated in its local mirrored frame (theta = atan2(x', -z'),
        // phi the latitude). POV-Ray 3.7 perturbs a normal by a pattern by sampling it at
        // four tetrahedral offsets `accuracy` away and adding `Amount * -5 * 0.02 /
        // accuracy` times the values along those directions (its normal.cpp), which for
        // a smooth pattern is `-(2/15) Amount grad f`. Blinn's normal is, to first order,
        // `n - grad_s F`; so `Amount = 7.5` is the same perturbation, not a fitted value.
        // Pattern values wrap into [0, 1), so F is offset by 0.5 (a constant does not
        // change the gradient); `accuracy 0.001` keeps the finite difference close to
        // the derivative (F's wavelength is 2 pi R / K2 = 0.55 here).
        let local_normal = match (&mat.bump, &o.spec) {
            (None, _) => String::new(),
            (Some(texfrac_texture::Bump::Sine { k1, k2 }), ShapeSpec::Sphere { .. }) => format!(
                "normal {{ function {{ 0.5 + {k1} * sin({k2} * atan2(x, -z)) * sin({k2} * atan2(y, sqrt(x*x + z*z))) }} 7.5 accuracy 0.001 }}"
            ),
            (Some(_), _) => {
                return Err(ExportError {
                    object: o.name.clone(),
                    what: "this bump function".into(),
                });
            }
        };
        let p = &mat.phong;
        // A grid texture on a cylinder or cone body: a function pigment evaluated in the
        // object's own (mirrored) frame, declared before the placement so it moves with
        // the object. Our azimuth is atan2(x, z) = atan2(x', -z'); h = y'.
        let local_pigment = match (&mat.texture, &o.surface, &o.spec) {
            (None, _, _) => None,
            (Some(layer), Some(sm), ShapeSpec::Cylinder { .. } | ShapeSpec::Cone { .. }) => {
                let texfrac_texture::Texture::Grid {
                    cells,
                    line_width,
                    line,
                    fill,
                } = layer.texture
                else {
                    return Err(ExportError {
                        object: o.name.clone(),
                        what: "a texture other than a grid".into(),
                    });
                };
                if layer.wrap != texfrac_texture::Wrap::Clamp {
                    return Err(ExportError {
                        object: o.name.clone(),
                        what: "a texture wrap other than clamp".into(),
                    });
                }
                let t0 = sm.map.to_texture(DVec2::ZERO);
                let tx = sm.map.to_texture(DVec2::X) - t0;
                let ty = sm.map.to_texture(DVec2::Y) - t0;
                let clamp = |e: String| format!("min(max({e}, 0), 1)");
                let xi = clamp(format!("{} + {} * atan2(x, -z)", t0.x, tx.x));
                let yi = clamp(format!("{} + {} * y", t0.y, ty.y));
                let dist = |v: String, n: f64| format!("abs({v} * {n} - floor({v} * {n} + 0.5))");
                let f = format!(
                    "select(min({}, {}) - {}, 1, 0)",
                    dist(xi, cells.x),
                    dist(yi, cells.y),
                    0.5 * line_width
                );
                let (lc, fc) = (
                    p.color.lerp(line, layer.weight),
                    p.color.lerp(fill, layer.weight),
                );
                Some(format!(
                    "pigment {{ function {{ {f} }} color_map {{ [0 rgb {}] [1 rgb {}] }} }}",
                    v3(fc),
                    v3(lc)
                ))
            }
            (Some(_), _, _) => {
                return Err(ExportError {
                    object: o.name.clone(),
                    what: "a texture on this shape".into(),
                });
            }
        };
        let pigment = match &mat.ramp {
            _ if local_pigment.is_some() => String::new(),
            None => format!("pigment {{ rgb {} }}", v3(p.color)),
            Some(r) => {
                // POV-Ray's `gradient y` repeats with period 1: scale it over a height
                // range covering both the stops and the object, so nothing wraps, and
                // hold the end colours beyond the stops as the ramp does.
                let b = o.shape().bounds();
                let stops = r.stops();
                let lo = stops[0].0.min(b.min.y) - 1e-3;
                let hi = stops[stops.len() - 1].0.max(b.max.y) + 1e-3;
                let span = hi - lo;
                let mut map = format!("[0 rgb {}]", v3(stops[0].1));
                for (h, c) in stops {
                    let _ = write!(map, " [{} rgb {}]", (h - lo) / span, v3(*c));
                }
                let _ = write!(map, " [1 rgb {}]", v3(stops[stops.len() - 1].1));
                format!(
                    "pigment {{ gradient y color_map {{ {map} }} scale <1, {span}, 1> translate <0, {lo}, 0> }}"
                )
            }
        };
        let finish = format!(
            "{pigment} finish {{ ambient {} diffuse {} brilliance 1 phong {} phong_size {} reflection {} }}",
            p.ka, p.kd, p.ks, p.shininess, p.reflect
        );
        let user = o.transform.affine();
        let open = |caps: Caps| if caps == Caps::Both { "" } else { " open" };
        let body = match &o.spec {
            ShapeSpec::Sphere {
                center,
                radius,
                theta,
            } => {
                let clip = theta_clip(o, *theta)?;
                let a = user * DAffine3::from_translation(*center);
                format!(
                    "sphere {{ <0, 0, 0>, {radius} {clip} {local_normal} {} ",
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
                partial_caps(o, *caps)?;
                let clip = theta_clip(o, *theta)?;
                let a = user * frame(*base, *axis);
                format!(
                    "cylinder {{ <0, 0, 0>, <0, {}, 0>, {radius}{} {clip} {} {} ",
                    axis.length(),
                    open(*caps),
                    local_pigment.clone().unwrap_or_default(),
                    matrix(a)
                )
            }
            ShapeSpec::Cone {
                base,
                axis,
                radius_base,
                radius_top,
                caps,
                theta,
            } => {
                let clip = theta_clip(o, *theta)?;
                // A pointed cone has no top cap: only the base counts.
                let caps = if *radius_top == 0.0 && *caps == Caps::Bottom {
                    Caps::Both
                } else {
                    *caps
                };
                partial_caps(o, caps)?;
                let a = user * frame(*base, *axis);
                format!(
                    "cone {{ <0, 0, 0>, {radius_base}, <0, {}, 0>, {radius_top}{} {clip} {} {} ",
                    axis.length(),
                    open(caps),
                    local_pigment.clone().unwrap_or_default(),
                    matrix(a)
                )
            }
            ShapeSpec::Plane {
                point,
                normal,
                size: None,
            } => {
                let n = (o.transform.normal(*normal)).normalize();
                let q = o.transform.point(*point);
                let (n, q) = (m(n), m(q));
                format!("plane {{ {}, {} ", v3(n), n.dot(q))
            }
            ShapeSpec::Plane { size: Some(_), .. } => {
                // The rectangle's corners, evaluated by the shape itself.
                let corner = |u: f64, v: f64| {
                    m(o.shape()
                        .surface(Part::Body, DVec2::new(u, v))
                        .expect("a rectangle has a body")
                        .p)
                };
                let (a, b, cc, d) = (
                    corner(0.0, 0.0),
                    corner(1.0, 0.0),
                    corner(1.0, 1.0),
                    corner(0.0, 1.0),
                );
                format!(
                    "mesh2 {{ vertex_vectors {{ 4, {}, {}, {}, {} }} face_indices {{ 2, <0, 1, 2>, <0, 2, 3> }} ",
                    v3(a),
                    v3(b),
                    v3(cc),
                    v3(d)
                )
            }
            ShapeSpec::Mesh { mesh, .. } | ShapeSpec::Terrain { mesh, .. } => {
                let mut b = format!("mesh2 {{ vertex_vectors {{ {}", mesh.positions().len());
                for &q in mesh.positions() {
                    let _ = write!(b, ", {}", v3(m(o.transform.point(q))));
                }
                b.push_str(" }");
                if let Some(ns) = mesh.normals() {
                    let _ = write!(b, " normal_vectors {{ {}", ns.len());
                    for &n in ns {
                        let _ = write!(b, ", {}", v3(m(o.transform.normal(n).normalize())));
                    }
                    b.push_str(" }");
                }
                let _ = write!(b, " face_indices {{ {}", mesh.triangles().len());
                for t in mesh.triangles() {
                    let _ = write!(b, ", <{}, {}, {}>", t[0], t[1], t[2]);
                }
                b.push_str(" } ");
                b
            }
            ShapeSpec::Bezier { patches } => {
                let mut b = String::from("union { ");
                for cp in patches.iter() {
                    b.push_str("bicubic_patch { type 1 flatness 0 u_steps 5 v_steps 5");
                    // POV-Ray's 16 points run along u fastest within each row of v: our
                    // [i][j] has i along u, so row j lists i = 0..3.
                    for j in 0..4 {
                        for row in cp {
                            let _ = write!(b, ", {}", v3(m(o.transform.point(row[j]))));
                        }
                    }
                    b.push_str(" } ");
                }
                b
            }
        };
        let _ = writeln!(s, "{body}{finish} }} // {}", o.name);
    }
    Ok(s)
}

/// `clipped_by` keeping the azimuths `theta` (ours: from +z toward +x about local +y) of
/// a shape in its local, mirrored frame; empty for a full turn. A point at azimuth phi
/// is kept when sin(phi - theta0) >= 0 and sin(theta1 - phi) >= 0, which for a span up to
/// a half turn is the wedge; in POV-Ray's local frame (z' = -z) those are the half-spaces
/// `n . p <= 0` below.
fn theta_clip(
    o: &crate::Object,
    theta: texfrac_geometry::ThetaRange,
) -> Result<String, ExportError> {
    let span = theta.span();
    if span >= std::f64::consts::TAU - 1e-12 {
        return Ok(String::new());
    }
    if span > std::f64::consts::PI + 1e-12 {
        return Err(ExportError {
            object: o.name.clone(),
            what: "an azimuth range over a half turn".into(),
        });
    }
    let (t0, t1) = (theta.min(), theta.max());
    let n1 = DVec3::new(-t0.cos(), 0.0, -t0.sin());
    let n2 = DVec3::new(t1.cos(), 0.0, t1.sin());
    Ok(format!(
        "clipped_by {{ intersection {{ plane {{ {}, 0 }} plane {{ {}, 0 }} }} }}",
        v3(n1),
        v3(n2)
    ))
}

fn frame(base: DVec3, axis: DVec3) -> DAffine3 {
    Transform::frame_y_to(base, axis)
        .expect("validated shapes have non-zero axes")
        .affine()
}

fn partial_caps(o: &crate::Object, caps: Caps) -> Result<(), ExportError> {
    if matches!(caps, Caps::Both | Caps::None) {
        Ok(())
    } else {
        Err(ExportError {
            object: o.name.clone(),
            what: "a single end cap".into(),
        })
    }
}

/// A mesh the Mitsuba scene refers to, to be written as PLY beside the XML.
#[derive(Clone, Debug)]
pub struct ExportMesh {
    /// File name (relative to the XML).
    pub file: String,
    /// Vertex positions, world space.
    pub positions: Vec<[f32; 3]>,
    /// Vertex normals, world space.
    pub normals: Vec<[f32; 3]>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
}

/// The scene for Mitsuba 3 (work in progress: geometry and camera for the `aov`
/// integrator). Mitsuba's world is right-handed with the same camera convention, so no
/// mirroring. Full spheres are Mitsuba's analytic `sphere`; every other shape is
/// tessellated from its own `P(u, v)` on an `n x n` grid per part (meshes as they are),
/// written as PLY. Pixels are sampled with a box filter, so Mitsuba's AOVs are pixel
/// averages, which equal the pixel-centre value wherever the field is linear across the
/// pixel.
pub fn to_mitsuba(scene: &Scene, n: usize, spp: u32) -> (String, Vec<ExportMesh>) {
    let st = scene.settings;
    let c = scene.camera;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<scene version=\"3.0.0\">\n  <integrator type=\"aov\"><string name=\"aovs\" \
         value=\"dd.y:depth,nn:sh_normal,gn:geo_normal,pp:position,uv:uv\"/></integrator>\n  \
         <sensor type=\"perspective\"><float name=\"near_clip\" value=\"1e-5\"/>\
         <float name=\"fov\" value=\"{}\"/>\
         <string name=\"fov_axis\" value=\"y\"/>\
         <transform name=\"to_world\"><lookat origin=\"{}\" target=\"{}\" up=\"{}\"/></transform>\
         <sampler type=\"independent\"><integer name=\"sample_count\" value=\"{spp}\"/></sampler>\
         <film type=\"hdrfilm\"><integer name=\"width\" value=\"{}\"/>\
         <integer name=\"height\" value=\"{}\"/><rfilter type=\"box\"/></film></sensor>",
        c.fov_deg,
        xyz(c.eye),
        xyz(c.look_at),
        xyz(c.up),
        st.width,
        st.height
    );
    let mut meshes = Vec::new();
    for (k, o) in scene.objects.iter().enumerate() {
        if let ShapeSpec::Sphere {
            center,
            radius,
            theta,
        } = &o.spec
        {
            if theta.span() >= std::f64::consts::TAU - 1e-12
                && o.transform.affine() == DAffine3::IDENTITY
            {
                let _ = writeln!(
                    s,
                    "  <shape type=\"sphere\" id=\"o{k}\"><point name=\"center\" value=\"{}\"/>\
                     <float name=\"radius\" value=\"{radius}\"/></shape>",
                    xyz(*center)
                );
                continue;
            }
        }
        let file = format!("o{k}.ply");
        let mesh = tessellate(o, n);
        let _ = writeln!(
            s,
            "  <shape type=\"ply\" id=\"o{k}\"><string name=\"filename\" value=\"{file}\"/></shape>"
        );
        meshes.push(ExportMesh { file, ..mesh });
    }
    s.push_str("</scene>\n");
    (s, meshes)
}

fn xyz(v: DVec3) -> String {
    format!("{}, {}, {}", v.x, v.y, v.z)
}

/// `o` as triangles: meshes as they are, every other shape sampled at its own `P(u, v)`.
fn tessellate(o: &crate::Object, n: usize) -> ExportMesh {
    let f = |v: DVec3| v.as_vec3().to_array();
    if let ShapeSpec::Mesh { mesh, .. } | ShapeSpec::Terrain { mesh, .. } = &o.spec {
        let pos: Vec<[f32; 3]> = mesh
            .positions()
            .iter()
            .map(|&p| f(o.transform.point(p)))
            .collect();
        let nrm = match mesh.normals() {
            Some(ns) => ns
                .iter()
                .map(|&v| f(o.transform.normal(v).normalize()))
                .collect(),
            None => Vec::new(),
        };
        return ExportMesh {
            file: String::new(),
            positions: pos,
            normals: nrm,
            triangles: mesh.triangles().to_vec(),
        };
    }
    let shape = o.shape();
    let mut out = ExportMesh {
        file: String::new(),
        positions: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::new(),
    };
    for part in texfrac_geometry::parts_of(shape, usize::MAX) {
        let base = out.positions.len() as u32;
        for j in 0..=n {
            for i in 0..=n {
                let uv = DVec2::new(i as f64 / n as f64, j as f64 / n as f64);
                let sp = shape.surface(part, uv).expect("the part exists");
                out.positions.push(f(sp.p));
                out.normals.push(f(sp.n));
            }
        }
        let w = (n + 1) as u32;
        for j in 0..n as u32 {
            for i in 0..n as u32 {
                let a = base + j * w + i;
                out.triangles.push([a, a + 1, a + w + 1]);
                out.triangles.push([a, a + w + 1, a + w]);
            }
        }
    }
    out
}
