//! `tools/bench`: one table of ratios against peers measured in the same run (these
//! machines are shared and noisy, so every time is the best of three and every verdict a
//! ratio), also written as JSON (`target/bench/bench.json`).
//!
//! Rows:
//! - each figure at 512 x 512: texfrac's whole process (`texfrac render`) against POV-Ray's
//!   on the exported scene, at 1 sample a pixel (`-A`) and at 16 (`+A0.0 +AM1 +R4`: every
//!   pixel supersampled 4 x 4; texfrac `--spp 16`, stratified 4 x 4);
//! - at 16 samples, texfrac's render time in process against the trace time POV-Ray
//!   reports (the engines without start-up);
//! - the visible-priority renderer against the ray tracer on the Bezier figure;
//! - 10,000 random spheres at 512 x 512, 1 spp: the object BVH against the linear scan
//!   over the objects' bounds (same image, checked);
//! - scenes at scale (`scale.rs`, `tools/bench scale` alone): the whole process on 1,000 to
//!   1,000,000 spheres as `[[object]]` tables, each step's growth and POV-Ray at 10,000
//!   and 100,000; the million as one point set (time, bytes a sphere); with Embree, the
//!   BVH build against `rtcCommitScene` on a million spheres and a 2.1 M-triangle terrain
//!   (`builds.rs`); a forest of 10,000 instances of a 100,352-triangle mesh against the
//!   mesh drawn once (peak memory) and POV-Ray on its export (`instances.rs`);
//! - ray throughput against Embree 4 on one thread (`throughput.rs`): a
//!   level-10 terrain's random, camera and shadow rays (`rtcIntersect1`, `rtcOccluded1`),
//!   the camera's and the shadow rays by our packet path against `rtcIntersect8` and
//!   `rtcOccluded8` packets, 10,000 spheres (`SPHERE_POINT`: random rays, a camera's rays,
//!   and those by our packets against the same `rtcIntersect1` timing) and 10,000 mixed
//!   quadrics (our shapes as user geometry); `tools/bench rays` alone;
//! - terrain generation and the fBm generators (midpoint and exact 1-D, midpoint and
//!   spectral 2-D) at several sizes, each with its growth exponent (slope of log time
//!   against log work); `tools/bench fractal` alone;
//! - render time against pixel count (128^2 to 1024^2), with its exponent;
//! - parallel efficiency: 2 threads against 1 on every figure (one and two in turn, best
//!   of five each); `tools/bench threads` runs these and the renderers' row alone;
//! - the texture filters on every figure with textures or bumps (`filters.rs`): RMS and
//!   share over 8 codes against a 1024-sample render of the point-sampled scene, for
//!   texfrac filtered and point-sampled and POV-Ray at 1 and 16 samples, and the
//!   filters' cost against point lookups;
//! - terrain tile sets at levels 12, 14 and 16 (`tiles.rs`): vertices a second against the
//!   in-core terrain, peak resident memory, growth exponent; and `terrain check` of five
//!   1024-cell OBJ and PLY tiles against the same as glb (time and peak memory);
//! - a level-14 terrain computed by Dask on 1, 2 and 4 worker processes into a Zarr
//!   store against one process on the same cores (`dask.rs`).
//!
//! `texfrac-bench [TEXFRAC] [filters | tiles | rays | threads | dask | fractal | scale]` measures
//! (all rows, or one subset) and writes `target/bench/bench.json`; `texfrac-bench
//! --markdown` writes docs/benchmarks.md from that file (`markdown.rs`), with the
//! paragraph of `limits.rs` for every missed row.

#[cfg(feature = "embree")]
mod builds;
mod dask;
mod figures;
mod filters;
mod fractal;
mod instances;
mod limits;
mod markdown;
#[cfg(feature = "embree")]
mod rays;
mod row;
mod scale;
#[cfg(feature = "embree")]
mod throughput;
mod tiles;

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use row::Row;

#[derive(Parser)]
#[command(
    name = "texfrac-bench",
    about = "texfrac's performance table against its peers"
)]
struct Args {
    /// The texfrac binary whose whole process the figure and tile rows time.
    #[arg(default_value = "target/release/texfrac")]
    texfrac: PathBuf,
    /// Only these rows (default: every row).
    #[command(subcommand)]
    only: Option<Only>,
    /// Measure nothing: write docs/benchmarks.md from target/bench/bench.json.
    #[arg(long)]
    markdown: bool,
}

#[derive(Clone, Copy, Subcommand)]
enum Only {
    /// The texture-filter rows.
    Filters,
    /// The terrain tile-set rows.
    Tiles,
    /// The rows against Embree.
    Rays,
    /// 2 threads against 1, and visible priority against ray tracing.
    Threads,
    /// The Dask rows.
    Dask,
    /// The terrain and fBm generators' rows.
    Fractal,
    /// The rows of scenes at scale: many objects, BVH builds.
    Scale,
}

/// Without the `embree` feature nothing here links Embree: the rows against it are left
/// out, and the run says so.
#[cfg(not(feature = "embree"))]
mod rays {
    pub fn rows() -> Vec<crate::Row> {
        eprintln!(
            "bench: Embree throughput not measured: texfrac-bench was built without its \
             `embree` feature (tools/bench turns it on)"
        );
        Vec::new()
    }
}
#[cfg(not(feature = "embree"))]
mod builds {
    pub fn rows() -> Vec<crate::Row> {
        eprintln!("bench: BVH builds not measured: texfrac-bench was built without `embree`");
        Vec::new()
    }
}

const TABLE: &str = "target/bench/bench.json";
const PAGE: &str = "docs/benchmarks.md";

fn main() {
    let args = Args::parse();
    if args.markdown {
        return write_markdown();
    }
    let dir = PathBuf::from("target/bench");
    std::fs::create_dir_all(&dir).expect("target/bench");
    let rows = match args.only {
        None => every_row(&args.texfrac, &dir),
        Some(Only::Filters) => filters::rows(&dir),
        Some(Only::Tiles) => tiles::rows(&args.texfrac, &dir),
        Some(Only::Rays) => rays::rows(),
        Some(Only::Threads) => [vec![figures::renderer_row()], figures::thread_rows()].concat(),
        Some(Only::Dask) => dask::rows(),
        Some(Only::Fractal) => [fractal::terrain_rows(), fractal::fbm_rows()].concat(),
        Some(Only::Scale) => scale_rows(&args.texfrac, &dir),
    };
    row::report(&dir, rows);
}

/// The whole table, in the order it is printed.
fn every_row(texfrac: &Path, dir: &Path) -> Vec<Row> {
    let mut rows = figures::pov_rows(texfrac, dir);
    rows.push(figures::renderer_row());
    rows.push(figures::object_bvh_row());
    rows.extend(scale_rows(texfrac, dir));
    rows.extend(filters::rows(dir));
    rows.extend(rays::rows());
    rows.extend(fractal::terrain_rows());
    rows.extend(tiles::rows(texfrac, dir));
    rows.extend(dask::rows());
    rows.extend(fractal::fbm_rows());
    rows.push(figures::scaling_row());
    rows.extend(figures::thread_rows());
    rows
}

fn scale_rows(texfrac: &Path, dir: &Path) -> Vec<Row> {
    let points = scale::point_set_rows(texfrac, dir);
    let meshes = scale::large_mesh_rows(dir);
    [
        scale::object_rows(texfrac, dir),
        points,
        meshes,
        instances::rows(texfrac, dir),
        builds::rows(),
    ]
    .concat()
}

fn write_markdown() {
    let text = std::fs::read_to_string(TABLE)
        .unwrap_or_else(|e| panic!("{TABLE}: {e} (run tools/bench first)"));
    let table: row::Table = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{TABLE}: {e}"));
    std::fs::write(PAGE, markdown::page(&table)).unwrap_or_else(|e| panic!("{PAGE}: {e}"));
    eprintln!("wrote {PAGE} from {TABLE}");
}
