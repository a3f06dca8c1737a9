//! Draws one of the paper's figures into a PNG and prints the render's statistics.
//!
//! `cargo run --release -p texfrac-render --example render_figure -- NAME OUT.png`

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use texfrac_render::framebuffer::PngEncoding;
use texfrac_render::{Control, render};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let names: Vec<&str> = texfrac_render::scene::FIGURES
        .iter()
        .map(|f| f.name)
        .collect();
    let [name, out] = args.as_slice() else {
        eprintln!(
            "usage: render_figure NAME OUT.png, NAME one of {}",
            names.join(", ")
        );
        return ExitCode::from(2);
    };
    let Some(figure) = texfrac_render::scene::figure(name) else {
        eprintln!(
            "render_figure: no figure {name:?}; the figures: {}",
            names.join(", ")
        );
        return ExitCode::from(2);
    };
    let scene = match figure.scene() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("render_figure: {e}");
            return ExitCode::FAILURE;
        }
    };
    let start = Instant::now();
    let result = render(&scene, &Control::new())
        .map_err(|e| e.to_string())
        .and_then(|(fb, stats)| {
            fb.write_png(&PathBuf::from(out), PngEncoding::Srgb)
                .map(|()| stats)
                .map_err(|e| e.to_string())
        });
    match result {
        Ok(stats) => {
            println!(
                "{name}: {} x {} by {:?} in {:.2} s: {} primary rays, {} pieces, {} non-finite -> {out}",
                scene.settings.width,
                scene.settings.height,
                scene.settings.renderer,
                start.elapsed().as_secs_f64(),
                stats.primary_rays,
                stats.pieces,
                stats.non_finite
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("render_figure: {e}");
            ExitCode::FAILURE
        }
    }
}
