//! Single-ray throughput, texfrac against Embree (one thread): `cargo run --release -p
//! texfrac-embree --example throughput [LEVELS] [RAYS]`. The same measurement as the
//! throughput rows of `texfrac verify --embree`, alone, for profiling.

fn main() {
    let mut args = std::env::args().skip(1);
    let levels = args.next().and_then(|a| a.parse().ok()).unwrap_or(10);
    let rays = args.next().and_then(|a| a.parse().ok()).unwrap_or(200_000);
    match texfrac_embree::throughput::measure(levels, 10_000, rays) {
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
