//! Flat parts cut along the pixels: on a part that is the affine image of its domain (a
//! finite plane), the piece a pixel sees is the pre-image of the pixel itself, shaded at
//! the point its centre's ray meets. That is the subdivision the paper's one converges to
//! there, with one piece a pixel instead of the two to four that halving leaves, and no
//! pieces between pixel centres: a floor seen at a grazing angle made four fifths of the
//! Bezier figure's pieces.

use glam::{DVec2, DVec3};
use texfrac_geometry::Ray;

use super::raster::pixel_range;
use super::subdivide::{Walker, corner_uvs};

impl Walker<'_> {
    /// Draws the task's rectangle of an affine part: a piece, and its fragment, for every
    /// pixel of the window whose centre's ray meets the part ([`PartPlane`]) within the task's domain
    /// (half-open, closed at the part's far edges, so the tasks of a part share its
    /// pixels out exactly). Where the ray meets another part of the shape first, that
    /// part's pieces are nearer and hide this one there.
    pub(super) fn pixel_pieces(&mut self) {
        // Pixels whose centres are within a pixel of the bounds, for their rounding.
        let Some(((x0, x1), (y0, y1))) = self
            .screen_bounds()
            .and_then(|bounds| pixel_range(bounds, 1.0, &self.window))
        else {
            return;
        };
        let Some(plane) = PartPlane::of(self) else {
            return;
        };
        let eye = self.camera.eye();
        let to_origin = plane.origin - eye;
        let (lo, size) = self.task.domain();
        for y in y0..=y1 {
            for x in x0..=x1 {
                let ray = self.camera.primary_ray(x as u32, y as u32);
                let t = plane.normal.dot(to_origin) / plane.normal.dot(ray.dir);
                if !(t > 0.0 && t.is_finite()) {
                    continue;
                }
                let q = t * ray.dir - to_origin;
                let uv = DVec2::new(q.dot(plane.dual_u), q.dot(plane.dual_v));
                if in_domain(uv, lo, lo + size) {
                    self.emit_pixel((x, y), &ray, uv, t * ray.dir.length());
                }
            }
        }
    }

    /// Bounds of the image points the task's rectangle can cover: its corners' projections,
    /// after cutting away what lies behind the eye; `None` when nothing lies in front.
    /// Points closer to the eye plane than `1e-9` of the rectangle's farthest corner are
    /// cut away too (they project outside the image unless the plane passes that close to
    /// the eye itself).
    fn screen_bounds(&self) -> Option<(DVec2, DVec2)> {
        let (lo, size) = self.task.domain();
        let uvs = corner_uvs(lo, size, false);
        let mut corners = [DVec3::ZERO; 4];
        for (c, uv) in corners.iter_mut().zip(uvs) {
            *c = self.shape.point(self.task.part, uv)?;
        }
        let (eye, forward) = (self.camera.eye(), self.camera.forward());
        let depth = corners.map(|c| (c - eye).dot(forward));
        let near = 1e-9 * depth.iter().copied().fold(0.0, f64::max);
        if near.is_nan() || near <= 0.0 {
            return None;
        }
        let mut bounds: Option<(DVec2, DVec2)> = None;
        let mut take = |p: DVec3| match self.camera.project(p) {
            Some((q, _)) => {
                bounds = Some(bounds.map_or((q, q), |(a, b)| (a.min(q), b.max(q))));
                true
            }
            None => false,
        };
        // Each corner in front, and where an edge crosses the near plane.
        for i in 0..4 {
            let j = (i + 1) % 4;
            let (a, b) = (corners[i], corners[j]);
            let (da, db) = (depth[i], depth[j]);
            let projected = (da < near || take(a))
                && ((da >= near) == (db >= near) || {
                    let s = (near - da) / (db - da);
                    take(a + s * (b - a))
                });
            if !projected {
                // Rounding put a point meant to be in front at the eye plane: every pixel
                // may be covered.
                let full = DVec2::new(
                    f64::from(self.camera.width()),
                    f64::from(self.camera.height()),
                );
                return Some((DVec2::ZERO, full));
            }
        }
        bounds
    }

    /// Keeps the piece pixel `(x, y)` sees, its centre where the pixel's centre ray `ray`
    /// meets the part, at `uv`, `depth` from the eye, with its footprint when
    /// [`Walker::footprints`] says so: the pixel's own, from the ray's differential at the
    /// part's hit record, centred on the pixel.
    fn emit_pixel(&mut self, (x, y): (i64, i64), ray: &Ray, uv: DVec2, depth: f64) {
        self.pieces += 1;
        let footprint = self.footprints.then(|| {
            let diff = self.camera.ray_differential(x as f64 + 0.5, y as f64 + 0.5);
            let hit = self.shape.intersect(ray, f64::INFINITY);
            let d = hit.and_then(|hit| diff.at_hit(ray, &hit));
            d.map(|d| [d.duvdx, d.duvdy])
        });
        let pixel = self.window.index(x, y);
        self.out.push((pixel, depth), (self.index, uv), footprint);
    }
}

/// Whether `uv` lies in the task rectangle from `lo` to `hi`, half-open except at the
/// part's far edges (`u = 1`, `v = 1`).
fn in_domain(uv: DVec2, lo: DVec2, hi: DVec2) -> bool {
    let within = |q: f64, lo: f64, hi: f64| q >= lo && (q < hi || (hi == 1.0 && q <= hi));
    within(uv.x, lo.x, hi.x) && within(uv.y, lo.y, hi.y)
}

/// An affine part as a plane in the world: its point at `(0, 0)`, its normal, and the
/// vectors whose dot products with a point's offset from the origin are its `u` and `v`
/// (the dual basis of the part's sides `P(1, 0) - P(0, 0)` and `P(0, 1) - P(0, 0)`).
/// Every task of a part builds the same one from the part alone, so a pixel on the line
/// between two tasks gets the same `(u, v)` in both and goes to exactly one of them.
/// Through it the Bezier figure's floor takes 8.5 ms on one thread, through ray tests of
/// the shape (which build a full hit record) 17 ms.
struct PartPlane {
    origin: DVec3,
    normal: DVec3,
    dual_u: DVec3,
    dual_v: DVec3,
}

impl PartPlane {
    fn of(walker: &Walker<'_>) -> Option<Self> {
        let point = |u: f64, v: f64| walker.shape.point(walker.task.part, DVec2::new(u, v));
        let origin = point(0.0, 0.0)?;
        let (a, b) = (point(1.0, 0.0)? - origin, point(0.0, 1.0)? - origin);
        let normal = a.cross(b);
        let n2 = normal.length_squared();
        (n2 > 0.0 && n2.is_finite()).then(|| PartPlane {
            origin,
            normal,
            dual_u: b.cross(normal) / n2,
            dual_v: normal.cross(a) / n2,
        })
    }
}
