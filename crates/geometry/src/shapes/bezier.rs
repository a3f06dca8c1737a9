//! Bicubic Bezier patches.

use glam::{DVec2, DVec3};

use crate::error::finite_vec;
use crate::{Aabb, BasicHit, Bvh, GeometryError, Hit, Part, Parts, Ray, Shape, SurfacePoint};

/// A bicubic Bezier patch `P(u, v) = sum_ij B_i(u) B_j(v) P_ij` over `[0, 1]^2`, with
/// control points `P_ij` (`i` along `u`, `j` along `v`) and Bernstein polynomials `B`.
///
/// Evaluation is by de Casteljau's algorithm; the normal is `P_u x P_v` normalised, and
/// where that vanishes (a collapsed edge, as at the Utah teapot's lid and spout) it is
/// taken from a point nudged toward the patch's centre, never NaN. Rays are intersected by
/// Newton's method on `P(u, v) = o + t d`, seeded in each of 16 x 16 sub-patches whose
/// control hulls the ray meets (found through a BVH), with the seed taken where the ray
/// crosses the sub-patch's corner quad.
#[derive(Clone, Debug)]
pub struct BezierPatch {
    cp: [[DVec3; 4]; 4],
    leaves: Vec<Leaf>,
    /// The control hulls of each leaf's four quarters ([`QUARTERS`]), for the search of a
    /// leaf where Newton found nothing: computed once here, where working them out at
    /// each such search took a tenth of the Bezier figure's ray-traced render.
    quarters: Vec<[Aabb; 4]>,
    bvh: Bvh,
    scale: f64,
}

/// A sub-patch: its parameter rectangle and its corner points.
#[derive(Clone, Copy, Debug)]
struct Leaf {
    u0: f64,
    v0: f64,
    size: f64,
    corners: [DVec3; 4],
}

/// Sub-patches per side for the intersection search.
const LEAVES_PER_SIDE: usize = 16;

/// Where a leaf's quarters start in its parameter square, in halves of its side.
const QUARTERS: [(f64, f64); 4] = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)];

/// The box of a patch's control points (which holds the patch).
fn control_hull(cp: &[[DVec3; 4]; 4]) -> Aabb {
    cp.iter()
        .flatten()
        .fold(Aabb::new(cp[0][0], cp[0][0]), |a, &p| {
            a.union(&Aabb::new(p, p))
        })
}

/// One cubic de Casteljau step: the point at `t` and the derivative `dP/dt`.
#[inline]
fn casteljau(p: [DVec3; 4], t: f64) -> (DVec3, DVec3) {
    let a = p[0].lerp(p[1], t);
    let b = p[1].lerp(p[2], t);
    let c = p[2].lerp(p[3], t);
    let d = a.lerp(b, t);
    let e = b.lerp(c, t);
    (d.lerp(e, t), 3.0 * (e - d))
}

/// Splits the cubic `p` at `t` into its two halves' control points.
fn split_curve(p: [DVec3; 4], t: f64) -> ([DVec3; 4], [DVec3; 4]) {
    let a = p[0].lerp(p[1], t);
    let b = p[1].lerp(p[2], t);
    let c = p[2].lerp(p[3], t);
    let d = a.lerp(b, t);
    let e = b.lerp(c, t);
    let m = d.lerp(e, t);
    ([p[0], a, d, m], [m, e, c, p[3]])
}

impl BezierPatch {
    /// A patch from its 16 control points, `cp[i][j]` with `i` along `u` and `j` along `v`.
    pub fn new(cp: [[DVec3; 4]; 4]) -> Result<Self, GeometryError> {
        for row in &cp {
            for &p in row {
                finite_vec("control point", p)?;
            }
        }
        let hull = control_hull(&cp);
        let scale = (hull.max - hull.min)
            .max_element()
            .max(hull.max_extent_abs() * 1e-12)
            .max(1e-300);
        let mut patch = Self {
            cp,
            leaves: Vec::new(),
            quarters: Vec::new(),
            bvh: Bvh::build(&[]),
            scale,
        };
        let n = LEAVES_PER_SIDE;
        let size = 1.0 / n as f64;
        let mut bounds = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                let (u0, v0) = (i as f64 * size, j as f64 * size);
                let mut b = control_hull(&patch.sub_patch(u0, u0 + size, v0, v0 + size));
                // A sliver of slack so that rays grazing a flat hull still enter it.
                let pad = DVec3::splat(1e-9 * patch.scale);
                b = Aabb::new(b.min - pad, b.max + pad);
                bounds.push(b);
                let c = |u: f64, v: f64| patch.eval(DVec2::new(u, v)).p;
                patch.leaves.push(Leaf {
                    u0,
                    v0,
                    size,
                    corners: [
                        c(u0, v0),
                        c(u0 + size, v0),
                        c(u0 + size, v0 + size),
                        c(u0, v0 + size),
                    ],
                });
                let half = 0.5 * size;
                patch.quarters.push(QUARTERS.map(|(du, dv)| {
                    let (u, v) = (u0 + du * half, v0 + dv * half);
                    control_hull(&patch.sub_patch(u, u + half, v, v + half))
                }));
            }
        }
        patch.bvh = Bvh::build(&bounds);
        Ok(patch)
    }

    /// The control points.
    pub fn control_points(&self) -> &[[DVec3; 4]; 4] {
        &self.cp
    }

    /// `P`, `P_u` and `P_v` at `uv`, by de Casteljau.
    pub fn derivatives(&self, uv: DVec2) -> (DVec3, DVec3, DVec3) {
        // Along v for each u-row of control points, then along u.
        let mut col = [DVec3::ZERO; 4];
        let mut dcol = [DVec3::ZERO; 4];
        for i in 0..4 {
            let (p, dp) = casteljau(self.cp[i], uv.y);
            col[i] = p;
            dcol[i] = dp;
        }
        let (p, pu) = casteljau(col, uv.x);
        let (pv, _) = casteljau(dcol, uv.x);
        (p, pu, pv)
    }

    /// The point at `uv` alone: the same arithmetic as [`BezierPatch::derivatives`]'s
    /// first result.
    fn position(&self, uv: DVec2) -> DVec3 {
        let mut col = [DVec3::ZERO; 4];
        for (c, row) in col.iter_mut().zip(&self.cp) {
            *c = casteljau(*row, uv.y).0;
        }
        casteljau(col, uv.x).0
    }

    fn eval(&self, uv: DVec2) -> SurfacePoint {
        let (p, dpdu, dpdv) = self.derivatives(uv);
        SurfacePoint {
            p,
            dpdu,
            dpdv,
            n: self.normal_at(uv, dpdu, dpdv),
        }
    }

    /// Unit normal at `uv`; at a degenerate point, from points nudged toward the centre.
    fn normal_at(&self, uv: DVec2, dpdu: DVec3, dpdv: DVec3) -> DVec3 {
        let n = dpdu.cross(dpdv);
        let tiny = 1e-20 * self.scale * self.scale;
        if n.length_squared() > tiny * tiny {
            return n.normalize();
        }
        let centre = DVec2::splat(0.5);
        for step in [1e-7, 1e-5, 1e-3, 1e-1] {
            let q = uv + (centre - uv) * step;
            let (_, pu, pv) = self.derivatives(q);
            let m = pu.cross(pv);
            if m.length_squared() > tiny * tiny {
                return m.normalize();
            }
        }
        DVec3::Y
    }

    /// Control points of the part `[u0, u1] x [v0, v1]` of the patch.
    pub fn sub_patch(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> [[DVec3; 4]; 4] {
        let cut = |p: [DVec3; 4], a: f64, b: f64| {
            // Keep [a, b]: split at b, then split the left part at a / b.
            let (left, _) = split_curve(p, b);
            if b > 0.0 {
                split_curve(left, a / b).1
            } else {
                left
            }
        };
        // Along u for each v index j, then along v for each row.
        let cols: [[DVec3; 4]; 4] =
            std::array::from_fn(|j| cut(std::array::from_fn(|i| self.cp[i][j]), u0, u1));
        std::array::from_fn(|i| cut(std::array::from_fn(|j| cols[j][i]), v0, v1))
    }

    /// The two halves of the patch split at `u = t`.
    pub fn split_u(&self, t: f64) -> Result<(BezierPatch, BezierPatch), GeometryError> {
        Ok((
            BezierPatch::new(self.sub_patch(0.0, t, 0.0, 1.0))?,
            BezierPatch::new(self.sub_patch(t, 1.0, 0.0, 1.0))?,
        ))
    }

    /// The two halves of the patch split at `v = t`.
    pub fn split_v(&self, t: f64) -> Result<(BezierPatch, BezierPatch), GeometryError> {
        Ok((
            BezierPatch::new(self.sub_patch(0.0, 1.0, 0.0, t))?,
            BezierPatch::new(self.sub_patch(0.0, 1.0, t, 1.0))?,
        ))
    }

    /// Newton's method for `P(u, v) - (o + t d) = 0` from `(uv, t)`; the converged
    /// `(uv, t)` and the final residual.
    fn newton(&self, ray: &Ray, mut uv: DVec2, mut t: f64) -> Option<(DVec2, f64, f64)> {
        for _ in 0..24 {
            let (p, pu, pv) = self.derivatives(uv);
            let f = p - ray.at(t);
            // Solve [pu pv -d] x = -f by Cramer's rule.
            let d = -ray.dir;
            let det = pu.dot(pv.cross(d));
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            let du = -f.dot(pv.cross(d)) / det;
            let dv = -pu.dot(f.cross(d)) / det;
            let dt = -pu.dot(pv.cross(f)) / det;
            uv += DVec2::new(du, dv);
            t += dt;
            if !(uv.is_finite() && t.is_finite()) || uv.abs().max_element() > 4.0 {
                return None;
            }
            let step = (du.abs() + dv.abs()) * self.scale + (dt * ray.dir.length()).abs();
            if step <= 1e-14 * self.scale {
                let r = (self.derivatives(uv).0 - ray.at(t)).length();
                return Some((uv, t, r));
            }
        }
        let r = (self.derivatives(uv).0 - ray.at(t)).length();
        (r <= 1e-10 * self.scale).then_some((uv, t, r))
    }

    /// Seed for leaf `leaf`: where the ray crosses its corner quad (two triangles), or
    /// its centre; and whether the quad was crossed.
    fn seed(&self, ray: &Ray, leaf: &Leaf) -> (DVec2, f64, bool) {
        let [a, b, c, d] = leaf.corners;
        let local = |s: f64, r: f64| DVec2::new(leaf.u0 + s * leaf.size, leaf.v0 + r * leaf.size);
        for (p0, p1, p2, map) in [(a, b, c, 0), (a, c, d, 1)] {
            if let Some((t, w)) = ray_triangle(ray, p0, p1, p2) {
                // Barycentric weights to the leaf's local (s, r).
                let (s, r) = if map == 0 {
                    (w[1] + w[2], w[2])
                } else {
                    (w[1], w[1] + w[2])
                };
                return (local(s, r), t, true);
            }
        }
        let centre = local(0.5, 0.5);
        let p = self.derivatives(centre).0;
        (
            centre,
            (p - ray.origin).dot(ray.dir) / ray.dir.length_squared(),
            false,
        )
    }

    /// The nearest converged hit in leaf `i` with `t` in `(0, t_max)`. Newton from one
    /// seed finds one root, and from a grazing ray's seed it may run off to a root in
    /// another leaf; so where the ray crosses the leaf's corner quad but Newton found
    /// nothing in the leaf, the leaf's four quarters whose hulls the ray meets are searched
    /// too, each from its own seed, so that the nearer of two close roots is not lost.
    fn hit_in_leaf(&self, ray: &Ray, i: usize, t_max: f64) -> Option<(DVec2, f64, f64)> {
        let leaf = &self.leaves[i];
        let (mut best, crossed) = self.hit_in_rect(ray, leaf, t_max);
        if !crossed || best.is_some() {
            return best;
        }
        let half = 0.5 * leaf.size;
        for (&(du, dv), hull) in QUARTERS.iter().zip(&self.quarters[i]) {
            let reach = best.map_or(t_max, |b| b.1);
            if hull.hit_interval(ray, reach).is_none() {
                continue;
            }
            let (u0, v0) = (leaf.u0 + du * half, leaf.v0 + dv * half);
            let c = |u: f64, v: f64| self.position(DVec2::new(u, v));
            let quarter = Leaf {
                u0,
                v0,
                size: half,
                corners: [
                    c(u0, v0),
                    c(u0 + half, v0),
                    c(u0 + half, v0 + half),
                    c(u0, v0 + half),
                ],
            };
            if let (Some(h), _) = self.hit_in_rect(ray, &quarter, reach) {
                best = Some(h);
            }
        }
        best
    }

    /// Newton's hit in `leaf` from the leaf's seed, if it converges inside the leaf with
    /// `t` in `(0, t_max)`; and whether the ray crossed the leaf's corner quad.
    fn hit_in_rect(&self, ray: &Ray, leaf: &Leaf, t_max: f64) -> (Option<(DVec2, f64, f64)>, bool) {
        let (uv, t, crossed) = self.seed(ray, leaf);
        let hit = self.newton(ray, uv, t).and_then(|(uv, t, r)| {
            let slack = 1e-9;
            let inside = uv.x >= leaf.u0 - slack
                && uv.x <= leaf.u0 + leaf.size + slack
                && uv.y >= leaf.v0 - slack
                && uv.y <= leaf.v0 + leaf.size + slack;
            let in_patch =
                uv.cmpge(DVec2::splat(-slack)).all() && uv.cmple(DVec2::splat(1.0 + slack)).all();
            (inside && in_patch && t > 0.0 && t < t_max).then_some((
                uv.clamp(DVec2::ZERO, DVec2::ONE),
                t,
                r,
            ))
        });
        (hit, crossed)
    }
}

/// Plain Moeller-Trumbore, used only to seed Newton.
fn ray_triangle(ray: &Ray, p0: DVec3, p1: DVec3, p2: DVec3) -> Option<(f64, [f64; 3])> {
    let (e1, e2) = (p1 - p0, p2 - p0);
    let pv = ray.dir.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let s = ray.origin - p0;
    let b1 = s.dot(pv) / det;
    let q = s.cross(e1);
    let b2 = ray.dir.dot(q) / det;
    if b1 < 0.0 || b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    Some((e2.dot(q) / det, [1.0 - b1 - b2, b1, b2]))
}

impl Shape for BezierPatch {
    fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        let mut uv = DVec2::ZERO;
        let (_, t) = self.bvh.closest(ray, t_max, |i, tm| {
            // Every hit returned is nearer than the best so far, so it becomes the best.
            let (hit_uv, t, _) = self.hit_in_leaf(ray, i as usize, tm)?;
            uv = hit_uv;
            Some(t)
        })?;
        Some(BasicHit {
            t,
            p: ray.at(t),
            part: Part::Body,
            uv: Some(uv),
        })
    }

    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        // Any leaf's hit blocks, so the walk stops at the first; the nearest hit's search
        // goes on through every leaf whose box the ray enters before that hit.
        self.bvh.any(ray, t_max, |i, tm| {
            self.hit_in_leaf(ray, i as usize, tm).is_some()
        })
    }

    fn hit_record(&self, ray: &Ray, basic: &BasicHit) -> Hit {
        // Newton's (u, v) from the search; a record built from a bare BasicHit falls back
        // to the centre.
        let uv = basic.uv.unwrap_or(DVec2::splat(0.5));
        let s = self.eval(uv);
        let resid = (s.p - ray.at(basic.t)).length();
        let p_error = crate::gamma(16) * self.scale.max(s.p.abs().max_element()) + 2.0 * resid;
        Hit::on_surface(basic.t, Part::Body, uv, s, p_error)
    }

    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
        (part == Part::Body).then(|| self.eval(uv))
    }

    fn point(&self, part: Part, uv: DVec2) -> Option<DVec3> {
        (part == Part::Body).then(|| self.position(uv))
    }

    fn parts(&self) -> Parts {
        Parts::BODY
    }

    fn is_closed(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bernstein(i: usize, t: f64) -> f64 {
        let c = [1.0, 3.0, 3.0, 1.0][i];
        c * t.powi(i as i32) * (1.0 - t).powi(3 - i as i32)
    }

    fn wavy() -> BezierPatch {
        let cp = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let (x, z) = (i as f64, j as f64);
                DVec3::new(x, ((i * 7 + j * 3) % 5) as f64 * 0.4 - 0.8, z)
            })
        });
        BezierPatch::new(cp).unwrap()
    }

    #[test]
    fn de_casteljau_matches_bernstein_and_finite_differences() {
        let p = wavy();
        for (u, v) in [(0.0, 0.0), (0.3, 0.7), (1.0, 0.5), (0.91, 0.02)] {
            let mut want = DVec3::ZERO;
            for i in 0..4 {
                for j in 0..4 {
                    want += bernstein(i, u) * bernstein(j, v) * p.cp[i][j];
                }
            }
            let (got, pu, pv) = p.derivatives(DVec2::new(u, v));
            assert!((got - want).length() < 1e-13, "{got} vs {want}");
            let h = 1e-6;
            let fu = (p.derivatives(DVec2::new(u + h, v)).0
                - p.derivatives(DVec2::new(u - h, v)).0)
                / (2.0 * h);
            let fv = (p.derivatives(DVec2::new(u, v + h)).0
                - p.derivatives(DVec2::new(u, v - h)).0)
                / (2.0 * h);
            assert!((pu - fu).length() < 1e-7 && (pv - fv).length() < 1e-7);
        }
    }

    #[test]
    fn each_quarter_hull_holds_its_quarter_of_the_leaf() {
        let p = wavy();
        let mut outside_others = 0;
        for (leaf, hulls) in p.leaves.iter().zip(&p.quarters) {
            let half = 0.5 * leaf.size;
            for (k, &(du, dv)) in QUARTERS.iter().enumerate() {
                for (s, r) in [(0.1, 0.2), (0.5, 0.5), (0.9, 0.7), (0.3, 0.95)] {
                    let u = leaf.u0 + (du + s) * half;
                    let v = leaf.v0 + (dv + r) * half;
                    let q = p.position(DVec2::new(u, v));
                    let inside = |b: &Aabb| q.cmpge(b.min).all() && q.cmple(b.max).all();
                    assert!(
                        inside(&hulls[k]),
                        "quarter {k} of the leaf at {}, {}",
                        leaf.u0,
                        leaf.v0
                    );
                    outside_others += hulls.iter().filter(|b| !inside(b)).count();
                }
            }
        }
        // The quarters' hulls differ (a hull of the whole leaf would pass the test above).
        assert!(outside_others > 0);
    }

    #[test]
    fn split_halves_reproduce_the_parent() {
        let p = wavy();
        let (a, b) = p.split_u(0.3).unwrap();
        let (c, d) = p.split_v(0.6).unwrap();
        for (s, r) in [(0.0, 0.2), (0.5, 0.5), (1.0, 0.9), (0.25, 1.0)] {
            let at = |q: &BezierPatch, u: f64, v: f64| q.derivatives(DVec2::new(u, v)).0;
            assert!((at(&a, s, r) - at(&p, 0.3 * s, r)).length() < 1e-12);
            assert!((at(&b, s, r) - at(&p, 0.3 + 0.7 * s, r)).length() < 1e-12);
            assert!((at(&c, s, r) - at(&p, s, 0.6 * r)).length() < 1e-12);
            assert!((at(&d, s, r) - at(&p, s, 0.6 + 0.4 * r)).length() < 1e-12);
        }
        let sub = BezierPatch::new(p.sub_patch(0.2, 0.4, 0.5, 0.75)).unwrap();
        let q = sub.derivatives(DVec2::new(0.5, 0.5)).0;
        assert!((q - p.derivatives(DVec2::new(0.3, 0.625)).0).length() < 1e-12);
    }

    #[test]
    fn collapsed_edge_has_a_finite_normal() {
        // Row u = 0 collapsed to one point (a cone-like apex, as on the teapot's lid).
        let cp = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                if i == 0 {
                    DVec3::new(0.0, 1.0, 0.0)
                } else {
                    let a = j as f64 * 0.5;
                    DVec3::new(i as f64 * a.cos(), 1.0 - 0.3 * i as f64, i as f64 * a.sin())
                }
            })
        });
        let p = BezierPatch::new(cp).unwrap();
        let s = p.surface(Part::Body, DVec2::new(0.0, 0.4)).unwrap();
        assert!(s.n.is_finite() && (s.n.length() - 1.0).abs() < 1e-12);
        assert!(
            s.n.y.abs() > 0.5,
            "near the apex the normal points up or down: {}",
            s.n
        );
    }

    /// A ray grazing a wave crosses it twice 0.12 apart, in neighbouring sub-patches:
    /// Newton seeded in the first one ran off to the second root, so the nearer crossing
    /// was lost (found by `texfrac verify --embree` on tests/scenes/patches.toml, where a
    /// 600 x 600 tessellation hits at 5.354 and texfrac answered 5.472).
    #[test]
    fn a_grazing_ray_gets_the_nearer_of_two_close_roots() {
        let cp: [[DVec3; 4]; 4] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let (x, z) = (i as f64 / 3.0 * 1.5, j as f64 / 3.0 * 2.0 - 1.0);
                DVec3::new(x, 0.3 * (2.2 * x).sin() + 0.25 * (1.7 * z).cos(), z)
            })
        });
        let patch = BezierPatch::new(cp).unwrap();
        let ray = Ray::new(
            DVec3::new(
                -4.684706687927246,
                0.43535059690475464,
                0.062169503420591354,
            ),
            DVec3::new(
                0.9995381832122803,
                -0.018727809190750122,
                -0.02393176592886448,
            ),
        );
        let hit = patch
            .intersect(&ray, f64::INFINITY)
            .expect("the ray crosses the wave");
        assert!(
            (hit.t - 5.354).abs() < 2e-3,
            "t = {} (the farther root is 5.472)",
            hit.t
        );
        let on_surface = patch.derivatives(hit.uv).0;
        assert!((on_surface - ray.at(hit.t)).length() < 1e-9);
    }

    #[test]
    fn rays_hit_where_they_are_aimed() {
        let p = wavy();
        for k in 0..400 {
            let (u, v) = ((k % 20) as f64 / 19.0, (k / 20) as f64 / 19.0);
            let target = p.derivatives(DVec2::new(u, v)).0;
            let from = target + DVec3::new(0.3, 5.0, 0.2 + 0.01 * k as f64);
            let r = Ray::new(from, target - from);
            let h = p
                .intersect(&r, f64::INFINITY)
                .unwrap_or_else(|| panic!("ray {k} aimed at ({u}, {v}) missed"));
            assert!(h.t <= 1.0 + 1e-9, "t = {}", h.t);
            assert!((p.derivatives(h.uv).0 - h.p).length() <= 1e-9 * p.scale);
            // Leaving upward along the normal's side never finds the same point again.
            let up = if h.ng.y > 0.0 { DVec3::Y } else { DVec3::NEG_Y };
            if let Some(again) = p.intersect(&h.spawn_ray(up), f64::INFINITY) {
                assert!(again.t > 1e-6, "self-intersection at t = {}", again.t);
            }
        }
    }
}

/// A surface of several bicubic Bezier patches (the Utah teapot has 32), each
/// [`Part::Patch`]`(i)` with its own `(u, v)`, found through a BVH over the patches.
#[derive(Clone, Debug)]
pub struct BezierSurface {
    patches: Vec<BezierPatch>,
    bvh: Bvh,
}

impl BezierSurface {
    /// A surface from patches' control points; fails on an empty list or a non-finite point.
    pub fn new(patches: &[[[DVec3; 4]; 4]]) -> Result<Self, GeometryError> {
        if patches.is_empty() {
            return Err(GeometryError::EmptyMesh);
        }
        let patches = patches
            .iter()
            .map(|cp| BezierPatch::new(*cp))
            .collect::<Result<Vec<_>, _>>()?;
        let bounds: Vec<Aabb> = patches.iter().map(Shape::bounds).collect();
        Ok(Self {
            bvh: Bvh::build(&bounds),
            patches,
        })
    }

    /// The patches.
    pub fn patches(&self) -> &[BezierPatch] {
        &self.patches
    }
}

impl Shape for BezierSurface {
    fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        let mut uv = None;
        let (i, t) = self.bvh.closest(ray, t_max, |i, tm| {
            let b = self.patches[i as usize].basic_intersect(ray, tm)?;
            uv = b.uv;
            Some(b.t)
        })?;
        Some(BasicHit {
            t,
            p: ray.at(t),
            part: Part::Patch(i),
            uv,
        })
    }

    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        self.bvh.any(ray, t_max, |i, tm| {
            self.patches[i as usize].occluded(ray, tm)
        })
    }

    fn hit_record(&self, ray: &Ray, basic: &BasicHit) -> Hit {
        let Part::Patch(i) = basic.part else {
            unreachable!("a Bezier surface hit is a patch")
        };
        let mut h = self.patches[i as usize].hit_record(
            ray,
            &BasicHit {
                part: Part::Body,
                ..*basic
            },
        );
        h.part = basic.part;
        h
    }

    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
        match part {
            Part::Patch(i) => self
                .patches
                .get(i as usize)
                .and_then(|p| p.surface(Part::Body, uv)),
            _ => None,
        }
    }

    fn point(&self, part: Part, uv: DVec2) -> Option<DVec3> {
        match part {
            Part::Patch(i) => self.patches.get(i as usize).map(|p| p.position(uv)),
            _ => None,
        }
    }

    fn parts(&self) -> Parts {
        Parts {
            patches: self.patches.len() as u32,
            ..Parts::default()
        }
    }

    fn is_closed(&self) -> bool {
        false
    }
}
