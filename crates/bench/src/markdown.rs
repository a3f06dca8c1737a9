//! `tools/bench --markdown`: docs/benchmarks.md from `target/bench/bench.json`, every row
//! with its peer, target, this run's value and verdict, the machine and the date, then what
//! limits each missed row.

use std::fmt::Write as _;

use crate::row::{Row, Table, verdict};

/// A table cell: Markdown's pipes escaped, so a row's text cannot split its cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

fn number(v: Option<f64>, unit: &str) -> String {
    match v {
        None => "-".into(),
        Some(v) if unit.is_empty() => format!("{v:.3}"),
        Some(v) => format!("{v:.3} {unit}"),
    }
}

/// The page for `table`.
pub fn page(table: &Table) -> String {
    let mut md = String::from(
        "# Benchmarks\n\n\
         Written by `tools/bench --markdown` from `target/bench/bench.json`, which `tools/bench` \
         writes (`crates/bench`); do not edit by hand. Every ratio is against a peer measured in \
         the same run (best of three each): of times where the target is an upper bound, of \
         rates where it is a lower bound.\n\n",
    );
    match &table.machine {
        Some(m) => {
            let load = m.load.map_or(String::new(), |l| {
                format!(
                    "; load average {:.2}, {:.2}, {:.2} at the end",
                    l[0], l[1], l[2]
                )
            });
            let _ = writeln!(
                md,
                "Measured on {}: {}, {} logical cores, {} threads in the bench{load}.\n",
                m.date, m.cpu, m.cores, table.threads
            );
        }
        None => {
            let _ = writeln!(
                md,
                "Machine and date not recorded; {} threads in the bench.\n",
                table.threads
            );
        }
    }
    md.push_str("| group | row | texfrac | peer | ratio | target | verdict |\n");
    md.push_str("| --- | --- | --- | --- | --- | --- | --- |\n");
    for r in &table.rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            cell(&r.group),
            cell(&r.what),
            number(r.ours, &r.unit),
            number(r.peer, &r.unit),
            number(r.ratio, ""),
            cell(&r.target),
            match r.met {
                Some(false) => "missed",
                m => verdict(m),
            }
        );
    }
    missed(&mut md, &table.rows);
    md
}

/// One paragraph for each missed row on what limits it; rows that share a paragraph (one
/// kind of measurement) are named together above it.
fn missed(md: &mut String, rows: &[Row]) {
    let mut groups: Vec<(&str, Vec<&Row>)> = Vec::new();
    for r in rows.iter().filter(|r| r.met == Some(false)) {
        match groups.iter_mut().find(|(l, _)| *l == r.limits) {
            Some((_, g)) => g.push(r),
            None => groups.push((&r.limits, vec![r])),
        }
    }
    if groups.is_empty() {
        md.push_str("\nEvery row with a target met it in this run.\n");
        return;
    }
    md.push_str("\n## What limits the missed rows\n");
    for (limits, rows) in groups {
        md.push('\n');
        for r in rows {
            let _ = writeln!(
                md,
                "- {} ({}: {}, target {})",
                r.what,
                r.group,
                number(r.ratio, ""),
                r.target
            );
        }
        let text = if limits.is_empty() {
            "No profile of this row is recorded."
        } else {
            limits
        };
        let _ = writeln!(md, "\n{text}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::row::Machine;

    fn table() -> Table {
        let json = r#"{
            "threads": 2,
            "machine": {"cpu": "Test CPU @ 2.0GHz", "cores": 2, "date": "2026-12-25",
                        "load": [5.5, 6.25, 7.0]},
            "rows": [
                {"group": "figure, whole process", "what": "quadrics at 1 spp", "ours": 0.1,
                 "peer": 0.5, "unit": "s", "ratio": 0.2, "target": "<= 0.5 x POV-Ray",
                 "met": true, "limits": "never printed: the row met its target"},
                {"group": "threads", "what": "bezier at 4 spp: 1 thread vs 2", "ours": 1.7,
                 "peer": 2.0, "unit": "x speed-up", "ratio": 1.7, "target": ">= 1.8 x",
                 "met": false, "limits": "Two threads share a loaded machine."},
                {"group": "threads", "what": "terrain at 4 spp: 1 thread vs 2", "ours": 1.6,
                 "peer": 2.0, "unit": "x speed-up", "ratio": 1.6, "target": ">= 1.8 x",
                 "met": false, "limits": "Two threads share a loaded machine."},
                {"group": "terrain", "what": "level 8 | a pipe", "ours": 12.5,
                 "peer": null, "unit": "M triangles/s", "ratio": null, "target": "",
                 "met": null}
            ]
        }"#;
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn every_row_is_in_the_table_with_its_verdict() {
        let md = page(&table());
        assert!(md.contains(
            "Measured on 2026-12-25: Test CPU @ 2.0GHz, 2 logical cores, 2 threads in the \
             bench; load average 5.50, 6.25, 7.00 at the end."
        ));
        assert!(md.contains(
            "| figure, whole process | quadrics at 1 spp | 0.100 s | 0.500 s | 0.200 | \
             <= 0.5 x POV-Ray | met |"
        ));
        assert!(md.contains(
            "| threads | terrain at 4 spp: 1 thread vs 2 | 1.600 x speed-up | 2.000 x speed-up \
             | 1.600 | >= 1.8 x | missed |"
        ));
        assert!(
            md.contains("| terrain | level 8 \\| a pipe | 12.500 M triangles/s | - | - |  |  |")
        );
    }

    #[test]
    fn missed_rows_get_their_paragraph_once_and_met_rows_none() {
        let md = page(&table());
        let (_, tail) = md.split_once("## What limits the missed rows").unwrap();
        assert_eq!(
            tail.matches("Two threads share a loaded machine.").count(),
            1
        );
        assert!(
            tail.contains("- bezier at 4 spp: 1 thread vs 2 (threads: 1.700, target >= 1.8 x)")
        );
        assert!(tail.contains("- terrain at 4 spp: 1 thread vs 2"));
        assert!(!md.contains("never printed"));
    }

    #[test]
    fn a_run_without_misses_says_so() {
        let mut t = table();
        t.rows.retain(|r| r.met != Some(false));
        t.machine = Some(Machine {
            cpu: "x".into(),
            cores: 1,
            date: "2026-01-01".into(),
            load: None,
        });
        let md = page(&t);
        assert!(!md.contains("## What limits"));
        assert!(md.contains("Every row with a target met it in this run."));
        assert!(md.contains("2026-01-01: x, 1 logical cores, 2 threads in the bench.\n"));
    }
}
