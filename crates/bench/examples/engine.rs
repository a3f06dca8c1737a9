//! One figure's in-process render time, best of seven, for profiling the "figure, engine"
//! rows of `tools/bench` alone: `cargo run --release -p texfrac-bench --example engine
//! [FIGURE] [SPP] [linear]` (default: quadrics at 16 samples a pixel, 512 x 512; `linear`
//! searches the objects by the linear scan instead of the BVH).

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "quadrics".into());
    let spp: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(16);
    let linear = args.next().is_some_and(|a| a == "linear");
    let control = texfrac_render::Control::new().linear_scan(linear);
    let scene = match texfrac_crossval::figure_scene(&name, 512, spp) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("engine: {e}");
            std::process::exit(2);
        }
    };
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let t = std::time::Instant::now();
        let rendered = texfrac_render::render(&scene, &control);
        best = best.min(t.elapsed().as_secs_f64());
        if let Err(e) = rendered {
            eprintln!("engine: {e}");
            std::process::exit(1);
        }
    }
    let search = if linear { "linear scan" } else { "BVH" };
    println!("{name} at {spp} spp, 512 x 512, {search}: {best:.4} s (best of 7)");
}
