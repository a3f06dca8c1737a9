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
                println!(
                    "{}: texfrac {:.2} M rays/s ({:.2} with hit records), Embree {:.2} M rays/s, ratio {:.3}; hits {} / {}",
                    r.scene,
                    r.ours_per_s / 1e6,
                    r.ours_full_per_s / 1e6,
                    r.embree_per_s / 1e6,
                    r.ratio,
                    r.hits.0,
                    r.hits.1
                );
            }
        }
        Err(e) => {
            eprintln!("throughput: {e}");
            std::process::exit(1);
        }
    }
}
