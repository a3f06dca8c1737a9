//! The objects of a scene file as Embree cases: each shape under its own transform
//! (mirrors included) against Embree's stand-in for it, with the same ray families,
//! tallies, bands and oracles as the built-in cases.
//!
//! - A full sphere under a similarity (rotation, uniform scale, mirror, translation) is
//!   Embree's `SPHERE_POINT` at its world centre and radius, with the exact implicit
//!   oracle; so is a set of spheres, each rounded to f32 on both sides.
//! - Meshes and terrains are the very same triangles: the object's vertices placed in the
//!   world and rounded to f32 once, for both sides.
//! - Everything else (partial spheres, cylinders and cones with any caps and azimuth
//!   range, rectangles, Bezier patches, shapes under shears or non-uniform scales) is the
//!   scene's own placed shape against an `n x n`-per-part tessellation of it, its
//!   sagitta measured.
//! - An infinite plane has no finite stand-in and is listed as not compared.
//! - An instance is its prototype's shared shape under its placement, against the stand-in
//!   of the same shape placed as a standalone object (a mesh: its triangles placed in the
//!   world); up to [`INSTANCES_COMPARED`] instances of each prototype.

use std::collections::HashMap;
use std::sync::Arc;

use glam::DVec3;
use texfrac_geometry::{Shape, SphereSet, TriangleMesh};
use texfrac_scene::{Object, Scene, ShapeSpec};

use crate::cases::{
    Extent, measured_curvature_radius, same_triangles_case, sphere_point_case, tessellated_case,
};
use crate::verify::Case;

/// At most this many instances of one prototype are compared, spread over them: the
/// rest are the same shared shape under placements of their own.
pub const INSTANCES_COMPARED: usize = 8;

/// The cases of `scene`'s objects (named `SCENE/OBJECT`) at tessellation fineness `n`,
/// and what could not be compared, with the reason.
pub fn scene_cases(name: &str, scene: &Scene, n: usize) -> (Vec<Case>, Vec<String>) {
    let prototype = |o: &Object| o.instance.as_ref().map(|i| Arc::as_ptr(&i.of));
    let mut counts: HashMap<*const Object, (usize, usize)> = HashMap::new();
    for p in scene.objects.iter().filter_map(prototype) {
        counts.entry(p).or_default().0 += 1;
    }
    let mut cases = Vec::new();
    let mut not_compared = Vec::new();
    for o in &scene.objects {
        if let Some(p) = prototype(o) {
            let (count, seen) = counts.get_mut(&p).expect("counted");
            let (m, k) = (*seen, INSTANCES_COMPARED);
            *seen += 1;
            // Instance m of count is one of k spread evenly when floor(m k / count) steps.
            if (m + 1) * k / *count == m * k / *count {
                continue;
            }
        }
        let case_name = format!("{name}/{}", o.name);
        match object_case(&case_name, o, n) {
            Ok(c) => cases.push(c),
            Err(why) => not_compared.push(format!("{case_name}: not compared: {why}")),
        }
    }
    let mut skipped: Vec<(&Object, usize)> = (scene.objects.iter())
        .filter_map(|o| o.instance.as_ref())
        .filter_map(|i| {
            let (count, _) = counts.remove(&Arc::as_ptr(&i.of))?;
            Some((i.of.as_ref(), count.saturating_sub(INSTANCES_COMPARED)))
        })
        .collect();
    skipped.retain(|&(_, left)| left > 0);
    for (of, left) in skipped {
        not_compared.push(format!(
            "{name}/{}: {left} of its instances not compared: {INSTANCES_COMPARED} are, \
             spread over them, and the rest share their shape under placements of their own",
            of.name
        ));
    }
    (cases, not_compared)
}

/// The uniform scale of a similarity's linear part, if it is one.
fn similarity_scale(o: &Object) -> Option<f64> {
    let m = o.transform.affine().matrix3;
    let g = m.transpose() * m;
    let s2 = g.x_axis.x;
    let off = (g - glam::DMat3::from_diagonal(DVec3::splat(s2))).to_cols_array();
    off.iter().all(|e| e.abs() <= 1e-12 * s2).then(|| s2.sqrt())
}

fn object_case(name: &str, o: &Object, n: usize) -> Result<Case, String> {
    let b = o.bounds();
    if !o.spec.is_bounded() {
        return Err("an infinite plane has no finite stand-in in Embree".into());
    }
    if matches!(o.spec, ShapeSpec::TileSet { .. }) {
        return Err(
            "a terrain tile set is not handed to Embree (it may be larger than memory); \
                    verify its tiles' meshes instead"
                .into(),
        );
    }
    let extent = Extent {
        center: 0.5 * (b.min + b.max),
        scale: 0.5 * (b.max - b.min).length(),
        min_radius: 0.0,
    };
    // The shape that renders: an instance's is its prototype's, shared, under its placement.
    let shape: Box<dyn Shape> = Box::new(o.shared_shape());
    match &o.spec {
        ShapeSpec::Sphere {
            center,
            radius,
            theta,
        } if theta.span() >= std::f64::consts::TAU - 1e-12 => match similarity_scale(o) {
            Some(s) => Ok(sphere_point_case(
                name,
                format!(
                    "sphere r = {} of the scene vs Embree SPHERE_POINT",
                    radius * s
                ),
                shape,
                o.transform.point(*center),
                radius * s,
            )),
            None => {
                let floor = 0.05 * extent.scale;
                let r = measured_curvature_radius(shape.as_ref(), n, floor).min(extent.scale);
                Ok(tessellated(name, o, shape, n, extent, r))
            }
        },
        ShapeSpec::Mesh { mesh, .. } | ShapeSpec::Terrain { mesh, .. } => {
            same_triangles(name, o, mesh, extent)
        }
        ShapeSpec::Spheres { set, .. } => {
            let s = similarity_scale(o).ok_or(
                "a set of spheres under a shear or non-uniform scale is a set of ellipsoids, \
                 which Embree's SPHERE_POINT is not",
            )?;
            sphere_set_case(name, o, set, s)
        }
        _ => {
            let floor = 0.05 * extent.scale;
            let measured = measured_curvature_radius(shape.as_ref(), n, floor);
            let radius = curvature_radius(o).map_or(measured, |r| r.min(measured));
            let radius = radius.min(extent.scale);
            Ok(tessellated(name, o, shape, n, extent, radius))
        }
    }
}

/// A set of spheres placed by a similarity of scale `s` against `SPHERE_POINT` geometry
/// of its spheres' world centres and radii rounded to f32, as Embree holds them. Our side
/// is a set of the same rounded spheres (the scene's own when its values are single
/// precision already), as the built-in sphere case does: small spheres at f64 centres
/// would otherwise show the rounding of their centres at grazing rays (about
/// `sqrt(2 ulp / r)`, 0.18 degrees for radius 0.05 at 3 units out), not our arithmetic.
fn sphere_set_case(name: &str, o: &Object, set: &SphereSet, s: f64) -> Result<Case, String> {
    let rounded: Vec<[f64; 4]> = (set.spheres().iter())
        .map(|&[x, y, z, r]| {
            let c = o.transform.point(DVec3::new(x, y, z)).as_vec3().as_dvec3();
            [c.x, c.y, c.z, f64::from((r * s) as f32)]
        })
        .collect();
    let points = rounded.iter().map(|p| p.map(|v| v as f32)).collect();
    let (ours, _) = SphereSet::new(&rounded).map_err(|e| format!("the set does not build: {e}"))?;
    let ours = std::sync::Arc::new(ours);
    let smallest = rounded.iter().map(|p| p[3]).fold(f64::INFINITY, f64::min);
    let mut case = sphere_point_case(
        name,
        format!(
            "{} spheres of the scene (at f32 centres and radii) vs Embree SPHERE_POINT",
            set.len()
        ),
        Box::new(ours.clone()),
        DVec3::ZERO,
        smallest,
    );
    let b = o.bounds();
    case.embree = crate::verify::EmbreeGeometry::Spheres(points);
    case.center = 0.5 * (b.min + b.max);
    case.scale = 0.5 * (b.max - b.min).length();
    case.implicit = Some(Box::new(move |p: DVec3| ours.surface_distance(p)));
    Ok(case)
}

/// The smallest radius of curvature of a quadric body, through the transform's smallest
/// stretch (a pointed cone's tip is floored at a twentieth of its base radius, as the
/// built-in cone's is); `None` for flat and free-form shapes, whose radius is measured.
fn curvature_radius(o: &Object) -> Option<f64> {
    let m = o.transform.affine().matrix3;
    let stretch = [DVec3::X, DVec3::Y, DVec3::Z]
        .iter()
        .map(|&a| (m * a).length())
        .fold(f64::INFINITY, f64::min);
    let r = match &o.spec {
        ShapeSpec::Sphere { radius, .. } | ShapeSpec::Cylinder { radius, .. } => *radius,
        ShapeSpec::Cone {
            radius_base,
            radius_top,
            ..
        } => radius_base
            .min(*radius_top)
            .max(0.05 * radius_base.max(*radius_top)),
        _ => return None,
    };
    Some(r * stretch)
}

fn tessellated(
    name: &str,
    o: &Object,
    shape: Box<dyn Shape>,
    n: usize,
    mut extent: Extent,
    radius: f64,
) -> Case {
    extent.min_radius = radius;
    let what = format!(
        "{} `{}` of the scene vs a tessellation",
        o.spec.kind(),
        o.name
    );
    tessellated_case(name, &what, shape, n, extent, None)
}

fn same_triangles(
    name: &str,
    o: &Object,
    mesh: &TriangleMesh,
    extent: Extent,
) -> Result<Case, String> {
    let positions: Vec<[f32; 3]> = mesh
        .positions()
        .iter()
        .map(|&p| o.transform.point(p).as_vec3().to_array())
        .collect();
    let at = |i: u32| DVec3::from(positions[i as usize].map(f64::from));
    let triangles = mesh.triangles().to_vec();
    let shortest = triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .map(|(a, b)| (at(a) - at(b)).length())
        .filter(|&l| l > 0.0)
        .fold(f64::INFINITY, f64::min);
    let description = format!(
        "{} `{}` of the scene ({} triangles), the same f32 triangles",
        o.spec.kind(),
        o.name,
        triangles.len()
    );
    same_triangles_case(
        name.into(),
        description,
        (positions, triangles),
        (extent.center, extent.scale),
        shortest,
        true,
    )
    .map_err(|e| format!("its triangles placed in the world do not build: {e}"))
}
