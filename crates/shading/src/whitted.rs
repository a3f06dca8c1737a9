//! Recursive ray tracing: local Phong shading plus mirror and refracted rays.

use glam::{DVec2, DVec3};
use texfrac_geometry::{Hit, HitDifferentials, Ray, RayDifferential};

use crate::{BumpShading, Light, Material, phong, reflect, refract};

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
    /// [`World::intersect`] followed by [`World::bump`]: the hit as shading sees it, with
    /// point lookups.
    fn shading_hit(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        self.shading_hit_with(ray, t_max, None)
    }
    /// [`World::shading_hit`] for a ray that carries the differential `diff`: the hit's
    /// footprint ([`RayDifferential::at_hit`]) is set before the bump step, so bumps and
    /// textures can filter over it.
    fn shading_hit_with(
        &self,
        ray: &Ray,
        t_max: f64,
        diff: Option<&RayDifferential>,
    ) -> Option<Hit> {
        let mut hit = self.intersect(ray, t_max)?;
        hit.differentials = diff.and_then(|d| d.at_hit(ray, &hit));
        self.bump(&mut hit);
        Some(hit)
    }
    /// `(dn/du, dn/dv)` of the shading normal at `hit`, which widens the footprints of
    /// mirrored and refracted rays; the default is a surface that does not turn.
    fn normal_derivatives(&self, _hit: &Hit) -> (DVec3, DVec3) {
        (DVec3::ZERO, DVec3::ZERO)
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
/// A ray traced with a differential hands one on to its mirrored and refracted rays
/// (Igehy 1999), so textures seen in a mirror or through glass are filtered too.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Whitted {
    /// Largest number of reflection/refraction bounces after the primary hit.
    pub max_depth: u32,
    /// Whether lights are tested for occlusion.
    pub shadows: bool,
    /// How bump-perturbed normals are shaded.
    pub bump: BumpShading,
}

impl Default for Whitted {
    fn default() -> Self {
        Self {
            max_depth: 5,
            shadows: true,
            bump: BumpShading::Blinn,
        }
    }
}

impl Whitted {
    /// Radiance arriving along `ray`, with point lookups.
    pub fn radiance<W: World + ?Sized>(&self, world: &W, ray: &Ray) -> DVec3 {
        self.trace(world, ray, None, 0)
    }

    /// Radiance arriving along `ray`, whose change per pixel step is `diff`: lookups are
    /// filtered over the footprints it makes, in mirrors and through glass too.
    pub fn radiance_with<W: World + ?Sized>(
        &self,
        world: &W,
        ray: &Ray,
        diff: &RayDifferential,
    ) -> DVec3 {
        self.trace(world, ray, Some(diff), 0)
    }

    /// Radiance along `ray` when its first hit `hit` is already known, as
    /// [`World::shading_hit`] gives it (the renderers use this to record the AOVs of the
    /// same hit they shade). Its mirrored and refracted rays carry differentials when
    /// `hit` has a footprint.
    pub fn shade<W: World + ?Sized>(&self, world: &W, ray: &Ray, hit: &Hit) -> DVec3 {
        self.shade_at(world, ray, hit, 0)
    }

    fn trace<W: World + ?Sized>(
        &self,
        world: &W,
        ray: &Ray,
        diff: Option<&RayDifferential>,
        depth: u32,
    ) -> DVec3 {
        // Matched by reference: moving the large record out of the Option would copy it.
        match &world.shading_hit_with(ray, f64::INFINITY, diff) {
            Some(hit) => self.shade_at(world, ray, hit, depth),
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
            self.bump,
            |i, h, l| !self.shadows || !shadowed(world, &lights[i], h, l),
        );
        if depth >= self.max_depth || (m.reflect <= 0.0 && m.transmit <= 0.0) {
            return c;
        }
        let d = ray.dir.normalize();
        let entering = d.dot(hit.ng) < 0.0;
        let side = if entering { 1.0 } else { -1.0 };
        let n = side * hit.ns;
        let turn = hit
            .differentials
            .map(|f| Turn::at(world, hit, &f, ray, side));
        let mut mirror = m.reflect;
        if m.transmit > 0.0 {
            let eta = if entering { 1.0 / m.ior } else { m.ior };
            match refract(d, n, eta) {
                Some(t) => {
                    let diff = turn.map(|turn| turn.refracted(d, n, t, eta));
                    let seen = self.trace(world, &hit.spawn_ray(t), diff.as_ref(), depth + 1);
                    c += m.transmit * seen;
                }
                None => mirror += m.transmit,
            }
        }
        if mirror > 0.0 {
            let r = reflect(d, n);
            let diff = turn.map(|turn| turn.reflected(d, n));
            c += mirror * self.trace(world, &hit.spawn_ray(r), diff.as_ref(), depth + 1);
        }
        c
    }
}

/// What a mirrored or refracted ray's differential is made of (Igehy 1999): how the hit
/// point, the arriving unit direction and the normal (turned to the arriving side) change
/// per pixel step along x (`[0]`) and y (`[1]`).
#[derive(Clone, Copy)]
struct Turn {
    dp: [DVec3; 2],
    dd: [DVec3; 2],
    dn: [DVec3; 2],
}

impl Turn {
    fn at<W: World + ?Sized>(
        world: &W,
        hit: &Hit,
        f: &HitDifferentials,
        ray: &Ray,
        side: f64,
    ) -> Self {
        let (dndu, dndv) = world.normal_derivatives(hit);
        let dn = |duv: DVec2| side * (dndu * duv.x + dndv * duv.y);
        // The derivative of the unit direction dir / |dir|.
        let len = ray.dir.length();
        let unit = ray.dir / len;
        let dd = |d: DVec3| (d - unit.dot(d) * unit) / len;
        Self {
            dp: [f.dpdx, f.dpdy],
            dd: [dd(f.dir_dx), dd(f.dir_dy)],
            dn: [dn(f.duvdx), dn(f.duvdy)],
        }
    }

    /// `r = d - 2 (d.n) n`, so `dr = dd - 2 ((dd.n + d.dn) n + (d.n) dn)`.
    fn reflected(&self, d: DVec3, n: DVec3) -> RayDifferential {
        let dr = |k: usize| {
            let (dd, dn) = (self.dd[k], self.dn[k]);
            dd - 2.0 * ((dd.dot(n) + d.dot(dn)) * n + d.dot(n) * dn)
        };
        self.differential(dr(0), dr(1))
    }

    /// `t = eta d + mu n` with `mu = eta c - c_t`, `c = -d.n`, `c_t = -t.n`, so
    /// `dt = eta dd + mu dn + dmu n`, `dmu = (eta - eta^2 c / c_t) dc`,
    /// `dc = -(dd.n + d.dn)` (from `c_t^2 = 1 - eta^2 (1 - c^2)`).
    fn refracted(&self, d: DVec3, n: DVec3, t: DVec3, eta: f64) -> RayDifferential {
        let c = -d.dot(n);
        let c_t = -t.dot(n);
        let mu = eta * c - c_t;
        let dt = |k: usize| {
            let (dd, dn) = (self.dd[k], self.dn[k]);
            let dc = -(dd.dot(n) + d.dot(dn));
            let dmu = if c_t > 0.0 {
                (eta - eta * eta * c / c_t) * dc
            } else {
                0.0
            };
            eta * dd + mu * dn + dmu * n
        };
        self.differential(dt(0), dt(1))
    }

    fn differential(&self, dir_dx: DVec3, dir_dy: DVec3) -> RayDifferential {
        RayDifferential {
            origin_dx: self.dp[0],
            dir_dx,
            origin_dy: self.dp[1],
            dir_dy,
        }
    }
}

/// `true` when something lies between the hit and the light.
fn shadowed<W: World + ?Sized>(world: &W, light: &Light, hit: &Hit, to_light: DVec3) -> bool {
    match *light {
        Light::Point { position, .. } => world.occluded(&hit.spawn_ray_to(position), 1.0),
        Light::Directional { .. } => world.occluded(&hit.spawn_ray(to_light), f64::INFINITY),
    }
}
