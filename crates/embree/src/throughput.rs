//! Ray throughput against Embree's, measured in one run (a benchmark, never asserted).

use std::time::Instant;

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::Serialize;
use texfrac_fractal::{Terrain, TerrainParams};
use texfrac_geometry::{Aabb, Bvh, Ray, Shape, Sphere, Transform, Transformed, TriangleMesh};

use crate::rt::{Device, EmbreeError, SceneBuilder};

/// One throughput measurement.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Throughput {
    /// What was traced.
    pub scene: String,
    /// Rays per run.
    pub rays: usize,
    /// Our rays per second (one thread, best of three runs), answering what
    /// `rtcIntersect1` answers: the distance, the primitive and its barycentric
    /// coordinates ([`Shape::basic_intersect`]).
    pub ours_per_s: f64,
    /// Our rays per second with the full hit record as well ([`Shape::intersect`]: unit
    /// geometric and shading normals, surface derivatives, an error bound), which Embree
    /// leaves to its caller.
    pub ours_full_per_s: f64,
    /// Embree's `rtcIntersect1` rays per second (one thread, best of three).
    pub embree_per_s: f64,
    /// `ours / embree`.
    pub ratio: f64,
    /// Hits each side found (a sanity check that both traced the same thing).
    pub hits: (usize, usize),
}

fn best_of_three(mut f: impl FnMut() -> usize) -> (f64, usize) {
    let mut best = f64::INFINITY;
    let mut hits = 0;
    for _ in 0..3 {
        let t0 = Instant::now();
        hits = std::hint::black_box(f());
        best = best.min(t0.elapsed().as_secs_f64());
    }
    (best, hits)
}

/// Seconds and hits of Embree, of us and of us with full hit records on the same rays
/// (best of three each).
struct Race {
    embree: (f64, usize),
    ours: (f64, usize),
    full: (f64, usize),
}

fn race(
    rays: &[Ray],
    embree: impl Fn(&Ray) -> bool,
    ours: impl Fn(&Ray) -> bool,
    full: impl Fn(&Ray) -> bool,
) -> Race {
    Race {
        embree: best_of_three(|| rays.iter().filter(|r| embree(r)).count()),
        ours: best_of_three(|| rays.iter().filter(|r| ours(r)).count()),
        full: best_of_three(|| rays.iter().filter(|r| full(r)).count()),
    }
}

impl Race {
    fn row(&self, scene: String, rays: usize) -> Throughput {
        let n = rays as f64;
        Throughput {
            scene,
            rays,
            ours_per_s: n / self.ours.0,
            ours_full_per_s: n / self.full.0,
            embree_per_s: n / self.embree.0,
            ratio: self.embree.0 / self.ours.0,
            hits: (self.ours.1, self.embree.1),
        }
    }
}

fn rays_at(center: DVec3, radius: f64, n: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let o = center
                + DVec3::new(
                    rng.random_range(-1.0..1.0),
                    1.5,
                    rng.random_range(-1.0..1.0),
                ) * radius;
            let target = center
                + DVec3::new(
                    rng.random_range(-1.0..1.0),
                    0.0,
                    rng.random_range(-1.0..1.0),
                ) * radius;
            let d = (target - o).normalize();
            Ray::new(o.as_vec3().as_dvec3(), d.as_vec3().as_dvec3())
        })
        .collect()
}

/// Single-ray throughput on a level-`levels` terrain (robust flag off and on) and on a
/// set of `spheres` spheres, ours against Embree's, `n` rays each, one thread.
pub fn measure(levels: u32, spheres: usize, n: usize) -> Result<Vec<Throughput>, EmbreeError> {
    let device = Device::new()?;
    let mut out = Vec::new();
    let p = TerrainParams::reference(levels);
    let m = Terrain::generate(&p).expect("valid terrain").mesh(2.0);
    let ours = TriangleMesh::from_f32(&m.positions, m.triangles.clone(), None).expect("valid mesh");
    let rays = rays_at(DVec3::ZERO, 1.0, n, 3);
    for robust in [false, true] {
        let mut b = SceneBuilder::new(&device, robust)?;
        b.triangles(&m.positions, &m.triangles)?;
        let scene = b.commit()?;
        let r = race(
            &rays,
            |r| scene.intersect(r.origin, r.dir, f32::INFINITY).is_some(),
            |r| ours.basic_intersect(r, f64::INFINITY).is_some(),
            |r| ours.intersect(r, f64::INFINITY).is_some(),
        );
        scene.check()?;
        out.push(r.row(
            format!(
                "terrain level {levels} ({} triangles), robust {}",
                m.triangles.len(),
                if robust { "on" } else { "off" }
            ),
            n,
        ));
    }
    // Spheres: random centres and radii in a unit cube; ours in a BVH over the spheres.
    let mut rng = Pcg64::seed_from_u64(5);
    let set: Vec<[f32; 4]> = (0..spheres)
        .map(|_| {
            [
                rng.random_range(-1.0f32..1.0),
                rng.random_range(-1.0f32..1.0),
                rng.random_range(-1.0f32..1.0),
                rng.random_range(0.01f32..0.05),
            ]
        })
        .collect();
    let shapes: Vec<Transformed<Sphere>> = set
        .iter()
        .map(|s| {
            Transformed::new(
                Sphere::new(f64::from(s[3])).expect("positive radius"),
                Transform::translate(DVec3::new(s[0].into(), s[1].into(), s[2].into()))
                    .expect("finite"),
            )
        })
        .collect();
    let bounds: Vec<Aabb> = shapes.iter().map(|s| s.bounds()).collect();
    let bvh = Bvh::build(&bounds);
    let mut b = SceneBuilder::new(&device, false)?;
    b.spheres(&set)?;
    let scene = b.commit()?;
    let rays = rays_at(DVec3::ZERO, 1.0, n, 4);
    let nearest = |r: &Ray| {
        let mut best = None;
        bvh.closest(r, f64::INFINITY, |i, tm| {
            let h = shapes[i as usize].basic_intersect(r, tm)?;
            best = Some((i, h));
            Some(h.t)
        });
        best
    };
    let r = race(
        &rays,
        |r| scene.intersect(r.origin, r.dir, f32::INFINITY).is_some(),
        |r| nearest(r).is_some(),
        |r| {
            nearest(r)
                .map(|(i, h)| shapes[i as usize].hit_record(r, &h))
                .is_some()
        },
    );
    out.push(r.row(format!("{spheres} spheres"), n));
    Ok(out)
}
