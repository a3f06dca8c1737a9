//! The sphere.

use std::f64::consts::PI;

use glam::{DVec2, DVec3};

use super::{ThetaRange, azimuth, rebase, reprojected_error};
use crate::error::positive;
use crate::numeric::solve_quadratic;
use crate::{Aabb, BasicHit, GeometryError, Hit, Part, Parts, Ray, Shape, SurfacePoint};

/// A sphere of radius `r` centred on the origin, optionally cut to an angular range.
///
/// Implicit form `x^2 + y^2 + z^2 = r^2`. With `theta` the azimuth about +y (from +z
/// toward +x) and `phi` the latitude in `[-pi/2, pi/2]`:
///
/// `P(u, v) = r (sin(theta) cos(phi), sin(phi), cos(theta) cos(phi))`,
/// `theta = theta_min + u (theta_max - theta_min)`, `phi = -pi/2 + v pi`,
///
/// so `v = 0` is the south pole (-y), `v = 1` the north pole (+y), and `P_u x P_v` points
/// outward. This is the paper's sphere (which has its poles on z) turned so its poles lie
/// on y: paper `(x, y, z)` is our `(z, x, y)`, and the paper's `theta`, `phi` are ours.
/// At the poles `P_u` vanishes; the normal there is still `P / r`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    radius: f64,
    theta: ThetaRange,
}

impl Sphere {
    /// A full sphere of radius `radius` (positive, finite).
    pub fn new(radius: f64) -> Result<Self, GeometryError> {
        Ok(Self {
            radius: positive("radius", radius)?,
            theta: ThetaRange::FULL,
        })
    }

    /// The same sphere keeping only the azimuths in `theta`.
    pub fn with_theta(mut self, theta: ThetaRange) -> Self {
        self.theta = theta;
        self
    }

    /// Radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Angular range kept.
    pub fn theta(&self) -> ThetaRange {
        self.theta
    }

    fn eval(&self, uv: DVec2) -> SurfacePoint {
        let r = self.radius;
        let theta = self.theta.theta_at(uv.x);
        let phi = -0.5 * PI + uv.y * PI;
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = phi.sin_cos();
        let p = r * DVec3::new(st * cp, sp, ct * cp);
        SurfacePoint {
            p,
            dpdu: self.theta.span() * r * DVec3::new(ct * cp, 0.0, -st * cp),
            dpdv: PI * r * DVec3::new(-st * sp, cp, -ct * sp),
            n: DVec3::new(st * cp, sp, ct * cp),
        }
    }
}

impl Shape for Sphere {
    fn bounds(&self) -> Aabb {
        Aabb::new(DVec3::splat(-self.radius), DVec3::splat(self.radius))
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        let d = ray.dir;
        let r = self.radius;
        let (t_c, o) = rebase(ray, DVec3::ZERO, r);
        let ol = o.length();
        // |o|^2 - r^2 factored, so an origin on the surface gives c near zero accurately.
        let (a, half_b, c) = (d.length_squared(), o.dot(d), (ol - r) * (ol + r));
        let (t0, t1) = solve_quadratic(a, half_b, c)?;
        for t in [t_c + t0, t_c + t1] {
            if t > 0.0 && t < t_max {
                let p = ray.at(t);
                if self.theta.is_full() || self.theta.u_of(azimuth(p)).is_some() {
                    return Some(BasicHit {
                        t,
                        p,
                        part: Part::Body,
                        uv: None,
                    });
                }
            }
        }
        None
    }

    fn hit_record(&self, _ray: &Ray, basic: &BasicHit) -> Hit {
        let r = self.radius;
        let len = basic.p.length();
        let p = if len > 0.0 {
            basic.p * (r / len)
        } else {
            DVec3::new(0.0, 0.0, r)
        };
        let theta = azimuth(p);
        let phi = p.y.atan2(p.x.hypot(p.z));
        let uv = DVec2::new(self.theta.u_clamped(theta), (phi + 0.5 * PI) / PI);
        // The point itself (not P(uv), which re-rounds) and the normal P / r.
        let s = SurfacePoint {
            p,
            n: p / r,
            ..self.eval(uv)
        };
        Hit::on_surface(basic.t, Part::Body, uv, s, reprojected_error(p, r))
    }

    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
        (part == Part::Body).then(|| self.eval(uv))
    }

    fn parts(&self) -> Parts {
        Parts::BODY
    }

    fn is_closed(&self) -> bool {
        self.theta.is_full()
    }
}
