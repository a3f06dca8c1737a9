//! Property 2 of bump mapping: Blinn's normal agrees with the true normal of the displaced
//! surface to first order in the bump's amplitude.
//!
//! For random points of random spheres, cylinders and cones and random `K1`, `K2`, with
//! `F = K1 sin(K2 theta) sin(K2 p2)` over the shape's natural parameters (`p2` the
//! latitude or the height), the displaced surface `P* = P + F n` is built from the shapes'
//! own `P(u, v)` and `n(u, v)`, and its normal `P*_u x P*_v` is taken by fourth-order
//! central differences (step 1e-4 in `u` and `v`: truncation about `(K2 du)^4 / 30`, below
//! 1e-9 rad here). Blinn drops the terms `F n_u` and `F n_v`, which are `O(K1)`, so the
//! angle between his normal and the true one is at most first order in `K1`.
//!
//! **Asserted bounds**, at every point (1e-9 rad allows for the finite differences' own
//! error):
//! 1. first order, as asked: `err(K1 / 10) <= 0.11 err(K1) + 1e-9`: shrinking `K1` tenfold
//!    shrinks the error at least tenfold, with 10% for higher-order terms;
//! 2. in fact second order in the asymptotic regime, where the true normal tilts by at
//!    most 0.2 rad and the displacement is small beside the surface's radius of curvature
//!    there (`K1 <= 0.05 r`, `r` the radius of the circle through the point):
//!    `err(K1 / 10) <= 0.02 err(K1) + 1e-9`. The derivative of a unit
//!    vector is perpendicular to it, so the dropped `F n_u`, `F n_v` are tangent: they
//!    change the normal only through products with `F_u`, `F_v`, i.e. at order `K1^2`
//!    (ratio 100; measured ratios are printed by `measured_error_ratios` with
//!    `--nocapture`). Bound 1 alone would also pass an unperturbed normal or a `D` of the
//!    wrong sign, whose errors are first order too; bound 2 and
//! 3. (same regime) `err(K1) <= 0.2 * angle(N, true normal) + 1e-9` (Blinn's normal
//!    carries most of the true tilt) reject both.
//!
//! The dropped terms are `F n_u` beside `P_u`, in ratio `F / r`: near a pointed cone's
//! apex `r` goes to 0 while the tilt stays small, and there Blinn's normal is not close
//! (`a_pointed_cone_near_its_apex_is_outside_the_regime` holds the case proptest found:
//! error 4.5e-2 at a tilt of 0.19, with `K1 / r` 0.49).

use std::f64::consts::PI;

use glam::{DVec2, DVec3};
use proptest::prelude::*;
use texfrac_geometry::{Cone, Cylinder, Part, Shape, Sphere};
use texfrac_texture::{Bump, LinearMap, SineFilter, blinn_normal};

/// A shape with the affine map from its `(u, v)` to its natural parameters.
struct Case {
    shape: Box<dyn Shape>,
    origin: DVec2,
    scale: DVec2,
}

/// Radius of the circle of latitude (or of the cone's cross-section) at `v` of the shape
/// `case(kind, a, b, c)`.
fn circle_radius(kind: u8, a: f64, c: f64, v: f64) -> f64 {
    match kind {
        0 => a * (PI * (v - 0.5)).cos(),
        1 => a,
        _ => a + (a * c - a) * v,
    }
}

fn case(kind: u8, a: f64, b: f64, c: f64) -> Case {
    match kind {
        0 => Case {
            shape: Box::new(Sphere::new(a).unwrap()),
            origin: DVec2::new(-PI, -0.5 * PI),
            scale: DVec2::new(2.0 * PI, PI),
        },
        1 => Case {
            shape: Box::new(Cylinder::new(a, b).unwrap()),
            origin: DVec2::new(-PI, 0.0),
            scale: DVec2::new(2.0 * PI, b),
        },
        _ => Case {
            shape: Box::new(Cone::new(a, a * c, b).unwrap()),
            origin: DVec2::new(-PI, 0.0),
            scale: DVec2::new(2.0 * PI, b),
        },
    }
}

/// Angle between Blinn's normal and the displaced surface's, at `uv`, for amplitude `k1`.
fn error(c: &Case, uv: DVec2, k1: f64, k2: f64) -> f64 {
    let (blinn, exact, _) = normals(c, uv, k1, k2);
    angle(blinn, exact)
}

/// Angle by which the displacement tilts the true normal away from the surface's.
fn tilt(c: &Case, uv: DVec2, k1: f64, k2: f64) -> f64 {
    let (_, exact, base) = normals(c, uv, k1, k2);
    angle(exact, base)
}

/// Angle between two vectors, accurate for tiny angles (`acos` of a dot product cannot
/// resolve angles below about 1.5e-8).
fn angle(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// Blinn's normal, the displaced surface's normal (finite differences) and the
/// undisplaced normal at `uv`.
fn normals(c: &Case, uv: DVec2, k1: f64, k2: f64) -> (DVec3, DVec3, DVec3) {
    let bump = Bump::Sine {
        k1,
        k2,
        filter: SineFilter::None,
    };
    let map = LinearMap::from_corners(0.0, 1.0, 0.0, 1.0).unwrap();
    let f = |uv: DVec2| bump.eval(c.origin + c.scale * uv, &map);
    let displaced = |uv: DVec2| {
        let s = c.shape.surface(Part::Body, uv).unwrap();
        s.p + f(uv).0 * s.n
    };
    let h = 1e-4;
    let d = |dir: DVec2| {
        (displaced(uv - 2.0 * h * dir) - 8.0 * displaced(uv - h * dir)
            + 8.0 * displaced(uv + h * dir)
            - displaced(uv + 2.0 * h * dir))
            / (12.0 * h)
    };
    let exact = d(DVec2::X).cross(d(DVec2::Y)).normalize();
    let s = c.shape.surface(Part::Body, uv).unwrap();
    let g = f(uv).1 * c.scale;
    let blinn = blinn_normal(s.dpdu, s.dpdv, s.n, g.x, g.y);
    (blinn, exact, s.n)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]
    #[test]
    fn blinn_is_first_order_accurate(
        kind in 0u8..3,
        a in 0.2f64..5.0,
        b in 0.2f64..5.0,
        c in 0.0f64..1.5,
        u in 0.02f64..0.98,
        v in 0.05f64..0.95,
        rel in 0.003f64..0.03,
        k2 in 1u32..12,
    ) {
        let cs = case(kind, a, b, c);
        let k1 = rel * a; // amplitude relative to the radius
        let k2 = f64::from(k2);
        let uv = DVec2::new(u, v);
        let big = error(&cs, uv, k1, k2);
        let small = error(&cs, uv, k1 / 10.0, k2);
        let msg = format!("kind {kind}: err(K1) = {big:e}, err(K1/10) = {small:e}, ratio {}", big / small);
        prop_assert!(small <= 0.11 * big + 1e-9, "not first order: {msg}");
        // The asymptotic orders hold while the bump is a small perturbation: beyond
        // a tilt of 0.2 rad the K1^3 terms visibly bend the ratio (near a sphere's
        // poles, where the tilt grows like 1 / cos(phi), ratios near 50 were seen at
        // tilts over 1 rad).
        let tilt = tilt(&cs, uv, k1, k2);
        if tilt <= 0.2 && k1 <= 0.05 * circle_radius(kind, a, c, v) {
            prop_assert!(small <= 0.02 * big + 1e-9, "not second order (tilt {tilt:.3}): {msg}");
            prop_assert!(big <= 0.2 * tilt + 1e-9, "error {big:e} vs true tilt {tilt:e}: {msg}");
        }
    }
}

/// The case proptest found: a pointed cone near its apex, where the displacement is half
/// the cross-section's radius though the true normal tilts by only 0.19 rad. Bound 3
/// fails there, and the regime test leaves it out.
#[test]
fn a_pointed_cone_near_its_apex_is_outside_the_regime() {
    let (kind, a, b, c) = (2, 0.2, 4.18, 0.0);
    let uv = DVec2::new(0.127, 0.947);
    let (k1, k2) = (0.0052, 1.0);
    let cs = case(kind, a, b, c);
    let (big, tilt) = (error(&cs, uv, k1, k2), tilt(&cs, uv, k1, k2));
    assert!(
        tilt <= 0.2 && big > 0.2 * tilt,
        "error {big:e}, tilt {tilt:e}"
    );
    assert!(k1 > 0.05 * circle_radius(kind, a, c, uv.y));
}

/// The measured ratios, for the record (about 100: second order), on a fixed sweep of
/// shapes, points and amplitudes.
#[test]
fn measured_error_ratios() {
    let mut ratios: Vec<(u8, f64)> = Vec::new();
    for kind in 0..3u8 {
        for i in 0..200 {
            let t = f64::from(i) / 200.0;
            let cs = case(kind, 1.0 + t, 2.0, 0.4);
            let uv = DVec2::new(0.05 + 0.9 * t, 0.1 + 0.8 * ((7.0 * t) % 1.0));
            let (k1, k2) = (0.02 * (1.0 + t), 4.0 + f64::from(i % 6));
            let big = error(&cs, uv, k1, k2);
            let small = error(&cs, uv, k1 / 10.0, k2);
            if big > 1e-7 && small > 0.0 {
                ratios.push((kind, big / small));
            }
        }
    }
    for kind in 0..3u8 {
        let mut r: Vec<f64> = ratios.iter().filter(|x| x.0 == kind).map(|x| x.1).collect();
        r.sort_by(f64::total_cmp);
        let name = ["sphere", "cylinder", "cone"][kind as usize];
        println!(
            "{name}: {} points, error ratio err(K1)/err(K1/10): min {:.1}, median {:.1}, max {:.1}",
            r.len(),
            r[0],
            r[r.len() / 2],
            r[r.len() - 1]
        );
        assert!(
            r.len() > 150,
            "{name}: too few points with a measurable error"
        );
        assert!(r[0] >= 50.0, "{name}: min ratio {}", r[0]);
    }
}
