//! Tile-set rows: `texfrac terrain --tile 1024` at levels 12, 14 and 16 (png16, level 16
//! written to `target/bench/` and deleted), each run as its own process so its peak
//! resident memory is its own: vertices a second against the in-core level-12 terrain
//! measured in this run, peak memory (whole and a vertex) and the growth exponent of time
//! against vertices; and `texfrac terrain check` on five 1024-cell tiles of each mesh
//! format, OBJ and PLY (read as streams) against glb (read whole) in the same run, with
//! each check's peak resident memory. `tools/bench tiles` runs these rows alone.

use std::path::Path;
use std::process::Command;

use crate::limits;
use crate::row::{Row, best_of, linear, slope, timed};

/// What one `texfrac terrain --tile` run printed: vertices, M vertices/s, peak MiB.
fn tile_run(texfrac: &Path, dir: &Path, levels: u32) -> (u64, f64, f64) {
    let out = dir.join(format!("tiles-L{levels}"));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(texfrac)
        .args([
            "terrain", "--h", "0.8", "--sigma", "0.3", "--seed", "1", "--tile", "1024",
        ])
        .args([
            "--levels",
            &levels.to_string(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("texfrac runs");
    let text = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{text}");
    std::fs::remove_dir_all(&out).expect("the tile set is removed");
    let number_before = |unit: &str| -> f64 {
        let at = text
            .find(unit)
            .unwrap_or_else(|| panic!("no `{unit}` in {text}"));
        let head = text[..at].trim_end();
        let start = head.rfind([' ', ',']).map_or(0, |k| k + 1);
        head[start..]
            .parse()
            .unwrap_or_else(|_| panic!("no number before `{unit}` in {text}"))
    };
    (
        number_before(" vertices at") as u64,
        number_before("M vertices/s"),
        number_before("MiB"),
    )
}

/// Writes five 1024-cell level-11 tiles of `format` into `dir`, for the check rows.
fn write_check_set(texfrac: &Path, dir: &Path, format: &str) -> std::path::PathBuf {
    let out = dir.join(format!("check-{format}"));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(texfrac)
        .args(["terrain", "--h", "0.8", "--sigma", "0.3", "--seed", "1"])
        .args([
            "--levels", "11", "--tile", "1024", "--extent", "0", "0", "5120", "1024",
        ])
        .args(["--format", format, "--out", out.to_str().unwrap()])
        .output()
        .expect("texfrac runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// One `texfrac terrain check` of `set` in its own process: wall seconds and the peak
/// resident MiB it printed.
fn check_run(texfrac: &Path, set: &Path) -> (f64, f64) {
    let mut o = None;
    let wall = timed(|| {
        o = Some(
            Command::new(texfrac)
                .args(["terrain", "check", set.to_str().unwrap()])
                .output()
                .expect("texfrac runs"),
        )
    });
    let o = o.expect("the check ran");
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let peak = text
        .split("peak resident ")
        .nth(1)
        .and_then(|t| t.split(" MiB").next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no peak resident MiB in {text}"));
    (wall, peak)
}

/// `terrain check` of five 1024-cell OBJ and PLY tiles against the same tiles as glb,
/// best of three each: the streaming readers' time and memory.
pub fn check_rows(texfrac: &Path, dir: &Path) -> Vec<Row> {
    let mut runs = Vec::new();
    for format in ["glb", "obj", "ply"] {
        let set = write_check_set(texfrac, dir, format);
        let mut peak = 0.0f64;
        let secs = best_of(3, || {
            let (wall, mib) = check_run(texfrac, &set);
            peak = peak.max(mib);
            wall
        });
        std::fs::remove_dir_all(&set).expect("the tile set is removed");
        eprintln!("bench: terrain check of {format} tiles done ({secs:.2} s, {peak:.0} MiB)");
        runs.push((format, secs, peak));
    }
    let (_, glb_secs, glb_peak) = runs[0];
    runs[1..]
        .iter()
        .map(|&(format, secs, peak)| {
            let what = format!(
                "terrain check, five 1024-cell {format} tiles: s ({peak:.0} MiB peak) vs glb ({glb_peak:.0} MiB)"
            );
            let met = secs <= 3.0 * glb_secs && peak <= 256.0;
            Row::new("tiles", what, secs, glb_secs, "s")
                .target("<= 3x glb, <= 256 MiB", met)
                .limits(limits::TILES_CHECK)
        })
        .collect()
}

pub fn rows(texfrac: &Path, dir: &Path) -> Vec<Row> {
    // The peer: the in-core level-12 terrain and its mesh, in this process.
    let p = texfrac_fractal::TerrainParams::reference(12);
    let mut per_vertex = 0.0;
    let mut vertices = 0.0;
    let t = best_of(3, || {
        timed(|| {
            let m = texfrac_fractal::Terrain::generate(&p).unwrap().mesh(1.0);
            vertices = m.positions.len() as f64;
            per_vertex = (m.heap_bytes() + 8 * m.positions.len()) as f64 / vertices;
        })
    });
    let in_core_rate = vertices / t / 1e6;
    let mut rows = Vec::new();
    let mut pts = Vec::new();
    for levels in [12u32, 14, 16] {
        let mut run = (0, 0.0, 0.0);
        let wall = timed(|| run = tile_run(texfrac, dir, levels));
        let (n, rate, peak_mib) = run;
        eprintln!("bench: tiles at level {levels} done ({wall:.1} s)");
        pts.push((n as f64, wall));
        let what = format!("level {levels}, 1024-cell png16 tiles: {n} vertices vs in-core L12");
        let row = Row::new("tiles", what, rate, in_core_rate, "M vertices/s");
        rows.push(if levels == 16 {
            row.target(">= 40 M vertices/s", rate >= 40.0)
                .limits(limits::TILES)
        } else {
            row
        });
        let bytes = peak_mib * (1u64 << 20) as f64 / n as f64;
        let what = format!(
            "level {levels}: peak resident MiB ({bytes:.3} B a vertex) vs in-core L12 B a vertex"
        );
        let target = if levels == 16 {
            "< 1024 MiB, < 64 B a vertex"
        } else {
            "< 64 B a vertex"
        };
        let met = bytes < 64.0 && (levels != 16 || peak_mib < 1024.0);
        rows.push(
            Row::new("tiles", what, peak_mib, per_vertex, "MiB")
                .ratio(bytes / per_vertex)
                .target(target, met)
                .limits(limits::TILES),
        );
    }
    rows.push(
        linear(
            "tiles",
            "growth exponent, wall time against vertices (levels 12, 14, 16)".into(),
            slope(&pts),
        )
        .limits(limits::GROWTH),
    );
    rows.extend(check_rows(texfrac, dir));
    rows
}
