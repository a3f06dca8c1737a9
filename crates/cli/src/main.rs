//! `texfrac`: render the figures of *Textures and Fractals* and scene files.
//!
//! Argument parsing, progress bars and reporting only; every computation lives in the
//! library crates. Exit status: 0 on success, 2 for bad input (arguments, scene files),
//! 1 when an output cannot be written.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use texfrac_framebuffer::{Framebuffer, PngEncoding};
use texfrac_scene::{FIGURES, Renderer, Scene, figure, load_scene, render_scene};

#[derive(Parser)]
#[command(
    name = "texfrac",
    version,
    about = "Reference renderer for the techniques of Cai Linong's \"Textures and Fractals\""
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render every figure of the paper (512x512) into a directory.
    Figures {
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
    },
    /// Print a built-in figure scene as TOML (a starting point for your own scenes).
    Scene {
        /// Figure name; omit to list them.
        name: Option<String>,
    },
    /// Render a scene file.
    Render {
        /// The scene, a TOML file (see `texfrac scene quadrics` for an example).
        scene: PathBuf,
        /// Output PNG (24-bit).
        #[arg(long)]
        out: PathBuf,
        /// Also write an OpenEXR file with linear colour and the AOVs.
        #[arg(long)]
        exr: Option<PathBuf>,
        /// Image width in pixels (overrides the scene's render.width).
        #[arg(long)]
        width: Option<u32>,
        /// Image height in pixels (overrides the scene's render.height).
        #[arg(long)]
        height: Option<u32>,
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
    },
}

/// `--renderer` values.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum RendererArg {
    /// Ray tracing.
    Raytrace,
    /// The paper's visible-priority method.
    Priority,
}

/// A failure and the exit status it maps to.
struct Failure {
    code: u8,
    message: String,
}

fn bad_input(message: impl Into<String>) -> Failure {
    Failure {
        code: 2,
        message: message.into(),
    }
}

fn failed(message: impl Into<String>) -> Failure {
    Failure {
        code: 1,
        message: message.into(),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Figures {
            out,
            exr,
            linear,
            spp,
        } => figures(&out, exr, spp, encoding(linear)),
        Command::Scene { name } => print_scene(name.as_deref()),
        Command::Render {
            scene,
            out,
            exr,
            width,
            height,
            spp,
            linear,
            renderer,
        } => {
            let renderer = renderer.map(|r| match r {
                RendererArg::Raytrace => Renderer::Raytrace,
                RendererArg::Priority => Renderer::Priority,
            });
            let opts = RenderOpts {
                width,
                height,
                spp,
                renderer,
            };
            render_file(&scene, &out, exr.as_deref(), opts, encoding(linear))
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("texfrac: error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn encoding(linear: bool) -> PngEncoding {
    if linear {
        PngEncoding::Linear
    } else {
        PngEncoding::Srgb
    }
}

fn print_scene(name: Option<&str>) -> Result<(), Failure> {
    let names = || {
        FIGURES
            .iter()
            .map(|f| f.name)
            .collect::<Vec<_>>()
            .join(", ")
    };
    match name {
        None => {
            for f in FIGURES {
                println!("{:<12} {}", f.name, f.caption);
            }
            Ok(())
        }
        Some(n) => match figure(n) {
            Some(f) => {
                print!("{}", f.toml);
                Ok(())
            }
            None => Err(bad_input(format!(
                "no figure named `{n}` (known: {})",
                names()
            ))),
        },
    }
}

/// Checks that `path` has extension `ext` and that its directory exists, before any work.
fn check_output(path: &Path, ext: &str, flag: &str) -> Result<(), Failure> {
    let ok = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext));
    if !ok {
        return Err(bad_input(format!(
            "{flag} {}: expected a .{ext} file",
            path.display()
        )));
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: directory {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    Ok(())
}

/// Overrides of a scene's `[render]` settings from the command line.
struct RenderOpts {
    width: Option<u32>,
    height: Option<u32>,
    spp: Option<u32>,
    renderer: Option<Renderer>,
}

fn render_file(
    scene_path: &Path,
    out: &Path,
    exr: Option<&Path>,
    opts: RenderOpts,
    enc: PngEncoding,
) -> Result<(), Failure> {
    check_output(out, "png", "--out")?;
    if let Some(e) = exr {
        check_output(e, "exr", "--exr")?;
    }
    let mut scene = load_scene(scene_path).map_err(|e| bad_input(e.to_string()))?;
    scene
        .override_settings(opts.width, opts.height, opts.spp)
        .map_err(|(field, reason)| bad_input(format!("--{field}: {reason}")))?;
    if let Some(r) = opts.renderer {
        scene.settings.renderer = r;
    }
    let fb = render_with_progress(&scene, &scene_path.display().to_string())?;
    write_outputs(&fb, out, exr, enc)
}

fn figures(dir: &Path, exr: bool, spp: Option<u32>, enc: PngEncoding) -> Result<(), Failure> {
    // Every figure is set up (and the overrides checked) before anything is written.
    let mut scenes = Vec::with_capacity(FIGURES.len());
    for f in FIGURES {
        let mut scene = f
            .scene()
            .map_err(|e| failed(format!("built-in figure {}: {e}", f.name)))?;
        scene
            .override_settings(None, None, spp)
            .map_err(|(field, reason)| bad_input(format!("--{field}: {reason}")))?;
        scenes.push(scene);
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| failed(format!("cannot create {}: {e}", dir.display())))?;
    for (f, scene) in FIGURES.iter().zip(&scenes) {
        let png = dir.join(format!("{}.png", f.name));
        let exr_path = exr.then(|| dir.join(format!("{}.exr", f.name)));
        let fb = render_with_progress(scene, f.name)?;
        write_outputs(&fb, &png, exr_path.as_deref(), enc)?;
    }
    Ok(())
}

fn render_with_progress(scene: &Scene, label: &str) -> Result<Framebuffer, Failure> {
    let s = scene.settings;
    let bar = if std::io::stderr().is_terminal() {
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
    let start = Instant::now();
    let (fb, stats) = render_scene(scene, &|done, total| {
        bar.set_length(u64::from(total));
        bar.set_position(u64::from(done));
    })
    .map_err(|e| bad_input(format!("{label}: {e}")))?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    eprintln!(
        "{label}: {}x{} {} in {secs:.2} s ({:.2} M {}/s)",
        s.width,
        s.height,
        match s.renderer {
            Renderer::Raytrace => format!("ray traced at {} spp", s.spp),
            Renderer::Priority => "by visible priority".to_owned(),
        },
        stats.camera_rays as f64 / secs.max(1e-9) / 1e6,
        match s.renderer {
            Renderer::Raytrace => "camera rays",
            Renderer::Priority => "pieces",
        }
    );
    if stats.non_finite > 0 {
        return Err(failed(format!(
            "{label}: {} samples were not finite (a bug)",
            stats.non_finite
        )));
    }
    Ok(fb)
}

fn write_outputs(
    fb: &Framebuffer,
    png: &Path,
    exr: Option<&Path>,
    enc: PngEncoding,
) -> Result<(), Failure> {
    fb.write_png(png, enc).map_err(|e| failed(e.to_string()))?;
    eprintln!("wrote {}", png.display());
    if let Some(e) = exr {
        fb.write_exr(e).map_err(|e| failed(e.to_string()))?;
        eprintln!("wrote {}", e.display());
    }
    Ok(())
}
