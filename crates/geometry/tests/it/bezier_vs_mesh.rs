//! Ray-patch intersection against a finely tessellated mesh of the same patch.
//!
//! The mesh is the patch evaluated on a 64 x 64 grid (two triangles a cell). Linear
//! interpolation over a triangle of circumradius `R` (in parameter space) is within
//! `M R^2 / 2` of a function whose second derivatives are bounded by `M`; here
//! `R = h / sqrt(2)` with `h = 1/64` and `M <= M_uu + 2 M_uv + M_vv`, each bounded from the
//! control net (`|P_uu| <= 6 max |second u-differences|`, `|P_uv| <= 9 max |mixed
//! differences|`). So the mesh is within the sagitta `s = M h^2 / 4` of the patch, and
//! along a ray meeting the surface at cosine `c` the two hit points are at most `s / c`
//! apart (asserted for `c > 0.3`, plus 1e-9 of the patch's size for rounding).

use glam::{DVec2, DVec3};
use proptest::prelude::*;
use texfrac_geometry::{BezierPatch, BezierSurface, Ray, Shape, TriangleMesh};

fn tessellate(p: &BezierPatch, n: u32) -> TriangleMesh {
    let mut pos = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            pos.push(
                p.surface(
                    texfrac_geometry::Part::Body,
                    DVec2::new(f64::from(i), f64::from(j)) / f64::from(n),
                )
                .unwrap()
                .p,
            );
        }
    }
    let at = |i: u32, j: u32| i * (n + 1) + j;
    let mut tri = Vec::new();
    for i in 0..n {
        for j in 0..n {
            tri.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            tri.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    TriangleMesh::new(pos, tri, None).unwrap()
}

fn sagitta(p: &BezierPatch, h: f64) -> f64 {
    let c = p.control_points();
    let mut muu: f64 = 0.0;
    let mut mvv: f64 = 0.0;
    let mut muv: f64 = 0.0;
    for i in 0..4 {
        for j in 0..4 {
            if i < 2 {
                muu = muu.max((c[i + 2][j] - 2.0 * c[i + 1][j] + c[i][j]).length());
            }
            if j < 2 {
                mvv = mvv.max((c[i][j + 2] - 2.0 * c[i][j + 1] + c[i][j]).length());
            }
            if i < 3 && j < 3 {
                muv = muv.max((c[i + 1][j + 1] - c[i + 1][j] - c[i][j + 1] + c[i][j]).length());
            }
        }
    }
    (6.0 * muu + 2.0 * 9.0 * muv + 6.0 * mvv) * h * h / 4.0
}

fn patch() -> impl Strategy<Value = BezierPatch> {
    prop::collection::vec(-1.0f64..1.0, 16).prop_map(|hs| {
        let cp = std::array::from_fn(|i| {
            std::array::from_fn(|j| DVec3::new(i as f64, hs[i * 4 + j], j as f64))
        });
        BezierPatch::new(cp).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn patch_hits_agree_with_the_tessellation(
        p in patch(),
        rays in prop::collection::vec((0.02f64..0.98, 0.02f64..0.98, -0.6f64..0.6, -0.6f64..0.6, any::<bool>()), 40),
    ) {
        let mesh = tessellate(&p, 64);
        let s = sagitta(&p, 1.0 / 64.0);
        let size = 3.0;
        for (u, v, dx, dz, below) in rays {
            let target = p.surface(texfrac_geometry::Part::Body, DVec2::new(u, v)).unwrap();
            let up = if below { -1.0 } else { 1.0 };
            let from = target.p + DVec3::new(dx, 4.0 * up, dz);
            let ray = Ray::new(from, (target.p - from).normalize());
            let hp = p.intersect(&ray, f64::INFINITY);
            let hm = mesh.intersect(&ray, f64::INFINITY);
            let hp = hp.expect("the patch is hit where the ray is aimed");
            prop_assert!((p.surface(texfrac_geometry::Part::Body, hp.uv).unwrap().p - hp.p).length() <= 1e-9 * size);
            let cos = ray.dir.dot(hp.ng).abs();
            if cos > 0.3 {
                let hm = hm.expect("the mesh is hit too");
                let gap = (hp.t - hm.t).abs();
                prop_assert!(gap <= s / cos + 1e-9 * size, "gap {gap:e} > sagitta {s:e} / cos {cos:.2}");
            }
        }
    }
}

/// Two wavy sheets, one above the other, as one surface: rays toward one can be blocked by
/// the other, and a ray between them meets one only.
fn two_sheets() -> impl Strategy<Value = BezierSurface> {
    prop::collection::vec(-1.0f64..1.0, 32).prop_map(|hs| {
        let sheet = |k: usize, lift: f64| {
            std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    DVec3::new(i as f64, lift + hs[16 * k + i * 4 + j], j as f64)
                })
            })
        };
        BezierSurface::new(&[sheet(0, 0.0), sheet(1, 1.5)]).unwrap()
    })
}

/// How far a ray may go: unlimited, short of the nearest hit, or just past it.
fn reach(nearest: Option<f64>, pick: u8) -> f64 {
    match (nearest, pick % 3) {
        (_, 0) | (None, _) => f64::INFINITY,
        (Some(t), 1) => 0.99 * t,
        (Some(t), _) => 1.01 * t,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    /// `occluded` (which stops at the first leaf or patch with a hit) answers whether the
    /// nearest-hit search finds a hit, for rays aimed at the surfaces from outside, rays
    /// leaving them from a hit (as shadow rays do) and distances short of or past the hit.
    #[test]
    fn occlusion_is_whether_there_is_a_nearest_hit(
        p in patch(),
        s in two_sheets(),
        rays in prop::collection::vec((0.02f64..0.98, 0.02f64..0.98, -0.6f64..0.6, -0.6f64..0.6, any::<bool>(), any::<u8>()), 40),
    ) {
        let shapes: [&dyn Shape; 2] = [&p, &s];
        let (mut blocked, mut asked) = (0, 0);
        for (u, v, dx, dz, below, pick) in rays {
            for shape in shapes {
                let b = shape.bounds();
                let aim = b.min + (b.max - b.min) * DVec3::new(u, 0.5, v);
                let up = if below { -1.0 } else { 1.0 };
                let from = aim + DVec3::new(dx, 5.0 * up, dz);
                let toward = Ray::new(from, (aim - from).normalize());
                let leaving = shape
                    .intersect(&toward, f64::INFINITY)
                    .map(|h| h.spawn_ray(DVec3::new(dz, -up, dx).normalize()));
                for ray in [Some(toward), leaving].into_iter().flatten() {
                    let nearest = shape.basic_intersect(&ray, f64::INFINITY).map(|h| h.t);
                    let t_max = reach(nearest, pick);
                    let hit = shape.basic_intersect(&ray, t_max).is_some();
                    prop_assert_eq!(shape.occluded(&ray, t_max), hit, "t_max {}", t_max);
                    blocked += usize::from(hit);
                    asked += 1;
                }
            }
        }
        // Some rays are blocked and some are not (the comparison is not vacuous).
        prop_assert!(blocked > 0 && blocked < asked, "{blocked} of {asked} blocked");
    }
}
