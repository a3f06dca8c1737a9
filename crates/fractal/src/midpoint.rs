//! Recursive midpoint displacement.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;

use crate::schedule::{Gaussians, check_common, check_levels};
use crate::{FractalError, MAX_GRID_LEVELS, MAX_TRACE_LEVELS, Schedule};

/// A seamless `2^levels x 2^levels` height field by midpoint displacement on a torus
/// (the diamond-square scheme of Fournier, Fussell and Carpenter, with indices wrapped so
/// the right edge continues into the left and the bottom into the top), row-major.
///
/// Schedule: the corner value is 0; at level `n = 1, 2, ...` the centres of the squares
/// of side `2^(1-n)` (relative to the grid) get the mean of their 4 corners plus a
/// Gaussian of standard deviation `2^(-nH)`, then the midpoints of their edges get the
/// mean of their 4 neighbours plus one of standard deviation `2^(-(n + 1/2) H)`: the
/// spread shrinks by `2^(-H/2)` every half step, so increments over a distance `d`
/// grow roughly as `d^H` (not exactly: midpoint displacement is not stationary; the
/// exact generator of the fractal work is the oracle for that).
pub fn periodic_midpoint_2d(levels: u32, h: f64, seed: u64) -> Result<Vec<f64>, FractalError> {
    check_common(h, 1.0)?;
    check_levels(levels, MAX_GRID_LEVELS)?;
    let n = 1usize << levels;
    let mut z = vec![0.0f64; n * n];
    let mut rng = Pcg64::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1.0).expect("unit normal");
    let at = |x: usize, y: usize| (y % n) * n + (x % n);
    let mut step = n;
    let mut level = 1i32;
    while step > 1 {
        let half = step / 2;
        let sd = 2f64.powf(-f64::from(level) * h);
        // Diamond step: square centres.
        for y in (half..n).step_by(step) {
            for x in (half..n).step_by(step) {
                let mean = 0.25
                    * (z[at(x - half, y - half)]
                        + z[at(x + half, y - half)]
                        + z[at(x - half, y + half)]
                        + z[at(x + half, y + half)]);
                z[at(x, y)] = mean + sd * normal.sample(&mut rng);
            }
        }
        // Square step: edge midpoints, offset by half in x or in y.
        let sd = sd * 2f64.powf(-0.5 * h);
        for y in (0..n).step_by(half) {
            let x0 = if (y / half).is_multiple_of(2) {
                half
            } else {
                0
            };
            for x in (x0..n).step_by(step) {
                let mean = 0.25
                    * (z[at(x + n - half, y)]
                        + z[at(x + half, y)]
                        + z[at(x, y + n - half)]
                        + z[at(x, y + half)]);
                z[at(x, y)] = mean + sd * normal.sample(&mut rng);
            }
        }
        step = half;
        level += 1;
    }
    Ok(z)
}

/// `2^levels + 1` samples of 1-D fBm on `u = k / 2^levels`, `k = 0..=2^levels`, by the
/// paper's recursive midpoint displacement.
///
/// The two end values are independent Gaussians: of variance `sigma^2` under
/// [`Schedule::Paper`] (the paper's `f1 = N(0, sigma)`, `f2 = N(0, sigma)`), of variance
/// `sigma^2 / 2` under [`Schedule::Exact`] (so that `X(1) - X(0)` has variance `sigma^2`,
/// as fBm's increment over the whole interval must). Then, level by level, each cell's
/// midpoint gets the mean of its two ends plus a Gaussian of the schedule's spread at
/// distance `r = 2^-n` (see [`Schedule`]). Draws come from one PCG64 stream seeded by
/// `seed`, ends first, then each level left to right.
///
/// With [`Schedule::Exact`] the increment over every level-`n` cell has variance exactly
/// `sigma^2 2^(-2nh)`; increments that straddle cells do not, unless `h = 1/2` (then this
/// is Levy's construction of Brownian motion). The exact generator is
/// [`exact_fbm_1d`](crate::exact_fbm_1d).
///
/// ```
/// use texfrac_fractal::{Schedule, midpoint_1d};
/// let x = midpoint_1d(10, 0.7, 1.0, Schedule::Exact, 3).unwrap();
/// assert_eq!(x.len(), 1025);
/// assert_eq!(x, midpoint_1d(10, 0.7, 1.0, Schedule::Exact, 3).unwrap());
/// ```
pub fn midpoint_1d(
    levels: u32,
    h: f64,
    sigma: f64,
    schedule: Schedule,
    seed: u64,
) -> Result<Vec<f64>, FractalError> {
    check_common(h, sigma)?;
    check_levels(levels, MAX_TRACE_LEVELS)?;
    let n = 1usize << levels;
    let mut x = vec![0.0f64; n + 1];
    let mut g = Gaussians::new(seed);
    let end_sd = schedule.end_spread(sigma);
    x[0] = end_sd * g.next();
    x[n] = end_sd * g.next();
    let mut step = n;
    let mut level = 1i32;
    while step > 1 {
        let half = step / 2;
        let sd = schedule.spread(sigma, h, 2f64.powi(-level));
        for m in (half..n).step_by(step) {
            x[m] = 0.5 * (x[m - half] + x[m + half]) + sd * g.next();
        }
        step = half;
        level += 1;
    }
    Ok(x)
}

/// A `(2^levels + 1) x (2^levels + 1)` grid of 2-D fBm over the unit square by midpoint
/// displacement (the diamond-square scheme), row-major: `z[j * (2^levels + 1) + i]` is the
/// height at `(i, j) / 2^levels`.
///
/// The four corners are independent Gaussians (variance `sigma^2`, or `sigma^2 / 2` under
/// [`Schedule::Exact`], as in [`midpoint_1d`]). At level `n` the centre of every square of
/// side `2^(1-n)` gets the mean of its 4 corners plus a Gaussian of the schedule's spread at
/// `r = 2^-n sqrt 2` (diamond step), then the midpoint of every edge gets the mean of its 4
/// neighbours at `r = 2^-n` (square step). On the border an edge midpoint takes the mean of
/// its 2 neighbours along the border only, so each border is exactly a 1-D midpoint trace
/// of the same schedule. Draws come from one PCG64 stream seeded by `seed`.
///
/// Midpoint displacement leaves creases along the coarse grid lines (its increments are
/// not stationary); [`spectral_2d`](crate::spectral_2d) is the crease-free alternative.
pub fn midpoint_2d(
    levels: u32,
    h: f64,
    sigma: f64,
    schedule: Schedule,
    seed: u64,
) -> Result<Vec<f64>, FractalError> {
    check_common(h, sigma)?;
    check_levels(levels, MAX_GRID_LEVELS)?;
    let n = 1usize << levels;
    let w = n + 1;
    let mut z = vec![0.0f64; w * w];
    let mut g = Gaussians::new(seed);
    let end_sd = schedule.end_spread(sigma);
    for k in [0, n, n * w, n * w + n] {
        z[k] = end_sd * g.next();
    }
    let mut step = n;
    let mut level = 1i32;
    while step > 1 {
        let half = step / 2;
        let r = 2f64.powi(-level);
        let sd = schedule.spread(sigma, h, r * std::f64::consts::SQRT_2);
        for j in (half..n).step_by(step) {
            for i in (half..n).step_by(step) {
                let mean = 0.25
                    * (z[(j - half) * w + i - half]
                        + z[(j - half) * w + i + half]
                        + z[(j + half) * w + i - half]
                        + z[(j + half) * w + i + half]);
                z[j * w + i] = mean + sd * g.next();
            }
        }
        let sd = schedule.spread(sigma, h, r);
        for j in (0..=n).step_by(half) {
            let i0 = if (j / half).is_multiple_of(2) {
                half
            } else {
                0
            };
            for i in (i0..=n).step_by(step) {
                let mean = if j == 0 || j == n {
                    0.5 * (z[j * w + i - half] + z[j * w + i + half])
                } else if i == 0 || i == n {
                    0.5 * (z[(j - half) * w + i] + z[(j + half) * w + i])
                } else {
                    0.25 * (z[j * w + i - half]
                        + z[j * w + i + half]
                        + z[(j - half) * w + i]
                        + z[(j + half) * w + i])
                };
                z[j * w + i] = mean + sd * g.next();
            }
        }
        step = half;
        level += 1;
    }
    Ok(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mean squared difference between points `lag` apart along rows and columns.
    fn structure(z: &[f64], n: usize, lag: usize) -> f64 {
        let mut s = 0.0;
        for y in 0..n {
            for x in 0..n {
                let v = z[y * n + x];
                s += (z[y * n + (x + lag) % n] - v).powi(2)
                    + (z[((y + lag) % n) * n + x] - v).powi(2);
            }
        }
        s / (2 * n * n) as f64
    }

    #[test]
    fn deterministic_seamless_and_rough_as_asked() {
        let a = periodic_midpoint_2d(4, 0.5, 1).unwrap();
        assert_eq!(a, periodic_midpoint_2d(4, 0.5, 1).unwrap());
        assert_ne!(a, periodic_midpoint_2d(4, 0.5, 2).unwrap());
        assert!(periodic_midpoint_2d(4, 1.0, 1).is_err());
        assert!(periodic_midpoint_2d(13, 0.5, 1).is_err());
        // Every point was displaced (no zeros left but the corner).
        assert_eq!(a.iter().filter(|v| **v == 0.0).count(), 1);
        // Roughness: half the slope of the structure function between lags 2 and 16
        // estimates H. Midpoint displacement is not stationary fBm and falls short at large
        // H (measured over 8 seeds on 512 x 512: 0.298, 0.445, 0.699 for H = 0.3, 0.5,
        // 0.8), so this checks that roughness follows H: each estimate lies in
        // [H - 0.15, H + 0.05] and they increase with H. A schedule shrinking by 2^(-H/2)
        // a level instead of 2^(-H) estimates about H/2 and fails. The exact-fBm oracle
        // belongs to the fractal work.
        let n = 512;
        let mut last = 0.0;
        for h in [0.3, 0.5, 0.8] {
            let mut est = 0.0;
            for seed in 0..8 {
                let z = periodic_midpoint_2d(9, h, seed).unwrap();
                est += 0.5 * (structure(&z, n, 16) / structure(&z, n, 2)).log2() / 3.0;
            }
            est /= 8.0;
            assert!(est > h - 0.15 && est < h + 0.05, "H = {h}: estimated {est}");
            assert!(est > last, "roughness must fall as H grows");
            last = est;
        }
    }
}
