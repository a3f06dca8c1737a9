//! A min/max quadtree ("maximum mipmap") over a triangle mesh that is a height field on a
//! grid: every vertex's `x` is one of `nx + 1` values and its `z` one of `nz + 1`, and every
//! triangle lies in one grid cell. A fractal terrain is such a mesh. Rays walk the tree
//! front to back, skipping every block whose height range they pass above or below, and
//! test the triangles of the cells they reach with the mesh's own exact test, so the hits
//! are the very ones the mesh's BVH finds (a property test checks this).

mod packet;

use std::mem::MaybeUninit;

use glam::DVec3;

pub(crate) use packet::{PACKET, way};

use crate::numeric::f32_outward;
use crate::{Aabb, Ray};

/// No triangle.
const NONE: u32 = u32::MAX;

/// A 2 x 2 block of grid cells with everything their triangles need, in one 128-byte
/// record (two cache lines, fetched together), so a ray reaching a block touches one
/// record: the heights of the block's 3 x 3 grid points (`NaN` where no triangle has a
/// vertex), and per cell `k = 2 dj + di` its (at most two) triangles' indices in the mesh
/// and which cell corners (`dx + 2 dz`, two bits each, six bits a triangle) are their
/// vertices, in the mesh's order. A cell's height range is computed from its corners when
/// a ray reaches it.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(128))]
struct Quad {
    /// Grid point `(a, b)` of the block (`a` along x, `b` along z) at `3 b + a`.
    heights: [f64; 9],
    tris: [u32; 8],
    corners: [u16; 4],
}

impl Quad {
    /// Cell `k`'s height range from its corners, `(inf, -inf)` when it holds no triangle
    /// (a cell with a triangle has three corners at least).
    #[inline(always)]
    fn cell_range(&self, k: usize) -> (f64, f64) {
        if self.tris[2 * k] == NONE && self.tris[2 * k + 1] == NONE {
            return (f64::INFINITY, f64::NEG_INFINITY);
        }
        let (ci, cj) = (k & 1, k >> 1);
        let corner = |c: usize| self.heights[3 * (cj + (c >> 1)) + ci + (c & 1)];
        range_of([corner(0), corner(1), corner(2), corner(3)])
    }
}

/// A block of a level from 2 up: the height ranges `(min y, max y)` of its four children
/// (child `2 dj + di`), rounded outward to f32, so a ray reaching a block decides which
/// children to enter without loading them. Children outside the grid hold `(inf, -inf)`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
struct Node {
    ranges: [(f32, f32); 4],
}

const EMPTY: (f32, f32) = (f32::INFINITY, f32::NEG_INFINITY);

/// The quadtree. Cells are indexed `(i, j)` along `x` and `z`; a block of level `l` covers
/// the cells `2^l i .. 2^l (i + 1)` (and so along `z`), and level `l` is `ceil(nx / 2^l)`
/// blocks wide, up to the one root block.
#[derive(Clone, Debug)]
pub(crate) struct HeightGrid {
    xs: Vec<f64>,
    zs: Vec<f64>,
    /// Level 1, children of one parent together ([`grouped`]).
    quads: Vec<Quad>,
    /// Levels 2 to the root, each laid out as `quads`, level `l` from `starts[l]` on (one
    /// vector, so that a step of a walk checks one bound).
    nodes: Vec<Node>,
    starts: [usize; LEVELS],
    /// The root's level.
    top: usize,
    /// The root block's height range.
    root: (f32, f32),
    /// Blocks across each level, from level 0 (the cells) to one above the root (at most
    /// 26 levels: a grid is at most `2^24` cells wide), then 1s.
    widths: [usize; LEVELS],
}

impl HeightGrid {
    /// Bytes the grid and its quadtree hold.
    pub(crate) fn bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(self.xs.as_slice())
            + size_of_val(self.zs.as_slice())
            + size_of_val(self.quads.as_slice())
            + size_of_val(self.nodes.as_slice())
    }
}

/// The range of the heights that are not `NaN` (a grid point no triangle uses; `min` and
/// `max` pass over it), `(inf, -inf)` when none is.
#[inline]
fn range_of<const N: usize>(heights: [f64; N]) -> (f64, f64) {
    heights
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
            (lo.min(h), hi.max(h))
        })
}

/// Blocks across a level `l` of a grid `n` cells wide.
fn width(n: usize, l: usize) -> usize {
    n.div_ceil(1 << l)
}

/// Where the four children of block `(i, j)` of level `l` start in their level's records:
/// [`grouped`]`(widths, l - 1, 2 i, 2 j)`, the children of one parent being consecutive.
#[inline]
fn children_first(widths: &[usize; LEVELS], l: usize, i: usize, j: usize) -> usize {
    // The mask changes no level (see `grouped`).
    (j * widths[l % LEVELS] + i) * 4
}

/// Room for the widths of every level a grid can have.
const LEVELS: usize = 32;

/// Where block `(i, j)` of level `l` sits in its level's records: the four children of one
/// parent are consecutive (parents row-major), so a ray's next records can be fetched
/// together, before it needs them. `widths[l]` is level `l`'s width in blocks.
#[inline]
fn grouped(widths: &[usize; LEVELS], l: usize, i: usize, j: usize) -> usize {
    // Levels stay below `LEVELS`, so the mask changes nothing; it lets the compiler drop
    // the bounds check from the walk's every step.
    let parents = widths[(l + 1) % LEVELS];
    ((j >> 1) * parents + (i >> 1)) * 4 + ((j & 1) << 1 | (i & 1))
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
        if nx < 4 || nz < 4 || triangles.len() < 2 * nx * nz / 2 || nx.max(nz) > 1 << 24 {
            return None;
        }
        let index = |v: &[f64], x: f64| v.binary_search_by(|a| a.total_cmp(&x)).ok();
        // Each vertex's grid column and row, found once (a vertex serves up to six
        // triangles); every vertex's coordinates are among the axes by construction.
        let cells: Vec<(usize, usize)> = positions
            .iter()
            .map(|p| Some((index(&xs, p.x)?, index(&zs, p.z)?)))
            .collect::<Option<_>>()?;
        // Levels up to the root (one block), and one more (width 1) for the layout.
        let mut top = 1;
        while width(nx, top) > 1 || width(nz, top) > 1 {
            top += 1;
        }
        let mut widths = [1; LEVELS];
        for (l, w) in widths.iter_mut().enumerate().take(top + 2) {
            *w = width(nx, l);
        }
        let groups = |l: usize| widths[l + 1] * width(nz, l + 1);
        let empty = Quad {
            heights: [f64::NAN; 9],
            tris: [NONE; 8],
            corners: [0; 4],
        };
        let mut quads = huge_vec(4 * groups(1), empty);
        for (t, tri) in triangles.iter().enumerate() {
            let mut ix = [0usize; 3];
            let mut iz = [0usize; 3];
            for (k, &v) in tri.iter().enumerate() {
                (ix[k], iz[k]) = cells[v as usize];
            }
            let (i0, i1) = (*ix.iter().min()?, *ix.iter().max()?);
            let (j0, j1) = (*iz.iter().min()?, *iz.iter().max()?);
            // One cell, and not a vertical sliver (which would belong to two).
            if i1 != i0 + 1 || j1 != j0 + 1 {
                return None;
            }
            // A grid point's height must be the same for every triangle of the block
            // using it (two vertices at one grid point with different heights: not a
            // height field there).
            let quad = &mut quads[grouped(&widths, 1, i0 / 2, j0 / 2)];
            let (di, dj) = (i0 % 2, j0 % 2);
            let k = 2 * dj + di;
            let slot = quad.tris[2 * k..2 * k + 2]
                .iter()
                .position(|&x| x == NONE)?;
            quad.tris[2 * k + slot] = t as u32;
            for (m, &v) in tri.iter().enumerate() {
                let (dx, dz) = (ix[m] - i0, iz[m] - j0);
                let h = &mut quad.heights[3 * (dj + dz) + di + dx];
                let y = positions[v as usize].y;
                if h.is_nan() {
                    *h = y;
                } else if h.to_bits() != y.to_bits() {
                    return None;
                }
                quad.corners[k] |= ((dx + 2 * dz) as u16) << (6 * slot + 2 * m);
            }
        }
        // Each level's block ranges, from level 1 up; each level's nodes hold the ranges
        // of the level below.
        let outward = |(lo, hi): (f64, f64)| {
            if lo > hi {
                EMPTY
            } else {
                (f32_outward(lo, true), f32_outward(hi, false))
            }
        };
        // Level 1's ranges row-major, then each level's nodes from the level below.
        let (qw, qh) = (width(nx, 1), width(nz, 1));
        let mut below: Vec<(f32, f32)> = (0..qw * qh)
            .map(|b| outward(range_of(quads[grouped(&widths, 1, b % qw, b / qw)].heights)))
            .collect();
        let mut nodes = Vec::new();
        let mut starts = [0; LEVELS];
        for l in 2..=top {
            starts[l] = nodes.len();
            let (bw, bh) = (width(nx, l - 1), width(nz, l - 1));
            let (w, h) = (width(nx, l), width(nz, l));
            let mut level = vec![Node { ranges: [EMPTY; 4] }; 4 * groups(l)];
            let mut up = Vec::with_capacity(w * h);
            for j in 0..h {
                for i in 0..w {
                    let node = &mut level[grouped(&widths, l, i, j)];
                    let mut all = EMPTY;
                    for (c, r) in node.ranges.iter_mut().enumerate() {
                        let (ci, cj) = (2 * i + (c & 1), 2 * j + (c >> 1));
                        if ci < bw && cj < bh {
                            *r = below[cj * bw + ci];
                            all = (all.0.min(r.0), all.1.max(r.1));
                        }
                    }
                    up.push(all);
                }
            }
            nodes.extend(level);
            below = up;
        }
        Some(Self {
            xs,
            zs,
            quads,
            nodes,
            starts,
            top,
            root: below[0],
            widths,
        })
    }

    /// The span `(t0, t1)` of the ray from `o` along `d` (whose reciprocal is `inv`) over
    /// the whole grid (the root block's box) before `t_max`, if it meets it, and the
    /// widening `e` of its height comparisons. Heights along the ray are linear in t;
    /// a block is entered when the ray's height range over its span meets the block's.
    /// The comparison is widened by far more than the rounding of the ray's heights and of
    /// the ranges' magnitudes, bounded once for the whole ray, so that no grazing contact
    /// is lost (extra blocks cost time, not correctness: the triangle test decides).
    #[inline(always)]
    fn entry(&self, o: DVec3, d: DVec3, inv: DVec3, t_max: f64) -> Option<(f64, f64, f64)> {
        let (root_lo, root_hi) = self.root;
        if root_lo > root_hi {
            return None;
        }
        let (nx, nz) = (self.xs.len() - 1, self.zs.len() - 1);
        let min = DVec3::new(self.xs[0], f64::from(root_lo), self.zs[0]);
        let max = DVec3::new(self.xs[nx], f64::from(root_hi), self.zs[nz]);
        let (t0, t1) = Aabb::new(min, max).hit_interval_inv(o, inv, t_max)?;
        let e = 1e-12
            * (o.y.abs()
                + t1 * d.y.abs()
                + 2.0 * f64::from(root_lo.abs().max(root_hi.abs()))
                + 1.0);
        Some((t0, t1, e))
    }

    /// Visits every cell whose box the ray meets before `*t_max`, front to back: children
    /// in the order the ray's direction gives, which for the at most three of four
    /// quadrants a line crosses is the order it crosses them, so depth-first order is the
    /// order along the ray. `visit(triangle, vertices, t_max)` gets each triangle of a
    /// cell and returns `true` when the ray hits it (lowering `t_max` to the hit as it
    /// likes, and only then); the walk stops after the first cell with a hit and returns
    /// `true`. Since a triangle lies inside its cell's prism, the first cell holding a hit
    /// holds the nearest one.
    pub(crate) fn walk(
        &self,
        ray: &Ray,
        t_max: &mut f64,
        mut visit: impl FnMut(u32, [DVec3; 3], &mut f64) -> bool,
    ) -> bool {
        let nx = self.xs.len() - 1;
        let nz = self.zs.len() - 1;
        let inv = DVec3::ONE / ray.dir;
        let (o, d) = (ray.origin, ray.dir);
        // `t_max` changes only in the cell that ends the walk, so the root's span, which
        // ends by it, bounds every span below.
        let Some((t0, t1, e)) = self.entry(o, d, inv, *t_max) else {
            return false;
        };
        // Whether the ray's heights over (ta, tb) meet the range; an empty range,
        // (inf, -inf), meets none. The height `o.y + t d.y` rounds monotonically in `t`,
        // so of a span's two ends the one the ray climbs to is the higher (what `max`
        // and `min` of the two would give, spans being finite, without their NaN cases).
        let rising = d.y >= 0.0;
        let meets = |ta: f64, tb: f64, (lo, hi): (f64, f64)| {
            let (low, high) = if rising { (ta, tb) } else { (tb, ta) };
            o.y + high * d.y >= lo - e && o.y + low * d.y <= hi + e
        };
        // The at most three children of block (i, j) of level `level` that the span
        // (ta, tb) crosses, near to far: split at the children's shared x and z lines,
        // which the ray crosses at tx and tz (if inside the span).
        let children = |level: usize, i: usize, j: usize, ta: f64, tb: f64| {
            let (im, jm) = ((2 * i + 1) << (level - 1), (2 * j + 1) << (level - 1));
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
            // Which child the span starts in: across a line it crosses, the side it comes
            // from (the direction's sign: a position at the first piece's middle could
            // round to the other side when that piece is very short); along a line it
            // does not cross, the side of the first piece's middle.
            let first_end = if n > 0 { events[0].0 } else { tb };
            let tm = 0.5 * (ta + first_end);
            let mut ci = if inside(tx) {
                usize::from(d.x < 0.0)
            } else {
                usize::from(im < nx && o.x + tm * d.x >= self.xs[im])
            };
            let mut cj = if inside(tz) {
                usize::from(d.z < 0.0)
            } else {
                usize::from(jm < nz && o.z + tm * d.z >= self.zs[jm])
            };
            let mut pieces = [(0usize, 0usize, 0.0f64, 0.0f64); 3];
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
            (pieces, n + 1)
        };
        let f64_range = |(lo, hi): (f32, f32)| (f64::from(lo), f64::from(hi));
        let top = self.top;
        let w = &self.widths;
        // Depth first from the root: of the children the ray meets (by the height ranges
        // in their parent's node), the nearest is taken next and the others pushed, far
        // first, so the stack holds at most two a level. A block comes with its record's
        // place in its level ([`grouped`]), which its parent found as its children's first
        // plus the child's number. No allocation per ray; the stack is left uninitialised
        // (zeroing it was a fifth of a ray's time).
        let mut stack = [const { MaybeUninit::<(u8, u32, u32, u32, f64, f64)>::uninit() }; 2 * 32];
        let mut sp = 0usize;
        let mut next = Some((top as u8, 0u32, 0u32, 0u32, t0, t1));
        loop {
            let (level, i, j, at, ta, tb) = match next.take() {
                Some(block) => block,
                None if sp > 0 => {
                    sp -= 1;
                    // SAFETY: entries below `sp` were all written.
                    unsafe { stack[sp].assume_init() }
                }
                None => break,
            };
            let (level, i, j, at) = (usize::from(level), i as usize, j as usize, at as usize);
            let (pieces, n) = children(level, i, j, ta, tb);
            if level == 1 {
                // The block's cells, near to far, each tested against its own corners'
                // height range first.
                let q = &self.quads[at];
                for &(ci, cj, s0, s1) in &pieces[..n] {
                    let k = 2 * cj + ci;
                    let range = q.cell_range(k);
                    if !meets(s0, s1, range) {
                        continue;
                    }
                    if self.cell_hit(q, 2 * i, 2 * j, k, |t, v| visit(t, v, t_max)) {
                        return true;
                    }
                }
                continue;
            }
            let node = self.node(level, at);
            let first = children_first(w, level, i, j);
            for &(ci, cj, s0, s1) in pieces[..n].iter().rev() {
                let k = 2 * cj + ci;
                if !meets(s0, s1, f64_range(node.ranges[k])) {
                    continue;
                }
                let (ni, nj) = (2 * i + ci, 2 * j + cj);
                let child = (
                    (level - 1) as u8,
                    ni as u32,
                    nj as u32,
                    (first + k) as u32,
                    s0,
                    s1,
                );
                if let Some(farther) = next.replace(child) {
                    stack[sp].write(farther);
                    sp += 1;
                }
                self.prefetch_children(level - 1, ni, nj);
            }
        }
        false
    }

    /// Tests the triangles of cell `k` of quad `q` (whose first cell is grid cell `(gi,
    /// gj)`) with `visit(triangle, vertices)`, in the mesh's order; whether any hit. The
    /// vertices are rebuilt from the grid: the very values of the mesh's positions (same
    /// bits), without touching them.
    #[inline(always)]
    fn cell_hit(
        &self,
        q: &Quad,
        gi: usize,
        gj: usize,
        k: usize,
        mut visit: impl FnMut(u32, [DVec3; 3]) -> bool,
    ) -> bool {
        let (ci, cj) = (k & 1, k >> 1);
        let point = |c: u16| {
            let (dx, dz) = (usize::from(c & 1), usize::from(c >> 1));
            DVec3::new(
                self.xs[gi + ci + dx],
                q.heights[3 * (cj + dz) + ci + dx],
                self.zs[gj + cj + dz],
            )
        };
        let mut hit = false;
        for slot in 0..2 {
            let t = q.tris[2 * k + slot];
            if t != NONE {
                let code = q.corners[k] >> (6 * slot);
                let v = [
                    point(code & 3),
                    point((code >> 2) & 3),
                    point((code >> 4) & 3),
                ];
                hit |= visit(t, v);
            }
        }
        hit
    }

    /// Asks for the records of the children of block `(i, j)` of level `level`
    /// (consecutive: two lines for nodes, eight for quads) a level before a walk needs
    /// them: walks are bound by memory latency (random rays, records far apart). The
    /// block's own record was asked for with its siblings a level ago.
    #[inline(always)]
    fn prefetch_children(&self, level: usize, i: usize, j: usize) {
        let first = children_first(&self.widths, level, i, j);
        if level == 2 {
            for q in &self.quads[first..first + 4] {
                prefetch(q);
                prefetch(&q.tris);
            }
        } else if level > 2 {
            let group = &self.nodes[self.starts[(level - 1) % LEVELS] + first..][..4];
            prefetch(&group[0]);
            prefetch(&group[2]);
        }
    }

    /// The node of level `level` (2 up) at `index` in its level.
    #[inline(always)]
    fn node(&self, level: usize, index: usize) -> &Node {
        // The mask changes no level (see `grouped`).
        &self.nodes[self.starts[level % LEVELS] + index]
    }
}

/// `n` copies of `fill` in memory the kernel is asked to back with huge pages (on Linux,
/// `madvise(MADV_HUGEPAGE)` before the first touch): random rays reach records all over a
/// terrain's tens of megabytes, and with 4 KiB pages nearly every one also misses the TLB.
/// Embree advises its own allocations the same way.
fn huge_vec<T: Copy>(n: usize, fill: T) -> Vec<T> {
    let mut v: Vec<T> = Vec::with_capacity(n);
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let start = v.as_ptr() as usize;
        let bytes = n * std::mem::size_of::<T>();
        let first = start.next_multiple_of(HUGE);
        let end = (start + bytes) / HUGE * HUGE;
        if end > first {
            // SAFETY: advice about pages inside the vector's own allocation, which nothing
            // has touched yet; it changes how they are backed, never their contents, and a
            // refusal (an error return) is harmless.
            unsafe {
                libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE);
            }
        }
    }
    v.resize(n, fill);
    v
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
