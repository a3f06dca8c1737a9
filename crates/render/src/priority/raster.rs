//! Rasterising a piece's projected polygon: which pixel centres it covers.

use glam::DVec2;
use texfrac_geometry::Camera;

/// The bounds `(min, max)` of the points `px`.
pub(super) fn bounds(px: &[DVec2]) -> (DVec2, DVec2) {
    px.iter()
        .fold((px[0], px[0]), |(a, b), &p| (a.min(p), b.max(p)))
}

/// Calls `f(x, y)` for the pixels of the image whose centres lie inside the polygon `px`
/// (with bounds `(min, max)`) or within `tol` of it, row by row, until `f` returns `true`;
/// returns whether it did.
pub(super) fn find_covered(
    px: &[DVec2],
    (min, max): (DVec2, DVec2),
    tol: f64,
    camera: &Camera,
    mut f: impl FnMut(i64, i64) -> bool,
) -> bool {
    let Some(((x0, x1), (y0, y1))) = pixel_range((min, max), tol, camera) else {
        return false;
    };
    let edges = Edges::new(px);
    for y in y0..=y1 {
        for x in x0..=x1 {
            if edges.covers(DVec2::new(x as f64 + 0.5, y as f64 + 0.5), tol) && f(x, y) {
                return true;
            }
        }
    }
    false
}

/// The pixels of the image whose centres lie within `tol` of the bounds `(min, max)`: the
/// columns `x0..=x1` and rows `y0..=y1`, or `None` when there are none.
pub(super) fn pixel_range(
    (min, max): (DVec2, DVec2),
    tol: f64,
    camera: &Camera,
) -> Option<((i64, i64), (i64, i64))> {
    let (w, h) = (i64::from(camera.width()), i64::from(camera.height()));
    let x0 = ceil_i(min.x - 0.5 - tol).max(0);
    let x1 = floor_i(max.x - 0.5 + tol).min(w - 1);
    let y0 = ceil_i(min.y - 0.5 - tol).max(0);
    let y1 = floor_i(max.y - 0.5 + tol).min(h - 1);
    (x0 <= x1 && y0 <= y1).then_some(((x0, x1), (y0, y1)))
}

/// Whether some pixel centre lies inside the polygon `px` (with bounds `bounds`) or within
/// `tol` of it.
pub(super) fn covers_any(px: &[DVec2], bounds: (DVec2, DVec2), tol: f64, camera: &Camera) -> bool {
    find_covered(px, bounds, tol, camera, |_, _| true)
}

/// `v.ceil() as i64` without a library call (x86-64's baseline has no rounding
/// instruction, and this runs for every piece).
#[inline]
fn ceil_i(v: f64) -> i64 {
    let t = v as i64;
    if (t as f64) < v { t + 1 } else { t }
}

/// `v.floor() as i64`, as [`ceil_i`].
#[inline]
fn floor_i(v: f64) -> i64 {
    let t = v as i64;
    if (t as f64) > v { t - 1 } else { t }
}

/// A convex polygon (3 or 4 corners, either winding) prepared for many point tests: its
/// edges and its orientation, computed once.
struct Edges {
    a: [DVec2; 4],
    e: [DVec2; 4],
    n: usize,
    sign: f64,
}

impl Edges {
    fn new(poly: &[DVec2]) -> Self {
        let n = poly.len();
        let mut out = Edges {
            a: [DVec2::ZERO; 4],
            e: [DVec2::ZERO; 4],
            n,
            sign: 1.0,
        };
        let mut area = 0.0;
        for i in 0..n {
            let b = poly[if i + 1 == n { 0 } else { i + 1 }];
            area += poly[i].perp_dot(b);
            out.a[i] = poly[i];
            out.e[i] = b - poly[i];
        }
        out.sign = if area >= 0.0 { 1.0 } else { -1.0 };
        out
    }

    /// `true` when point `c` lies inside the polygon or within `tol` (>= 0) of it: on
    /// the inner side of every edge, or less than `tol` outside it. The distance is
    /// divided out only for a point outside an edge (inside, it is not negative, and a
    /// degenerate edge, where it is 0, passes either way).
    fn covers(&self, c: DVec2, tol: f64) -> bool {
        (0..self.n).all(|i| {
            let side = self.sign * self.e[i].perp_dot(c - self.a[i]);
            if side >= 0.0 {
                return true;
            }
            let len = self.e[i].length();
            len == 0.0 || side / len >= -tol
        })
    }
}
