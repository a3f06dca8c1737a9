//! `texfrac render`: one scene file to a PNG and/or an OpenEXR file, and the progress bar
//! and timing line every render of the CLI shows.

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use texfrac_framebuffer::{Framebuffer, PngEncoding};
use texfrac_render::{Control, RenderError, Renderer, Step};
use texfrac_scene::Scene;

use crate::scene_file::{self, SizeArgs};
use crate::status::{
    Failure, INTERRUPTED, Phase, bad_input, check_output, failed, interrupted, note, progress_shown,
};

/// `texfrac render` arguments.
#[derive(clap::Args)]
pub(crate) struct RenderArgs {
    /// The scene, a TOML file (see `texfrac scene quadrics` for an example), or `-` to
    /// read it from standard input (relative paths in it then resolve against the
    /// working directory).
    scene: PathBuf,
    /// Output PNG (24-bit).
    #[arg(long)]
    out: Option<PathBuf>,
    /// OpenEXR file with linear colour and the AOVs (with --out, as well as the PNG).
    #[arg(long)]
    exr: Option<PathBuf>,
    #[command(flatten)]
    size: SizeArgs,
    /// Samples per pixel, stratified jittered (overrides render.spp).
    #[arg(long)]
    spp: Option<u32>,
    /// Write the PNG with linear 8-bit values instead of sRGB encoding.
    #[arg(long)]
    linear: bool,
    /// Renderer (overrides render.renderer): ray tracing, or the paper's
    /// visible-priority sort of sub-pixel surface pieces.
    #[arg(long, value_enum)]
    renderer: Option<RendererArg>,
    /// Read every texture and bump at one point (`nearest`, `bilinear` or `none`)
    /// whatever its `filter` key says: the images POV-Ray and Mitsuba, which do not
    /// filter, are compared with, and the reference a supersampled render of them
    /// gives for the filters.
    #[arg(long)]
    point_lookups: bool,
}

/// `--renderer` values.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum RendererArg {
    /// Ray tracing.
    Raytrace,
    /// The paper's visible-priority method.
    Priority,
}

impl From<RendererArg> for Renderer {
    fn from(r: RendererArg) -> Self {
        match r {
            RendererArg::Raytrace => Renderer::Raytrace,
            RendererArg::Priority => Renderer::Priority,
        }
    }
}

pub(crate) fn run(a: RenderArgs) -> Result<(), Failure> {
    let outputs = Outputs {
        png: a.out.as_deref(),
        exr: a.exr.as_deref(),
        enc: encoding(a.linear),
    };
    if outputs.png.is_none() && outputs.exr.is_none() {
        return Err(bad_input(
            "name an output: --out FILE.png and/or --exr FILE.exr",
        ));
    }
    if let Some(p) = outputs.png {
        check_output(p, "png", "--out")?;
    }
    if let Some(e) = outputs.exr {
        check_output(e, "exr", "--exr")?;
    }
    let renderer = a.renderer.map(Renderer::from);
    let mut scene = scene_file::load(&a.scene, &a.size, a.spp, renderer)?;
    if a.point_lookups {
        scene = scene.point_sampled();
    }
    let fb = render_with_progress(&scene, &scene_file::label(&a.scene))?;
    write_outputs(&fb, &outputs)
}

pub(crate) fn encoding(linear: bool) -> PngEncoding {
    if linear {
        PngEncoding::Linear
    } else {
        PngEncoding::Srgb
    }
}

/// Where a render goes: a PNG, an EXR, or both.
pub(crate) struct Outputs<'a> {
    pub png: Option<&'a Path>,
    pub exr: Option<&'a Path>,
    pub enc: PngEncoding,
}

pub(crate) fn write_outputs(fb: &Framebuffer, outputs: &Outputs<'_>) -> Result<(), Failure> {
    if let Some(png) = outputs.png {
        fb.write_png(png, outputs.enc)
            .map_err(|e| failed(e.to_string()))?;
        note(&format!("wrote {}", png.display()));
    }
    if let Some(e) = outputs.exr {
        fb.write_exr(e).map_err(|e| failed(e.to_string()))?;
        note(&format!("wrote {}", e.display()));
    }
    Ok(())
}

pub(crate) fn render_with_progress(scene: &Scene, label: &str) -> Result<Framebuffer, Failure> {
    let s = scene.settings;
    let bar = if progress_shown() {
        let b = ProgressBar::new(u64::from(s.height));
        b.set_style(
            ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len}, {eta} left")
                .expect("static template")
                .progress_chars("=> "),
        );
        b.set_prefix(label.to_owned());
        b
    } else {
        ProgressBar::hidden()
    };
    if bar.is_hidden() {
        note(&format!("{label}: rendering {}x{} ...", s.width, s.height));
    }
    let start = Instant::now();
    // Before its first step the render builds the BVH over the scene's objects.
    let building = std::sync::Mutex::new(Some(Phase::start(format!(
        "{label}: building the BVH of {} objects",
        scene.objects.len()
    ))));
    let progress = |step: Step<'_>| {
        if let Some(phase) = building.lock().map_or(None, |mut b| b.take()) {
            drop(phase);
            bar.reset_eta();
        }
        bar.set_length(step.total);
        bar.set_position(step.done);
    };
    let control = Control::new().progress(&progress).cancel(&INTERRUPTED);
    let (fb, stats) = texfrac_render::render(scene, &control).map_err(|e| match e {
        RenderError::Cancelled => interrupted(),
        e => bad_input(format!("{label}: {e}")),
    })?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    note(&format!(
        "{label}: {}x{} {} in {secs:.2} s ({:.2} M {}/s)",
        s.width,
        s.height,
        match s.renderer {
            Renderer::Raytrace => format!("ray traced at {} spp", s.spp),
            Renderer::Priority => "by visible priority".to_owned(),
        },
        (stats.primary_rays + stats.pieces) as f64 / secs.max(1e-9) / 1e6,
        match s.renderer {
            Renderer::Raytrace => "camera rays",
            Renderer::Priority => "pieces",
        }
    ));
    if stats.non_finite > 0 {
        return Err(failed(format!(
            "{label}: {} samples were not finite (a bug)",
            stats.non_finite
        )));
    }
    Ok(fb)
}
