//! `texfrac figures`: every figure of the paper, and the plots, into one folder.

use std::path::PathBuf;
use std::time::Instant;

use texfrac_framebuffer::PngEncoding;
use texfrac_scene::FIGURES;

use crate::plots::PLOTS;

use crate::render::{Outputs, encoding, render_with_progress, write_outputs};
use crate::scene_file::{self, SizeArgs};
use crate::status::{Failure, failed, note};

/// `texfrac figures` arguments.
#[derive(clap::Args)]
pub(crate) struct FiguresArgs {
    /// Output directory (created if missing).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Also write NAME.exr with linear colour and the AOVs (depth, normal, uv, id).
    #[arg(long)]
    exr: bool,
    /// Write PNGs with linear 8-bit values instead of sRGB encoding.
    #[arg(long)]
    linear: bool,
    /// Samples per pixel (overrides each figure's render.spp, which is 1).
    #[arg(long)]
    spp: Option<u32>,
}

pub(crate) fn run(a: FiguresArgs) -> Result<(), Failure> {
    let dir = &a.out;
    // Every figure is set up (and the overrides checked) before anything is written.
    let keep_size = SizeArgs {
        width: None,
        height: None,
    };
    let mut scenes = Vec::with_capacity(FIGURES.len());
    for f in FIGURES {
        let mut scene = f
            .scene()
            .map_err(|e| failed(format!("built-in figure {}: {e}", f.name)))?;
        scene_file::apply(&mut scene, &keep_size, a.spp, None)?;
        scenes.push(scene);
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| failed(format!("cannot create {}: {e}", dir.display())))?;
    for (f, scene) in FIGURES.iter().zip(&scenes) {
        let png = dir.join(format!("{}.png", f.name));
        let exr_path = a.exr.then(|| dir.join(format!("{}.exr", f.name)));
        let fb = render_with_progress(scene, f.name)?;
        let outputs = Outputs {
            png: Some(&png),
            exr: exr_path.as_deref(),
            enc: encoding(a.linear),
        };
        write_outputs(&fb, &outputs)?;
    }
    // Plots are pictures, not scenes: always sRGB PNG, no AOVs.
    for p in PLOTS {
        let start = Instant::now();
        let fb = (p.draw)(512);
        note(&format!(
            "{}: 512x512 plot in {:.2} s",
            p.name,
            start.elapsed().as_secs_f64()
        ));
        let png = dir.join(format!("{}.png", p.name));
        let outputs = Outputs {
            png: Some(&png),
            exr: None,
            enc: PngEncoding::Srgb,
        };
        write_outputs(&fb, &outputs)?;
    }
    Ok(())
}
