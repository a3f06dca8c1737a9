//! `texfrac`: render the figures of *Textures and Fractals* and scene files.
//!
//! Argument parsing, progress bars and reporting only; every computation lives in the
//! library crates. Exit status: 0 on success, 2 for bad input (arguments, scene files),
//! 1 when an output cannot be written, 130 when interrupted (Ctrl-C: the render stops at
//! once and nothing is written; outputs are only ever replaced whole).

mod embree;
mod plots;
mod report_dir;
mod verify;

use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use texfrac_fractal::{FbmMethod, FbmSpec, FractalError, Schedule, Terrain, TerrainParams};
use texfrac_framebuffer::{Framebuffer, PngEncoding, write_atomically};
use texfrac_meshio::{MeshFormat, write_mesh};
use texfrac_render::{Cancel, Control, RenderError, Renderer, Step};
use texfrac_scene::{FIGURES, Scene, SceneError, figure, load_scene};

use plots::PLOTS;

/// Set by the first Ctrl-C (SIGINT/SIGTERM); a second one exits at once.
static INTERRUPTED: Cancel = Cancel::new();

/// `--quiet`: no "wrote" and timing lines.
static QUIET: AtomicBool = AtomicBool::new(false);

/// A line for stderr about what was done (silenced by `--quiet`).
fn note(line: &str) {
    if !QUIET.load(Ordering::Relaxed) {
        say(line);
    }
}

/// Writes `line` to stderr. A closed stderr (`texfrac render ... 2>&1 | head -1`) is not
/// a reason to stop: the command goes on to write its files and exits as it would have.
fn say(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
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
        /// Variance schedule of midpoint displacement (default exact: traces are measured
        /// against fBm's statistics; `texfrac terrain` defaults to the paper's, whose
        /// figures it draws).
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
        /// Write this run as the baseline in --baseline DIR instead (a scene that
        /// measures as stored, within the tolerances, keeps its stored entry).
        #[arg(long)]
        update_baseline: bool,
        /// Also write the checks as JUnit XML (one test case a scene and check).
        #[arg(long, value_name = "FILE")]
        junit: Option<PathBuf>,
    },
    /// Write a fractal terrain (the paper's triangle midpoint subdivision): one mesh
    /// (--out FILE.obj or .ply, up to level 12), or with --tile a tile set of any level
    /// (--out DIR: heightmaps or meshes and a tiles.json index), or check a tile set
    /// (`texfrac terrain check DIR...`).
    #[command(
        args_conflicts_with_subcommands = true,
        subcommand_negates_reqs = true,
        after_long_help = TERRAIN_HELP
    )]
    Terrain {
        #[command(subcommand)]
        action: Option<TerrainAction>,
        #[command(flatten)]
        args: TerrainArgs,
    },
}

/// Why `terrain` and `fbm` default to different schedules, and how tiles are laid out.
const TERRAIN_HELP: &str = "\
Schedules: `terrain` defaults to the paper's schedule, since its figures and golden images \
are the paper's terrain; `fbm` defaults to the exact one, since its traces are measured \
against fBm's statistics. Pass --schedule to choose either for either.

Tiles: vertex (x, z) of level L lies at world (x, z) * size / 2^L; root square (0, 0) is \
[0, size] x [0, size] (the single-mesh output is centred on the origin instead). Each \
tile is computed from its own ancestry, so tiles from several runs (--extent) fit \
together; `texfrac terrain check DIR...` checks that they do.";

/// `texfrac terrain` settings.
#[derive(clap::Args)]
struct TerrainArgs {
    /// Hurst exponent, in (0, 1): smaller is rougher (surface dimension 3 - h).
    #[arg(long, allow_negative_numbers = true, required = true)]
    h: Option<f64>,
    /// Subdivision levels L: 2 x 4^L triangles, (2^L + 1)^2 vertices (up to 12 as one
    /// mesh, 32 in tiles).
    #[arg(long, required = true)]
    levels: Option<u32>,
    /// Seed: the same seed gives the same mesh, bit for bit, on any thread count.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Height scale, world units.
    #[arg(long, default_value_t = 0.25, allow_negative_numbers = true)]
    sigma: f64,
    /// Side of a root square, world units (the single mesh is centred on the origin).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    size: f64,
    /// Variance schedule: the paper's (l/2)^(2h) (the default: the paper's figures), or
    /// the exact conditional variance (the default of `texfrac fbm`; see --help).
    #[arg(long, value_enum, default_value = "paper")]
    schedule: ScheduleArg,
    /// Raise everything below this height to it (a flat sea, so coastlines show).
    #[arg(long, allow_negative_numbers = true)]
    sea_level: Option<f64>,
    /// Output: a mesh file (.obj or .ply), or with --tile a new folder.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Write a tile set of tiles CELLS cells a side instead of one mesh.
    #[arg(long, value_name = "CELLS")]
    tile: Option<usize>,
    /// Tile format: png16, exr, tiff (GeoTIFF) heightmaps; glb, obj, ply meshes.
    #[arg(long, default_value = "png16", requires = "tile")]
    format: String,
    /// Also write this many coarser levels of detail, each the exact subsample of the one
    /// below.
    #[arg(long, default_value_t = 0, requires = "tile")]
    lod: u32,
    /// The window of level L to write, in vertex indices: first x, first z, cells along x
    /// and z (default: root square (0, 0), 0 0 2^L 2^L).
    #[arg(long, num_args = 4, value_names = ["X0", "Z0", "NX", "NZ"], allow_negative_numbers = true, requires = "tile")]
    extent: Option<Vec<i64>>,
    /// Heights the png16 codes span (default: the terrain's, 8 standard deviations of a
    /// height either side of 0, the same for every part written with --extent); for glb,
    /// the range that sets the height step (default: the part's own heights).
    #[arg(long, num_args = 2, value_names = ["LO", "HI"], allow_negative_numbers = true, requires = "tile")]
    height_range: Option<Vec<f64>>,
    /// glb: hang a skirt DEPTH world units deep from each tile's border (hides cracks
    /// between levels of detail).
    #[arg(
        long,
        value_name = "DEPTH",
        allow_negative_numbers = true,
        requires = "tile"
    )]
    skirts: Option<f64>,
    /// glb: the compressed form (KHR_mesh_quantization: 16-bit positions, 8-bit normals).
    #[arg(long, requires = "tile")]
    glb_quantize: bool,
    /// tiff: a projected CRS in metres, EPSG:N, instead of the local engineering CRS.
    #[arg(long, value_name = "EPSG:N", requires = "tile")]
    crs: Option<String>,
    /// tiff: the map easting and northing of the world origin (x, z) = (0, 0).
    #[arg(
        long,
        value_name = "X,Z",
        allow_hyphen_values = true,
        requires = "tile"
    )]
    origin: Option<String>,
}

/// `texfrac terrain` subcommands.
#[derive(Subcommand)]
enum TerrainAction {
    /// Check tile sets read back from disk: shared edges between neighbouring tiles and
    /// levels of detail against each other, bit for bit. Several folders are checked as
    /// one set (parts written by several runs). Exit status 0 when all match, 1 on a
    /// mismatch, 2 when a folder cannot be read.
    Check {
        /// Tile set folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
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
        say(&format!(
            "texfrac: warning: Ctrl-C will not stop renders cleanly: {e}"
        ));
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
        Command::Terrain { action, args } => match action {
            Some(TerrainAction::Check { dirs }) => terrain_check(&dirs),
            None => terrain(args),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            say(&format!("texfrac: error: {}", f.message));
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
            let width = FIGURES.iter().map(|f| f.name.len()).max().unwrap_or(0);
            let list: String = FIGURES
                .iter()
                .map(|f| format!("{:<width$}  {}\n", f.name, f.caption))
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
    let spec = FbmSpec {
        dim: a.dim,
        method: match a.method {
            MethodArg::Midpoint => FbmMethod::Midpoint,
            MethodArg::Exact => FbmMethod::Exact,
            MethodArg::Spectral => FbmMethod::Spectral,
        },
        schedule: a.schedule.map(Schedule::from),
        levels: a.levels,
        h: a.h,
        sigma: a.sigma,
        seed: a.seed,
    };
    let start = Instant::now();
    // Sizes are checked by the generators themselves, before they allocate.
    let values = spec.generate().map_err(|e| flag_error(&e))?;
    if INTERRUPTED.is_cancelled() {
        return Err(interrupted());
    }
    let width = spec.row_len();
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
        spec.describe(),
        start.elapsed().as_secs_f64()
    ));
    Ok(())
}

/// `texfrac terrain`: one mesh, or a tile set with `--tile`.
fn terrain(a: TerrainArgs) -> Result<(), Failure> {
    let (Some(h), Some(levels), Some(out)) = (a.h, a.levels, a.out.as_deref()) else {
        return Err(bad_input("--h, --levels and --out are required"));
    };
    let p = TerrainParams {
        levels,
        h,
        sigma: a.sigma,
        schedule: a.schedule.into(),
        seed: a.seed,
    };
    if !(a.size.is_finite() && a.size > 0.0) {
        return Err(bad_input(format!(
            "--size: must be positive and finite, got {}",
            a.size
        )));
    }
    if let Some(sea) = a.sea_level.filter(|s| !s.is_finite()) {
        return Err(bad_input(format!("--sea-level: must be finite, got {sea}")));
    }
    match a.tile {
        Some(cells) => terrain_tiles(&a, p, cells, out),
        None => terrain_mesh(p, a.size, a.sea_level, out),
    }
}

fn terrain_mesh(
    p: TerrainParams,
    size: f64,
    sea_level: Option<f64>,
    out: &Path,
) -> Result<(), Failure> {
    let format = MeshFormat::from_path(out).map_err(|e| bad_input(e.to_string()))?;
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    check_output(out, &ext, "--out")?;
    let start = Instant::now();
    let mut t = Terrain::generate(&p).map_err(|e| flag_error(&e))?;
    if let Some(sea) = sea_level {
        t.flood(sea);
    }
    let (lo, hi) = t.range();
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

/// A progress bar of `len` units on a terminal, hidden elsewhere.
fn progress_bar(len: u64, label: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() || QUIET.load(Ordering::Relaxed) {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {percent}%, {eta} left")
            .expect("static template")
            .progress_chars("=> "),
    );
    b.set_prefix(label.to_owned());
    b
}

/// The process's peak resident memory (`VmHWM`), bytes, where Linux reports it.
fn peak_resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

fn terrain_tiles(
    a: &TerrainArgs,
    p: TerrainParams,
    cells: usize,
    out: &Path,
) -> Result<(), Failure> {
    use texfrac_tiles::{TileError, TileSetSpec, write_tile_set};
    // A file's extension: the user meant one file, which a tile set is not.
    const FILE_EXTENSIONS: &[&str] = &[
        "png", "exr", "tif", "tiff", "glb", "gltf", "obj", "ply", "json", "toml",
    ];
    if let Some(ext) = out
        .extension()
        .filter(|e| FILE_EXTENSIONS.contains(&e.to_string_lossy().to_lowercase().as_str()))
    {
        return Err(bad_input(format!(
            "--out: with --tile, {} names the folder of the tile set, so it takes no file \
             extension (`.{}`); choose the tiles' format with --format",
            out.display(),
            ext.to_string_lossy()
        )));
    }
    let format = a
        .format
        .parse()
        .map_err(|e: String| bad_input(format!("--format: {e}")))?;
    let mut spec = TileSetSpec::new(p, format, cells);
    spec.root_size = a.size;
    spec.lod = a.lod;
    spec.sea_level = a.sea_level;
    if let Some(e) = &a.extent {
        let (Ok(nx), Ok(nz)) = (usize::try_from(e[2]), usize::try_from(e[3])) else {
            return Err(bad_input(format!(
                "--extent: NX and NZ must not be negative, got {} {}",
                e[2], e[3]
            )));
        };
        spec.extent = texfrac_fractal::TileWindow {
            x0: e[0],
            z0: e[1],
            nx,
            nz,
        };
    }
    spec.height_range = a.height_range.as_ref().map(|r| (r[0], r[1]));
    spec.skirts = a.skirts;
    spec.glb_quantized = a.glb_quantize;
    spec.map = map_place(a.crs.as_deref(), a.origin.as_deref())?;
    let total: u64 = (0..=spec.lod)
        .map(|k| ((spec.extent.nx >> k) as u64 + 1) * ((spec.extent.nz >> k) as u64 + 1))
        .sum();
    let bar = progress_bar(total, "tiles");
    let start = Instant::now();
    let result = write_tile_set(&spec, out, &|v| bar.inc(v), &|| INTERRUPTED.is_cancelled());
    bar.finish_and_clear();
    let (index, report) = result.map_err(|e| match e {
        TileError::Cancelled => interrupted(),
        TileError::Spec { field, reason } => {
            bad_input(format!("--{}: {reason}", field.replace('_', "-")))
        }
        TileError::Exists { .. } => bad_input(format!("--out: {e}")),
        other => failed(other.to_string()),
    })?;
    let secs = start.elapsed().as_secs_f64();
    let (lo, hi) = index
        .levels
        .iter()
        .flat_map(|l| &l.tiles)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
            (lo.min(t.min), hi.max(t.max))
        });
    let peak = peak_resident_bytes().map_or("unknown".into(), |b| {
        format!("{:.0} MiB", b as f64 / (1u64 << 20) as f64)
    });
    note(&format!(
        "wrote {}: {} tiles, {} vertices at levels {}, heights {lo:.4} to {hi:.4}; {:.1} s, {:.1} M vertices/s, peak resident {peak}",
        out.display(),
        report.tiles,
        report.vertices,
        index
            .levels
            .iter()
            .map(|l| l.level.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        secs,
        report.vertices as f64 / secs / 1e6,
    ));
    if report.clamped > 0 {
        let remedy = if spec.height_range.is_some() {
            "widen --height-range"
        } else {
            "give --height-range"
        };
        say(&format!(
            "texfrac: warning: {} heights fell outside the png16 range and were clamped to it ({remedy})",
            report.clamped
        ));
    }
    Ok(())
}

/// `--crs EPSG:N` and `--origin X,Z`.
fn map_place(crs: Option<&str>, origin: Option<&str>) -> Result<texfrac_tiles::MapPlace, Failure> {
    let epsg = crs
        .map(|c| {
            c.strip_prefix("EPSG:")
                .or_else(|| c.strip_prefix("epsg:"))
                .and_then(|n| n.parse::<u16>().ok())
                .ok_or_else(|| bad_input(format!("--crs: expected EPSG:N, got `{c}`")))
        })
        .transpose()?;
    let origin = origin
        .map(|o| {
            let parts: Vec<Option<f64>> = o.split(',').map(|v| v.trim().parse().ok()).collect();
            match parts[..] {
                [Some(x), Some(z)] => Ok((x, z)),
                _ => Err(bad_input(format!(
                    "--origin: expected two numbers X,Z, got `{o}`"
                ))),
            }
        })
        .transpose()?;
    Ok(texfrac_tiles::MapPlace {
        epsg,
        origin: origin.unwrap_or((0.0, 0.0)),
    })
}

/// `texfrac terrain check`: exit 0 when every shared vertex matches, 1 on a mismatch, 2
/// when a tile set cannot be read.
fn terrain_check(dirs: &[PathBuf]) -> Result<(), Failure> {
    let start = Instant::now();
    let report =
        texfrac_tiles::check_tile_sets(dirs, &|_| {}).map_err(|e| bad_input(e.to_string()))?;
    let peak = peak_resident_bytes().map_or("unknown".into(), |b| {
        format!("{:.0} MiB", b as f64 / (1u64 << 20) as f64)
    });
    let mut text = format!(
        "{} tiles: {} shared edges, {} edge vertices, {} mismatched; {} level-of-detail vertices, {} mismatched ({:.1} s, peak resident {peak})\n",
        report.tiles,
        report.edges,
        report.edge_vertices,
        report.edge_mismatches,
        report.lod_vertices,
        report.lod_mismatches,
        start.elapsed().as_secs_f64()
    );
    for d in &report.described {
        text.push_str(&format!("  {d}\n"));
    }
    print_out(&text)?;
    if report.is_clean() {
        Ok(())
    } else {
        Err(failed(
            "the tile sets do not match along the edges or levels listed",
        ))
    }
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
    let mitsuba = a
        .mitsuba
        .map(|m| {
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
            texfrac_export::to_mitsuba(&scene, &opt)
                .map(|export| (m, export))
                .map_err(|e| bad_input(format!("the scene cannot be exported to Mitsuba:\n{e}")))
        })
        .transpose()?;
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
