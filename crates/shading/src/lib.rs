//! Phong's illumination model, lights, materials and the rules for secondary rays.
//!
//! `texfrac-shading` owns [`Material`], [`Light`], the Phong model of the paper
//!
//! `I = ka Ia Od + sum_lights Il [kd Od max(N.L, 0) + ks max(R.V, 0)^n]`
//!
//! (with `R` the light direction mirrored about the normal, `V` the direction to the eye,
//! `Od` the object's colour, white highlights), shadow rays that never re-hit their own
//! surface, and optional mirror reflection and refraction with a depth limit
//! ([`Whitted`]). It sees the scene only through the [`World`] trait and knows nothing of
//! files or scene formats.
//!
//! Conventions: colour is linear RGB (`DVec3`); point lights do not fall off with
//! distance (as in the paper and POV-Ray's default); surfaces are shaded two-sided (the
//! normal is turned toward the viewer), and a light on the far side of the surface from
//! the viewer contributes nothing. Shadow rays treat every object as opaque.
//!
//! # Example
//! ```
//! use glam::DVec3;
//! use texfrac_geometry::{Hit, Ray, Shape, Sphere};
//! use texfrac_shading::{Light, Material, Whitted, World};
//!
//! struct One(Sphere, Material, Vec<Light>);
//! impl World for One {
//!     fn intersect(&self, r: &Ray, t: f64) -> Option<Hit> { self.0.intersect(r, t) }
//!     fn occluded(&self, r: &Ray, t: f64) -> bool { self.0.occluded(r, t) }
//!     fn material(&self, _: u32) -> &Material { &self.1 }
//!     fn lights(&self) -> &[Light] { &self.2 }
//!     fn ambient(&self) -> DVec3 { DVec3::ONE }
//!     fn background(&self, _: DVec3) -> DVec3 { DVec3::ZERO }
//! }
//! let light = Light::Point { position: DVec3::new(0.0, 0.0, 10.0), intensity: DVec3::ONE };
//! let world = One(Sphere::new(1.0).unwrap(), Material::default(), vec![light]);
//! let ray = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z);
//! let c = Whitted::default().radiance(&world, &ray);
//! // Facing the light head-on: ambient + diffuse + the full highlight.
//! let m = Material::default();
//! let want = m.ka * m.color + m.kd * m.color + DVec3::splat(m.ks);
//! assert!((c - want).length() < 1e-9);
//! ```

#![warn(missing_docs)]

mod light;
mod material;
mod phong;
mod whitted;

pub use light::Light;
pub use material::{Material, MaterialError};
pub use phong::{phong, reflect, refract};
pub use whitted::{Whitted, World};
