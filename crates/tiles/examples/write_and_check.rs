//! Writes a small tile set (a level-8 terrain in 64 x 64-cell tiles, one coarser level) in
//! every format under a folder, then checks each: `cargo run -p texfrac-tiles --example
//! write_and_check -- FOLDER` (FOLDER must not exist or be empty).

use std::path::PathBuf;

use texfrac_tiles::fractal::{Schedule, TerrainParams};
use texfrac_tiles::{TILE_FORMATS, TileSetSpec, check_tile_sets, write_tile_set};

fn main() {
    let Some(root) = std::env::args().nth(1).map(PathBuf::from) else {
        eprintln!("usage: write_and_check FOLDER");
        std::process::exit(2);
    };
    let terrain = TerrainParams {
        levels: 8,
        h: 0.8,
        sigma: 0.3,
        schedule: Schedule::Paper,
        seed: 3,
    };
    for format in TILE_FORMATS {
        let dir = root.join(format.name());
        let spec = TileSetSpec {
            lod: 1,
            ..TileSetSpec::new(terrain, format, 64)
        };
        let (index, report) = write_tile_set(&spec, &dir, &|_| {}, &|| false)
            .unwrap_or_else(|e| fail(&e.to_string()));
        let check = check_tile_sets(std::slice::from_ref(&dir), &|_| {})
            .unwrap_or_else(|e| fail(&e.to_string()));
        println!(
            "{}: {} tiles in {} levels, {} shared edges, {}",
            dir.display(),
            report.tiles,
            index.levels.len(),
            check.edges,
            if check.is_clean() {
                "clean"
            } else {
                "MISMATCHED"
            }
        );
    }
}

fn fail(reason: &str) -> ! {
    eprintln!("write_and_check: {reason}");
    std::process::exit(1);
}
