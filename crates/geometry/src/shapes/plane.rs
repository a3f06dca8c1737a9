//! The plane, infinite or a finite rectangle.

use glam::{DVec2, DVec3};

use crate::error::positive;
use crate::{Aabb, BasicHit, GeometryError, Hit, Part, Parts, Ray, Shape, SurfacePoint};

/// The plane `y = 0` with outward normal +y, infinite or cut to a rectangle.
///
/// Infinite: `P(u, v) = (u, 0, -v)`, so `(u, v)` are world-scale coordinates, `u` along +x
/// and `v` along -z. Finite, with half extents `a` (along x) and `b` (along z):
/// `P(u, v) = (a (2u - 1), 0, b (1 - 2v))` over `[0, 1]^2`. In both, `P_u x P_v = +y`:
/// seen from above with -z at the top, `u` runs right and `v` up, like an image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    half: Option<DVec2>,
}

impl Plane {
    /// The infinite plane.
    pub fn infinite() -> Self {
        Self { half: None }
    }

    /// The rectangle `[-a, a] x {0} x [-b, b]` (half extents positive, finite).
    pub fn rectangle(a: f64, b: f64) -> Result<Self, GeometryError> {
        Ok(Self {
            half: Some(DVec2::new(
                positive("half width", a)?,
                positive("half depth", b)?,
            )),
        })
    }

    /// Half extents, or `None` when infinite.
    pub fn half_extents(&self) -> Option<DVec2> {
        self.half
    }

    fn eval(&self, uv: DVec2) -> SurfacePoint {
        let (p, dpdu, dpdv) = match self.half {
            None => (DVec3::new(uv.x, 0.0, -uv.y), DVec3::X, DVec3::NEG_Z),
            Some(h) => (
                DVec3::new(h.x * (2.0 * uv.x - 1.0), 0.0, h.y * (1.0 - 2.0 * uv.y)),
                DVec3::new(2.0 * h.x, 0.0, 0.0),
                DVec3::new(0.0, 0.0, -2.0 * h.y),
            ),
        };
        SurfacePoint {
            p,
            dpdu,
            dpdv,
            n: DVec3::Y,
        }
    }
}

impl Shape for Plane {
    fn bounds(&self) -> Aabb {
        match self.half {
            None => Aabb::infinite(),
            Some(h) => Aabb::new(DVec3::new(-h.x, 0.0, -h.y), DVec3::new(h.x, 0.0, h.y)),
        }
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        if ray.dir.y == 0.0 {
            return None;
        }
        let t = -ray.origin.y / ray.dir.y;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        let mut p = ray.at(t);
        p.y = 0.0;
        if let Some(h) = self.half
            && (p.x.abs() > h.x || p.z.abs() > h.y)
        {
            return None;
        }
        Some(BasicHit {
            t,
            p,
            part: Part::Body,
            uv: None,
        })
    }

    fn hit_record(&self, _ray: &Ray, basic: &BasicHit) -> Hit {
        let p = basic.p;
        let uv = match self.half {
            None => DVec2::new(p.x, -p.z),
            Some(h) => DVec2::new(0.5 * (p.x / h.x + 1.0), 0.5 * (1.0 - p.z / h.y)),
        };
        let s = SurfacePoint { p, ..self.eval(uv) };
        // y is exact; the bound covers the other components' rounding.
        let p_error = crate::gamma(4) * crate::numeric::max_abs(p);
        Hit::on_surface(basic.t, Part::Body, uv, s, p_error)
    }

    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
        (part == Part::Body).then(|| self.eval(uv))
    }

    fn is_affine(&self, part: Part) -> bool {
        part == Part::Body
    }

    fn parts(&self) -> Parts {
        Parts::BODY
    }

    fn is_closed(&self) -> bool {
        false
    }
}
