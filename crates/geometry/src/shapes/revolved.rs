//! Surfaces of revolution about local +y: the finite cylinder and the finite cone.
//!
//! Both are the frustum `x^2 + z^2 = (r0 + k y)^2`, `0 <= y <= h`, `k = (r1 - r0) / h`,
//! with optional flat end caps and an optional angular range; a cylinder is the case
//! `r0 = r1`. One implementation serves both so their numerics cannot drift apart.

use glam::{DVec2, DVec3};

use super::{ThetaRange, azimuth, rebase, reprojected_error};
use crate::error::{non_negative, positive};
use crate::numeric::solve_quadratic;
use crate::{Aabb, BasicHit, GeometryError, Hit, Part, Parts, Ray, Shape, SurfacePoint};

/// Which flat end caps close a cylinder or cone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Caps {
    /// Open at both ends.
    None,
    /// Only the disc at `y = 0`.
    Bottom,
    /// Only the disc at `y = height`.
    Top,
    /// Both discs (the default).
    #[default]
    Both,
}

impl Caps {
    fn bottom(self) -> bool {
        matches!(self, Caps::Bottom | Caps::Both)
    }
    fn top(self) -> bool {
        matches!(self, Caps::Top | Caps::Both)
    }
}

/// The shared frustum.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Frustum {
    r0: f64,
    r1: f64,
    height: f64,
    /// Slope dr/dy.
    k: f64,
    caps: Caps,
    theta: ThetaRange,
}

impl Frustum {
    fn new(r0: f64, r1: f64, height: f64) -> Self {
        Self {
            r0,
            r1,
            height,
            k: (r1 - r0) / height,
            caps: Caps::Both,
            theta: ThetaRange::FULL,
        }
    }

    #[inline]
    fn radius_at(&self, y: f64) -> f64 {
        // Interpolate from the nearer end so both end radii are reproduced exactly.
        if y <= 0.5 * self.height {
            self.r0 + self.k * y
        } else {
            self.r1 - self.k * (self.height - y)
        }
    }

    fn scale(&self) -> f64 {
        self.r0.max(self.r1).max(self.height)
    }

    fn has_cap(&self, part: Part) -> bool {
        match part {
            Part::BottomCap => self.caps.bottom() && self.r0 > 0.0,
            Part::TopCap => self.caps.top() && self.r1 > 0.0,
            Part::Body => true,
            Part::Face(_) | Part::Patch(_) | Part::Sphere(_) => false,
        }
    }

    fn bounds(&self) -> Aabb {
        let r = self.r0.max(self.r1);
        Aabb::new(DVec3::new(-r, 0.0, -r), DVec3::new(r, self.height, r))
    }

    fn in_theta(&self, p: DVec3) -> bool {
        self.theta.is_full() || self.theta.u_of(azimuth(p)).is_some()
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        let mut best: Option<BasicHit> = None;
        let mut accept = |t: f64, p: DVec3, part: Part| {
            if t > 0.0 && t < t_max && best.is_none_or(|b| t < b.t) {
                best = Some(BasicHit {
                    t,
                    p,
                    part,
                    uv: None,
                });
            }
        };
        let d = ray.dir;
        // Body.
        let centre = DVec3::new(0.0, 0.5 * self.height, 0.0);
        let (t_c, o) = rebase(ray, centre, self.scale());
        let k = self.k;
        let rr = self.r0 + k * o.y;
        let a = d.x * d.x + d.z * d.z - k * k * d.y * d.y;
        let half_b = o.x * d.x + o.z * d.z - k * rr * d.y;
        let c = o.x * o.x + o.z * o.z - rr * rr;
        if let Some((t0, t1)) = solve_quadratic(a, half_b, c) {
            for t in [t_c + t0, t_c + t1] {
                if !(t > 0.0 && t < t_max) {
                    continue;
                }
                let p = ray.at(t);
                if (0.0..=self.height).contains(&p.y) && self.in_theta(p) {
                    accept(t, p, Part::Body);
                    break; // t0 <= t1: the first valid root is the nearer one
                }
            }
        }
        // Caps.
        if d.y != 0.0 {
            for (part, y, r) in [
                (Part::BottomCap, 0.0, self.r0),
                (Part::TopCap, self.height, self.r1),
            ] {
                if !self.has_cap(part) {
                    continue;
                }
                let t = (y - ray.origin.y) / d.y;
                let mut p = ray.at(t);
                p.y = y;
                if p.x * p.x + p.z * p.z <= r * r && self.in_theta(p) {
                    accept(t, p, part);
                }
            }
        }
        best
    }

    fn eval(&self, part: Part, uv: DVec2) -> SurfacePoint {
        let theta = self.theta.theta_at(uv.x);
        let span = self.theta.span();
        let (st, ct) = theta.sin_cos();
        let radial = DVec3::new(st, 0.0, ct);
        let along = DVec3::new(ct, 0.0, -st); // d(radial)/d(theta)
        match part {
            // Faces do not exist here (`has_cap` refuses them); treat as the body.
            Part::Body | Part::Face(_) | Part::Patch(_) | Part::Sphere(_) => {
                let h = self.height;
                let r = self.radius_at(uv.y * h);
                SurfacePoint {
                    p: r * radial + DVec3::new(0.0, uv.y * h, 0.0),
                    dpdu: span * r * along,
                    dpdv: DVec3::new(self.k * h * st, h, self.k * h * ct),
                    n: DVec3::new(st, -self.k, ct).normalize(),
                }
            }
            Part::BottomCap => SurfacePoint {
                p: uv.y * self.r0 * radial,
                dpdu: span * uv.y * self.r0 * along,
                dpdv: self.r0 * radial,
                n: DVec3::NEG_Y,
            },
            Part::TopCap => SurfacePoint {
                p: (1.0 - uv.y) * self.r1 * radial + DVec3::new(0.0, self.height, 0.0),
                dpdu: span * (1.0 - uv.y) * self.r1 * along,
                dpdv: -self.r1 * radial,
                n: DVec3::Y,
            },
        }
    }

    fn hit_record(&self, basic: &BasicHit) -> Hit {
        let mut p = basic.p;
        let rho = p.x.hypot(p.z);
        let uv = match basic.part {
            Part::Body | Part::Face(_) | Part::Patch(_) | Part::Sphere(_) => {
                p.y = p.y.clamp(0.0, self.height);
                let r = self.radius_at(p.y);
                if rho > 0.0 {
                    p.x *= r / rho;
                    p.z *= r / rho;
                }
                DVec2::new(self.theta.u_clamped(azimuth(p)), p.y / self.height)
            }
            Part::BottomCap => {
                DVec2::new(self.theta.u_clamped(azimuth(p)), (rho / self.r0).min(1.0))
            }
            Part::TopCap => DVec2::new(
                self.theta.u_clamped(azimuth(p)),
                1.0 - (rho / self.r1).min(1.0),
            ),
        };
        let s = SurfacePoint {
            p,
            ..self.eval(basic.part, uv)
        };
        Hit::on_surface(
            basic.t,
            basic.part,
            uv,
            s,
            reprojected_error(p, self.scale()),
        )
    }

    fn is_closed(&self) -> bool {
        self.theta.is_full()
            && (self.r0 == 0.0 || self.caps.bottom())
            && (self.r1 == 0.0 || self.caps.top())
    }
}

macro_rules! frustum_shape {
    ($ty:ident) => {
        impl $ty {
            /// The same shape with end caps `caps`.
            pub fn with_caps(mut self, caps: Caps) -> Self {
                self.0.caps = caps;
                self
            }

            /// The same shape keeping only the azimuths in `theta`.
            pub fn with_theta(mut self, theta: ThetaRange) -> Self {
                self.0.theta = theta;
                self
            }

            /// Height along local +y.
            pub fn height(&self) -> f64 {
                self.0.height
            }

            /// End caps.
            pub fn caps(&self) -> Caps {
                self.0.caps
            }

            /// Angular range kept.
            pub fn theta(&self) -> ThetaRange {
                self.0.theta
            }
        }

        impl Shape for $ty {
            fn bounds(&self) -> Aabb {
                self.0.bounds()
            }
            fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
                self.0.basic_intersect(ray, t_max)
            }
            fn hit_record(&self, _ray: &Ray, basic: &BasicHit) -> Hit {
                self.0.hit_record(basic)
            }
            fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
                self.0.has_cap(part).then(|| self.0.eval(part, uv))
            }
            fn parts(&self) -> Parts {
                Parts {
                    body: true,
                    bottom_cap: self.0.has_cap(Part::BottomCap),
                    top_cap: self.0.has_cap(Part::TopCap),
                    ..Parts::default()
                }
            }
            fn is_closed(&self) -> bool {
                self.0.is_closed()
            }
        }
    };
}

/// A finite cylinder of radius `r` from `y = 0` to `y = height` about local +y, with
/// optional end caps and angular range.
///
/// Implicit form `x^2 + z^2 = r^2`, `0 <= y <= height`. Body:
/// `P(u, v) = (r sin(theta), v height, r cos(theta))`,
/// `theta = theta_min + u (theta_max - theta_min)`; `P_u x P_v` points away from the axis.
/// The paper's cylinder has `x = R cos(theta_p)`, `z = R sin(theta_p)` in a world that
/// reads as left-handed with the eye on -z (as POV-Ray's); mirrored into ours (`z -> -z`)
/// that is `theta = theta_p + pi/2`, so its half `-pi <= theta_p <= 0`, the half facing
/// its eye, is `ThetaRange::new(-PI / 2.0, PI / 2.0)` here: the half facing a camera on +z,
/// with `theta` increasing from left (-x) to right (+x) as the paper's does.
///
/// Caps are discs (sectors, with an angular range): bottom cap
/// `P(u, v) = v r (sin(theta), 0, cos(theta))` facing -y (v = 0 at the centre, 1 at the
/// rim); top cap `P(u, v) = (1 - v) r (sin(theta), 0, cos(theta)) + (0, height, 0)`
/// facing +y (v = 0 at the rim). Both have `P_u x P_v` outward.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder(Frustum);

impl Cylinder {
    /// A capped cylinder of radius `radius` and height `height`, both positive and finite.
    pub fn new(radius: f64, height: f64) -> Result<Self, GeometryError> {
        let r = positive("radius", radius)?;
        let h = positive("height", height)?;
        Ok(Self(Frustum::new(r, r, h)))
    }

    /// Radius.
    pub fn radius(&self) -> f64 {
        self.0.r0
    }
}
frustum_shape!(Cylinder);

/// A finite cone (or frustum) about local +y: radius `r0` at `y = 0` narrowing (or
/// widening) linearly to `r1` at `y = height`, with optional end caps and angular range.
///
/// Implicit form `x^2 + z^2 = (r0 + k y)^2`, `k = (r1 - r0) / height`, `0 <= y <= height`.
/// Body: `P(u, v) = (r(v) sin(theta), v height, r(v) cos(theta))`, `r(v) = r0 + k v height`;
/// `P_u x P_v` is outward, along `(sin(theta), -k, cos(theta))`. At an apex (`r0` or `r1`
/// zero) `P_u` vanishes and the normal keeps that analytic direction. Caps as for
/// [`Cylinder`], with radii `r0` and `r1`; a cap of zero radius does not exist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone(Frustum);

impl Cone {
    /// A capped cone with base radius `r0`, top radius `r1` (both non-negative, not both
    /// zero) and height `height` (positive).
    pub fn new(r0: f64, r1: f64, height: f64) -> Result<Self, GeometryError> {
        let r0 = non_negative("base radius", r0)?;
        let r1 = non_negative("top radius", r1)?;
        positive("larger radius", r0.max(r1))?;
        let h = positive("height", height)?;
        Ok(Self(Frustum::new(r0, r1, h)))
    }

    /// Radius at `y = 0`.
    pub fn base_radius(&self) -> f64 {
        self.0.r0
    }

    /// Radius at `y = height`.
    pub fn top_radius(&self) -> f64 {
        self.0.r1
    }
}
frustum_shape!(Cone);
