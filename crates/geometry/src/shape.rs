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
    /// vertex normals interpolates them), unit length and still to be turned to the
    /// geometric normal's side; `None` means the shading normal is [`SurfacePoint::n`].
    /// Renderers that evaluate surfaces directly (the visible-priority renderer) use it so
    /// that they shade what a ray's [`Shape::hit_record`] would.
    fn shading_normal(&self, _part: Part, _uv: DVec2) -> Option<DVec3> {
        None
    }

    /// `(dn/du, dn/dv)`, the derivatives of the shading normal at `(part, uv)`: how the
    /// surface turns, which widens the footprint of a ray it mirrors or refracts. The
    /// default takes differences of the normal a step of `1e-4` into the part's domain
    /// (forward, or backward at its far edge); where the surface has no point, zero.
    fn normal_derivatives(&self, part: Part, uv: DVec2) -> (DVec3, DVec3) {
        const STEP: f64 = 1e-4;
        let normal = |uv: DVec2| {
            self.shading_normal(part, uv)
                .or_else(|| self.surface(part, uv).map(|s| s.n))
        };
        let Some(here) = normal(uv) else {
            return (DVec3::ZERO, DVec3::ZERO);
        };
        let inside = |q: DVec2| {
            q.min_element() >= 0.0
                && if part.is_triangle() {
                    q.x + q.y <= 1.0
                } else {
                    q.max_element() <= 1.0
                }
        };
        let along = |step: DVec2| {
            let (ahead, behind) = (uv + step, uv - step);
            let ahead = inside(ahead).then(|| normal(ahead)).flatten();
            match ahead {
                Some(n) => (n - here) / STEP,
                None => normal(behind).map_or(DVec3::ZERO, |n| (here - n) / STEP),
            }
        };
        (along(DVec2::new(STEP, 0.0)), along(DVec2::new(0.0, STEP)))
    }

    /// `true` when part `part` is the affine image of its `(u, v)` domain (a finite
    /// plane's rectangle: flat, with `P(u, v)` linear in `u` and `v`), so that each ray
    /// meets it at most once and a renderer that subdivides surfaces may cut it along
    /// the pixels' own footprints instead. `false`, the default, promises nothing.
    fn is_affine(&self, _part: Part) -> bool {
        false
    }

    /// The parts the shape is made of: what a renderer that subdivides surfaces (rather
    /// than tracing rays) walks over, and what an exporter tessellates.
    fn parts(&self) -> Parts;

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

    /// Whether [`basic_intersect_packet`](Shape::basic_intersect_packet) and
    /// [`occluded_packet`](Shape::occluded_packet) share work between coherent rays, so
    /// that a caller holding such rays gains by handing them over together (height
    /// fields do); `false` (the default) when they test each ray alone.
    fn gains_from_packets(&self) -> bool {
        false
    }

    /// The nearest intersections of many rays: `hits[k]` becomes what
    /// [`basic_intersect`](Shape::basic_intersect) gives `rays[k]` up to `t_max[k]`, bit
    /// for bit. Shapes that share work between coherent rays (a camera's, or a pixel's
    /// samples) walk them together; the default tests each ray alone.
    ///
    /// # Panics
    /// When the three slices differ in length.
    fn basic_intersect_packet(&self, rays: &[Ray], t_max: &[f64], hits: &mut [Option<BasicHit>]) {
        hits_one_by_one(self, rays, t_max, hits);
    }

    /// Whether anything blocks each ray before its distance: `blocked[k]` becomes what
    /// [`occluded`](Shape::occluded) gives `rays[k]` up to `t_max[k]`, as
    /// [`basic_intersect_packet`](Shape::basic_intersect_packet) does for hits.
    ///
    /// # Panics
    /// When the three slices differ in length.
    fn occluded_packet(&self, rays: &[Ray], t_max: &[f64], blocked: &mut [bool]) {
        blocked_one_by_one(self, rays, t_max, blocked);
    }
}

/// [`Shape::basic_intersect_packet`] ray by ray.
pub(crate) fn hits_one_by_one<S: Shape + ?Sized>(
    shape: &S,
    rays: &[Ray],
    t_max: &[f64],
    hits: &mut [Option<BasicHit>],
) {
    assert_eq!(rays.len(), t_max.len(), "a t_max for each ray");
    assert_eq!(rays.len(), hits.len(), "a hit for each ray");
    for ((hit, ray), &t) in hits.iter_mut().zip(rays).zip(t_max) {
        *hit = shape.basic_intersect(ray, t);
    }
}

/// [`Shape::occluded_packet`] ray by ray.
pub(crate) fn blocked_one_by_one<S: Shape + ?Sized>(
    shape: &S,
    rays: &[Ray],
    t_max: &[f64],
    blocked: &mut [bool],
) {
    assert_eq!(rays.len(), t_max.len(), "a t_max for each ray");
    assert_eq!(rays.len(), blocked.len(), "an answer for each ray");
    for ((b, ray), &t) in blocked.iter_mut().zip(rays).zip(t_max) {
        *b = shape.occluded(ray, t);
    }
}

/// The parts a shape is made of, in the order renderers that subdivide surfaces walk
/// them: the body, the bottom and top caps, then faces `0..faces`, then patches
/// `0..patches`. A part is listed exactly when [`Shape::surface`] evaluates it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Parts {
    /// Whether there is a [`Part::Body`].
    pub body: bool,
    /// Whether there is a [`Part::BottomCap`].
    pub bottom_cap: bool,
    /// Whether there is a [`Part::TopCap`].
    pub top_cap: bool,
    /// Number of mesh triangles ([`Part::Face`]).
    pub faces: u32,
    /// Number of Bezier patches ([`Part::Patch`]).
    pub patches: u32,
    /// Number of spheres of a set ([`Part::Sphere`]).
    pub spheres: u32,
}

impl Parts {
    /// A shape that is one surface ([`Part::Body`] only).
    pub const BODY: Parts = Parts {
        body: true,
        bottom_cap: false,
        top_cap: false,
        faces: 0,
        patches: 0,
        spheres: 0,
    };

    /// Every part, in walking order.
    pub fn iter(&self) -> impl Iterator<Item = Part> + '_ {
        let surfaces = [
            (self.body, Part::Body),
            (self.bottom_cap, Part::BottomCap),
            (self.top_cap, Part::TopCap),
        ];
        surfaces
            .into_iter()
            .filter_map(|(present, part)| present.then_some(part))
            .chain((0..self.faces).map(Part::Face))
            .chain((0..self.patches).map(Part::Patch))
            .chain((0..self.spheres).map(Part::Sphere))
    }

    /// How many parts there are.
    pub fn count(&self) -> u64 {
        u64::from(self.body)
            + u64::from(self.bottom_cap)
            + u64::from(self.top_cap)
            + u64::from(self.faces)
            + u64::from(self.patches)
            + u64::from(self.spheres)
    }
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
            fn normal_derivatives(&self, part: Part, uv: DVec2) -> (DVec3, DVec3) {
                (**self).normal_derivatives(part, uv)
            }
            fn is_affine(&self, part: Part) -> bool {
                (**self).is_affine(part)
            }
            fn parts(&self) -> Parts {
                (**self).parts()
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
            fn gains_from_packets(&self) -> bool {
                (**self).gains_from_packets()
            }
            fn basic_intersect_packet(
                &self,
                rays: &[Ray],
                t_max: &[f64],
                hits: &mut [Option<BasicHit>],
            ) {
                (**self).basic_intersect_packet(rays, t_max, hits)
            }
            fn occluded_packet(&self, rays: &[Ray], t_max: &[f64], blocked: &mut [bool]) {
                (**self).occluded_packet(rays, t_max, blocked)
            }
        }
    };
}

forward_shape!(Box);
forward_shape!(std::sync::Arc);
