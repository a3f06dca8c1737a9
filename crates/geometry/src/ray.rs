//! The ray type.

use glam::DVec3;

/// A ray `origin + t dir`.
///
/// `dir` need not be unit length; intersection distances are in units of `dir`, which is
/// what lets a [`crate::Transform`] carry a ray into object space without rescaling `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: DVec3,
    /// Direction of travel (any non-zero length).
    pub dir: DVec3,
}

impl Ray {
    /// A ray from `origin` along `dir`.
    #[inline]
    pub fn new(origin: DVec3, dir: DVec3) -> Self {
        Self { origin, dir }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.dir
    }
}
