//! Triangle meshes with a BVH.

use glam::{DVec2, DVec3};

use std::sync::OnceLock;

use super::heightfield::{HeightGrid, PACKET, way};
use crate::error::finite_vec;
use crate::shape::{blocked_one_by_one, hits_one_by_one};
use crate::{Aabb, BasicHit, Bvh, GeometryError, Hit, Part, Parts, Ray, Shape, SurfacePoint};

/// An indexed triangle mesh, ray-traced through a [`Bvh`] with a watertight ray-triangle
/// test (rays cannot slip between triangles that share an edge). A mesh that is a height
/// field on a grid (every vertex on one of a few `x` and `z` values, every triangle in one
/// grid cell, one height at each grid point: a terrain) is walked instead through a
/// min/max quadtree over the grid, with the same triangle test; the BVH stays as the
/// reference path ([`TriangleMesh::intersect_reference`]).
///
/// Triangle `i` is [`Part::Face`]`(i)`, parameterised by barycentric coordinates:
/// `P(u, v) = p0 + u (p1 - p0) + v (p2 - p0)`; its geometric normal
/// `(p1 - p0) x (p2 - p0)` faces the side from which the vertices run counter-clockwise.
/// With vertex normals the shading normal interpolates them (turned to the geometric
/// normal's side); texture coordinates of the files are not used: a hit's `(u, v)` are
/// its barycentric coordinates.
#[derive(Clone, Debug)]
pub struct TriangleMesh {
    positions: Vec<DVec3>,
    normals: Option<Vec<DVec3>>,
    triangles: Vec<[u32; 3]>,
    /// Built in `new`, except for height fields, whose rays walk `grid`: there it is the
    /// reference path, built on first use.
    bvh: OnceLock<Bvh>,
    bounds: Aabb,
    /// Set when the mesh is a height field on a grid (a terrain): rays walk it instead of
    /// the BVH, which stays as the reference path.
    grid: Option<HeightGrid>,
    closed: bool,
}

impl TriangleMesh {
    /// A mesh of `triangles` (indices into `positions`), with optional per-vertex normals.
    /// Fails on an empty mesh, an index out of range, non-finite positions or normals, or a
    /// normal count different from the vertex count. Degenerate (zero-area) triangles are
    /// kept but can never be hit.
    pub fn new(
        positions: Vec<DVec3>,
        triangles: Vec<[u32; 3]>,
        normals: Option<Vec<DVec3>>,
    ) -> Result<Self, GeometryError> {
        if triangles.is_empty() {
            return Err(GeometryError::EmptyMesh);
        }
        for &p in &positions {
            finite_vec("vertex position", p)?;
        }
        if let Some(n) = &normals {
            if n.len() != positions.len() {
                return Err(GeometryError::MeshIndex {
                    index: n.len() as u64,
                    vertices: positions.len() as u64,
                });
            }
            for &v in n {
                finite_vec("vertex normal", v)?;
            }
        }
        if let Some(&bad) = triangles
            .iter()
            .flatten()
            .find(|&&i| i as usize >= positions.len())
        {
            return Err(GeometryError::MeshIndex {
                index: u64::from(bad),
                vertices: positions.len() as u64,
            });
        }
        let closed = is_closed_manifold(&triangles);
        let grid = HeightGrid::build(&positions, &triangles);
        let boxes = triangle_bounds(&positions, &triangles);
        let bounds = boxes.iter().skip(1).fold(boxes[0], |u, b| u.union(b));
        let bvh = OnceLock::new();
        if grid.is_none() {
            let _ = bvh.set(Bvh::build(&boxes));
        }
        Ok(Self {
            positions,
            normals,
            triangles,
            bvh,
            bounds,
            grid,
            closed,
        })
    }

    /// [`TriangleMesh::new`] from `f32` positions and normals (as terrain generators, mesh
    /// files and GPU buffers hold them), each widened exactly to `f64`.
    pub fn from_f32(
        positions: &[[f32; 3]],
        triangles: Vec<[u32; 3]>,
        normals: Option<&[[f32; 3]]>,
    ) -> Result<Self, GeometryError> {
        let widen = |v: &[[f32; 3]]| v.iter().map(|p| DVec3::from(p.map(f64::from))).collect();
        Self::new(widen(positions), triangles, normals.map(widen))
    }

    /// The BVH (built now if it was left for first use).
    fn bvh(&self) -> &Bvh {
        self.bvh
            .get_or_init(|| Bvh::build(&triangle_bounds(&self.positions, &self.triangles)))
    }

    /// Bytes the mesh holds: its vertices, normals and triangles, and its BVH or (for a
    /// height field) its grid's quadtree, with the BVH if a reference walk built it.
    pub fn bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(self.positions.as_slice())
            + self
                .normals
                .as_ref()
                .map_or(0, |n| size_of_val(n.as_slice()))
            + size_of_val(self.triangles.as_slice())
            + self.bvh.get().map_or(0, Bvh::bytes)
            + self.grid.as_ref().map_or(0, HeightGrid::bytes)
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// Triangles as vertex indices.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Per-vertex normals, if given.
    pub fn normals(&self) -> Option<&[DVec3]> {
        self.normals.as_deref()
    }

    /// Whether rays walk a min/max quadtree over the mesh's grid (a height field, such as a
    /// terrain) rather than its BVH.
    pub fn is_height_field(&self) -> bool {
        self.grid.is_some()
    }

    /// The nearest hit through the BVH, whatever the fast path: the reference the
    /// height-field walk is checked against (same triangles, same exact test).
    pub fn intersect_reference(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        let mut weights = [0.0; 3];
        let (i, t) = self.bvh().closest(ray, t_max, |i, tm| {
            // Every hit returned is nearer than the best so far, so it becomes the best.
            let (t, w) = self.hit_triangle(ray, i, tm)?;
            weights = w;
            Some(t)
        })?;
        Some(face_hit(ray, i, t, weights))
    }

    /// Occlusion through the BVH (the reference path).
    pub fn occluded_reference(&self, ray: &Ray, t_max: f64) -> bool {
        self.bvh()
            .any(ray, t_max, |i, tm| self.hit_triangle(ray, i, tm).is_some())
    }

    /// Calls `walk(packet, limits, index)` for the packets of `rays`: sixteen consecutive
    /// rays at most, those going the same way along `x` and along `z` together, with
    /// each one's distance (`t_max[k]` for `rays[k]`) and its index in `rays`.
    fn in_packets(
        rays: &[Ray],
        t_max: &[f64],
        mut walk: impl FnMut(&[&Ray], &[f64], &[usize; PACKET]),
    ) {
        assert_eq!(rays.len(), t_max.len(), "a t_max for each ray");
        for (c, chunk) in rays.chunks(PACKET).enumerate() {
            for going in 0..4 {
                let mut index = [0usize; PACKET];
                let mut packet = [&chunk[0]; PACKET];
                let mut limits = [0.0; PACKET];
                let mut n = 0;
                for (k, ray) in chunk.iter().enumerate() {
                    if way(ray) == going {
                        let at = c * PACKET + k;
                        (index[n], packet[n], limits[n]) = (at, ray, t_max[at]);
                        n += 1;
                    }
                }
                if n > 0 {
                    walk(&packet[..n], &limits[..n], &index);
                }
            }
        }
    }

    fn corners(&self, i: u32) -> [DVec3; 3] {
        self.triangles[i as usize].map(|k| self.positions[k as usize])
    }

    /// Watertight ray-triangle test (Woop, Benthin and Wald 2013): `t` and the barycentric
    /// weights of the three corners.
    fn hit_triangle(&self, ray: &Ray, i: u32, t_max: f64) -> Option<(f64, [f64; 3])> {
        watertight(ray, self.corners(i), t_max)
    }

    /// The vertex normals of face `i` interpolated at barycentric `(u, v)`, normalised.
    fn interpolated_normal(&self, i: u32, uv: DVec2) -> Option<DVec3> {
        let normals = self.normals.as_ref()?;
        let [n0, n1, n2] = self.triangles[i as usize].map(|k| normals[k as usize]);
        let n = (1.0 - uv.x - uv.y) * n0 + uv.x * n1 + uv.y * n2;
        (n.length_squared() > 0.0).then(|| n.normalize())
    }

    fn eval(&self, i: u32, uv: DVec2) -> SurfacePoint {
        let [p0, p1, p2] = self.corners(i);
        let (e1, e2) = (p1 - p0, p2 - p0);
        let n = e1.cross(e2);
        SurfacePoint {
            p: p0 + uv.x * e1 + uv.y * e2,
            dpdu: e1,
            dpdv: e2,
            n: if n.length_squared() > 0.0 {
                n.normalize()
            } else {
                DVec3::Y
            },
        }
    }
}

impl Shape for TriangleMesh {
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        let Some(grid) = &self.grid else {
            return self.intersect_reference(ray, t_max);
        };
        let mut best: Option<(u32, f64, [f64; 3])> = None;
        let mut tm = t_max;
        // The walk stops after the first cell along the ray with a hit: it holds the
        // nearest one.
        grid.walk(ray, &mut tm, |i, corners, tn| {
            let Some((t, w)) = watertight(ray, corners, *tn) else {
                return false;
            };
            *tn = t;
            best = Some((i, t, w));
            true
        });
        let (i, t, w) = best?;
        Some(face_hit(ray, i, t, w))
    }

    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        match &self.grid {
            Some(grid) => {
                let mut tm = t_max;
                grid.walk(ray, &mut tm, |_, corners, tn| {
                    watertight(ray, corners, *tn).is_some()
                })
            }
            None => self.occluded_reference(ray, t_max),
        }
    }

    fn hit_record(&self, ray: &Ray, basic: &BasicHit) -> Hit {
        let Part::Face(i) = basic.part else {
            unreachable!("a mesh hit is a face")
        };
        let [p0, p1, p2] = self.corners(i);
        let b = match basic.uv {
            Some(uv) => [1.0 - uv.x - uv.y, uv.x, uv.y],
            None => self
                .hit_triangle(ray, i, f64::INFINITY)
                .map_or([1.0 / 3.0; 3], |h| h.1),
        };
        let p = b[0] * p0 + b[1] * p1 + b[2] * p2;
        let uv = DVec2::new(b[1], b[2]);
        let s = SurfacePoint {
            p,
            ..self.eval(i, uv)
        };
        let err = (b[0] * p0).abs() + (b[1] * p1).abs() + (b[2] * p2).abs();
        let mut hit = Hit::on_surface(
            basic.t,
            basic.part,
            uv,
            s,
            crate::gamma(7) * err.max_element(),
        );
        if let Some(n) = self.interpolated_normal(i, uv) {
            hit.ns = if n.dot(hit.ng) < 0.0 { -n } else { n };
        }
        hit
    }

    fn shading_normal(&self, part: Part, uv: DVec2) -> Option<DVec3> {
        match part {
            Part::Face(i) if (i as usize) < self.triangles.len() => self.interpolated_normal(i, uv),
            _ => None,
        }
    }

    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
        match part {
            Part::Face(i) if (i as usize) < self.triangles.len() => Some(self.eval(i, uv)),
            _ => None,
        }
    }

    /// `true` when every edge is shared by exactly two triangles that run along it in
    /// opposite directions (a closed, consistently wound surface).
    fn parts(&self) -> Parts {
        Parts {
            faces: self.triangles.len() as u32,
            ..Parts::default()
        }
    }

    fn is_closed(&self) -> bool {
        self.closed
    }

    /// A height field's packets share each quadtree block's work among their rays.
    fn gains_from_packets(&self) -> bool {
        self.grid.is_some()
    }

    /// The nearest hits of many rays: `hits[k]` becomes what
    /// [`basic_intersect`](Shape::basic_intersect) gives `rays[k]` up to `t_max[k]`, bit
    /// for bit. On a
    /// height field the rays are walked through the quadtree sixteen at a time (those of
    /// each sixteen going the same way along `x` and along `z` together), which for
    /// coherent rays, such as a camera's taken two rows of an 8 x 8 tile at a time, shares
    /// each block's work among them.
    /// Panics when the three slices differ in length.
    ///
    /// ```
    /// use texfrac_geometry::{DVec3, Ray, Shape, TriangleMesh};
    ///
    /// // A 4 x 4-cell height field: a grid of points, two triangles a cell.
    /// let mut positions = Vec::new();
    /// for z in 0..5 {
    ///     for x in 0..5 {
    ///         positions.push(DVec3::new(x as f64, 0.1 * ((x * z) % 3) as f64, z as f64));
    ///     }
    /// }
    /// let mut triangles = Vec::new();
    /// for j in 0..4u32 {
    ///     for i in 0..4u32 {
    ///         let (a, b) = (5 * j + i, 5 * (j + 1) + i);
    ///         triangles.push([a, b, a + 1]);
    ///         triangles.push([a + 1, b, b + 1]);
    ///     }
    /// }
    /// let terrain = TriangleMesh::new(positions, triangles, None).unwrap();
    /// assert!(terrain.is_height_field());
    /// // A camera's worth of rays: one origin, neighbouring directions.
    /// let origin = DVec3::new(2.0, 2.0, -1.0);
    /// let rays: Vec<Ray> = (0..16)
    ///     .map(|k| Ray::new(origin, DVec3::new(0.05 * k as f64 - 0.4, -0.5, 1.0)))
    ///     .collect();
    /// let mut hits = vec![None; rays.len()];
    /// terrain.basic_intersect_packet(&rays, &vec![f64::INFINITY; rays.len()], &mut hits);
    /// for (ray, hit) in rays.iter().zip(&hits) {
    ///     assert!(hit.is_some());
    ///     assert_eq!(*hit, terrain.basic_intersect(ray, f64::INFINITY));
    /// }
    /// ```
    fn basic_intersect_packet(&self, rays: &[Ray], t_max: &[f64], hits: &mut [Option<BasicHit>]) {
        let Some(grid) = &self.grid else {
            return hits_one_by_one(self, rays, t_max, hits);
        };
        assert_eq!(rays.len(), hits.len(), "a hit for each ray");
        Self::in_packets(rays, t_max, |packet, limits, index| {
            let mut best = [None; PACKET];
            grid.walk_packet(packet, limits, |r, i, corners, tn| {
                let Some((t, w)) = watertight(packet[r], corners, *tn) else {
                    return false;
                };
                *tn = t;
                best[r] = Some((i, t, w));
                true
            });
            for (r, found) in best[..packet.len()].iter().enumerate() {
                hits[index[r]] = found.map(|(i, t, w)| face_hit(packet[r], i, t, w));
            }
        });
    }

    /// Whether anything blocks each ray before its distance: `blocked[k]` becomes what
    /// [`occluded`](Shape::occluded) gives `rays[k]` up to `t_max[k]`. On a height field
    /// the rays are walked sixteen at a time as by
    /// [`basic_intersect_packet`](Self::basic_intersect_packet), which suits shadow rays
    /// from neighbouring hits toward one light. Panics when the three differ in length.
    ///
    /// ```
    /// use texfrac_geometry::{DVec3, Ray, Shape, TriangleMesh};
    ///
    /// // A flat 4 x 4-cell ground with one raised grid point in the middle.
    /// let mut positions = Vec::new();
    /// for z in 0..5 {
    ///     for x in 0..5 {
    ///         let y = if (x, z) == (2, 2) { 1.0 } else { 0.0 };
    ///         positions.push(DVec3::new(x as f64, y, z as f64));
    ///     }
    /// }
    /// let mut triangles = Vec::new();
    /// for j in 0..4u32 {
    ///     for i in 0..4u32 {
    ///         let (a, b) = (5 * j + i, 5 * (j + 1) + i);
    ///         triangles.push([a, b, a + 1]);
    ///         triangles.push([a + 1, b, b + 1]);
    ///     }
    /// }
    /// let ground = TriangleMesh::new(positions, triangles, None).unwrap();
    /// // From points just above the flat ground on either side of the bump, toward a low
    /// // light beyond it.
    /// let light = DVec3::new(6.0, 0.6, 2.0);
    /// let rays: Vec<Ray> = [0.25, 0.5, 0.75, 1.0, 3.0, 3.25, 3.5, 3.75]
    ///     .iter()
    ///     .map(|&x| {
    ///         let o = DVec3::new(x, 0.01, 2.0);
    ///         Ray::new(o, light - o)
    ///     })
    ///     .collect();
    /// let t_max = vec![1.0; rays.len()];
    /// let mut blocked = vec![false; rays.len()];
    /// ground.occluded_packet(&rays, &t_max, &mut blocked);
    /// for (ray, &b) in rays.iter().zip(&blocked) {
    ///     assert_eq!(b, ground.occluded(ray, 1.0));
    /// }
    /// // The bump shades the points before it, not those past it.
    /// assert_eq!(blocked, [true, true, true, true, false, false, false, false]);
    /// ```
    fn occluded_packet(&self, rays: &[Ray], t_max: &[f64], blocked: &mut [bool]) {
        let Some(grid) = &self.grid else {
            return blocked_one_by_one(self, rays, t_max, blocked);
        };
        assert_eq!(rays.len(), blocked.len(), "an answer for each ray");
        Self::in_packets(rays, t_max, |packet, limits, index| {
            let hit = grid.walk_packet(packet, limits, |r, _, corners, tn| {
                watertight(packet[r], corners, *tn).is_some()
            });
            for (r, &k) in index[..packet.len()].iter().enumerate() {
                blocked[k] = hit >> r & 1 == 1;
            }
        });
    }
}

/// Every directed edge appears once and its reverse once.
fn is_closed_manifold(triangles: &[[u32; 3]]) -> bool {
    // A closed surface's edges pair off, so the signed sum of a hash of each undirected
    // edge (+ one way, - the other) is zero. Most meshes (every terrain) have a boundary
    // and fail this in one pass, without the sort below, which is a third of the time a
    // terrain tile takes to build; a zero sum only sends the mesh on to the exact check.
    let signed = |a: u32, b: u32| {
        let (lo, hi) = (a.min(b) as u64, a.max(b) as u64);
        let h = (lo << 32 | hi)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .rotate_left(29);
        match a.cmp(&b) {
            std::cmp::Ordering::Less => h,
            std::cmp::Ordering::Greater => h.wrapping_neg(),
            std::cmp::Ordering::Equal => 0,
        }
    };
    let sum = triangles.iter().fold(0u64, |s, t| {
        s.wrapping_add(signed(t[0], t[1]))
            .wrapping_add(signed(t[1], t[2]))
            .wrapping_add(signed(t[2], t[0]))
    });
    if sum != 0 {
        return false;
    }
    let mut edges: Vec<(u32, u32)> = triangles
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .collect();
    edges.sort_unstable();
    let unique = edges.windows(2).all(|w| w[0] != w[1]);
    unique
        && edges
            .iter()
            .all(|&(a, b)| edges.binary_search(&(b, a)).is_ok())
}

/// Each triangle's bounding box.
fn triangle_bounds(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<Aabb> {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            Aabb::new(a.min(b).min(c), a.max(b).max(c))
        })
        .collect()
}

/// The hit of `ray` on face `i` at `t`, with the barycentric weights `w` of its corners.
fn face_hit(ray: &Ray, i: u32, t: f64, w: [f64; 3]) -> BasicHit {
    BasicHit {
        t,
        p: ray.at(t),
        part: Part::Face(i),
        uv: Some(DVec2::new(w[1], w[2])),
    }
}

/// Watertight ray-triangle test (Woop, Benthin and Wald 2013) of the triangle `p0, p1,
/// p2`: `t` and the barycentric weights of the three corners.
fn watertight(ray: &Ray, [p0, p1, p2]: [DVec3; 3], t_max: f64) -> Option<(f64, [f64; 3])> {
    let d = ray.dir;
    let kz = d.abs().max_position();
    let mut kx = (kz + 1) % 3;
    let mut ky = (kx + 1) % 3;
    if d[kz] < 0.0 {
        std::mem::swap(&mut kx, &mut ky);
    }
    let (sx, sy, sz) = (d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]);
    let (a, b, c) = (p0 - ray.origin, p1 - ray.origin, p2 - ray.origin);
    let shear = |p: DVec3| DVec2::new(p[kx] - sx * p[kz], p[ky] - sy * p[kz]);
    let (a2, b2, c2) = (shear(a), shear(b), shear(c));
    let u = c2.x * b2.y - c2.y * b2.x;
    let v = a2.x * c2.y - a2.y * c2.x;
    let w = b2.x * a2.y - b2.y * a2.x;
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let t = (u * sz * a[kz] + v * sz * b[kz] + w * sz * c[kz]) / det;
    if !(t > 0.0 && t < t_max) {
        return None;
    }
    Some((t, [u / det, v / det, w / det]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shading normal a surface evaluation reports is the one a ray's hit record
    /// shades with, directly and through a transform (the priority renderer relies on it).
    #[test]
    fn shading_normal_matches_the_hit_record() {
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Z];
        let n = vec![
            DVec3::Y,
            DVec3::new(0.5, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.5),
        ];
        let m = TriangleMesh::new(p, vec![[0, 2, 1]], Some(n)).unwrap();
        let shapes: Vec<Box<dyn Shape>> = vec![
            Box::new(m.clone()),
            Box::new(crate::Transformed::new(
                m.clone(),
                crate::Transform::rotate(DVec3::X, 0.3).unwrap()
                    * crate::Transform::scale(DVec3::new(2.0, 1.0, 0.5)).unwrap(),
            )),
        ];
        for s in &shapes {
            let uv = DVec2::new(0.2, 0.3);
            let target = s.surface(Part::Face(0), uv).unwrap();
            let eye = target.p + 2.0 * target.n + DVec3::new(0.01, 0.0, 0.02);
            let hit = s.intersect(&Ray::new(eye, target.p - eye), 10.0).unwrap();
            let sn = s.shading_normal(Part::Face(0), hit.uv).unwrap();
            let sn = if sn.dot(hit.ng) < 0.0 { -sn } else { sn };
            assert!((sn - hit.ns).length() < 1e-9, "{sn} vs {}", hit.ns);
            assert!(
                (hit.ns - hit.ng).length() > 0.05,
                "the normals are not interpolated"
            );
        }
        assert_eq!(
            octahedron().shading_normal(Part::Face(0), DVec2::ZERO),
            None
        );
    }

    /// A closed octahedron, counter-clockwise seen from outside.
    fn octahedron() -> TriangleMesh {
        let p = vec![
            DVec3::X,
            DVec3::NEG_X,
            DVec3::Y,
            DVec3::NEG_Y,
            DVec3::Z,
            DVec3::NEG_Z,
        ];
        let t = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        TriangleMesh::new(p, t, None).unwrap()
    }

    #[test]
    fn rays_through_shared_edges_and_vertices_never_slip_through() {
        let m = octahedron();
        // Aimed exactly at edges and vertices of the octahedron from outside.
        for target in [
            DVec3::new(0.5, 0.5, 0.0),
            DVec3::new(0.0, 0.5, 0.5),
            DVec3::Z,
            DVec3::X,
            DVec3::new(0.5, 0.0, 0.5),
        ] {
            for from in [
                DVec3::new(3.0, 2.0, 5.0),
                DVec3::new(-1.0, 4.0, 2.0),
                DVec3::new(2.0, -3.0, 1.5),
            ] {
                let r = Ray::new(from, target - from);
                assert!(
                    m.intersect(&r, f64::INFINITY).is_some(),
                    "slipped through at {target}"
                );
            }
        }
        // Along an axis through the centre: enters and leaves exactly once each.
        let r = Ray::new(DVec3::new(0.1, 0.2, 5.0), DVec3::NEG_Z);
        let h = m.intersect(&r, f64::INFINITY).unwrap();
        assert!(h.ng.z > 0.0, "outward normal");
        assert!((h.p.x.abs() + h.p.y.abs() + h.p.z.abs() - 1.0).abs() < 1e-12);
        let exit = m.intersect(&h.spawn_ray(r.dir), f64::INFINITY).unwrap();
        assert!(exit.ng.z < 0.0);
        assert!(m.intersect(&exit.spawn_ray(r.dir), f64::INFINITY).is_none());
        let sp = m.surface(h.part, h.uv).unwrap();
        assert!((sp.p - h.p).length() < 1e-12);
    }

    #[test]
    fn closedness_is_detected() {
        assert!(octahedron().is_closed());
        let open = TriangleMesh::new(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]], None)
            .unwrap();
        assert!(!open.is_closed());
        // Every edge used both ways, each way twice: the signed edge sum is zero, and only
        // the exact check finds the repeated edges.
        let tri = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        let doubled = vec![[0, 1, 2], [2, 1, 0], [0, 1, 2], [2, 1, 0]];
        assert!(!is_closed_manifold(&doubled));
        assert!(is_closed_manifold(&doubled[..2]));
        let pillow = TriangleMesh::new(tri, doubled[..2].to_vec(), None).unwrap();
        assert!(pillow.is_closed());
        // A terrain tile's grid has a boundary.
        let (n, m) = (9u32, 7u32);
        let grid: Vec<[u32; 3]> = (0..n - 1)
            .flat_map(|i| (0..m - 1).map(move |j| (i, j)))
            .flat_map(|(i, j)| {
                let v = |a: u32, b: u32| b * n + a;
                [
                    [v(i, j), v(i, j + 1), v(i + 1, j)],
                    [v(i + 1, j), v(i, j + 1), v(i + 1, j + 1)],
                ]
            })
            .collect();
        assert!(!is_closed_manifold(&grid));
    }

    #[test]
    fn bad_meshes_are_errors() {
        assert!(TriangleMesh::new(vec![DVec3::ZERO; 3], vec![], None).is_err());
        assert!(TriangleMesh::new(vec![DVec3::ZERO; 3], vec![[0, 1, 3]], None).is_err());
        assert!(
            TriangleMesh::new(vec![DVec3::NAN, DVec3::X, DVec3::Y], vec![[0, 1, 2]], None).is_err()
        );
        assert!(
            TriangleMesh::new(
                vec![DVec3::ZERO, DVec3::X, DVec3::Y],
                vec![[0, 1, 2]],
                Some(vec![DVec3::Z])
            )
            .is_err()
        );
        // Degenerate triangles are kept but never hit.
        let m = TriangleMesh::new(
            vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0],
            vec![[0, 1, 2]],
            None,
        )
        .unwrap();
        assert!(
            m.intersect(
                &Ray::new(DVec3::new(1.0, 0.0, 1.0), DVec3::NEG_Z),
                f64::INFINITY
            )
            .is_none()
        );
    }
}
