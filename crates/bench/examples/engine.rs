//! One figure's in-process render time, best of seven, for profiling the "figure, engine"
//! and "texture filters" rows of `tools/bench` alone: `cargo run --release -p
//! texfrac-bench --example engine [FIGURE] [SPP] [linear | filtered]` (default: quadrics
//! at 16 samples a pixel, 512 x 512, point lookups as the cross-validation renders;
//! `linear` searches the objects by the linear scan instead of the BVH, `filtered` reads
//! textures through their filters as `texfrac render` does).

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "quadrics".into());
    let spp: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(16);
    let mode = args.next().unwrap_or_default();
    let (linear, filtered) = (mode == "linear", mode == "filtered");
    let control = texfrac_render::Control::new().linear_scan(linear);
    let scene = match figure(&name, spp, filtered) {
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
    let lookups = if filtered {
        "filtered"
    } else {
        "point lookups"
    };
    println!("{name} at {spp} spp, 512 x 512, {search}, {lookups}: {best:.4} s (best of 7)");
}

/// The figure at 512 x 512 and `spp`: point-sampled as the cross-validation renders it,
/// or as drawn, with its filters.
fn figure(name: &str, spp: u32, filtered: bool) -> Result<texfrac_scene::Scene, String> {
    if !filtered {
        return texfrac_crossval::figure_scene(name, 512, spp).map_err(|e| e.to_string());
    }
    let f = texfrac_scene::figure(name).ok_or(format!("no built-in figure named {name}"))?;
    let mut scene = f.scene().map_err(|e| e.to_string())?;
    scene
        .override_settings(Some(512), Some(512), Some(spp))
        .map_err(|e| e.to_string())?;
    Ok(scene)
}
