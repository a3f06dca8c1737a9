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
    /// [`World::occluded`] for many rays: `blocked[k]` for `rays[k]` up to `t_max[k]`.
    /// Worlds whose shapes walk coherent rays together (shadow rays from a pixel's samples
    /// toward one light) override it; the default asks ray by ray.
    ///
    /// # Panics
    /// When the three slices differ in length.
    fn occluded_packet(&self, rays: &[Ray], t_max: &[f64], blocked: &mut [bool]) {
        assert_eq!(rays.len(), t_max.len(), "a t_max for each ray");
        assert_eq!(rays.len(), blocked.len(), "an answer for each ray");
        for ((b, ray), &t) in blocked.iter_mut().zip(rays).zip(t_max) {
            *b = self.occluded(ray, t);
        }
    }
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

    /// [`Whitted::shade`] for the first hits of many rays at once: `out[k]` is the
    /// radiance along `rays[k]`, whose first hit is `hits[k]` (the background where it is
    /// `None`), bit for bit. The hits' shadow rays toward each light are asked of the
    /// world together ([`World::occluded_packet`]): for a pixel's samples they leave from
    /// nearby points toward one light, as coherent as rays come.
    ///
    /// # Panics
    /// When the three slices differ in length.
    pub fn shade_packet<W: World + ?Sized>(
        &self,
        world: &W,
        rays: &[Ray],
        hits: &[Option<Hit>],
        out: &mut [DVec3],
    ) {
        assert_eq!(rays.len(), hits.len(), "a hit (or none) for each ray");
        assert_eq!(rays.len(), out.len(), "a radiance for each ray");
        let answers = if self.shadows {
            self.shadow_answers(world, rays, hits)
        } else {
            Vec::new()
        };
        let mut next = answers.iter();
        for ((c, ray), hit) in out.iter_mut().zip(rays).zip(hits) {
            *c = match hit {
                Some(h) => self.shade_seeing(world, ray, h, 0, |_, _, _| {
                    !self.shadows || !*next.next().expect("an answer for each question")
                }),
                None => world.background(ray.dir),
            };
        }
    }

    /// Whether each shadow ray that shading `hits` asks about is blocked, in the order
    /// shading asks (hit by hit, light by light). Which rays those are does not depend on
    /// the answers or on the surface colour, so one shading pass without a colour finds
    /// them, answering each question "blocked" so that it skips every light's terms; they
    /// are then asked a light at a time.
    fn shadow_answers<W: World + ?Sized>(
        &self,
        world: &W,
        rays: &[Ray],
        hits: &[Option<Hit>],
    ) -> Vec<bool> {
        let lights = world.lights();
        let mut asked: Vec<(usize, Ray, f64)> = Vec::new();
        for (ray, hit) in rays.iter().zip(hits) {
            if let Some(h) = hit {
                let m = world.material(h.object_id);
                let ambient = world.ambient();
                phong(
                    m,
                    DVec3::ZERO,
                    h,
                    ray.dir,
                    ambient,
                    lights,
                    self.bump,
                    |i, h, l| {
                        let (r, t) = shadow_ray(&lights[i], h, l);
                        asked.push((i, r, t));
                        false
                    },
                );
            }
        }
        let mut blocked = vec![false; asked.len()];
        for light in 0..lights.len() {
            let at: Vec<usize> = (0..asked.len()).filter(|&q| asked[q].0 == light).collect();
            let rays: Vec<Ray> = at.iter().map(|&q| asked[q].1).collect();
            let t_max: Vec<f64> = at.iter().map(|&q| asked[q].2).collect();
            let mut answers = vec![false; at.len()];
            world.occluded_packet(&rays, &t_max, &mut answers);
            for (&q, b) in at.iter().zip(answers) {
                blocked[q] = b;
            }
        }
        blocked
    }

    fn shade_at<W: World + ?Sized>(&self, world: &W, ray: &Ray, hit: &Hit, depth: u32) -> DVec3 {
        let lights = world.lights();
        self.shade_seeing(world, ray, hit, depth, |i, h, l| {
            !self.shadows || !shadowed(world, &lights[i], h, l)
        })
    }

    /// [`Whitted::shade_at`] with `visible(light, hit, direction to light)` answering the
    /// shadow questions of the hit itself (its mirrored and refracted rays ask their own).
    fn shade_seeing<W: World + ?Sized>(
        &self,
        world: &W,
        ray: &Ray,
        hit: &Hit,
        depth: u32,
        visible: impl FnMut(usize, &Hit, DVec3) -> bool,
    ) -> DVec3 {
        let m = world.material(hit.object_id);
        let mut c = phong(
            m,
            world.albedo(hit),
            hit,
            ray.dir,
            world.ambient(),
            world.lights(),
            self.bump,
            visible,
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
    let (ray, t_max) = shadow_ray(light, hit, to_light);
    world.occluded(&ray, t_max)
}

/// The ray from `hit` toward `light` (in direction `to_light`) and how far it must stay
/// clear for the light to be seen.
fn shadow_ray(light: &Light, hit: &Hit, to_light: DVec3) -> (Ray, f64) {
    match *light {
        Light::Point { position, .. } => (hit.spawn_ray_to(position), 1.0),
        Light::Directional { .. } => (hit.spawn_ray(to_light), f64::INFINITY),
    }
}
