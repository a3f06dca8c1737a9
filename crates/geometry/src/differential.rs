//! Ray differentials (Igehy 1999): how a ray changes from one pixel to the next, and the
//! footprint that change makes on the surface it hits.

use glam::{DVec2, DVec3};

use crate::{Hit, Ray};

/// How a ray changes per pixel step along image x and along image y: the derivatives of
/// its origin and of its direction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RayDifferential {
    /// `d origin / dx`.
    pub origin_dx: DVec3,
    /// `d dir / dx`.
    pub dir_dx: DVec3,
    /// `d origin / dy`.
    pub origin_dy: DVec3,
    /// `d dir / dy`.
    pub dir_dy: DVec3,
}

/// A pixel's footprint at a hit: how the hit point, its surface parameters and the
/// arriving direction change per pixel step along image x and y.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HitDifferentials {
    /// `dP/dx`, in the tangent plane.
    pub dpdx: DVec3,
    /// `dP/dy`, in the tangent plane.
    pub dpdy: DVec3,
    /// `d(u, v)/dx`.
    pub duvdx: DVec2,
    /// `d(u, v)/dy`.
    pub duvdy: DVec2,
    /// The arriving ray's `d dir / dx` (what a reflected or refracted ray's differential
    /// is built from).
    pub dir_dx: DVec3,
    /// The arriving ray's `d dir / dy`.
    pub dir_dy: DVec3,
    /// Where the pixel's centre lies from the hit, in pixel steps along x and y: zero for
    /// a ray through it. A renderer that shades a surface piece at the piece's own centre
    /// sets it, so that filtered lookups are centred on what the pixel covers.
    pub pixel_offset: DVec2,
}

impl HitDifferentials {
    /// `(u, v)` at the pixel's centre, to first order: `uv + d(u, v)/dx off.x + d(u, v)/dy
    /// off.y` with `off` the [`HitDifferentials::pixel_offset`].
    pub fn pixel_uv(&self, uv: DVec2) -> DVec2 {
        uv + self.duvdx * self.pixel_offset.x + self.duvdy * self.pixel_offset.y
    }
}

impl RayDifferential {
    /// Every derivative times `s` (a pixel sampled `n` times takes `s = 1 / sqrt(n)`: each
    /// sample stands for a sub-pixel).
    pub fn scaled(self, s: f64) -> Self {
        Self {
            origin_dx: self.origin_dx * s,
            dir_dx: self.dir_dx * s,
            origin_dy: self.origin_dy * s,
            dir_dy: self.dir_dy * s,
        }
    }

    /// The footprint at `hit`, found by `ray` at `hit.t`: the neighbouring rays carried to
    /// the hit's tangent plane (Igehy's transfer: `dP = dO + t dD + dt D`, `dt` keeping
    /// `dP` in the plane), and `dP` split into `P_u du + P_v dv` by least squares. `None`
    /// where the ray grazes the surface or `P_u`, `P_v` are parallel (a sphere's pole):
    /// no footprint to speak of, so the lookups there are point lookups.
    pub fn at_hit(&self, ray: &Ray, hit: &Hit) -> Option<HitDifferentials> {
        let n = hit.ng;
        let d_dot_n = ray.dir.dot(n);
        let to_plane = |d_origin: DVec3, d_dir: DVec3| {
            let moved = d_origin + hit.t * d_dir;
            moved - (moved.dot(n) / d_dot_n) * ray.dir
        };
        let dpdx = to_plane(self.origin_dx, self.dir_dx);
        let dpdy = to_plane(self.origin_dy, self.dir_dy);
        let (duvdx, duvdy) = (in_parameters(hit, dpdx)?, in_parameters(hit, dpdy)?);
        let finite = dpdx.is_finite() && dpdy.is_finite();
        finite.then_some(HitDifferentials {
            dpdx,
            dpdy,
            duvdx,
            duvdy,
            dir_dx: self.dir_dx,
            dir_dy: self.dir_dy,
            pixel_offset: DVec2::ZERO,
        })
    }
}

/// `(du, dv)` with `P_u du + P_v dv` nearest to the tangent vector `dp` (the normal
/// equations of the least-squares fit), or `None` when `P_u` and `P_v` are (nearly)
/// parallel.
fn in_parameters(hit: &Hit, dp: DVec3) -> Option<DVec2> {
    let (pu, pv) = (hit.dpdu, hit.dpdv);
    let (a, b, c) = (pu.dot(pu), pu.dot(pv), pv.dot(pv));
    let det = a * c - b * b;
    if det.is_nan() || det <= 1e-12 * a * c {
        return None;
    }
    let (ru, rv) = (pu.dot(dp), pv.dot(dp));
    let duv = DVec2::new(c * ru - b * rv, a * rv - b * ru) / det;
    duv.is_finite().then_some(duv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Part, SurfacePoint};

    /// The plane y = 0 with `P(u, v) = (2u, 0, -3v)`, hit at the origin.
    fn plane_hit(t: f64) -> Hit {
        let s = SurfacePoint {
            p: DVec3::ZERO,
            dpdu: DVec3::new(2.0, 0.0, 0.0),
            dpdv: DVec3::new(0.0, 0.0, -3.0),
            n: DVec3::Y,
        };
        Hit::on_surface(t, Part::Body, DVec2::ZERO, s, 0.0)
    }

    #[test]
    fn a_head_on_footprint_is_the_spread_times_the_distance() {
        // Looking straight down from y = 4: one pixel turns the ray by 0.01 along x and
        // 0.02 along -z, so it moves the hit by 0.04 and 0.08.
        let ray = Ray::new(DVec3::new(0.0, 4.0, 0.0), DVec3::NEG_Y);
        let diff = RayDifferential {
            dir_dx: DVec3::new(0.01, 0.0, 0.0),
            dir_dy: DVec3::new(0.0, 0.0, -0.02),
            ..Default::default()
        };
        let f = diff.at_hit(&ray, &plane_hit(4.0)).unwrap();
        assert!((f.dpdx - DVec3::new(0.04, 0.0, 0.0)).length() < 1e-15);
        assert!((f.dpdy - DVec3::new(0.0, 0.0, -0.08)).length() < 1e-15);
        assert!(
            (f.duvdx - DVec2::new(0.02, 0.0)).length() < 1e-15,
            "{}",
            f.duvdx
        );
        assert!((f.duvdy - DVec2::new(0.0, 0.08 / 3.0)).length() < 1e-15);
    }

    #[test]
    fn an_oblique_footprint_stretches_by_one_over_the_cosine() {
        // 60 degrees from the normal: a sideways step of the ray's origin spreads 2x
        // along the plane in the tilt's direction.
        let dir = DVec3::new(3f64.sqrt() / 2.0, -0.5, 0.0);
        let ray = Ray::new(-dir, dir);
        let across = DVec3::new(0.5, 3f64.sqrt() / 2.0, 0.0) * 0.1; // perpendicular to dir
        let diff = RayDifferential {
            origin_dx: across,
            ..Default::default()
        };
        let f = diff.at_hit(&ray, &plane_hit(1.0)).unwrap();
        assert!(f.dpdx.y.abs() < 1e-15, "in the plane");
        assert!((f.dpdx.length() - 0.2).abs() < 1e-15, "{}", f.dpdx);
        // Grazing: no footprint.
        let graze = Ray::new(DVec3::new(-1.0, 0.0, 0.0), DVec3::X);
        assert!(diff.at_hit(&graze, &plane_hit(1.0)).is_none());
    }
}
