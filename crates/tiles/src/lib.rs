#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! Terrain tile sets on disk: a terrain's window cut into tiles that other tools read
//! (16-bit PNG, EXR and GeoTIFF heightmaps; binary glTF, OBJ and PLY meshes) by
//! [`write_tile_set`], the index ([`TileSetIndex`], `tiles.json`), a checker of shared
//! edges and levels of detail ([`check_tile_sets`]), and a shape that ray-traces a tile
//! set larger than memory ([`TileSetShape`]).
//!
//! Every tile is made from its own ancestry ([`crate::fractal::Tile`]), so tiles are
//! independent: they can be written in any order, on any number of threads or machines,
//! and neighbours share their edge vertices bit for bit, with no skirts.
//!
//! It must not depend on the scene model (`texfrac-scene`, which holds a tile set as one
//! of its shapes), the renderers, the exporters or the command line: they use tile sets,
//! never the other way. Mesh tiles are written and read through `texfrac-meshio`.

#![warn(missing_docs)]

use std::path::PathBuf;

mod check;
mod format;
mod glb;
mod index;
mod shape;
mod write;

pub use check::{CheckReport, check_tile_sets};
pub use format::{MapPlace, TIFF_NODATA, TILE_FORMATS, TileFormat, TilePlace, read_tile_heights};
pub use index::{
    INDEX_FILE, INDEX_VERSION, LevelRecord, Quantisation, TerrainRecord, TileEntry, TileSetIndex,
};
pub use shape::{DEFAULT_TILE_BUDGET, MAX_RENDERED_TRIANGLES, TileSetShape};
pub use write::{MAX_TILE_CELLS, MAX_TILES, TileSetSpec, WriteReport, write_tile_set};

/// The crates whose types this API holds (terrain parameters and windows; the shape and
/// its rays), re-exported for users of tile sets.
pub use {texfrac_fractal as fractal, texfrac_geometry as geometry};

/// Why a tile set could not be written, read or checked.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TileError {
    /// A file or folder could not be read or written.
    #[error("{}: {reason}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// `tiles.json` is malformed or holds a bad value.
    #[error("{}:{line}:{column}: {field}: {reason}", path.display())]
    Index {
        /// The index file.
        path: PathBuf,
        /// 1-based line (0 when unknown).
        line: usize,
        /// 1-based column (0 when unknown).
        column: usize,
        /// The field's path, as `levels[0].tiles[3].file`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A tile's file is not what the index says.
    #[error("{}: {reason}", path.display())]
    Tile {
        /// The tile's file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Tile sets that cannot be checked as one.
    #[error("{}: {reason}", path.display())]
    Mismatch {
        /// The index or tile at fault.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A bad value in what to write.
    #[error("{field}: {reason}")]
    Spec {
        /// The setting (the command line's flag without `--`).
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The output folder already holds something.
    #[error("{}: exists and is not empty (choose a new folder, or remove it)", path.display())]
    Exists {
        /// The folder.
        path: PathBuf,
    },
    /// Stopped on request.
    #[error("cancelled")]
    Cancelled,
}
