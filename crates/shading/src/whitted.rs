//! Recursive ray tracing: local Phong shading plus mirror and refracted rays.

use glam::DVec3;
use texfrac_geometry::{Hit, Ray};

use crate::{Light, Material, phong, reflect, refract};

/// What the tracer needs from a scene.
pub trait World: Sync {
    /// Nearest hit in `(0, t_max)`, with its `object_id` set: the surface as its shape
    /// gives it, before [`World::bump`].
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<Hit>;
    /// The shading step's surface detail: perturbs `hit.ns` where the hit's surface has a
    /// bump function (the geometric normal `hit.ng` stays, so shadow rays, offsets and
    /// side tests are unchanged). Every hit that is shaded goes through it once; the
    /// default has no bumps.
    fn bump(&self, _hit: &mut Hit) {}
    /// [`World::intersect`] followed by [`World::bump`]: the hit as shading sees it.
    fn shading_hit(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        let mut hit = self.intersect(ray, t_max)?;
        self.bump(&mut hit);
        Some(hit)
    }
    /// `true` when anything blocks the ray in `(0, t_max)`.
    fn occluded(&self, ray: &Ray, t_max: f64) -> bool;
    /// Material of object `object_id`.
    fn material(&self, object_id: u32) -> &Material;
    /// Surface colour `Od` at `hit`: the material's colour unless a texture changes it.
    fn albedo(&self, hit: &Hit) -> DVec3 {
        self.material(hit.object_id).color
    }
    /// The lights.
    fn lights(&self) -> &[Light];
    /// Ambient light `Ia`.
    fn ambient(&self) -> DVec3;
    /// Colour seen along a ray (direction `dir`) that hits nothing.
    fn background(&self, dir: DVec3) -> DVec3;
}

/// Whitted-style recursive ray tracing with the paper's Phong model.
///
/// At each hit: Phong shading with shadow rays to every light, plus `reflect` times the
/// radiance along the mirror direction and `transmit` times the radiance along the
/// refracted direction (Snell's law with the material's `ior`; on total internal
/// reflection the transmitted weight goes to the mirror ray), until `max_depth` bounces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Whitted {
    /// Largest number of reflection/refraction bounces after the primary hit.
    pub max_depth: u32,
    /// Whether lights are tested for occlusion.
    pub shadows: bool,
}

impl Default for Whitted {
    fn default() -> Self {
        Self {
            max_depth: 5,
            shadows: true,
        }
    }
}

impl Whitted {
    /// Radiance arriving along `ray`.
    pub fn radiance<W: World + ?Sized>(&self, world: &W, ray: &Ray) -> DVec3 {
        self.trace(world, ray, 0)
    }

    /// Radiance along `ray` when its first hit `hit` is already known, as
    /// [`World::shading_hit`] gives it (the renderers use this to record the AOVs of the
    /// same hit they shade).
    pub fn shade<W: World + ?Sized>(&self, world: &W, ray: &Ray, hit: &Hit) -> DVec3 {
        self.shade_at(world, ray, hit, 0)
    }

    fn trace<W: World + ?Sized>(&self, world: &W, ray: &Ray, depth: u32) -> DVec3 {
        match world.shading_hit(ray, f64::INFINITY) {
            Some(hit) => self.shade_at(world, ray, &hit, depth),
            None => world.background(ray.dir),
        }
    }

    fn shade_at<W: World + ?Sized>(&self, world: &W, ray: &Ray, hit: &Hit, depth: u32) -> DVec3 {
        let m = world.material(hit.object_id);
        let lights = world.lights();
        let mut c = phong(
            m,
            world.albedo(hit),
            hit,
            ray.dir,
            world.ambient(),
            lights,
            |i, h, l| !self.shadows || !shadowed(world, &lights[i], h, l),
        );
        if depth >= self.max_depth || (m.reflect <= 0.0 && m.transmit <= 0.0) {
            return c;
        }
        let d = ray.dir.normalize();
        let entering = d.dot(hit.ng) < 0.0;
        let n = if entering { hit.ns } else { -hit.ns };
        let mut mirror = m.reflect;
        if m.transmit > 0.0 {
            let eta = if entering { 1.0 / m.ior } else { m.ior };
            match refract(d, n, eta) {
                Some(t) => {
                    c += m.transmit * self.trace(world, &hit.spawn_ray(t), depth + 1);
                }
                None => mirror += m.transmit,
            }
        }
        if mirror > 0.0 {
            let r = reflect(d, n);
            c += mirror * self.trace(world, &hit.spawn_ray(r), depth + 1);
        }
        c
    }
}

/// `true` when something lies between the hit and the light.
fn shadowed<W: World + ?Sized>(world: &W, light: &Light, hit: &Hit, to_light: DVec3) -> bool {
    match *light {
        Light::Point { position, .. } => world.occluded(&hit.spawn_ray_to(position), 1.0),
        Light::Directional { .. } => world.occluded(&hit.spawn_ray(to_light), f64::INFINITY),
    }
}
