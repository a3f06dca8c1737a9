//! Axis-aligned bounding boxes.

use glam::DVec3;

use crate::Ray;

/// An axis-aligned box `[min, max]`; it may be unbounded (an infinite plane's bounds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: DVec3,
    /// Largest corner.
    pub max: DVec3,
}

impl Aabb {
    /// The box spanned by two corners, in any order.
    pub fn new(a: DVec3, b: DVec3) -> Self {
        Self {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// The box containing all of space.
    pub fn infinite() -> Self {
        Self {
            min: DVec3::splat(f64::NEG_INFINITY),
            max: DVec3::splat(f64::INFINITY),
        }
    }

    /// `true` when every bound is finite.
    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    /// Smallest box containing both.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// `true` when `p` lies inside or on the box.
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// The eight corners.
    pub fn corners(&self) -> [DVec3; 8] {
        let (a, b) = (self.min, self.max);
        std::array::from_fn(|i| {
            DVec3::new(
                if i & 1 == 0 { a.x } else { b.x },
                if i & 2 == 0 { a.y } else { b.y },
                if i & 4 == 0 { a.z } else { b.z },
            )
        })
    }

    /// Largest absolute coordinate of the box, a measure of the scene's scale.
    pub fn max_extent_abs(&self) -> f64 {
        self.min.abs().max(self.max.abs()).max_element()
    }

    /// Parametric interval `(t0, t1)` in which the ray is inside the box, clipped to
    /// `(0, t_max)`; `None` when it misses. Slab test, robust to zero direction components.
    pub fn hit_interval(&self, ray: &Ray, t_max: f64) -> Option<(f64, f64)> {
        self.hit_interval_inv(ray.origin, DVec3::ONE / ray.dir, t_max)
    }

    /// [`Aabb::hit_interval`] for a ray from `origin` whose reciprocal direction `inv`
    /// the caller computed once for many boxes.
    #[inline]
    pub fn hit_interval_inv(&self, origin: DVec3, inv: DVec3, t_max: f64) -> Option<(f64, f64)> {
        let mut t0 = 0.0f64;
        let mut t1 = t_max;
        for axis in 0..3 {
            let mut near = (self.min[axis] - origin[axis]) * inv[axis];
            let mut far = (self.max[axis] - origin[axis]) * inv[axis];
            if near > far {
                std::mem::swap(&mut near, &mut far);
            }
            // NaN (0 * inf on a slab boundary) keeps the old bounds.
            if near > t0 {
                t0 = near;
            }
            if far < t1 {
                t1 = far;
            }
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slab_test() {
        let b = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
        let r = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z);
        let (t0, t1) = b.hit_interval(&r, f64::INFINITY).unwrap();
        assert_eq!((t0, t1), (4.0, 6.0));
        let miss = Ray::new(DVec3::new(2.0, 0.0, 5.0), DVec3::NEG_Z);
        assert!(b.hit_interval(&miss, f64::INFINITY).is_none());
        assert!(b.hit_interval(&r, 3.0).is_none());
        assert!(b.contains(DVec3::ZERO) && !b.contains(DVec3::splat(1.5)));
        assert_eq!(b.corners().len(), 8);
        assert!(!Aabb::infinite().is_finite());
    }
}
