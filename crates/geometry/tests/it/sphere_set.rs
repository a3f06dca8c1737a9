//! A sphere set against its spheres one by one: every query must give the bits of the
//! nearest of the same spheres placed as `Transformed<Sphere>` (what a scene's sphere
//! objects are), found by scanning them all.

use glam::{DVec2, DVec3};
use proptest::prelude::*;
use texfrac_geometry::{
    Hit, Part, Ray, Shape, Sphere, SphereSet, Transform, Transformed, Transformed as T,
};

fn placed(s: [f64; 4]) -> T<Sphere> {
    let at = Transform::translate(DVec3::new(s[0], s[1], s[2])).unwrap();
    Transformed::new(Sphere::new(s[3]).unwrap(), at)
}

/// The nearest hit among `spheres` (the set's stored order), as sphere `k`; of equally
/// near ones the first, as the set's BVH prefers the smallest number.
fn scan(spheres: &[T<Sphere>], ray: &Ray) -> Option<(u32, Hit)> {
    let mut best: Option<(u32, Hit)> = None;
    for (k, s) in spheres.iter().enumerate() {
        let limit = best.as_ref().map_or(f64::INFINITY, |b| b.1.t);
        if let Some(h) = s.intersect(ray, limit) {
            best = Some((k as u32, h));
        }
    }
    best
}

fn same_bits(a: &Hit, b: &Hit) -> bool {
    let v = |x: DVec3| x.to_array().map(f64::to_bits);
    let uv = |x: DVec2| x.to_array().map(f64::to_bits);
    a.t.to_bits() == b.t.to_bits()
        && v(a.p) == v(b.p)
        && a.p_error.to_bits() == b.p_error.to_bits()
        && v(a.ng) == v(b.ng)
        && v(a.ns) == v(b.ns)
        && uv(a.uv) == uv(b.uv)
        && v(a.dpdu) == v(b.dpdu)
        && v(a.dpdv) == v(b.dpdv)
}

/// Spheres crowded enough that rays meet several: centres in a cube of side `scale`,
/// radii up to a tenth of it (a few duplicated, for ties).
fn spheres(n: usize, seed: u64, scale: f64) -> Vec<[f64; 4]> {
    let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut v: Vec<[f64; 4]> = (0..n)
        .map(|_| {
            let c = [next(), next(), next()].map(|x| scale * (x - 0.5));
            [c[0], c[1], c[2], scale * (0.002 + 0.1 * next())]
        })
        .collect();
    for k in (0..n).step_by(17) {
        v.push(v[k]);
    }
    v
}

fn check(set: &SphereSet, ray: &Ray) -> Result<(), TestCaseError> {
    let one_by_one: Vec<T<Sphere>> = set.spheres().iter().map(|&s| placed(s)).collect();
    let want = scan(&one_by_one, ray);
    let got = set.intersect(ray, f64::INFINITY);
    match (&want, &got) {
        (None, None) => {}
        (Some((k, w)), Some(g)) => {
            prop_assert_eq!(g.part, Part::Sphere(*k));
            prop_assert!(same_bits(w, g), "{:?}\n{:?}", w, g);
            let back = set.surface(g.part, g.uv).unwrap();
            prop_assert_eq!(
                back,
                one_by_one[*k as usize].surface(Part::Body, g.uv).unwrap()
            );
        }
        _ => prop_assert!(false, "scan {:?}, set {:?}", want, got),
    }
    for limit in [0.5, 2.0, 10.0] {
        let scanned = one_by_one.iter().any(|s| s.occluded(ray, limit));
        prop_assert_eq!(set.occluded(ray, limit), scanned, "t_max {}", limit);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn a_set_answers_as_its_spheres_placed_one_by_one(
        seed in 1u64..u64::MAX,
        scale in prop::sample::select(vec![1e-3, 1.0, 1e3]),
        o in prop::array::uniform3(-1.0f64..1.0),
        aim in prop::array::uniform3(-0.5f64..0.5),
    ) {
        let given = spheres(300, seed, scale);
        let (set, order) = SphereSet::new(&given).unwrap();
        for (k, &i) in order.iter().enumerate() {
            prop_assert_eq!(set.sphere(k as u32), given[i as usize]);
        }
        let origin = DVec3::from_array(o) * scale * 1.5;
        let dir = (DVec3::from_array(aim) * scale - origin).normalize();
        let ray = Ray::new(origin, dir);
        check(&set, &ray)?;
        // From a hit outward and onward, as shadow and secondary rays start.
        if let Some(h) = set.intersect(&ray, f64::INFINITY) {
            check(&set, &h.spawn_ray(ray.dir))?;
        }
    }
}

#[test]
fn spheres_take_at_most_48_bytes_each() {
    let n = 200_000;
    let (set, _) = SphereSet::new(&spheres(n, 7, 100.0)[..n]).unwrap();
    let each = set.bytes() as f64 / n as f64;
    assert!(each <= 48.0, "{each:.1} bytes a sphere");
}

#[test]
fn bad_spheres_are_refused() {
    assert!(SphereSet::new(&[]).is_err());
    assert!(SphereSet::new(&[[0.0, 0.0, 0.0, 0.0]]).is_err());
    assert!(SphereSet::new(&[[f64::NAN, 0.0, 0.0, 1.0]]).is_err());
    assert!(SphereSet::new(&[[0.0, f64::INFINITY, 0.0, 1.0]]).is_err());
}
