//! Convex polygons clipped to rectangles, and the moments of what is left: the exact
//! footprint integrals of the box filters.

use glam::DVec2;

/// A convex polygon of at most [`Polygon::MAX`] vertices, on the stack: a parallelogram
/// clipped by a rectangle's four sides has at most 8.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Polygon {
    points: [DVec2; Polygon::MAX],
    len: usize,
}

impl Polygon {
    const MAX: usize = 8;

    /// The polygon with vertices `p` (at most [`Polygon::MAX`]).
    pub(crate) fn new(p: &[DVec2]) -> Self {
        let mut points = [DVec2::ZERO; Self::MAX];
        points[..p.len()].copy_from_slice(p);
        Self {
            points,
            len: p.len(),
        }
    }

    /// The vertices.
    pub(crate) fn points(&self) -> &[DVec2] {
        &self.points[..self.len]
    }

    /// The part inside the half-plane `sign * (q[axis] - at) >= 0`.
    fn clip(&self, axis: usize, at: f64, sign: f64) -> Self {
        let inside = |q: DVec2| sign * (q[axis] - at) >= 0.0;
        let mut out = Self {
            points: [DVec2::ZERO; Self::MAX],
            len: 0,
        };
        let p = self.points();
        let Some(&last) = p.last() else {
            return out;
        };
        // Each edge from its start `a` to `b`, the closing edge first.
        let mut a = last;
        for &b in p {
            if inside(a) != inside(b) && out.len < Self::MAX {
                let f = (at - a[axis]) / (b[axis] - a[axis]);
                out.points[out.len] = a + (b - a) * f;
                out.len += 1;
            }
            if inside(b) && out.len < Self::MAX {
                out.points[out.len] = b;
                out.len += 1;
            }
            a = b;
        }
        out
    }

    /// The part with `x0 <= x <= x1`.
    pub(crate) fn clipped_x(&self, x0: f64, x1: f64) -> Self {
        self.clip(0, x0, 1.0).clip(0, x1, -1.0)
    }

    /// The part with `y0 <= y <= y1`.
    pub(crate) fn clipped_y(&self, y0: f64, y1: f64) -> Self {
        self.clip(1, y0, 1.0).clip(1, y1, -1.0)
    }

    /// The part inside the rectangle `[lo, hi]` (Sutherland-Hodgman against its four
    /// sides); fewer than 3 vertices when nothing is left.
    pub(crate) fn clipped(&self, lo: DVec2, hi: DVec2) -> Self {
        self.clipped_x(lo.x, hi.x).clipped_y(lo.y, hi.y)
    }

    /// The area (of either orientation); zero for fewer than 3 vertices.
    pub(crate) fn area(&self) -> f64 {
        let p = self.points();
        let Some(&last) = p.last() else {
            return 0.0;
        };
        let mut a = last;
        let mut twice = 0.0;
        for &b in p {
            twice += a.perp_dot(b);
            a = b;
        }
        0.5 * twice.abs()
    }

    /// The least and greatest x of the vertices, `None` for fewer than 3.
    pub(crate) fn x_range(&self) -> Option<(f64, f64)> {
        let p = self.points();
        (p.len() >= 3).then(|| {
            p.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                    (a.min(q.x), b.max(q.x))
                })
        })
    }

    /// `(integral 1, integral x, integral y, integral x y)` over the polygon (any
    /// orientation: those of its counter-clockwise traversal), by Green's theorem edge
    /// by edge; zeros for fewer than 3 vertices.
    pub(crate) fn moments(&self) -> [f64; 4] {
        let p = self.points();
        if p.len() < 3 {
            return [0.0; 4];
        }
        let mut m = [0.0; 4];
        let mut a = p[p.len() - 1];
        for &b in p {
            let c = a.perp_dot(b);
            m[0] += c;
            m[1] += (a.x + b.x) * c;
            m[2] += (a.y + b.y) * c;
            m[3] += (a.x * b.y + 2.0 * a.x * a.y + 2.0 * b.x * b.y + b.x * a.y) * c;
            a = b;
        }
        let sign = if m[0] < 0.0 { -1.0 } else { 1.0 };
        [
            sign * m[0] / 2.0,
            sign * m[1] / 6.0,
            sign * m[2] / 6.0,
            sign * m[3] / 24.0,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clipped_square_has_the_moments_of_its_rectangle() {
        // The square [-1, 3]^2 clipped to [0, 2] x [1, 2]: area 2, centroid (1, 1.5).
        let square = Polygon::new(&[
            DVec2::new(-1.0, -1.0),
            DVec2::new(3.0, -1.0),
            DVec2::new(3.0, 3.0),
            DVec2::new(-1.0, 3.0),
        ]);
        let cut = square.clipped(DVec2::new(0.0, 1.0), DVec2::new(2.0, 2.0));
        let [a, mx, my, mxy] = cut.moments();
        assert!((a - 2.0).abs() < 1e-14 && (mx - 2.0).abs() < 1e-14 && (my - 3.0).abs() < 1e-14);
        // integral of x y over [0, 2] x [1, 2] = (2^2 / 2) (2^2 - 1) / 2 = 3.
        assert!((mxy - 3.0).abs() < 1e-14, "{mxy}");
        // Clockwise input gives the same moments.
        let mut rev = cut.points().to_vec();
        rev.reverse();
        let back = Polygon::new(&rev).moments();
        for (x, y) in back.iter().zip(cut.moments()) {
            assert!((x - y).abs() < 1e-14);
        }
        let none = square.clipped(DVec2::new(5.0, 5.0), DVec2::new(6.0, 6.0));
        assert_eq!(none.moments(), [0.0; 4]);
    }
}
