//! Terrain generation and 1-D fBm rates at several sizes, with their growth exponents
//! (slope of log time against log work).

use texfrac_fractal::{Schedule, Terrain, TerrainParams, midpoint_1d};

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

/// Midpoint 1-D fBm at 2^14 to 2^20 + 1 samples: samples a second and the exponent.
pub fn fbm_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    let mut pts = Vec::new();
    for levels in [14u32, 16, 18, 20] {
        let t = best_of(3, || {
            timed(|| drop(midpoint_1d(levels, 0.7, 1.0, Schedule::Exact, 1).unwrap()))
        });
        let n = (1u64 << levels) as f64 + 1.0;
        pts.push((n, t));
        let what = format!("midpoint 1-D, 2^{levels} + 1 samples");
        rows.push(Row::new("fBm", what, n / t / 1e6, f64::NAN, "M samples/s"));
    }
    let k = slope(&pts);
    let what = "growth exponent, time against samples";
    rows.push(Row::new("fBm", what, k, 1.0, "").reported("(reported)"));
    rows
}
