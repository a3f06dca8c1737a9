//! Terrain generation and fBm rates at several sizes, with their growth exponents
//! (slope of log time against log work).

use texfrac_fractal::{
    Schedule, Terrain, TerrainParams, exact_fbm_1d, midpoint_1d, midpoint_2d, spectral_2d,
};

use crate::limits;
use crate::row::{Row, best_of, linear, slope, timed};

/// Terrain levels 8 to 12: triangles a second, bytes a vertex, the growth exponent.
pub fn terrain_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    let mut pts = Vec::new();
    for levels in 8..=12u32 {
        let p = TerrainParams::reference(levels);
        let mut tris = 0usize;
        let mut bytes = 0.0;
        let t = best_of(3, || {
            timed(|| {
                let m = Terrain::generate(&p).unwrap().mesh(1.0);
                tris = m.triangles.len();
                bytes = m.heap_bytes() as f64 / m.positions.len() as f64;
            })
        });
        pts.push((tris as f64, t));
        let what = format!("level {levels}: {tris} triangles, {bytes:.1} bytes a vertex");
        let row = Row::new(
            "terrain",
            what,
            tris as f64 / t / 1e6,
            f64::NAN,
            "M triangles/s",
        );
        rows.push(if levels == 12 {
            row.target("< 2 s, < 64 bytes a vertex", t < 2.0 && bytes < 64.0)
                .limits(limits::TERRAIN)
        } else {
            row
        });
    }
    let what = "growth exponent, time against triangles (levels 8 to 12)";
    rows.push(linear("terrain", what.into(), slope(&pts)).limits(limits::GROWTH));
    rows
}

/// The fBm generators at several sizes each: samples a second, and each one's growth
/// exponent (about 1 for the midpoint methods, a little over for the FFT-based ones).
pub fn fbm_rows() -> Vec<Row> {
    type Generator = fn(u32) -> Vec<f64>;
    let series: [(&str, &[u32], Generator); 4] = [
        ("midpoint 1-D", &[14, 16, 18, 20], |l| {
            midpoint_1d(l, 0.7, 1.0, Schedule::Exact, 1).unwrap()
        }),
        ("exact 1-D", &[14, 16, 18, 20], |l| {
            exact_fbm_1d(l, 0.7, 1.0, 1).unwrap()
        }),
        ("midpoint 2-D", &[7, 9, 11], |l| {
            midpoint_2d(l, 0.7, 1.0, Schedule::Exact, 1).unwrap()
        }),
        ("spectral 2-D", &[7, 9, 11], |l| {
            spectral_2d(l, 0.7, 1.0, 1).unwrap()
        }),
    ];
    let mut rows = Vec::new();
    for (name, levels, generate) in series {
        let mut pts = Vec::new();
        for &l in levels {
            let mut n = 0usize;
            let t = best_of(3, || timed(|| n = generate(l).len()));
            pts.push((n as f64, t));
            let what = format!("{name}, level {l}: {n} samples");
            let rate = n as f64 / t / 1e6;
            rows.push(Row::new("fBm", what, rate, f64::NAN, "M samples/s"));
        }
        let what = format!("{name}: growth exponent, time against samples");
        rows.push(Row::new("fBm", what, slope(&pts), 1.0, "").reported("(reported)"));
    }
    rows
}
