//! Windows of a terrain at any level, anywhere on the world lattice.

use rayon::prelude::*;

use crate::lattice::{LATTICE_BITS, MAX_ROOT, edge_gaussian, lattice_point};
use crate::schedule::{check_common, check_levels};
use crate::{FractalError, TerrainParams};

/// Deepest level of a tile below the root squares (the lattice's resolution).
pub const MAX_TILE_LEVELS: u32 = LATTICE_BITS;

/// Most vertices of one tile (a 16385 x 16385 window: 2 GiB of `f64`), checked before
/// allocating.
pub const MAX_TILE_VERTICES: u64 = 16_385 * 16_385;

/// A window of the level-`L` grid: the `nx x nz` cells whose lower corner is vertex
/// `(x0, z0)`, that is the `(nx + 1) x (nz + 1)` vertices `(x0 + i, z0 + j)`, at world
/// position `(x0 + i, z0 + j) / 2^L` in root sides. Neighbouring windows share their edge
/// vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TileWindow {
    /// First vertex along x.
    pub x0: i64,
    /// First vertex along z.
    pub z0: i64,
    /// Cells along x.
    pub nx: usize,
    /// Cells along z.
    pub nz: usize,
}

impl TileWindow {
    /// The square window of `n x n` cells from `(x0, z0)`.
    pub fn square(x0: i64, z0: i64, n: usize) -> Self {
        TileWindow {
            x0,
            z0,
            nx: n,
            nz: n,
        }
    }

    /// Vertices along x.
    pub fn width(&self) -> usize {
        self.nx + 1
    }

    /// Vertices along z.
    pub fn depth(&self) -> usize {
        self.nz + 1
    }

    /// The window one level up that holds the parents of every vertex of this one: each
    /// vertex's parents are its neighbours at distance 1 on this level's grid, which are
    /// vertices of the coarser grid (floor and ceiling of half the index).
    pub fn coarser(&self) -> TileWindow {
        let (x0, z0) = (self.x0 >> 1, self.z0 >> 1);
        let x1 = (self.x0 + self.nx as i64 + 1) >> 1;
        let z1 = (self.z0 + self.nz as i64 + 1) >> 1;
        TileWindow {
            x0,
            z0,
            nx: (x1 - x0) as usize,
            nz: (z1 - z0) as usize,
        }
    }

    fn check(&self, level: u32) -> Result<(), FractalError> {
        let reach = MAX_ROOT << level;
        let span = |a: i64, n: usize| {
            n >= 1 && n as u64 <= 1 << 40 && a >= -reach && a + n as i64 <= reach
        };
        let vertices = (self.width() as u64).saturating_mul(self.depth() as u64);
        if !span(self.x0, self.nx) || !span(self.z0, self.nz) || vertices > MAX_TILE_VERTICES {
            return Err(FractalError::Window {
                level,
                window: format!(
                    "x0={} z0={} nx={} nz={}",
                    self.x0, self.z0, self.nx, self.nz
                ),
                reach,
                max_vertices: MAX_TILE_VERTICES,
            });
        }
        Ok(())
    }
}

/// Heights of a [`TileWindow`] of a terrain's level-`levels` grid: exactly the bits the
/// same vertices have in any other tile or in the in-core [`Terrain`](crate::Terrain)
/// (which is the tile of root square `(0, 0)`), computed from nothing but the window's
/// ancestry: the chain of coarser windows that hold its vertices' parents, up to the root
/// corners. No halo and no neighbouring tile is computed, so any tile of an unbounded
/// terrain costs about its own vertices, and tiles can be made on different machines.
///
/// A tile one level coarser over the same ground is an exact subsample (every second
/// vertex), since a vertex keeps its height on every finer level.
///
/// ```
/// use texfrac_fractal::{Schedule, Terrain, TerrainParams, Tile, TileWindow};
/// let p = TerrainParams { levels: 6, h: 0.8, sigma: 0.3, schedule: Schedule::Paper, seed: 1 };
/// let whole = Terrain::generate(&p).unwrap();
/// let tile = Tile::generate(&p, TileWindow::square(16, 32, 8)).unwrap();
/// assert_eq!(tile.height(3, 5), whole.heights()[(32 + 5) * 65 + 16 + 3]);
/// // Anywhere in the world: root square (-3, 7) at level 20.
/// let far = Tile::generate(&TerrainParams { levels: 20, ..p }, TileWindow::square(-3 << 20, 7 << 20, 4));
/// assert_eq!(far.unwrap().heights().len(), 25);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Tile {
    level: u32,
    window: TileWindow,
    heights: Vec<f64>,
}

impl Tile {
    /// The tile of `window` on the grid of level `p.levels` (up to [`MAX_TILE_LEVELS`]).
    pub fn generate(p: &TerrainParams, window: TileWindow) -> Result<Tile, FractalError> {
        check_common(p.h, p.sigma)?;
        check_levels(p.levels, MAX_TILE_LEVELS)?;
        window.check(p.levels)?;
        let mut chain = vec![window];
        for _ in 0..p.levels {
            chain.push(chain[chain.len() - 1].coarser());
        }
        let roots = chain[p.levels as usize];
        let corner_sd = p.schedule.end_spread(p.sigma);
        let mut heights: Vec<f64> = (0..roots.depth())
            .flat_map(|j| (0..roots.width()).map(move |i| (i, j)))
            .map(|(i, j)| {
                let at = lattice_point(0, roots.x0 + i as i64, roots.z0 + j as i64);
                corner_sd * edge_gaussian(p.seed, 0, at, at)
            })
            .collect();
        for level in 1..=p.levels {
            let (coarse, fine) = (
                chain[(p.levels - level + 1) as usize],
                chain[(p.levels - level) as usize],
            );
            heights = refine(p, level, coarse, &heights, fine);
        }
        Ok(Tile {
            level: p.levels,
            window,
            heights,
        })
    }

    /// The grid level.
    pub fn level(&self) -> u32 {
        self.level
    }

    /// The window.
    pub fn window(&self) -> TileWindow {
        self.window
    }

    /// Heights, row-major: vertex `(x0 + i, z0 + j)` at `j * (nx + 1) + i`.
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// The heights, taken.
    pub fn into_heights(self) -> Vec<f64> {
        self.heights
    }

    /// Lowest and highest height.
    pub fn range(&self) -> (f64, f64) {
        height_range(&self.heights)
    }

    /// A bound on how far the heights of level `p.levels` stray outside the range of
    /// their ancestors' window at level `from`: a vertex is the mean of its parents plus
    /// its own displacement, so it strays by at most the sum over the finer levels of the
    /// largest displacement of each; this is eight standard deviations of the larger
    /// (diagonal) displacement a level, summed. A Gaussian passes 8 sd with probability
    /// 1.2e-15, so among the 4.3 billion vertices of a level-16 root square the chance
    /// that any one strays further is under 1e-5.
    pub fn refinement_bound(p: &TerrainParams, from: u32) -> f64 {
        (from + 1..=p.levels)
            .map(|l| {
                let r = 0.5f64.powi(l as i32) * std::f64::consts::SQRT_2;
                8.0 * p.schedule.spread(p.sigma, p.h, r)
            })
            .sum()
    }

    /// A bound on the standard deviation of every height of level `p.levels`, anywhere on
    /// the lattice (whatever the window or the seed): a root corner's is the schedule's
    /// end spread, and a vertex made at level `l` is the mean of two parents (a mean's
    /// variance is at most the larger of its terms') plus its own displacement, whose
    /// standard deviation is at most the diagonal one's; so a height's variance is at most
    /// the corners' plus each finer level's diagonal variance.
    pub fn height_sd_bound(p: &TerrainParams) -> f64 {
        let corners = p.schedule.end_spread(p.sigma).powi(2);
        let levels: f64 = (1..=p.levels)
            .map(|l| {
                let r = 0.5f64.powi(l as i32) * std::f64::consts::SQRT_2;
                p.schedule.spread(p.sigma, p.h, r).powi(2)
            })
            .sum();
        (corners + levels).sqrt()
    }

    /// The height of vertex `(x0 + i, z0 + j)`.
    pub fn height(&self, i: usize, j: usize) -> f64 {
        self.heights[j * self.window.width() + i]
    }
}

/// Lowest and highest of `heights` (`(inf, -inf)` when empty).
pub fn height_range(heights: &[f64]) -> (f64, f64) {
    heights
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

/// The heights of window `fine` of level `level` from those of its parents' window
/// `coarse` one level up: each vertex on the coarse grid keeps its height; each other one
/// is the midpoint of the edge between its two parents (horizontal, vertical or the
/// `(-1, -1)`-`(+1, +1)` diagonal), moved by its edge's keyed Gaussian.
fn refine(
    p: &TerrainParams,
    level: u32,
    coarse: TileWindow,
    above: &[f64],
    fine: TileWindow,
) -> Vec<f64> {
    let r = 0.5f64.powi(level as i32);
    let sd_axis = p.schedule.spread(p.sigma, p.h, r);
    let sd_diag = p
        .schedule
        .spread(p.sigma, p.h, r * std::f64::consts::SQRT_2);
    let cw = coarse.width();
    let at = |i: i64, j: i64| above[(j - coarse.z0) as usize * cw + (i - coarse.x0) as usize];
    let mut out = vec![0.0; fine.width() * fine.depth()];
    out.par_chunks_mut(fine.width())
        .with_min_len(8)
        .enumerate()
        .for_each(|(jj, row)| {
            let j = fine.z0 + jj as i64;
            let (cj, odd_j) = (j >> 1, j & 1 == 1);
            for (ii, v) in row.iter_mut().enumerate() {
                let i = fine.x0 + ii as i64;
                let (ci, odd_i) = (i >> 1, i & 1 == 1);
                let edge = |di: i64, dj: i64, sd: f64| {
                    let mean = 0.5 * (at(ci, cj) + at(ci + di, cj + dj));
                    let a = lattice_point(level, i - di, j - dj);
                    let b = lattice_point(level, i + di, j + dj);
                    mean + sd * edge_gaussian(p.seed, level, a, b)
                };
                *v = match (odd_i, odd_j) {
                    (false, false) => at(ci, cj),
                    (true, false) => edge(1, 0, sd_axis),
                    (false, true) => edge(0, 1, sd_axis),
                    (true, true) => edge(1, 1, sd_diag),
                };
            }
        });
    out
}
