//! The hit record and surface samples.

use glam::{DVec2, DVec3};

use crate::{HitDifferentials, Ray};

/// Which piece of a shape a point belongs to.
///
/// A cylinder or cone with end caps is three surfaces, each with its own `(u, v)`
/// parameterisation; `Part` says which one a [`Hit`] or [`SurfacePoint`] refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// The curved body (or the whole surface of a sphere or plane).
    Body,
    /// The end cap at local `y = 0`, facing local -y.
    BottomCap,
    /// The end cap at local `y = height`, facing local +y.
    TopCap,
    /// Triangle `i` of a mesh, parameterised by barycentric coordinates:
    /// `P(u, v) = p0 + u (p1 - p0) + v (p2 - p0)` over `u, v >= 0`, `u + v <= 1`.
    Face(u32),
    /// Patch `i` of a surface made of several Bezier patches, over its own `[0, 1]^2`.
    Patch(u32),
    /// Sphere `i` of a [`crate::SphereSet`], parameterised as a [`crate::Sphere`]'s body.
    Sphere(u32),
}

impl Part {
    /// `true` when the part's `(u, v)` domain is the triangle `u, v >= 0`, `u + v <= 1`
    /// rather than the unit square.
    pub fn is_triangle(self) -> bool {
        matches!(self, Part::Face(_))
    }
}

/// A point of a parametric surface with its first derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// `P(u, v)`.
    pub p: DVec3,
    /// `dP/du`.
    pub dpdu: DVec3,
    /// `dP/dv`.
    pub dpdv: DVec3,
    /// Unit outward normal. Parallel to `dpdu x dpdv` wherever that is non-zero, and still
    /// defined (from the implicit equation) where the parameterisation degenerates, as at
    /// a sphere's poles or a cone's apex.
    pub n: DVec3,
}

/// Everything known about a ray-surface intersection.
///
/// This is all texture and bump mapping need: `(u, v)` and `P_u`, `P_v`, `N` at the hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit, in units of the ray's direction.
    pub t: f64,
    /// Hit point, re-projected onto the surface.
    pub p: DVec3,
    /// Conservative bound on the distance between `p` and the true surface, measured along
    /// any axis (absolute, world units). Drives [`Hit::spawn_ray`].
    pub p_error: f64,
    /// Unit outward geometric normal (not flipped toward the ray).
    pub ng: DVec3,
    /// Unit shading normal; equal to `ng` unless a bump map has perturbed it.
    pub ns: DVec3,
    /// Surface parameters of the hit, as documented by the shape.
    pub uv: DVec2,
    /// `dP/du` at the hit.
    pub dpdu: DVec3,
    /// `dP/dv` at the hit.
    pub dpdv: DVec3,
    /// Which surface of the shape was hit.
    pub part: Part,
    /// Index of the object in its scene; shapes report 0 and the scene fills it in.
    pub object_id: u32,
    /// The pixel's footprint here, when the ray carried differentials
    /// ([`crate::RayDifferential::at_hit`]); `None` asks textures for point lookups.
    /// Shapes report `None`: the renderer that knows the pixel fills it in.
    pub differentials: Option<HitDifferentials>,
}

/// How many error bounds the origin of a secondary ray is moved off its surface.
const SPAWN_SAFETY: f64 = 4.0;

impl Hit {
    /// The record of a hit at ray parameter `t` on `part`, at the surface point `s`
    /// (whose `p` is the re-projected hit point and `n` the outward normal), with surface
    /// parameters `uv` and position error bound `p_error`. The shading normal starts equal
    /// to the geometric one; `object_id` is 0 until a scene sets it.
    pub fn on_surface(t: f64, part: Part, uv: DVec2, s: SurfacePoint, p_error: f64) -> Hit {
        Hit {
            t,
            p: s.p,
            p_error,
            ng: s.n,
            ns: s.n,
            uv,
            dpdu: s.dpdu,
            dpdv: s.dpdv,
            part,
            object_id: 0,
            differentials: None,
        }
    }

    /// `true` when `dir` leaves the surface on the side the outward normal points to.
    #[inline]
    pub fn is_outside(&self, dir: DVec3) -> bool {
        dir.dot(self.ng) > 0.0
    }

    /// Origin for a secondary ray toward `dir`: the hit point moved off the surface, along
    /// the geometric normal, by a few error bounds, on the side `dir` points to.
    #[inline]
    pub fn spawn_origin(&self, dir: DVec3) -> DVec3 {
        let offset = SPAWN_SAFETY * self.p_error;
        if self.is_outside(dir) {
            self.p + offset * self.ng
        } else {
            self.p - offset * self.ng
        }
    }

    /// A secondary ray (shadow, reflection, refraction) leaving the hit along `dir` that
    /// cannot re-hit this surface at its own origin.
    #[inline]
    pub fn spawn_ray(&self, dir: DVec3) -> Ray {
        Ray::new(self.spawn_origin(dir), dir)
    }

    /// A secondary ray from the hit toward the point `target`; the target is at `t = 1`.
    #[inline]
    pub fn spawn_ray_to(&self, target: DVec3) -> Ray {
        let origin = self.spawn_origin(target - self.p);
        Ray::new(origin, target - origin)
    }
}
