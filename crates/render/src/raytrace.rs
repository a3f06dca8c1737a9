//! The ray-tracing renderer: one or more rays a pixel, rows in parallel.

use std::sync::atomic::{AtomicU64, Ordering};

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use rayon::prelude::*;
use texfrac_framebuffer::{Framebuffer, Pixel};
use texfrac_geometry::Camera;
use texfrac_scene::Scene;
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

/// Renders `scene` at its settings by Whitted ray tracing.
///
/// Each pixel's AOVs (depth, normal, uv, id) come from the ray through its centre. With
/// `spp = 1` that ray's radiance is the colour; otherwise the colour is the mean of `spp`
/// stratified jittered samples, the jitter drawn from a PCG32 stream seeded by the
/// scene's seed and the pixel index, so the image is bit-identical on every run and for
/// any number of threads. Progress counts rows; cancelling is checked before each pixel.
pub(crate) fn render(
    scene: &Scene,
    control: &Control<'_>,
) -> Result<(Framebuffer, RenderStats), RenderError> {
    let s = scene.settings;
    let (camera, tracer) = prepare(scene)?;
    let world = control.world(scene);
    let done = AtomicU64::new(0);
    let non_finite = AtomicU64::new(0);
    // A cancelled row yields None, which ends the collection early: filling the rest of a
    // large image with background only to throw it away would delay the exit by seconds.
    let rows: Option<Vec<Vec<Pixel>>> = (0..s.height)
        .into_par_iter()
        .map(|y| {
            let row = (0..s.width)
                .map(|x| {
                    (!control.cancelled())
                        .then(|| pixel(&world, &camera, &tracer, x, y, &non_finite))
                })
                .collect::<Option<Vec<Pixel>>>()?;
            control.report(
                done.fetch_add(1, Ordering::Relaxed) + 1,
                u64::from(s.height),
                "rows",
            );
            Some(row)
        })
        .collect();
    let rows = rows.ok_or(RenderError::Cancelled)?;
    let fb = Framebuffer::from_pixels(s.width, s.height, rows.into_iter().flatten().collect());
    let extra = if s.spp > 1 { u64::from(s.spp) } else { 0 };
    let stats = RenderStats {
        primary_rays: u64::from(s.width) * u64::from(s.height) * (1 + extra),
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
        let (nx, ny) = strata(s.spp);
        // Each sample stands for a sub-pixel: its footprint is the pixel's over sqrt(spp).
        let diff = diff.scaled(1.0 / f64::from(s.spp).sqrt());
        let index = u64::from(y) * u64::from(s.width) + u64::from(x);
        let mut rng = Pcg32::seed_from_u64(mix(s.seed ^ mix(index)));
        let mut sum = DVec3::ZERO;
        for j in 0..ny {
            for i in 0..nx {
                let px = f64::from(x) + (f64::from(i) + rng.random::<f64>()) / f64::from(nx);
                let py = f64::from(y) + (f64::from(j) + rng.random::<f64>()) / f64::from(ny);
                sum += tracer.radiance_with(world, &camera.ray_through(px, py), &diff);
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strata_factor_exactly() {
        assert_eq!(strata(1), (1, 1));
        assert_eq!(strata(16), (4, 4));
        assert_eq!(strata(8), (2, 4));
        assert_eq!(strata(7), (1, 7));
        assert_eq!(strata(12), (3, 4));
    }
}
