//! A bounding volume hierarchy over any primitives with bounds, built by the surface area
//! heuristic.

use glam::DVec3;

use crate::{Aabb, Ray};

/// A node of the flattened tree: an interior node's children are `first` and `second`;
/// a leaf's primitives are `order[first..first + count]`.
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    first: u32,
    second: u32,
    count: u32,
}

/// A binary BVH over primitive indices `0..n`.
///
/// Built top-down with the surface area heuristic over 16 centroid bins per axis, leaves of
/// at most 4 primitives. Traversal visits the nearer child first and prunes by the closest
/// hit so far; the caller's closure does the exact primitive test.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

const BINS: usize = 16;
const LEAF: usize = 4;

fn area(b: &Aabb) -> f64 {
    let d = (b.max - b.min).max(DVec3::ZERO);
    2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
}

fn empty() -> Aabb {
    Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    }
}

impl Bvh {
    /// Builds the tree over primitives with the given finite bounds.
    ///
    /// # Panics
    /// When there are more than `u32::MAX` primitives.
    pub fn build(bounds: &[Aabb]) -> Bvh {
        assert!(bounds.len() < u32::MAX as usize, "too many primitives");
        let mut order: Vec<u32> = (0..bounds.len() as u32).collect();
        let centroids: Vec<DVec3> = bounds.iter().map(|b| 0.5 * (b.min + b.max)).collect();
        let mut nodes = Vec::with_capacity(2 * bounds.len().max(1));
        if bounds.is_empty() {
            return Bvh { nodes, order };
        }
        nodes.push(Node {
            bounds: empty(),
            first: 0,
            second: 0,
            count: 0,
        });
        // (node index, start, end) still to split.
        let mut work = vec![(0usize, 0usize, bounds.len())];
        while let Some((ni, start, end)) = work.pop() {
            let prims = &mut order[start..end];
            let bb = prims
                .iter()
                .fold(empty(), |a, &i| a.union(&bounds[i as usize]));
            let cb = prims.iter().fold(empty(), |a, &i| {
                a.union(&Aabb::new(centroids[i as usize], centroids[i as usize]))
            });
            nodes[ni].bounds = bb;
            let n = end - start;
            let split = if n <= LEAF {
                None
            } else {
                best_split(prims, bounds, &centroids, &cb, &bb)
            };
            let Some((axis, cut)) = split else {
                nodes[ni] = Node {
                    bounds: bb,
                    first: start as u32,
                    second: 0,
                    count: n as u32,
                };
                continue;
            };
            let (lo, hi) = (cb.min[axis], cb.max[axis]);
            let bin_of = |c: f64| (((c - lo) / (hi - lo) * BINS as f64) as usize).min(BINS - 1);
            let mut mid = partition(prims, |&i| bin_of(centroids[i as usize][axis]) < cut);
            if mid == 0 || mid == n {
                mid = n / 2; // degenerate: split in the middle of the order
            }
            let left = nodes.len();
            nodes.push(Node {
                bounds: empty(),
                first: 0,
                second: 0,
                count: 0,
            });
            nodes.push(Node {
                bounds: empty(),
                first: 0,
                second: 0,
                count: 0,
            });
            nodes[ni] = Node {
                bounds: bb,
                first: left as u32,
                second: left as u32 + 1,
                count: 0,
            };
            work.push((left, start, start + mid));
            work.push((left + 1, start + mid, end));
        }
        Bvh { nodes, order }
    }

    /// Bounds of everything in the tree.
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(empty(), |n| n.bounds)
    }

    /// Nearest hit along `ray` in `(0, t_max)`: `test(primitive, t_max)` returns the hit
    /// distance of a primitive nearer than `t_max`, if any. Returns the primitive and its
    /// distance.
    pub fn closest(
        &self,
        ray: &Ray,
        t_max: f64,
        mut test: impl FnMut(u32, f64) -> Option<f64>,
    ) -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        let mut t_near = t_max;
        self.walk(ray, &mut t_near, |prim, tn| {
            if let Some(t) = test(prim, *tn)
                && t < *tn
            {
                *tn = t;
                best = Some((prim, t));
            }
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

    /// Visits leaves front to back; `visit` returns `true` to stop.
    fn walk(
        &self,
        ray: &Ray,
        t_max: &mut f64,
        mut visit: impl FnMut(u32, &mut f64) -> bool,
    ) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut stack = [0u32; 64];
        let mut top = 0usize;
        if self.nodes[0].bounds.hit_interval(ray, *t_max).is_none() {
            return false;
        }
        stack[top] = 0;
        top += 1;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if node.bounds.hit_interval(ray, *t_max).is_none() {
                continue;
            }
            if node.count > 0 {
                for k in node.first..node.first + node.count {
                    if visit(self.order[k as usize], t_max) {
                        return true;
                    }
                }
                continue;
            }
            let (a, b) = (node.first as usize, node.second as usize);
            let ta = self.nodes[a].bounds.hit_interval(ray, *t_max).map(|x| x.0);
            let tb = self.nodes[b].bounds.hit_interval(ray, *t_max).map(|x| x.0);
            // Push the farther first so the nearer is visited first.
            let mut push = |i: usize| {
                if top < stack.len() {
                    stack[top] = i as u32;
                    top += 1;
                }
            };
            match (ta, tb) {
                (Some(x), Some(y)) if x <= y => {
                    push(b);
                    push(a);
                }
                (Some(_), Some(_)) => {
                    push(a);
                    push(b);
                }
                (Some(_), None) => push(a),
                (None, Some(_)) => push(b),
                (None, None) => {}
            }
        }
        false
    }
}

/// The SAH-best (axis, bin cut) for `prims`, or `None` when a leaf is cheaper.
fn best_split(
    prims: &[u32],
    bounds: &[Aabb],
    centroids: &[DVec3],
    cb: &Aabb,
    bb: &Aabb,
) -> Option<(usize, usize)> {
    let mut best: Option<(f64, usize, usize)> = None;
    for (axis, (lo, hi)) in cb
        .min
        .to_array()
        .into_iter()
        .zip(cb.max.to_array())
        .enumerate()
    {
        if hi <= lo || !(hi - lo).is_finite() {
            continue;
        }
        let mut bin_box = [empty(); BINS];
        let mut bin_n = [0usize; BINS];
        for &i in prims {
            let c = centroids[i as usize][axis];
            let b = (((c - lo) / (hi - lo) * BINS as f64) as usize).min(BINS - 1);
            bin_box[b] = bin_box[b].union(&bounds[i as usize]);
            bin_n[b] += 1;
        }
        for cut in 1..BINS {
            let (mut lb, mut ln, mut rb, mut rn) = (empty(), 0, empty(), 0);
            for k in 0..cut {
                lb = lb.union(&bin_box[k]);
                ln += bin_n[k];
            }
            for k in cut..BINS {
                rb = rb.union(&bin_box[k]);
                rn += bin_n[k];
            }
            if ln == 0 || rn == 0 {
                continue;
            }
            let cost =
                0.125 + (area(&lb) * ln as f64 + area(&rb) * rn as f64) / area(bb).max(1e-300);
            if best.is_none_or(|b| cost < b.0) {
                best = Some((cost, axis, cut));
            }
        }
    }
    best.filter(|b| b.0 < prims.len() as f64)
        .map(|b| (b.1, b.2))
}

/// Moves the elements satisfying `pred` to the front; returns how many there are.
fn partition(v: &mut [u32], pred: impl Fn(&u32) -> bool) -> usize {
    let mut k = 0;
    for i in 0..v.len() {
        if pred(&v[i]) {
            v.swap(i, k);
            k += 1;
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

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
