//! A min/max quadtree ("maximum mipmap") over a triangle mesh that is a height field on a
//! grid: every vertex's `x` is one of `nx + 1` values and its `z` one of `nz + 1`, and every
//! triangle lies in one grid cell. A fractal terrain is such a mesh. Rays walk the tree
//! front to back, skipping every block whose height range they pass above or below, and
//! test the triangles of the cells they reach with the mesh's own exact test, so the hits
//! are the very ones the mesh's BVH finds (a property test checks this).

use glam::DVec3;

use crate::{Aabb, Ray};

/// No triangle.
const NONE: u32 = u32::MAX;

/// A grid cell with everything its (at most two) triangles need, in one record, so a ray
/// reaching a cell touches one cache line or two: the heights of its corners `(i, j),
/// (i + 1, j), (i, j + 1), (i + 1, j + 1)` and, per triangle, its index in the mesh and
/// which corners are its vertices, in the mesh's order.
#[derive(Clone, Copy, Debug)]
struct Cell {
    heights: [f64; 4],
    tris: [u32; 2],
    corners: [[u8; 3]; 2],
}

/// The quadtree. Cells are indexed `(i, j)` along `x` and `z`; the tree is padded to a
/// power-of-two square, padding cells empty.
#[derive(Clone, Debug)]
pub(crate) struct HeightGrid {
    xs: Vec<f64>,
    zs: Vec<f64>,
    /// Cell `c = j * nx + i`.
    cells: Vec<Cell>,
    /// Per level from 1 (level 0 is the cells), `(min y, max y)` of each block, row-major,
    /// rounded outward to f32; empty blocks hold `(inf, -inf)`.
    levels: Vec<Vec<(f32, f32)>>,
}

/// `v` as an f32 no greater (`down`) or no less than it.
fn f32_outward(v: f64, down: bool) -> f32 {
    let f = v as f32;
    if (down && f64::from(f) > v) || (!down && f64::from(f) < v) {
        step(f, !down)
    } else {
        f
    }
}

/// The next f32 up (`up`) or down from a finite `f` (`f32::next_up` / `next_down`, which
/// need Rust 1.86).
fn step(f: f32, up: bool) -> f32 {
    if f == 0.0 {
        let tiny = f32::from_bits(1);
        return if up { tiny } else { -tiny };
    }
    let b = f.to_bits();
    // Away from zero the bit pattern grows.
    f32::from_bits(if (f > 0.0) == up { b + 1 } else { b - 1 })
}

impl HeightGrid {
    /// The quadtree of a mesh, or `None` when the mesh is not a height field on a grid (or
    /// too small to gain from one).
    pub(crate) fn build(positions: &[DVec3], triangles: &[[u32; 3]]) -> Option<Self> {
        let axis = |f: fn(&DVec3) -> f64| {
            let mut v: Vec<f64> = positions.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let (xs, zs) = (axis(|p| p.x), axis(|p| p.z));
        let (nx, nz) = (xs.len().checked_sub(1)?, zs.len().checked_sub(1)?);
        // Worth it only for a real grid, and every cell should hold a triangle or two.
        if nx < 4 || nz < 4 || triangles.len() < 2 * nx * nz / 2 {
            return None;
        }
        let index = |v: &[f64], x: f64| v.binary_search_by(|a| a.total_cmp(&x)).ok();
        let mut cell_of = Vec::with_capacity(triangles.len());
        for t in triangles {
            let ix: Vec<usize> = t
                .iter()
                .map(|&k| index(&xs, positions[k as usize].x))
                .collect::<Option<_>>()?;
            let iz: Vec<usize> = t
                .iter()
                .map(|&k| index(&zs, positions[k as usize].z))
                .collect::<Option<_>>()?;
            let (i0, i1) = (*ix.iter().min()?, *ix.iter().max()?);
            let (j0, j1) = (*iz.iter().min()?, *iz.iter().max()?);
            // One cell, and not a vertical sliver (which would belong to two).
            if i1 != i0 + 1 || j1 != j0 + 1 {
                return None;
            }
            cell_of.push(j0 * nx + i0);
        }
        // One record a cell; a corner's height must be the same for every triangle using
        // it (two vertices at one grid point with different heights: not a height field).
        let empty = Cell {
            heights: [f64::NAN; 4],
            tris: [NONE; 2],
            corners: [[0; 3]; 2],
        };
        let mut cells = vec![empty; nx * nz];
        for (t, &c) in cell_of.iter().enumerate() {
            let (i, j) = (c % nx, c / nx);
            let cell = &mut cells[c];
            let slot = cell.tris.iter().position(|&x| x == NONE)?;
            cell.tris[slot] = t as u32;
            for (k, &v) in triangles[t].iter().enumerate() {
                let p = positions[v as usize];
                let corner = usize::from(p.x != xs[i]) + 2 * usize::from(p.z != zs[j]);
                let h = &mut cell.heights[corner];
                if h.is_nan() {
                    *h = p.y;
                } else if h.to_bits() != p.y.to_bits() {
                    return None;
                }
                cell.corners[slot][k] = corner as u8;
            }
        }
        let side = nx.max(nz).next_power_of_two();
        if side > 1 << 24 {
            return None;
        }
        // Level 1 from the cells, then each level from the one below.
        let range = |c: &Cell| {
            c.heights
                .iter()
                .filter(|h| !h.is_nan())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| {
                    (lo.min(h), hi.max(h))
                })
        };
        let mut levels: Vec<Vec<(f32, f32)>> = Vec::new();
        let mut s = side / 2;
        if s == 0 {
            return None;
        }
        let mut first = vec![(f32::INFINITY, f32::NEG_INFINITY); s * s];
        for (c, cell) in cells.iter().enumerate() {
            let (i, j) = (c % nx, c / nx);
            let (lo, hi) = range(cell);
            if lo > hi {
                continue;
            }
            let e = &mut first[(j / 2) * s + i / 2];
            e.0 = e.0.min(f32_outward(lo, true));
            e.1 = e.1.max(f32_outward(hi, false));
        }
        levels.push(first);
        while s > 1 {
            let below = levels.last().expect("level 1");
            let h = s / 2;
            let mut up = vec![(f32::INFINITY, f32::NEG_INFINITY); h * h];
            for j in 0..h {
                for i in 0..h {
                    let mut e = (f32::INFINITY, f32::NEG_INFINITY);
                    for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let b = below[(2 * j + dj) * s + 2 * i + di];
                        e = (e.0.min(b.0), e.1.max(b.1));
                    }
                    up[j * h + i] = e;
                }
            }
            levels.push(up);
            s = h;
        }
        Some(Self {
            xs,
            zs,
            cells,
            levels,
        })
    }

    /// Visits every cell whose box the ray meets before `*t_max`, front to back: children
    /// in the order the ray's direction gives, which for the at most three of four
    /// quadrants a line crosses is the order it crosses them, so depth-first order is the
    /// order along the ray. `visit(triangles, t_max)` gets a cell's triangles and may lower
    /// `t_max`; it returns `true` to stop. Since a triangle lies inside its cell's prism,
    /// the first cell holding a hit holds the nearest one.
    pub(crate) fn walk(
        &self,
        ray: &Ray,
        t_max: &mut f64,
        mut visit: impl FnMut(&[(u32, [DVec3; 3])], &mut f64) -> bool,
    ) -> bool {
        let nx = self.xs.len() - 1;
        let nz = self.zs.len() - 1;
        let inv = DVec3::ONE / ray.dir;
        let (o, d) = (ray.origin, ray.dir);
        // Levels 1..=top are stored; level 0 is the cells.
        let top = self.levels.len();
        // The ray's span over the whole grid (x and z slabs; heights are tested per block).
        let (root_lo, root_hi) = self.levels[top - 1][0];
        if root_lo > root_hi {
            return false;
        }
        let min = DVec3::new(self.xs[0], f64::from(root_lo), self.zs[0]);
        let max = DVec3::new(self.xs[nx], f64::from(root_hi), self.zs[nz]);
        let Some((t0, t1)) = Aabb::new(min, max).hit_interval_inv(o, inv, *t_max) else {
            return false;
        };
        // Heights along the ray are linear in t; a block is entered when the ray's height
        // range over its span meets the block's. The comparison is widened by a few units
        // of rounding so that no grazing contact is lost (extra blocks cost time, not
        // correctness: the triangle test decides).
        let slack = |y: f64, lo: f64, hi: f64| 1e-12 * (y.abs() + lo.abs() + hi.abs() + 1.0);
        // Depth first, each level's crossed children (at most three) pushed far to near:
        // no allocation per ray.
        let mut stack = [(0u8, 0u32, 0u32, 0.0f64, 0.0f64); 3 * 32 + 1];
        let mut sp = 1usize;
        stack[0] = (top as u8, 0, 0, t0, t1);
        while sp > 0 {
            sp -= 1;
            let (level, i, j, ta, tb) = stack[sp];
            if ta > *t_max {
                continue;
            }
            let tb = tb.min(*t_max);
            let level = usize::from(level);
            let size = 1usize << level;
            let (i0, j0) = (i as usize * size, j as usize * size);
            if i0 >= nx || j0 >= nz {
                continue;
            }
            let cell = (level == 0).then(|| &self.cells[j0 * nx + i0]);
            let (lo, hi) = match cell {
                Some(c) => c
                    .heights
                    .iter()
                    .filter(|h| !h.is_nan())
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| {
                        (a.min(h), b.max(h))
                    }),
                None => {
                    let width = 1usize << (top - level);
                    let (lo, hi) = self.levels[level - 1][(j as usize) * width + i as usize];
                    (f64::from(lo), f64::from(hi))
                }
            };
            if lo > hi {
                continue;
            }
            let (ya, yb) = (o.y + ta * d.y, o.y + tb * d.y);
            let e = slack(ya.abs().max(yb.abs()), lo, hi);
            if ya.max(yb) < lo - e || ya.min(yb) > hi + e {
                continue;
            }
            if let Some(c) = cell {
                // The cell's triangles with their vertices rebuilt from the grid: the very
                // values of the mesh's positions (same bits), without touching them.
                let corner = |k: u8| {
                    let k = usize::from(k);
                    DVec3::new(self.xs[i0 + (k & 1)], c.heights[k], self.zs[j0 + (k >> 1)])
                };
                let mut tris = [(0u32, [DVec3::ZERO; 3]); 2];
                let mut n = 0;
                for (t, ks) in c.tris.iter().zip(&c.corners) {
                    if *t != NONE {
                        tris[n] = (*t, ks.map(corner));
                        n += 1;
                    }
                }
                if visit(&tris[..n], t_max) {
                    return true;
                }
                continue;
            }
            // Split at the children's shared x and z lines; the ray crosses them at tx and
            // tz (if inside this span), which orders the children it passes through.
            let h = size / 2;
            let (im, jm) = (i0 + h, j0 + h);
            let tx = if im < nx {
                (self.xs[im] - o.x) * inv.x
            } else {
                f64::NAN
            };
            let tz = if jm < nz {
                (self.zs[jm] - o.z) * inv.z
            } else {
                f64::NAN
            };
            let inside = |t: f64| t > ta && t < tb;
            let mut events = [(f64::INFINITY, 0u8); 2];
            let mut n = 0;
            if inside(tx) {
                events[n] = (tx, 0);
                n += 1;
            }
            if inside(tz) {
                events[n] = (tz, 1);
                n += 1;
            }
            if n == 2 && events[1].0 < events[0].0 {
                events.swap(0, 1);
            }
            // Which child the span starts in: the side of each split line at the middle of
            // the first piece.
            let first_end = if n > 0 { events[0].0 } else { tb };
            let tm = 0.5 * (ta + first_end);
            let mut ci = u32::from(im < nx && o.x + tm * d.x >= self.xs[im]);
            let mut cj = u32::from(jm < nz && o.z + tm * d.z >= self.zs[jm]);
            let mut pieces = [(0u32, 0u32, 0.0f64, 0.0f64); 3];
            let mut start = ta;
            for (k, piece) in pieces.iter_mut().enumerate().take(n + 1) {
                let end = if k < n { events[k].0 } else { tb };
                *piece = (ci, cj, start, end);
                if k < n {
                    if events[k].1 == 0 {
                        ci ^= 1;
                    } else {
                        cj ^= 1;
                    }
                }
                start = end;
            }
            for &(ci, cj, s0, s1) in pieces[..=n].iter().rev() {
                let (ni, nj) = (2 * i + ci, 2 * j + cj);
                stack[sp] = ((level - 1) as u8, ni, nj, s0, s1);
                sp += 1;
                // Ask for the children's records now: the walk is bound by memory latency
                // (random rays, records far apart), and up to three loads can be in flight
                // while the nearest child is examined.
                if level == 1 {
                    let (ci0, cj0) = (ni as usize, nj as usize);
                    if ci0 < nx && cj0 < nz {
                        prefetch(&self.cells[cj0 * nx + ci0]);
                    }
                } else {
                    let width = 1usize << (top - (level - 1));
                    if let Some(r) = self.levels[level - 2].get(nj as usize * width + ni as usize) {
                        prefetch(r);
                    }
                }
            }
        }
        false
    }
}

/// Hints the processor to fetch `r`'s cache line (no effect on results).
#[inline(always)]
fn prefetch<T>(r: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch hint reads nothing architecturally and cannot fault; `r` is a
    // valid reference anyway.
    #[allow(unused_unsafe)]
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>((r as *const T).cast::<i8>());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = r;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_ranges_round_outward() {
        for v in [0.1, -0.1, 1e-40, -1e-40, 3.0, 1.0 / 3.0, -7.123456789, 0.0] {
            let (lo, hi) = (f32_outward(v, true), f32_outward(v, false));
            assert!(f64::from(lo) <= v && v <= f64::from(hi), "{v}: {lo} {hi}");
            assert!(
                f64::from(hi) - f64::from(lo) <= 2.0 * f64::from(f32::EPSILON) * v.abs() + 1e-44
            );
        }
        assert_eq!(step(1.0, true), 1.0 + f32::EPSILON);
        assert_eq!(step(-1.0, false), -1.0 - f32::EPSILON);
        assert!(step(0.0, false) < 0.0 && step(0.0, true) > 0.0);
    }
}
