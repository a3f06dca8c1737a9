//! Fractals of iterated algebraic functions: escape-time Mandelbrot and Julia sets.

use rayon::prelude::*;

/// Radius past which an orbit counts as escaped; large, so the smooth count is smooth.
const BAILOUT: f64 = 256.0;

/// Which family of `z -> z^2 + c` is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EscapeSet {
    /// The Mandelbrot set: `c` is the pixel, `z_0 = 0`.
    Mandelbrot,
    /// The Julia set of `c = (re, im)`: `z_0` is the pixel.
    Julia(f64, f64),
}

/// The smooth escape time of the orbit of `z -> z^2 + c` from `z0`: `None` if it stays
/// within the bail-out radius for `max_iter` steps (the point is taken to be in the set),
/// else `n + 1 - log2(ln |z_n|)`, which is continuous across the bands of the integer
/// count `n` (the renormalised count of Linas Vepstas and others).
pub fn smooth_escape(z0: (f64, f64), c: (f64, f64), max_iter: u32) -> Option<f64> {
    let (mut x, mut y) = z0;
    for n in 0..max_iter {
        let (x2, y2) = (x * x, y * y);
        if x2 + y2 > BAILOUT * BAILOUT {
            let log_zn = 0.5 * (x2 + y2).ln();
            return Some(f64::from(n) + 1.0 - log_zn.log2());
        }
        y = 2.0 * x * y + c.1;
        x = x2 - y2 + c.0;
    }
    None
}

/// Smooth escape times of a `width x height` view (row 0 at the top) centred on `center`
/// with `span` the width of the view in the complex plane, in parallel.
pub fn escape_image(
    set: EscapeSet,
    width: usize,
    height: usize,
    center: (f64, f64),
    span: f64,
    max_iter: u32,
) -> Vec<Option<f64>> {
    let px = span / width as f64;
    (0..width * height)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % width, k / width);
            let p = (
                center.0 + (i as f64 + 0.5 - 0.5 * width as f64) * px,
                center.1 - (j as f64 + 0.5 - 0.5 * height as f64) * px,
            );
            match set {
                EscapeSet::Mandelbrot => smooth_escape((0.0, 0.0), p, max_iter),
                EscapeSet::Julia(a, b) => smooth_escape(p, (a, b), max_iter),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_and_outside() {
        // The main cardioid and the period-2 bulb are inside; 1 + i escapes at once.
        assert_eq!(smooth_escape((0.0, 0.0), (-0.1, 0.1), 500), None);
        assert_eq!(smooth_escape((0.0, 0.0), (-1.0, 0.0), 500), None);
        let far = smooth_escape((0.0, 0.0), (1.0, 1.0), 500).unwrap();
        assert!(far < 5.0);
        // The count is continuous: nearby points outside differ little.
        let a = smooth_escape((0.0, 0.0), (0.4, 0.3), 1000).unwrap();
        let b = smooth_escape((0.0, 0.0), (0.4 + 1e-7, 0.3), 1000).unwrap();
        assert!((a - b).abs() < 1e-2, "{a} {b}");
        // Julia set of c = 0 is the unit circle: inside stays, outside escapes.
        assert_eq!(smooth_escape((0.5, 0.5), (0.0, 0.0), 200), None);
        assert!(smooth_escape((1.1, 0.0), (0.0, 0.0), 200).is_some());
        let img = escape_image(EscapeSet::Mandelbrot, 8, 6, (-0.5, 0.0), 3.0, 100);
        assert_eq!(img.len(), 48);
    }
}
