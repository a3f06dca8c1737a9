//! Packets: up to sixteen rays walking the tree together, each node's record read once
//! for all of them.

use glam::DVec3;

use super::{Bvh, Stack, UNUSED, Wide, nearest_last, offer, slabs_scalar};
use crate::Ray;

/// Rays a packet holds at most: lanes are bits of a `u32`, sixteen fill two rows of an
/// 8 x 8-pixel tile.
const PACKET: usize = 16;

/// A stack entry of the packet walk: a node's index or a leaf's first primitive, the
/// leaf's primitive count (0 for a node), the rays that met its box (bit `k` for ray
/// `k`) and the nearest of their entry distances.
type Entry = (u32, u32, u32, f64);

impl Bvh {
    /// Rays [`Bvh::closest_packet`] takes at most.
    pub const PACKET: usize = PACKET;

    /// The nearest hits of `rays` (at most [`Bvh::PACKET`]), `rays[k]` in `(0, t_max[k])`,
    /// walking the tree once for all of them. `test(k, primitive, t_max)` is
    /// [`Bvh::closest`]'s test for `rays[k]`; `nearest[k]` gets what [`Bvh::closest`]
    /// returns for `rays[k]` alone,
    /// the same primitive and the same distance bit for bit. That holds because its
    /// answer does not depend on the order primitives are met in, and the packet meets
    /// them in an order of its own: children nearest first by the nearest entry among the
    /// rays that meet them.
    ///
    /// The packet's gain is in memory: a node is loaded once, and its four boxes are
    /// tested against each ray that reached it. Rays that go the same way (a tile of a
    /// camera's pixels) reach the same nodes; unrelated rays are still answered right,
    /// only without the gain.
    ///
    /// ```
    /// use texfrac_geometry::{Aabb, Bvh, DVec3, Ray};
    ///
    /// // A row of unit boxes along z, and a fan of rays down -z toward them.
    /// let boxes: Vec<Aabb> = (0..100)
    ///     .map(|i| {
    ///         let z = 2.0 * f64::from(i);
    ///         Aabb::new(DVec3::new(-0.5, -0.5, z), DVec3::new(0.5, 0.5, z + 1.0))
    ///     })
    ///     .collect();
    /// let bvh = Bvh::build(&boxes);
    /// let rays: Vec<Ray> = (0..16)
    ///     .map(|k| Ray::new(DVec3::new(0.1 * f64::from(k) - 0.75, 0.0, 500.0), DVec3::NEG_Z))
    ///     .collect();
    /// let entry = |k: usize, i: u32| boxes[i as usize].hit_interval(&rays[k], f64::INFINITY);
    /// let mut nearest = [None; Bvh::PACKET];
    /// let t_max = [f64::INFINITY; Bvh::PACKET];
    /// bvh.closest_packet(&rays, &t_max, |k, i, _| entry(k, i).map(|e| e.0), &mut nearest);
    /// for (k, ray) in rays.iter().enumerate() {
    ///     let alone = bvh.closest(ray, f64::INFINITY, |i, _| entry(k, i).map(|e| e.0));
    ///     assert_eq!(nearest[k], alone);
    /// }
    /// // The middle ten rays meet the nearest box first; three on each side pass beside.
    /// assert!(nearest[3..13].iter().all(|n| n.map(|n| n.0) == Some(99)));
    /// assert!(nearest[..3].iter().chain(&nearest[13..]).all(Option::is_none));
    /// ```
    ///
    /// # Panics
    /// When `rays` holds more than [`Bvh::PACKET`] rays, or `t_max` or `nearest` fewer
    /// than `rays`.
    pub fn closest_packet(
        &self,
        rays: &[Ray],
        t_max: &[f64],
        mut test: impl FnMut(usize, u32, f64) -> Option<f64>,
        nearest: &mut [Option<(u32, f64)>],
    ) {
        assert!(rays.len() <= PACKET, "at most {PACKET} rays a packet");
        let nearest = &mut nearest[..rays.len()];
        nearest.fill(None);
        let mut t_near = [0.0; PACKET];
        t_near[..rays.len()].copy_from_slice(&t_max[..rays.len()]);
        self.walk_packet(rays, &mut t_near, |k, prim, tn| {
            offer(&mut nearest[k], tn, prim, |limit| test(k, prim, limit));
        });
    }

    /// Visits, for each ray `k` of `rays`, every leaf primitive whose box it meets before
    /// `t_near[k]` as the walk stands when the leaf is reached: `visit(k, primitive,
    /// t_near[k])`, which may shorten `t_near[k]`.
    fn walk_packet(
        &self,
        rays: &[Ray],
        t_near: &mut [f64; PACKET],
        mut visit: impl FnMut(usize, u32, &mut f64),
    ) {
        if self.nodes.is_empty() || rays.is_empty() {
            return;
        }
        let mut lanes = Lanes {
            o: [[0.0; PACKET]; 3],
            inv: [[0.0; PACKET]; 3],
        };
        for (k, ray) in rays.iter().enumerate() {
            let inv = DVec3::ONE / ray.dir;
            for axis in 0..3 {
                (lanes.o[axis][k], lanes.inv[axis][k]) = (ray.origin[axis], inv[axis]);
            }
        }
        let mut stack = Stack::<Entry>::new();
        stack.push((0, 0, (1u32 << rays.len()) - 1, 0.0));
        while let Some((index, count, met, near)) = stack.pop() {
            // The rays whose search still reaches this entry.
            let live = bits(met)
                .filter(|&k| near <= t_near[k])
                .fold(0, |m, k| m | 1 << k);
            if count > 0 {
                for k in bits(live) {
                    for p in index..index + count {
                        visit(k, self.order[p as usize], &mut t_near[k]);
                    }
                }
                continue;
            }
            let node = &self.nodes[index as usize];
            let (met, first) = self.children(node, &lanes, t_near, live);
            push_nearest_last(&mut stack, node, &met, &first);
        }
    }

    /// For each child `c` of `node`: which of the `live` lanes meet its box before their
    /// `t_near` (bit `k` for lane `k`, each as [`Bvh`]'s single-ray slab test decides for
    /// that ray alone), and the nearest of their entries.
    #[inline(always)]
    fn children(
        &self,
        node: &Wide,
        lanes: &Lanes,
        t_near: &[f64; PACKET],
        live: u32,
    ) -> ([u32; 4], [f64; 4]) {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is true only where the processor reported AVX.
            return unsafe { avx::children(node, lanes, t_near, live) };
        }
        children_lanes(node, lanes, t_near, live)
    }
}

/// The rays of a packet by axis and lane: origins and the reciprocals of directions.
struct Lanes {
    o: [[f64; PACKET]; 3],
    inv: [[f64; PACKET]; 3],
}

/// [`Bvh::children`] one lane at a time, by the single-ray slab test itself.
fn children_lanes(
    node: &Wide,
    lanes: &Lanes,
    t_near: &[f64; PACKET],
    live: u32,
) -> ([u32; 4], [f64; 4]) {
    let mut met = [0u32; 4];
    let mut first = [f64::INFINITY; 4];
    for k in bits(live) {
        let o = DVec3::from_array(lanes.o.map(|v| v[k]));
        let inv = DVec3::from_array(lanes.inv.map(|v| v[k]));
        let (mask, entry) = slabs_scalar(node, o, inv, t_near[k]);
        for c in bits(mask) {
            met[c] |= 1 << k;
            first[c] = first[c].min(entry[c]);
        }
    }
    (met, first)
}

/// Pushes the children of `node` that some ray met (`met[c]` its rays, `first[c]` their
/// nearest entry) farthest first, so the nearest is walked next.
#[inline(always)]
fn push_nearest_last(stack: &mut Stack<Entry>, node: &Wide, met: &[u32; 4], first: &[f64; 4]) {
    let mask = (0..4).filter(|&c| met[c] != 0).fold(0, |m, c| m | 1 << c);
    let (order, n) = nearest_last(mask, first);
    for &c in &order[..n] {
        let c = c as usize;
        stack.push((node.child[c], node.count[c], met[c], first[c]));
    }
}

/// The set bits of `mask`, lowest first.
#[inline(always)]
fn bits(mut mask: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (mask != 0).then(|| {
            let k = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            k
        })
    })
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use std::arch::x86_64::*;

    use super::{Lanes, PACKET, UNUSED, Wide};

    /// All ones in the lanes whose bit is set in the index, zero elsewhere.
    const LANES_OF: [[u64; 4]; 16] = {
        let mut table = [[0; 4]; 16];
        let mut m = 0;
        while m < 16 {
            let mut k = 0;
            while k < 4 {
                table[m][k] = if m >> k & 1 == 1 { u64::MAX } else { 0 };
                k += 1;
            }
            m += 1;
        }
        table
    };

    /// [`super::children_lanes`] four lanes at a time, each lane with the single-ray
    /// test's operations in its order (`blendv` on the reciprocal's sign bit is its
    /// `inv < 0` choice of near plane, `maxpd`/`minpd` its NaN-passing comparisons), so
    /// the two give the same bits. A lane not live gets `-inf` for its reach, which no
    /// box's span ends before.
    #[target_feature(enable = "avx")]
    pub(super) fn children(
        node: &Wide,
        lanes: &Lanes,
        t_near: &[f64; PACKET],
        live: u32,
    ) -> ([u32; 4], [f64; 4]) {
        let load = |v: &[f64; PACKET], g: usize| {
            // SAFETY: lanes `4 g .. 4 g + 4` of a sixteen-lane array.
            unsafe { _mm256_loadu_pd(v.as_ptr().add(4 * g)) }
        };
        // The boxes in f64, so each bound is one broadcast below.
        let mut lo = [[0.0f64; 4]; 3];
        let mut hi = [[0.0f64; 4]; 3];
        for axis in 0..3 {
            // SAFETY: four f32 of the node in, four f64 out.
            unsafe {
                let l = _mm256_cvtps_pd(_mm_loadu_ps(node.lo[axis].as_ptr()));
                let h = _mm256_cvtps_pd(_mm_loadu_ps(node.hi[axis].as_ptr()));
                _mm256_storeu_pd(lo[axis].as_mut_ptr(), l);
                _mm256_storeu_pd(hi[axis].as_mut_ptr(), h);
            }
        }
        let used: [bool; 4] = std::array::from_fn(|c| node.child[c] != UNUSED);
        let (inf, neg_inf) = (
            _mm256_set1_pd(f64::INFINITY),
            _mm256_set1_pd(f64::NEG_INFINITY),
        );
        let mut met = [0u32; 4];
        let mut first = [inf; 4];
        for g in 0..PACKET / 4 {
            let nibble = (live >> (4 * g)) & 0xf;
            if nibble == 0 {
                continue;
            }
            // SAFETY: a row of the table is four u64.
            let alive = unsafe { _mm256_loadu_pd(LANES_OF[nibble as usize].as_ptr().cast()) };
            let reach = _mm256_blendv_pd(neg_inf, load(t_near, g), alive);
            let o = [0, 1, 2].map(|axis| load(&lanes.o[axis], g));
            let inv = [0, 1, 2].map(|axis| load(&lanes.inv[axis], g));
            for c in (0..4).filter(|&c| used[c]) {
                let mut t0 = _mm256_setzero_pd();
                let mut t1 = reach;
                for axis in 0..3 {
                    let l = _mm256_set1_pd(lo[axis][c]);
                    let h = _mm256_set1_pd(hi[axis][c]);
                    let a = _mm256_mul_pd(_mm256_sub_pd(l, o[axis]), inv[axis]);
                    let b = _mm256_mul_pd(_mm256_sub_pd(h, o[axis]), inv[axis]);
                    t0 = _mm256_max_pd(_mm256_blendv_pd(a, b, inv[axis]), t0);
                    t1 = _mm256_min_pd(_mm256_blendv_pd(b, a, inv[axis]), t1);
                }
                let hit = _mm256_cmp_pd::<_CMP_LE_OQ>(t0, t1);
                met[c] |= (_mm256_movemask_pd(hit) as u32) << (4 * g);
                first[c] = _mm256_min_pd(_mm256_blendv_pd(inf, t0, hit), first[c]);
            }
        }
        let nearest = first.map(|v| {
            let mut x = [0.0; 4];
            // SAFETY: `x` holds four f64.
            unsafe { _mm256_storeu_pd(x.as_mut_ptr(), v) };
            x[0].min(x[1]).min(x[2].min(x[3]))
        });
        (met, nearest)
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    use super::*;
    use crate::bvh::tests::{random_boxes, random_ray, scaled_boxes, scaled_ray};

    #[test]
    fn the_avx_kernel_gives_the_lane_by_lane_bits() {
        if !super::super::has_avx() {
            return;
        }
        let mut rng = Pcg64::seed_from_u64(14);
        for round in 0..3_000 {
            // Boxes and rays on the lattice, or at every scale.
            let n = rng.random_range(1..40);
            let lattice = round % 2 == 0;
            let boxes = if lattice {
                random_boxes(&mut rng, n)
            } else {
                scaled_boxes(&mut rng, n)
            };
            let bvh = Bvh::build(&boxes);
            let mut lanes = Lanes {
                o: [[0.0; PACKET]; 3],
                inv: [[0.0; PACKET]; 3],
            };
            let mut t_near = [0.0; PACKET];
            for (k, reach) in t_near.iter_mut().enumerate() {
                let ray = if lattice {
                    random_ray(&mut rng)
                } else {
                    scaled_ray(&mut rng)
                };
                let inv = DVec3::ONE / ray.dir;
                for axis in 0..3 {
                    (lanes.o[axis][k], lanes.inv[axis][k]) = (ray.origin[axis], inv[axis]);
                }
                *reach = match rng.random_range(0..3) {
                    0 => f64::INFINITY,
                    _ => rng.random_range(0.0..10.0),
                };
            }
            let live = rng.random_range(0..1u32 << PACKET);
            for node in &bvh.nodes {
                let one = children_lanes(node, &lanes, &t_near, live);
                // SAFETY: AVX is present (checked above).
                let four = unsafe { avx::children(node, &lanes, &t_near, live) };
                assert_eq!(one.0, four.0);
                assert_eq!(one.1.map(f64::to_bits), four.1.map(f64::to_bits));
            }
        }
    }
}
