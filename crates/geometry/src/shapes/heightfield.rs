//! A min/max quadtree ("maximum mipmap") over a triangle mesh that is a height field on a
//! grid: every vertex's `x` is one of `nx + 1` values and its `z` one of `nz + 1`, and every
//! triangle lies in one grid cell. A fractal terrain is such a mesh. Rays walk the tree
//! front to back, skipping every block whose height range they pass above or below, and
//! test the triangles of the cells they reach with the mesh's own exact test, so the hits
//! are the very ones the mesh's BVH finds (a property test checks this).

use glam::DVec3;

use crate::{Aabb, Ray};

/// The quadtree. Cells are indexed `(i, j)` along `x` and `z`; the tree is padded to a
/// power-of-two square, padding cells empty.
#[derive(Clone, Debug)]
pub(crate) struct HeightGrid {
    xs: Vec<f64>,
    zs: Vec<f64>,
    /// Triangles of cell `c = j * nx + i`: `tris[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    tris: Vec<u32>,
    /// Per level (0: cells, padded to `side x side`), `(min y, max y)` of each block,
    /// row-major; empty blocks hold `(inf, -inf)`.
    levels: Vec<Vec<(f64, f64)>>,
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
        let mut count = vec![0u32; nx * nz + 1];
        for &c in &cell_of {
            count[c + 1] += 1;
        }
        for c in 0..nx * nz {
            count[c + 1] += count[c];
        }
        let start = count.clone();
        let mut fill = count;
        let mut tris = vec![0u32; triangles.len()];
        for (t, &c) in cell_of.iter().enumerate() {
            tris[fill[c] as usize] = t as u32;
            fill[c] += 1;
        }
        let side = nx.max(nz).next_power_of_two();
        if side > 1 << 24 {
            return None;
        }
        let mut base = vec![(f64::INFINITY, f64::NEG_INFINITY); side * side];
        for (t, &c) in cell_of.iter().enumerate() {
            let (i, j) = (c % nx, c / nx);
            let e = &mut base[j * side + i];
            for &k in &triangles[t] {
                let y = positions[k as usize].y;
                e.0 = e.0.min(y);
                e.1 = e.1.max(y);
            }
        }
        let mut levels = vec![base];
        let mut s = side;
        while s > 1 {
            let below = levels.last().expect("at least the cells");
            let h = s / 2;
            let mut up = vec![(f64::INFINITY, f64::NEG_INFINITY); h * h];
            for j in 0..h {
                for i in 0..h {
                    let mut e = (f64::INFINITY, f64::NEG_INFINITY);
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
            start,
            tris,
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
        mut visit: impl FnMut(&[u32], &mut f64) -> bool,
    ) -> bool {
        let nx = self.xs.len() - 1;
        let nz = self.zs.len() - 1;
        let inv = DVec3::ONE / ray.dir;
        let (o, d) = (ray.origin, ray.dir);
        let top = self.levels.len() - 1;
        // The ray's span over the whole grid (x and z slabs; heights are tested per block).
        let (root_lo, root_hi) = self.levels[top][0];
        if root_lo > root_hi {
            return false;
        }
        let min = DVec3::new(self.xs[0], root_lo, self.zs[0]);
        let max = DVec3::new(self.xs[nx], root_hi, self.zs[nz]);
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
            let width = 1usize << (top - level);
            let (lo, hi) = self.levels[level][(j as usize) * width + i as usize];
            if lo > hi {
                continue;
            }
            let (ya, yb) = (o.y + ta * d.y, o.y + tb * d.y);
            let e = slack(ya.abs().max(yb.abs()), lo, hi);
            if ya.max(yb) < lo - e || ya.min(yb) > hi + e {
                continue;
            }
            let size = 1usize << level;
            let (i0, j0) = (i as usize * size, j as usize * size);
            if level == 0 {
                let c = j0 * nx + i0;
                if visit(
                    &self.tris[self.start[c] as usize..self.start[c + 1] as usize],
                    t_max,
                ) {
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
                stack[sp] = ((level - 1) as u8, 2 * i + ci, 2 * j + cj, s0, s1);
                sp += 1;
            }
        }
        false
    }
}
