//! A shape placed in the world by an affine transform.

use glam::{DVec2, DVec3};

use crate::{Aabb, BasicHit, Hit, Part, Parts, Ray, Shape, SurfacePoint, Transform};

/// Shape `S`, defined in its own object space, placed in the world by
/// `world_from_object`.
///
/// Rays are carried into object space (directions not renormalised, so `t` is shared),
/// hit records back out: points and derivatives by the transform, normals by its inverse
/// transpose. `(u, v)` are the inner shape's. A mirroring transform (negative determinant)
/// keeps the normal outward but makes `P_u x P_v` point inward.
#[derive(Clone, Debug)]
pub struct Transformed<S> {
    shape: S,
    /// The placement, which also holds its inverse: rays are carried into object space by
    /// [`Transform::inverse_ray`], so one transform (272 bytes) is stored rather than it
    /// and its inverse (a ray at 10,000 placed spheres meets most of them once, and each
    /// test's loads then come from half as much memory).
    world_from_object: Transform,
}

impl<S: Shape> Transformed<S> {
    /// Places `shape` by `world_from_object`.
    pub fn new(shape: S, world_from_object: Transform) -> Self {
        Self {
            shape,
            world_from_object,
        }
    }

    /// The inner shape.
    pub fn inner(&self) -> &S {
        &self.shape
    }

    /// The placement.
    pub fn world_from_object(&self) -> &Transform {
        &self.world_from_object
    }
}

/// Rays carried into object space at a time by the packet queries.
const BATCH: usize = 16;

impl<S: Shape> Transformed<S> {
    /// Calls `query(local, t_max, first)` for `rays` in batches of [`BATCH`], each batch
    /// carried into object space as the single-ray queries carry a ray; `first` is the
    /// batch's first index in `rays`.
    fn in_object_space(
        &self,
        rays: &[Ray],
        t_max: &[f64],
        mut query: impl FnMut(&[Ray], &[f64], usize),
    ) {
        assert_eq!(rays.len(), t_max.len(), "a t_max for each ray");
        let Some(&first) = rays.first() else {
            return;
        };
        let mut local = [first; BATCH];
        for (b, (batch, t)) in rays.chunks(BATCH).zip(t_max.chunks(BATCH)).enumerate() {
            for (l, ray) in local.iter_mut().zip(batch) {
                *l = self.world_from_object.inverse_ray(ray);
            }
            query(&local[..batch.len()], t, b * BATCH);
        }
    }
}

impl<S: Shape> Shape for Transformed<S> {
    fn bounds(&self) -> Aabb {
        self.world_from_object.bounds(&self.shape.bounds())
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        self.shape
            .basic_intersect(&self.world_from_object.inverse_ray(ray), t_max)
    }

    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        self.shape
            .occluded(&self.world_from_object.inverse_ray(ray), t_max)
    }

    fn gains_from_packets(&self) -> bool {
        self.shape.gains_from_packets()
    }

    fn basic_intersect_packet(&self, rays: &[Ray], t_max: &[f64], hits: &mut [Option<BasicHit>]) {
        assert_eq!(rays.len(), hits.len(), "a hit for each ray");
        self.in_object_space(rays, t_max, |local, t, first| {
            let hits = &mut hits[first..first + local.len()];
            self.shape.basic_intersect_packet(local, t, hits);
        });
    }

    fn occluded_packet(&self, rays: &[Ray], t_max: &[f64], blocked: &mut [bool]) {
        assert_eq!(rays.len(), blocked.len(), "an answer for each ray");
        self.in_object_space(rays, t_max, |local, t, first| {
            let blocked = &mut blocked[first..first + local.len()];
            self.shape.occluded_packet(local, t, blocked);
        });
    }

    fn hit_record(&self, ray: &Ray, basic: &BasicHit) -> Hit {
        let local = self
            .shape
            .hit_record(&self.world_from_object.inverse_ray(ray), basic);
        let m = &self.world_from_object;
        Hit {
            t: local.t,
            p: m.point(local.p),
            p_error: m.point_error(local.p, local.p_error),
            ng: m.normal(local.ng),
            ns: m.normal(local.ns),
            uv: local.uv,
            dpdu: m.vector(local.dpdu),
            dpdv: m.vector(local.dpdv),
            part: local.part,
            object_id: local.object_id,
            differentials: None,
        }
    }

    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
        let s = self.shape.surface(part, uv)?;
        let m = &self.world_from_object;
        Some(SurfacePoint {
            p: m.point(s.p),
            dpdu: m.vector(s.dpdu),
            dpdv: m.vector(s.dpdv),
            n: m.normal(s.n),
        })
    }

    fn point(&self, part: Part, uv: DVec2) -> Option<DVec3> {
        Some(self.world_from_object.point(self.shape.point(part, uv)?))
    }

    fn shading_normal(&self, part: Part, uv: DVec2) -> Option<DVec3> {
        let n = self
            .world_from_object
            .normal(self.shape.shading_normal(part, uv)?);
        (n.length_squared() > 0.0).then(|| n.normalize())
    }

    fn is_affine(&self, part: Part) -> bool {
        // An affine map of an affine image is one.
        self.shape.is_affine(part)
    }

    fn parts(&self) -> Parts {
        self.shape.parts()
    }

    fn is_closed(&self) -> bool {
        self.shape.is_closed()
    }
}
