//! The height-field walk of grid meshes against the BVH reference: the same hits (face
//! and distance, bit for bit) and the same occlusion answers for every ray.

use glam::DVec3;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use texfrac_geometry::{Part, Ray, Shape, Transform, Transformed, TriangleMesh};

/// An `nx x nz` grid with uneven spacing and rough random heights, each cell split along a
/// random diagonal, each triangle left out with probability `holes` (cells with one
/// triangle or none, grid points no triangle uses).
fn grid(nx: usize, nz: usize, seed: u64, holes: f64) -> TriangleMesh {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut axis = |n: usize| {
        let mut v = vec![0.0f64];
        for _ in 0..n {
            let last = *v.last().unwrap();
            v.push(last + rng.random_range(0.2..1.0));
        }
        v
    };
    let (xs, zs) = (axis(nx), axis(nz));
    let mut positions = Vec::new();
    for &z in &zs {
        for &x in &xs {
            positions.push(DVec3::new(x, rng.random_range(-0.5..0.5) * 2.0, z));
        }
    }
    let w = (nx + 1) as u32;
    let mut triangles = Vec::new();
    for j in 0..nz as u32 {
        for i in 0..nx as u32 {
            let (a, b, c, d) = (
                j * w + i,
                j * w + i + 1,
                (j + 1) * w + i + 1,
                (j + 1) * w + i,
            );
            let pair = if rng.random_bool(0.5) {
                [[a, c, b], [a, d, c]]
            } else {
                [[a, d, b], [b, d, c]]
            };
            for t in pair {
                if !rng.random_bool(holes) {
                    triangles.push(t);
                }
            }
        }
    }
    TriangleMesh::new(positions, triangles, None).unwrap()
}

fn same(mesh: &TriangleMesh, ray: &Ray, t_max: f64) -> Result<(), TestCaseError> {
    let fast = mesh.basic_intersect(ray, t_max);
    let slow = mesh.intersect_reference(ray, t_max);
    match (&fast, &slow) {
        (None, None) => {}
        (Some(a), Some(b)) => {
            prop_assert_eq!(a.t.to_bits(), b.t.to_bits(), "{:?} vs {:?}", a, b);
            // Two faces can share the nearest point (an edge): then either is right.
            if a.part != b.part {
                prop_assert!(matches!((a.part, b.part), (Part::Face(_), Part::Face(_))));
            }
        }
        _ => prop_assert!(
            false,
            "fast {:?} vs reference {:?} for {:?}",
            fast,
            slow,
            ray
        ),
    }
    prop_assert_eq!(
        mesh.occluded(ray, t_max),
        mesh.occluded_reference(ray, t_max)
    );
    Ok(())
}

/// A ray of one of the walk's hard kinds: `kind` and `f` place and aim a random ray.
fn shaped_ray(
    b: texfrac_geometry::Aabb,
    o: [f64; 3],
    d: [f64; 3],
    kind: u8,
    f: f64,
) -> Option<Ray> {
    let mut o = DVec3::from(o);
    let mut d = DVec3::from(d);
    match kind {
        // From above, downward.
        0 => {
            o.y = b.max.y + 1.0 + 10.0 * f;
            d.y = -d.y.abs() - 0.05;
        }
        // Grazing, inside the height range.
        1 => {
            o.y = b.min.y + f * (b.max.y - b.min.y);
            d.y *= 0.02;
        }
        // Straight down at a random point (dir x = z = 0).
        2 => {
            o.y = b.max.y + 1.0;
            d = DVec3::NEG_Y;
        }
        // From below, upward.
        3 => {
            o.y = b.min.y - 1.0;
            d.y = d.y.abs() + 0.05;
        }
        // Axis-parallel, horizontal.
        4 => {
            o.y = b.min.y + f * (b.max.y - b.min.y);
            d = if f < 0.5 { DVec3::X } else { DVec3::NEG_Z };
        }
        _ => {}
    }
    (d.length_squared() > 0.0).then(|| Ray::new(o, d))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn the_walk_finds_what_the_bvh_finds(
        nx in 4usize..40, nz in 4usize..40, seed in 0u64..1000, holey in any::<bool>(),
        rays in prop::collection::vec(
            (prop::array::uniform3(-5.0f64..45.0), prop::array::uniform3(-1.0f64..1.0),
             0u8..6, 0.0f64..1.0),
            64),
    ) {
        let mesh = grid(nx, nz, seed, if holey { 0.15 } else { 0.0 });
        prop_assert!(mesh.is_height_field());
        for (o, d, kind, f) in rays {
            let Some(ray) = shaped_ray(mesh.bounds(), o, d, kind, f) else { continue };
            same(&mesh, &ray, f64::INFINITY)?;
            same(&mesh, &ray, 1.0 + 30.0 * f)?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// Grids of three levels of nodes (more than 8^2 cells a side), rays across
    /// all of them and grazing ones that cross many nodes before they hit.
    #[test]
    fn the_walk_finds_what_the_bvh_finds_on_deep_grids(
        nx in 60usize..300, nz in 60usize..300, seed in 0u64..1000,
        rays in prop::collection::vec(
            (prop::array::uniform3(-5.0f64..400.0), prop::array::uniform3(-1.0f64..1.0),
             0u8..6, 0.0f64..1.0),
            256),
    ) {
        let mesh = grid(nx, nz, seed, 0.05);
        prop_assert!(mesh.is_height_field());
        for (o, d, kind, f) in rays {
            let Some(ray) = shaped_ray(mesh.bounds(), o, d, kind, f) else { continue };
            same(&mesh, &ray, f64::INFINITY)?;
            same(&mesh, &ray, 10.0 + 300.0 * f)?;
        }
    }
}

#[test]
fn a_mesh_that_is_not_a_grid_keeps_its_bvh() {
    // A grid with one vertex nudged off its column is no longer a height field on a grid.
    let m = grid(8, 8, 1, 0.0);
    let mut p = m.positions().to_vec();
    p[10].x += 1e-3;
    let nudged = TriangleMesh::new(p, m.triangles().to_vec(), None).unwrap();
    assert!(m.is_height_field());
    assert!(!nudged.is_height_field());
}

#[test]
fn a_grid_point_with_two_heights_is_not_a_height_field() {
    // Every cell with its own four vertices (none shared): still one height at each grid
    // point, so still a height field; then one cell's copy of a corner is raised, and the
    // mesh keeps its BVH (the quadtree records one height per grid point).
    let m = grid(6, 6, 2, 0.0);
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for t in m.triangles() {
        let base = positions.len() as u32;
        positions.extend(t.iter().map(|&k| m.positions()[k as usize]));
        triangles.push([base, base + 1, base + 2]);
    }
    let split = TriangleMesh::new(positions.clone(), triangles.clone(), None).unwrap();
    assert!(split.is_height_field());
    // Grid point (1, 1) is a corner of four cells, so more than one copy of it exists.
    let axis = |f: fn(&DVec3) -> f64| {
        let mut v: Vec<f64> = m.positions().iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v[1]
    };
    let (x, z) = (axis(|p| p.x), axis(|p| p.z));
    let copies: Vec<usize> = (0..positions.len())
        .filter(|&k| positions[k].x == x && positions[k].z == z)
        .collect();
    assert!(copies.len() >= 2, "{copies:?}");
    positions[copies[0]].y += 0.25;
    let raised = TriangleMesh::new(positions, triangles, None).unwrap();
    assert!(!raised.is_height_field());
}

/// `basic_intersect_packet` against `basic_intersect` ray by ray: the same hit, bit for
/// bit (distance, face, barycentric coordinates); and `occluded_packet` against
/// `occluded`; each ray with its own distance (`t_max` scaled by a different factor). The
/// same for the mesh placed by a transform, whose packets are carried into object space
/// as its single rays are.
fn same_in_packets(mesh: &TriangleMesh, rays: &[Ray], t_max: f64) -> Result<(), TestCaseError> {
    let placed = Transformed::new(
        mesh.clone(),
        Transform::translate(DVec3::new(-3.0, 0.5, 7.0)).unwrap()
            * Transform::rotate(DVec3::new(0.3, 1.0, -0.2), 0.7).unwrap()
            * Transform::scale(DVec3::new(1.5, 0.8, 1.1)).unwrap(),
    );
    same_in_packets_of(mesh, rays, t_max)?;
    same_in_packets_of(&placed, rays, t_max)
}

fn same_in_packets_of(shape: &dyn Shape, rays: &[Ray], t_max: f64) -> Result<(), TestCaseError> {
    let limits: Vec<f64> = (0..rays.len())
        .map(|k| t_max * (0.25 + 0.05 * (k % 16) as f64))
        .collect();
    let mut blocked = vec![false; rays.len()];
    shape.occluded_packet(rays, &limits, &mut blocked);
    for ((ray, &b), &t) in rays.iter().zip(&blocked).zip(&limits) {
        prop_assert_eq!(b, shape.occluded(ray, t), "{:?} up to {}", ray, t);
    }
    let mut hits = vec![None; rays.len()];
    shape.basic_intersect_packet(rays, &limits, &mut hits);
    for ((ray, packed), &t) in rays.iter().zip(&hits).zip(&limits) {
        let alone = shape.basic_intersect(ray, t);
        let bits = |h: &Option<texfrac_geometry::BasicHit>| {
            h.map(|h| {
                (
                    h.t.to_bits(),
                    h.part,
                    h.uv.map(|uv| (uv.x.to_bits(), uv.y.to_bits())),
                )
            })
        };
        prop_assert_eq!(bits(packed), bits(&alone), "{:?} up to {}", ray, t);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Packets of the walk's hard rays going every way (so a packet splits by direction),
    /// and coherent fans from one point (a camera's tile), on shallow and deep grids.
    #[test]
    fn packets_find_what_single_rays_find(
        nx in 4usize..200, nz in 4usize..200, seed in 0u64..1000, holey in any::<bool>(),
        rays in prop::collection::vec(
            (prop::array::uniform3(-5.0f64..250.0), prop::array::uniform3(-1.0f64..1.0),
             0u8..6, 0.0f64..1.0),
            1..40),
        fan in (prop::array::uniform3(-5.0f64..250.0), prop::array::uniform3(-1.0f64..1.0),
                0u8..2, 0.0f64..1.0, 1e-4f64..0.2),
    ) {
        let mesh = grid(nx, nz, seed, if holey { 0.15 } else { 0.0 });
        prop_assert!(mesh.is_height_field());
        let b = mesh.bounds();
        let mixed: Vec<Ray> = rays
            .iter()
            .filter_map(|&(o, d, kind, f)| shaped_ray(b, o, d, kind, f))
            .collect();
        let (o, d, kind, f, spread) = fan;
        let coherent: Vec<Ray> = shaped_ray(b, o, d, kind, f)
            .map(|centre| {
                (0..64)
                    .map(|k| {
                        let (u, v) = ((k % 8) as f64 - 3.5, (k / 8) as f64 - 3.5);
                        let d = centre.dir + spread * DVec3::new(u, 0.3 * v, v);
                        Ray::new(centre.origin, d)
                    })
                    .collect()
            })
            .unwrap_or_default();
        for set in [&mixed, &coherent] {
            same_in_packets(&mesh, set, f64::INFINITY)?;
            same_in_packets(&mesh, set, 1.0 + 100.0 * f)?;
        }
    }
}
