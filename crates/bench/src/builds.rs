//! BVH builds against Embree 4's `rtcCommitScene` on the same primitives: a million random
//! spheres and a level-10 terrain's 2.1 million triangles. Both sides build on every
//! core (rayon's pool and Embree's own); Embree's time is the commit alone, after its
//! buffers are filled, and ours is `Bvh::build` over the primitives' boxes.

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use texfrac_embree::rt::{Device, SceneBuilder};
use texfrac_fractal::{Terrain, TerrainParams};
use texfrac_geometry::{Aabb, Bvh};

use crate::limits;
use crate::row::{Row, best_of, timed};

/// `n` random spheres `(x, y, z, r)` in the unit cube about the origin, radii 0.001 to
/// 0.005 (a million of them about as dense as the 10,000 of the ray rows).
fn spheres(n: usize) -> Vec<[f32; 4]> {
    let mut rng = Pcg64::seed_from_u64(11);
    let mut c = || rng.random_range(-1.0f32..1.0);
    (0..n)
        .map(|_| [c(), c(), c(), 0.003 + 0.002 * c()])
        .collect()
}

fn sphere_box(s: &[f32; 4]) -> Aabb {
    let c = DVec3::new(s[0].into(), s[1].into(), s[2].into());
    let r = DVec3::splat(s[3].into());
    Aabb::new(c - r, c + r)
}

fn triangle_box(p: &[[f32; 3]], t: &[u32; 3]) -> Aabb {
    let v = |i: u32| DVec3::from(p[i as usize].map(f64::from));
    Aabb::new(v(t[0]), v(t[1])).union(&Aabb::new(v(t[2]), v(t[2])))
}

/// One row: our build of `boxes` against Embree's commit of what `fill` attaches.
fn build_row(
    device: &Device,
    what: &str,
    boxes: &[Aabb],
    fill: impl Fn(&mut SceneBuilder<'_>),
) -> Row {
    let ours = best_of(3, || {
        timed(|| drop(std::hint::black_box(Bvh::build(boxes))))
    });
    let embree = best_of(3, || {
        let mut b = SceneBuilder::new(device, false).expect("an Embree scene");
        fill(&mut b);
        let mut scene = None;
        let t = timed(|| scene = Some(b.commit().expect("rtcCommitScene")));
        drop(scene);
        t
    });
    let n = boxes.len() as f64;
    let (ours_rate, embree_rate) = (n / ours / 1e6, n / embree / 1e6);
    eprintln!("bench: build {what}: texfrac {ours:.3} s, Embree {embree:.3} s");
    let what = format!("BVH build, {what}, vs rtcCommitScene ({ours:.3} s vs {embree:.3} s)");
    Row::new("scenes at scale", what, ours_rate, embree_rate, "M prims/s")
        .target(">= 1.0 x Embree", ours_rate >= embree_rate)
        .limits(limits::BVH_BUILD)
}

/// The two build rows; none when Embree cannot run (said on stderr).
pub fn rows() -> Vec<Row> {
    let device = match Device::new() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("bench: BVH builds not measured: {e}");
            return Vec::new();
        }
    };
    let set = spheres(1_000_000);
    let boxes: Vec<Aabb> = set.iter().map(sphere_box).collect();
    let mut rows = vec![build_row(&device, "1,000,000 spheres", &boxes, |b| {
        b.spheres(&set).expect("spheres");
    })];
    let m = Terrain::generate(&TerrainParams::reference(10))
        .expect("valid terrain")
        .mesh(2.0);
    let boxes: Vec<Aabb> = m
        .triangles
        .iter()
        .map(|t| triangle_box(&m.positions, t))
        .collect();
    let what = format!("{} triangles of a level-10 terrain", m.triangles.len());
    rows.push(build_row(&device, &what, &boxes, |b| {
        b.triangles(&m.positions, &m.triangles).expect("triangles");
    }));
    rows
}
