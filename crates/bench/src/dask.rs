//! Dask rows: a level-14 terrain written to an uncompressed Zarr store in 1024 x 1024
//! chunks by `texfrac.dask` on a `distributed.LocalCluster` of 1, 2 and 4 worker
//! processes, against one process computing the same chunks with `texfrac.terrain_tile`
//! on as many threads as the workers have cores (at most the machine's); then 1 worker
//! again without the `MALLOC_TRIM_THRESHOLD_` that distributed sets in its workers'
//! environment, which is most of the 1-worker overhead. The work is
//! `tools/bench-dask.py`, run with the project venv's Python (where `tools/bench`
//! installed the package), the store in `/dev/shm`; `tools/bench dask` runs these rows
//! alone.

use std::collections::BTreeMap;
use std::process::Command;

use serde::Deserialize;

use crate::limits;
use crate::row::Row;

/// The level the rows measure.
const LEVEL: u32 = 14;

/// One line of `tools/bench-dask.py`'s output.
#[derive(Deserialize)]
#[serde(tag = "run", rename_all = "lowercase")]
enum Run {
    Single {
        threads: usize,
        seconds: f64,
    },
    Dask {
        workers: usize,
        peer_threads: usize,
        default_environ: bool,
        seconds: f64,
    },
}

fn runs() -> Vec<Run> {
    let o = Command::new(".venv/bin/python")
        .args(["tools/bench-dask.py", &LEVEL.to_string()])
        .output()
        .expect("the project venv's Python runs (tools/setup-python)");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "tools/bench-dask.py failed: {stderr}");
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

pub fn rows() -> Vec<Row> {
    let runs = runs();
    let single: BTreeMap<usize, f64> = runs
        .iter()
        .filter_map(|r| match r {
            Run::Single { threads, seconds } => Some((*threads, *seconds)),
            Run::Dask { .. } => None,
        })
        .collect();
    let mut rows = Vec::new();
    for run in &runs {
        let Run::Dask {
            workers,
            peer_threads,
            default_environ,
            seconds,
        } = *run
        else {
            continue;
        };
        let peer = single[&peer_threads];
        let equal_cores = workers == peer_threads;
        let what = format!(
            "level {LEVEL} to Zarr, {}{} vs one process on {}",
            plural(workers, "worker process", "worker processes"),
            if default_environ {
                ""
            } else {
                ", MALLOC_TRIM_THRESHOLD_ unset"
            },
            plural(peer_threads, "thread", "threads"),
        );
        let row = Row::new("dask", what, seconds, peer, "s");
        rows.push(match (equal_cores, default_environ) {
            (true, true) => row
                .target("<= 1.15 (equal cores)", seconds / peer <= 1.15)
                .limits(limits::DASK),
            (true, false) => row.reported("reported (the cause of the 1-worker overhead)"),
            (false, _) => row.reported("more workers than cores"),
        });
    }
    rows
}
