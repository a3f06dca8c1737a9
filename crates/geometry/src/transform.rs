//! Affine transforms with their inverse and normal matrix.

use glam::{DAffine3, DMat3, DQuat, DVec3};

use crate::{Aabb, GeometryError, Ray};

/// An invertible affine map, named after what it maps *to* from what: a shape's
/// `world_from_object` transform takes object-space points into the world.
///
/// The inverse and the inverse transpose (for normals) are computed once, at construction.
/// Transforms compose like matrices: `(a * b).point(p) == a.point(b.point(p))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    fwd: DAffine3,
    inv: DAffine3,
    normal: DMat3,
    /// Infinity-norm condition number of the linear part, for error bounds.
    cond: f64,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform {
        fwd: DAffine3::IDENTITY,
        inv: DAffine3::IDENTITY,
        normal: DMat3::IDENTITY,
        cond: 1.0,
    };

    /// Wraps an affine map, failing when it is singular or not finite.
    pub fn from_affine(fwd: DAffine3) -> Result<Self, GeometryError> {
        let det = fwd.matrix3.determinant();
        if !fwd.is_finite() || !det.is_finite() || det == 0.0 {
            return Err(GeometryError::SingularTransform { det });
        }
        let inv = fwd.inverse();
        if !inv.is_finite() {
            return Err(GeometryError::SingularTransform { det });
        }
        let normal = inv.matrix3.transpose();
        let cond = inf_norm(fwd.matrix3) * inf_norm(inv.matrix3);
        Ok(Self {
            fwd,
            inv,
            normal,
            cond,
        })
    }

    /// Translation by `t`.
    pub fn translate(t: DVec3) -> Result<Self, GeometryError> {
        Self::from_affine(DAffine3::from_translation(t))
    }

    /// Scale by `s` along the axes (negative factors mirror).
    pub fn scale(s: DVec3) -> Result<Self, GeometryError> {
        Self::from_affine(DAffine3::from_scale(s))
    }

    /// Rotation by `angle` radians about `axis` (right-handed).
    pub fn rotate(axis: DVec3, angle: f64) -> Result<Self, GeometryError> {
        let axis = crate::error::finite_vec("rotation axis", axis)?;
        if axis.length_squared() == 0.0 {
            return Err(GeometryError::ZeroVector {
                name: "rotation axis",
            });
        }
        Self::from_affine(DAffine3::from_axis_angle(axis.normalize(), angle))
    }

    /// The rotation taking local +y onto the direction of `axis` by the smallest angle
    /// (about `y x axis`), followed by a translation to `origin`. For `axis` along -y it
    /// is the half turn about +x. Used to place cylinders and cones.
    pub fn frame_y_to(origin: DVec3, axis: DVec3) -> Result<Self, GeometryError> {
        let axis = crate::error::finite_vec("axis", axis)?;
        if axis.length_squared() == 0.0 {
            return Err(GeometryError::ZeroVector { name: "axis" });
        }
        let a = axis.normalize();
        let q = if a.y < -1.0 + 1e-12 {
            DQuat::from_rotation_x(std::f64::consts::PI)
        } else {
            DQuat::from_rotation_arc(DVec3::Y, a)
        };
        Self::from_affine(DAffine3::from_rotation_translation(q, origin))
    }

    /// The underlying forward map.
    pub fn affine(&self) -> DAffine3 {
        self.fwd
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Transform {
        Transform {
            fwd: self.inv,
            inv: self.fwd,
            normal: self.fwd.matrix3.transpose(),
            cond: self.cond,
        }
    }

    /// Maps a point.
    #[inline]
    pub fn point(&self, p: DVec3) -> DVec3 {
        self.fwd.transform_point3(p)
    }

    /// Maps a direction (no translation).
    #[inline]
    pub fn vector(&self, v: DVec3) -> DVec3 {
        self.fwd.transform_vector3(v)
    }

    /// Maps a normal by the inverse transpose and renormalises it.
    #[inline]
    pub fn normal(&self, n: DVec3) -> DVec3 {
        (self.normal * n).normalize()
    }

    /// Maps a ray (origin as a point, direction as a vector, not renormalised, so the ray
    /// parameter `t` means the same point before and after).
    #[inline]
    pub fn ray(&self, r: &Ray) -> Ray {
        Ray::new(self.point(r.origin), self.vector(r.dir))
    }

    /// Maps a ray by the inverse: the same bits as `self.inverse().ray(r)`, without
    /// building the inverse transform.
    #[inline]
    pub fn inverse_ray(&self, r: &Ray) -> Ray {
        Ray::new(
            self.inv.transform_point3(r.origin),
            self.inv.transform_vector3(r.dir),
        )
    }

    /// Bounds of the image of a box (the box of its eight mapped corners); unbounded boxes
    /// stay unbounded.
    pub fn bounds(&self, b: &Aabb) -> Aabb {
        if !b.is_finite() {
            return Aabb::infinite();
        }
        let c = b.corners().map(|p| self.point(p));
        c.iter()
            .skip(1)
            .fold(Aabb::new(c[0], c[0]), |acc, &p| acc.union(&Aabb::new(p, p)))
    }

    /// Determinant of the linear part; negative for a mirroring transform.
    pub fn determinant(&self) -> f64 {
        self.fwd.matrix3.determinant()
    }

    /// Bound on the absolute error (any axis) of `self.point(p)` beyond what the error
    /// `p_error` of `p` already was, including the error made when a secondary ray's
    /// origin near the image point is mapped back through the inverse (hence the condition
    /// number).
    pub(crate) fn point_error(&self, p: DVec3, p_error: f64) -> f64 {
        let lin = self.fwd.matrix3;
        let mapped = lin.x_axis.abs() * p.x.abs()
            + lin.y_axis.abs() * p.y.abs()
            + lin.z_axis.abs() * p.z.abs()
            + self.fwd.translation.abs();
        inf_norm(lin) * p_error + crate::gamma(6) * (1.0 + self.cond) * mapped.max_element()
    }
}

impl std::ops::Mul for Transform {
    type Output = Transform;
    fn mul(self, rhs: Transform) -> Transform {
        let fwd = self.fwd * rhs.fwd;
        let inv = rhs.inv * self.inv;
        Transform {
            fwd,
            inv,
            normal: inv.matrix3.transpose(),
            cond: inf_norm(fwd.matrix3) * inf_norm(inv.matrix3),
        }
    }
}

/// Infinity norm (largest absolute row sum) of a 3x3 matrix.
fn inf_norm(m: DMat3) -> f64 {
    let t = m.transpose();
    [t.x_axis, t.y_axis, t.z_axis]
        .iter()
        .map(|r| r.abs().element_sum())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn normals_stay_perpendicular_under_non_uniform_scale() {
        let t = Transform::scale(DVec3::new(3.0, 0.5, 1.0)).unwrap()
            * Transform::rotate(DVec3::new(1.0, 2.0, 3.0), 0.7).unwrap();
        let tangent = DVec3::new(1.0, -1.0, 0.0);
        let n = DVec3::new(1.0, 1.0, 0.3).normalize();
        let n = n - n.dot(tangent) / tangent.length_squared() * tangent;
        let (tt, nn) = (t.vector(tangent), t.normal(n));
        assert_relative_eq!(tt.dot(nn), 0.0, epsilon = 1e-12);
        assert_relative_eq!(nn.length(), 1.0, epsilon = 1e-12);
    }

    #[test]
    fn inverse_ray_is_the_inverse_transforms_ray_bit_for_bit() {
        let t = Transform::translate(DVec3::new(0.3, -2.0, 7.5)).unwrap()
            * Transform::rotate(DVec3::new(1.0, 2.0, -0.5), 0.9).unwrap()
            * Transform::scale(DVec3::new(0.02, 0.05, 0.013)).unwrap();
        for k in 0..50 {
            let f = f64::from(k);
            let r = Ray::new(
                DVec3::new(f.sin() * 3.0, f.cos() - 0.1 * f, 1.0 / (f + 1.0)),
                DVec3::new((0.7 * f).cos(), -0.3, (1.3 * f).sin()),
            );
            let (a, b) = (t.inverse_ray(&r), t.inverse().ray(&r));
            assert_eq!(
                a.origin.to_array().map(f64::to_bits),
                b.origin.to_array().map(f64::to_bits)
            );
            assert_eq!(
                a.dir.to_array().map(f64::to_bits),
                b.dir.to_array().map(f64::to_bits)
            );
        }
    }

    #[test]
    fn composition_and_inverse() {
        let a = Transform::translate(DVec3::new(1.0, 2.0, 3.0)).unwrap();
        let b = Transform::rotate(DVec3::Y, 1.0).unwrap();
        let p = DVec3::new(0.3, -0.2, 5.0);
        let ab = a * b;
        assert_relative_eq!(
            (ab.point(p) - a.point(b.point(p))).length(),
            0.0,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            (ab.inverse().point(ab.point(p)) - p).length(),
            0.0,
            epsilon = 1e-12
        );
    }

    #[test]
    fn frame_maps_y_to_axis() {
        for axis in [DVec3::Y, DVec3::NEG_Y, DVec3::X, DVec3::new(1.0, -2.0, 0.5)] {
            let f = Transform::frame_y_to(DVec3::ONE, axis).unwrap();
            assert_relative_eq!(
                (f.vector(DVec3::Y) - axis.normalize()).length(),
                0.0,
                epsilon = 1e-12
            );
            assert_relative_eq!(f.determinant(), 1.0, epsilon = 1e-12);
        }
        assert!(Transform::frame_y_to(DVec3::ZERO, DVec3::ZERO).is_err());
    }

    #[test]
    fn singular_is_rejected() {
        assert!(Transform::scale(DVec3::new(1.0, 0.0, 1.0)).is_err());
        assert!(Transform::translate(DVec3::new(f64::NAN, 0.0, 0.0)).is_err());
    }
}
