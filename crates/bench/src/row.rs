//! One row of the table, the timing helpers every row uses, and the table's output: the
//! terminal table and `target/bench/bench.json`.

use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

/// One measurement against its peer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub group: String,
    pub what: String,
    /// `None` where nothing was measured (JSON `null`, as serde writes NaN).
    pub ours: Option<f64>,
    pub peer: Option<f64>,
    pub unit: String,
    /// `ours / peer` for times (lower is better) and for rates (higher is better).
    pub ratio: Option<f64>,
    pub target: String,
    pub met: Option<bool>,
    /// What limits the row when it misses its target (docs/benchmarks.md prints it then).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub limits: String,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

impl Row {
    /// `ours` against `peer` in `unit`, the ratio `ours / peer`, no target; a NaN or
    /// infinite value stands for "not measured".
    pub fn new(group: &str, what: impl Into<String>, ours: f64, peer: f64, unit: &str) -> Row {
        Row {
            group: group.into(),
            what: what.into(),
            ours: finite(ours),
            peer: finite(peer),
            unit: unit.into(),
            ratio: finite(ours / peer),
            target: String::new(),
            met: None,
            limits: String::new(),
        }
    }

    /// The row's target and whether this run met it.
    pub fn target(self, target: impl Into<String>, met: bool) -> Row {
        Row {
            target: target.into(),
            met: Some(met),
            ..self
        }
    }

    /// A target that is only reported (no verdict).
    pub fn reported(self, target: impl Into<String>) -> Row {
        Row {
            target: target.into(),
            met: None,
            ..self
        }
    }

    /// A ratio other than `ours / peer` (a share of a different quantity).
    pub fn ratio(self, ratio: f64) -> Row {
        Row {
            ratio: finite(ratio),
            ..self
        }
    }

    /// What limits the row when it misses (see [`crate::limits`]).
    pub fn limits(self, limits: &str) -> Row {
        Row {
            limits: limits.into(),
            ..self
        }
    }
}

pub fn best_of(n: usize, mut f: impl FnMut() -> f64) -> f64 {
    (0..n).map(|_| f()).fold(f64::INFINITY, f64::min)
}

pub fn timed(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

/// The slope of `ln y` against `ln x`: a growth exponent.
pub fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = pts.iter().map(|p| (p.0.ln(), p.1.ln())).unzip();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    lx.iter()
        .zip(&ly)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / lx.iter().map(|x| (x - mx).powi(2)).sum::<f64>()
}

/// A growth exponent `k` whose target is linear growth, `1.0 +- 0.1`.
pub fn linear(group: &str, what: String, k: f64) -> Row {
    Row::new(group, what, k, 1.0, "").target("1.0 +- 0.1", (k - 1.0).abs() <= 0.1)
}

/// Where and when the table was measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Machine {
    /// The processor's model name (`/proc/cpuinfo`).
    pub cpu: String,
    /// Logical processors the system reports.
    pub cores: usize,
    /// The day of the run, UTC, `YYYY-MM-DD`.
    pub date: String,
    /// The load averages over 1, 5 and 15 minutes at the end of the run (`/proc/loadavg`):
    /// how busy the shared machine was. Absent in tables written before it was recorded.
    #[serde(default)]
    pub load: Option<[f64; 3]>,
}

impl Machine {
    /// This machine, today.
    pub fn here() -> Machine {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let cpu = cpuinfo
            .lines()
            .find_map(|l| l.strip_prefix("model name")?.split_once(':'))
            .map_or("unknown".into(), |(_, name)| name.trim().to_owned());
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let loadavg = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
        let load: Vec<f64> = loadavg
            .split_whitespace()
            .take(3)
            .filter_map(|v| v.parse().ok())
            .collect();
        Machine {
            cpu,
            cores,
            date: utc_date(secs),
            load: load.try_into().ok(),
        }
    }
}

/// `YYYY-MM-DD` of the UTC day `secs` seconds after 1970-01-01 (the proleptic Gregorian
/// calendar, counted in 400-year eras of 146,097 days).
pub fn utc_date(secs: u64) -> String {
    let days = (secs / 86_400) as i64 + 719_468;
    let era = days.div_euclid(146_097);
    let doe = days.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

/// What `target/bench/bench.json` holds.
#[derive(Debug, Serialize, Deserialize)]
pub struct Table {
    /// Rayon's threads in the bench's process.
    pub threads: usize,
    /// Absent in tables written before the machine was recorded.
    #[serde(default)]
    pub machine: Option<Machine>,
    pub rows: Vec<Row>,
}

fn cell(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.3}"))
}

/// The verdict word of `met`.
pub fn verdict(met: Option<bool>) -> &'static str {
    match met {
        Some(true) => "met",
        Some(false) => "MISSED",
        None => "",
    }
}

/// Prints the table and writes it to `dir/bench.json`.
pub fn report(dir: &Path, rows: Vec<Row>) {
    println!(
        "{:<22} {:<62} {:>10} {:>10} {:>8}  target",
        "group", "what", "texfrac", "peer", "ratio"
    );
    for r in &rows {
        println!(
            "{:<22} {:<62} {:>10} {:>10} {:>8}  {:<26} {}",
            r.group,
            r.what,
            cell(r.ours),
            cell(r.peer),
            cell(r.ratio),
            r.target,
            verdict(r.met)
        );
    }
    let table = Table {
        threads: rayon::current_num_threads(),
        machine: Some(Machine::here()),
        rows,
    };
    let json = serde_json::to_string_pretty(&table).unwrap();
    std::fs::write(dir.join("bench.json"), json).expect("target/bench/bench.json");
    eprintln!("wrote target/bench/bench.json");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_of_known_days() {
        assert_eq!(utc_date(0), "1970-01-01");
        assert_eq!(utc_date(951_782_400), "2000-02-29");
        assert_eq!(utc_date(1_798_156_800), "2026-12-25");
    }

    #[test]
    fn unmeasured_values_are_none_and_ratios_are_ours_over_peer() {
        let r = Row::new("g", "w", 3.0, f64::NAN, "s");
        assert_eq!((r.ours, r.peer, r.ratio), (Some(3.0), None, None));
        let r = Row::new("g", "w", 3.0, 2.0, "s").target("<= 2", false);
        assert_eq!((r.ratio, r.met), (Some(1.5), Some(false)));
    }
}
