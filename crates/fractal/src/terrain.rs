//! Fractal terrain by triangle midpoint subdivision (the paper's Figure 1).

use std::collections::HashMap;

use glam::DVec3;
use rayon::prelude::*;
use texfrac_geometry::{GeometryError, TriangleMesh};

use crate::lattice::{self, lattice_point};
use crate::schedule::{check_common, check_levels};
use crate::{FractalError, MAX_TERRAIN_LEVELS, Schedule, Tile, TileWindow};

/// A vertex of a terrain's grid, `(i, j)`.
pub type GridVertex = (usize, usize);

/// Parameters of a fractal terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainParams {
    /// Subdivision levels `L`: the square's two triangles become `2 * 4^L`.
    pub levels: u32,
    /// Hurst exponent, in `(0, 1)`; the surface's dimension is `3 - h`.
    pub h: f64,
    /// Height scale (world units): displacements are `sigma` times those of a unit square.
    pub sigma: f64,
    /// Variance schedule.
    pub schedule: Schedule,
    /// Seed.
    pub seed: u64,
}

impl TerrainParams {
    /// The terrain the project's benchmarks and cross-checks use at every size: `h =
    /// 0.8`, `sigma = 0.3`, the paper's schedule, seed 1.
    pub fn reference(levels: u32) -> Self {
        TerrainParams {
            levels,
            h: 0.8,
            sigma: 0.3,
            schedule: Schedule::Paper,
            seed: 1,
        }
    }
}

/// A terrain: heights on the `(2^L + 1) x (2^L + 1)` vertex grid of the unit square,
/// row-major (`j * (2^L + 1) + i` is the vertex at `(i, j) / 2^L`).
///
/// It is made by the paper's subdivision (Fournier, Fussell and Carpenter): the square is
/// cut into two triangles along the diagonal from `(0, 0)` to `(1, 1)`; every level splits
/// each triangle ABC at its edge midpoints R (on AB), S (on BC) and T (on CA) into ART,
/// TSC, RSB and RTS, and moves each new midpoint vertically (along gravity, so neighbours
/// agree) to the mean of its edge's two ends plus a Gaussian of standard deviation
/// `sigma (l/2)^h c`, `l` the edge's length in units of the square's side and `c` the
/// schedule's constant ([`Schedule::Paper`]: variance `(l/2)^(2h)`, the paper's;
/// [`Schedule::Exact`]: times `1 - 2^(2h-2)`, fBm's conditional variance). The four
/// corners are independent Gaussians (sd `sigma`, or `sigma / sqrt 2` under `Exact`).
///
/// **Crack-free by construction**: each midpoint's Gaussian is
/// [`keyed_gaussian`](crate::keyed_gaussian) of the seed, the level and the edge's two
/// ends (sorted) as coordinates of the world lattice (see [`Tile`]), so both triangles
/// that share an edge compute the same midpoint, in any order and on any number of
/// threads; the unit square is the root square `(0, 0)` of an unbounded terrain, and its
/// neighbours share its edges. Since every triangle's edges are
/// parallel to the first two triangles' edges, the level-`L` mesh is the regular grid with
/// every cell cut along its `(0, 0)-(1, 1)` diagonal; [`Terrain::generate`] fills it level
/// by level in parallel and [`Terrain::by_recursion`] walks the triangles literally as in
/// Figure 1. Both give identical bits.
///
/// ```
/// use texfrac_fractal::{Schedule, Terrain, TerrainParams};
/// let p = TerrainParams { levels: 4, h: 0.8, sigma: 0.3, schedule: Schedule::Paper, seed: 1 };
/// let t = Terrain::generate(&p).unwrap();
/// assert_eq!(t.heights().len(), 17 * 17);
/// assert_eq!(t.heights(), Terrain::by_recursion(&p).unwrap().heights());
/// let mesh = t.mesh(10.0);
/// assert_eq!(mesh.triangles.len(), 2 * 4usize.pow(4));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    levels: u32,
    heights: Vec<f64>,
}

/// An indexed triangle mesh of a terrain, in f32 (about 48 bytes a vertex): y is up,
/// triangles wind counter-clockwise seen from above, so their normals point up.
#[derive(Clone, Debug, PartialEq)]
pub struct TerrainMesh {
    /// Vertex positions `(x, y, z)`.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals: the normalised sum of the incident triangles' area vectors.
    pub normals: Vec<[f32; 3]>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

impl TerrainMesh {
    /// Bytes held by the mesh's buffers.
    pub fn heap_bytes(&self) -> usize {
        self.positions.capacity() * 12
            + self.normals.capacity() * 12
            + self.triangles.capacity() * 12
    }
}

/// The terrain as a mesh to ray-trace: positions and normals widened to `f64`. A terrain
/// is a height field on a grid, so the mesh's rays walk its min/max quadtree.
impl TryFrom<&TerrainMesh> for TriangleMesh {
    type Error = GeometryError;

    fn try_from(m: &TerrainMesh) -> Result<Self, GeometryError> {
        TriangleMesh::from_f32(&m.positions, m.triangles.clone(), Some(&m.normals))
    }
}

fn check(p: &TerrainParams) -> Result<(), FractalError> {
    check_common(p.h, p.sigma)?;
    check_levels(p.levels, MAX_TERRAIN_LEVELS)
}

/// The Gaussian of the midpoint created at `level` on the edge between grid vertices `a`
/// and `b` of a level-`p.levels` terrain.
fn edge_gaussian(p: &TerrainParams, level: u32, a: GridVertex, b: GridVertex) -> f64 {
    let at = |(i, j): GridVertex| lattice_point(p.levels, i as i64, j as i64);
    lattice::edge_gaussian(p.seed, level, at(a), at(b))
}

fn corner_sd(p: &TerrainParams) -> f64 {
    p.schedule.end_spread(p.sigma)
}

impl Terrain {
    /// Generates the terrain, in parallel: the [`Tile`] of the whole root square `(0, 0)`.
    pub fn generate(p: &TerrainParams) -> Result<Self, FractalError> {
        check(p)?;
        let n = 1usize << p.levels;
        let tile = Tile::generate(p, TileWindow::square(0, 0, n))?;
        Ok(Terrain {
            levels: p.levels,
            heights: tile.into_heights(),
        })
    }

    /// The same terrain by walking the triangles as the paper's Figure 1 draws them
    /// (depth first, ART, TSC, RSB, RTS), each midpoint computed on every visit and
    /// checked against the first visit's value. Slow (a hash map of vertices); it exists
    /// to show that [`Terrain::generate`] is that subdivision.
    ///
    /// # Panics
    /// If a shared edge ever received two different midpoints (it cannot, by
    /// construction; the check is the point).
    pub fn by_recursion(p: &TerrainParams) -> Result<Self, FractalError> {
        check(p)?;
        let n = 1usize << p.levels;
        let mut z: HashMap<(usize, usize), f64> = HashMap::new();
        for c in [(0, 0), (n, 0), (0, n), (n, n)] {
            z.insert(c, corner_sd(p) * edge_gaussian(p, 0, c, c));
        }
        fn walk(
            p: &TerrainParams,
            z: &mut HashMap<(usize, usize), f64>,
            level: u32,
            [a, b, c]: [(usize, usize); 3],
        ) {
            if level > p.levels {
                return;
            }
            let n = (1usize << p.levels) as f64;
            let mut mid = |u: (usize, usize), v: (usize, usize)| {
                let m = ((u.0 + v.0) / 2, (u.1 + v.1) / 2);
                let half = 0.5 * ((u.0 as f64 - v.0 as f64).hypot(u.1 as f64 - v.1 as f64)) / n;
                let value = 0.5 * (z[&u] + z[&v])
                    + p.schedule.spread(p.sigma, p.h, half) * edge_gaussian(p, level, u, v);
                let first = *z.entry(m).or_insert(value);
                assert_eq!(first.to_bits(), value.to_bits(), "crack at {m:?}");
                m
            };
            let r = mid(a, b);
            let s = mid(b, c);
            let t = mid(c, a);
            for tri in [[a, r, t], [t, s, c], [r, s, b], [r, t, s]] {
                walk(p, z, level + 1, tri);
            }
        }
        walk(p, &mut z, 1, [(0, 0), (n, 0), (n, n)]);
        walk(p, &mut z, 1, [(0, 0), (n, n), (0, n)]);
        let w = n + 1;
        let mut heights = vec![0.0; w * w];
        for ((i, j), v) in z {
            heights[j * w + i] = v;
        }
        Ok(Terrain {
            levels: p.levels,
            heights,
        })
    }

    /// Subdivision levels.
    pub fn levels(&self) -> u32 {
        self.levels
    }

    /// Vertices along a side: `2^L + 1`.
    pub fn side(&self) -> usize {
        (1usize << self.levels) + 1
    }

    /// Heights, row-major.
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// The heights, taken (row-major, as [`Terrain::heights`]).
    pub fn into_heights(self) -> Vec<f64> {
        self.heights
    }

    /// Lowest and highest height.
    pub fn range(&self) -> (f64, f64) {
        crate::tile::height_range(&self.heights)
    }

    /// Raises every height below `sea_level` to it, so the sea is flat and coastlines show.
    pub fn flood(&mut self, sea_level: f64) {
        self.heights
            .par_iter_mut()
            .for_each(|v| *v = v.max(sea_level));
    }

    /// The level that created grid vertex `(i, j)` and the two ends of the edge it is the
    /// midpoint of (`None` for the four corners): `(level, end_a, end_b)`.
    pub fn parents(&self, i: usize, j: usize) -> Option<(u32, GridVertex, GridVertex)> {
        let n = 1usize << self.levels;
        if (i == 0 || i == n) && (j == 0 || j == n) {
            return None;
        }
        // The level is set by the coarsest grid the vertex is not on.
        let tz = (i | j | (1 << self.levels)).trailing_zeros();
        let level = self.levels - tz;
        let step = 1usize << tz;
        let (odd_i, odd_j) = ((i >> tz) & 1 == 1, (j >> tz) & 1 == 1);
        Some(match (odd_i, odd_j) {
            (true, false) => (level, (i - step, j), (i + step, j)),
            (false, true) => (level, (i, j - step), (i, j + step)),
            _ => (level, (i - step, j - step), (i + step, j + step)),
        })
    }

    /// The indexed mesh of the terrain over a `size x size` square centred on the origin
    /// in the `xz` plane (`x` along `i`, `z` along `j`), heights along `y`. Each grid cell
    /// gives two triangles split along its `(i, j)-(i+1, j+1)` diagonal.
    pub fn mesh(&self, size: f64) -> TerrainMesh {
        let n = (self.side() - 1) as f64;
        grid_mesh(&self.heights, self.side(), self.side(), 0, |i, j, y| {
            DVec3::new((i as f64 / n - 0.5) * size, y, (j as f64 / n - 0.5) * size)
        })
    }
}

/// The indexed mesh of a `width x depth` grid of heights (row-major, `x` along a row),
/// without its outer `border` rings of vertices, which only lend their heights to the
/// normals of the vertices beside them (so tiles cut from one terrain get the normals the
/// whole terrain's mesh has). `position(i, j, height)` places grid vertex `(i, j)`. Each
/// cell gives two triangles split along its `(i, j)-(i+1, j+1)` diagonal, wound
/// counter-clockwise seen from above; a vertex's normal is the normalised sum of the area
/// vectors of the grid's triangles around it.
pub fn grid_mesh(
    heights: &[f64],
    width: usize,
    depth: usize,
    border: usize,
    position: impl Fn(usize, usize, f64) -> DVec3 + Sync,
) -> TerrainMesh {
    assert_eq!(heights.len(), width * depth, "one height a grid vertex");
    assert!(
        width > 2 * border + 1 && depth > 2 * border + 1,
        "a grid of at least one cell"
    );
    let pos = |i: usize, j: usize| position(i, j, heights[j * width + i]);
    let (w, d) = (width - 2 * border, depth - 2 * border);
    let positions: Vec<[f32; 3]> = (0..w * d)
        .into_par_iter()
        .map(|k| pos(border + k % w, border + k / w).as_vec3().to_array())
        .collect();
    let normals: Vec<[f32; 3]> = (0..w * d)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (border + k % w, border + k / w);
            let mut sum = DVec3::ZERO;
            // The cells around the vertex; cell (ci, cj) has corners a = (ci, cj),
            // b = (ci+1, cj), c = (ci+1, cj+1), d = (ci, cj+1) and triangles acb, adc.
            for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                if i < di || j < dj || i - di + 1 >= width || j - dj + 1 >= depth {
                    continue;
                }
                let (ci, cj) = (i - di, j - dj);
                let a = pos(ci, cj);
                let b = pos(ci + 1, cj);
                let c = pos(ci + 1, cj + 1);
                let e = pos(ci, cj + 1);
                let corner = (di, dj);
                if corner != (0, 1) {
                    sum += (c - a).cross(b - a); // acb holds a, b, c
                }
                if corner != (1, 0) {
                    sum += (e - a).cross(c - a); // adc holds a, c, d
                }
            }
            sum.normalize_or(DVec3::Y).as_vec3().to_array()
        })
        .collect();
    TerrainMesh {
        positions,
        normals,
        triangles: grid_triangles(w, d),
    }
}

/// The triangles of a `width x depth` vertex grid (row-major), two a cell, split along
/// the `(i, j)-(i+1, j+1)` diagonal and wound counter-clockwise seen from above (`x` along
/// a row, `z` across rows, `y` up).
pub fn grid_triangles(width: usize, depth: usize) -> Vec<[u32; 3]> {
    let (nx, nz) = (width - 1, depth - 1);
    let mut triangles = vec![[0u32; 3]; 2 * nx * nz];
    triangles
        .par_chunks_mut(2 * nx)
        .enumerate()
        .for_each(|(cj, row)| {
            for ci in 0..nx {
                let a = (cj * width + ci) as u32;
                let b = a + 1;
                let d = a + width as u32;
                let c = d + 1;
                row[2 * ci] = [a, c, b];
                row[2 * ci + 1] = [a, d, c];
            }
        });
    triangles
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(levels: u32, schedule: Schedule) -> TerrainParams {
        TerrainParams {
            levels,
            h: 0.7,
            sigma: 0.5,
            schedule,
            seed: 9,
        }
    }

    #[test]
    fn grid_fill_is_the_triangle_recursion() {
        for s in [Schedule::Paper, Schedule::Exact] {
            for levels in 1..=6 {
                let p = params(levels, s);
                assert_eq!(
                    Terrain::generate(&p).unwrap(),
                    Terrain::by_recursion(&p).unwrap()
                );
            }
        }
    }

    #[test]
    fn deeper_terrain_refines_the_shallower_one() {
        let a = Terrain::generate(&params(4, Schedule::Paper)).unwrap();
        let b = Terrain::generate(&params(6, Schedule::Paper)).unwrap();
        for j in 0..17 {
            for i in 0..17 {
                assert_eq!(a.heights()[j * 17 + i], b.heights()[(4 * j) * 65 + 4 * i]);
            }
        }
    }

    #[test]
    fn parents_name_the_edge() {
        let t = Terrain::generate(&params(3, Schedule::Paper)).unwrap();
        assert_eq!(t.parents(0, 0), None);
        assert_eq!(t.parents(4, 0), Some((1, (0, 0), (8, 0))));
        assert_eq!(t.parents(4, 4), Some((1, (0, 0), (8, 8))));
        assert_eq!(t.parents(8, 4), Some((1, (8, 0), (8, 8))));
        assert_eq!(t.parents(1, 2), Some((3, (0, 2), (2, 2))));
        assert_eq!(t.parents(2, 1), Some((3, (2, 0), (2, 2))));
        assert_eq!(t.parents(1, 1), Some((3, (0, 0), (2, 2))));
        assert_eq!(t.parents(6, 2), Some((2, (4, 0), (8, 4))));
    }

    #[test]
    fn mesh_is_indexed_wound_up_and_flood_flattens() {
        let mut t = Terrain::generate(&params(3, Schedule::Exact)).unwrap();
        let m = t.mesh(2.0);
        assert_eq!((m.positions.len(), m.triangles.len()), (81, 128));
        for tri in &m.triangles {
            let [a, b, c] = tri.map(|k| DVec3::from(m.positions[k as usize].map(f64::from)));
            assert!((b - a).cross(c - a).y > 0.0, "triangle faces down");
        }
        for nrm in &m.normals {
            assert!(nrm[1] > 0.0);
        }
        let (lo, hi) = t.range();
        t.flood(0.5 * (lo + hi));
        let m = t.mesh(2.0);
        assert!(m.normals.iter().any(|n| n == &[0.0, 1.0, 0.0]));
        assert!(
            Terrain::generate(&TerrainParams {
                levels: 13,
                ..params(1, Schedule::Paper)
            })
            .is_err()
        );
    }
}
