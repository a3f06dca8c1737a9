//! Filtered procedural patterns: the exact mean of the grid's and the checker's
//! indicator functions over a pixel's footprint, in closed form.
//!
//! Both patterns are separable. The grid's line indicator is `1 - (1 - a(s)) (1 - b(t))`
//! with `a`, `b` the indicators of the lines across each axis, and the checker's sign is
//! `sigma_x(s) sigma_y(t)` with `sigma = (-1)^floor(cells * coordinate)`; over a box
//! `[s0, s1] x [t0, t1]` the mean of a product of functions of one axis each is the
//! product of their means, so for a footprint along the axes the result is exact. Each
//! one-axis mean is a difference of antiderivatives of the wrapped pattern, so no sample
//! is taken.
//!
//! A sheared footprint (the parallelogram `c + a dx + b dy`, `a, b` in `[-1/2, 1/2]`)
//! weighs each axis by the convolution of two boxes, `|dx|` and `|dy|` wide along it: a
//! trapezoid. Its mean is a second difference of the second antiderivative, exact for
//! `a(s)`, `b(t)`, `sigma_x`, `sigma_y` over the parallelogram; only their products are
//! then taken as the products of means.

use glam::DVec2;

use crate::polygon::Polygon;
use crate::{Footprint, Wrap};

/// One axis of a pattern over the texture square's `[0, 1]`: its value and its
/// antiderivative from 0.
pub(crate) trait AxisPattern {
    /// The pattern at `x` in `[0, 1]`.
    fn value(&self, x: f64) -> f64;
    /// `integral_0^x` of the pattern, `x` in `[0, 1]`.
    fn integral(&self, x: f64) -> f64;
    /// `integral_0^x` of [`AxisPattern::integral`], `x` in `[0, 1]`.
    fn second_integral(&self, x: f64) -> f64;
    /// Appends the intervals of `[a, b]` (within `[0, 1]`) where the pattern is on (a line;
    /// a cell of sign +1), in order; `false` when they do not all fit in `out`.
    fn on_within(&self, a: f64, b: f64, out: &mut Intervals) -> bool;
}

/// Intervals in order, at most [`MAX_PIECES`] of them, kept on the stack: a lookup needs
/// no allocation.
pub(crate) struct Intervals {
    items: [(f64, f64); MAX_PIECES],
    len: usize,
}

impl Intervals {
    fn new() -> Self {
        Self {
            items: [(0.0, 0.0); MAX_PIECES],
            len: 0,
        }
    }

    fn as_slice(&self) -> &[(f64, f64)] {
        &self.items[..self.len]
    }

    /// Appends `(lo, hi)`; `false` (and nothing appended) when full.
    fn push(&mut self, interval: (f64, f64)) -> bool {
        let Some(slot) = self.items.get_mut(self.len) else {
            return false;
        };
        *slot = interval;
        self.len += 1;
        true
    }

    /// Appends `(lo, hi)` clipped to `[a, b]` when something is left; `false` when full.
    fn push_clipped(&mut self, (lo, hi): (f64, f64), a: f64, b: f64) -> bool {
        let (lo, hi) = (lo.max(a), hi.min(b));
        hi <= lo || self.push((lo, hi))
    }
}

/// The lines of a grid across one axis: `cells` cells of the unit interval, lines
/// `width` (a fraction of a cell) wide centred on the cell borders.
pub(crate) struct GridLines {
    pub(crate) cells: f64,
    pub(crate) width: f64,
}

impl AxisPattern for GridLines {
    fn value(&self, x: f64) -> f64 {
        let f = (x * self.cells).fract();
        if f < 0.5 * self.width || f > 1.0 - 0.5 * self.width {
            1.0
        } else {
            0.0
        }
    }

    fn integral(&self, x: f64) -> f64 {
        // In cell units, shifted by half a line so each line starts a period: the line
        // fills the first `width` of every period.
        let w = self.width;
        let shifted = |y: f64| y.floor() * w + (y - y.floor()).min(w);
        (shifted(x * self.cells + 0.5 * w) - 0.5 * w) / self.cells
    }

    fn second_integral(&self, x: f64) -> f64 {
        // The antiderivative of `shifted` above: whole periods contribute
        // `k w + (w - w^2 / 2)` each, the last part period `integral_0^m min(t, w) dt`.
        let w = self.width;
        let within = |m: f64| {
            if m <= w {
                0.5 * m * m
            } else {
                w * (m - 0.5 * w)
            }
        };
        let shifted2 = |y: f64| {
            let (k, m) = (y.floor(), y - y.floor());
            w * k * (k - 1.0) / 2.0 + k * (w - 0.5 * w * w) + k * w * m + within(m)
        };
        let n = self.cells;
        (shifted2(x * n + 0.5 * w) - shifted2(0.5 * w)) / (n * n) - 0.5 * w * x / n
    }

    fn on_within(&self, a: f64, b: f64, out: &mut Intervals) -> bool {
        let (n, half) = (self.cells, 0.5 * self.width);
        let first = (a * n - half).floor() as i64;
        let last = (b * n + half).ceil() as i64;
        (first..=last).all(|k| {
            let k = k as f64;
            out.push_clipped(((k - half) / n, (k + half) / n), a, b)
        })
    }
}

/// The sign of a checker along one axis: `(-1)^floor(cells x)`.
pub(crate) struct CheckerSign {
    pub(crate) cells: f64,
}

impl AxisPattern for CheckerSign {
    fn value(&self, x: f64) -> f64 {
        if ((x * self.cells).floor() as i64).rem_euclid(2) == 0 {
            1.0
        } else {
            -1.0
        }
    }

    fn integral(&self, x: f64) -> f64 {
        // A triangle wave in cell units: up over even cells, down over odd ones.
        let y = x * self.cells;
        let (k, m) = (y.floor(), y - y.floor());
        let tri = if (k as i64).rem_euclid(2) == 0 {
            m
        } else {
            1.0 - m
        };
        tri / self.cells
    }

    fn second_integral(&self, x: f64) -> f64 {
        // Each pair of cells adds 1 (two triangles of area 1/2) in cell units.
        let y = x * self.cells;
        let pairs = (0.5 * y).floor();
        let m = y - 2.0 * pairs;
        let part = if m <= 1.0 {
            0.5 * m * m
        } else {
            let r = m - 1.0;
            0.5 + r - 0.5 * r * r
        };
        (pairs + part) / (self.cells * self.cells)
    }

    fn on_within(&self, a: f64, b: f64, out: &mut Intervals) -> bool {
        let n = self.cells;
        let first = (0.5 * a * n).floor() as i64;
        let last = (0.5 * b * n).ceil() as i64;
        (first..=last).all(|j| {
            let j = j as f64;
            out.push_clipped((2.0 * j / n, (2.0 * j + 1.0) / n), a, b)
        })
    }
}

/// `integral_0^x` of `pattern(wrap(x))`, for any `x`: the wrap mode continues the unit
/// interval's antiderivative (tiles of it, mirrored tiles, or the edge values held).
fn wrapped_integral(p: &impl AxisPattern, wrap: Wrap, x: f64) -> f64 {
    match wrap {
        Wrap::Repeat => {
            let k = x.floor();
            k * p.integral(1.0) + p.integral(x - k)
        }
        Wrap::Mirror => {
            let k = (0.5 * x).floor();
            let m = x - 2.0 * k;
            let whole = p.integral(1.0);
            let part = if m <= 1.0 {
                p.integral(m)
            } else {
                2.0 * whole - p.integral(2.0 - m)
            };
            2.0 * k * whole + part
        }
        Wrap::Clamp => {
            if x < 0.0 {
                x * p.value(0.0)
            } else if x > 1.0 {
                p.integral(1.0) + (x - 1.0) * p.value(1.0)
            } else {
                p.integral(x)
            }
        }
    }
}

/// `integral_0^x` of [`wrapped_integral`], for any `x`.
fn wrapped_second_integral(p: &impl AxisPattern, wrap: Wrap, x: f64) -> f64 {
    let i1 = p.integral(1.0);
    match wrap {
        Wrap::Repeat => {
            let (k, m) = (x.floor(), x - x.floor());
            let j1 = p.second_integral(1.0);
            i1 * k * (k - 1.0) / 2.0 + k * j1 + k * i1 * m + p.second_integral(m)
        }
        Wrap::Mirror => {
            // Each period of two adds its whole-period offsets and 2 i1 of its own.
            let k = (0.5 * x).floor();
            let m = x - 2.0 * k;
            let part = if m <= 1.0 {
                p.second_integral(m)
            } else {
                2.0 * i1 * (m - 1.0) + p.second_integral(2.0 - m)
            };
            2.0 * i1 * k * k + 2.0 * k * i1 * m + part
        }
        Wrap::Clamp => {
            if x < 0.0 {
                0.5 * x * x * p.value(0.0)
            } else if x > 1.0 {
                let r = x - 1.0;
                p.second_integral(1.0) + i1 * r + 0.5 * r * r * p.value(1.0)
            } else {
                p.second_integral(x)
            }
        }
    }
}

/// The whole periods of the wrapped pattern (1 repeated, 2 mirrored, none clamped) below
/// `x`: moved away before antiderivatives are differenced, so their values stay small
/// and the differences keep their digits.
fn period_shift(wrap: Wrap, x: f64) -> f64 {
    match wrap {
        Wrap::Repeat => x.floor(),
        Wrap::Mirror => 2.0 * (0.5 * x).floor(),
        Wrap::Clamp => 0.0,
    }
}

/// The mean of `pattern(wrap(x))` over `[centre - half, centre + half]`, or its value at
/// `centre` when `half` is zero.
pub(crate) fn box_mean(p: &impl AxisPattern, wrap: Wrap, centre: f64, half: f64) -> f64 {
    if half <= 0.0 {
        return p.value(wrap.apply(centre));
    }
    let shift = period_shift(wrap, centre - half);
    let (a, b) = (centre - half - shift, centre + half - shift);
    (wrapped_integral(p, wrap, b) - wrapped_integral(p, wrap, a)) / (b - a)
}

/// The mean of `pattern(wrap(x))` weighted by the convolution of two boxes, `w1` and `w2`
/// wide, centred on `centre`: how the parallelogram with sides `w1` and `w2` along this
/// axis weighs it. A box when one width is (nearly) zero.
pub(crate) fn trapezoid_mean(
    p: &impl AxisPattern,
    wrap: Wrap,
    centre: f64,
    w1: f64,
    w2: f64,
) -> f64 {
    let (wide, narrow) = (w1.abs().max(w2.abs()), w1.abs().min(w2.abs()));
    // Below a thousandth of the other, the narrow box changes the mean by under 1e-6 of
    // the pattern's contrast, less than the second difference's rounding would.
    if narrow <= 1e-3 * wide {
        return box_mean(p, wrap, centre, 0.5 * wide);
    }
    let (outer, inner) = (0.5 * (wide + narrow), 0.5 * (wide - narrow));
    let shift = period_shift(wrap, centre - outer);
    let c = centre - shift;
    let f = |x: f64| wrapped_second_integral(p, wrap, x);
    (f(c + outer) - f(c + inner) - f(c - inner) + f(c - outer)) / (wide * narrow)
}

/// Most pieces (on-interval pairs of the two axes) the exact mean of a product takes;
/// beyond, the footprint spans so many cells that the product of the axes' means is as
/// good (the covariance averages out over whole cells).
const MAX_PIECES: usize = 64;

/// The intervals of `[lo, hi]` where `pattern(wrap(x))` is on, or `None` when there are
/// more than [`MAX_PIECES`].
fn on_intervals(p: &impl AxisPattern, wrap: Wrap, (lo, hi): (f64, f64)) -> Option<Intervals> {
    let mut out = Intervals::new();
    let (first, last) = (lo.floor(), hi.floor());
    // More whole tiles than pieces: past the limit for a pattern that is on in each tile.
    if last - first > (MAX_PIECES + 1) as f64 {
        return None;
    }
    for j in first as i64..=last as i64 {
        let (t0, t1) = (j as f64, j as f64 + 1.0);
        let (a, b) = (lo.max(t0), hi.min(t1));
        if b <= a {
            continue;
        }
        let fits = match wrap {
            Wrap::Clamp if j != 0 => {
                let edge = if j < 0 { 0.0 } else { 1.0 };
                p.value(edge) <= 0.0 || out.push((a, b))
            }
            Wrap::Mirror if j.rem_euclid(2) == 1 => {
                // x = t1 - u: the tile's pattern read backward.
                let mut unit = Intervals::new();
                p.on_within(t1 - b, t1 - a, &mut unit)
                    && unit
                        .as_slice()
                        .iter()
                        .rev()
                        .all(|&(u0, u1)| out.push((t1 - u1, t1 - u0)))
            }
            _ => {
                let mut unit = Intervals::new();
                p.on_within(a - t0, b - t0, &mut unit)
                    && unit
                        .as_slice()
                        .iter()
                        .all(|&(u0, u1)| out.push((u0 + t0, u1 + t0)))
            }
        };
        if !fits {
            return None;
        }
    }
    Some(out)
}

/// The mean over the footprint's parallelogram around `st` of `on_x(s) on_y(t)`, the
/// product of the two axes' on-indicators: the parallelogram's area inside each pair of
/// on-intervals, clipped exactly. `None` when the footprint covers more than
/// [`MAX_PIECES`] pairs or has no area.
pub(crate) fn product_mean(
    (px, py): (&impl AxisPattern, &impl AxisPattern),
    wrap: Wrap,
    st: DVec2,
    fp: &Footprint,
) -> Option<f64> {
    let (dx, dy) = (0.5 * fp.dx, 0.5 * fp.dy);
    let corners = [st - dx - dy, st + dx - dy, st + dx + dy, st - dx + dy];
    let area = fp.dx.perp_dot(fp.dy).abs();
    let lo = corners.iter().copied().reduce(DVec2::min)?;
    let hi = corners.iter().copied().reduce(DVec2::max)?;
    if area.is_nan() || area <= 1e-12 * (hi - lo).length_squared() {
        return None;
    }
    let along_s = on_intervals(px, wrap, (lo.x, hi.x))?;
    let along_t = on_intervals(py, wrap, (lo.y, hi.y))?;
    let (along_s, along_t) = (along_s.as_slice(), along_t.as_slice());
    if along_s.len() * along_t.len() > MAX_PIECES {
        return None;
    }
    let inside: f64 = along_s
        .iter()
        .flat_map(|&(s0, s1)| along_t.iter().map(move |&(t0, t1)| (s0, s1, t0, t1)))
        .map(|(s0, s1, t0, t1)| clipped_area(&corners, DVec2::new(s0, t0), DVec2::new(s1, t1)))
        .sum();
    Some((inside / area).clamp(0.0, 1.0))
}

/// The area of the convex polygon `poly` inside the rectangle `[lo, hi]`.
fn clipped_area(poly: &[DVec2], lo: DVec2, hi: DVec2) -> f64 {
    Polygon::new(poly).clipped(lo, hi).area()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn antiderivatives_start_at_zero_and_cover_their_share() {
        let g = GridLines {
            cells: 4.0,
            width: 0.2,
        };
        assert_eq!(g.integral(0.0), 0.0);
        assert!((g.integral(1.0) - 0.2).abs() < 1e-15, "lines cover a fifth");
        assert!(
            (g.integral(0.025) - 0.025).abs() < 1e-15,
            "inside the first line"
        );
        assert!((g.integral(0.125) - 0.025).abs() < 1e-15, "between lines");
        let c = CheckerSign { cells: 2.0 };
        assert_eq!(c.integral(0.0), 0.0);
        assert!((c.integral(0.25) - 0.25).abs() < 1e-15);
        assert!(
            (c.integral(0.5) - 0.5).abs() < 1e-15,
            "the whole first cell"
        );
        assert!(c.integral(1.0).abs() < 1e-15);
    }

    /// Simpson's rule over 200000 intervals: its error at a kink of the integrand is
    /// about the squared step, under 1e-9 here.
    fn simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        let n = 200_000;
        let h = (b - a) / f64::from(n);
        let sum: f64 = (0..=n)
            .map(|k| {
                let w = if k == 0 || k == n {
                    1.0
                } else if k % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(a + f64::from(k) * h)
            })
            .sum();
        sum * h / 3.0
    }

    #[test]
    fn second_antiderivatives_integrate_the_first_for_every_wrap() {
        let g = GridLines {
            cells: 3.0,
            width: 0.3,
        };
        let c = CheckerSign { cells: 2.5 };
        for wrap in [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp] {
            for x in [-1.7, -0.3, 0.4, 0.9, 1.3, 2.6, 3.2] {
                let num = simpson(&|y| wrapped_integral(&g, wrap, y), 0.0, x);
                let got = wrapped_second_integral(&g, wrap, x);
                assert!(
                    (got - num).abs() < 1e-8,
                    "grid {wrap:?} {x}: {got} vs {num}"
                );
                let num = simpson(&|y| wrapped_integral(&c, wrap, y), 0.0, x);
                let got = wrapped_second_integral(&c, wrap, x);
                assert!(
                    (got - num).abs() < 1e-8,
                    "checker {wrap:?} {x}: {got} vs {num}"
                );
            }
        }
    }

    #[test]
    fn trapezoid_means_weigh_the_pattern_by_two_boxes() {
        // The mean under the convolution of boxes w1 and w2: the mean over w2 of box means
        // of w1 (Simpson over the box centres; box means are continuous).
        let g = GridLines {
            cells: 4.0,
            width: 0.2,
        };
        for wrap in [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp] {
            // And second boxes of 1/50 and 1/200 of the first, which still count, with
            // centres a fraction of them apart across a kink of the box mean.
            let thin = (0..12).flat_map(|k| {
                let c = 0.37 + 0.0021 * f64::from(k);
                [(c, 0.3, 0.006), (c, 0.3, 0.0015)]
            });
            let wide = [(0.37, 0.3, 0.1), (0.9, 0.05, 0.04), (-0.2, 0.6, 0.45)];
            for (c, w1, w2) in wide.into_iter().chain(thin) {
                let num = simpson(
                    &|t| box_mean(&g, wrap, c + t, 0.5 * w1),
                    -0.5 * w2,
                    0.5 * w2,
                ) / w2;
                let got = trapezoid_mean(&g, wrap, c, w1, w2);
                assert!(
                    (got - num).abs() < 1e-9,
                    "{wrap:?} {c} {w1} {w2}: {got} vs {num}"
                );
            }
        }
    }

    #[test]
    fn means_of_whole_periods_are_the_pattern_share() {
        let g = GridLines {
            cells: 4.0,
            width: 0.2,
        };
        for wrap in [Wrap::Repeat, Wrap::Mirror] {
            let m = box_mean(&g, wrap, 0.3, 1.0);
            assert!((m - 0.2).abs() < 1e-14, "{wrap:?}: {m}");
        }
        // Clamped far outside: the edge value (a line) dominates.
        assert!((box_mean(&g, Wrap::Clamp, 100.0, 1.0) - 1.0).abs() < 1e-15);
    }
}
