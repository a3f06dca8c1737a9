//! The Embree comparison at the quick size (the full size is `texfrac verify --embree`).

use texfrac_embree::report::{Size, run, to_html, to_text};
use texfrac_embree::rt::{Device, SceneBuilder};
use texfrac_embree::verify::RayFamily;
use texfrac_geometry::DVec3;

/// Every case agrees with Embree within its stated thresholds, and the mixed scenes give
/// the same picture; prints the table.
#[test]
fn quick_verification_passes() {
    let r = run(Size::QUICK, &|_| {}).unwrap();
    println!("{}", to_text(&r));
    assert!(r.passed(), "{}", r.failures.join("\n"));
    assert!(r.embree_version.starts_with("4."), "{}", r.embree_version);
    assert_eq!(r.cases.len(), 11);
    for c in &r.cases {
        let families = c.families.len();
        assert!(families == 6 || families == 5, "{}", c.name);
        // Most rays of every family are decided (agreement is not vacuous).
        for row in &c.families {
            let (f, t) = (row.family, &row.tally);
            assert!(
                t.both_hit > t.rays / 5,
                "{} {f:?}: only {} hits",
                c.name,
                t.both_hit
            );
        }
    }
    for m in &r.mixed {
        assert_eq!(m.object_mismatches, 0, "{}", m.figure);
        assert!(m.ours.iter().any(|&i| i > 0));
    }
    let html = to_html(&r);
    assert!(html.contains("<table>") && html.contains("sphere"));
    let json = serde_json::to_string(&r).unwrap();
    assert!(json.contains("\"embree_version\""));
}

/// The comparison can fail: a sphere whose Embree radius is 0.1% larger than ours is
/// caught (its every hit is off our surface, which no tolerance excuses).
#[test]
fn a_wrong_stand_in_is_caught() {
    let d = Device::new().unwrap();
    let mut case = texfrac_embree::cases::sphere();
    if let texfrac_embree::verify::EmbreeGeometry::Spheres(s) = &mut case.embree {
        s[0][3] *= 1.001;
    }
    let t = texfrac_embree::verify::compare(&d, &case, 2000, 1).unwrap();
    let (_, inward) = t.iter().find(|(f, _)| *f == RayFamily::Inward).unwrap();
    assert!(inward.embree_off_surface > 1000, "{inward:?}");
    let failures = texfrac_embree::report::judge(&case, &t);
    assert!(failures.len() >= 5, "{failures:?}");
    // And the right stand-in passes on the same rays.
    let good = texfrac_embree::cases::sphere();
    let t = texfrac_embree::verify::compare(&d, &good, 2000, 1).unwrap();
    assert!(texfrac_embree::report::judge(&good, &t).is_empty());
}

/// The safe layer reports hits where Embree's geometry is.
#[test]
fn embree_primitives_answer() {
    let d = Device::new().unwrap();
    let mut b = SceneBuilder::new(&d, true).unwrap();
    b.spheres(&[[0.0, 0.0, 0.0, 1.0]]).unwrap();
    b.cones(&[[[3.0, -1.0, 0.0, 0.5], [3.0, 1.0, 0.0, 0.5]]])
        .unwrap();
    b.triangles(
        &[[6.0, -1.0, 0.0], [7.0, -1.0, 0.0], [6.0, 1.0, 0.0]],
        &[[0, 1, 2]],
    )
    .unwrap();
    let s = b.commit().unwrap();
    let hit = |o: [f64; 3], d: [f64; 3]| s.intersect(o.into(), d.into(), f32::INFINITY);
    // Embree computes in f32 with the kernels of the processor it finds, so its distances
    // are the exact ones only to a few f32 ulps: on an AVX2-only AMD EPYC the sphere's is
    // 3.9999995, one ulp short of 4, where other machines gave 4 exactly.
    let near = |t: f32, exact: f32| (t - exact).abs() <= 4.0 * f32::EPSILON * exact;
    let t = |o, d| hit(o, d).unwrap().t;
    assert!(near(t([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]), 4.0));
    assert!(near(t([3.0, 0.0, 5.0], [0.0, 0.0, -1.0]), 4.5));
    assert!(near(t([3.1, 5.0, 0.0], [0.0, -1.0, 0.0]), 4.0)); // the cap
    let tri = hit([6.2, 0.0, 5.0], [0.0, 0.0, -1.0]).unwrap();
    assert!(near(tri.t, 5.0) && tri.geom == 2);
    // The geometry ids say which primitive answered: 0 the sphere, 1 the cone.
    assert_eq!(hit([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]).unwrap().geom, 0);
    assert_eq!(hit([3.0, 0.0, 5.0], [0.0, 0.0, -1.0]).unwrap().geom, 1);
    assert!(hit([10.0, 10.0, 10.0], [1.0, 0.0, 0.0]).is_none());
    s.check().unwrap();
    assert!(d.version().starts_with("4."));
}

/// Embree's packets of eight answer what its single rays answer, ray by ray, on packets
/// of every size up to eight (a valid mask that is not all lanes), over spheres and over
/// triangles (whose kernels load the valid mask aligned: a misaligned one crashed there).
/// Each scene holds one kind, and the spheres are two: this Embree build's packet queries
/// jump to an address of -1 on more than four spheres (an intersector it lacks, it
/// seems), alone or beside triangles, so we keep to what it answers.
#[test]
fn embree_packets_answer_as_single_rays() {
    let d = Device::new().unwrap();
    let mut spheres = SceneBuilder::new(&d, false).unwrap();
    spheres
        .spheres(&[[0.0, 0.0, 0.0, 1.0], [2.5, 0.0, 0.0, 1.0]])
        .unwrap();
    let mut triangles = SceneBuilder::new(&d, false).unwrap();
    triangles
        .triangles(
            &[[-2.0, -2.0, -2.0], [3.0, -2.0, -2.0], [-2.0, 2.0, -2.0]],
            &[[0, 1, 2]],
        )
        .unwrap();
    let rays: Vec<(DVec3, DVec3)> = (0..8)
        .map(|k| {
            let x = -1.5 + 0.6 * k as f64;
            (DVec3::new(x, 0.3, 5.0), DVec3::new(0.0, 0.0, -1.0))
        })
        .collect();
    let t_far: Vec<f32> = (0..8)
        .map(|k| if k % 3 == 0 { 3.0 } else { 10.0 })
        .collect();
    for scene in [spheres, triangles] {
        let s = scene.commit().unwrap();
        let (mut hits_seen, mut blocked_seen) = (0, 0);
        for n in 1..=8 {
            let hits = s.intersect8(&rays[..n], f32::INFINITY, true);
            let blocked = s.occluded8(&rays[..n], &t_far[..n], true);
            for k in 0..8 {
                let (o, dir) = rays[k];
                let alone = (k < n)
                    .then(|| s.intersect(o, dir, f32::INFINITY))
                    .flatten();
                assert_eq!(hits[k].map(|h| (h.t, h.geom)), alone.map(|h| (h.t, h.geom)));
                let shadow = k < n && s.occluded(o, dir, t_far[k]);
                assert_eq!(blocked[k], shadow, "ray {k} of {n}");
                hits_seen += usize::from(hits[k].is_some());
                blocked_seen += usize::from(blocked[k]);
            }
        }
        // Some rays hit, some miss, some are blocked before their distance, some not.
        assert!(hits_seen > 8 && hits_seen < 36, "{hits_seen}");
        assert!(
            blocked_seen > 0 && blocked_seen < hits_seen,
            "{blocked_seen}"
        );
        s.check().unwrap();
    }
}
