//! Terrain generation time and memory against size, with the fitted growth exponent:
//! `cargo run --release -p texfrac-fractal --example terrain_scaling [MAX_LEVEL]`.
//!
//! For each level it prints the best of three wall times for heights plus mesh, the
//! triangle rate, the mesh's bytes a vertex (buffers) and, for the largest level, the
//! process's peak resident memory a vertex (`VmHWM`, which includes the height grid that
//! is freed once the mesh is built). The exponent is the least-squares slope of log time
//! against log triangles.

use std::time::Instant;
use texfrac_fractal::{Terrain, TerrainParams};

fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn main() {
    let max: u32 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("MAX_LEVEL must be an integer"))
        .unwrap_or(12);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("threads available: {threads}");
    println!("level  triangles    vertices   best s   Mtri/s  mesh B/vertex");
    let mut pts = Vec::new();
    for levels in (max.saturating_sub(4).max(1))..=max {
        let p = TerrainParams::reference(levels);
        let mut best = f64::INFINITY;
        let mut bytes = 0.0;
        let mut counts = (0, 0);
        for _ in 0..3 {
            let t0 = Instant::now();
            let mesh = Terrain::generate(&p).unwrap().mesh(1.0);
            best = best.min(t0.elapsed().as_secs_f64());
            counts = (mesh.triangles.len(), mesh.positions.len());
            bytes = mesh.heap_bytes() as f64 / counts.1 as f64;
        }
        println!(
            "{levels:>5} {:>10} {:>11} {best:>8.3} {:>8.1} {bytes:>14.1}",
            counts.0,
            counts.1,
            counts.0 as f64 / best / 1e6
        );
        pts.push(((counts.0 as f64).ln(), best.ln(), counts.1));
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("growth exponent (time ~ triangles^k): k = {slope:.3}");
    if let (Some(peak), Some(last)) = (peak_rss_bytes(), pts.last()) {
        println!(
            "peak resident memory: {:.1} MiB = {:.1} bytes a vertex of the largest terrain",
            peak as f64 / (1 << 20) as f64,
            peak as f64 / last.2 as f64
        );
    }
}
