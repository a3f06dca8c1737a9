//! The shape interface.

use glam::{DVec2, DVec3};

use crate::{Aabb, Hit, Part, Ray, SurfacePoint};

/// The cheap half of an intersection: where along the ray and which part, without the
/// derivatives and parameters a full [`Hit`] needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BasicHit {
    /// Ray parameter of the hit, in units of the ray's direction.
    pub t: f64,
    /// Hit point in the shape's own space, before re-projection onto the surface.
    pub p: glam::DVec3,
    /// Which surface of the shape was hit.
    pub part: Part,
    /// The surface parameters of the hit, when the intersection test already solved for
    /// them (Newton on a patch, barycentrics on a triangle), so the full record need not
    /// solve again; `None` for shapes that recover them from the point.
    pub uv: Option<DVec2>,
}

/// A surface that rays can hit and that can be evaluated as `P(u, v)`.
///
/// Implementors provide [`Shape::basic_intersect`] (the nearest `t` in `(0, t_max)`) and
/// [`Shape::hit_record`] (the full record at that `t`), following pbrt-v4's split so
/// that shadow rays ([`Shape::occluded`]) never build records they discard.
pub trait Shape: Send + Sync + std::fmt::Debug {
    /// Bounds of the shape (possibly unbounded).
    fn bounds(&self) -> Aabb;

    /// The nearest intersection with `t` in the open interval `(0, t_max)`.
    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit>;

    /// Builds the full hit record for a `basic` hit found on `ray` by
    /// [`Shape::basic_intersect`].
    fn hit_record(&self, ray: &Ray, basic: &BasicHit) -> Hit;

    /// Evaluates part `part` of the surface at `(u, v)`; `None` when the shape has no such
    /// part (a cylinder without caps, a sphere's caps).
    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint>;

    /// Only the position of [`Shape::surface`] (the same bits), for callers that need no
    /// derivatives: shapes whose derivatives cost extra work skip it.
    fn point(&self, part: Part, uv: DVec2) -> Option<DVec3> {
        self.surface(part, uv).map(|s| s.p)
    }

    /// The shading normal at `(part, uv)` when it is not the geometric one (a mesh with
    /// vertex normals interpolates them), unit length but not yet turned to the
    /// geometric normal's side; `None` means the shading normal is [`SurfacePoint::n`].
    /// Renderers that evaluate surfaces directly (the visible-priority renderer) use it so
    /// that they shade what a ray's [`Shape::hit_record`] would.
    fn shading_normal(&self, _part: Part, _uv: DVec2) -> Option<DVec3> {
        None
    }

    /// `true` when the surface bounds a solid, so that every ray from inside leaves it
    /// exactly once.
    fn is_closed(&self) -> bool;

    /// The nearest intersection in `(0, t_max)`, with its full record.
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        self.basic_intersect(ray, t_max)
            .map(|b| self.hit_record(ray, &b))
    }

    /// `true` when anything blocks the ray in `(0, t_max)` (a shadow test).
    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        self.basic_intersect(ray, t_max).is_some()
    }
}

/// Every part of a shape, with whether its `(u, v)` domain is a triangle: what a renderer
/// that subdivides surfaces (rather than tracing rays) walks over.
pub fn parts_of(shape: &dyn Shape, limit: usize) -> Vec<Part> {
    let mut parts: Vec<Part> = [Part::Body, Part::BottomCap, Part::TopCap]
        .into_iter()
        .filter(|&p| shape.surface(p, DVec2::splat(0.5)).is_some())
        .collect();
    for kind in [Part::Face as fn(u32) -> Part, Part::Patch] {
        let mut i = 0u32;
        while (i as usize) < limit && shape.surface(kind(i), DVec2::splat(0.25)).is_some() {
            parts.push(kind(i));
            i += 1;
        }
    }
    parts
}

/// Shapes behind a pointer are shapes: every method forwards.
macro_rules! forward_shape {
    ($($ptr:ident)::+) => {
        impl<S: Shape + ?Sized> Shape for $($ptr)::+<S> {
            fn bounds(&self) -> Aabb {
                (**self).bounds()
            }
            fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
                (**self).basic_intersect(ray, t_max)
            }
            fn hit_record(&self, ray: &Ray, basic: &BasicHit) -> Hit {
                (**self).hit_record(ray, basic)
            }
            fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
                (**self).surface(part, uv)
            }
            fn point(&self, part: Part, uv: DVec2) -> Option<DVec3> {
                (**self).point(part, uv)
            }
            fn shading_normal(&self, part: Part, uv: DVec2) -> Option<DVec3> {
                (**self).shading_normal(part, uv)
            }
            fn is_closed(&self) -> bool {
                (**self).is_closed()
            }
            fn intersect(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
                (**self).intersect(ray, t_max)
            }
            fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
                (**self).occluded(ray, t_max)
            }
        }
    };
}

forward_shape!(Box);
forward_shape!(std::sync::Arc);
