//! Exact fBm by circulant embedding, and 2-D fBm by spectral synthesis.

use rayon::prelude::*;
// The scalar planner, not rustfft's `FftPlanner`: that one picks AVX, SSE or scalar
// algorithms by the processor it runs on, and they round differently, so the same seed
// would give other bits on another machine. (The scalar transforms are about 1.2 times as
// slow at 2^20 points; leaving out the SIMD ones also cuts this crate's compile time
// tenfold.)
use rustfft::FftPlannerScalar as FftPlanner;
use rustfft::num_complex::Complex64;

use crate::schedule::{Gaussians, check_common, check_levels};
use crate::{FractalError, MAX_GRID_LEVELS, MAX_TRACE_LEVELS};

/// Autocovariance of unit fractional Gaussian noise (the increments of fBm over unit
/// steps) at lag `k`: `gamma(k) = 1/2 (|k+1|^2h - 2|k|^2h + |k-1|^2h)`.
pub fn fgn_autocovariance(h: f64, k: f64) -> f64 {
    let p = 2.0 * h;
    0.5 * ((k + 1.0).abs().powf(p) - 2.0 * k.abs().powf(p) + (k - 1.0).abs().powf(p))
}

/// `2^levels + 1` samples of exact fBm on `u = k / 2^levels`: `X(0) = 0` and the
/// increments are fractional Gaussian noise with exactly the covariance of fBm, so
/// `E[(X(u + s) - X(u))^2] = sigma^2 |s|^(2h)` at every lag the grid holds.
///
/// Method (Davies and Harte 1987; Wood and Chan 1994): the `n = 2^levels` noise
/// covariances `gamma(0..=n)` are embedded in a circulant matrix of size `2n`, whose
/// eigenvalues are the FFT of its first row (they are non-negative for every `0 < h < 1`
/// in practice; a negative one is reported as [`FractalError::Embedding`]); the real part
/// of the FFT of `sqrt(eigenvalue / 2n)` times complex Gaussians (one PCG64 stream seeded
/// by `seed`) is noise with exactly that covariance. The noise is scaled by
/// `sigma n^-h` and summed. This is the oracle that estimators are validated on. Memory:
/// about `96 n` bytes at the peak (1.5 GiB at the cap of 24 levels; see
/// [`MAX_TRACE_LEVELS`]).
///
/// ```
/// let x = texfrac_fractal::exact_fbm_1d(12, 0.3, 1.0, 7).unwrap();
/// assert_eq!((x.len(), x[0]), (4097, 0.0));
/// ```
pub fn exact_fbm_1d(levels: u32, h: f64, sigma: f64, seed: u64) -> Result<Vec<f64>, FractalError> {
    check_common(h, sigma)?;
    check_levels(levels, MAX_TRACE_LEVELS)?;
    let n = 1usize << levels;
    let m = 2 * n;
    let mut row: Vec<Complex64> = (0..m)
        .map(|j| {
            let k = if j <= n { j } else { m - j };
            Complex64::new(fgn_autocovariance(h, k as f64), 0.0)
        })
        .collect();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(m);
    let mut scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    fft.process_with_scratch(&mut row, &mut scratch);
    let largest = row.iter().map(|c| c.re).fold(0.0, f64::max);
    // The eigenvalues become the weighted Gaussians in place, and both transforms share
    // one scratch buffer: two buffers of `2n` complex values, the least this method needs.
    let mut g = Gaussians::new(seed);
    for c in row.iter_mut() {
        let lambda = c.re;
        // Rounding leaves eigenvalues that are zero in exact arithmetic at about 1e-16 of
        // the largest, of either sign; anything more negative is a real failure.
        if lambda < -1e-9 * largest {
            return Err(FractalError::Embedding(lambda));
        }
        let a = (lambda.max(0.0) / m as f64).sqrt();
        let (re, im) = (g.next(), g.next());
        *c = Complex64::new(a * re, a * im);
    }
    fft.process_with_scratch(&mut row, &mut scratch);
    drop(scratch);
    let w = row;
    let scale = sigma * (n as f64).powf(-h);
    let mut x = Vec::with_capacity(n + 1);
    let mut acc = 0.0;
    x.push(0.0);
    for c in &w[..n] {
        acc += scale * c.re;
        x.push(acc);
    }
    Ok(x)
}

/// A `(2^levels + 1) x (2^levels + 1)` grid of 2-D fBm-like heights by spectral synthesis,
/// row-major like [`midpoint_2d`](crate::midpoint_2d), without the creases of midpoint
/// displacement.
///
/// Each frequency `k` (integer pairs on the `2^levels` torus, signed) gets a complex
/// Gaussian amplitude of magnitude `|k|^-(h+1)` (spectral density `|k|^-(2h+2)`, that of an
/// fBm surface with Hurst exponent `h`); the zero frequency gets none. The real part of
/// the inverse FFT is scaled so that every point has variance `sigma^2`. The field is
/// periodic: the last row and column repeat the first. Draws come from one PCG64 stream
/// seeded by `seed`, in row-major frequency order.
///
/// The field is band-limited at the grid's Nyquist frequency, so at the finest lags it is
/// smoother than fBm: on 513 x 513 grids (4 seeds) the variogram estimate of `h` from lags
/// 1 and 2 is 0.505 / 0.649 / 0.805 for `h` = 0.25 / 0.5 / 0.75, and from lags 8 and 16
/// ([`hurst_grid_at`](crate::hurst_grid_at)) 0.300 / 0.508 / 0.718.
pub fn spectral_2d(levels: u32, h: f64, sigma: f64, seed: u64) -> Result<Vec<f64>, FractalError> {
    check_common(h, sigma)?;
    check_levels(levels, MAX_GRID_LEVELS)?;
    let n = 1usize << levels;
    let mut g = Gaussians::new(seed);
    let signed = |k: usize| {
        if k <= n / 2 {
            k as f64
        } else {
            k as f64 - n as f64
        }
    };
    let mut total = 0.0;
    let mut c = vec![Complex64::new(0.0, 0.0); n * n];
    for ky in 0..n {
        for kx in 0..n {
            let (re, im) = (g.next(), g.next());
            if kx == 0 && ky == 0 {
                continue;
            }
            let k2 = signed(kx).powi(2) + signed(ky).powi(2);
            let a = k2.powf(-0.5 * (h + 1.0));
            total += a * a;
            c[ky * n + kx] = Complex64::new(a * re, a * im);
        }
    }
    let fft = FftPlanner::<f64>::new().plan_fft_inverse(n);
    c.par_chunks_mut(n).for_each(|r| fft.process(r));
    // Columns: transpose, transform rows, transpose back.
    let mut t = vec![Complex64::new(0.0, 0.0); n * n];
    for y in 0..n {
        for x in 0..n {
            t[x * n + y] = c[y * n + x];
        }
    }
    t.par_chunks_mut(n).for_each(|r| fft.process(r));
    // Re of a sum of independent complex Gaussians a_k (re + i im) e^{...} has variance
    // sum a_k^2 (each term contributes a_k^2 (cos^2 + sin^2)).
    let scale = sigma / total.sqrt();
    let w = n + 1;
    let mut z = vec![0.0; w * w];
    for j in 0..=n {
        for i in 0..=n {
            z[j * w + i] = scale * t[(i % n) * n + (j % n)].re;
        }
    }
    Ok(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn autocovariance_is_that_of_fbm_increments() {
        // gamma(0) = 1; at h = 1/2 the noise is white.
        assert!((fgn_autocovariance(0.3, 0.0) - 1.0).abs() < 1e-15);
        assert!(fgn_autocovariance(0.5, 3.0).abs() < 1e-15);
        // Sum of gamma(i - j) over a block of s steps = s^2h (the variance of X(s)).
        let h = 0.7;
        let s = 9;
        let mut v = 0.0;
        for i in 0..s {
            for j in 0..s {
                v += fgn_autocovariance(h, i as f64 - j as f64);
            }
        }
        assert!((v - (s as f64).powf(2.0 * h)).abs() < 1e-9);
    }

    #[test]
    fn deterministic_and_checked() {
        let a = exact_fbm_1d(8, 0.4, 2.0, 1).unwrap();
        assert_eq!(a, exact_fbm_1d(8, 0.4, 2.0, 1).unwrap());
        assert_ne!(a, exact_fbm_1d(8, 0.4, 2.0, 2).unwrap());
        assert!(exact_fbm_1d(8, 0.0, 1.0, 1).is_err());
        assert!(exact_fbm_1d(8, 0.5, f64::NAN, 1).is_err());
        assert!(exact_fbm_1d(25, 0.5, 1.0, 1).is_err());
        let z = spectral_2d(5, 0.6, 1.0, 4).unwrap();
        assert_eq!(z.len(), 33 * 33);
        assert_eq!(z[0], z[32]); // periodic
        assert_eq!(z[0], z[32 * 33]);
        assert_eq!(z, spectral_2d(5, 0.6, 1.0, 4).unwrap());
    }

    /// FNV-1a over the values' bits.
    fn fingerprint(values: &[f64]) -> u64 {
        values.iter().fold(0xcbf2_9ce4_8422_2325, |h, v| {
            v.to_bits()
                .to_le_bytes()
                .iter()
                .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3))
        })
    }

    /// The bits recorded when the transforms were made processor-independent: a planner
    /// that chose its algorithms by the processor's features (or any other change to the
    /// arithmetic) changes them.
    #[test]
    fn same_bits_on_every_processor() {
        let x = exact_fbm_1d(10, 0.4, 1.0, 1).unwrap();
        let z = spectral_2d(5, 0.6, 1.0, 4).unwrap();
        assert_eq!(
            (fingerprint(&x), fingerprint(&z)),
            (EXACT_BITS, SPECTRAL_BITS)
        );
    }

    const EXACT_BITS: u64 = 8406297531473157896;
    const SPECTRAL_BITS: u64 = 16674176299569212482;

    #[test]
    fn embedding_is_valid_across_h() {
        for h in [0.05, 0.2, 0.5, 0.8, 0.95] {
            let x = exact_fbm_1d(10, h, 1.0, 3).unwrap();
            assert!(x.iter().all(|v| v.is_finite()), "h = {h}");
        }
    }
}
