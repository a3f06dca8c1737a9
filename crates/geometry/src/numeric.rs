//! Floating-point helpers: rounding-error bounds and a stable quadratic solver.

/// Bound on the relative error of `n` chained floating-point operations.
///
/// Returns `n u / (1 - n u)` with `u = f64::EPSILON / 2` the unit roundoff (Higham's
/// gamma_n). Used to build the conservative error bounds carried by [`crate::Hit`].
#[inline]
pub fn gamma(n: u32) -> f64 {
    let nu = f64::from(n) * (f64::EPSILON * 0.5);
    nu / (1.0 - nu)
}

/// Discriminant `b'^2 - a c` computed with Kahan's fused-multiply-add trick.
///
/// The naive difference loses every significant digit when the two products are close
/// (a ray grazing a surface); the FMA recovers the rounding error of `a c` exactly.
#[inline]
pub(crate) fn discriminant(a: f64, half_b: f64, c: f64) -> f64 {
    let ac = a * c;
    let ac_err = (-a).mul_add(c, ac); // ac - a*c exactly, up to sign convention
    half_b.mul_add(half_b, -ac) + ac_err
}

/// Real roots of `a t^2 + 2 half_b t + c = 0`, smallest first.
///
/// Uses the cancellation-free form `q = -(half_b + sign(half_b) sqrt(disc))`,
/// `t0 = q / a`, `t1 = c / q`, with the discriminant from Kahan's FMA algorithm. A
/// vanishing `a` degrades to the linear root (returned twice). Returns `None` when there
/// is no real root or the coefficients are not finite.
///
/// ```
/// use texfrac_geometry::solve_quadratic;
/// // (t - 1e8)(t - 1e-8) = t^2 - (1e8 + 1e-8) t + 1: the small root survives.
/// let (t0, t1) = solve_quadratic(1.0, -0.5 * (1e8 + 1e-8), 1.0).unwrap();
/// assert!((t0 - 1e-8).abs() < 1e-22 && (t1 - 1e8).abs() < 1e-6);
/// ```
pub fn solve_quadratic(a: f64, half_b: f64, c: f64) -> Option<(f64, f64)> {
    let disc = discriminant(a, half_b, c);
    if !(a.is_finite() && half_b.is_finite() && c.is_finite() && disc.is_finite()) {
        return None;
    }
    if a == 0.0 {
        if half_b == 0.0 {
            return None;
        }
        let t = -c / (2.0 * half_b);
        return Some((t, t));
    }
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let q = -(half_b + root.copysign(half_b));
    if q == 0.0 {
        // half_b = 0 and disc = 0: a double root at zero (c = 0).
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (q / a, c / q);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// Angle in `[0, 2 pi)` congruent to `x` modulo `2 pi`.
#[inline]
pub(crate) fn wrap_tau(x: f64) -> f64 {
    let w = x.rem_euclid(std::f64::consts::TAU);
    // rem_euclid can round up to exactly TAU for tiny negative inputs.
    if w >= std::f64::consts::TAU { 0.0 } else { w }
}

/// Largest absolute component.
#[inline]
pub(crate) fn max_abs(v: glam::DVec3) -> f64 {
    v.abs().max_element()
}

/// `v` as an f32 no greater (`down`) or no less than it: the bounds the f32 boxes and
/// height ranges of the walks hold their f64 contents in.
pub(crate) fn f32_outward(v: f64, down: bool) -> f32 {
    let f = v as f32;
    if (down && f64::from(f) > v) || (!down && f64::from(f) < v) {
        step(f, !down)
    } else {
        f
    }
}

/// The next f32 up (`up`) or down from a finite `f` (`f32::next_up` / `next_down`, which
/// need Rust 1.86).
fn step(f: f32, up: bool) -> f32 {
    if f == 0.0 {
        let tiny = f32::from_bits(1);
        return if up { tiny } else { -tiny };
    }
    let b = f.to_bits();
    // Away from zero the bit pattern grows.
    f32::from_bits(if (f > 0.0) == up { b + 1 } else { b - 1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_ranges_round_outward() {
        for v in [0.1, -0.1, 1e-40, -1e-40, 3.0, 1.0 / 3.0, -7.123456789, 0.0] {
            let (lo, hi) = (f32_outward(v, true), f32_outward(v, false));
            assert!(f64::from(lo) <= v && v <= f64::from(hi), "{v}: {lo} {hi}");
            assert!(
                f64::from(hi) - f64::from(lo) <= 2.0 * f64::from(f32::EPSILON) * v.abs() + 1e-44
            );
        }
        // Beyond f32's range the bound is the largest f32 or infinity.
        for v in [1e300, -1e300] {
            let (lo, hi) = (f32_outward(v, true), f32_outward(v, false));
            assert!(f64::from(lo) <= v && v <= f64::from(hi), "{v}: {lo} {hi}");
        }
        assert_eq!(step(1.0, true), 1.0 + f32::EPSILON);
        assert_eq!(step(-1.0, false), -1.0 - f32::EPSILON);
        assert!(step(0.0, false) < 0.0 && step(0.0, true) > 0.0);
    }

    #[test]
    fn roots_of_well_separated_quadratic_keep_precision() {
        let (t0, t1) = solve_quadratic(1.0, -0.5 * (1e8 + 1e-8), 1.0).unwrap();
        assert!((t0 / 1e-8 - 1.0).abs() < 1e-14, "{t0}");
        assert!((t1 / 1e8 - 1.0).abs() < 1e-14, "{t1}");
    }

    #[test]
    fn no_roots_and_linear_and_double_root() {
        assert!(solve_quadratic(1.0, 0.0, 1.0).is_none());
        assert_eq!(solve_quadratic(0.0, 1.0, -4.0), Some((2.0, 2.0)));
        assert!(solve_quadratic(0.0, 0.0, 1.0).is_none());
        let (a, b) = solve_quadratic(1.0, -3.0, 9.0).unwrap();
        assert_eq!((a, b), (3.0, 3.0));
        assert!(solve_quadratic(f64::NAN, 1.0, 1.0).is_none());
    }

    #[test]
    fn kahan_discriminant_beats_naive_for_near_double_roots() {
        // (t - 1)(t - (1 + 2^-27)): disc = 2^-56 exactly.
        let r = 1.0 + 2f64.powi(-27);
        let (a, hb, c) = (1.0, -(1.0 + r) / 2.0, r);
        let d = discriminant(a, hb, c);
        let exact = 2f64.powi(-56);
        assert!((d - exact).abs() < 1e-3 * exact, "{d} vs {exact}");
    }

    #[test]
    fn gamma_grows_linearly() {
        assert!(gamma(1) > 0.0 && gamma(2) > 2.0 * gamma(1) * 0.999);
        assert!(gamma(10) < 1e-14);
    }

    #[test]
    fn wrap_tau_range() {
        use std::f64::consts::TAU;
        for x in [-1e-300, -TAU, 0.0, TAU, 3.0 * TAU + 0.5, -0.5] {
            let w = wrap_tau(x);
            assert!((0.0..TAU).contains(&w), "{x} -> {w}");
        }
    }
}
