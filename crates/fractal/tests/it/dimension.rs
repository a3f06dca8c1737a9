//! Fractal dimension: similarity dimension of classic sets and box counting of their
//! rasters, and D = 2 - h for fBm graphs.

use texfrac_fractal::{
    box_counting, box_counting_sizes, exact_fbm_1d, graph_dimension, similarity_dimension,
    similarity_dimension_of,
};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() < tol
}

#[test]
fn similarity_dimensions_of_classic_sets() {
    // Cantor set: 2 pieces of 1/3; Koch curve: 4 of 1/3; Sierpinski triangle: 3 of 1/2;
    // a square cut into 9: 2; a line: 1.
    assert!(close(
        similarity_dimension(2, 1.0 / 3.0),
        0.630_929_753_571_457_4,
        1e-15
    ));
    assert!(close(
        similarity_dimension(4, 1.0 / 3.0),
        1.261_859_507_142_914_9,
        1e-15
    ));
    assert!(close(
        similarity_dimension(3, 0.5),
        1.584_962_500_721_156_2,
        1e-15
    ));
    assert!(close(similarity_dimension(9, 1.0 / 3.0), 2.0, 1e-15));
    assert!(close(similarity_dimension(5, 0.2), 1.0, 1e-15));
    // A Cantor set keeping 1/4 and 1/2 solves (1/4)^D + (1/2)^D = 1: (1/2)^D = golden - 1.
    let golden = 0.5 * (1.0 + 5f64.sqrt());
    let d = similarity_dimension_of(&[0.25, 0.5]);
    assert!(close(d, -(golden - 1.0).ln() / 2f64.ln(), 1e-12), "{d}");
}

/// Sierpinski's triangle as Pascal's triangle mod 2: pixel (x, y) is set when x & y == 0.
/// At dyadic box sizes the counts are exactly powers of 3, so box counting gives
/// log 3 / log 2 to rounding.
#[test]
fn box_counting_sierpinski() {
    let w = 1024;
    let mask: Vec<bool> = (0..w * w).map(|k| (k % w) & (k / w) == 0).collect();
    let b = box_counting(&mask, w);
    for (s, c) in b.sizes.iter().zip(&b.counts) {
        assert_eq!(*c, 3usize.pow((w / s).trailing_zeros()));
    }
    assert!(close(b.dimension, similarity_dimension(3, 0.5), 1e-12));
}

/// Cantor dust (the Cantor set squared, dimension 2 log 2 / log 3 = 1.262) on a 3^7 raster.
/// With boxes of side 3^k the counts are exactly 4^(7-k) and the estimate is exact. With
/// dyadic boxes (the default) the estimate is 1.13: at level 7 the set is isolated pixels,
/// so boxes of side 1 and 2 count nearly the same pixels and flatten the fit; that is the
/// raster's resolution, not the estimator, so the dyadic figure is only printed.
#[test]
fn box_counting_cantor_dust() {
    let w = 3usize.pow(7);
    let cantor = |mut v: usize| {
        for _ in 0..7 {
            if v % 3 == 1 {
                return false;
            }
            v /= 3;
        }
        true
    };
    let mask: Vec<bool> = (0..w * w).map(|k| cantor(k % w) && cantor(k / w)).collect();
    let exact = 2.0 * similarity_dimension(2, 1.0 / 3.0);
    let sizes: Vec<usize> = (0..6).map(|k| 3usize.pow(k)).collect();
    let b = box_counting_sizes(&mask, w, &sizes);
    for (k, c) in b.counts.iter().enumerate() {
        assert_eq!(*c, 4usize.pow(7 - k as u32));
    }
    assert!(close(b.dimension, exact, 1e-12));
    println!(
        "Cantor dust: dyadic boxes {:.4}, exact {exact:.4}",
        box_counting(&mask, w).dimension
    );
}

/// The Koch curve drawn at level 7 into a 2048-pixel raster: box counting within 0.05 of
/// log 4 / log 3.
#[test]
fn box_counting_koch() {
    let mut pts = vec![(0.0f64, 0.0f64), (1.0, 0.0)];
    for _ in 0..7 {
        let mut next = Vec::with_capacity(pts.len() * 4);
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let d = ((b.0 - a.0) / 3.0, (b.1 - a.1) / 3.0);
            let p1 = (a.0 + d.0, a.1 + d.1);
            let p3 = (a.0 + 2.0 * d.0, a.1 + 2.0 * d.1);
            let (c, s) = (0.5, 3f64.sqrt() / 2.0);
            let p2 = (p1.0 + c * d.0 - s * d.1, p1.1 + s * d.0 + c * d.1);
            next.extend([a, p1, p2, p3]);
        }
        next.push(*pts.last().unwrap());
        pts = next;
    }
    let w = 2048;
    let mut mask = vec![false; w * w];
    for seg in pts.windows(2) {
        for k in 0..=8 {
            let t = f64::from(k) / 8.0;
            let x = seg[0].0 + t * (seg[1].0 - seg[0].0);
            let y = seg[0].1 + t * (seg[1].1 - seg[0].1);
            let (px, py) = ((x * (w - 1) as f64) as usize, (y * (w - 1) as f64) as usize);
            mask[py.min(w - 1) * w + px.min(w - 1)] = true;
        }
    }
    let b = box_counting(&mask, w);
    println!("Koch: box counting {:.4}", b.dimension);
    assert!(close(b.dimension, similarity_dimension(4, 1.0 / 3.0), 0.05));
}

/// The graph of exact fBm (4097 samples) drawn on a 1024 x 1024 raster, each column filled
/// between its samples' extremes. Box counting of such a graph is biased low: measured
/// 1.562 / 1.402 / 1.272 for h = 0.3 / 0.5 / 0.7 against 2 - h = 1.7 / 1.5 / 1.3 (seed 5).
/// The local slopes show why: between the smallest boxes a box spans only a few samples,
/// whose range grows more slowly than s^h, and at the largest a box's column range is
/// near its side, where N(s) ~ (W/s)(R(s)/s + 1) loses the graph's scaling. Finer
/// sampling (2^14 samples on the same raster) moves the estimates up by 0.01 to 0.05. So
/// this asserts what box counting does give here, an estimate inside the graph's range
/// (1, 2) that falls as h grows, with the bias below 0.16, and the variogram estimator is
/// the one to use for fBm.
#[test]
fn box_counting_fbm_graph() {
    let mut last = 2.0;
    for h in [0.3, 0.5, 0.7] {
        let x = exact_fbm_1d(12, h, 1.0, 5).unwrap();
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let w = 1024;
        let mut mask = vec![false; w * w];
        let row = |v: f64| (((v - lo) / (hi - lo)) * (w - 1) as f64).round() as usize;
        for col in 0..w {
            let (a, b) = (col * 4, (col * 4 + 4).min(x.len() - 1));
            let (mut r0, mut r1) = (usize::MAX, 0);
            for v in &x[a..=b] {
                r0 = r0.min(row(*v));
                r1 = r1.max(row(*v));
            }
            for r in r0..=r1 {
                mask[r * w + col] = true;
            }
        }
        let b = box_counting(&mask, w);
        println!(
            "fBm graph h = {h}: box counting {:.4}, 2 - h = {}",
            b.dimension,
            graph_dimension(h)
        );
        assert!(b.dimension > 1.0 && b.dimension < 2.0);
        assert!(
            b.dimension < last,
            "box-counting dimension must fall as h grows"
        );
        assert!(graph_dimension(h) - b.dimension < 0.16);
        assert!(b.dimension < graph_dimension(h) + 0.02);
        last = b.dimension;
    }
}
