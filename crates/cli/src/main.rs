//! `texfrac`: render the figures of *Textures and Fractals* and scene files.
//!
//! Argument parsing, progress bars and reporting only; every computation lives in the
//! library crates. Exit status: 0 on success, 2 for bad input (arguments, scene files),
//! 1 when an output cannot be written, 130 when interrupted (Ctrl-C: the render stops at
//! once and nothing is written; outputs are only ever replaced whole).

mod embree;
mod verify;

use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use texfrac_fractal::{FractalError, Schedule, Terrain, TerrainParams};
use texfrac_framebuffer::{Framebuffer, PngEncoding, write_atomically};
use texfrac_render::{Cancel, Control, RenderError, Renderer, Step};
use texfrac_scene::{
    FIGURES, MeshFormat, PLOTS, Scene, SceneError, figure, load_scene, write_mesh,
};

/// Set by the first Ctrl-C (SIGINT/SIGTERM); a second one exits at once.
static INTERRUPTED: Cancel = Cancel::new();

/// `--quiet`: no "wrote" and timing lines.
static QUIET: AtomicBool = AtomicBool::new(false);

/// A line for stderr about what was done (silenced by `--quiet`).
fn note(line: &str) {
    if !QUIET.load(Ordering::Relaxed) {
        eprintln!("{line}");
    }
}

/// Writes `text` to stdout. A reader that stopped reading (`texfrac scene x | head`) is
/// not an error: the rest is dropped and the command ends quietly.
fn print_out(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(failed(format!("cannot write to standard output: {e}"))),
    }
}

fn interrupted() -> Failure {
    Failure {
        code: 130,
        message: "interrupted: nothing written".into(),
    }
}

#[derive(Parser)]
#[command(
    name = "texfrac",
    version,
    about = "Reference renderer for the techniques of Cai Linong's \"Textures and Fractals\""
)]
struct Cli {
    /// Print no "wrote" and timing lines (errors and results still go out).
    #[arg(long, global = true)]
    quiet: bool,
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
        /// Read every texture and bump at one point (`nearest`, `bilinear` or `none`)
        /// whatever its `filter` key says: the images POV-Ray and Mitsuba, which do not
        /// filter, are compared with, and the reference a supersampled render of them
        /// gives for the filters.
        #[arg(long)]
        point_lookups: bool,
    },
    /// Write fractional Brownian motion samples as CSV (1-D: one value per line, u evenly
    /// spaced over [0, 1]; 2-D: one grid row per line).
    Fbm {
        /// Hurst exponent, in (0, 1): smaller is rougher (graph dimension 2 - h).
        #[arg(long, allow_negative_numbers = true)]
        h: f64,
        /// Subdivision levels L: 2^L + 1 samples (a side, in 2-D).
        #[arg(long)]
        levels: u32,
        /// Seed of the random generator: the same seed gives the same bits.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Scale: the standard deviation of the increment over the whole interval.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        sigma: f64,
        /// Variance schedule of midpoint displacement (default exact).
        #[arg(long, value_enum)]
        schedule: Option<ScheduleArg>,
        /// Generator.
        #[arg(long, value_enum, default_value = "midpoint")]
        method: MethodArg,
        /// Dimension of the domain: 1 (a trace) or 2 (a height grid).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
        dim: u8,
        /// Output CSV file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Write a scene for POV-Ray 3.7 and Mitsuba 3 (one source of truth: the exporters
    /// read texfrac's scene model), textures, height tables and bumps included.
    Export {
        /// The scene, a TOML file.
        scene: PathBuf,
        /// POV-Ray scene file to write.
        #[arg(long)]
        pov: Option<PathBuf>,
        /// Mitsuba 3 scene file to write (meshes go beside it as PLY).
        #[arg(long)]
        mitsuba: Option<PathBuf>,
        /// Tessellation grid per part for the Mitsuba meshes.
        #[arg(long, default_value_t = 128)]
        grid: usize,
        /// Samples per pixel of the Mitsuba render (box filter).
        #[arg(long, default_value_t = 64)]
        mitsuba_spp: u32,
        /// Write Mitsuba's diffuse-only scene (white Lambertian surfaces, lights falling off
        /// as 1/r^2, bumps as `bumpmap`) instead of the AOV scene.
        #[arg(long)]
        mitsuba_diffuse: bool,
        /// Image width in pixels (overrides the scene's render.width).
        #[arg(long)]
        width: Option<u32>,
        /// Image height in pixels (overrides the scene's render.height).
        #[arg(long)]
        height: Option<u32>,
    },
    /// Cross-validate the figures, or scene files, against external renderers and
    /// libraries; writes DIR/report.json and DIR/report.html. Exit 0 when every check
    /// holds, 1 when one falls outside its limit or got worse than the baseline, 2 for bad
    /// input or a missing or wrong-version peer.
    Verify {
        /// Scene files or folders of them (*.toml); default: every built-in figure.
        scenes: Vec<PathBuf>,
        /// Compare every intersection against Intel Embree 4 (build with
        /// `--features embree` after tools/setup-embree).
        #[arg(long)]
        embree: bool,
        /// Compare against POV-Ray 3.7 renders.
        #[arg(long)]
        povray: bool,
        /// Compare against Mitsuba 3 renders and AOVs.
        #[arg(long)]
        mitsuba: bool,
        /// Report directory.
        #[arg(long, default_value = "target/verify")]
        report: PathBuf,
        /// Rays per ray family and shape (6 families; default 200000, over 10^6 a shape).
        #[arg(long, default_value_t = 200_000)]
        rays: usize,
        /// The test suite's small size (Embree: 5000 rays a family, no throughput;
        /// images: 128 pixels on the longer side).
        #[arg(long)]
        quick: bool,
        /// Pixels on the longer side of every image, aspect kept (default: 512 for the
        /// figures, each scene file's own size).
        #[arg(long)]
        size: Option<u32>,
        /// Only this figure in the image checks (repeatable; default all).
        #[arg(long)]
        figure: Vec<String>,
        /// Fail when part of a scene cannot be compared (an exporter cannot express it, or
        /// Embree has no stand-in for it), which is otherwise listed as not compared.
        #[arg(long)]
        strict: bool,
        /// Hold the run against the baseline in DIR (its stored renders stand in for a
        /// peer not run); fails where a check got worse than stored by its tolerance.
        #[arg(long, value_name = "DIR")]
        baseline: Option<PathBuf>,
        /// Write this run as the baseline in --baseline DIR instead.
        #[arg(long)]
        update_baseline: bool,
        /// Also write the checks as JUnit XML (one test case a scene and check).
        #[arg(long, value_name = "FILE")]
        junit: Option<PathBuf>,
    },
    /// Write a fractal terrain (the paper's triangle midpoint subdivision) as an indexed
    /// mesh with vertex normals: OBJ (text) or PLY (binary), by the file's extension.
    Terrain {
        /// Hurst exponent, in (0, 1): smaller is rougher (surface dimension 3 - h).
        #[arg(long, allow_negative_numbers = true)]
        h: f64,
        /// Subdivision levels L: 2 x 4^L triangles, (2^L + 1)^2 vertices.
        #[arg(long)]
        levels: u32,
        /// Seed: the same seed gives the same mesh, bit for bit, on any thread count.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Height scale, world units.
        #[arg(long, default_value_t = 0.25, allow_negative_numbers = true)]
        sigma: f64,
        /// Side of the square the terrain covers, world units (centred on the origin).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        size: f64,
        /// Variance schedule: the paper's (l/2)^(2h), or the exact conditional variance.
        #[arg(long, value_enum, default_value = "paper")]
        schedule: ScheduleArg,
        /// Raise everything below this height to it (a flat sea, so coastlines show).
        #[arg(long, allow_negative_numbers = true)]
        sea_level: Option<f64>,
        /// Output mesh, .obj or .ply.
        #[arg(long)]
        out: PathBuf,
    },
}

/// `--schedule` values.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum ScheduleArg {
    /// The paper's reading: displacement sd sigma r^h (r = distance to the parents).
    Paper,
    /// Saupe's: sd sigma r^h sqrt(1 - 2^(2h-2)), exact increments over each cell.
    Exact,
}

impl From<ScheduleArg> for Schedule {
    fn from(s: ScheduleArg) -> Self {
        match s {
            ScheduleArg::Paper => Schedule::Paper,
            ScheduleArg::Exact => Schedule::Exact,
        }
    }
}

/// `--method` values of `texfrac fbm`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum MethodArg {
    /// Recursive midpoint displacement (1-D, or diamond-square in 2-D).
    Midpoint,
    /// Exact fBm by circulant embedding (1-D only).
    Exact,
    /// Spectral synthesis (2-D only; crease-free, periodic).
    Spectral,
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
    QUIET.store(cli.quiet, Ordering::Relaxed);
    let handler = ctrlc::set_handler(|| {
        if INTERRUPTED.is_cancelled() {
            // A second Ctrl-C: stop now (an output being renamed into place is whole).
            std::process::exit(130);
        }
        INTERRUPTED.cancel();
    });
    if let Err(e) = handler {
        eprintln!("texfrac: warning: Ctrl-C will not stop renders cleanly: {e}");
    }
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
            point_lookups,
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
                point_lookups,
            };
            let outputs = Outputs {
                png: out.as_deref(),
                exr: exr.as_deref(),
                enc: encoding(linear),
            };
            render_file(&scene, outputs, opts)
        }
        Command::Fbm {
            h,
            levels,
            seed,
            sigma,
            schedule,
            method,
            dim,
            out,
        } => fbm(
            FbmArgs {
                h,
                levels,
                seed,
                sigma,
                schedule,
                method,
                dim,
            },
            &out,
        ),
        Command::Export {
            scene,
            pov,
            mitsuba,
            grid,
            mitsuba_spp,
            mitsuba_diffuse,
            width,
            height,
        } => export(
            &scene,
            ExportArgs {
                pov: pov.as_deref(),
                mitsuba: mitsuba.as_deref(),
                grid,
                spp: mitsuba_spp,
                diffuse: mitsuba_diffuse,
                size: (width, height),
            },
        ),
        Command::Verify {
            scenes,
            figure,
            embree,
            povray,
            mitsuba,
            report,
            rays,
            quick,
            size,
            strict,
            baseline,
            update_baseline,
            junit,
        } => verify::verify(
            verify::VerifyArgs {
                scenes,
                figures: figure,
                embree,
                povray,
                mitsuba,
                rays,
                quick,
                size,
                strict,
                baseline,
                update_baseline,
                junit,
            },
            &report,
        ),
        Command::Terrain {
            h,
            levels,
            seed,
            sigma,
            size,
            schedule,
            sea_level,
            out,
        } => terrain(
            TerrainParams {
                levels,
                h,
                sigma,
                schedule: schedule.into(),
                seed,
            },
            size,
            sea_level,
            &out,
        ),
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
            let list: String = FIGURES
                .iter()
                .map(|f| format!("{:<12} {}\n", f.name, f.caption))
                .collect();
            print_out(&list)
        }
        Some(n) => match figure(n) {
            Some(f) => print_out(f.toml),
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
    point_lookups: bool,
}

/// Where a render goes: a PNG, an EXR, or both.
struct Outputs<'a> {
    png: Option<&'a Path>,
    exr: Option<&'a Path>,
    enc: PngEncoding,
}

/// The scene file at `path`, or from standard input for `-` (relative paths in it then
/// resolve against the working directory).
fn read_scene(path: &Path) -> Result<Scene, SceneError> {
    if path == Path::new("-") {
        texfrac_scene::read_scene(std::io::stdin().lock(), "<stdin>", Path::new("."))
    } else {
        load_scene(path)
    }
}

fn render_file(scene_path: &Path, outputs: Outputs<'_>, opts: RenderOpts) -> Result<(), Failure> {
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
    let mut scene = read_scene(scene_path).map_err(|e| bad_input(e.to_string()))?;
    scene
        .override_settings(opts.width, opts.height, opts.spp)
        .map_err(|e| bad_input(format!("--{}: {}", e.field, e.reason)))?;
    if let Some(r) = opts.renderer {
        scene.settings.renderer = r;
    }
    if opts.point_lookups {
        scene = scene.point_sampled();
    }
    let label = if scene_path == Path::new("-") {
        "<stdin>".to_owned()
    } else {
        scene_path.display().to_string()
    };
    let fb = render_with_progress(&scene, &label)?;
    write_outputs(&fb, &outputs)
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
            .map_err(|e| bad_input(format!("--{}: {}", e.field, e.reason)))?;
        scenes.push(scene);
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| failed(format!("cannot create {}: {e}", dir.display())))?;
    for (f, scene) in FIGURES.iter().zip(&scenes) {
        let png = dir.join(format!("{}.png", f.name));
        let exr_path = exr.then(|| dir.join(format!("{}.exr", f.name)));
        let fb = render_with_progress(scene, f.name)?;
        let outputs = Outputs {
            png: Some(&png),
            exr: exr_path.as_deref(),
            enc,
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
    if bar.is_hidden() {
        note(&format!("{label}: rendering {}x{} ...", s.width, s.height));
    }
    let start = Instant::now();
    let progress = |step: Step<'_>| {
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

fn write_outputs(fb: &Framebuffer, outputs: &Outputs<'_>) -> Result<(), Failure> {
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

/// A generator's parameter error, named by its command-line flag.
fn flag_error(e: &FractalError) -> Failure {
    bad_input(format!("--{}: {e}", e.field()))
}

/// `texfrac fbm` arguments.
struct FbmArgs {
    h: f64,
    levels: u32,
    seed: u64,
    sigma: f64,
    schedule: Option<ScheduleArg>,
    method: MethodArg,
    dim: u8,
}

fn fbm(a: FbmArgs, out: &Path) -> Result<(), Failure> {
    check_output(out, "csv", "--out")?;
    if a.schedule.is_some() && a.method != MethodArg::Midpoint {
        return Err(bad_input(
            "--schedule applies to --method midpoint only (the other generators are exact)",
        ));
    }
    // Sizes are checked by the generators themselves, before they allocate.
    let schedule = a.schedule.map_or(Schedule::Exact, Schedule::from);
    let start = Instant::now();
    let values = match (a.dim, a.method) {
        (1, MethodArg::Midpoint) => {
            texfrac_fractal::midpoint_1d(a.levels, a.h, a.sigma, schedule, a.seed)
        }
        (1, MethodArg::Exact) => texfrac_fractal::exact_fbm_1d(a.levels, a.h, a.sigma, a.seed),
        (1, MethodArg::Spectral) => {
            return Err(bad_input(
                "--method spectral makes 2-D grids: add --dim 2, or use --method exact for an exact 1-D trace",
            ));
        }
        (_, MethodArg::Midpoint) => {
            texfrac_fractal::midpoint_2d(a.levels, a.h, a.sigma, schedule, a.seed)
        }
        (_, MethodArg::Spectral) => texfrac_fractal::spectral_2d(a.levels, a.h, a.sigma, a.seed),
        (_, MethodArg::Exact) => {
            return Err(bad_input(
                "--method exact is 1-D only: use --method spectral for a crease-free 2-D grid",
            ));
        }
    }
    .map_err(|e| flag_error(&e))?;
    if INTERRUPTED.is_cancelled() {
        return Err(interrupted());
    }
    let width = if a.dim == 1 {
        1
    } else {
        (1usize << a.levels) + 1
    };
    write_atomically(out, |file| {
        use std::io::Write;
        let io = |source| texfrac_framebuffer::FramebufferError::Io {
            path: out.to_path_buf(),
            source,
        };
        let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
        for row in values.chunks(width) {
            for (k, v) in row.iter().enumerate() {
                if k > 0 {
                    w.write_all(b",").map_err(io)?;
                }
                write!(w, "{v}").map_err(io)?;
            }
            w.write_all(b"\n").map_err(io)?;
        }
        w.flush().map_err(io)
    })
    .map_err(|e| failed(e.to_string()))?;
    note(&format!(
        "wrote {}: {} samples of {}-D fBm (h = {}, {}) in {:.2} s",
        out.display(),
        values.len(),
        a.dim,
        a.h,
        match a.method {
            MethodArg::Midpoint => format!("midpoint displacement, {} schedule", schedule.name()),
            MethodArg::Exact => "exact, circulant embedding".to_owned(),
            MethodArg::Spectral => "spectral synthesis".to_owned(),
        },
        start.elapsed().as_secs_f64()
    ));
    Ok(())
}

fn terrain(p: TerrainParams, size: f64, sea_level: Option<f64>, out: &Path) -> Result<(), Failure> {
    let format = MeshFormat::from_path(out).map_err(|e| bad_input(e.to_string()))?;
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    check_output(out, &ext, "--out")?;
    if !(size.is_finite() && size > 0.0) {
        return Err(bad_input(format!(
            "--size: must be positive and finite, got {size}"
        )));
    }
    if let Some(sea) = sea_level.filter(|s| !s.is_finite()) {
        return Err(bad_input(format!("--sea-level: must be finite, got {sea}")));
    }
    let start = Instant::now();
    let mut t = Terrain::generate(&p).map_err(|e| flag_error(&e))?;
    let (lo, hi) = t.range();
    if let Some(sea) = sea_level {
        t.flood(sea);
    }
    let mesh = t.mesh(size);
    drop(t);
    if INTERRUPTED.is_cancelled() {
        return Err(interrupted());
    }
    let generated = start.elapsed().as_secs_f64();
    let comment = format!(
        "texfrac terrain h={} levels={} seed={} sigma={} size={size} schedule={}{}",
        p.h,
        p.levels,
        p.seed,
        p.sigma,
        p.schedule.name(),
        sea_level
            .map(|s| format!(" sea_level={s}"))
            .unwrap_or_default()
    );
    write_mesh(
        out,
        format,
        &comment,
        &mesh.positions,
        &mesh.normals,
        &mesh.triangles,
    )
    .map_err(|e| failed(e.to_string()))?;
    note(&format!(
        "wrote {}: {} triangles, {} vertices, heights {lo:.4} to {hi:.4}; generated in {generated:.2} s, written in {:.2} s",
        out.display(),
        mesh.triangles.len(),
        mesh.positions.len(),
        start.elapsed().as_secs_f64() - generated
    ));
    Ok(())
}

/// `texfrac export` arguments.
struct ExportArgs<'a> {
    pov: Option<&'a Path>,
    mitsuba: Option<&'a Path>,
    grid: usize,
    spp: u32,
    diffuse: bool,
    size: (Option<u32>, Option<u32>),
}

fn export(scene_path: &Path, a: ExportArgs<'_>) -> Result<(), Failure> {
    if a.pov.is_none() && a.mitsuba.is_none() {
        return Err(bad_input(
            "name an output: --pov FILE.pov and/or --mitsuba FILE.xml",
        ));
    }
    if let Some(p) = a.pov {
        check_output(p, "pov", "--pov")?;
    }
    if let Some(m) = a.mitsuba {
        check_output(m, "xml", "--mitsuba")?;
    }
    if !(2..=4096).contains(&a.grid) {
        return Err(bad_input(format!(
            "--grid: must be between 2 and 4096, got {}",
            a.grid
        )));
    }
    let mut scene = read_scene(scene_path).map_err(|e| bad_input(e.to_string()))?;
    scene
        .override_settings(a.size.0, a.size.1, None)
        .map_err(|e| bad_input(format!("--{}: {}", e.field, e.reason)))?;
    // Both exports are made before either is written, so a refusal writes nothing.
    let pov = match a.pov {
        Some(p) => {
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scene".into());
            let export = texfrac_export::to_povray(&scene, &stem)
                .map_err(|e| bad_input(format!("the scene cannot be exported to POV-Ray:\n{e}")))?;
            Some((p, export))
        }
        None => None,
    };
    let mitsuba = a.mitsuba.map(|m| {
        let opt = texfrac_export::MitsubaOptions {
            grid: a.grid,
            spp: a.spp.max(1),
            mode: if a.diffuse {
                texfrac_export::MitsubaMode::Diffuse
            } else {
                texfrac_export::MitsubaMode::Aov
            },
            ..Default::default()
        };
        (m, texfrac_export::to_mitsuba(&scene, &opt))
    });
    let mut written = Vec::new();
    if let Some((p, export)) = pov {
        written.extend(export.write(p).map_err(|e| failed(e.to_string()))?);
    }
    if let Some((m, export)) = mitsuba {
        written.extend(export.write(m).map_err(|e| failed(e.to_string()))?);
    }
    for path in written {
        note(&format!("wrote {}", path.display()));
    }
    Ok(())
}
