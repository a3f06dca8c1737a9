//! Ray throughput, texfrac against Embree (one thread): `cargo run --release -p
//! texfrac-bench --example throughput [LEVELS] [RAYS]`. The same measurement as the rows
//! of `tools/bench rays`, alone and at any terrain level, for profiling.

// The bench is a binary, so its measurement module is compiled into this example too.
#[path = "../src/throughput.rs"]
#[allow(dead_code)]
mod throughput;

fn main() {
    let mut args = std::env::args().skip(1);
    let levels = args.next().and_then(|a| a.parse().ok()).unwrap_or(10);
    let rays = args.next().and_then(|a| a.parse().ok()).unwrap_or(200_000);
    match throughput::measure(levels, 10_000, rays) {
        Ok(rows) => {
            for r in rows {
                println!("{}", r.summary());
            }
        }
        Err(e) => {
            eprintln!("throughput: {e}");
            std::process::exit(1);
        }
    }
}
