//! Many spheres as one shape: a point set.

use glam::{DVec2, DVec3};

use super::{Sphere, Transformed};
use crate::{Aabb, BasicHit, Bvh, GeometryError, Hit, Part, Parts, Ray, Shape, SurfacePoint};
use crate::{Transform, error::positive};

/// Spheres a leaf of the set's BVH holds at most: leaves of eight make about one node of
/// 128 bytes for every 15 spheres (8.5 bytes a sphere), where leaves of one sphere
/// would make one for every three (43 bytes).
const LEAF: usize = 8;

/// A set of spheres, each a centre and a radius (a point cloud, a particle system), in
/// one shape with its own BVH.
///
/// Sphere `k` of the set is exactly the [`Sphere`] of its radius placed by
/// [`Transform::translate`] to its centre (as a scene's `shape = "sphere"` object is):
/// every query answers with that shape's arithmetic, so its hits are the same bits.
/// Each sphere takes 32 bytes and its share of the BVH about 12 more
/// ([`SphereSet::bytes`]). Hits name their sphere by [`Part::Sphere`], whose `(u, v)`
/// are the sphere's own.
///
/// ```
/// use texfrac_geometry::{DVec3, Ray, Shape, SphereSet};
///
/// let (set, order) = SphereSet::new(&[[0.0, 0.0, 0.0, 1.0], [3.0, 0.0, 0.0, 0.5]])?;
/// let hit = set.intersect(&Ray::new(DVec3::new(3.0, 0.0, 5.0), -DVec3::Z), f64::INFINITY);
/// let texfrac_geometry::Part::Sphere(k) = hit.unwrap().part else { unreachable!() };
/// assert_eq!(order[k as usize], 1, "the second sphere given");
/// # Ok::<(), texfrac_geometry::GeometryError>(())
/// ```
#[derive(Clone, Debug)]
pub struct SphereSet {
    /// Centre and radius `(x, y, z, r)` of each sphere, in the order of the BVH's leaves.
    spheres: Vec<[f64; 4]>,
    bvh: Bvh,
}

impl SphereSet {
    /// The set of `spheres`, each `(x, y, z, radius)`, and, for each sphere it stores (its
    /// [`Part::Sphere`] number), the index it had in `spheres`: the set keeps them in the
    /// order of its BVH's leaves, so a leaf's spheres lie side by side in memory. Fails
    /// when there are none, more than `u32::MAX - 1`, or one has a coordinate that is not
    /// finite or a radius that is not positive.
    pub fn new(spheres: &[[f64; 4]]) -> Result<(SphereSet, Vec<u32>), GeometryError> {
        if spheres.is_empty() || spheres.len() >= u32::MAX as usize {
            return Err(GeometryError::SphereCount {
                count: spheres.len() as u64,
            });
        }
        for s in spheres {
            crate::error::finite_vec("sphere centre", DVec3::new(s[0], s[1], s[2]))?;
            positive("radius", s[3])?;
        }
        let boxes: Vec<Aabb> = spheres.iter().map(|s| placed(s).bounds()).collect();
        let mut bvh = Bvh::build_with_leaves(&boxes, LEAF);
        let order = bvh.renumber_by_leaves();
        let spheres = order.iter().map(|&i| spheres[i as usize]).collect();
        Ok((SphereSet { spheres, bvh }, order))
    }

    /// How many spheres there are.
    pub fn len(&self) -> usize {
        self.spheres.len()
    }

    /// Always false: a set holds at least one sphere.
    pub fn is_empty(&self) -> bool {
        self.spheres.is_empty()
    }

    /// Centre and radius `(x, y, z, r)` of sphere `k` (its [`Part::Sphere`] number).
    pub fn sphere(&self, k: u32) -> [f64; 4] {
        self.spheres[k as usize]
    }

    /// Every sphere, `(x, y, z, r)`, by [`Part::Sphere`] number.
    pub fn spheres(&self) -> &[[f64; 4]] {
        &self.spheres
    }

    /// The signed distance from `p` to the surface of the nearest of the spheres whose
    /// bounds hold `p` (negative inside one), or infinity when none does: the exact
    /// implicit function of the set near its surface, which tests hold hits to.
    pub fn surface_distance(&self, p: DVec3) -> f64 {
        let mut d = f64::INFINITY;
        self.bvh.containing(p, |k| {
            let [x, y, z, r] = self.spheres[k as usize];
            d = d.min((p - DVec3::new(x, y, z)).length() - r);
        });
        d
    }

    /// Bytes the set holds: its spheres and its BVH.
    pub fn bytes(&self) -> usize {
        std::mem::size_of_val(self.spheres.as_slice()) + self.bvh.bytes()
    }

    /// Sphere `k` as a shape.
    fn placed(&self, k: u32) -> Transformed<Sphere> {
        placed(&self.spheres[k as usize])
    }

    /// The sphere and its number that a part names.
    fn part(&self, part: Part) -> Option<(u32, Transformed<Sphere>)> {
        match part {
            Part::Sphere(k) if (k as usize) < self.spheres.len() => Some((k, self.placed(k))),
            _ => None,
        }
    }
}

/// Sphere `(x, y, z, r)` as a shape: the sphere of its radius placed at its centre (both
/// checked when the set was made).
fn placed(&[x, y, z, r]: &[f64; 4]) -> Transformed<Sphere> {
    let sphere = Sphere::new(r).expect("a positive radius");
    let at = Transform::translate(DVec3::new(x, y, z)).expect("a finite centre");
    Transformed::new(sphere, at)
}

impl Shape for SphereSet {
    fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        let mut best = None;
        self.bvh.closest(ray, t_max, |k, limit| {
            let hit = self.placed(k).basic_intersect(ray, limit)?;
            best = Some(BasicHit {
                part: Part::Sphere(k),
                ..hit
            });
            Some(hit.t)
        });
        best
    }

    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        self.bvh
            .any(ray, t_max, |k, limit| self.placed(k).occluded(ray, limit))
    }

    fn hit_record(&self, ray: &Ray, basic: &BasicHit) -> Hit {
        let (k, sphere) = self
            .part(basic.part)
            .expect("a hit of this set names its sphere");
        let body = BasicHit {
            part: Part::Body,
            ..*basic
        };
        Hit {
            part: Part::Sphere(k),
            ..sphere.hit_record(ray, &body)
        }
    }

    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
        self.part(part)?.1.surface(Part::Body, uv)
    }

    fn point(&self, part: Part, uv: DVec2) -> Option<DVec3> {
        self.part(part)?.1.point(Part::Body, uv)
    }

    fn shading_normal(&self, part: Part, uv: DVec2) -> Option<DVec3> {
        self.part(part)?.1.shading_normal(Part::Body, uv)
    }

    fn normal_derivatives(&self, part: Part, uv: DVec2) -> (DVec3, DVec3) {
        match self.part(part) {
            Some((_, s)) => s.normal_derivatives(Part::Body, uv),
            None => (DVec3::ZERO, DVec3::ZERO),
        }
    }

    fn parts(&self) -> Parts {
        Parts {
            spheres: self.spheres.len() as u32,
            ..Parts::default()
        }
    }

    fn is_closed(&self) -> bool {
        true
    }
}
