//! The rows against Embree 4 (`tools/bench rays`): the measurements of `throughput.rs`
//! as rows of the table.

use crate::limits;
use crate::row::Row;
use crate::throughput::{self, Throughput};

/// What limits a throughput row when it misses (see [`crate::limits`]).
fn limits_of(t: &Throughput) -> &'static str {
    let packets = t.query.ends_with("coherent");
    match (t.scene.starts_with("terrain"), t.rays) {
        (true, "random") => limits::TERRAIN_RANDOM,
        (true, _) if packets => limits::TERRAIN_PACKETS,
        (true, _) => limits::TERRAIN_SINGLE,
        _ if t.query.ends_with("user geometry") => limits::MIXED_QUADRICS,
        _ => limits::SPHERES,
    }
}

/// The rows against Embree 4 on one thread: the level-10 terrain's random, camera and
/// shadow rays, the camera's and the shadow rays in packets, 10,000 spheres' random and
/// camera rays (singly and in packets), and 10,000 mixed quadrics; every row's target is
/// at least Embree's rate. None when Embree cannot run (said on stderr).
pub fn rows() -> Vec<Row> {
    let measured = match throughput::measure(10, 10_000, 200_000) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("bench: Embree throughput not measured: {e}");
            return Vec::new();
        }
    };
    for t in &measured {
        eprintln!("bench: {}", t.summary());
    }
    measured
        .iter()
        .map(|t| {
            let full = t.ours_full_per_s.map_or(String::new(), |f| {
                format!(" ({:.2} with hit records)", f / 1e6)
            });
            let what = format!("{}, {} rays vs {}{full}", t.scene, t.rays, t.query);
            let (ours, embree) = (t.ours_per_s / 1e6, t.embree_per_s / 1e6);
            Row::new("rays, one thread", what, ours, embree, "M rays/s")
                .ratio(t.ratio)
                .target(">= 1.0 x Embree", t.ratio >= 1.0)
                .limits(limits_of(t))
        })
        .collect()
}
