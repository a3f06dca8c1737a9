//! Up to [`PACKET`] rays walked through the quadtree together: each block's records are
//! read and its children ordered once for all of them, and the rays' spans over the
//! children are computed four lanes at a time (AVX where the processor has it), by the
//! same arithmetic as the single-ray walk's. Every ray therefore meets the same blocks and
//! cells, in the same order, with the same spans, as it does alone, and finds the same
//! hit bit for bit (a property test in `tests/it/heightfield.rs` checks this; the tests here
//! check the AVX kernel against the lane-by-lane one).

use std::mem::MaybeUninit;

use glam::DVec3;

use super::{HeightGrid, grouped};
use crate::Ray;

/// Most rays walked together (one lane each).
pub(crate) const PACKET: usize = 16;

/// A lane value for each ray of a packet.
type Lanes = [f64; PACKET];

/// A bit for each ray of a packet.
type Mask = u32;

/// What every block needs of the packet's rays, lane by lane.
struct Rays {
    ox: Lanes,
    oy: Lanes,
    oz: Lanes,
    dx: Lanes,
    dy: Lanes,
    dz: Lanes,
    inv_x: Lanes,
    inv_z: Lanes,
    /// The single-ray walk's widening of the height comparison, per ray.
    e: Lanes,
}

/// A block to visit: its level and place, which rays enter it, and each one's span.
#[derive(Clone, Copy)]
struct Block {
    level: u8,
    i: u32,
    j: u32,
    mask: Mask,
    ta: Lanes,
    tb: Lanes,
}

/// Each child's span per ray (`s0`, `s1`) and which rays enter it, child `2 cj + ci`.
struct Children {
    s0: [Lanes; 4],
    s1: [Lanes; 4],
    mask: [Mask; 4],
}

/// What a block's children share for the whole packet: the grid lines the block splits at
/// (`NaN` where it reaches no farther: never crossed, no ray past it), the children's
/// height ranges (`(inf, -inf)` for none), and the side the rays come from along x and z
/// (1 when they go towards smaller coordinates).
#[derive(Clone, Copy)]
struct Split {
    xm: f64,
    zm: f64,
    ranges: [(f64, f64); 4],
    near: (bool, bool),
}

/// Which way `ray` goes along x and z, as the quadtree's child numbering counts: bit 0 set
/// when it goes towards smaller x, bit 1 towards smaller z (the sign bits, so that `-0.0`
/// counts as negative). The rays of one packet share it.
pub(crate) fn way(ray: &Ray) -> usize {
    usize::from(ray.dir.x.is_sign_negative()) | usize::from(ray.dir.z.is_sign_negative()) << 1
}

impl HeightGrid {
    /// Walks the rays `rays` (at most [`PACKET`], their directions' x components all of
    /// one sign and their z components all of one sign, zero counting as either) through
    /// the quadtree as [`HeightGrid::walk`] walks each alone, `rays[k]` up to `t_max[k]`.
    /// `visit(ray, triangle, vertices, t_max)` is called for each ray's triangles in the
    /// order the single-ray walk calls it, with that ray's own `t_max`, up to the first
    /// cell holding a hit of that ray; returns which rays hit (bit `k` for `rays[k]`).
    pub(crate) fn walk_packet(
        &self,
        rays: &[&Ray],
        t_max: &[f64],
        visit: impl FnMut(usize, u32, [DVec3; 3], &mut f64) -> bool,
    ) -> Mask {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the processor has AVX.
            return unsafe { self.walk_packet_avx(rays, t_max, visit) };
        }
        self.walk_packet_any(rays, t_max, visit)
    }

    /// [`HeightGrid::walk_packet`] compiled for AVX, so that its copies of lanes and the
    /// AVX kernel inlined take vector registers (5% fewer instructions).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn walk_packet_avx(
        &self,
        rays: &[&Ray],
        t_max: &[f64],
        visit: impl FnMut(usize, u32, [DVec3; 3], &mut f64) -> bool,
    ) -> Mask {
        self.walk_packet_any(rays, t_max, visit)
    }

    /// [`HeightGrid::walk_packet`] for any processor.
    #[inline(always)]
    fn walk_packet_any(
        &self,
        rays: &[&Ray],
        t_max: &[f64],
        mut visit: impl FnMut(usize, u32, [DVec3; 3], &mut f64) -> bool,
    ) -> Mask {
        assert!(rays.len() <= PACKET, "a packet holds {PACKET} rays at most");
        assert_eq!(rays.len(), t_max.len(), "a t_max for each ray");
        if rays.is_empty() {
            return 0;
        }
        let mut lanes = Rays {
            ox: [0.0; PACKET],
            oy: [0.0; PACKET],
            oz: [0.0; PACKET],
            dx: [0.0; PACKET],
            dy: [0.0; PACKET],
            dz: [0.0; PACKET],
            inv_x: [0.0; PACKET],
            inv_z: [0.0; PACKET],
            e: [0.0; PACKET],
        };
        let top = self.top;
        let mut root = Block {
            level: top as u8,
            i: 0,
            j: 0,
            mask: 0,
            ta: [0.0; PACKET],
            tb: [0.0; PACKET],
        };
        let flip = way(rays[0]);
        let signs = (flip & 1 != 0, flip & 2 != 0);
        for (k, ray) in rays.iter().enumerate() {
            let (o, d) = (ray.origin, ray.dir);
            let inv = DVec3::ONE / d;
            let differs = way(ray) ^ flip;
            assert!(
                (d.x == 0.0 || differs & 1 == 0) && (d.z == 0.0 || differs & 2 == 0),
                "the rays of a packet go one way along x and one way along z"
            );
            (lanes.ox[k], lanes.oy[k], lanes.oz[k]) = (o.x, o.y, o.z);
            (lanes.dx[k], lanes.dy[k], lanes.dz[k]) = (d.x, d.y, d.z);
            (lanes.inv_x[k], lanes.inv_z[k]) = (inv.x, inv.z);
            if let Some((t0, t1, e)) = self.entry(o, d, inv, t_max[k]) {
                lanes.e[k] = e;
                (root.ta[k], root.tb[k]) = (t0, t1);
                root.mask |= 1 << k;
            }
        }
        // Children near to far for these directions: the first is the one on the side the
        // rays come from, the x neighbour before the z neighbour (the single-ray walk's
        // order where a ray crosses both lines at once), the far one last.
        let order = [flip, 1 ^ flip, 2 ^ flip, 3 ^ flip];
        let mut tm = [0.0; PACKET];
        tm[..t_max.len()].copy_from_slice(t_max);
        let mut spans = Children {
            s0: [[0.0; PACKET]; 4],
            s1: [[0.0; PACKET]; 4],
            mask: [0; 4],
        };
        let mut done: Mask = 0;
        // Depth first, the nearest child on top; at most three children wait a level.
        let mut stack = [const { MaybeUninit::<Block>::uninit() }; 3 * 32 + 1];
        stack[0].write(root);
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            // SAFETY: entries below the old `sp` were all written.
            let block = unsafe { stack[sp].assume_init_ref() };
            let mask = block.mask & !done;
            if mask == 0 {
                continue;
            }
            let (level, i, j) = (usize::from(block.level), block.i as usize, block.j as usize);
            let mut split = self.split(level, i, j, signs);
            if level == 1 {
                let q = &self.quads[grouped(&self.widths, 1, i, j)];
                split.ranges = std::array::from_fn(|k| q.cell_range(k));
                children(&lanes, block, &split, &mut spans);
                for &k in &order {
                    let mut enter = spans.mask[k] & mask & !done;
                    while enter != 0 {
                        let r = enter.trailing_zeros() as usize;
                        enter &= enter - 1;
                        if self.cell_hit(q, 2 * i, 2 * j, k, |t, v| visit(r, t, v, &mut tm[r])) {
                            done |= 1 << r;
                        }
                    }
                }
                continue;
            }
            let node = self.node(level, grouped(&self.widths, level, i, j));
            split.ranges = node.ranges.map(|(lo, hi)| (f64::from(lo), f64::from(hi)));
            children(&lanes, block, &split, &mut spans);
            let (level, i, j) = (block.level - 1, 2 * block.i, 2 * block.j);
            for &k in order.iter().rev() {
                let enter = spans.mask[k] & mask;
                if enter != 0 {
                    stack[sp].write(Block {
                        level,
                        i: i + (k & 1) as u32,
                        j: j + (k >> 1) as u32,
                        mask: enter,
                        ta: spans.s0[k],
                        tb: spans.s1[k],
                    });
                    sp += 1;
                    let (ci, cj) = (i as usize + (k & 1), j as usize + (k >> 1));
                    self.prefetch_children(level.into(), ci, cj);
                }
            }
        }
        done
    }

    /// What block `(i, j)` of level `level` shares with its children, its ranges left
    /// empty; `negative` is which way the packet's rays go along x and z.
    fn split(&self, level: usize, i: usize, j: usize, negative: (bool, bool)) -> Split {
        let (nx, nz) = (self.xs.len() - 1, self.zs.len() - 1);
        let (im, jm) = ((2 * i + 1) << (level - 1), (2 * j + 1) << (level - 1));
        Split {
            xm: if im < nx { self.xs[im] } else { f64::NAN },
            zm: if jm < nz { self.zs[jm] } else { f64::NAN },
            ranges: [(f64::INFINITY, f64::NEG_INFINITY); 4],
            near: negative,
        }
    }
}

/// The spans of every ray of `block` over the block's four children and which rays enter
/// each, by the single-ray walk's arithmetic: the span splits where the ray crosses the
/// block's x and z lines inside it; it starts, across a line it crosses, on the side the
/// rays come from, and along one it does not, on the side of its first piece's middle;
/// a child is entered when the ray's height range over its span meets the child's.
#[inline(always)]
fn children(rays: &Rays, block: &Block, split: &Split, out: &mut Children) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the processor has AVX.
        unsafe { avx::children(rays, block, split, out) };
        return;
    }
    children_lanes(rays, block, split, out);
}

/// [`children`] lane by lane, for any processor; the AVX version does the same operations
/// in the same order, four lanes at a time (a test compares them bit for bit).
fn children_lanes(rays: &Rays, block: &Block, split: &Split, out: &mut Children) {
    out.mask = [0; 4];
    let Split { xm, zm, .. } = *split;
    for r in 0..PACKET {
        let (ta, tb) = (block.ta[r], block.tb[r]);
        let tx = (xm - rays.ox[r]) * rays.inv_x[r];
        let tz = (zm - rays.oz[r]) * rays.inv_z[r];
        let inx = tx > ta && tx < tb;
        let inz = tz > ta && tz < tb;
        let z_first = tz < tx;
        let first_end = if inx && inz && z_first {
            tz
        } else if inx {
            tx
        } else if inz {
            tz
        } else {
            tb
        };
        let mid = 0.5 * (ta + first_end);
        let past_x = if inx {
            split.near.0
        } else {
            rays.ox[r] + mid * rays.dx[r] >= xm
        };
        let past_z = if inz {
            split.near.1
        } else {
            rays.oz[r] + mid * rays.dz[r] >= zm
        };
        // The pieces by their place from the first child: itself, its x neighbour, its z
        // neighbour, the far one; a line crosses the x and the z neighbour not both.
        let pieces = [
            (ta, first_end, true),
            (tx, if inz { tz } else { tb }, inx && !(inz && z_first)),
            (tz, if inx { tx } else { tb }, inz && (!inx || z_first)),
            (if z_first { tx } else { tz }, tb, inx && inz),
        ];
        let (oy, dy, e) = (rays.oy[r], rays.dy[r], rays.e[r]);
        for (k, &(lo, hi)) in split.ranges.iter().enumerate() {
            // Child k is the first child's x neighbour when it lies on the other side of
            // the x line, and so along z.
            let across_x = (k & 1 == 1) != past_x;
            let across_z = (k >> 1 == 1) != past_z;
            let (s0, s1, crossed) = pieces[usize::from(across_x) | usize::from(across_z) << 1];
            let (ya, yb) = (oy + s0 * dy, oy + s1 * dy);
            let meets = ya.max(yb) >= lo - e && ya.min(yb) <= hi + e;
            out.s0[k][r] = s0;
            out.s1[k][r] = s1;
            out.mask[k] |= Mask::from(crossed && meets) << r;
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use std::arch::x86_64::*;

    use super::{Block, Children, Lanes, PACKET, Rays, Split};

    /// [`super::children_lanes`] four lanes at a time.
    #[target_feature(enable = "avx")]
    pub(super) fn children(rays: &Rays, block: &Block, split: &Split, out: &mut Children) {
        out.mask = [0; 4];
        let load = |v: &Lanes, h: usize| {
            // SAFETY: lanes `4 h .. 4 h + 4` of an eight-lane array.
            unsafe { _mm256_loadu_pd(v.as_ptr().add(4 * h)) }
        };
        let all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
        let side = |negative: bool| if negative { all } else { _mm256_setzero_pd() };
        let (near_x, near_z) = (side(split.near.0), side(split.near.1));
        let (xm, zm) = (_mm256_set1_pd(split.xm), _mm256_set1_pd(split.zm));
        let half = _mm256_set1_pd(0.5);
        for h in 0..PACKET / 4 {
            // Four lanes none of whose rays is still walking this block: their spans are
            // never read.
            if (block.mask >> (4 * h)) & 0xf == 0 {
                continue;
            }
            let (ta, tb) = (load(&block.ta, h), load(&block.tb, h));
            let (ox, oz) = (load(&rays.ox, h), load(&rays.oz, h));
            let tx = _mm256_mul_pd(_mm256_sub_pd(xm, ox), load(&rays.inv_x, h));
            let tz = _mm256_mul_pd(_mm256_sub_pd(zm, oz), load(&rays.inv_z, h));
            let inside = |t| {
                _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(t, ta),
                    _mm256_cmp_pd::<_CMP_LT_OQ>(t, tb),
                )
            };
            let (inx, inz) = (inside(tx), inside(tz));
            let both = _mm256_and_pd(inx, inz);
            let z_first = _mm256_cmp_pd::<_CMP_LT_OQ>(tz, tx);
            // blendv(a, b, m): b where m, else a.
            let mut first_end = _mm256_blendv_pd(tb, tz, inz);
            first_end = _mm256_blendv_pd(first_end, tx, inx);
            first_end = _mm256_blendv_pd(first_end, tz, _mm256_and_pd(both, z_first));
            let mid = _mm256_mul_pd(half, _mm256_add_pd(ta, first_end));
            let at = |o, d| _mm256_add_pd(o, _mm256_mul_pd(mid, d));
            let past = |p, m| _mm256_cmp_pd::<_CMP_GE_OQ>(p, m);
            let past_x = _mm256_blendv_pd(past(at(ox, load(&rays.dx, h)), xm), near_x, inx);
            let past_z = _mm256_blendv_pd(past(at(oz, load(&rays.dz, h)), zm), near_z, inz);
            let not = |m| _mm256_xor_pd(m, all);
            let pieces = [
                (ta, first_end, all),
                (
                    tx,
                    _mm256_blendv_pd(tb, tz, inz),
                    _mm256_andnot_pd(_mm256_and_pd(inz, z_first), inx),
                ),
                (
                    tz,
                    _mm256_blendv_pd(tb, tx, inx),
                    _mm256_and_pd(inz, _mm256_or_pd(not(inx), z_first)),
                ),
                (_mm256_blendv_pd(tz, tx, z_first), tb, both),
            ];
            let (oy, dy, e) = (load(&rays.oy, h), load(&rays.dy, h), load(&rays.e, h));
            for (k, &(lo, hi)) in split.ranges.iter().enumerate() {
                let across_x = if k & 1 == 1 { not(past_x) } else { past_x };
                let across_z = if k >> 1 == 1 { not(past_z) } else { past_z };
                let pick = |f: fn(&(__m256d, __m256d, __m256d)) -> __m256d| {
                    let near = _mm256_blendv_pd(f(&pieces[0]), f(&pieces[1]), across_x);
                    let far = _mm256_blendv_pd(f(&pieces[2]), f(&pieces[3]), across_x);
                    _mm256_blendv_pd(near, far, across_z)
                };
                let (s0, s1, crossed) = (pick(|p| p.0), pick(|p| p.1), pick(|p| p.2));
                let ya = _mm256_add_pd(oy, _mm256_mul_pd(s0, dy));
                let yb = _mm256_add_pd(oy, _mm256_mul_pd(s1, dy));
                let lo = _mm256_sub_pd(_mm256_set1_pd(lo), e);
                let hi = _mm256_add_pd(_mm256_set1_pd(hi), e);
                let meets = _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GE_OQ>(_mm256_max_pd(ya, yb), lo),
                    _mm256_cmp_pd::<_CMP_LE_OQ>(_mm256_min_pd(ya, yb), hi),
                );
                let enter = _mm256_and_pd(crossed, meets);
                out.mask[k] |= (_mm256_movemask_pd(enter) as u32) << (4 * h);
                // SAFETY: lanes `4 h .. 4 h + 4` of eight-lane arrays.
                unsafe {
                    _mm256_storeu_pd(out.s0[k].as_mut_ptr().add(4 * h), s0);
                    _mm256_storeu_pd(out.s1[k].as_mut_ptr().add(4 * h), s1);
                }
            }
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// A direction component: sometimes zero (either sign), sometimes tiny.
    fn component(rng: &mut Pcg64) -> f64 {
        match rng.random_range(0..8) {
            0 => 0.0,
            1 => -0.0,
            2 => rng.random_range(-1e-9..1e-9),
            _ => rng.random_range(-1.0..1.0),
        }
    }

    /// Random rays, spans and blocks of every kind the walk meets: lines missing or on a
    /// ray's origin, level rays, empty and flat ranges, heights exactly at a range's end.
    fn case(rng: &mut Pcg64) -> (Rays, Block, Split) {
        let lanes = |rng: &mut Pcg64, f: &dyn Fn(&mut Pcg64) -> f64| -> Lanes {
            std::array::from_fn(|_| f(rng))
        };
        let ox = lanes(rng, &|r| f64::from(r.random_range(-20i32..20)) * 0.25);
        let oz = lanes(rng, &|r| f64::from(r.random_range(-20i32..20)) * 0.25);
        let (dx, dy, dz) = (
            lanes(rng, &component),
            lanes(rng, &component),
            lanes(rng, &component),
        );
        let rays = Rays {
            ox,
            oy: lanes(rng, &|r| f64::from(r.random_range(-8i32..8)) * 0.25),
            oz,
            dx,
            dy,
            dz,
            inv_x: dx.map(|d| 1.0 / d),
            inv_z: dz.map(|d| 1.0 / d),
            e: lanes(rng, &|r| if r.random_bool(0.5) { 0.0 } else { 1e-9 }),
        };
        let ta = lanes(rng, &|r| r.random_range(0.0..4.0));
        let tb: Lanes = std::array::from_fn(|k| {
            ta[k] + rng.random_range(0.0..4.0) * f64::from(rng.random_range(0..2u8))
        });
        let line = |rng: &mut Pcg64| match rng.random_range(0..4) {
            0 => f64::NAN,
            _ => f64::from(rng.random_range(-20i32..20)) * 0.25,
        };
        // Heights on the lattice of quarters too, so that level rays touch ranges' ends.
        let range = |rng: &mut Pcg64| match rng.random_range(0..5) {
            0 => (f64::INFINITY, f64::NEG_INFINITY),
            1 => {
                let y = f64::from(rng.random_range(-8i32..8)) * 0.25;
                (y, y + 0.25 * f64::from(rng.random_range(0..3u8)))
            }
            _ => {
                let (a, b): (f64, f64) = (rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
                (a.min(b), a.max(b))
            }
        };
        let block = Block {
            level: 2,
            i: 0,
            j: 0,
            mask: rng.random_range(0..=Mask::MAX >> (32 - PACKET)),
            ta,
            tb,
        };
        let split = Split {
            xm: line(rng),
            zm: line(rng),
            ranges: std::array::from_fn(|_| range(rng)),
            near: (rng.random_bool(0.5), rng.random_bool(0.5)),
        };
        (rays, block, split)
    }

    #[test]
    fn the_avx_kernel_gives_the_lane_by_lane_bits() {
        if !std::arch::is_x86_feature_detected!("avx") {
            return;
        }
        let mut rng = Pcg64::seed_from_u64(17);
        let empty = || Children {
            s0: [[0.0; PACKET]; 4],
            s1: [[0.0; PACKET]; 4],
            mask: [0; 4],
        };
        let mut entered = 0;
        for _ in 0..20_000 {
            let (rays, block, split) = case(&mut rng);
            let (mut lanes, mut wide) = (empty(), empty());
            children_lanes(&rays, &block, &split, &mut lanes);
            // SAFETY: the processor has AVX.
            unsafe { avx::children(&rays, &block, &split, &mut wide) };
            for k in 0..4 {
                // Lanes outside the block's rays are skipped four at a time by the AVX
                // kernel: only the block's rays are compared.
                assert_eq!(lanes.mask[k] & block.mask, wide.mask[k] & block.mask);
                let mut m = lanes.mask[k] & block.mask;
                entered += m.count_ones();
                while m != 0 {
                    let r = m.trailing_zeros() as usize;
                    m &= m - 1;
                    assert_eq!(lanes.s0[k][r].to_bits(), wide.s0[k][r].to_bits());
                    assert_eq!(lanes.s1[k][r].to_bits(), wide.s1[k][r].to_bits());
                }
            }
        }
        // Lanes enter children in most cases (the comparison is not vacuous).
        assert!(entered > 20_000, "{entered}");
    }
}
