#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! Rays, the camera, affine transforms and analytically intersected shapes.
//!
//! `texfrac-geometry` owns everything that is pure geometry: [`Ray`], the pinhole
//! [`Camera`], [`Transform`], axis-aligned [`Aabb`] bounds and the SAH [`Bvh`], the
//! [`Shape`] trait with the [`Parts`] a shape is made of, and the shapes themselves:
//! [`Sphere`], [`Cylinder`], [`Cone`] and [`Plane`] (analytic, with error-bounded
//! intersections), bicubic Bezier patches ([`BezierPatch`], [`BezierSurface`]), triangle
//! meshes ([`TriangleMesh`], watertight, with a height-field walk for grid meshes such as
//! terrains, which also walks coherent rays sixteen at a time:
//! [`Shape::basic_intersect_packet`]) and any of them placed by a transform
//! ([`Transformed`]); and the [`Hit`]
//! record that texture and bump mapping are built on. It knows nothing of colour,
//! materials or files, and must not depend on any other texfrac crate.
//!
//! # Conventions (the whole project follows these)
//!
//! * **Precision**: `f64` throughout (`glam::DVec3`). This is the reference path.
//! * **World**: right-handed, **y up**, angles in radians. POV-Ray is left-handed: a point
//!   `(x, y, z)` here is `<x, y, -z>` there (mirror z), and the mirror also turns
//!   clockwise into counter-clockwise, so exporters must mirror every vector they write.
//! * **Camera**: primary rays go through **pixel centres** `(x + 0.5, y + 0.5)`; row 0 is
//!   the top of the image; the field of view given to [`Camera::look_at`] is vertical.
//! * **Rays**: `origin + t * dir` for `t` in the open interval `(0, t_max)`; `dir` need
//!   not be unit, and a hit's `t` is measured in units of `dir`.
//! * **Azimuth**: every shape with an axis uses the same angle `theta` about its local
//!   **+y** axis, measured from local **+z** toward local **+x** (the right-handed rotation
//!   about +y), so `x = r sin(theta)`, `z = r cos(theta)`; `theta` lies in `[-pi, pi]` by
//!   default and a shape may keep only `theta_min..theta_max` of it.
//! * **(u, v)**: each shape documents its parameterisation `P(u, v)` over `[0, 1]^2` (the
//!   plane's infinite form aside), chosen so that **`P_u x P_v` points outward**, which is
//!   the orientation Blinn's bump formula assumes. [`Shape::surface`] evaluates `P`, `P_u`
//!   and `P_v` at any `(u, v)`; a [`Hit`] carries the same quantities at the hit point.
//! * **Normals**: [`Hit::ng`] is the unit outward geometric normal (never flipped toward
//!   the ray); [`Hit::ns`] is the shading normal, equal to `ng` until a bump map perturbs
//!   it. Transforms carry normals by the inverse transpose.
//! * **Robust secondary rays**: every hit carries a conservative bound on the error of its
//!   point ([`Hit::p_error`]); [`Hit::spawn_ray`] moves the origin off the surface by a
//!   multiple of that bound along the geometric normal, so a secondary ray never re-hits
//!   the surface it leaves. No fixed epsilon is used anywhere.

#![warn(missing_docs)]

mod bounds;
mod bvh;
mod camera;
mod differential;
mod error;
mod hit;
mod numeric;
mod ray;
mod shape;
mod shapes;
mod transform;

// The integration tests (tests/it) build into this crate's one test binary beside its unit
// tests, and reach the crate by its name, as a user's code does.
#[cfg(test)]
extern crate self as texfrac_geometry;
#[cfg(test)]
#[path = "../tests/it/main.rs"]
mod it;

pub use bounds::Aabb;
pub use bvh::Bvh;
pub use camera::Camera;
pub use differential::{HitDifferentials, RayDifferential};
pub use error::GeometryError;
pub use hit::{Hit, Part, SurfacePoint};
pub use numeric::{gamma, solve_quadratic};
pub use ray::Ray;
pub use shape::{BasicHit, Parts, Shape};
pub use shapes::{
    BezierPatch, BezierSurface, Caps, Cone, Cylinder, Plane, Sphere, SphereSet, ThetaRange,
    Transformed, TriangleMesh,
};
pub use transform::Transform;

/// Re-export of the vector types used in the public API.
pub use glam::{DMat3, DVec2, DVec3};

/// The vector types of this crate's API, re-exported so that users need not match
/// glam's version themselves.
pub use glam;
