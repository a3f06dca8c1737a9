//! The pinhole perspective camera.

use glam::{DVec2, DVec3};

use crate::error::finite_vec;
use crate::{GeometryError, Ray, RayDifferential};

/// A pinhole perspective camera set up by look-at.
///
/// Pixel `(x, y)` covers `[x, x + 1) x [y, y + 1)` in continuous image coordinates, row 0
/// at the top; [`Camera::primary_ray`] goes through its centre `(x + 0.5, y + 0.5)`. The
/// field of view is **vertical**; the horizontal one follows from the aspect ratio
/// `width / height`. Rays have unit directions, so a hit's `t` is the distance from the
/// eye.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    /// tan(vfov / 2).
    tan_half: f64,
    width: u32,
    height: u32,
}

impl Camera {
    /// Camera at `eye` looking at `target`, with `up` giving the image's upward direction
    /// (it need only not be parallel to the view direction) and `vfov` the vertical field
    /// of view in radians, strictly between 0 and pi.
    pub fn look_at(
        eye: DVec3,
        target: DVec3,
        up: DVec3,
        vfov: f64,
        width: u32,
        height: u32,
    ) -> Result<Self, GeometryError> {
        let eye = finite_vec("eye", eye)?;
        let target = finite_vec("target", target)?;
        let up = finite_vec("up", up)?;
        if !(vfov > 0.0 && vfov < std::f64::consts::PI) {
            return Err(GeometryError::BadFov {
                degrees: vfov.to_degrees(),
            });
        }
        if width == 0 || height == 0 {
            return Err(GeometryError::EmptyImage { width, height });
        }
        let view = target - eye;
        if view.length_squared() == 0.0 {
            return Err(GeometryError::ZeroVector {
                name: "look_at - eye",
            });
        }
        if up.length_squared() == 0.0 {
            return Err(GeometryError::ZeroVector { name: "up" });
        }
        let forward = view.normalize();
        let right = forward.cross(up);
        if right.length() < 1e-9 * up.length() {
            return Err(GeometryError::Parallel {
                a: "view direction",
                b: "up",
            });
        }
        let right = right.normalize();
        let up = right.cross(forward);
        Ok(Self {
            eye,
            forward,
            right,
            up,
            tan_half: (0.5 * vfov).tan(),
            width,
            height,
        })
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Eye position.
    pub fn eye(&self) -> DVec3 {
        self.eye
    }

    /// Unit view direction.
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// The ray through continuous image point `(px, py)`, where `(0, 0)` is the top-left
    /// corner of the image and `(width, height)` the bottom-right one.
    pub fn ray_through(&self, px: f64, py: f64) -> Ray {
        let aspect = f64::from(self.width) / f64::from(self.height);
        let sx = (2.0 * px / f64::from(self.width) - 1.0) * self.tan_half * aspect;
        let sy = (1.0 - 2.0 * py / f64::from(self.height)) * self.tan_half;
        let dir = (self.forward + sx * self.right + sy * self.up).normalize();
        Ray::new(self.eye, dir)
    }

    /// How the ray through image point `(px, py)` changes per pixel step: its direction's
    /// change to the rays one pixel right and one pixel down (a pinhole's origin does not
    /// move).
    pub fn ray_differential(&self, px: f64, py: f64) -> RayDifferential {
        let here = self.ray_through(px, py).dir;
        RayDifferential {
            dir_dx: self.ray_through(px + 1.0, py).dir - here,
            dir_dy: self.ray_through(px, py + 1.0).dir - here,
            ..RayDifferential::default()
        }
    }

    /// The ray through the centre of pixel `(x, y)`.
    pub fn primary_ray(&self, x: u32, y: u32) -> Ray {
        self.ray_through(f64::from(x) + 0.5, f64::from(y) + 0.5)
    }

    /// Continuous image coordinates of world point `p` and its depth along the view
    /// direction; `None` for points at or behind the eye plane.
    pub fn project(&self, p: DVec3) -> Option<(DVec2, f64)> {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        if z.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let aspect = f64::from(self.width) / f64::from(self.height);
        let sx = d.dot(self.right) / (z * self.tan_half * aspect);
        let sy = d.dot(self.up) / (z * self.tan_half);
        let px = 0.5 * (sx + 1.0) * f64::from(self.width);
        let py = 0.5 * (1.0 - sy) * f64::from(self.height);
        Some((DVec2::new(px, py), z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn cam(w: u32, h: u32) -> Camera {
        Camera::look_at(
            DVec3::new(0.0, 0.0, 5.0),
            DVec3::ZERO,
            DVec3::Y,
            60f64.to_radians(),
            w,
            h,
        )
        .unwrap()
    }

    #[test]
    fn centre_ray_looks_forward_and_corners_span_fov() {
        let c = cam(4, 4);
        let r = c.ray_through(2.0, 2.0);
        assert_relative_eq!((r.dir - DVec3::NEG_Z).length(), 0.0, epsilon = 1e-15);
        let top = c.ray_through(2.0, 0.0).dir;
        assert_relative_eq!(
            top.angle_between(DVec3::NEG_Z),
            30f64.to_radians(),
            epsilon = 1e-12
        );
        assert!(top.y > 0.0, "row 0 is the top");
        let left = c.ray_through(0.0, 2.0).dir;
        assert!(left.x < 0.0, "column 0 is the left");
    }

    #[test]
    fn primary_rays_go_through_pixel_centres_symmetrically() {
        let c = cam(4, 2);
        let a = c.primary_ray(0, 0).dir;
        let b = c.primary_ray(3, 1).dir;
        assert_relative_eq!(a.x, -b.x, epsilon = 1e-15);
        assert_relative_eq!(a.y, -b.y, epsilon = 1e-15);
    }

    #[test]
    fn project_inverts_ray_through() {
        let c = cam(640, 480);
        let r = c.ray_through(123.25, 400.5);
        let (px, depth) = c.project(r.at(7.0)).unwrap();
        assert_relative_eq!(px.x, 123.25, epsilon = 1e-9);
        assert_relative_eq!(px.y, 400.5, epsilon = 1e-9);
        assert!(depth > 0.0);
        assert!(c.project(DVec3::new(0.0, 0.0, 6.0)).is_none());
    }

    #[test]
    fn bad_parameters_are_errors() {
        let e = DVec3::ZERO;
        assert!(Camera::look_at(e, e, DVec3::Y, 1.0, 1, 1).is_err());
        assert!(Camera::look_at(e, DVec3::Y, DVec3::Y, 1.0, 1, 1).is_err());
        assert!(Camera::look_at(e, DVec3::Z, DVec3::Y, 0.0, 1, 1).is_err());
        assert!(Camera::look_at(e, DVec3::Z, DVec3::Y, 4.0, 1, 1).is_err());
        assert!(Camera::look_at(e, DVec3::Z, DVec3::Y, 1.0, 0, 1).is_err());
        assert!(Camera::look_at(e, DVec3::Z, DVec3::new(f64::NAN, 0.0, 0.0), 1.0, 1, 1).is_err());
    }
}
