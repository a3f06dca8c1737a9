//! Estimators of the Hurst exponent and of fractal dimension.

/// Mean squared increment at lag `lag` (in samples): `V_lag = mean (x[i + lag] - x[i])^2`.
///
/// # Panics
/// When `lag` is 0 or not shorter than the trace.
pub fn mean_squared_increment(x: &[f64], lag: usize) -> f64 {
    assert!(lag > 0 && lag < x.len(), "lag {lag} out of range");
    let m = x.len() - lag;
    x.windows(lag + 1)
        .map(|w| (w[lag] - w[0]).powi(2))
        .sum::<f64>()
        / m as f64
}

/// Mean absolute increment at lag `lag` (the madogram).
///
/// # Panics
/// When `lag` is 0 or not shorter than the trace.
pub fn mean_absolute_increment(x: &[f64], lag: usize) -> f64 {
    assert!(lag > 0 && lag < x.len(), "lag {lag} out of range");
    let m = x.len() - lag;
    x.windows(lag + 1)
        .map(|w| (w[lag] - w[0]).abs())
        .sum::<f64>()
        / m as f64
}

/// Which moment of the increments an estimator of `h` uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Moment {
    /// Mean squared increments (the variogram): `V_s ~ s^2h`.
    Variogram,
    /// Mean absolute increments (the madogram): `M_s ~ s^h`, less sensitive to outliers.
    Madogram,
}

/// The variogram estimate of the Hurst exponent from lags 1 and 2:
/// `h = 1/2 log2(V_2 / V_1)`. On exact fBm of 4096 samples its bias is below 0.003 and
/// its standard deviation about 0.013.
///
/// # Panics
/// When the trace has fewer than 3 samples.
pub fn hurst_variogram(x: &[f64]) -> f64 {
    0.5 * (mean_squared_increment(x, 2) / mean_squared_increment(x, 1)).log2()
}

/// The Hurst exponent as the slope of a least-squares line through
/// `(log s, log moment(s))` over the lags `lags`, divided by the moment's order (2 for the
/// variogram, 1 for the madogram).
///
/// # Panics
/// With fewer than two distinct lags, or a lag out of range.
pub fn hurst_fit(x: &[f64], lags: &[usize], moment: Moment) -> f64 {
    let pts: Vec<(f64, f64)> = lags
        .iter()
        .map(|&s| {
            let m = match moment {
                Moment::Variogram => mean_squared_increment(x, s),
                Moment::Madogram => mean_absolute_increment(x, s),
            };
            ((s as f64).ln(), m.ln())
        })
        .collect();
    let order = match moment {
        Moment::Variogram => 2.0,
        Moment::Madogram => 1.0,
    };
    slope(&pts) / order
}

/// The Hurst exponent of a row-major `width`-wide grid: the variogram estimate from lags
/// 1 and 2 taken along rows and columns together ([`hurst_grid_at`] with `lag = 1`).
///
/// # Panics
/// When the grid is narrower or shorter than 3 samples or `width` does not divide its length.
pub fn hurst_grid(z: &[f64], width: usize) -> f64 {
    hurst_grid_at(z, width, 1)
}

/// The variogram estimate of the Hurst exponent of a grid from lags `lag` and `2 lag`:
/// `1/2 log2(V(2 lag) / V(lag))`, with `V` the mean squared difference between samples
/// `lag` apart along rows and along columns. Coarser lags see past band-limiting at the
/// grid's scale (spectral synthesis) or creases of midpoint displacement.
///
/// # Panics
/// When `lag` is 0, `2 lag` is not shorter than both sides, or `width` does not divide
/// the grid's length.
pub fn hurst_grid_at(z: &[f64], width: usize, lag: usize) -> f64 {
    assert!(width > 0 && z.len().is_multiple_of(width));
    let rows = z.len() / width;
    assert!(
        lag > 0 && 2 * lag < width.min(rows),
        "lag {lag} too large for the grid"
    );
    let v = |lag: usize| {
        let mut s = 0.0;
        let mut count = 0usize;
        for j in 0..rows {
            for i in 0..width {
                let a = z[j * width + i];
                if i + lag < width {
                    s += (z[j * width + i + lag] - a).powi(2);
                    count += 1;
                }
                if j + lag < rows {
                    s += (z[(j + lag) * width + i] - a).powi(2);
                    count += 1;
                }
            }
        }
        s / count as f64
    };
    0.5 * (v(2 * lag) / v(lag)).log2()
}

/// Fractal dimension of the graph of a 1-D fBm trace with Hurst exponent `h`: `2 - h`.
pub fn graph_dimension(h: f64) -> f64 {
    2.0 - h
}

/// Fractal dimension of an fBm surface with Hurst exponent `h`: `3 - h`.
pub fn surface_dimension(h: f64) -> f64 {
    3.0 - h
}

/// Similarity dimension of a set made of `pieces` copies of itself, each scaled by `ratio`:
/// `D = log N / log(1/r)` (the paper's section 4.1).
///
/// ```
/// let d = texfrac_fractal::similarity_dimension(2, 1.0 / 3.0); // Cantor set
/// assert!((d - 2f64.ln() / 3f64.ln()).abs() < 1e-15);
/// ```
///
/// # Panics
/// When `pieces` is 0 or `ratio` is not in `(0, 1)`.
pub fn similarity_dimension(pieces: u32, ratio: f64) -> f64 {
    assert!(pieces > 0 && ratio > 0.0 && ratio < 1.0);
    f64::from(pieces).ln() / (1.0 / ratio).ln()
}

/// Similarity dimension for pieces of unequal ratios: the `D` with `sum r_s^D = 1`, found
/// by bisection (the sum falls strictly as `D` grows).
///
/// # Panics
/// When `ratios` is empty or a ratio is not in `(0, 1)`.
pub fn similarity_dimension_of(ratios: &[f64]) -> f64 {
    assert!(!ratios.is_empty() && ratios.iter().all(|&r| r > 0.0 && r < 1.0));
    let f = |d: f64| ratios.iter().map(|r| r.powf(d)).sum::<f64>() - 1.0;
    let (mut lo, mut hi) = (0.0, 1.0);
    while f(hi) > 0.0 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The result of box counting.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxCount {
    /// Box sides in pixels.
    pub sizes: Vec<usize>,
    /// Boxes holding at least one set pixel, per size.
    pub counts: Vec<usize>,
    /// Slope of `log count` against `log (1 / size)`.
    pub dimension: f64,
}

/// Box-counting dimension of a rasterised set: `mask[y * width + x]` marks the set's
/// pixels. Boxes of side 1, 2, 4, ... up to a quarter of the smaller side are laid on the
/// grid from the origin; see [`box_counting_sizes`].
///
/// # Panics
/// When `width` does not divide the mask's length or the raster is smaller than 8 x 8.
pub fn box_counting(mask: &[bool], width: usize) -> BoxCount {
    assert!(width > 0 && mask.len().is_multiple_of(width));
    let height = mask.len() / width;
    assert!(
        width >= 8 && height >= 8,
        "raster too small for box counting"
    );
    let sizes: Vec<usize> = (0..)
        .map(|k| 1usize << k)
        .take_while(|&s| s <= width.min(height) / 4)
        .collect();
    box_counting_sizes(mask, width, &sizes)
}

/// Box counting with the box sides given (in pixels): the dimension is the least-squares
/// slope of `log N(s)` against `log (1/s)`, `N(s)` the number of boxes of side `s`, laid
/// from the origin, that hold at least one set pixel. A set built on a grid of ratio 1/3
/// is counted exactly with sides that are powers of 3.
///
/// # Panics
/// When `width` does not divide the mask's length, a side is 0, or fewer than two
/// distinct sides are given.
pub fn box_counting_sizes(mask: &[bool], width: usize, sizes: &[usize]) -> BoxCount {
    assert!(width > 0 && mask.len().is_multiple_of(width) && sizes.iter().all(|&s| s > 0));
    let height = mask.len() / width;
    let counts: Vec<usize> = sizes
        .iter()
        .map(|&s| {
            let bw = width.div_ceil(s);
            let mut hit = vec![false; bw * height.div_ceil(s)];
            for y in 0..height {
                for x in 0..width {
                    if mask[y * width + x] {
                        hit[(y / s) * bw + x / s] = true;
                    }
                }
            }
            hit.iter().filter(|&&b| b).count()
        })
        .collect();
    let pts: Vec<(f64, f64)> = sizes
        .iter()
        .zip(&counts)
        .map(|(&s, &c)| (-(s as f64).ln(), (c.max(1) as f64).ln()))
        .collect();
    BoxCount {
        sizes: sizes.to_vec(),
        counts,
        dimension: slope(&pts),
    }
}

/// Least-squares slope through `pts`.
fn slope(pts: &[(f64, f64)]) -> f64 {
    assert!(pts.len() >= 2, "a fit needs two points");
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    assert!(sxx > 0.0, "a fit needs two distinct lags");
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn increments_of_a_line() {
        let x: Vec<f64> = (0..10).map(|i| 3.0 * i as f64).collect();
        assert_eq!(mean_squared_increment(&x, 2), 36.0);
        assert_eq!(mean_absolute_increment(&x, 3), 9.0);
        // A straight line is "h = 1".
        assert!((hurst_variogram(&x) - 1.0).abs() < 1e-12);
        assert!((hurst_fit(&x, &[1, 2, 4], Moment::Madogram) - 1.0).abs() < 1e-12);
        assert_eq!(graph_dimension(0.3), 1.7);
        assert_eq!(surface_dimension(0.25), 2.75);
    }

    #[test]
    fn unequal_ratios() {
        let d = similarity_dimension_of(&[1.0 / 3.0, 1.0 / 3.0]);
        assert!((d - similarity_dimension(2, 1.0 / 3.0)).abs() < 1e-12);
        // A segment cut into pieces of 1/2 and 1/2 is a line.
        assert!((similarity_dimension_of(&[0.5, 0.5]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn box_counting_of_plain_sets() {
        let w = 256;
        let full = vec![true; w * w];
        assert!((box_counting(&full, w).dimension - 2.0).abs() < 1e-12);
        let mut line = vec![false; w * w];
        for x in 0..w {
            line[100 * w + x] = true;
        }
        assert!((box_counting(&line, w).dimension - 1.0).abs() < 1e-12);
    }
}
