//! The shapes compared with Embree, each with Embree's stand-in.

use glam::{DVec2, DVec3};
use texfrac_fractal::{Terrain, TerrainParams};
use texfrac_geometry::{
    BezierSurface, Caps, Cone, Cylinder, GeometryError, Part, Shape, Sphere, Transform,
    Transformed, TriangleMesh,
};

use crate::verify::{Case, EmbreeGeometry, Representation};

/// f32 positions as f64 (exactly), for building our mesh from Embree's very vertices.
/// `ours`, a sphere of radius `r` about `c`, against Embree's `SPHERE_POINT` at the
/// f32-rounded centre and radius, with the exact implicit oracle.
pub(crate) fn sphere_point_case(
    name: &str,
    description: String,
    ours: Box<dyn Shape>,
    c: DVec3,
    r: f64,
) -> Case {
    let c32 = c.as_vec3();
    Case {
        name: name.into(),
        description,
        ours,
        embree: EmbreeGeometry::Spheres(vec![[c32.x, c32.y, c32.z, r as f32]]),
        representation: Representation::Analytic,
        center: c,
        scale: r,
        min_radius: r,
        radius_at: None,
        boundary: Vec::new(),
        rims: Vec::new(),
        grid: None,
        implicit: Some(Box::new(move |p: DVec3| (p - c).length() - r)),
        closed: true,
        embree_trusted: true,
        robust: false,
    }
}

/// A sphere of radius 1.3 about `(0.4, -0.2, 0.7)` against `SPHERE_POINT`.
pub fn sphere() -> Case {
    let r = 1.3;
    // Our sphere sits at the f32-rounded centre, so both have the same geometry.
    let c = DVec3::new(0.4, -0.2, 0.7).as_vec3().as_dvec3();
    let ours = Transformed::new(Sphere::new(r).unwrap(), Transform::translate(c).unwrap());
    sphere_point_case(
        "sphere",
        "sphere r = 1.3 vs Embree SPHERE_POINT".into(),
        Box::new(ours),
        c,
        r,
    )
}

/// A capped cylinder or frustum from `base` along `axis` with radii `r0`, `r1`, against
/// Embree's `CONE_LINEAR_CURVE` (whose segments are capped at both ends).
pub fn capped_cone(name: &str, base: DVec3, axis: DVec3, r0: f64, r1: f64) -> Case {
    let (b32, a32) = (base.as_vec3().as_dvec3(), axis.as_vec3().as_dvec3());
    let top = (b32 + a32).as_vec3();
    let h = a32.length();
    let shape: Box<dyn Shape> = if r0 == r1 {
        Box::new(Transformed::new(
            Cylinder::new(r0, h).unwrap().with_caps(Caps::Both),
            Transform::frame_y_to(b32, a32).unwrap(),
        ))
    } else {
        Box::new(Transformed::new(
            Cone::new(r0, r1, h).unwrap().with_caps(Caps::Both),
            Transform::frame_y_to(b32, a32).unwrap(),
        ))
    };
    let b = b32.as_vec3();
    let scale = (0.5 * h).hypot(r0.max(r1));
    Case {
        name: name.into(),
        description: format!(
            "capped {} r = {r0}..{r1}, height {h:.3} vs Embree CONE_LINEAR_CURVE",
            if r0 == r1 { "cylinder" } else { "cone" }
        ),
        ours: shape,
        embree: EmbreeGeometry::Cones(vec![[
            [b.x, b.y, b.z, r0 as f32],
            [top.x, top.y, top.z, r1 as f32],
        ]]),
        representation: Representation::Analytic,
        center: b32 + 0.5 * a32,
        scale,
        min_radius: r0.min(r1).max(0.05 * r0.max(r1)),
        radius_at: None,
        boundary: Vec::new(),
        rims: vec![(b32, a32 / h, r0), (b32 + a32, a32 / h, r1)],
        grid: None,
        implicit: Some(Box::new(move |p: DVec3| {
            frustum_distance(b32, a32, r0, r1, p)
        })),
        closed: true,
        embree_trusted: true,
        robust: false,
    }
}

/// A triangle tessellation of `shape`'s parts on an `n x n` grid of `(u, v)` each, the
/// vertices on the surface; returns f32 positions and triangles.
fn tessellate(shape: &dyn Shape, parts: &[Part], n: usize) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    for &part in parts {
        let base = pos.len() as u32;
        for j in 0..=n {
            for i in 0..=n {
                let uv = DVec2::new(i as f64 / n as f64, j as f64 / n as f64);
                let p = shape.surface(part, uv).expect("part exists").p;
                pos.push(p.as_vec3().to_array());
            }
        }
        let w = (n + 1) as u32;
        for j in 0..n as u32 {
            for i in 0..n as u32 {
                let a = base + j * w + i;
                tris.push([a, a + 1, a + w + 1]);
                tris.push([a, a + w + 1, a + w]);
            }
        }
    }
    (pos, tris)
}

/// The largest distance from the tessellation's triangles to the surface, measured at
/// 16 x 16 points of every triangle pair of a (u, v) cell against the surface at the same
/// (u, v) (the bilinear lift), times 1.25 for the points between the samples. For the
/// smooth shapes here this converges quickly; it is a measured bound, stated as such.
fn sagitta(shape: &dyn Shape, parts: &[Part], n: usize) -> (f64, f64) {
    let mut worst = 0.0f64;
    let mut dev = 0.0f64;
    for &part in parts {
        let at = |u: f64, v: f64| shape.surface(part, DVec2::new(u, v)).unwrap().p;
        for j in 0..n {
            for i in 0..n {
                let (u0, v0, d) = (i as f64 / n as f64, j as f64 / n as f64, 1.0 / n as f64);
                let (a, b, c, e) = (
                    at(u0, v0),
                    at(u0 + d, v0),
                    at(u0 + d, v0 + d),
                    at(u0, v0 + d),
                );
                for sj in 0..=16 {
                    for si in 0..=16 {
                        let (s, t) = (f64::from(si) / 16.0, f64::from(sj) / 16.0);
                        // The two triangles (a, b, c) and (a, c, e) of the cell.
                        let flat = if s >= t {
                            a + s * (b - a) + t * (c - b)
                        } else {
                            a + t * (e - a) + s * (c - e)
                        };
                        let p = at(u0 + s * d, v0 + t * d);
                        worst = worst.max((p - flat).length());
                        let face = if s >= t {
                            (b - a).cross(c - a)
                        } else {
                            (c - a).cross(e - a)
                        };
                        let sn = shape
                            .surface(part, DVec2::new(u0 + s * d, v0 + t * d))
                            .unwrap()
                            .n;
                        if face.length_squared() > 0.0 {
                            dev = dev.max(face.normalize().dot(sn).abs().min(1.0).acos());
                        }
                    }
                }
            }
        }
    }
    (1.25 * worst, 1.25 * dev)
}

/// The smallest radius of curvature of `shape`'s parts, measured on an `n x n` grid of
/// `(u, v)` per part as the largest turn of the normal per unit of arc between grid
/// neighbours, over 1.25 for the curvature between the samples (as [`sagitta`] allows
/// for the distance between them); floored at `floor` (a cone's apex turns the normal
/// without bound). For a free-form surface this is what the silhouette band needs: a
/// wave's crest or trough is a silhouette too.
pub(crate) fn measured_curvature_radius(shape: &dyn Shape, n: usize, floor: f64) -> f64 {
    let mut kappa = 0.0f64;
    for part in shape.parts().iter() {
        let at = |i: usize, j: usize| {
            let uv = DVec2::new(i as f64 / n as f64, j as f64 / n as f64);
            shape.surface(part, uv).expect("part exists")
        };
        for j in 0..=n {
            for i in 0..=n {
                let a = at(i, j);
                for b in [(i < n).then(|| at(i + 1, j)), (j < n).then(|| at(i, j + 1))]
                    .into_iter()
                    .flatten()
                {
                    let arc = (b.p - a.p).length();
                    if arc > 0.0 {
                        kappa = kappa.max(a.n.dot(b.n).clamp(-1.0, 1.0).acos() / arc);
                    }
                }
            }
        }
    }
    if kappa > 0.0 {
        (1.0 / (1.25 * kappa)).max(floor)
    } else {
        f64::INFINITY
    }
}

/// Distance-like implicit function of a capped frustum from `base` along `axis`: the
/// largest of the signed distances to the side (measured across the axis) and to the two
/// end planes; zero exactly on the surface.
fn frustum_distance(base: DVec3, axis: DVec3, r0: f64, r1: f64, p: DVec3) -> f64 {
    let h = axis.length();
    let a = axis / h;
    let q = p - base;
    let y = q.dot(a);
    let radial = (q - y * a).length();
    let r = r0 + (r1 - r0) * (y / h);
    // Distance to the slanted side along its normal.
    let slope = (r1 - r0) / h;
    let side = (radial - r) / (1.0 + slope * slope).sqrt();
    side.max(-y).max(y - h)
}

/// Where a case sits: bounding centre and radius, and its smallest curvature radius.
pub(crate) struct Extent {
    pub(crate) center: DVec3,
    pub(crate) scale: f64,
    pub(crate) min_radius: f64,
}

/// `shape` against an `n x n`-per-part tessellation of it.
pub(crate) fn tessellated_case(
    name: &str,
    description: &str,
    shape: Box<dyn Shape>,
    n: usize,
    extent: Extent,
    radius_at: Option<fn(&Case, DVec3) -> f64>,
) -> Case {
    let Extent {
        center,
        scale,
        min_radius,
    } = extent;
    let parts: Vec<Part> = shape.parts().iter().collect();
    let (positions, triangles) = tessellate(shape.as_ref(), &parts, n);
    let (sag, dev) = sagitta(shape.as_ref(), &parts, n);
    // Edges used by one triangle (by index): the open rim and the seams between parts.
    let mut uses = std::collections::HashMap::new();
    for t in &triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_insert(0u32) += 1;
        }
    }
    let at = |i: u32| DVec3::from(positions[i as usize].map(f64::from));
    // The shortest non-degenerate triangle edge (apex rings collapse to points).
    let cell = triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .map(|(a, b)| (at(a) - at(b)).length())
        .filter(|&l| l > 0.0)
        .fold(f64::INFINITY, f64::min);
    let boundary = uses
        .iter()
        .filter(|(_, c)| **c == 1)
        .map(|(&(a, b), _)| (at(a), at(b)))
        .filter(|(a, b)| a != b)
        .collect();
    Case {
        name: name.into(),
        description: format!(
            "{description}, {} triangles, sagitta {sag:.2e}",
            triangles.len()
        ),
        ours: shape,
        embree: EmbreeGeometry::Triangles {
            positions,
            triangles,
        },
        representation: Representation::Tessellated {
            sagitta: sag,
            normal_dev: dev,
        },
        center,
        scale,
        min_radius,
        radius_at,
        boundary,
        rims: Vec::new(),
        grid: Some((n, cell)),
        implicit: None,
        closed: false,
        embree_trusted: true,
        robust: true,
    }
}

/// The tessellated cone's local radius: the distance from its axis (base at
/// `(0.1, -0.9, -0.2)`, along `(0, 1.8, 0.3)`), which shrinks to 0 at the apex, floored
/// at a thousandth of the base radius.
fn cone_radius_at(_: &Case, p: DVec3) -> f64 {
    let (b, a) = (
        DVec3::new(0.1, -0.9, -0.2),
        DVec3::new(0.0, 1.8, 0.3).normalize(),
    );
    (p - b).reject_from(a).length().max(1e-3)
}

/// An open cylinder (no caps: Embree's cone curves are always capped) and a pointed
/// cone with its base cap, against fine tessellations.
pub fn tessellated_quadrics(n: usize) -> Vec<Case> {
    let cyl = Transformed::new(
        Cylinder::new(0.8, 2.0).unwrap().with_caps(Caps::None),
        Transform::frame_y_to(DVec3::new(-0.3, -1.0, 0.2), DVec3::new(0.2, 2.0, 0.1)).unwrap(),
    );
    let cone = Transformed::new(
        Cone::new(1.0, 0.0, 1.8).unwrap().with_caps(Caps::Bottom),
        Transform::frame_y_to(DVec3::new(0.1, -0.9, -0.2), DVec3::new(0.0, 1.8, 0.3)).unwrap(),
    );
    vec![
        tessellated_case(
            "cylinder-open-mesh",
            "open cylinder r = 0.8 vs a tessellation",
            Box::new(cyl),
            n,
            Extent {
                center: DVec3::new(-0.2, 0.0, 0.25),
                scale: 1.3,
                min_radius: 0.8,
            },
            None,
        ),
        tessellated_case(
            "cone-mesh",
            "pointed cone r = 1 with its base vs a tessellation",
            Box::new(cone),
            n,
            Extent {
                center: DVec3::new(0.1, 0.0, -0.05),
                scale: 1.35,
                min_radius: 1.0,
            },
            Some(cone_radius_at),
        ),
    ]
}

/// Two wavy bicubic patches (tangent-continuous across their shared edge) against a
/// tessellation.
pub fn bezier(n: usize) -> Case {
    let cp = |i0: usize| -> [[DVec3; 4]; 4] {
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let (x, z) = ((i0 + i) as f64 / 3.0 - 1.0, j as f64 / 3.0 * 2.0 - 1.0);
                let y = 0.35 * ((2.0 * x).sin() + (1.5 * z + 0.3).cos());
                DVec3::new(x, y, z)
            })
        })
    };
    let surface = BezierSurface::new(&[cp(0), cp(3)]).unwrap();
    tessellated_case(
        "bezier-mesh",
        "two bicubic Bezier patches vs a tessellation",
        Box::new(surface),
        n,
        Extent {
            center: DVec3::new(0.0, 0.1, 0.0),
            scale: 1.6,
            min_radius: 0.5,
        },
        None,
    )
}

/// Triangles given as f32 `positions` against the very same triangles: our mesh is
/// built from Embree's vertices, so the two agree to single precision. `spacing` is the
/// edge length the edge band is measured against (a grid's spacing, a mesh's shortest
/// edge); `extent` where the mesh sits. Fails when the triangles do not make a mesh.
pub(crate) fn same_triangles_case(
    name: String,
    description: String,
    (positions, triangles): (Vec<[f32; 3]>, Vec<[u32; 3]>),
    (center, scale): (DVec3, f64),
    spacing: f64,
    robust: bool,
) -> Result<Case, GeometryError> {
    let mesh = TriangleMesh::from_f32(&positions, triangles.clone(), None)?;
    Ok(Case {
        name,
        description,
        ours: Box::new(mesh),
        embree: EmbreeGeometry::Triangles {
            positions,
            triangles,
        },
        representation: Representation::SameTriangles,
        center,
        scale,
        min_radius: spacing,
        radius_at: None,
        boundary: Vec::new(),
        rims: Vec::new(),
        grid: None,
        implicit: None,
        closed: false,
        embree_trusted: true,
        robust,
    })
}

/// A fractal terrain (levels `levels`) against the very same triangles, with
/// `RTC_SCENE_FLAG_ROBUST` off or on.
pub fn terrain(levels: u32, robust: bool) -> Case {
    let p = TerrainParams::reference(levels);
    let m = Terrain::generate(&p).unwrap().mesh(2.0);
    same_triangles_case(
        format!("terrain-{levels}{}", if robust { "-robust" } else { "" }),
        format!(
            "fractal terrain level {levels} ({} triangles), the same f32 triangles, robust flag {}",
            m.triangles.len(),
            if robust { "on" } else { "off" }
        ),
        (m.positions, m.triangles),
        (DVec3::ZERO, 1.5),
        2.0 / f64::from(1u32 << levels),
        robust,
    )
    .expect("a terrain is a valid mesh")
}

/// The capped cylinder and frustum of [`all`] again, against tessellations instead of
/// Embree's cone curves: an independent second stand-in for the same shapes.
pub fn tessellated_capped(n: usize) -> Vec<Case> {
    [
        capped_cone(
            "cylinder-capped-mesh",
            DVec3::new(0.2, -1.1, -0.3),
            DVec3::new(0.3, 2.2, 0.2),
            0.7,
            0.7,
        ),
        capped_cone(
            "cone-frustum-mesh",
            DVec3::new(-0.1, -0.9, 0.1),
            DVec3::new(0.0, 1.9, -0.2),
            1.0,
            0.35,
        ),
    ]
    .into_iter()
    .map(|c| {
        let what = c
            .description
            .replace(" vs Embree CONE_LINEAR_CURVE", " vs a tessellation");
        tessellated_case(
            &c.name,
            &what,
            c.ours,
            n,
            Extent {
                center: c.center,
                scale: c.scale,
                min_radius: c.min_radius,
            },
            None,
        )
    })
    .collect()
}

/// A pointed cone (zero top radius) against a cone curve whose end radius is 0. Embree
/// accepts it but is inexact near the tip (it misses rays aimed at points of the true
/// cone there and leaves the surface by up to 1e-3 S), so only our side is judged.
pub fn pointed_cone() -> Case {
    let mut c = capped_cone(
        "cone-pointed",
        DVec3::new(0.1, -0.9, -0.2),
        DVec3::new(0.0, 1.8, 0.3),
        1.0,
        0.0,
    );
    c.description = "pointed cone r = 1..0 with its base vs Embree CONE_LINEAR_CURVE with a \
                     zero end radius (informational: Embree is inexact at the tip)"
        .into();
    c.embree_trusted = false;
    c
}

/// Every case of the verification, at a tessellation fineness `n` and terrain level.
pub fn all(n: usize, terrain_levels: u32) -> Vec<Case> {
    let mut v = vec![
        sphere(),
        capped_cone(
            "cylinder-capped",
            DVec3::new(0.2, -1.1, -0.3),
            DVec3::new(0.3, 2.2, 0.2),
            0.7,
            0.7,
        ),
        capped_cone(
            "cone-frustum",
            DVec3::new(-0.1, -0.9, 0.1),
            DVec3::new(0.0, 1.9, -0.2),
            1.0,
            0.35,
        ),
    ];
    v.push(pointed_cone());
    v.extend(tessellated_capped(n));
    v.extend(tessellated_quadrics(n));
    v.push(bezier(n));
    v.push(terrain(terrain_levels, false));
    v.push(terrain(terrain_levels, true));
    v
}
