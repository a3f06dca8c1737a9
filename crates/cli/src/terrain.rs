//! `texfrac terrain`: a fractal terrain as one mesh or as a tile set, and `texfrac terrain
//! check`, which checks tile sets read back from disk.

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use texfrac_fractal::{Terrain, TerrainParams};
use texfrac_meshio::{MeshFormat, write_mesh};

use crate::fbm::{ScheduleArg, flag_error};
use crate::status::{
    Failure, INTERRUPTED, bad_input, check_output, failed, interrupted, note, print_out, say,
};

/// Why `terrain` and `fbm` default to different schedules, and how tiles are laid out.
const TERRAIN_HELP: &str = "\
Schedules: `terrain` defaults to the paper's schedule, since its figures and golden images \
are the paper's terrain; `fbm` defaults to the exact one, since its traces are measured \
against fBm's statistics. Pass --schedule to choose either for either.

Tiles: vertex (x, z) of level L lies at world (x, z) * size / 2^L; root square (0, 0) is \
[0, size] x [0, size] (the single-mesh output is centred on the origin instead). Each \
tile is computed from its own ancestry, so tiles from several runs (--extent) fit \
together; `texfrac terrain check DIR...` checks that they do.";

/// `texfrac terrain` settings, or its `check` subcommand.
#[derive(clap::Args)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    after_long_help = TERRAIN_HELP
)]
pub(crate) struct TerrainArgs {
    #[command(subcommand)]
    action: Option<TerrainAction>,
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
#[derive(clap::Subcommand)]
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

/// `texfrac terrain`: one mesh, a tile set with `--tile`, or `check`.
pub(crate) fn run(a: TerrainArgs) -> Result<(), Failure> {
    if let Some(TerrainAction::Check { dirs }) = &a.action {
        return terrain_check(dirs);
    }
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
    if !crate::status::progress_shown() {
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
