//! Terrain: topology, determinism and the stated midpoint variances.

use std::collections::HashMap;

use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};
use texfrac_fractal::{Schedule, Terrain, TerrainParams};

fn params(levels: u32, h: f64, schedule: Schedule) -> TerrainParams {
    TerrainParams {
        levels,
        h,
        sigma: 0.4,
        schedule,
        seed: 77,
    }
}

/// Every interior edge is shared by exactly two triangles, every border edge by one; the
/// border edges are exactly those on the square's outline; Euler's V - E + F = 1 (a disc);
/// both triangles of a shared edge run it in opposite directions (consistent winding).
#[test]
fn mesh_is_a_consistently_wound_disc() {
    let m = Terrain::generate(&params(5, 0.8, Schedule::Paper))
        .unwrap()
        .mesh(3.0);
    let mut uses: HashMap<(u32, u32), Vec<(u32, u32)>> = HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            uses.entry((a.min(b), a.max(b))).or_default().push((a, b));
        }
    }
    let on_border = |v: u32| {
        let p = m.positions[v as usize];
        p[0].abs() == 1.5 || p[2].abs() == 1.5
    };
    let mut border = 0;
    for (&(a, b), dirs) in &uses {
        match dirs.len() {
            1 => {
                border += 1;
                let (pa, pb) = (m.positions[a as usize], m.positions[b as usize]);
                assert!(
                    on_border(a)
                        && on_border(b)
                        && (pa[0] == pb[0] && pa[0].abs() == 1.5
                            || pa[2] == pb[2] && pa[2].abs() == 1.5),
                    "open edge inside"
                );
            }
            2 => assert_eq!(dirs[0], (dirs[1].1, dirs[1].0), "inconsistent winding"),
            k => panic!("edge used {k} times"),
        }
    }
    assert_eq!(border, 4 * 32);
    let (v, e, f) = (m.positions.len(), uses.len(), m.triangles.len());
    assert_eq!(v as i64 - e as i64 + f as i64, 1);
}

/// No two vertices coincide, and every index is used.
#[test]
fn vertices_are_distinct_and_used() {
    let m = Terrain::generate(&params(6, 0.5, Schedule::Exact))
        .unwrap()
        .mesh(1.0);
    let mut keys: Vec<(u32, u32)> = m
        .positions
        .iter()
        .map(|p| (p[0].to_bits(), p[2].to_bits()))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    assert_eq!(keys.len(), m.positions.len());
    let mut used = vec![false; m.positions.len()];
    for t in &m.triangles {
        for &k in t {
            used[k as usize] = true;
        }
    }
    assert!(used.iter().all(|&u| u));
}

/// Identical bits on one thread and on two.
#[test]
fn identical_whatever_the_thread_count() {
    let p = params(8, 0.7, Schedule::Paper);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| Terrain::generate(&p).unwrap().mesh(5.0))
    };
    assert_eq!(run(1), run(2));
}

/// Check 4: The heights of level-n midpoints minus their ends' mean have the stated variance:
/// `sigma^2 (l/2)^(2h) c^2`, `l` the edge's length (1/2^(n-1) for horizontal and vertical
/// edges, sqrt 2 times that for diagonals), `c = 1` (paper) or `sqrt(1 - 2^(2h-2))`
/// (exact). Each midpoint has its own draw, so the normalised residuals of a level are
/// independent standard normals: their sum of squares is chi-squared (two-sided test at
/// 0.001 per level and edge direction) and, pooled, they pass Kolmogorov-Smirnov at 0.01.
/// The edge ends are found here from the grid, independently of the crate's bookkeeping.
#[test]
fn midpoint_residuals_have_the_stated_variance() {
    let levels = 7u32;
    let n = 1usize << levels;
    let w = n + 1;
    for schedule in [Schedule::Paper, Schedule::Exact] {
        for h in [0.3, 0.8] {
            let p = params(levels, h, schedule);
            let t = Terrain::generate(&p).unwrap();
            let z = t.heights();
            let c2 = match schedule {
                Schedule::Paper => 1.0,
                Schedule::Exact => 1.0 - 2f64.powf(2.0 * h - 2.0),
            };
            let mut pooled = Vec::new();
            for level in 1..=levels {
                let step = n >> level;
                let big = 2 * step;
                let l = 1.0 / (1u64 << (level - 1)) as f64;
                // [horizontal, vertical, diagonal]: (sum of squares, count)
                let mut acc = [(0.0f64, 0usize); 3];
                for j in (0..=n).step_by(step) {
                    for i in (0..=n).step_by(step) {
                        let (kind, a, b, len) = match (i % big != 0, j % big != 0) {
                            (false, false) => continue,
                            (true, false) => (0, (i - step, j), (i + step, j), l),
                            (false, true) => (1, (i, j - step), (i, j + step), l),
                            (true, true) => (
                                2,
                                (i - step, j - step),
                                (i + step, j + step),
                                l * std::f64::consts::SQRT_2,
                            ),
                        };
                        let var = p.sigma * p.sigma * (len / 2.0).powf(2.0 * h) * c2;
                        let res = z[j * w + i] - 0.5 * (z[a.1 * w + a.0] + z[b.1 * w + b.0]);
                        let q = res / var.sqrt();
                        acc[kind].0 += q * q;
                        acc[kind].1 += 1;
                        pooled.push(q);
                    }
                }
                for (kind, &(ss, count)) in acc.iter().enumerate() {
                    let c = ChiSquared::new(count as f64).unwrap();
                    let (lo, hi) = (c.inverse_cdf(5e-4), c.inverse_cdf(1.0 - 5e-4));
                    assert!(
                        ss >= lo && ss <= hi,
                        "{schedule:?} h = {h} level {level} edge kind {kind}: {ss:.1} of {count} outside [{lo:.1}, {hi:.1}]"
                    );
                }
            }
            pooled.sort_by(f64::total_cmp);
            let n01 = Normal::new(0.0, 1.0).unwrap();
            let k = pooled.len() as f64;
            let d = pooled
                .iter()
                .enumerate()
                .map(|(i, &x)| {
                    let f = n01.cdf(x);
                    (f - i as f64 / k).max((i + 1) as f64 / k - f)
                })
                .fold(0.0, f64::max);
            let crit = (-(0.005f64).ln() / 2.0).sqrt() / k.sqrt();
            assert!(d < crit, "{schedule:?} h = {h}: KS D = {d} >= {crit}");
        }
    }
}

/// Rougher terrain for smaller h: the variogram estimate on the grid follows h's order.
#[test]
fn roughness_follows_h() {
    let est: Vec<f64> = [0.2, 0.5, 0.8]
        .iter()
        .map(|&h| {
            let t = Terrain::generate(&params(9, h, Schedule::Exact)).unwrap();
            texfrac_fractal::hurst_grid(t.heights(), t.side())
        })
        .collect();
    println!("terrain grid estimates for h = 0.2, 0.5, 0.8: {est:?}");
    assert!(est[0] < est[1] && est[1] < est[2]);
}

#[test]
fn a_terrain_mesh_becomes_a_height_field_triangle_mesh_with_the_same_numbers() {
    use texfrac_fractal::geometry::glam::DVec3;
    use texfrac_fractal::geometry::{Ray, Shape, TriangleMesh};
    let p = TerrainParams {
        levels: 5,
        h: 0.7,
        sigma: 0.4,
        schedule: Schedule::Exact,
        seed: 9,
    };
    let m = Terrain::generate(&p).unwrap().mesh(3.0);
    let mesh = TriangleMesh::try_from(&m).unwrap();
    assert!(mesh.is_height_field());
    assert_eq!(mesh.triangles(), &m.triangles[..]);
    let widen = |v: &[f32; 3]| DVec3::from(v.map(f64::from));
    assert!(
        mesh.positions()
            .iter()
            .zip(&m.positions)
            .all(|(a, b)| *a == widen(b))
    );
    let normals = mesh.normals().unwrap();
    assert!(normals.iter().zip(&m.normals).all(|(a, b)| *a == widen(b)));
    // The quadtree walk the conversion enables answers as the BVH reference does.
    for k in 0..50 {
        let x = -1.4 + 2.8 * f64::from(k) / 49.0;
        let ray = Ray::new(
            DVec3::new(x, 5.0, 0.3 - x / 3.0),
            DVec3::new(0.1, -1.0, 0.05),
        );
        let walk = mesh.intersect(&ray, f64::INFINITY).map(|h| h.t);
        let reference = mesh.intersect_reference(&ray, f64::INFINITY).map(|h| h.t);
        assert_eq!(walk, reference, "ray {k}");
    }
    // A mesh whose public fields were emptied is refused, not accepted.
    let empty = texfrac_fractal::TerrainMesh {
        triangles: Vec::new(),
        ..m
    };
    assert!(TriangleMesh::try_from(&empty).is_err());
}
