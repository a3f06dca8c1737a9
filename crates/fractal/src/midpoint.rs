//! Recursive midpoint displacement.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;

/// Largest `levels` accepted by [`periodic_midpoint_2d`] (a 4096 x 4096 grid, 128 MiB).
pub const MAX_GRID_LEVELS: u32 = 12;

/// Bad parameters of a fractal generator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FractalError {
    /// The Hurst exponent must lie strictly between 0 and 1.
    #[error("h (Hurst exponent) must lie strictly between 0 and 1, got {0}")]
    Hurst(f64),
    /// Too many levels.
    #[error(
        "levels must be between 1 and {max}, got {got} (a cap on memory: raise MAX_GRID_LEVELS)"
    )]
    Levels {
        /// Requested.
        got: u32,
        /// Cap.
        max: u32,
    },
}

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
    if !(h > 0.0 && h < 1.0) {
        return Err(FractalError::Hurst(h));
    }
    if levels == 0 || levels > MAX_GRID_LEVELS {
        return Err(FractalError::Levels {
            got: levels,
            max: MAX_GRID_LEVELS,
        });
    }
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
            let x0 = if (y / half) % 2 == 0 { half } else { 0 };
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
