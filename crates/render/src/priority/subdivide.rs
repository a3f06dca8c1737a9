//! Subdivision: a task's domain split until every piece projects under a pixel, or up
//! to [`CUT_PIXELS`] across when it is as flat as such a piece; each piece that stops is
//! cut along the pixel centres it covers, one piece and one fragment a pixel, at the
//! pre-image of the centre. Halving a piece that flat would go on until its pieces were
//! the pixels' pre-images, each shaded at a point up to half a pixel from its pixel's
//! centre; cutting it along the pixels is where that ends, with the shaded point within
//! a tenth of a pixel of the centre, and it made the Bezier figure's sheet and sphere
//! 61,000 pieces where halving made 107,000 and took 46 of the 63 ms of subdividing.

use glam::{DVec2, DVec3};
use texfrac_geometry::{Camera, Shape};

use super::raster::{bounds, convex, corner_weights, covers_any, find_covered};
use super::{Pieces, Task};
use crate::Window;

/// Deepest subdivision of a part's domain (each level halves one side or both).
const MAX_LEVEL: u32 = 30;
/// Deepest subdivision of pieces that reach behind the eye: beyond it they are dropped
/// (they are at most `2^-12` of their part across, at the edge of the view).
const NEAR_LEVEL: u32 = 12;
/// A piece is small enough when its projection spans at most this many pixels, or at
/// most [`CUT_PIXELS`] with its edges as flat as its centre...
const PIECE_PIXELS: f64 = 1.0;
/// ...the largest piece that is cut along the pixels instead of halved when it is flat.
const CUT_PIXELS: f64 = 8.0;
/// ...and its projected centre is within this many pixels of its corners' mean: the
/// bound on how far a piece's flat quad is from the surface, by which the rasterisation
/// of each piece is widened so neighbouring pieces of different sizes leave no cracks.
const BULGE_PIXELS: f64 = 0.05;
/// A mesh face's pieces are flat and their edges are the face's, whose ends neighbouring
/// faces share bit for bit, so they leave no cracks: their rasterisation is widened only
/// by this, for the rounding of the edge tests (by the bulge tolerance, nearer faces took
/// pixel centres up to 0.05 pixel past their edges, 451 pixels of the terrain figure
/// more than 8 codes from the ray tracer's; widened by this, none).
const FACE_EDGE_PIXELS: f64 = 1e-6;
/// Pieces up to this many pixels across that come near no pixel centre are dropped with
/// their descendants ([`covers_any`])...
const CULL_PIXELS: f64 = 4.0;
/// ...where "near" allows this many pixels beyond the emit tolerance and twice the bulge.
const CULL_MARGIN: f64 = 0.02;

pub(super) struct Walker<'a> {
    pub(super) camera: &'a Camera,
    /// The pixels drawn: the whole image, or the window asked for. Fragments are indexed
    /// by their pixel's place in it.
    pub(super) window: Window,
    pub(super) shape: &'a dyn Shape,
    pub(super) task: &'a Task,
    /// The task's index in the list of tasks.
    pub(super) index: u32,
    /// Whether pieces keep their footprints ([`Pieces::footprints`]).
    pub(super) footprints: bool,
    pub(super) out: &'a mut Pieces,
    pub(super) pieces: u64,
}

/// A corner of a piece: its point on the surface (`None` where the surface has none) and
/// that point's projection (`None` behind the eye). Children get the corners they share
/// with their parent and siblings instead of evaluating them again; a corner is a function
/// of its `(u, v)` alone, and every `(u, v)` here is a dyadic fraction computed exactly,
/// so a shared corner is the very value its own evaluation would give.
#[derive(Clone, Copy)]
struct Corner {
    p: Option<DVec3>,
    px: Option<DVec2>,
}

/// The corners' projections (the first `corners.len()` entries), or `None` when one is
/// behind the eye.
fn projected(corners: &[Corner]) -> Option<[DVec2; 4]> {
    let mut px = [DVec2::ZERO; 4];
    for (q, c) in px.iter_mut().zip(corners) {
        *q = c.px?;
    }
    Some(px)
}

/// The corners' `(u, v)` of the piece `lo, size` (3 of them for a triangle domain).
pub(super) fn corner_uvs(lo: DVec2, size: DVec2, tri: bool) -> [DVec2; 4] {
    if tri {
        [
            lo,
            lo + DVec2::new(size.x, 0.0),
            lo + DVec2::new(0.0, size.y),
            DVec2::ZERO,
        ]
    } else {
        [
            lo,
            lo + DVec2::new(size.x, 0.0),
            lo + size,
            lo + DVec2::new(0.0, size.y),
        ]
    }
}

impl Walker<'_> {
    fn point(&self, uv: DVec2) -> Option<DVec3> {
        self.shape.point(self.task.part, uv)
    }

    /// The pixels whose centres decide whether a small piece is dropped with its
    /// descendants ([`CULL_PIXELS`]). On a mesh face they are the window's: a face is flat,
    /// so its descendants lie inside it (to rounding, far under the cull's margin), and a
    /// piece near no pixel centre of the window draws nothing there. A curved piece's
    /// descendants lie inside it only within about twice its bulge, which is what the
    /// whole image's cull allows for, but not provably; there the whole image decides, so
    /// a window walks exactly the pieces the whole image walks and its pixels keep their
    /// bits by construction (tested against the whole image on every figure).
    fn cull_window(&self) -> Window {
        if self.task.part.is_triangle() {
            self.window
        } else {
            Window::whole(self.camera.width(), self.camera.height())
        }
    }

    fn corner(&self, uv: DVec2) -> Corner {
        let p = self.point(uv);
        Corner {
            p,
            px: p.and_then(|p| self.camera.project(p)).map(|x| x.0),
        }
    }

    /// Subdivides the task's domain from the top, or cuts it along the pixels where the
    /// part is flat ([`Walker::pixel_pieces`]).
    pub(super) fn start(&mut self) {
        if !self.task.part.is_triangle() && self.shape.is_affine(self.task.part) {
            self.pixel_pieces();
            return;
        }
        let (lo, size) = self.task.domain();
        let uvs = corner_uvs(lo, size, self.task.part.is_triangle());
        let corners = uvs.map(|uv| self.corner(uv));
        self.split(lo, size, 0, corners, f64::INFINITY);
    }

    /// Subdivides the piece with lower corner `lo` and sides `size` (for triangle domains,
    /// where both sides are equal: the triangle `lo, lo + (s, 0), lo + (0, s)` when `s > 0`,
    /// mirrored when `s < 0`), whose corners (in [`corner_uvs`] order) are `corners`, and
    /// whose parent's centre was `parent_bulge` pixels off its corners' mean (infinite for
    /// none).
    fn split(
        &mut self,
        lo: DVec2,
        size: DVec2,
        level: u32,
        corners: [Corner; 4],
        parent_bulge: f64,
    ) {
        let tri = self.task.part.is_triangle();
        // Fixed-size corner lists (3 for triangles, 4 for squares): no allocation a piece.
        let n = if tri { 3 } else { 4 };
        let corners_uv = corner_uvs(lo, size, tri);
        let corners_uv = &corners_uv[..n];
        let centre_uv = corners_uv.iter().copied().sum::<DVec2>() / n as f64;
        let mut points = [DVec3::ZERO; 4];
        for (q, c) in points.iter_mut().zip(&corners[..n]) {
            let Some(p) = c.p else {
                return;
            };
            *q = p;
        }
        let points = &points[..n];
        // The corners' projections and their bounds, when all are in front of the eye.
        let front = projected(&corners[..n]).map(|px| (px, bounds(&px[..n])));
        // A small piece whose corners' polygon comes near no pixel centre would draw
        // nothing and neither would its descendants (see the test before splitting below;
        // a piece bulges about a quarter as much as its parent): done before its centre is
        // evaluated, which is most of a piece's cost.
        if let (true, Some((px, (min, max)))) = (parent_bulge <= BULGE_PIXELS, front) {
            let tol = BULGE_PIXELS + 2.0 * parent_bulge + CULL_MARGIN;
            if (max - min).max_element() <= CULL_PIXELS
                && !covers_any(&px[..n], (min, max), tol, &self.cull_window())
            {
                return;
            }
        }
        // The centre's position decides the split; its derivatives are needed only if the
        // piece is drawn (`emit`).
        let centre = self.corner(centre_uv);
        let Some(centre_p) = centre.p else {
            return;
        };
        let (eye, forward) = (self.camera.eye(), self.camera.forward());
        if points
            .iter()
            .chain([&centre_p])
            .all(|&p| (p - eye).dot(forward) <= 0.0)
        {
            return; // wholly behind the eye
        }
        let (Some((px, corner_bounds)), Some(cpx)) = (front, centre.px) else {
            // Partly behind the eye: split to find the part in front, up to a limit.
            if level < NEAR_LEVEL {
                let domain = (lo, size, level);
                self.children(domain, (true, true), corners, centre, f64::INFINITY);
            }
            return;
        };
        let px = &px[..n];
        // Off screen entirely: nothing to draw.
        let (min, max) = (corner_bounds.0.min(cpx), corner_bounds.1.max(cpx));
        let (w, h) = (
            f64::from(self.camera.width()),
            f64::from(self.camera.height()),
        );
        if max.x < -1.0 || max.y < -1.0 || min.x > w + 1.0 || min.y > h + 1.0 {
            return;
        }
        let extent = (max - min).max_element();
        let mean = px.iter().copied().sum::<DVec2>() / px.len() as f64;
        let bulge = (cpx - mean).length();
        let flat = bulge <= BULGE_PIXELS
            && (extent <= PIECE_PIXELS
                || (extent <= CUT_PIXELS && convex(px) && self.edges_flat(corners_uv, px)));
        if !flat && level < MAX_LEVEL {
            // A small, nearly flat piece whose quad comes near no pixel centre: its
            // descendants lie inside it (exactly so on a plane or a triangle, where the
            // projection of a sub-piece is inside the projection of the piece; within twice
            // the centre's bulge on a curved surface, allowed for), so none would cover a
            // pixel centre either. Most pieces of a floor seen at a grazing angle end so.
            let tol = BULGE_PIXELS + 2.0 * bulge + CULL_MARGIN;
            if extent <= CULL_PIXELS
                && bulge <= BULGE_PIXELS
                && !covers_any(px, (min, max), tol, &self.cull_window())
            {
                return;
            }
            // A piece long in one direction of its domain and short in the other (a floor
            // seen edge on) is halved across the long direction only: halving both would
            // make pieces far thinner than a pixel.
            let axes = if tri || bulge > BULGE_PIXELS {
                (true, true)
            } else {
                let along_u = (px[1] - px[0]).length().max((px[2] - px[3]).length());
                let along_v = (px[3] - px[0]).length().max((px[2] - px[1]).length());
                if along_u > 2.0 * along_v {
                    (true, false)
                } else if along_v > 2.0 * along_u {
                    (false, true)
                } else {
                    (true, true)
                }
            };
            self.children((lo, size, level), axes, corners, centre, bulge);
            return;
        }
        self.emit(
            px,
            corner_bounds,
            (corners_uv, points),
            size,
            (centre_uv, centre_p),
        );
    }

    /// Whether the midpoint of each edge of the piece whose corners `uvs` project to `px`
    /// projects within [`BULGE_PIXELS`] of the mean of its ends: with the centre's bulge,
    /// what holds a piece larger than a pixel to the flat polygon of its corners (the
    /// centre alone would pass a saddle).
    fn edges_flat(&self, uvs: &[DVec2], px: &[DVec2]) -> bool {
        let n = px.len();
        (0..n).all(|a| {
            let b = (a + 1) % n;
            self.corner(0.5 * (uvs[a] + uvs[b]))
                .px
                .is_some_and(|m| (m - 0.5 * (px[a] + px[b])).length() <= BULGE_PIXELS)
        })
    }

    /// Splits the piece `lo, size` at `level` (`domain`) with `corners` and centre `centre`
    /// into halves along the chosen axes (triangles into four), evaluating only the new
    /// corners; `bulge` is the piece's (see [`Walker::split`]).
    fn children(
        &mut self,
        (lo, size, level): (DVec2, DVec2, u32),
        axes: (bool, bool),
        corners: [Corner; 4],
        centre: Corner,
        bulge: f64,
    ) {
        let h = 0.5 * size;
        let l = level + 1;
        let at = |a: f64, b: f64| lo + DVec2::new(a, b);
        let [c0, c1, c2, c3] = corners;
        if self.task.part.is_triangle() {
            // Midpoint subdivision into four triangles (the middle one mirrored): corners
            // a = c0, b = c1, c = c2 and the edges' midpoints.
            let ab = self.corner(at(h.x, 0.0));
            let ca = self.corner(at(0.0, h.y));
            let bc = self.corner(at(h.x, h.y));
            self.split(lo, h, l, [c0, ab, ca, c3], bulge);
            self.split(at(h.x, 0.0), h, l, [ab, c1, bc, c3], bulge);
            self.split(at(0.0, h.y), h, l, [ca, bc, c2, c3], bulge);
            self.split(lo + h, -h, l, [bc, ca, ab, c3], bulge);
            return;
        }
        // Corners run lo, lo + (su, 0), lo + size, lo + (0, sv).
        match axes {
            (true, false) => {
                let s = DVec2::new(h.x, size.y);
                let (bottom, top) = (self.corner(at(h.x, 0.0)), self.corner(at(h.x, size.y)));
                self.split(lo, s, l, [c0, bottom, top, c3], bulge);
                self.split(at(h.x, 0.0), s, l, [bottom, c1, c2, top], bulge);
            }
            (false, true) => {
                let s = DVec2::new(size.x, h.y);
                let (left, right) = (self.corner(at(0.0, h.y)), self.corner(at(size.x, h.y)));
                self.split(lo, s, l, [c0, c1, right, left], bulge);
                self.split(at(0.0, h.y), s, l, [left, right, c2, c3], bulge);
            }
            _ => {
                let bottom = self.corner(at(h.x, 0.0));
                let right = self.corner(at(size.x, h.y));
                let top = self.corner(at(h.x, size.y));
                let left = self.corner(at(0.0, h.y));
                self.split(lo, h, l, [c0, bottom, centre, left], bulge);
                self.split(at(h.x, 0.0), h, l, [bottom, c1, right, centre], bulge);
                self.split(at(0.0, h.y), h, l, [left, centre, top, c3], bulge);
                self.split(at(h.x, h.y), h, l, [centre, right, c2, top], bulge);
            }
        }
    }

    /// Cuts a piece small and flat enough to stop along the pixels: a piece, and its
    /// fragment, for every pixel whose centre the piece's projected polygon `px` (with
    /// bounds `px_bounds`) covers, widened by the bulge tolerance (a mesh face's, by
    /// [`FACE_EDGE_PIXELS`]). Each is the pre-image of its pixel's centre in the piece
    /// ([`corner_weights`] of its corners' `(u, v)` and points), shaded at that `(u, v)`,
    /// at the depth of that point; where the weights are not finite, at the piece's
    /// `centre` `(u, v)` and point. The footprint, when [`Walker::footprints`] says so, is
    /// the piece's (whose sides in `(u, v)` are `size`).
    fn emit(
        &mut self,
        px: &[DVec2],
        px_bounds: (DVec2, DVec2),
        (uvs, points): (&[DVec2], &[DVec3]),
        size: DVec2,
        centre: (DVec2, DVec3),
    ) {
        let steps = self.footprints.then(|| footprint(px, size));
        let (camera, out, index) = (self.camera, &mut *self.out, self.index);
        let window = self.window;
        let (eye, forward) = (camera.eye(), camera.forward());
        let mut view_depths = [0.0; 4];
        for (d, p) in view_depths.iter_mut().zip(points) {
            *d = (*p - eye).dot(forward);
        }
        let mut made = 0;
        let tol = if px.len() == 3 {
            FACE_EDGE_PIXELS
        } else {
            BULGE_PIXELS
        };
        find_covered(px, px_bounds, tol, &window, |x, y| {
            let pixel = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            let (uv, p) = corner_weights(px, &view_depths[..px.len()], pixel).map_or(centre, |m| {
                let uv = uvs.iter().zip(m).map(|(&q, m)| m * q).sum::<DVec2>();
                (uv, points.iter().zip(m).map(|(&q, m)| m * q).sum::<DVec3>())
            });
            made += 1;
            out.push((window.index(x, y), (p - eye).length()), (index, uv), steps);
            false
        });
        self.pieces += made;
    }
}

/// The footprint of a piece whose corners (in [`corner_uvs`] order: 3 for a triangle, 4
/// for a rectangle) project to `px` and whose sides in `(u, v)` are `size`: the Jacobian
/// `d(image)/d(u, v)` from the corners' differences (each side's two edges averaged on a
/// rectangle), inverted. That is the footprint a ray differential gives, measured on the
/// piece itself instead of by neighbouring rays.
fn footprint(px: &[DVec2], size: DVec2) -> Option<[DVec2; 2]> {
    let (along_u, along_v) = if px.len() == 3 {
        ((px[1] - px[0]) / size.x, (px[2] - px[0]) / size.y)
    } else {
        (
            (px[1] - px[0] + px[2] - px[3]) / (2.0 * size.x),
            (px[3] - px[0] + px[2] - px[1]) / (2.0 * size.y),
        )
    };
    let det = along_u.perp_dot(along_v);
    let (a, b) = (along_u, along_v);
    let dx = DVec2::new(b.y, -a.y) / det;
    let dy = DVec2::new(-b.x, a.x) / det;
    (dx.is_finite() && dy.is_finite()).then_some([dx, dy])
}
