//! Box-filtered procedural patterns: the exact mean of the grid's and the checker's
//! indicator functions over an axis-aligned box, in closed form.
//!
//! Both patterns are separable. The grid's line indicator is `1 - (1 - a(s)) (1 - b(t))`
//! with `a`, `b` the indicators of the lines across each axis, and the checker's sign is
//! `sigma_x(s) sigma_y(t)` with `sigma = (-1)^floor(cells * coordinate)`; over a box
//! `[s0, s1] x [t0, t1]` the mean of a product of functions of one axis each is the
//! product of their means. Each one-axis mean is a difference of the antiderivative of
//! the wrapped pattern, so no sample is taken.

use crate::Wrap;

/// One axis of a pattern over the texture square's `[0, 1]`: its value and its
/// antiderivative from 0.
pub(crate) trait AxisPattern {
    /// The pattern at `x` in `[0, 1]`.
    fn value(&self, x: f64) -> f64;
    /// `integral_0^x` of the pattern, `x` in `[0, 1]`.
    fn integral(&self, x: f64) -> f64;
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

/// The mean of `pattern(wrap(x))` over `[centre - half, centre + half]`, or its value at
/// `centre` when `half` is zero.
pub(crate) fn box_mean(p: &impl AxisPattern, wrap: Wrap, centre: f64, half: f64) -> f64 {
    if half <= 0.0 {
        return p.value(wrap.apply(centre));
    }
    // Whole periods of the wrapped pattern (1 repeated, 2 mirrored) are moved away first,
    // so the two antiderivative values are small and their difference keeps its digits.
    let period = match wrap {
        Wrap::Repeat => 1.0,
        Wrap::Mirror => 2.0,
        Wrap::Clamp => 0.0,
    };
    let lo = centre - half;
    let shift = if period > 0.0 {
        (lo / period).floor() * period
    } else {
        0.0
    };
    let (a, b) = (lo - shift, centre + half - shift);
    (wrapped_integral(p, wrap, b) - wrapped_integral(p, wrap, a)) / (b - a)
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
