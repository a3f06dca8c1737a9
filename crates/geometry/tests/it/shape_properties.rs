//! Property tests run on every shape, written once and instantiated per shape (plain and
//! under random affine transforms), in the manner of pbrt-v4's shape tests.
//!
//! For random rays aimed at random surface points:
//! * the ray hits no later than the point it was aimed at, and the hit satisfies the
//!   shape's implicit equation to 1e-9 relative;
//! * the geometric normal is unit, perpendicular to `dpdu` and `dpdv`, and points the way
//!   `dpdu x dpdv` does (outward);
//! * `P(u, v)` evaluated at the hit's `(u, v)` reproduces the hit point;
//! * a ray spawned from the hit toward the outside never hits the shape again;
//! * for closed shapes, a ray spawned inward leaves through exactly one more hit, and a
//!   ray from any interior point hits exactly once;
//! * grazing, axis-parallel and surface-starting rays never produce NaN.

use glam::{DVec2, DVec3};
use proptest::prelude::*;
use texfrac_geometry::{
    Caps, Cone, Cylinder, Hit, Part, Plane, Ray, Shape, Sphere, ThetaRange, Transform, Transformed,
    TriangleMesh,
};

/// What a test needs to know about a shape beyond the [`Shape`] trait.
trait Oracle: Shape {
    /// Distance-like residual of the implicit equation of `part` at point `p`: absolute,
    /// in the shape's own units, an upper bound on the distance to the surface.
    fn residual(&self, part: Part, p: DVec3) -> f64;
    /// A point strictly inside (closed shapes only).
    fn interior(&self) -> DVec3;
    /// The parts that exist, found independently of `Shape::parts`.
    fn oracle_parts(&self) -> Vec<Part> {
        [Part::Body, Part::BottomCap, Part::TopCap]
            .into_iter()
            .filter(|&p| self.surface(p, DVec2::splat(0.5)).is_some())
            .collect()
    }
    /// `true` when `P_u x P_v` points along the outward normal (false under mirroring).
    fn outward_orientation(&self) -> bool {
        true
    }
    /// Rounding error of [`Oracle::residual`] itself at `p`: the measurement's own
    /// uncertainty, a few ulps of the coordinates involved.
    fn residual_noise(&self, p: DVec3) -> f64 {
        texfrac_geometry::gamma(8) * p.abs().max_element()
    }
}

fn frustum_residual(part: Part, p: DVec3, r0: f64, r1: f64, h: f64) -> f64 {
    let rho = p.x.hypot(p.z);
    let outside = |x: f64, lo: f64, hi: f64| (lo - x).max(x - hi).max(0.0);
    match part {
        Part::Body => {
            let r = r0 + (r1 - r0) * p.y / h;
            (rho - r).abs() + outside(p.y, 0.0, h)
        }
        Part::BottomCap => p.y.abs() + outside(rho, 0.0, r0),
        Part::TopCap => (p.y - h).abs() + outside(rho, 0.0, r1),
        Part::Face(_) | Part::Patch(_) | Part::Sphere(_) => f64::INFINITY, // a frustum has none
    }
}

impl Oracle for Sphere {
    fn residual(&self, _: Part, p: DVec3) -> f64 {
        (p.length() - self.radius()).abs()
    }
    fn interior(&self) -> DVec3 {
        DVec3::ZERO
    }
}

impl Oracle for Cylinder {
    fn residual(&self, part: Part, p: DVec3) -> f64 {
        frustum_residual(part, p, self.radius(), self.radius(), self.height())
    }
    fn interior(&self) -> DVec3 {
        DVec3::new(0.0, 0.5 * self.height(), 0.0)
    }
}

impl Oracle for Cone {
    fn residual(&self, part: Part, p: DVec3) -> f64 {
        frustum_residual(
            part,
            p,
            self.base_radius(),
            self.top_radius(),
            self.height(),
        )
    }
    fn interior(&self) -> DVec3 {
        // Closer to the wider end, so it is inside even for a sharp apex.
        let y = if self.base_radius() >= self.top_radius() {
            0.3
        } else {
            0.7
        };
        DVec3::new(0.0, y * self.height(), 0.0)
    }
}

impl Oracle for Plane {
    fn residual(&self, _: Part, p: DVec3) -> f64 {
        let out = self.half_extents().map_or(0.0, |h| {
            (p.x.abs() - h.x).max(0.0) + (p.z.abs() - h.y).max(0.0)
        });
        p.y.abs() + out
    }
    fn interior(&self) -> DVec3 {
        unreachable!("a plane is not closed")
    }
}

impl Oracle for TriangleMesh {
    fn residual(&self, part: Part, p: DVec3) -> f64 {
        // Distance from the face's plane plus how far outside the triangle.
        let Part::Face(i) = part else {
            return f64::INFINITY;
        };
        let [a, b, c] = self.triangles()[i as usize].map(|k| self.positions()[k as usize]);
        let n = (b - a).cross(c - a).normalize();
        let plane = (p - a).dot(n).abs();
        let outside = [(a, b), (b, c), (c, a)]
            .iter()
            .map(|&(x, y)| (-(y - x).cross(p - x).dot(n) / (y - x).length()).max(0.0))
            .fold(0.0, f64::max);
        plane + outside
    }
    fn interior(&self) -> DVec3 {
        DVec3::ZERO
    }
    fn oracle_parts(&self) -> Vec<Part> {
        (0..self.triangles().len() as u32).map(Part::Face).collect()
    }
}

/// A latitude-longitude sphere of radius `r` as a closed mesh, `stacks x slices`.
fn uv_sphere_mesh(r: f64, stacks: u32, slices: u32) -> TriangleMesh {
    use std::f64::consts::PI;
    let mut p = vec![DVec3::new(0.0, -r, 0.0), DVec3::new(0.0, r, 0.0)];
    for i in 1..stacks {
        let phi = -0.5 * PI + PI * f64::from(i) / f64::from(stacks);
        for j in 0..slices {
            let th = 2.0 * PI * f64::from(j) / f64::from(slices);
            p.push(r * DVec3::new(th.sin() * phi.cos(), phi.sin(), th.cos() * phi.cos()));
        }
    }
    let ring = |i: u32, j: u32| 2 + (i - 1) * slices + j % slices;
    let mut t = Vec::new();
    for j in 0..slices {
        t.push([0, ring(1, j + 1), ring(1, j)]);
        t.push([1, ring(stacks - 1, j), ring(stacks - 1, j + 1)]);
        for i in 1..stacks - 1 {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            t.push([a, b, d]);
            t.push([a, d, c]);
        }
    }
    TriangleMesh::new(p, t, None).unwrap()
}

fn sphere_mesh() -> impl Strategy<Value = TriangleMesh> {
    (log_uniform(-2.0, 2.0), 3u32..12, 3u32..16).prop_map(|(r, st, sl)| uv_sphere_mesh(r, st, sl))
}

impl<S: Oracle> Oracle for Transformed<S> {
    fn residual(&self, part: Part, p: DVec3) -> f64 {
        // An object-space distance grows by at most the transform's stretch.
        let m = self.world_from_object();
        stretch(m) * self.inner().residual(part, m.inverse().point(p))
    }
    fn interior(&self) -> DVec3 {
        self.world_from_object().point(self.inner().interior())
    }
    fn outward_orientation(&self) -> bool {
        self.world_from_object().determinant() > 0.0
    }
    fn oracle_parts(&self) -> Vec<Part> {
        self.inner().oracle_parts()
    }
    fn residual_noise(&self, p: DVec3) -> f64 {
        // Mapping `p` back rounds each object coordinate by about eps times
        // |M^-1| |p| + |M^-1 translation|; the residual then scales by the stretch.
        let m = self.world_from_object();
        let inv = m.inverse().affine();
        let lin = inv.matrix3;
        let mapped = lin.x_axis.abs() * p.x.abs()
            + lin.y_axis.abs() * p.y.abs()
            + lin.z_axis.abs() * p.z.abs()
            + inv.translation.abs();
        let local = m.inverse().point(p);
        stretch(m)
            * (self.inner().residual_noise(local)
                + texfrac_geometry::gamma(8) * mapped.max_element())
    }
}

/// Upper bound on how much a transform lengthens any vector: the sum of its column
/// lengths.
fn stretch(m: &Transform) -> f64 {
    [DVec3::X, DVec3::Y, DVec3::Z]
        .iter()
        .map(|&a| m.vector(a).length())
        .sum()
}

// ---- strategies -----------------------------------------------------------------------

/// Log-uniform positive magnitude in `[10^lo, 10^hi]`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi).prop_map(|e| 10f64.powf(e))
}

fn unit_vector() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, 0.0f64..std::f64::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

fn theta_range() -> impl Strategy<Value = ThetaRange> {
    prop_oneof![
        Just(ThetaRange::FULL),
        (-7.0f64..7.0, 0.3f64..6.0).prop_map(|(a, span)| ThetaRange::new(a, a + span).unwrap()),
    ]
}

fn caps() -> impl Strategy<Value = Caps> {
    prop_oneof![
        Just(Caps::Both),
        Just(Caps::None),
        Just(Caps::Bottom),
        Just(Caps::Top)
    ]
}

fn sphere() -> impl Strategy<Value = Sphere> {
    log_uniform(-3.0, 3.0).prop_map(|r| Sphere::new(r).unwrap())
}

fn partial_sphere() -> impl Strategy<Value = Sphere> {
    (sphere(), theta_range()).prop_map(|(s, t)| s.with_theta(t))
}

fn cylinder() -> impl Strategy<Value = Cylinder> {
    (log_uniform(-3.0, 3.0), log_uniform(-1.0, 1.0))
        .prop_map(|(r, aspect)| Cylinder::new(r, r * aspect).unwrap())
}

fn open_partial_cylinder() -> impl Strategy<Value = Cylinder> {
    (cylinder(), caps(), theta_range()).prop_map(|(c, k, t)| c.with_caps(k).with_theta(t))
}

fn cone() -> impl Strategy<Value = Cone> {
    (
        log_uniform(-3.0, 3.0),
        0.0f64..1.5,
        log_uniform(-1.0, 1.0),
        any::<bool>(),
    )
        .prop_map(|(r, ratio, aspect, flip)| {
            let (r0, r1) = if ratio < 0.2 {
                (r, 0.0)
            } else {
                (r, r * ratio)
            };
            let (r0, r1) = if flip { (r1, r0) } else { (r0, r1) };
            Cone::new(r0, r1, r * aspect).unwrap()
        })
}

fn open_partial_cone() -> impl Strategy<Value = Cone> {
    (cone(), caps(), theta_range()).prop_map(|(c, k, t)| c.with_caps(k).with_theta(t))
}

fn plane() -> impl Strategy<Value = Plane> {
    prop_oneof![
        Just(Plane::infinite()),
        (log_uniform(-2.0, 2.0), log_uniform(-2.0, 2.0))
            .prop_map(|(a, b)| Plane::rectangle(a, b).unwrap()),
    ]
}

/// Random rotation, non-uniform scale (factors 0.2 to 5, sometimes mirrored) and
/// translation up to 100.
fn transform() -> impl Strategy<Value = Transform> {
    (
        unit_vector(),
        0.0f64..std::f64::consts::TAU,
        (
            log_uniform(-0.7, 0.7),
            log_uniform(-0.7, 0.7),
            log_uniform(-0.7, 0.7),
        ),
        any::<bool>(),
        (-100.0f64..100.0, -100.0f64..100.0, -100.0f64..100.0),
    )
        .prop_map(|(axis, angle, (sx, sy, sz), mirror, (tx, ty, tz))| {
            let s = DVec3::new(if mirror { -sx } else { sx }, sy, sz);
            Transform::translate(DVec3::new(tx, ty, tz)).unwrap()
                * Transform::rotate(axis, angle).unwrap()
                * Transform::scale(s).unwrap()
        })
}

// ---- the checks ----------------------------------------------------------------------

/// Size of the shape's bounds (a finite stand-in for infinite planes).
fn scale_of<S: Shape>(s: &S) -> f64 {
    let b = s.bounds();
    if b.is_finite() {
        (b.max - b.min).max_element().max(1e-300)
    } else {
        1.0
    }
}

fn assert_finite_hit(h: &Hit) {
    let vals = [
        h.t, h.p_error, h.p.x, h.p.y, h.p.z, h.ng.x, h.ng.y, h.ng.z, h.ns.x, h.ns.y, h.ns.z,
        h.uv.x, h.uv.y, h.dpdu.x, h.dpdu.y, h.dpdu.z, h.dpdv.x, h.dpdv.y, h.dpdv.z,
    ];
    assert!(vals.iter().all(|v| v.is_finite()), "non-finite hit {h:?}");
    assert!(h.t > 0.0);
}

/// How far off its surface a hit point may lie: 1e-9 of the shape's size, or the hit's
/// own error bound where that is larger, plus the rounding error of measuring it.
///
/// The error bound and the measurement error exceed 1e-9 of the size only for tiny shapes
/// far from the origin under stretching transforms (a 0.003-wide cone at distance 100,
/// scaled 5:1), where world coordinates cannot do better: one rounding of a coordinate
/// near 100 is 1.4e-14, and mapping it back through the transform multiplies that by the
/// transform's condition number. Spawned rays rely on `p_error`, so holding the point to
/// it is the meaningful check there.
fn on_surface_tolerance<S: Oracle>(s: &S, h: &Hit) -> f64 {
    (1e-9 * scale_of(s)).max(h.p_error) + s.residual_noise(h.p)
}

/// Every check on one hit found by aiming at a surface point.
fn check_hit<S: Oracle>(s: &S, ray: &Ray, h: &Hit) {
    assert_finite_hit(h);
    let scale = scale_of(s);
    let res = s.residual(h.part, h.p);
    assert!(
        res <= on_surface_tolerance(s, h),
        "implicit residual {res:e} at {:?} ({:?})",
        h.p,
        h.part
    );
    assert!(
        (h.ng.length() - 1.0).abs() < 1e-12,
        "normal not unit: {:?}",
        h.ng
    );
    assert_eq!(
        h.ng, h.ns,
        "no bump map: shading normal is the geometric one"
    );
    for d in [h.dpdu, h.dpdv] {
        let l = d.length();
        assert!(
            h.ng.dot(d).abs() <= 1e-9 * l,
            "normal . dP = {:e} (|dP| = {l:e})",
            h.ng.dot(d)
        );
    }
    let cross = h.dpdu.cross(h.dpdv);
    if cross.length() > 1e-6 * h.dpdu.length().max(h.dpdv.length()).powi(2) {
        let cos = cross.normalize().dot(h.ng);
        let want = if s.outward_orientation() { 1.0 } else { -1.0 };
        assert!(
            (cos - want).abs() < 1e-9,
            "P_u x P_v . n = {cos}, want {want}"
        );
    }
    let sp = s.surface(h.part, h.uv).expect("hit part exists");
    let gap = (sp.p - h.p).length();
    assert!(
        gap <= 1e-9 * scale.max(h.p.abs().max_element()),
        "P(uv) off the hit by {gap:e}"
    );
    assert!(
        (ray.at(h.t) - h.p).length() <= 1e-9 * scale.max(ray.origin.abs().max_element()) * 10.0
    );
}

/// Aims a ray from `origin_dir * dist` away at surface point `(part, uv)` and checks it.
fn aimed_ray<S: Oracle>(s: &S, part: Part, uv: DVec2, from: DVec3, dist: f64) -> (Ray, Hit) {
    let target = s.surface(part, uv).unwrap();
    let origin = target.p + from * dist * scale_of(s);
    let ray = Ray::new(origin, target.p - origin);
    let hit = s.intersect(&ray, f64::INFINITY);
    let hit = hit.unwrap_or_else(|| panic!("ray aimed at {:?} {uv:?} missed", part));
    // The target itself is only known to within rounding (about `p_error` off the
    // surface, along the normal); a ray meeting the surface at grazing cosine `cos` turns
    // that into an error of `p_error / cos` along the ray. Beyond that, no overshoot.
    let cos = ray.dir.normalize().dot(target.n).abs();
    let slack = 1e-9 + 4.0 * hit.p_error / (cos * ray.dir.length());
    assert!(
        hit.t <= 1.0 + slack,
        "hit beyond its target: t = {}, cos = {cos:e}",
        hit.t
    );
    assert!(s.occluded(&ray, f64::INFINITY));
    assert!(!s.occluded(&ray, hit.t * (1.0 - 1e-9)) || hit.t * (1.0 - 1e-9) <= 0.0);
    check_hit(s, &ray, &hit);
    (ray, hit)
}

/// A direction on the `outward` side of the hit's normal.
fn side(dir: DVec3, n: DVec3, outward: bool) -> DVec3 {
    let d = if (dir.dot(n) > 0.0) == outward {
        dir
    } else {
        -dir
    };
    if d.dot(n) == 0.0 {
        n * if outward { 1.0 } else { -1.0 }
    } else {
        d
    }
}

fn properties<S: Oracle>(
    s: &S,
    part_pick: usize,
    uv: DVec2,
    from: DVec3,
    dist: f64,
    dirs: &[DVec3],
) {
    let parts = s.oracle_parts();
    assert_eq!(
        Shape::parts(s).iter().collect::<Vec<_>>(),
        parts,
        "Shape::parts"
    );
    let part = parts[part_pick % parts.len()];
    // A mesh face's domain is the triangle u + v <= 1: fold the square onto it.
    let uv = if part.is_triangle() && uv.x + uv.y > 1.0 {
        DVec2::ONE - uv
    } else {
        uv
    };
    if s.is_affine(part) {
        // What the visible-priority renderer relies on to cut the part along pixels.
        let at = |u, v| s.surface(part, DVec2::new(u, v)).unwrap().p;
        let (o, a, b) = (at(0.0, 0.0), at(1.0, 0.0), at(0.0, 1.0));
        let affine = o + uv.x * (a - o) + uv.y * (b - o);
        let off = (s.surface(part, uv).unwrap().p - affine).length();
        // Rounding goes with the coordinates' size: a small plane placed far from the
        // origin is off by their ulps, not by its own size's.
        let size = [o, a, b].map(|p| p.abs().max_element());
        assert!(
            off <= 1e-12 * size.into_iter().fold(scale_of(s), f64::max),
            "{part:?} is said to be affine, but P{uv} is {off:e} off the plane of its corners"
        );
    }
    let (_, hit) = aimed_ray(s, part, uv, from, dist);
    for &d in dirs {
        // Leaving outward: never again.
        let out = hit.spawn_ray(side(d, hit.ng, true));
        if let Some(again) = s.intersect(&out, f64::INFINITY) {
            panic!("re-hit after spawning outward: {again:?}\nfrom {hit:?}");
        }
        if s.is_closed() {
            // Going in: exactly one more surface, then nothing.
            let inward = hit.spawn_ray(side(d, hit.ng, false));
            let exit = s
                .intersect(&inward, f64::INFINITY)
                .expect("a closed shape is exited");
            assert_finite_hit(&exit);
            let res = s.residual(exit.part, exit.p);
            assert!(
                res <= on_surface_tolerance(s, &exit),
                "exit residual {res:e}: {exit:?}"
            );
            assert!(
                exit.ng.dot(inward.dir) > -1e-9 * inward.dir.length(),
                "exit faces out"
            );
            let beyond = exit.spawn_ray(inward.dir);
            assert!(
                s.intersect(&beyond, f64::INFINITY).is_none(),
                "a third hit on a closed shape"
            );
        }
    }
    if s.is_closed() {
        // From an interior point (between the centre and the surface), exactly once.
        let inside = s.interior().lerp(hit.p, 0.5);
        for &d in dirs {
            let r = Ray::new(inside, d);
            let h = s
                .intersect(&r, f64::INFINITY)
                .expect("a ray from inside hits");
            assert!(h.ng.dot(d) >= -1e-9, "first hit from inside must face away");
            assert!(
                s.intersect(&h.spawn_ray(d), f64::INFINITY).is_none(),
                "second hit from inside"
            );
        }
    }
    // Grazing: along the tangents through the hit point, and starting on the surface.
    for t in [hit.dpdu, hit.dpdv, hit.dpdu + hit.dpdv] {
        if t.length_squared() > 0.0 {
            let t = t.normalize();
            for r in [
                Ray::new(hit.p - t * scale_of(s), t),
                Ray::new(hit.p, t),
                Ray::new(hit.p, -t),
            ] {
                if let Some(h) = s.intersect(&r, f64::INFINITY) {
                    assert_finite_hit(&h);
                }
            }
        }
    }
    // Axis-parallel rays through the hit point, from outside the bounds and from the hit.
    for axis in [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        DVec3::NEG_X,
        DVec3::NEG_Y,
        DVec3::NEG_Z,
    ] {
        for r in [
            Ray::new(hit.p - axis * 2.0 * scale_of(s), axis),
            Ray::new(hit.p, axis),
        ] {
            if let Some(h) = s.intersect(&r, f64::INFINITY) {
                assert_finite_hit(&h);
            }
        }
    }
}

macro_rules! shape_properties {
    ($($name:ident => $strategy:expr;)*) => {$(
        mod $name {
            use super::*;
            proptest! {
                #![proptest_config(ProptestConfig { cases: 8192, ..ProptestConfig::default() })]
                #[test]
                fn plain_and_transformed(
                    s in $strategy,
                    m in prop::option::of(transform()),
                    part in 0usize..3,
                    u in 0.0f64..=1.0,
                    v in 0.0f64..=1.0,
                    from in unit_vector(),
                    dist in log_uniform(-0.5, 3.0),
                    dirs in prop::collection::vec(unit_vector(), 16),
                ) {
                    let uv = DVec2::new(u, v);
                    match m {
                        None => properties(&s, part, uv, from, dist, &dirs),
                        Some(m) => properties(&Transformed::new(s, m), part, uv, from, dist, &dirs),
                    }
                }
            }
        }
    )*};
}

shape_properties! {
    sphere_full => sphere();
    sphere_partial => partial_sphere();
    cylinder_capped => cylinder();
    cylinder_any => open_partial_cylinder();
    cone_capped => cone();
    cone_any => open_partial_cone();
    plane_any => plane();
    mesh_sphere => sphere_mesh();
}

// ---- a few exact cases ------------------------------------------------------------------

#[test]
fn paper_half_cylinder_faces_the_camera() {
    use std::f64::consts::PI;
    let c = Cylinder::new(1.0, 2.0)
        .unwrap()
        .with_caps(Caps::None)
        .with_theta(ThetaRange::new(-PI / 2.0, PI / 2.0).unwrap());
    // Kept: z >= 0, theta running from -x (u = 0) through +z (u = 1/2) to +x (u = 1).
    let r = Ray::new(DVec3::new(0.0, 1.0, 5.0), DVec3::NEG_Z);
    let h = c.intersect(&r, f64::INFINITY).unwrap();
    assert!((h.p - DVec3::new(0.0, 1.0, 1.0)).length() < 1e-12);
    assert!((h.uv.x - 0.5).abs() < 1e-12 && (h.uv.y - 0.5).abs() < 1e-12);
    let left = c.intersect(
        &Ray::new(DVec3::new(-0.99, 1.0, 5.0), DVec3::NEG_Z),
        f64::INFINITY,
    );
    assert!(left.unwrap().uv.x < 0.1, "u = 0 on the left");
    // Seen from behind, a ray passes the missing half and hits the kept one from inside.
    let back = c.intersect(
        &Ray::new(DVec3::new(0.0, 1.0, -5.0), DVec3::Z),
        f64::INFINITY,
    );
    assert!((back.unwrap().p - DVec3::new(0.0, 1.0, 1.0)).length() < 1e-12);
    assert!(!c.is_closed());
}

#[test]
fn sphere_poles_have_finite_normals() {
    let s = Sphere::new(2.0).unwrap();
    for dir in [DVec3::NEG_Y, DVec3::Y] {
        let r = Ray::new(-dir * 10.0, dir);
        let h = s.intersect(&r, f64::INFINITY).unwrap();
        assert_finite_hit(&h);
        assert!((h.ng + dir).length() < 1e-12, "{:?}", h.ng);
        assert!(h.dpdu.length() < 1e-12, "P_u vanishes at a pole");
    }
}

#[test]
fn cone_apex_hit_is_finite() {
    let c = Cone::new(1.0, 0.0, 1.0).unwrap();
    let r = Ray::new(DVec3::new(0.0, 5.0, 0.0), DVec3::NEG_Y);
    let h = c.intersect(&r, f64::INFINITY).unwrap();
    assert_finite_hit(&h);
    assert!((h.p - DVec3::Y).length() < 1e-12);
    assert!(c.is_closed() && c.surface(Part::TopCap, DVec2::ZERO).is_none());
}

#[test]
fn far_away_origin_keeps_precision() {
    // Cancellation in the naive discriminant would lose all digits of t at 1e8.
    let s = Sphere::new(1.0).unwrap();
    let r = Ray::new(DVec3::new(0.5, 0.0, 1e8), DVec3::NEG_Z);
    let h = s.intersect(&r, f64::INFINITY).unwrap();
    let want = 1e8 - (1.0f64 - 0.25).sqrt();
    assert!((h.t - want).abs() < 1e-7, "t = {}, want {want}", h.t);
    let c = Cone::new(1.0, 0.5, 1.0).unwrap();
    let r = Ray::new(DVec3::new(0.0, 0.5, 1e8), DVec3::NEG_Z);
    let h = c.intersect(&r, f64::INFINITY).unwrap();
    assert!((h.t - (1e8 - 0.75)).abs() < 1e-7, "t = {}", h.t);
}

proptest! {
    /// A sphere's normal is `P / r`, so `dn/du = P_u / r` and `dn/dv = P_v / r`; the
    /// default's one-sided differences (step 1e-4) agree to 1e-3 of `|P_u| / r`, at the
    /// domain's far edges too (where they look backward). A plane does not turn.
    #[test]
    fn normal_derivatives_of_a_sphere_are_its_tangents_over_the_radius(
        s in sphere(), u in 0.0f64..=1.0, v in 0.05f64..0.95,
    ) {
        let r = s.radius();
        let uv = DVec2::new(u, v);
        let p = s.surface(Part::Body, uv).unwrap();
        let (dndu, dndv) = s.normal_derivatives(Part::Body, uv);
        prop_assert!((dndu - p.dpdu / r).length() <= 1e-3 * p.dpdu.length() / r, "{dndu} vs {}", p.dpdu / r);
        prop_assert!((dndv - p.dpdv / r).length() <= 1e-3 * p.dpdv.length() / r, "{dndv} vs {}", p.dpdv / r);
        let plane = Plane::rectangle(1.0, 1.0).unwrap();
        prop_assert_eq!(plane.normal_derivatives(Part::Body, uv), (DVec3::ZERO, DVec3::ZERO));
    }
}
