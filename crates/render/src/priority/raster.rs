//! Rasterising a piece's projected polygon: which pixel centres it covers.

use glam::DVec2;

use crate::Window;

/// The bounds `(min, max)` of the points `px`.
pub(super) fn bounds(px: &[DVec2]) -> (DVec2, DVec2) {
    px.iter()
        .fold((px[0], px[0]), |(a, b), &p| (a.min(p), b.max(p)))
}

/// Calls `f(x, y)` for the pixels of `window` whose centres lie inside the polygon `px`
/// (with bounds `(min, max)`) or within `tol` of it, row by row, until `f` returns `true`;
/// returns whether it did.
pub(super) fn find_covered(
    px: &[DVec2],
    (min, max): (DVec2, DVec2),
    tol: f64,
    window: &Window,
    mut f: impl FnMut(i64, i64) -> bool,
) -> bool {
    let Some(((x0, x1), (y0, y1))) = pixel_range((min, max), tol, window) else {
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

/// The pixels of `window` (in image coordinates) whose centres lie within `tol` of the
/// bounds `(min, max)`: the columns `x0..=x1` and rows `y0..=y1`, or `None` when there
/// are none.
pub(super) fn pixel_range(
    (min, max): (DVec2, DVec2),
    tol: f64,
    window: &Window,
) -> Option<((i64, i64), (i64, i64))> {
    let (left, top) = (i64::from(window.x), i64::from(window.y));
    let (right, bottom) = (
        left + i64::from(window.width) - 1,
        top + i64::from(window.height) - 1,
    );
    let x0 = ceil_i(min.x - 0.5 - tol).max(left);
    let x1 = floor_i(max.x - 0.5 + tol).min(right);
    let y0 = ceil_i(min.y - 0.5 - tol).max(top);
    let y1 = floor_i(max.y - 0.5 + tol).min(bottom);
    (x0 <= x1 && y0 <= y1).then_some(((x0, x1), (y0, y1)))
}

/// Whether the centre of some pixel of `window` lies inside the polygon `px` (with bounds
/// `bounds`) or within `tol` of it.
pub(super) fn covers_any(px: &[DVec2], bounds: (DVec2, DVec2), tol: f64, window: &Window) -> bool {
    find_covered(px, bounds, tol, window, |_, _| true)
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

/// Whether the polygon `px` (3 or 4 corners) is convex with some area: every turn from
/// one edge to the next the same way. A piece seen edge on, folded over itself, is not.
pub(super) fn convex(px: &[DVec2]) -> bool {
    let n = px.len();
    let turn = |i: usize| {
        let (a, b, c) = (px[i], px[(i + 1) % n], px[(i + 2) % n]);
        (b - a).perp_dot(c - b)
    };
    let first = turn(0);
    first != 0.0 && first.is_finite() && (1..n).all(|i| turn(i) * first > 0.0)
}

/// Where the image point `c` lies in a piece, as weights of its corners: the piece's
/// corners project to `px` (in `corner_uvs` order) at view depths `w`.
///
/// A triangle is a mesh face, flat: its weights are `c`'s barycentric coordinates
/// divided by the corners' depths and normalised, which place the point where the ray
/// through `c` meets it. A rectangle of a curved part is held to the bilinear map of its
/// corners' projections (what its flatness was measured against: the centre's and the
/// edge midpoints' bulge), so its weights are those of that map's inverse at `c`. A
/// point just outside the polygon (rasterisation is widened by the bulge tolerance) is
/// taken to the nearest point of its edges. `None` when the weights are not finite (a
/// polygon without area).
pub(super) fn corner_weights(px: &[DVec2], w: &[f64], c: DVec2) -> Option<[f64; 4]> {
    let inside = |q: f64| (0.0..=1.0).contains(&q);
    let weights = if px.len() == 3 {
        let (a, b, d) = (px[0], px[1], px[2]);
        let area = (b - a).perp_dot(d - a);
        let s = (c - a).perp_dot(d - a) / area;
        let t = (b - a).perp_dot(c - a) / area;
        let m = if inside(s) && inside(t) && s + t <= 1.0 {
            [(1.0 - s - t) / w[0], s / w[1], t / w[2], 0.0]
        } else {
            let (k, along) = nearest_edge(px, c);
            let mut m = [0.0; 4];
            m[k] = (1.0 - along) / w[k];
            m[(k + 1) % 3] = along / w[(k + 1) % 3];
            m
        };
        let sum: f64 = m.iter().sum();
        m.map(|m| m / sum)
    } else {
        match inverse_bilinear(px, c) {
            Some((s, t)) if inside(s) && inside(t) => {
                [(1.0 - s) * (1.0 - t), s * (1.0 - t), s * t, (1.0 - s) * t]
            }
            _ => {
                let (k, along) = nearest_edge(px, c);
                let mut m = [0.0; 4];
                m[k] = 1.0 - along;
                m[(k + 1) % 4] = along;
                m
            }
        }
    };
    weights.iter().all(|m| m.is_finite()).then_some(weights)
}

/// The edge of the polygon `px` nearest the point `c` (edge `k` runs from corner `k` to
/// the next), and how far along it, in `[0, 1]`, its nearest point lies.
fn nearest_edge(px: &[DVec2], c: DVec2) -> (usize, f64) {
    let n = px.len();
    let mut best = (f64::INFINITY, 0, 0.0);
    for k in 0..n {
        let (a, e) = (px[k], px[(k + 1) % n] - px[k]);
        let along = ((c - a).dot(e) / e.length_squared()).clamp(0.0, 1.0);
        let along = if along.is_finite() { along } else { 0.0 };
        let d = (a + along * e - c).length_squared();
        if d < best.0 {
            best = (d, k, along);
        }
    }
    (best.1, best.2)
}

/// `(s, t)` with `c` = the bilinear interpolation of the corners `px` (`px[0]` at
/// `(0, 0)`, then `(1, 0)`, `(1, 1)`, `(0, 1)`): with `e = px[1] - px[0]`,
/// `f = px[3] - px[0]`, `g = px[0] - px[1] + px[2] - px[3]` and `h = c - px[0]`,
/// `h - t f = s (e + t g)`, so `(h - t f) x (e + t g) = 0`, a quadratic in `t`; of its
/// roots the one nearest the unit interval is taken. `None` when there is no real root.
fn inverse_bilinear(px: &[DVec2], c: DVec2) -> Option<(f64, f64)> {
    let (e, f) = (px[1] - px[0], px[3] - px[0]);
    let g = px[0] - px[1] + px[2] - px[3];
    let h = c - px[0];
    let (t0, t1) = texfrac_geometry::solve_quadratic(
        g.perp_dot(f),
        0.5 * (h.perp_dot(g) + e.perp_dot(f)),
        h.perp_dot(e),
    )?;
    let outside = |t: f64| (t - t.clamp(0.0, 1.0)).abs();
    let t = if outside(t0) <= outside(t1) { t0 } else { t1 };
    let along = e + t * g;
    let s = (h - t * f).dot(along) / along.length_squared();
    (s.is_finite() && t.is_finite()).then_some((s, t))
}
