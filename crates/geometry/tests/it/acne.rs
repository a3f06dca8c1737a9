//! Self-intersection ("acne") measured over 10^6 random surface points per shape, in the
//! manner of pbrt-v4's re-intersection tests: a ray is aimed at a random point of the
//! surface from outside, and from its hit a secondary ray is spawned (by
//! `Hit::spawn_ray`, the only way the renderer spawns rays) in a random direction of the
//! outward hemisphere, as a shadow or reflection ray would be, and one into the inward
//! hemisphere (at least 6 degrees off the tangent plane, since a nearly tangent ray
//! legitimately leaves through a chord of length 2 R cos), as a refraction ray would be.
//! Asserted: the outward ray never hits the shape again (every shape here is convex or
//! flat), nor does `occluded` report it; the inward ray of a closed shape leaves through
//! the far side, never by the part it left within 1e-6 of the shape's size; no NaN. Shapes sit under a fixed rotation, a
//! non-uniform scale and a translation, so the transform path is exercised too.

use glam::{DVec2, DVec3};
use rand::{Rng, RngExt, SeedableRng};
use rand_pcg::Pcg64;
use texfrac_geometry::{
    Caps, Cone, Cylinder, Part, Plane, Ray, Shape, Sphere, Transform, Transformed, TriangleMesh,
};

const POINTS: usize = 1_000_000;

fn placed<S: Shape + 'static>(s: S) -> Box<dyn Shape> {
    let m = Transform::translate(DVec3::new(3.0, -2.0, 7.5)).unwrap()
        * Transform::rotate(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7).unwrap()
        * Transform::scale(DVec3::new(1.7, 0.6, 1.1)).unwrap();
    Box::new(Transformed::new(s, m))
}

fn unit(rng: &mut impl Rng) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

/// A closed, convex icosphere-like mesh: a UV sphere of 24 x 48 quads.
fn mesh_sphere() -> TriangleMesh {
    let (st, sl) = (24u32, 48u32);
    let mut p = vec![DVec3::Y, DVec3::NEG_Y];
    for i in 1..st {
        let phi = std::f64::consts::PI * f64::from(i) / f64::from(st);
        for j in 0..sl {
            let th = std::f64::consts::TAU * f64::from(j) / f64::from(sl);
            p.push(DVec3::new(
                phi.sin() * th.sin(),
                phi.cos(),
                phi.sin() * th.cos(),
            ));
        }
    }
    let ring = |i: u32, j: u32| 2 + (i - 1) * sl + j % sl;
    let mut t = Vec::new();
    for j in 0..sl {
        t.push([0, ring(1, j), ring(1, j + 1)]);
        t.push([1, ring(st - 1, j + 1), ring(st - 1, j)]);
        for i in 1..st - 1 {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i + 1, j),
                ring(i + 1, j + 1),
                ring(i, j + 1),
            );
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    TriangleMesh::new(p, t, None).unwrap()
}

/// `thin`: a point near which the solid is arbitrarily thin (a cone's apex); inward
/// rays from within 1e-3 of the size of it may leave by the same body at once, the
/// other side being right there, so they are not counted as acne.
fn check(name: &str, shape: &dyn Shape, closed: bool, seed: u64) {
    check_thin(name, shape, closed, seed, None, false)
}

/// `wavy`: the surface is not convex, so an outward ray may legitimately meet another
/// crest; only re-hits at the spawn point (within 1e-6 of the size) count as acne.
fn check_thin(
    name: &str,
    shape: &dyn Shape,
    closed: bool,
    seed: u64,
    thin: Option<DVec3>,
    wavy: bool,
) {
    let parts: Vec<Part> = shape.parts().iter().collect();
    let b = shape.bounds();
    let (center, size) = (0.5 * (b.min + b.max), (b.max - b.min).length());
    let mut rng = Pcg64::seed_from_u64(seed);
    let (mut aimed, mut acne_out, mut acne_occluded, mut acne_in, mut nan) = (0, 0, 0, 0, 0);
    for _ in 0..POINTS {
        let part = parts[rng.random_range(0..parts.len())];
        let (mut u, mut v) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
        if matches!(part, Part::Face(_)) && u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let Some(s) = shape.surface(part, DVec2::new(u, v)) else {
            continue;
        };
        // From outside, within 80 degrees of the normal (grazing aims are the property
        // tests' business), at a distance of the shape's size.
        let d_out = loop {
            let d = unit(&mut rng);
            if d.dot(s.n) > 0.17 {
                break d;
            }
        };
        let origin = s.p + size * d_out;
        let Some(hit) = shape.intersect(&Ray::new(origin, s.p - origin), f64::INFINITY) else {
            continue; // a ray that missed its target is the property tests' failure
        };
        aimed += 1;
        if !hit.t.is_finite() || !hit.p.is_finite() || !hit.ng.is_finite() {
            nan += 1;
            continue;
        }
        let mut dir = unit(&mut rng);
        if dir.dot(hit.ng) < 0.0 {
            dir = -dir;
        }
        let out = hit.spawn_ray(dir);
        let reach = if wavy { 1e-6 * size } else { f64::INFINITY };
        if shape.intersect(&out, reach).is_some() {
            acne_out += 1;
        }
        if shape.occluded(&out, reach) {
            acne_occluded += 1;
        }
        let near_thin = thin.is_some_and(|a| (hit.p - a).length() < 1e-3 * size);
        if closed && !near_thin {
            // Into the solid at least 6 degrees off the tangent plane: a ray closer to
            // tangent legitimately leaves through a chord as short as 2 R cos.
            let mut into = unit(&mut rng);
            while into.dot(-hit.ng) < 0.1 {
                into = unit(&mut rng);
            }
            let inward = hit.spawn_ray(into);
            match shape.intersect(&inward, f64::INFINITY) {
                // Leaving by the same part at once is acne; by another part at a tiny
                // distance is right at an edge (a rim, the apex), where that part is.
                Some(h2) if h2.t.is_finite() && (h2.part != hit.part || h2.t > 1e-6 * size) => {}
                other => {
                    if acne_in < 5 {
                        println!(
                            "{name}: inward from {:?} at {} -> {:?}",
                            hit.part,
                            hit.p,
                            other.map(|h| (h.part, h.t))
                        );
                    }
                    acne_in += 1
                }
            }
        }
    }
    println!(
        "{name}: {aimed} surface points hit; outward re-hits {acne_out}, occluded {acne_occluded}, inward failures {acne_in}, NaN {nan} (centre {center})"
    );
    assert!(
        aimed > POINTS * 9 / 10,
        "{name}: only {aimed} aimed rays hit"
    );
    assert_eq!(
        (acne_out, acne_occluded, acne_in, nan),
        (0, 0, 0, 0),
        "{name}: acne"
    );
}

#[test]
fn sphere_has_no_acne() {
    check(
        "sphere",
        placed(Sphere::new(1.3).unwrap()).as_ref(),
        true,
        1,
    );
}

#[test]
fn capped_cylinder_has_no_acne() {
    let c = Cylinder::new(0.8, 2.1).unwrap().with_caps(Caps::Both);
    check("cylinder", placed(c).as_ref(), true, 2);
}

#[test]
fn pointed_cone_has_no_acne() {
    // Pointed, with its base: the apex is where P_u vanishes.
    let c = Cone::new(1.0, 0.0, 1.8).unwrap().with_caps(Caps::Bottom);
    let shape = placed(c);
    let apex = shape.surface(Part::Body, DVec2::new(0.5, 1.0)).unwrap().p;
    check_thin("cone", shape.as_ref(), true, 3, Some(apex), false);
}

#[test]
fn frustum_has_no_acne() {
    let c = Cone::new(1.0, 0.3, 1.5).unwrap().with_caps(Caps::Both);
    check("frustum", placed(c).as_ref(), true, 4);
}

#[test]
fn rectangle_has_no_acne() {
    check(
        "rectangle",
        placed(Plane::rectangle(2.0, 1.0).unwrap()).as_ref(),
        false,
        5,
    );
}

#[test]
fn mesh_sphere_has_no_acne() {
    check("mesh sphere", placed(mesh_sphere()).as_ref(), true, 6);
}

#[test]
fn bezier_patches_have_no_acne() {
    // Two wavy bicubic patches: not convex, so only re-hits at the spawn point count.
    let cp = |i0: usize| -> [[DVec3; 4]; 4] {
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let (x, z) = ((i0 + i) as f64 / 3.0 - 1.0, j as f64 / 1.5 - 1.0);
                DVec3::new(x, 0.35 * ((2.0 * x).sin() + (1.5 * z + 0.3).cos()), z)
            })
        })
    };
    let s = texfrac_geometry::BezierSurface::new(&[cp(0), cp(3)]).unwrap();
    check_thin("bezier", placed(s).as_ref(), false, 7, None, true);
}
