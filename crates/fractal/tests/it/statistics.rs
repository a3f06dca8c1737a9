//! Statistics of the fBm generators against exact oracles.
//!
//! Every tolerance here is a stated multiple of a standard error that is itself computed
//! exactly (from fBm's covariance or from the chi-squared / Kolmogorov distributions), never
//! a number tuned until the test passes. The seeds are fixed, so each test is deterministic;
//! the significance levels say how often a correct generator would fail with fresh seeds.

use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};
use texfrac_fractal::{
    Schedule, exact_fbm_1d, fgn_autocovariance, hurst_variogram, mean_squared_increment,
    midpoint_1d,
};

/// Kolmogorov-Smirnov statistic of `xs` against the standard normal.
fn ks_statistic(mut xs: Vec<f64>) -> f64 {
    let n01 = Normal::new(0.0, 1.0).unwrap();
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    xs.iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = n01.cdf(x);
            (f - i as f64 / n).max((i + 1) as f64 / n - f)
        })
        .fold(0.0, f64::max)
}

/// Asymptotic KS critical value at level 0.01: sqrt(-ln(0.005) / 2) / sqrt(n).
fn ks_critical_001(n: usize) -> f64 {
    (-(0.005f64).ln() / 2.0).sqrt() / (n as f64).sqrt()
}

/// Two-sided chi-squared test at level `alpha` of `sum_sq ~ chi2(dof)`.
fn chi2_accepts(sum_sq: f64, dof: usize, alpha: f64) -> (bool, f64, f64) {
    let c = ChiSquared::new(dof as f64).unwrap();
    let (lo, hi) = (c.inverse_cdf(alpha / 2.0), c.inverse_cdf(1.0 - alpha / 2.0));
    (sum_sq >= lo && sum_sq <= hi, lo, hi)
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt())
}

/// Check 1: On exact fBm (n = 4096) the estimate 1/2 log2(V2/V1) lies within 0.06 of h.
/// Its standard deviation is about 0.013 at this n (REFERENCES.md), so 0.06 is over 4 sd.
#[test]
fn exact_generator_estimates_h() {
    for h in [0.2, 0.35, 0.5, 0.65, 0.75] {
        let est: Vec<f64> = (0..8)
            .map(|seed| hurst_variogram(&exact_fbm_1d(12, h, 1.0, seed).unwrap()))
            .collect();
        let (m, sd) = mean_sd(&est);
        println!(
            "exact fBm, h = {h}: mean estimate {m:.4} (bias {:+.4}), sd {sd:.4}",
            m - h
        );
        for (seed, e) in est.iter().enumerate() {
            assert!((e - h).abs() < 0.06, "h = {h}, seed {seed}: estimate {e}");
        }
    }
}

/// Check 1: Mean squared increments of exact fBm equal sigma^2 |s|^(2h). The tolerance is 4
/// standard errors of the mean over the seeds, the standard error computed exactly: for a
/// Gaussian process, Var(mean of squares) = 2/m^2 sum_ij c(i - j)^2, with c the covariance
/// of lag-s increments, c(d) = sigma^2 n^-2h 1/2 (|d+s|^2h + |d-s|^2h - 2|d|^2h).
#[test]
fn exact_generator_mean_squared_increments() {
    let levels = 10;
    let n = 1usize << levels;
    let sigma = 1.7;
    let seeds = 24u64;
    for h in [0.25, 0.5, 0.75] {
        for lag in [1usize, 2, 8, 32] {
            let unit = sigma * sigma * (n as f64).powf(-2.0 * h);
            let expected = unit * (lag as f64).powf(2.0 * h);
            let m = n + 1 - lag;
            let c = |d: f64| {
                let s = lag as f64;
                let p = 2.0 * h;
                unit * 0.5 * ((d + s).abs().powf(p) + (d - s).abs().powf(p) - 2.0 * d.abs().powf(p))
            };
            let mut var = c(0.0).powi(2) * m as f64;
            for d in 1..m {
                var += 2.0 * (m - d) as f64 * c(d as f64).powi(2);
            }
            var *= 2.0 / (m * m) as f64;
            let se = (var / seeds as f64).sqrt();
            let got = (0..seeds)
                .map(|s| mean_squared_increment(&exact_fbm_1d(levels, h, sigma, s).unwrap(), lag))
                .sum::<f64>()
                / seeds as f64;
            println!(
                "h = {h}, lag {lag}: V = {got:.4e}, sigma^2 s^2h = {expected:.4e}, se {se:.2e}, z = {:+.2}",
                (got - expected) / se
            );
            assert!((got - expected).abs() < 4.0 * se, "h = {h} lag {lag}");
        }
    }
}

/// Check 1: Increments are Gaussian: one lag-1 and one lag-16 increment per seed (so the samples
/// are independent), scaled by their exact sd, pass Kolmogorov-Smirnov at level 0.01.
#[test]
fn exact_generator_increments_are_gaussian() {
    let levels = 8;
    let n = 1usize << levels;
    for h in [0.2, 0.5, 0.75] {
        for lag in [1usize, 16] {
            let sd = (lag as f64 / n as f64).powf(h);
            let z: Vec<f64> = (0..1500u64)
                .map(|seed| {
                    let x = exact_fbm_1d(levels, h, 1.0, 1000 + seed).unwrap();
                    let k = (seed as usize * 37) % (n - lag);
                    (x[k + lag] - x[k]) / sd
                })
                .collect();
            let d = ks_statistic(z);
            println!(
                "h = {h}, lag {lag}: KS D = {d:.4} (critical {:.4})",
                ks_critical_001(1500)
            );
            assert!(d < ks_critical_001(1500), "h = {h} lag {lag}: D = {d}");
        }
    }
}

/// The embedding's covariance is fBm's: the sample covariance of two increments 3 steps
/// apart, over seeds, matches gamma(3) within 4 standard errors (for Gaussians
/// Var(xy) = var_x var_y + cov^2).
#[test]
fn exact_generator_covariance_of_increments() {
    let levels = 6;
    let n = 1usize << levels;
    for h in [0.25, 0.8] {
        let seeds = 4000u64;
        let mut sum = 0.0;
        for seed in 0..seeds {
            let x = exact_fbm_1d(levels, h, 1.0, seed).unwrap();
            let a = (x[11] - x[10]) * (n as f64).powf(h);
            let b = (x[14] - x[13]) * (n as f64).powf(h);
            sum += a * b;
        }
        let got = sum / seeds as f64;
        let g = fgn_autocovariance(h, 3.0);
        let se = ((1.0 + g * g) / seeds as f64).sqrt();
        println!("h = {h}: cov at lag 3 {got:.4}, gamma(3) = {g:.4}, se {se:.4}");
        assert!((got - g).abs() < 4.0 * se);
    }
}

/// Check 2: Midpoint displacement with the exact schedule: over 2000 seeds, the increment over
/// one aligned level-n cell (a different cell per seed, one per seed so they are
/// independent) has variance sigma^2 2^(-2nh) at every level: the sum of squares over
/// that variance is chi-squared with 2000 degrees of freedom, tested two-sided at 0.001.
#[test]
fn midpoint_exact_schedule_cell_increments() {
    let levels = 8u32;
    let sigma = 0.8;
    let seeds = 2000u64;
    for h in [0.2, 0.5, 0.8] {
        let traces: Vec<Vec<f64>> = (0..seeds)
            .map(|s| midpoint_1d(levels, h, sigma, Schedule::Exact, s).unwrap())
            .collect();
        for level in 0..=levels {
            let cells = 1usize << level;
            let width = 1usize << (levels - level);
            let var = sigma * sigma * 2f64.powf(-2.0 * f64::from(level) * h);
            let sum_sq: f64 = traces
                .iter()
                .enumerate()
                .map(|(s, x)| {
                    let k = (s * 7919) % cells;
                    (x[(k + 1) * width] - x[k * width]).powi(2) / var
                })
                .sum();
            let (ok, lo, hi) = chi2_accepts(sum_sq, seeds as usize, 1e-3);
            assert!(
                ok,
                "h = {h}, level {level}: {sum_sq:.1} outside [{lo:.1}, {hi:.1}]"
            );
        }
    }
}

/// Check 2: The midpoint's conditional mean is half its ends' sum, whatever h and schedule: the
/// least-squares slope of midpoint on (end + end) over 3000 seeds is 0.5 within 4
/// standard errors (se = residual sd / sqrt(sum of squared deviations of the regressor)).
#[test]
fn midpoint_regression_slope_is_one_half() {
    let levels = 6u32;
    let n = 1usize << levels;
    for schedule in [Schedule::Paper, Schedule::Exact] {
        for h in [0.2, 0.5, 0.8] {
            // The first midpoint (level 1) and one of level 4.
            for (a, b) in [(0, n), (8, 12)] {
                let m = (a + b) / 2;
                let pts: Vec<(f64, f64)> = (0..3000u64)
                    .map(|s| {
                        let x = midpoint_1d(levels, h, 1.0, schedule, s).unwrap();
                        (x[a] + x[b], x[m])
                    })
                    .collect();
                let k = pts.len() as f64;
                let mx = pts.iter().map(|p| p.0).sum::<f64>() / k;
                let my = pts.iter().map(|p| p.1).sum::<f64>() / k;
                let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
                let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
                let slope = sxy / sxx;
                let rss: f64 = pts
                    .iter()
                    .map(|p| (p.1 - my - slope * (p.0 - mx)).powi(2))
                    .sum();
                let se = (rss / (k - 2.0) / sxx).sqrt();
                assert!(
                    (slope - 0.5).abs() < 4.0 * se,
                    "{schedule:?} h = {h} cell ({a}, {b}): slope {slope} se {se}"
                );
            }
        }
    }
}

/// Check 3: Midpoint displacement is only approximately fBm for h != 1/2. The estimator's bias
/// on midpoint output (exact schedule, 4097 samples, 32 seeds) against the exact
/// generator's, at h = 0.2, 0.5, 0.8. Asserted: zero bias at h = 0.5 for both (within 4
/// standard errors of the 32-seed mean), zero for the exact generator at every h, and the
/// documented sign of midpoint displacement's bias elsewhere (positive at 0.2, negative at
/// 0.8, both beyond 4 standard errors). The figures are printed and quoted in the crate
/// documentation.
#[test]
fn midpoint_bias_against_exact() {
    let seeds = 32u64;
    for h in [0.2, 0.5, 0.8] {
        let mid: Vec<f64> = (0..seeds)
            .map(|s| hurst_variogram(&midpoint_1d(12, h, 1.0, Schedule::Exact, s).unwrap()))
            .collect();
        let ex: Vec<f64> = (0..seeds)
            .map(|s| hurst_variogram(&exact_fbm_1d(12, h, 1.0, s).unwrap()))
            .collect();
        let (mm, msd) = mean_sd(&mid);
        let (em, esd) = mean_sd(&ex);
        let (mse, ese) = (msd / (seeds as f64).sqrt(), esd / (seeds as f64).sqrt());
        println!(
            "h = {h}: midpoint bias {:+.4} (sd {msd:.4}), exact bias {:+.4} (sd {esd:.4})",
            mm - h,
            em - h
        );
        assert!(
            (em - h).abs() < 4.0 * ese,
            "exact generator biased at h = {h}"
        );
        if h == 0.5 {
            assert!((mm - h).abs() < 4.0 * mse, "midpoint biased at h = 0.5");
        } else if h < 0.5 {
            assert!(mm - h > 4.0 * mse);
        } else {
            assert!(h - mm > 4.0 * mse);
        }
    }
}

/// Check 5: The Gaussians are real Gaussians: the level-1 displacement of the paper schedule
/// (midpoint minus the ends' mean, over its sd) passes KS at 0.01, and its sample kurtosis
/// is 3 within 4 standard errors (sqrt(24/n)); a sum of uniforms has kurtosis below 3 and
/// bounded tails.
#[test]
fn displacements_are_gaussian() {
    let h = 0.6;
    let sd = Schedule::Paper.spread(1.0, h, 0.5);
    let z: Vec<f64> = (0..4000u64)
        .map(|s| {
            let x = midpoint_1d(2, h, 1.0, Schedule::Paper, s).unwrap();
            (x[2] - 0.5 * (x[0] + x[4])) / sd
        })
        .collect();
    let n = z.len() as f64;
    let m2 = z.iter().map(|v| v * v).sum::<f64>() / n;
    let m4 = z.iter().map(|v| v.powi(4)).sum::<f64>() / n;
    let kurt = m4 / (m2 * m2);
    assert!(
        (kurt - 3.0).abs() < 4.0 * (24.0 / n).sqrt(),
        "kurtosis {kurt}"
    );
    assert!(ks_statistic(z) < ks_critical_001(4000));
}

/// 2-D midpoint displacement with the exact schedule keeps each border an exact 1-D
/// midpoint trace: the increment over one aligned level-n cell of the bottom border has
/// variance sigma^2 2^(-2nh) (chi-squared over 1500 seeds, two-sided at 0.001).
#[test]
fn midpoint_2d_borders_are_exact_traces() {
    let levels = 5u32;
    let n = 1usize << levels;
    let h = 0.3;
    let seeds = 1500u64;
    let grids: Vec<Vec<f64>> = (0..seeds)
        .map(|s| texfrac_fractal::midpoint_2d(levels, h, 1.0, Schedule::Exact, s).unwrap())
        .collect();
    for level in 0..=levels {
        let width = n >> level;
        let cells = 1usize << level;
        let var = 2f64.powf(-2.0 * f64::from(level) * h);
        let sum_sq: f64 = grids
            .iter()
            .enumerate()
            .map(|(s, z)| {
                let k = (s * 31) % cells;
                (z[(k + 1) * width] - z[k * width]).powi(2) / var
            })
            .sum();
        let (ok, lo, hi) = chi2_accepts(sum_sq, seeds as usize, 1e-3);
        assert!(ok, "level {level}: {sum_sq:.1} outside [{lo:.1}, {hi:.1}]");
    }
}

/// Spectral synthesis has the spectrum of an fBm surface, so its roughness follows h.
/// It is band-limited at the grid's Nyquist frequency, which makes it smoother than fBm at
/// the finest lags (measured on 513 x 513, 4 seeds: lags 1-2 give 0.505 / 0.649 / 0.805 for
/// h = 0.25 / 0.5 / 0.75), so h is estimated from lags 8 and 16, where the measured
/// estimates are 0.300 / 0.508 / 0.718: within 0.06 of h and increasing is asserted.
#[test]
fn spectral_synthesis_follows_h() {
    let mut last = 0.0;
    for h in [0.25, 0.5, 0.75] {
        let est = (0..4u64)
            .map(|s| {
                let z = texfrac_fractal::spectral_2d(9, h, 1.0, s).unwrap();
                texfrac_fractal::hurst_grid_at(&z, 513, 8)
            })
            .sum::<f64>()
            / 4.0;
        println!("spectral h = {h}: grid estimate at lags 8-16 {est:.3}");
        assert!((est - h).abs() < 0.06, "h = {h}: {est}");
        assert!(est > last);
        last = est;
    }
}
