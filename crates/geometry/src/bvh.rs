//! A bounding volume hierarchy over any primitives with bounds: built as a binary tree by
//! the surface area heuristic, then collapsed into nodes of four children whose boxes are
//! stored in f32 and tested four at a time. Rays are walked one at a time or up to
//! sixteen together ([`Bvh::closest_packet`]), with the same answers.

use std::mem::MaybeUninit;

use glam::DVec3;

use crate::numeric::f32_outward;
use crate::{Aabb, Ray};

mod packet;

/// A node of the binary tree the build makes: an interior node's children are `first`
/// and `second`; a leaf's primitives are `order[first..first + count]`.
#[derive(Clone, Copy, Debug)]
struct Binary {
    bounds: Aabb,
    first: u32,
    second: u32,
    count: u32,
}

/// A node of four children (fewer where the tree is thin). Child `k`'s box is
/// `lo[axis][k] ..= hi[axis][k]`, rounded outward to f32 so it holds the f64 box it
/// stands for; `child[k]` is a node's index when `count[k]` is 0, else the first of its
/// `count[k]` primitives in `order`. An unused slot has the empty box `(inf, -inf)`,
/// which no ray meets.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
struct Wide {
    lo: [[f32; 4]; 3],
    hi: [[f32; 4]; 3],
    child: [u32; 4],
    count: [u32; 4],
}

/// A BVH over primitive indices `0..n`.
///
/// Built top-down with the surface area heuristic over 16 centroid bins per axis, split
/// down to single primitives wherever the heuristic finds that cheaper (so most leaves are
/// one primitive, whose own box the node's four-at-once test then decides: on 10,000
/// random spheres 2.0 exact tests a ray instead of 8.6 with leaves of four), then
/// collapsed to four children a node. Large nodes are binned in parallel chunks and their
/// two subtrees built in parallel (rayon), into node slots fixed by the splits alone, so
/// the tree is the same bits on any number of threads. Traversal tests a node's
/// four boxes at once (AVX where the processor has it, else one by one, with the same
/// results), visits the nearer children first and prunes by the closest hit so far; the
/// caller's closure does the exact primitive test.
///
/// The boxes are only a filter, and a generous one: each is the f64 box rounded outward
/// to f32 and tested in f64 arithmetic, which rounds monotonically, so every box the ray
/// meets by [`Aabb::hit_interval`] passes (property-tested against it, on a lattice of
/// tenths and at scales from `10^-40` to `10^40`, past what f32 holds), and which
/// primitive is nearest is decided by the closure alone; of equally near ones, the one of
/// smallest index, so that the order of the walk never shows in an answer.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    nodes: Vec<Wide>,
    order: Vec<u32>,
    bounds: Aabb,
    /// Whether this processor has AVX, looked up once at build.
    avx: bool,
}

const BINS: usize = 16;
/// Primitives a node may hold without the heuristic being asked whether to split it.
const LEAF: usize = 1;
/// No child in this slot.
const UNUSED: u32 = u32::MAX;

fn area(b: &Aabb) -> f64 {
    let d = (b.max - b.min).max(DVec3::ZERO);
    2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
}

/// The box of nothing: the union of it and any box is that box.
const EMPTY: Aabb = Aabb {
    min: DVec3::INFINITY,
    max: DVec3::NEG_INFINITY,
};

fn empty() -> Aabb {
    EMPTY
}

impl Bvh {
    /// Builds the tree over primitives with the given finite bounds.
    ///
    /// # Panics
    /// When there are more than `u32::MAX - 1` primitives.
    pub fn build(bounds: &[Aabb]) -> Bvh {
        Bvh::build_with_leaves(bounds, LEAF)
    }

    /// [`Bvh::build`], but every node of at most `leaf` primitives is a leaf, whatever the
    /// heuristic would say: fewer nodes (about one for every `3 * leaf` primitives rather
    /// than every three), so less memory, for more primitive tests a ray.
    ///
    /// # Panics
    /// When there are more than `u32::MAX - 1` primitives.
    pub fn build_with_leaves(bounds: &[Aabb], leaf: usize) -> Bvh {
        assert!(bounds.len() < UNUSED as usize, "too many primitives");
        let mut order: Vec<u32> = (0..bounds.len() as u32).collect();
        let binary = build_binary(bounds, &mut order, leaf.max(1));
        let mut nodes = Vec::with_capacity(binary.len() / 3 + 1);
        if let Some(root) = binary.first() {
            // The root's slots are the binary root's children, or the root itself when it
            // is a leaf.
            let slots = if root.count > 0 {
                vec![0]
            } else {
                open(&binary, 0)
            };
            collapse(&binary, &slots, &mut nodes);
        }
        Bvh {
            nodes,
            order,
            bounds: binary.first().map_or(empty(), |n| n.bounds),
            avx: has_avx(),
        }
    }

    /// Bounds of everything in the tree.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Bytes the tree holds (its nodes and its primitive order).
    pub fn bytes(&self) -> usize {
        std::mem::size_of_val(self.nodes.as_slice()) + std::mem::size_of_val(self.order.as_slice())
    }

    /// Renumbers the primitives by their places in the leaves, so that a caller who stores
    /// its primitives in that order reads each leaf's from consecutive memory; returns,
    /// for each new number, the old one. (Of equally near primitives the walk then prefers
    /// the smallest new number.)
    pub fn renumber_by_leaves(&mut self) -> Vec<u32> {
        let identity = (0..self.order.len() as u32).collect();
        std::mem::replace(&mut self.order, identity)
    }

    /// Nearest hit along `ray` in `(0, t_max)`: `test(primitive, t_max)` returns the hit
    /// distance of a primitive nearer than `t_max`, if any. Returns the primitive and its
    /// distance; of primitives hit at the same nearest distance, the one of smallest
    /// index, whatever order the walk met them in.
    ///
    /// `test` must give a primitive's nearest hit in `(0, t_max)`, so that a larger
    /// `t_max` can only add hits beyond it: the tie rule asks a primitive of smaller index
    /// than the best so far for hits up to and including the best distance.
    pub fn closest(
        &self,
        ray: &Ray,
        t_max: f64,
        mut test: impl FnMut(u32, f64) -> Option<f64>,
    ) -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        let mut t_near = t_max;
        self.walk(ray, &mut t_near, |prim, tn| {
            offer(&mut best, tn, prim, |limit| test(prim, limit));
            false
        });
        best
    }

    /// `true` when `test(primitive, t_max)` is true for any primitive whose bounds the ray
    /// meets before `t_max`.
    pub fn any(&self, ray: &Ray, t_max: f64, mut test: impl FnMut(u32, f64) -> bool) -> bool {
        let mut t = t_max;
        self.walk(ray, &mut t, |prim, tn| test(prim, *tn))
    }

    /// Calls `visit` with every primitive whose box (as stored, rounded outward to f32)
    /// holds point `p`.
    pub fn containing(&self, p: DVec3, mut visit: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = vec![0u32];
        while let Some(at) = stack.pop() {
            let node = &self.nodes[at as usize];
            for k in 0..4 {
                let inside = (0..3)
                    .all(|a| f64::from(node.lo[a][k]) <= p[a] && p[a] <= f64::from(node.hi[a][k]));
                if !inside || node.child[k] == UNUSED {
                    continue;
                }
                match node.count[k] {
                    0 => stack.push(node.child[k]),
                    n => (node.child[k]..node.child[k] + n)
                        .for_each(|i| visit(self.order[i as usize])),
                }
            }
        }
    }

    /// Visits leaves front to back; `visit` returns `true` to stop.
    fn walk(&self, ray: &Ray, t_max: &mut f64, visit: impl FnMut(u32, &mut f64) -> bool) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is true only where the processor reported AVX.
            return unsafe { self.walk_avx(ray, t_max, visit) };
        }
        self.walk_with(ray, t_max, visit, slabs_scalar)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn walk_avx(
        &self,
        ray: &Ray,
        t_max: &mut f64,
        visit: impl FnMut(u32, &mut f64) -> bool,
    ) -> bool {
        // The closure inherits this function's AVX, which makes the call safe.
        self.walk_with(ray, t_max, visit, |n, o, i, t| avx::slabs(n, o, i, t))
    }

    /// The walk, with `slabs(node, origin, inverse direction, t_max)` giving which of a
    /// node's children the ray meets (bit `k`) and where it enters each.
    #[inline(always)]
    fn walk_with(
        &self,
        ray: &Ray,
        t_max: &mut f64,
        mut visit: impl FnMut(u32, &mut f64) -> bool,
        slabs: impl Fn(&Wide, DVec3, DVec3, f64) -> (u32, [f64; 4]),
    ) -> bool {
        let (o, inv) = (ray.origin, DVec3::ONE / ray.dir);
        let mut stack = Stack::new();
        // The interior node being walked; the nearest child met is walked next without a
        // trip through the stack, the others wait there as (node or first primitive,
        // primitive count (0 for a node), entry distance).
        let mut at = 0u32;
        loop {
            let node = &self.nodes[at as usize];
            let (mask, near) = slabs(node, o, inv, *t_max);
            let slot = |k: u32| {
                let k = k as usize;
                (node.child[k], node.count[k], near[k])
            };
            let rest = mask & mask.wrapping_sub(1);
            let next = if rest == 0 {
                // None or one child met, the commonest cases: nothing to order.
                (mask != 0).then(|| slot(mask.trailing_zeros()))
            } else if rest & (rest - 1) == 0 {
                // Two: the nearer walked next (the later slot on a tie, as the sort does).
                let (a, b) = (slot(mask.trailing_zeros()), slot(rest.trailing_zeros()));
                let (far, nearer) = if a.2 < b.2 { (b, a) } else { (a, b) };
                stack.push(far);
                Some(nearer)
            } else {
                let (order, n) = nearest_last(mask, &near);
                for &k in &order[..n - 1] {
                    stack.push(slot(k));
                }
                Some(slot(order[n - 1]))
            };
            // The next interior node: the child just chosen, or the nearest-pushed one
            // still in reach, leaves visited on the way.
            let mut entry = next;
            loop {
                let Some((index, count, t_enter)) = entry.or_else(|| stack.pop()) else {
                    return false;
                };
                entry = None;
                if t_enter > *t_max {
                    continue;
                }
                if count == 0 {
                    at = index;
                    break;
                }
                for k in index..index + count {
                    if visit(self.order[k as usize], t_max) {
                        return true;
                    }
                }
            }
        }
    }
}

/// Offers primitive `prim`, whose hit `test(t_max)` gives, to a ray's nearest hit so far
/// `best` at distance `t_near`: it becomes the best when nearer, or as near and of
/// smaller index. Then the answer does not depend on the order primitives are met in,
/// which lets packets, which meet them in their own order, give single rays' answers.
#[inline(always)]
fn offer(
    best: &mut Option<(u32, f64)>,
    t_near: &mut f64,
    prim: u32,
    test: impl FnOnce(f64) -> Option<f64>,
) {
    let earlier = best.is_some_and(|(b, _)| prim < b);
    let limit = if earlier { t_near.next_up() } else { *t_near };
    if let Some(t) = test(limit)
        && (t < *t_near || (earlier && t == *t_near))
    {
        *t_near = t;
        *best = Some((prim, t));
    }
}

/// The slots set in `mask` ordered by their entries `near`, the nearest last (of equally
/// near ones, the later slot last), and how many there are: the order children are
/// pushed on the stack in, by the single walk and by packets alike.
#[inline(always)]
fn nearest_last(mut mask: u32, near: &[f64; 4]) -> ([u32; 4], usize) {
    let mut order = [0u32; 4];
    let mut n = 0;
    while mask != 0 {
        let k = mask.trailing_zeros();
        mask &= mask - 1;
        let mut at = n;
        while at > 0 && near[order[at - 1] as usize] < near[k as usize] {
            order[at] = order[at - 1];
            at -= 1;
        }
        order[at] = k;
        n += 1;
    }
    (order, n)
}

/// Whether the processor has AVX (checked at run time: the crate is built for any x86-64).
fn has_avx() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// A node's four slab tests, one lane at a time: for each child the ray's entry and exit
/// over the three slabs, the near plane chosen by the direction's sign, clipped to
/// `(0, t_max)`. A `NaN` (a zero component of the direction with the origin on the plane)
/// does not limit the interval, so such a ray is taken to meet the box.
#[inline(always)]
fn slabs_scalar(node: &Wide, o: DVec3, inv: DVec3, t_max: f64) -> (u32, [f64; 4]) {
    let mut mask = 0;
    let mut near = [0.0; 4];
    for (k, entry) in near.iter_mut().enumerate() {
        let (mut t0, mut t1) = (0.0f64, t_max);
        for axis in 0..3 {
            let (lo, hi) = (f64::from(node.lo[axis][k]), f64::from(node.hi[axis][k]));
            let (a, b) = ((lo - o[axis]) * inv[axis], (hi - o[axis]) * inv[axis]);
            let (n, f) = if inv[axis] < 0.0 { (b, a) } else { (a, b) };
            // `max`/`min` as `maxpd`/`minpd` take them: a NaN first operand gives the
            // second.
            t0 = if n > t0 { n } else { t0 };
            t1 = if f < t1 { f } else { t1 };
        }
        *entry = t0;
        mask |= u32::from(t0 <= t1) << k;
    }
    (mask, near)
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use std::arch::x86_64::*;

    use glam::DVec3;

    use super::Wide;

    /// [`super::slabs_scalar`] four lanes at a time, with the same operations in the same
    /// order (`maxpd` and `minpd` return their second operand when the first is `NaN`, as
    /// the scalar comparisons do), so the two give the same bits.
    #[inline]
    #[target_feature(enable = "avx")]
    pub(super) fn slabs(node: &Wide, o: DVec3, inv: DVec3, t_max: f64) -> (u32, [f64; 4]) {
        let mut t0 = _mm256_setzero_pd();
        let mut t1 = _mm256_set1_pd(t_max);
        for axis in 0..3 {
            // SAFETY: each row is four f32 in the 64-byte aligned node.
            let (lo, hi) = unsafe {
                (
                    _mm256_cvtps_pd(_mm_loadu_ps(node.lo[axis].as_ptr())),
                    _mm256_cvtps_pd(_mm_loadu_ps(node.hi[axis].as_ptr())),
                )
            };
            let (oa, ia) = (_mm256_set1_pd(o[axis]), _mm256_set1_pd(inv[axis]));
            let a = _mm256_mul_pd(_mm256_sub_pd(lo, oa), ia);
            let b = _mm256_mul_pd(_mm256_sub_pd(hi, oa), ia);
            let (n, f) = if inv[axis] < 0.0 { (b, a) } else { (a, b) };
            t0 = _mm256_max_pd(n, t0);
            t1 = _mm256_min_pd(f, t1);
        }
        let mask = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(t0, t1)) as u32;
        let mut near = [0.0; 4];
        // SAFETY: `near` holds four f64.
        unsafe { _mm256_storeu_pd(near.as_mut_ptr(), t0) };
        (mask, near)
    }
}

/// The traversal stack: on the thread's stack up to its capacity, spilling to the heap
/// beyond (a tree deeper than any SAH build of real scenes makes, but never a lost node).
struct Stack<T> {
    fixed: [MaybeUninit<T>; 96],
    len: usize,
    spill: Vec<T>,
}

impl<T: Copy> Stack<T> {
    #[inline(always)]
    fn new() -> Self {
        Stack {
            fixed: [const { MaybeUninit::uninit() }; 96],
            len: 0,
            spill: Vec::new(),
        }
    }

    #[inline(always)]
    fn push(&mut self, e: T) {
        if self.len < self.fixed.len() {
            self.fixed[self.len].write(e);
            self.len += 1;
        } else {
            self.spill.push(e);
        }
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<T> {
        if let Some(e) = self.spill.pop() {
            return Some(e);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: entries below `len` were written by `push`.
        Some(unsafe { self.fixed[self.len].assume_init() })
    }
}

/// A primitive as the build sorts it: its box, its centroid and its index. The build
/// moves these records themselves, so every pass over a node's primitives reads memory in
/// order instead of through the index.
#[derive(Clone, Copy, Debug)]
struct Prim {
    bounds: Aabb,
    centroid: DVec3,
    index: u32,
}

/// Nodes of at least this many primitives build their two subtrees in parallel and bin
/// their primitives in chunks of this size; smaller ones are not worth a task.
const PARALLEL_MIN: usize = 4096;

const BLANK: Binary = Binary {
    bounds: EMPTY,
    first: 0,
    second: 0,
    count: 0,
};

/// The binary SAH tree over `bounds`, reordering `order` so each leaf's primitives are
/// consecutive; node 0 is the root.
///
/// A subtree of `m` primitives owns `2m - 1` consecutive node slots (as many as a tree
/// of single-primitive leaves needs; a leaf of several leaves some unused), its root
/// first, then its first child's slots, then its second's. Where a node lies therefore
/// depends only on the splits above it, never on which thread built what, and subtrees
/// fill their own disjoint slots in parallel: the tree is the same bits on any number of
/// threads.
fn build_binary(bounds: &[Aabb], order: &mut [u32], leaf: usize) -> Vec<Binary> {
    if bounds.is_empty() {
        return Vec::new();
    }
    let mut prims: Vec<Prim> = bounds
        .iter()
        .enumerate()
        .map(|(i, b)| Prim {
            bounds: *b,
            centroid: 0.5 * (b.min + b.max),
            index: i as u32,
        })
        .collect();
    let mut nodes = vec![BLANK; 2 * bounds.len() - 1];
    let boxes = Boxes {
        bounds: union_of(&prims, |p| p.bounds),
        centroids: union_of(&prims, |p| Aabb::new(p.centroid, p.centroid)),
    };
    let tree = Subtree {
        prims: &mut prims,
        first: 0,
        boxes,
        slots: &mut nodes,
        at: 0,
    };
    subtree(tree, leaf);
    for (o, p) in order.iter_mut().zip(&prims) {
        *o = p.index;
    }
    nodes
}

/// A node's box and the box of its primitives' centroids, handed down from the split
/// above so that no pass over the primitives recomputes them.
#[derive(Clone, Copy, Debug)]
struct Boxes {
    bounds: Aabb,
    centroids: Aabb,
}

/// A subtree still to build: its primitives (from `first` on in the final order), their
/// boxes, and its node slots, whose first element is node `at` of the tree.
struct Subtree<'a> {
    prims: &'a mut [Prim],
    first: usize,
    boxes: Boxes,
    slots: &'a mut [Binary],
    at: usize,
}

/// Builds `tree` (leaves of up to `leaf` made without the heuristic).
fn subtree(mut tree: Subtree<'_>, leaf: usize) {
    // The larger side of an uneven split is built in this loop rather than by recursion,
    // so the stack grows only with splits whose both sides are large: at most
    // n / PARALLEL_MIN deep.
    loop {
        let n = tree.prims.len();
        let Some((mid, left_boxes, right_boxes)) = split(tree.prims, &tree.boxes, leaf) else {
            tree.slots[0] = Binary {
                bounds: tree.boxes.bounds,
                first: tree.first as u32,
                second: 0,
                count: n as u32,
            };
            return;
        };
        let (left_prims, right_prims) = tree.prims.split_at_mut(mid);
        let (root, rest) = tree.slots.split_at_mut(1);
        let (left_slots, right_slots) = rest.split_at_mut(2 * mid - 1);
        let left = Subtree {
            prims: left_prims,
            first: tree.first,
            boxes: left_boxes,
            slots: left_slots,
            at: tree.at + 1,
        };
        let right = Subtree {
            prims: right_prims,
            first: tree.first + mid,
            boxes: right_boxes,
            slots: right_slots,
            at: tree.at + 2 * mid,
        };
        root[0] = Binary {
            bounds: tree.boxes.bounds,
            first: left.at as u32,
            second: right.at as u32,
            count: 0,
        };
        if mid >= PARALLEL_MIN && n - mid >= PARALLEL_MIN {
            rayon::join(|| subtree(left, leaf), || subtree(right, leaf));
            return;
        }
        let (smaller, larger) = if mid <= n - mid {
            (left, right)
        } else {
            (right, left)
        };
        subtree(smaller, leaf);
        tree = larger;
    }
}

/// Splits `prims` where the surface area heuristic says (moving the first side to the
/// front) and returns the first side's size and both sides' boxes, or `None` when a leaf
/// is cheaper or there are no more than `leaf` of them.
fn split(prims: &mut [Prim], boxes: &Boxes, leaf: usize) -> Option<(usize, Boxes, Boxes)> {
    let n = prims.len();
    if n <= leaf {
        return None;
    }
    let cb = &boxes.centroids;
    let bins = bin(prims, cb);
    let (axis, cut, left_bounds, right_bounds) = best_split(&bins, cb, &boxes.bounds, n)?;
    let (lo, hi) = (cb.min[axis], cb.max[axis]);
    let (mid, left_centroids, right_centroids) =
        partition_centroids(prims, |p| bin_of(p.centroid[axis], lo, hi) < cut);
    // The heuristic only offers cuts with primitives on both sides, which the partition
    // by the same bins finds.
    debug_assert!(0 < mid && mid < n);
    let left = Boxes {
        bounds: left_bounds,
        centroids: left_centroids,
    };
    let right = Boxes {
        bounds: right_bounds,
        centroids: right_centroids,
    };
    Some((mid, left, right))
}

/// Moves the primitives satisfying `first_side` to the front; returns how many there are
/// and the boxes of each side's centroids.
fn partition_centroids(
    prims: &mut [Prim],
    first_side: impl Fn(&Prim) -> bool,
) -> (usize, Aabb, Aabb) {
    let (mut k, mut a, mut b) = (0, empty(), empty());
    for i in 0..prims.len() {
        let c = Aabb::new(prims[i].centroid, prims[i].centroid);
        if first_side(&prims[i]) {
            prims.swap(i, k);
            k += 1;
            a = a.union(&c);
        } else {
            b = b.union(&c);
        }
    }
    (k, a, b)
}

/// The union of `f` over `prims`, in parallel chunks for a large node (unions are exact,
/// so the chunks do not change the box).
fn union_of(prims: &[Prim], f: impl Fn(&Prim) -> Aabb + Sync) -> Aabb {
    let fold = |c: &[Prim]| c.iter().fold(empty(), |a, p| a.union(&f(p)));
    if prims.len() < 2 * PARALLEL_MIN {
        return fold(prims);
    }
    use rayon::prelude::*;
    prims
        .par_chunks(PARALLEL_MIN)
        .map(fold)
        .reduce(empty, |a, b| a.union(&b))
}

/// The range `(lo, hi)` of centroid box `cb` along `axis`, when the centroids spread
/// along it (so that it can be binned and split).
fn spread(cb: &Aabb, axis: usize) -> Option<(f64, f64)> {
    let (lo, hi) = (cb.min[axis], cb.max[axis]);
    (hi > lo && (hi - lo).is_finite()).then_some((lo, hi))
}

/// Which of the `BINS` bins along an axis centroid coordinate `c` falls in, for centroids
/// spanning `lo..=hi`.
fn bin_of(c: f64, lo: f64, hi: f64) -> usize {
    (((c - lo) / (hi - lo) * BINS as f64) as usize).min(BINS - 1)
}

/// Each axis's bins: the box and the number of the primitives whose centroids fall in
/// each (an axis whose centroids do not spread is left empty).
#[derive(Clone, Copy)]
struct Bins {
    boxes: [[Aabb; BINS]; 3],
    counts: [[u32; BINS]; 3],
}

impl Bins {
    const EMPTY: Bins = Bins {
        boxes: [[EMPTY; BINS]; 3],
        counts: [[0; BINS]; 3],
    };

    fn merge(mut self, other: &Bins) -> Bins {
        for axis in 0..3 {
            for k in 0..BINS {
                self.boxes[axis][k] = self.boxes[axis][k].union(&other.boxes[axis][k]);
                self.counts[axis][k] += other.counts[axis][k];
            }
        }
        self
    }
}

/// `prims` binned along all three axes in one pass (in parallel chunks for a large node:
/// unions and counts are exact, so the chunks do not change the bins).
fn bin(prims: &[Prim], cb: &Aabb) -> Bins {
    let axes = [0, 1, 2].map(|axis| spread(cb, axis));
    let fill = |chunk: &[Prim]| {
        let mut bins = Bins::EMPTY;
        for p in chunk {
            for (axis, range) in axes.iter().enumerate() {
                if let Some((lo, hi)) = *range {
                    let k = bin_of(p.centroid[axis], lo, hi);
                    bins.boxes[axis][k] = bins.boxes[axis][k].union(&p.bounds);
                    bins.counts[axis][k] += 1;
                }
            }
        }
        bins
    };
    if prims.len() < 2 * PARALLEL_MIN {
        return fill(prims);
    }
    use rayon::prelude::*;
    prims
        .par_chunks(PARALLEL_MIN)
        .map(fill)
        .reduce(|| Bins::EMPTY, |a, b| a.merge(&b))
}

/// Up to four binary nodes under interior node `b` that together hold all its
/// primitives: its two children, then repeatedly the largest interior one opened into its
/// own two.
fn open(binary: &[Binary], b: usize) -> Vec<usize> {
    let mut slots = vec![binary[b].first as usize, binary[b].second as usize];
    while slots.len() < 4 {
        let widest = slots
            .iter()
            .enumerate()
            .filter(|&(_, &s)| binary[s].count == 0)
            .max_by(|a, b| area(&binary[*a.1].bounds).total_cmp(&area(&binary[*b.1].bounds)));
        let Some((k, &s)) = widest else { break };
        slots[k] = binary[s].first as usize;
        slots.push(binary[s].second as usize);
    }
    slots
}

/// Appends the wide node whose children are the binary nodes `slots` (and, depth first,
/// the wide nodes of their interior ones); returns its index.
fn collapse(binary: &[Binary], slots: &[usize], nodes: &mut Vec<Wide>) -> u32 {
    let at = nodes.len();
    nodes.push(Wide {
        lo: [[f32::INFINITY; 4]; 3],
        hi: [[f32::NEG_INFINITY; 4]; 3],
        child: [UNUSED; 4],
        count: [0; 4],
    });
    for (k, &s) in slots.iter().enumerate() {
        let b = &binary[s];
        let (child, count) = if b.count > 0 {
            (b.first, b.count)
        } else {
            (collapse(binary, &open(binary, s), nodes), 0)
        };
        let node = &mut nodes[at];
        for axis in 0..3 {
            node.lo[axis][k] = f32_outward(b.bounds.min[axis], true);
            node.hi[axis][k] = f32_outward(b.bounds.max[axis], false);
        }
        node.child[k] = child;
        node.count[k] = count;
    }
    at as u32
}

/// The SAH-best (axis, bin cut) for `n` primitives binned as `bins` within centroid
/// bounds `cb` and node bounds `bb`, with the boxes of the two sides, or `None` when a
/// leaf is cheaper.
fn best_split(bins: &Bins, cb: &Aabb, bb: &Aabb, n: usize) -> Option<(usize, usize, Aabb, Aabb)> {
    let mut best: Option<(f64, usize, usize, Aabb, Aabb)> = None;
    for axis in (0..3).filter(|&axis| spread(cb, axis).is_some()) {
        let (boxes, counts) = (&bins.boxes[axis], &bins.counts[axis]);
        // Left of cut k: bins 0..k, right: k..BINS; sweeps from both ends (unions are
        // exact, so these are the boxes of summing each side afresh).
        let mut right = [(empty(), 0usize); BINS];
        let mut acc = (empty(), 0usize);
        for k in (1..BINS).rev() {
            acc = (acc.0.union(&boxes[k]), acc.1 + counts[k] as usize);
            right[k] = acc;
        }
        let mut left = (empty(), 0usize);
        for cut in 1..BINS {
            left = (
                left.0.union(&boxes[cut - 1]),
                left.1 + counts[cut - 1] as usize,
            );
            let (rb, rn) = right[cut];
            if left.1 == 0 || rn == 0 {
                continue;
            }
            let cost = 0.125
                + (area(&left.0) * left.1 as f64 + area(&rb) * rn as f64) / area(bb).max(1e-300);
            if best.is_none_or(|b| cost < b.0) {
                best = Some((cost, axis, cut, left.0, rb));
            }
        }
    }
    best.filter(|b| b.0 < n as f64)
        .map(|b| (b.1, b.2, b.3, b.4))
}

#[cfg(test)]
mod tests {
    use super::*;

    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// A point of the lattice of tenths, which f32 cannot hold exactly: boxes and ray
    /// origins on it meet on planes where rounding a box inward would lose the ray.
    fn lattice(rng: &mut Pcg64) -> f64 {
        f64::from(rng.random_range(-40i32..40)) * 0.1
    }

    /// Random boxes on the lattice: most small, some flat (zero thickness in y).
    pub(super) fn random_boxes(rng: &mut Pcg64, n: usize) -> Vec<Aabb> {
        (0..n)
            .map(|_| {
                let a = DVec3::new(lattice(rng), lattice(rng), lattice(rng));
                let mut b = DVec3::new(lattice(rng), lattice(rng), lattice(rng));
                if rng.random_range(0..4) == 0 {
                    b.y = a.y;
                }
                Aabb::new(a, b)
            })
            .collect()
    }

    /// Random rays: from lattice points (so some lie on box planes) or anywhere, with
    /// directions that have zero components a third of the time.
    pub(super) fn random_ray(rng: &mut Pcg64) -> Ray {
        let mut o = DVec3::new(
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
        );
        if rng.random_range(0..2) == 0 {
            o = DVec3::new(lattice(rng), lattice(rng), lattice(rng));
        }
        let mut d = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        for axis in 0..3 {
            if rng.random_range(0..3) == 0 {
                d[axis] = if rng.random_range(0..2) == 0 {
                    0.0
                } else {
                    -0.0
                };
            }
        }
        if d == DVec3::ZERO {
            d.x = 1.0;
        }
        Ray::new(o, d)
    }

    /// Checks the walk of `ray` by `t_max` against every box of `boxes` tested alone:
    /// each box [`Aabb::hit_interval`] meets is visited, and [`Bvh::closest`] finds the
    /// nearest entry and, of boxes entered there (lattice boxes often share one), the one
    /// of smallest index. Returns how many boxes the ray meets.
    fn check_walk(bvh: &Bvh, boxes: &[Aabb], ray: &Ray, t_max: f64) -> usize {
        let mut seen = vec![false; boxes.len()];
        let mut t = t_max;
        bvh.walk(ray, &mut t, |p, _| {
            seen[p as usize] = true;
            false
        });
        let mut met = 0;
        for (i, b) in boxes.iter().enumerate() {
            if b.hit_interval(ray, t_max).is_some() {
                met += 1;
                assert!(
                    seen[i],
                    "box {i} {b:?} met by {ray:?} by {t_max} not visited"
                );
            }
        }
        // The test honours its limit, as a shape's does.
        let entry = |i: u32, limit: f64| {
            boxes[i as usize]
                .hit_interval(ray, t_max)
                .map(|e| e.0)
                .filter(|&t| t < limit)
        };
        let brute = (0..boxes.len() as u32)
            .filter_map(|i| entry(i, t_max).map(|e| (e, i)))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let found = bvh.closest(ray, t_max, entry);
        assert_eq!(found.map(|f| (f.1, f.0)), brute, "{ray:?} by {t_max}");
        met
    }

    /// Subtrees built on other threads fill their own slots: the tree must not depend on
    /// how many threads built it (boxes enough for parallel splits several levels down).
    #[test]
    fn the_tree_is_the_same_on_any_number_of_threads() {
        let mut rng = Pcg64::seed_from_u64(17);
        let boxes = random_boxes(&mut rng, 16 * PARALLEL_MIN + 123);
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| Bvh::build(&boxes))
        };
        let one = on(1);
        assert_eq!(one, on(2));
        assert_eq!(one, on(3));
    }

    #[test]
    fn every_box_the_slab_test_meets_is_visited() {
        let mut rng = Pcg64::seed_from_u64(11);
        for round in 0..40 {
            let boxes = random_boxes(&mut rng, 1 + round * 13);
            let bvh = Bvh::build(&boxes);
            for _ in 0..500 {
                check_walk(&bvh, &boxes, &random_ray(&mut rng), f64::INFINITY);
            }
        }
    }

    #[test]
    fn packets_find_what_single_rays_find() {
        let mut rng = Pcg64::seed_from_u64(13);
        let mut ties = 0;
        for round in 0..40 {
            let boxes = random_boxes(&mut rng, 1 + round * 13);
            let bvh = Bvh::build(&boxes);
            for _ in 0..60 {
                // Unrelated rays, or a fan from one origin (a camera's tile).
                let n = rng.random_range(1..=Bvh::PACKET);
                let fan = random_ray(&mut rng);
                let rays: Vec<Ray> = (0..n)
                    .map(|_| match rng.random_range(0..2) {
                        0 => random_ray(&mut rng),
                        _ => {
                            let d = fan.dir + 0.05 * random_ray(&mut rng).dir;
                            Ray::new(fan.origin, if d == DVec3::ZERO { fan.dir } else { d })
                        }
                    })
                    .collect();
                // One distance for the whole packet, or one for each ray.
                let reach = |rng: &mut Pcg64| match rng.random_range(0..2) {
                    0 => f64::INFINITY,
                    _ => rng.random_range(0.0..10.0),
                };
                let shared = reach(&mut rng);
                let each = rng.random_range(0..2) == 0;
                let t_max: Vec<f64> = (0..n)
                    .map(|_| if each { reach(&mut rng) } else { shared })
                    .collect();
                // The test honours its limit, as a shape's does.
                let entry = |k: usize, i: u32, limit: f64| {
                    boxes[i as usize]
                        .hit_interval(&rays[k], f64::INFINITY)
                        .map(|e| e.0)
                        .filter(|&t| t > 0.0 && t < limit)
                };
                let mut nearest = [None; Bvh::PACKET];
                bvh.closest_packet(&rays, &t_max, entry, &mut nearest);
                for (k, ray) in rays.iter().enumerate() {
                    let alone = bvh.closest(ray, t_max[k], |i, l| entry(k, i, l));
                    assert_eq!(
                        nearest[k].map(|n| (n.0, n.1.to_bits())),
                        alone.map(|a| (a.0, a.1.to_bits())),
                        "{ray:?}"
                    );
                    if let Some((p, t)) = alone {
                        ties += (0..boxes.len() as u32)
                            .any(|i| i != p && entry(k, i, t.next_up()) == Some(t))
                            as usize;
                    }
                }
            }
        }
        // The rays met ties, which the single walk and the packet's order break alike.
        assert!(ties > 100, "{ties} ties");
    }

    #[test]
    fn avx_and_one_lane_at_a_time_give_the_same_bits() {
        if !has_avx() {
            return;
        }
        let mut rng = Pcg64::seed_from_u64(12);
        for _ in 0..20_000 {
            let boxes = random_boxes(&mut rng, 4);
            let bvh = Bvh::build(&boxes);
            let ray = random_ray(&mut rng);
            let (o, inv) = (ray.origin, DVec3::ONE / ray.dir);
            let t_max = if rng.random_range(0..2) == 0 {
                f64::INFINITY
            } else {
                rng.random_range(0.0..10.0)
            };
            for node in &bvh.nodes {
                let one = slabs_scalar(node, o, inv, t_max);
                // SAFETY: AVX is present (checked above).
                let four = unsafe { avx::slabs(node, o, inv, t_max) };
                assert_eq!(one.0, four.0, "{ray:?}");
                for k in 0..4 {
                    if one.0 >> k & 1 == 1 {
                        assert_eq!(one.1[k].to_bits(), four.1[k].to_bits(), "{ray:?}");
                    }
                }
            }
        }
    }

    /// A number of random sign and size `10^-40 .. 10^40`, or a small integer, or zero.
    fn scaled(rng: &mut Pcg64) -> f64 {
        let m: f64 = rng.random_range(-1.0..1.0);
        match rng.random_range(0..6) {
            0 => 0.0,
            1 => f64::from(rng.random_range(-3i32..3)),
            _ => m * 10f64.powi(rng.random_range(-40..40)),
        }
    }

    /// Boxes at every scale, each about a point of [`scaled`] with sides of [`scaled`]
    /// sizes (some of them flat, some past what f32 holds).
    pub(super) fn scaled_boxes(rng: &mut Pcg64, n: usize) -> Vec<Aabb> {
        (0..n)
            .map(|_| {
                let a = DVec3::new(scaled(rng), scaled(rng), scaled(rng));
                let d = DVec3::new(scaled(rng), scaled(rng), scaled(rng)).abs();
                Aabb::new(a, a + d)
            })
            .collect()
    }

    /// Rays at every scale: origins and direction components of [`scaled`], some of them
    /// zero, some past what f32 holds (reciprocals past `f32::MAX` among them).
    pub(super) fn scaled_ray(rng: &mut Pcg64) -> Ray {
        let o = DVec3::new(scaled(rng), scaled(rng), scaled(rng));
        let mut d = DVec3::new(scaled(rng), scaled(rng), scaled(rng));
        if d == DVec3::ZERO {
            d.x = 1.0;
        }
        Ray::new(o, d)
    }

    #[test]
    fn every_box_met_at_any_scale_is_visited() {
        let mut rng = Pcg64::seed_from_u64(15);
        let mut met = 0;
        for round in 0..2_000 {
            let boxes = scaled_boxes(&mut rng, 1 + round % 30);
            let bvh = Bvh::build(&boxes);
            for _ in 0..20 {
                let ray = scaled_ray(&mut rng);
                // A random box's centre as the target a third of the time, so that many
                // rays meet boxes at all.
                let ray = match rng.random_range(0..3) {
                    0 => {
                        let b = &boxes[rng.random_range(0..boxes.len())];
                        let d = 0.5 * (b.min + b.max) - ray.origin;
                        if d.is_finite() && d != DVec3::ZERO {
                            Ray::new(ray.origin, d)
                        } else {
                            ray
                        }
                    }
                    _ => ray,
                };
                let t_max = match rng.random_range(0..3) {
                    0 => f64::INFINITY,
                    _ => scaled(&mut rng).abs(),
                };
                met += check_walk(&bvh, &boxes, &ray, t_max);
            }
        }
        assert!(met > 5_000, "{met} boxes met");
    }

    #[test]
    fn finds_the_nearest_of_many_boxes() {
        // A row of unit boxes along z; the ray along -z from far away hits the nearest.
        let boxes: Vec<Aabb> = (0..100)
            .map(|i| {
                let z = f64::from(i) * 2.0;
                Aabb::new(DVec3::new(-0.5, -0.5, z), DVec3::new(0.5, 0.5, z + 1.0))
            })
            .collect();
        let bvh = Bvh::build(&boxes);
        let ray = Ray::new(DVec3::new(0.0, 0.0, 1000.0), DVec3::NEG_Z);
        let mut tested = 0;
        let hit = bvh.closest(&ray, f64::INFINITY, |p, _| {
            tested += 1;
            boxes[p as usize]
                .hit_interval(&ray, f64::INFINITY)
                .map(|x| x.0)
        });
        assert_eq!(hit.map(|h| h.0), Some(99));
        assert!(tested < 30, "pruning: {tested} primitives tested");
        assert!(bvh.any(&ray, f64::INFINITY, |_, _| true));
        let miss = Ray::new(DVec3::new(3.0, 0.0, 1000.0), DVec3::NEG_Z);
        assert!(
            bvh.closest(&miss, f64::INFINITY, |_, _| Some(1.0))
                .is_none()
        );
        assert!(
            Bvh::build(&[])
                .closest(&ray, 1.0, |_, _| Some(0.5))
                .is_none()
        );
    }
}
