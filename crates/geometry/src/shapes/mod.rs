//! The shapes and what they share: the angular range and root selection.

mod bezier;
mod heightfield;
mod mesh;
mod plane;
mod revolved;
mod sphere;
mod sphere_set;
mod transformed;

pub use bezier::{BezierPatch, BezierSurface};
pub use mesh::TriangleMesh;
pub use plane::Plane;
pub use revolved::{Caps, Cone, Cylinder};
pub use sphere::Sphere;
pub use sphere_set::SphereSet;
pub use transformed::Transformed;

use std::f64::consts::{PI, TAU};

use crate::GeometryError;
use crate::numeric::wrap_tau;

/// The part `theta_min..=theta_max` of a full turn about a shape's local +y axis that the
/// shape keeps. `theta` is measured from local +z toward local +x (see the crate's
/// conventions), and `u` runs from 0 at `theta_min` to 1 at `theta_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThetaRange {
    min: f64,
    span: f64,
}

impl Default for ThetaRange {
    fn default() -> Self {
        Self::FULL
    }
}

impl ThetaRange {
    /// The full turn `[-pi, pi]`.
    pub const FULL: ThetaRange = ThetaRange {
        min: -PI,
        span: TAU,
    };

    /// The range `[min, max]` in radians; requires `min < max <= min + 2 pi`.
    pub fn new(min: f64, max: f64) -> Result<Self, GeometryError> {
        let span = max - min;
        if !(min.is_finite() && max.is_finite() && span > 0.0 && span <= TAU * (1.0 + 1e-15)) {
            return Err(GeometryError::BadThetaRange { min, max });
        }
        Ok(Self {
            min,
            span: span.min(TAU),
        })
    }

    /// Lower end, radians.
    pub fn min(&self) -> f64 {
        self.min
    }

    /// Upper end, radians.
    pub fn max(&self) -> f64 {
        self.min + self.span
    }

    /// Width of the range, radians.
    pub fn span(&self) -> f64 {
        self.span
    }

    /// `true` for a full turn.
    pub fn is_full(&self) -> bool {
        self.span >= TAU
    }

    /// `u` of angle `theta` when it lies inside the range.
    #[inline]
    pub fn u_of(&self, theta: f64) -> Option<f64> {
        let rel = wrap_tau(theta - self.min);
        if self.is_full() || rel <= self.span {
            Some(rel / self.span)
        } else {
            None
        }
    }

    /// `u` of an angle known to be (up to rounding) inside the range, clamped to `[0, 1]`:
    /// an angle just outside either end maps to the nearer end.
    #[inline]
    pub(crate) fn u_clamped(&self, theta: f64) -> f64 {
        let rel = wrap_tau(theta - self.min);
        if rel <= self.span {
            rel / self.span
        } else if rel - self.span < TAU - rel {
            1.0
        } else {
            0.0
        }
    }

    /// The angle at parameter `u`.
    #[inline]
    pub fn theta_at(&self, u: f64) -> f64 {
        self.min + u * self.span
    }
}

/// Azimuth of a point about +y, measured from +z toward +x.
#[inline]
pub(crate) fn azimuth(p: glam::DVec3) -> f64 {
    p.x.atan2(p.z)
}

/// Moves a distant ray origin to the ray's closest approach to `centre`.
///
/// Returns the parameter shift and the new origin. Origins within a few `scale` of the
/// shape are kept, so a secondary ray spawned on the surface keeps its tiny offset exactly
/// (re-basing it would trade that offset for rounding at the shape's full size); distant
/// ones are moved so the quadratic's coefficients carry no cancellation from `|origin|`.
#[inline]
pub(crate) fn rebase(ray: &crate::Ray, centre: glam::DVec3, scale: f64) -> (f64, glam::DVec3) {
    let rel = ray.origin - centre;
    if rel.length_squared() <= 16.0 * scale * scale {
        (0.0, ray.origin)
    } else {
        let t = -rel.dot(ray.dir) / ray.dir.length_squared();
        (t, ray.origin + t * ray.dir)
    }
}

/// Object-space error bound of a point re-projected onto a surface of size `scale`.
#[inline]
pub(crate) fn reprojected_error(p: glam::DVec3, scale: f64) -> f64 {
    crate::gamma(16) * crate::numeric::max_abs(p).max(scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn theta_range_membership() {
        let half = ThetaRange::new(-PI, 0.0).unwrap();
        assert_eq!(half.u_of(-PI), Some(0.0));
        assert_eq!(
            half.u_of(PI),
            Some(0.0),
            "pi and -pi are the same direction"
        );
        assert!((half.u_of(-PI / 2.0).unwrap() - 0.5).abs() < 1e-15);
        assert!(half.u_of(0.5).is_none());
        assert_eq!(half.u_clamped(0.1), 1.0);
        assert_eq!(half.u_clamped(-PI - 0.1), 0.0);
        assert!(ThetaRange::FULL.u_of(3.0).is_some());
        assert!(ThetaRange::new(1.0, 1.0).is_err());
        assert!(ThetaRange::new(0.0, 7.0).is_err());
        assert!(ThetaRange::new(f64::NAN, 1.0).is_err());
        let wrapped = ThetaRange::new(3.0, 4.0).unwrap();
        assert!(wrapped.u_of(-3.0).is_some(), "-3 is 3.28 modulo 2 pi");
    }
}
