//! `texfrac`: render the figures of *Textures and Fractals* and scene files.
//!
//! Argument parsing, progress bars and reporting only; every computation lives in the
//! library crates. One module a subcommand, each with its `clap::Args` struct; the scene
//! a command names is read, and its `[render]` settings overridden, in `scene_file`. Exit
//! status: 0 on success, 2 for bad input (arguments, scene files), 1 when an output cannot
//! be written, 130 when interrupted (Ctrl-C: the render stops at once and nothing is
//! written; outputs are only ever replaced whole).

mod embree;
mod export;
mod fbm;
mod figures;
mod plots;
mod render;
mod report_dir;
mod scene;
mod scene_file;
mod status;
mod terrain;
mod verify;

use std::process::ExitCode;
use std::sync::atomic::Ordering;

use clap::{Parser, Subcommand};

use status::{INTERRUPTED, QUIET, say};

#[derive(Parser)]
#[command(
    name = "texfrac",
    version,
    about = "Reference renderer for the techniques of Cai Linong's \"Textures and Fractals\""
)]
struct Cli {
    /// Print no "wrote" and timing lines and no progress (errors and results still go out).
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render every figure of the paper (512x512) into a directory.
    Figures(figures::FiguresArgs),
    /// Print a built-in figure scene as TOML (a starting point for your own scenes).
    Scene(scene::SceneArgs),
    /// Render a scene file.
    Render(render::RenderArgs),
    /// Write fractional Brownian motion samples as CSV (1-D: one value per line, u evenly
    /// spaced over [0, 1]; 2-D: one grid row per line).
    Fbm(fbm::FbmArgs),
    /// Write a scene for POV-Ray 3.7 and Mitsuba 3 (one source of truth: the exporters
    /// read texfrac's scene model), textures, height tables and bumps included.
    Export(export::ExportArgs),
    /// Cross-validate the figures, or scene files, against external renderers and
    /// libraries; writes DIR/report.json and DIR/report.html. Exit 0 when every check
    /// holds, 1 when one falls outside its limit or got worse than the baseline, 2 for bad
    /// input or a missing or wrong-version peer.
    Verify(verify::VerifyArgs),
    /// Write a fractal terrain (the paper's triangle midpoint subdivision): one mesh
    /// (--out FILE.obj or .ply, up to level 12), or with --tile a tile set of any level
    /// (--out DIR: heightmaps or meshes and a tiles.json index), or check a tile set
    /// (`texfrac terrain check DIR...`).
    Terrain(terrain::TerrainArgs),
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
        Command::Figures(a) => figures::run(a),
        Command::Scene(a) => scene::run(a),
        Command::Render(a) => render::run(a),
        Command::Fbm(a) => fbm::run(a),
        Command::Export(a) => export::run(a),
        Command::Verify(a) => verify::run(a),
        Command::Terrain(a) => terrain::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            say(&format!("texfrac: error: {}", f.message));
            ExitCode::from(f.code)
        }
    }
}
