//! The ray-tracing renderer: one or more rays a pixel, rows in parallel.

use std::sync::atomic::{AtomicU64, Ordering};

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use rayon::prelude::*;
use texfrac_framebuffer::{Framebuffer, Pixel};
use texfrac_geometry::{Bvh, Camera, Hit, Ray, RayDifferential};
use texfrac_scene::{RenderSettings, Scene};
use texfrac_shading::{Whitted, World};

use crate::{Control, RenderError, RenderStats, SceneWorld, prepare};

/// Splits `spp` samples into an `nx x ny` grid of strata with `nx * ny = spp`, as close to
/// square as the factors of `spp` allow (16 -> 4 x 4, 8 -> 2 x 4, 7 -> 1 x 7).
pub fn strata(spp: u32) -> (u32, u32) {
    let spp = spp.max(1);
    let nx = (1..=spp.isqrt())
        .rev()
        .find(|d| spp.is_multiple_of(*d))
        .unwrap_or(1);
    (nx, spp / nx)
}

/// SplitMix64 finaliser: decorrelates per-pixel seeds.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Renders `scene` at its settings by Whitted ray tracing: the whole image, or the
/// [`Control::window`] asked for.
///
/// Each pixel's AOVs (depth, normal, uv, id) come from the ray through its centre. With
/// `spp = 1` that ray's radiance is the colour; otherwise the colour is the mean of `spp`
/// stratified jittered samples, the jitter drawn from a PCG32 stream seeded by the
/// scene's seed and the pixel's index in the whole image, so the image is bit-identical
/// on every run, for any number of threads and in any window. Where some object's shape
/// walks coherent rays together (a height field) and there are at least sixteen samples
/// a pixel, they are traced sixteen at a time, their first hits and then their shadow
/// rays found together, with the same bits as one by one (tested).
/// Progress counts rows; cancelling is checked before each pixel.
pub(crate) fn render(
    scene: &Scene,
    control: &Control<'_>,
) -> Result<(Framebuffer, RenderStats), RenderError> {
    let (camera, tracer) = prepare(scene)?;
    let window = control.pixels(&scene.settings)?;
    let world = control.world(scene);
    // The world is built (its BVH takes a while for many objects): no rows yet.
    control.report(0, u64::from(window.height), "rows");
    let done = AtomicU64::new(0);
    let non_finite = AtomicU64::new(0);
    // A cancelled row yields None, which ends the collection early: filling the rest of a
    // large image with background only to throw it away would delay the exit by seconds.
    // One row a job: rows differ in cost many times over (sky against a mirror), and
    // rayon otherwise hands each thread a few long runs of rows that cannot be shared.
    // Pixels keep their coordinates in the whole image (their rays and their jitter's
    // seed come from them), so a window's pixels are the whole image's.
    let (columns, rows) = (
        window.x..window.x + window.width,
        window.y..window.y + window.height,
    );
    let rows: Option<Vec<Vec<Pixel>>> = rows
        .into_par_iter()
        .with_max_len(1)
        .map(|y| {
            let row = columns
                .clone()
                .map(|x| {
                    (!control.cancelled())
                        .then(|| pixel(&world, &camera, &tracer, x, y, &non_finite))
                })
                .collect::<Option<Vec<Pixel>>>()?;
            control.report(
                done.fetch_add(1, Ordering::Relaxed) + 1,
                u64::from(window.height),
                "rows",
            );
            Some(row)
        })
        .collect();
    let rows = rows.ok_or(RenderError::Cancelled)?;
    let pixels = rows.into_iter().flatten().collect();
    let fb = Framebuffer::from_pixels(window.width, window.height, pixels);
    let spp = scene.settings.spp;
    let extra = if spp > 1 { u64::from(spp) } else { 0 };
    let stats = RenderStats {
        primary_rays: window.pixels() as u64 * (1 + extra),
        pieces: 0,
        non_finite: non_finite.into_inner(),
    };
    Ok((fb, stats))
}

fn pixel(
    world: &SceneWorld<'_>,
    camera: &Camera,
    tracer: &Whitted,
    x: u32,
    y: u32,
    non_finite: &AtomicU64,
) -> Pixel {
    let s = world.scene().settings;
    let (px, py) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
    let ray = camera.ray_through(px, py);
    let diff = camera.ray_differential(px, py);
    let hit = world.shading_hit_with(&ray, f64::INFINITY, Some(&diff));
    let mut out = Pixel::BACKGROUND;
    if let Some(h) = &hit {
        out.depth = h.t as f32;
        out.normal = h.ns.as_vec3().to_array();
        out.uv = h.uv.as_vec2().to_array();
        out.id = h.object_id + 1;
    }
    let color = if s.spp == 1 {
        match &hit {
            Some(h) => tracer.shade(world, &ray, h),
            None => world.background(ray.dir),
        }
    } else {
        // Each sample stands for a sub-pixel: its footprint is the pixel's over sqrt(spp).
        let diff = diff.scaled(1.0 / f64::from(s.spp).sqrt());
        // Packets pay only when full: of 8 samples they saved 4% of the instructions on
        // the terrain figure but took 14% longer, of 4 they cost 5% more and 25% longer.
        let sum = if world.packets_pay() && s.spp >= Bvh::PACKET as u32 {
            let mut hits = [const { None }; Bvh::PACKET];
            let mut packets = Samples::new(world, tracer, &diff, ray, &mut hits);
            each_sample(camera, &s, x, y, |r| packets.push(r));
            packets.sum()
        } else {
            let mut sum = DVec3::ZERO;
            each_sample(camera, &s, x, y, |r| {
                sum += tracer.radiance_with(world, &r, &diff);
            });
            sum
        };
        sum / f64::from(s.spp)
    };
    out.color = if color.is_finite() {
        color.as_vec3().to_array()
    } else {
        non_finite.fetch_add(1, Ordering::Relaxed);
        [0.0; 3]
    };
    out
}

/// Calls `sample(ray)` for the `spp` stratified jittered sample rays of pixel `(x, y)`,
/// strata row by row, each drawing its x and then its y offset from the pixel's own PCG32
/// stream.
#[inline(always)]
fn each_sample(camera: &Camera, s: &RenderSettings, x: u32, y: u32, mut sample: impl FnMut(Ray)) {
    let (nx, ny) = strata(s.spp);
    let index = u64::from(y) * u64::from(s.width) + u64::from(x);
    let mut rng = Pcg32::seed_from_u64(mix(s.seed ^ mix(index)));
    for j in 0..ny {
        for i in 0..nx {
            let px = f64::from(x) + (f64::from(i) + rng.random::<f64>()) / f64::from(nx);
            let py = f64::from(y) + (f64::from(j) + rng.random::<f64>()) / f64::from(ny);
            sample(camera.ray_through(px, py));
        }
    }
}

/// A pixel's samples traced sixteen at a time: their first hits found together, then
/// those hits' shadow rays (a pixel's samples are as coherent as rays come), their
/// radiance summed in the order they come. The same bits as tracing them one by one.
struct Samples<'a, 'w> {
    world: &'a SceneWorld<'w>,
    tracer: &'a Whitted,
    diff: &'a RayDifferential,
    rays: [Ray; Bvh::PACKET],
    n: usize,
    hits: &'a mut [Option<Hit>; Bvh::PACKET],
    colours: [DVec3; Bvh::PACKET],
    sum: DVec3,
}

impl<'a, 'w> Samples<'a, 'w> {
    /// No samples yet; `any` fills the packet's slots until samples do, `hits` is where
    /// their hit records go (kept outside: sixteen of them are 5 kB, not to be moved).
    fn new(
        world: &'a SceneWorld<'w>,
        tracer: &'a Whitted,
        diff: &'a RayDifferential,
        any: Ray,
        hits: &'a mut [Option<Hit>; Bvh::PACKET],
    ) -> Self {
        Samples {
            world,
            tracer,
            diff,
            rays: [any; Bvh::PACKET],
            n: 0,
            hits,
            colours: [DVec3::ZERO; Bvh::PACKET],
            sum: DVec3::ZERO,
        }
    }

    fn push(&mut self, ray: Ray) {
        self.rays[self.n] = ray;
        self.n += 1;
        if self.n == Bvh::PACKET {
            self.trace();
        }
    }

    /// Traces the samples held and adds their radiance to the sum.
    fn trace(&mut self) {
        let (rays, n) = (&self.rays[..self.n], self.n);
        self.world
            .shading_hits(rays, self.diff, &mut self.hits[..n]);
        (self.tracer).shade_packet(self.world, rays, &self.hits[..n], &mut self.colours[..n]);
        for c in &self.colours[..n] {
            self.sum += *c;
        }
        self.n = 0;
    }

    /// The sum of the radiance of every sample pushed.
    fn sum(mut self) -> DVec3 {
        if self.n > 0 {
            self.trace();
        }
        self.sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pixel's samples traced in packets (16 and 17 samples: one packet full, then one
    /// of a single sample) sum to the bits of tracing them one by one.
    #[test]
    fn packets_of_samples_give_the_one_by_one_colour() {
        let mut scene = texfrac_scene::figure("terrain-raytrace")
            .unwrap()
            .scene()
            .unwrap();
        for spp in [16, 17] {
            scene
                .override_settings(Some(24), Some(24), Some(spp))
                .unwrap();
            let world = SceneWorld::new(&scene);
            assert!(world.packets_pay());
            let (camera, tracer) = crate::prepare(&scene).unwrap();
            let s = scene.settings;
            let non_finite = AtomicU64::new(0);
            for (x, y) in [(3, 20), (12, 12), (23, 0)] {
                let packed = pixel(&world, &camera, &tracer, x, y, &non_finite);
                let (px, py) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                let diff = camera
                    .ray_differential(px, py)
                    .scaled(1.0 / f64::from(spp).sqrt());
                let mut sum = DVec3::ZERO;
                each_sample(&camera, &s, x, y, |r| {
                    sum += tracer.radiance_with(&world, &r, &diff)
                });
                let alone = (sum / f64::from(spp)).as_vec3().to_array();
                assert_eq!(
                    packed.color.map(f32::to_bits),
                    alone.map(f32::to_bits),
                    "{x}, {y}"
                );
            }
        }
    }

    #[test]
    fn strata_factor_exactly() {
        assert_eq!(strata(1), (1, 1));
        assert_eq!(strata(16), (4, 4));
        assert_eq!(strata(8), (2, 4));
        assert_eq!(strata(7), (1, 7));
        assert_eq!(strata(12), (3, 4));
    }
}
