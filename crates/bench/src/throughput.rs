//! The rows against Embree 4: ray throughput on one thread, measured in one run.
//!
//! Both sides get the same rays, rounded to f32 first (Embree stores rays in single
//! precision), and answer the same question: the nearest hit's distance and primitive
//! ([`Shape::basic_intersect`] against `rtcIntersect1`), or whether anything blocks a
//! shadow ray ([`Shape::occluded`] against `rtcOccluded1`).

use std::time::Instant;

use embree4_rs::geometry::UserGeometry;
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::Serialize;
use texfrac_fractal::{Terrain, TerrainParams};
use texfrac_geometry::{
    Aabb, Bvh, Camera, Cone, Cylinder, Ray, Shape, Sphere, Transform, Transformed, TriangleMesh,
};

use texfrac_embree::rt::{Device, EmbreeError, Scene, SceneBuilder, f32_exact, single_ray};
use texfrac_embree::user::OurShape;

/// One throughput measurement.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Throughput {
    /// What was traced.
    pub scene: String,
    /// Which rays: `random`, `camera` (a camera's primary rays, in 8 x 8-pixel tiles),
    /// `shadow` (from the camera rays' hits toward a light).
    pub rays: &'static str,
    /// Embree's call: `rtcIntersect1`, `rtcOccluded1`, `rtcIntersect8`, `rtcOccluded8`, or
    /// `rtcIntersect1, user geometry` (our shapes' own tests under Embree's BVH).
    pub query: &'static str,
    /// Rays per run.
    pub count: usize,
    /// Our rays per second (one thread, best of three runs).
    pub ours_per_s: f64,
    /// Our rays per second with the full hit record as well ([`Shape::intersect`]: unit
    /// geometric and shading normals, surface derivatives, an error bound), which Embree
    /// leaves to its caller; `None` for shadow rays.
    pub ours_full_per_s: Option<f64>,
    /// Embree's rays per second (one thread, best of three).
    pub embree_per_s: f64,
    /// `ours / embree`.
    pub ratio: f64,
    /// Hits each side found (a sanity check that both traced the same thing).
    pub hits: (usize, usize),
}

impl Throughput {
    /// One line: scene, rays, both rates and the ratio.
    pub fn summary(&self) -> String {
        format!(
            "{}, {} rays: texfrac {:.2} M rays/s{}, Embree ({}) {:.2} M rays/s, ratio {:.3}; hits {} / {}",
            self.scene,
            self.rays,
            self.ours_per_s / 1e6,
            self.ours_full_per_s.map_or(String::new(), |f| format!(
                " ({:.2} with hit records)",
                f / 1e6
            )),
            self.query,
            self.embree_per_s / 1e6,
            self.ratio,
            self.hits.0,
            self.hits.1
        )
    }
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

/// Seconds and hits of Embree, of us and (for nearest-hit queries) of us with full hit
/// records, each the best of three.
struct Race {
    embree: (f64, usize),
    ours: (f64, usize),
    full: Option<(f64, usize)>,
}

impl Race {
    fn row(
        &self,
        scene: &str,
        rays: &'static str,
        query: &'static str,
        count: usize,
    ) -> Throughput {
        let n = count as f64;
        Throughput {
            scene: scene.to_owned(),
            rays,
            query,
            count,
            ours_per_s: n / self.ours.0,
            ours_full_per_s: self.full.map(|f| n / f.0),
            embree_per_s: n / self.embree.0,
            ratio: self.embree.0 / self.ours.0,
            hits: (self.ours.1, self.embree.1),
        }
    }
}

/// Times nearest-hit queries on `rays`: Embree's, ours, ours with hit records.
fn race(
    rays: &[Ray],
    embree: impl Fn(&Ray) -> bool,
    ours: impl Fn(&Ray) -> bool,
    full: impl Fn(&Ray) -> bool,
) -> Race {
    Race {
        embree: best_of_three(|| rays.iter().filter(|r| embree(r)).count()),
        ours: best_of_three(|| rays.iter().filter(|r| ours(r)).count()),
        full: Some(best_of_three(|| rays.iter().filter(|r| full(r)).count())),
    }
}

/// Rays from a square `1.5 radius` above `center` to random points of the square at its
/// height: steep, incoherent rays.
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
            f32_exact(Ray::new(o, (target - o).normalize()))
        })
        .collect()
}

/// The primary rays of a square image about `n` pixels from a camera low over the
/// terrain's edge looking across it, in 8 x 8-pixel tiles (row by row inside a tile), so
/// eight consecutive rays are one row of a tile: the packets of `rtcIntersect8`.
pub fn camera_rays(n: usize) -> Vec<Ray> {
    tiled_rays(
        DVec3::new(-0.3, 0.45, -1.25),
        DVec3::new(0.1, 0.0, 0.4),
        55.0,
        n,
    )
}

/// The primary rays of a square image about `n` pixels from `eye` looking at `target`
/// with a vertical field of `fov` degrees, in 8 x 8-pixel tiles as [`camera_rays`].
fn tiled_rays(eye: DVec3, target: DVec3, fov: f64, n: usize) -> Vec<Ray> {
    let side = ((n as f64).sqrt() as u32).next_multiple_of(8).max(8);
    let camera = Camera::look_at(eye, target, DVec3::Y, fov.to_radians(), side, side)
        .expect("a valid camera");
    let mut rays = Vec::with_capacity((side * side) as usize);
    for ty in (0..side).step_by(8) {
        for tx in (0..side).step_by(8) {
            for y in ty..ty + 8 {
                for x in tx..tx + 8 {
                    rays.push(f32_exact(camera.primary_ray(x, y)));
                }
            }
        }
    }
    rays
}

/// Embree's nearest hits of `rays` eight at a time, coherent; how many hit.
fn embree_packets(scene: &Scene, rays: &[Ray]) -> usize {
    let mut pairs = [(DVec3::ZERO, DVec3::ZERO); 8];
    rays.chunks(8)
        .map(|c| {
            for (p, r) in pairs.iter_mut().zip(c) {
                *p = (r.origin, r.dir);
            }
            let hits = scene.intersect8(&pairs[..c.len()], f32::INFINITY, true);
            hits.iter().filter(|h| h.is_some()).count()
        })
        .sum()
}

/// Where the light of the shadow rays is: low, so the rays are long and graze the terrain.
const LIGHT: DVec3 = DVec3::new(2.5, 1.2, 1.5);

/// Shadow rays from the hits of `primary` on `mesh` toward [`LIGHT`], each with its
/// distance to the light. They leave from a thousandth above the hit along its normal
/// (before rounding to f32, which could otherwise put an origin under the surface for
/// either side).
fn shadow_rays(mesh: &TriangleMesh, primary: &[Ray]) -> Vec<(Ray, f64)> {
    primary
        .iter()
        .filter_map(|r| mesh.intersect(r, f64::INFINITY))
        .map(|h| {
            let o = h.p + 1e-3 * h.ng;
            let ray = f32_exact(Ray::new(o, (LIGHT - o).normalize()));
            let t = (LIGHT - ray.origin).length();
            (ray, t)
        })
        .collect()
}

/// Single-ray throughput on a level-`levels` terrain: random rays (Embree's robust flag
/// off and on), a camera's rays (also as Embree packets of eight) and shadow rays; then on
/// `spheres` spheres and on as many mixed quadrics; `n` rays a set, one thread.
pub fn measure(levels: u32, spheres: usize, n: usize) -> Result<Vec<Throughput>, EmbreeError> {
    let device = Device::new()?;
    let mut out = terrain_rows(&device, levels, n)?;
    out.extend(sphere_rows(&device, spheres, n)?);
    out.push(quadrics_row(spheres, n));
    Ok(out)
}

fn terrain_rows(device: &Device, levels: u32, n: usize) -> Result<Vec<Throughput>, EmbreeError> {
    let mut out = Vec::new();
    let p = TerrainParams::reference(levels);
    let m = Terrain::generate(&p).expect("valid terrain").mesh(2.0);
    let ours = TriangleMesh::from_f32(&m.positions, m.triangles.clone(), None).expect("valid mesh");
    let name = format!("terrain level {levels} ({} triangles)", m.triangles.len());
    let random = rays_at(DVec3::ZERO, 1.0, n, 3);
    let camera = camera_rays(n);
    let shadow = shadow_rays(&ours, &camera);
    for robust in [false, true] {
        let mut b = SceneBuilder::new(device, robust)?;
        b.triangles(&m.positions, &m.triangles)?;
        let scene = b.commit()?;
        let nearest = |rays: &[Ray]| {
            race(
                rays,
                |r| scene.intersect(r.origin, r.dir, f32::INFINITY).is_some(),
                |r| ours.basic_intersect(r, f64::INFINITY).is_some(),
                |r| ours.intersect(r, f64::INFINITY).is_some(),
            )
        };
        let flag = if robust {
            "rtcIntersect1, robust"
        } else {
            "rtcIntersect1"
        };
        out.push(nearest(&random).row(&name, "random", flag, random.len()));
        if robust {
            scene.check()?;
            continue;
        }
        // The other sets against Embree's default (faster) build.
        let single = nearest(&camera);
        let mut hits = vec![None; camera.len()];
        let unlimited = vec![f64::INFINITY; camera.len()];
        out.push(single.row(&name, "camera", flag, camera.len()));
        // Embree takes the camera's rays eight at a time (a row of a tile); our packet
        // path takes the whole set and walks it sixteen rays at a time (two rows).
        let packets = Race {
            embree: best_of_three(|| embree_packets(&scene, &camera)),
            ours: best_of_three(|| {
                ours.basic_intersect_packet(&camera, &unlimited, &mut hits);
                hits.iter().filter(|h| h.is_some()).count()
            }),
            full: None,
        };
        out.push(packets.row(&name, "camera", "rtcIntersect8, coherent", camera.len()));
        let occluded = Race {
            embree: best_of_three(|| {
                shadow
                    .iter()
                    .filter(|(r, t)| scene.occluded(r.origin, r.dir, *t as f32))
                    .count()
            }),
            ours: best_of_three(|| shadow.iter().filter(|(r, t)| ours.occluded(r, *t)).count()),
            full: None,
        };
        out.push(occluded.row(&name, "shadow", "rtcOccluded1", shadow.len()));
        // Shadow rays in packets as the camera's: Embree eight at a time, ours sixteen.
        let (pairs, limits): (Vec<(DVec3, DVec3)>, Vec<f64>) =
            shadow.iter().map(|(r, t)| ((r.origin, r.dir), *t)).unzip();
        let limits32: Vec<f32> = limits.iter().map(|&t| t as f32).collect();
        let shadow_rays: Vec<Ray> = shadow.iter().map(|(r, _)| *r).collect();
        let mut blocked = vec![false; shadow.len()];
        let occluded_packets = Race {
            embree: best_of_three(|| {
                pairs
                    .chunks(8)
                    .zip(limits32.chunks(8))
                    .map(|(p, t)| scene.occluded8(p, t, true).iter().filter(|&&b| b).count())
                    .sum()
            }),
            ours: best_of_three(|| {
                ours.occluded_packet(&shadow_rays, &limits, &mut blocked);
                blocked.iter().filter(|&&b| b).count()
            }),
            full: None,
        };
        out.push(occluded_packets.row(&name, "shadow", "rtcOccluded8, coherent", shadow.len()));
        scene.check()?;
    }
    Ok(out)
}

/// `n` random spheres (centres in the unit cube about the origin, radii 0.01 to 0.05) as
/// `(x, y, z, r)`.
fn random_spheres(n: usize, seed: u64) -> Vec<[f32; 4]> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            [
                rng.random_range(-1.0f32..1.0),
                rng.random_range(-1.0f32..1.0),
                rng.random_range(-1.0f32..1.0),
                rng.random_range(0.01f32..0.05),
            ]
        })
        .collect()
}

/// Nearest hit of `ray` among `shapes` through `bvh`.
fn nearest_in<S: Shape>(
    bvh: &Bvh,
    shapes: &[S],
    ray: &Ray,
) -> Option<(u32, texfrac_geometry::BasicHit)> {
    let mut best = None;
    bvh.closest(ray, f64::INFINITY, |i, tm| {
        let h = shapes[i as usize].basic_intersect(ray, tm)?;
        best = Some((i, h));
        Some(h.t)
    });
    best
}

/// Spheres in our BVH (each a sphere placed by a translation) against Embree's
/// `SPHERE_POINT` geometry: random rays, then a camera's rays, singly and then ours in
/// packets of sixteen through [`Bvh::closest_packet`].
fn sphere_rows(device: &Device, spheres: usize, n: usize) -> Result<Vec<Throughput>, EmbreeError> {
    let set = random_spheres(spheres, 5);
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
    let mut b = SceneBuilder::new(device, false)?;
    b.spheres(&set)?;
    let scene = b.commit()?;
    let name = format!("{spheres} spheres");
    let nearest = |rays: &[Ray]| {
        race(
            rays,
            |r| scene.intersect(r.origin, r.dir, f32::INFINITY).is_some(),
            |r| nearest_in(&bvh, &shapes, r).is_some(),
            |r| {
                nearest_in(&bvh, &shapes, r)
                    .map(|(i, h)| shapes[i as usize].hit_record(r, &h))
                    .is_some()
            },
        )
    };
    let random = rays_at(DVec3::ZERO, 1.0, n, 4);
    let mut out = vec![nearest(&random).row(&name, "random", "rtcIntersect1", n)];
    // A camera outside the cube of spheres, the cube filling its view.
    let camera = tiled_rays(DVec3::new(0.6, 0.8, -3.2), DVec3::ZERO, 38.0, n);
    let single = nearest(&camera);
    out.push(single.row(&name, "camera", "rtcIntersect1", camera.len()));
    // Embree's packets are no peer here: this build's `rtcIntersect8` on spheres jumps to
    // address -1 once its tree has an inner node (more than four spheres). Our packets
    // race the same run's `rtcIntersect1` timing.
    let mut found = [None; Bvh::PACKET];
    let packets = Race {
        embree: single.embree,
        ours: best_of_three(|| {
            camera
                .chunks(Bvh::PACKET)
                .map(|c| {
                    let test = |k: usize, i: u32, tm| {
                        shapes[i as usize].basic_intersect(&c[k], tm).map(|h| h.t)
                    };
                    bvh.closest_packet(c, &[f64::INFINITY; Bvh::PACKET], test, &mut found);
                    found[..c.len()].iter().filter(|h| h.is_some()).count()
                })
                .sum()
        }),
        full: None,
    };
    out.push(packets.row(&name, "camera", "rtcIntersect1, our packets", camera.len()));
    scene.check()?;
    Ok(out)
}

/// `n` spheres, capped cylinders and capped cones (in turn), each under a random
/// rotation, a scale of 0.01 to 0.05 (up to 2:1 between axes) and a translation into the
/// unit cube about the origin.
pub fn random_quadrics(n: usize, seed: u64) -> Vec<Transformed<Box<dyn Shape>>> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n)
        .map(|k| {
            let shape: Box<dyn Shape> = match k % 3 {
                0 => Box::new(Sphere::new(1.0).expect("valid")),
                1 => Box::new(Cylinder::new(1.0, 2.0).expect("valid")),
                _ => Box::new(Cone::new(1.0, 0.3, 2.0).expect("valid")),
            };
            let mut unit = || rng.random_range(-1.0..1.0);
            let axis = DVec3::new(unit(), unit(), unit()).normalize_or(DVec3::Y);
            let angle = std::f64::consts::PI * unit();
            let at = DVec3::new(unit(), unit(), unit());
            let s = rng.random_range(0.01..0.05);
            let scale = DVec3::new(
                s,
                s * rng.random_range(0.5..1.0),
                s * rng.random_range(0.5..1.0),
            );
            let place = Transform::translate(at).expect("finite")
                * Transform::rotate(axis, angle).expect("finite")
                * Transform::scale(scale).expect("positive");
            Transformed::new(shape, place)
        })
        .collect()
}

/// Mixed quadrics: our BVH against Embree's over the same shapes as user geometry (one
/// geometry a shape, as a scene file's objects are), each side calling our exact tests.
fn quadrics_row(count: usize, n: usize) -> Throughput {
    let shapes = random_quadrics(count, 6);
    let bounds: Vec<Aabb> = shapes.iter().map(|s| s.bounds()).collect();
    let bvh = Bvh::build(&bounds);
    let device = embree4_rs::Device::try_new(None).expect("an Embree device");
    let es = embree4_rs::Scene::try_new(device, embree4_rs::SceneOptions::default())
        .expect("an Embree scene");
    let data: Vec<OurShape<'_>> = shapes
        .iter()
        .map(|s| OurShape {
            shape: s as &dyn Shape,
            basic: true,
        })
        .collect();
    let mut geoms = Vec::new();
    for d in &data {
        let g = UserGeometry::try_new(&es.device, d).expect("user geometry");
        es.attach_geometry(&g).expect("attached");
        geoms.push(g);
    }
    let es = es.commit().expect("committed");
    let rays = rays_at(DVec3::ZERO, 1.0, n, 7);
    let r = race(
        &rays,
        |r| {
            let rt = single_ray(r.origin, r.dir, f32::INFINITY);
            matches!(es.intersect_1(rt, None), Ok(Some(_)))
        },
        |r| nearest_in(&bvh, &shapes, r).is_some(),
        |r| {
            nearest_in(&bvh, &shapes, r)
                .map(|(i, h)| shapes[i as usize].hit_record(r, &h))
                .is_some()
        },
    );
    drop(es);
    drop(geoms);
    r.row(
        &format!("{count} mixed quadrics, randomly placed"),
        "random",
        "rtcIntersect1, user geometry",
        n,
    )
}
