//! `tiles.json`: what a tile set holds, read back with the place of every error.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use texfrac_fractal::{Schedule, TerrainParams, TileWindow};

use super::{TileError, TileFormat};

/// The index file's name inside a tile set's folder.
pub const INDEX_FILE: &str = "tiles.json";

/// The version of the index layout this crate writes and reads.
pub const INDEX_VERSION: u32 = 1;

/// The terrain a tile set was cut from: with the level and the window of each tile, enough
/// to make any of its tiles again, bit for bit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainRecord {
    /// Seed.
    pub seed: u64,
    /// Hurst exponent.
    pub h: f64,
    /// Height scale, in root sides (heights are `sigma` times those of a unit square).
    pub sigma: f64,
    /// Variance schedule, `paper` or `exact`.
    pub schedule: String,
    /// Heights below this were raised to it (a flat sea).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea_level: Option<f64>,
}

impl TerrainRecord {
    /// The generator's parameters at grid level `levels`.
    pub fn params(&self, levels: u32) -> Result<TerrainParams, String> {
        let schedule: Schedule = self.schedule.parse()?;
        Ok(TerrainParams {
            levels,
            h: self.h,
            sigma: self.sigma,
            schedule,
            seed: self.seed,
        })
    }
}

/// How 16-bit codes map to heights: `height = offset + scale * code`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quantisation {
    /// World units a code.
    pub scale: f64,
    /// Height of code 0, world units.
    pub offset: f64,
}

impl Quantisation {
    /// The code nearest `height`, and whether it had to be clamped into `0..=65535`.
    pub fn encode(&self, height: f64) -> (u16, bool) {
        let c = ((height - self.offset) / self.scale).round();
        (c.clamp(0.0, 65535.0) as u16, !(0.0..=65535.0).contains(&c))
    }

    /// The height of `code`.
    pub fn decode(&self, code: u16) -> f64 {
        self.offset + self.scale * f64::from(code)
    }
}

/// One tile: its file and its window on its level's grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TileEntry {
    /// File, relative to the tile set's folder.
    pub file: String,
    /// First vertex along x.
    pub x0: i64,
    /// First vertex along z.
    pub z0: i64,
    /// Cells along x.
    pub nx: usize,
    /// Cells along z.
    pub nz: usize,
    /// Lowest stored height (world units, as read back).
    pub min: f64,
    /// Highest stored height.
    pub max: f64,
}

impl TileEntry {
    /// The tile's window.
    pub fn window(&self) -> TileWindow {
        TileWindow {
            x0: self.x0,
            z0: self.z0,
            nx: self.nx,
            nz: self.nz,
        }
    }
}

/// One level of detail: the tiles that cover the extent at that level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelRecord {
    /// Grid level below the root squares.
    pub level: u32,
    /// The tiles.
    pub tiles: Vec<TileEntry>,
}

/// A tile set's index, `tiles.json`. Vertex `(x, z)` of level `l` lies at world
/// `(x, z) * root_size / 2^l`; `y` is up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TileSetIndex {
    /// [`INDEX_VERSION`].
    pub format_version: u32,
    /// What wrote it.
    pub generator: String,
    /// The terrain.
    pub terrain: TerrainRecord,
    /// World units a root square's side.
    pub root_size: f64,
    /// The files' format.
    pub format: TileFormat,
    /// Cells along a tile's side (tiles at the extent's far edges may be narrower).
    pub tile_cells: usize,
    /// The 16-bit code's meaning (`png16` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantisation: Option<Quantisation>,
    /// `glb` only: stored heights are whole multiples of this (a power of two) from each
    /// tile's base height, its node's translation, so neighbours agree bit for bit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_step: Option<f64>,
    /// The levels of detail, finest first.
    pub levels: Vec<LevelRecord>,
}

impl TileSetIndex {
    /// Reads and checks `dir/tiles.json`.
    pub fn read(dir: &Path) -> Result<TileSetIndex, TileError> {
        let path = dir.join(INDEX_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| TileError::Io {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        Self::parse(&text, &path)
    }

    /// Parses and checks an index's text (`path` names it in errors).
    pub fn parse(text: &str, path: &Path) -> Result<TileSetIndex, TileError> {
        let mut de = serde_json::Deserializer::from_str(text);
        let index: TileSetIndex = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let inner = e.inner();
            TileError::Index {
                path: path.to_path_buf(),
                line: inner.line(),
                column: inner.column(),
                field: e.path().to_string(),
                reason: strip_position(&inner.to_string()),
            }
        })?;
        index.check().map_err(|(field, reason)| {
            let (line, column) = locate(text, &field);
            TileError::Index {
                path: path.to_path_buf(),
                line,
                column,
                field,
                reason,
            }
        })?;
        Ok(index)
    }

    /// Checks what the types alone do not: `(field, reason)` of the first problem.
    fn check(&self) -> Result<(), (String, String)> {
        let bad = |field: &str, reason: String| Err((field.to_string(), reason));
        if self.format_version != INDEX_VERSION {
            return bad(
                "format_version",
                format!(
                    "{} is not {INDEX_VERSION}, the version this texfrac reads",
                    self.format_version
                ),
            );
        }
        if let Err(e) = self.terrain.params(1).and_then(|p| {
            texfrac_fractal::Tile::generate(&p, TileWindow::square(0, 0, 1))
                .map(|_| ())
                .map_err(|e| format!("{}: {e}", e.field()))
        }) {
            return bad("terrain", e);
        }
        if !(self.root_size.is_finite() && self.root_size > 0.0) {
            return bad(
                "root_size",
                format!("must be positive and finite, got {}", self.root_size),
            );
        }
        if self.tile_cells == 0 {
            return bad("tile_cells", "must be at least 1".into());
        }
        match (self.format, self.quantisation) {
            (TileFormat::Png16, None) => return bad("quantisation", "png16 tiles need one".into()),
            (TileFormat::Png16, Some(q))
                if !(q.scale.is_finite() && q.scale > 0.0 && q.offset.is_finite()) =>
            {
                return bad(
                    "quantisation",
                    format!("scale must be positive and offset finite, got {q:?}"),
                );
            }
            _ => {}
        }
        if let Some(step) = self.height_step.filter(|s| !(s.is_finite() && *s > 0.0)) {
            return bad(
                "height_step",
                format!("must be positive and finite, got {step}"),
            );
        }
        if self.levels.is_empty() {
            return bad("levels", "holds no level".into());
        }
        for (l, level) in self.levels.iter().enumerate() {
            if self.levels[..l].iter().any(|o| o.level == level.level) {
                return bad(
                    &format!("levels[{l}].level"),
                    format!("level {} is listed twice", level.level),
                );
            }
            let at = |k: usize, f: &str| format!("levels[{l}].tiles[{k}].{f}");
            if level.level == 0 || level.level > texfrac_fractal::MAX_TILE_LEVELS {
                return bad(
                    &format!("levels[{l}].level"),
                    format!("must be 1 to {}", texfrac_fractal::MAX_TILE_LEVELS),
                );
            }
            for (k, t) in level.tiles.iter().enumerate() {
                let p = Path::new(&t.file);
                if t.file.is_empty()
                    || p.is_absolute()
                    || p.components()
                        .any(|c| !matches!(c, std::path::Component::Normal(_)))
                {
                    return bad(
                        &at(k, "file"),
                        format!("`{}` is not a plain path inside the folder", t.file),
                    );
                }
                if t.nx == 0 || t.nz == 0 || t.nx > self.tile_cells || t.nz > self.tile_cells {
                    return bad(
                        &at(k, "nx"),
                        format!(
                            "a tile is 1 to tile_cells = {} cells a side, got {} x {}",
                            self.tile_cells, t.nx, t.nz
                        ),
                    );
                }
                if !(t.min.is_finite() && t.max.is_finite() && t.min <= t.max) {
                    return bad(
                        &at(k, "min"),
                        format!("min {} and max {} are not a range", t.min, t.max),
                    );
                }
            }
        }
        Ok(())
    }

    /// The file of a tile, under the tile set's folder `dir`.
    pub fn tile_path(dir: &Path, tile: &TileEntry) -> PathBuf {
        dir.join(&tile.file)
    }

    /// Vertices in the tile set, every level.
    pub fn vertices(&self) -> u64 {
        self.levels
            .iter()
            .flat_map(|l| &l.tiles)
            .map(|t| (t.nx as u64 + 1) * (t.nz as u64 + 1))
            .sum()
    }

    /// The level with grid level `level`.
    pub fn level(&self, level: u32) -> Option<&LevelRecord> {
        self.levels.iter().find(|l| l.level == level)
    }
}

/// serde_json's message without its " at line L column C" (given apart).
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(k) => message[..k].to_string(),
        None => message.to_string(),
    }
}

/// The line and column (1-based) of `field` (a path such as `levels[0].tiles[2].file`)
/// in an index's text: each key found after the one before it, each array index found by
/// counting the array's elements. `(0, 0)` when it cannot be found.
fn locate(text: &str, field: &str) -> (usize, usize) {
    let bytes = text.as_bytes();
    let mut from = 0;
    for part in field.split('.') {
        let key = part.split('[').next().unwrap_or(part);
        match text[from..].find(&format!("\"{key}\"")) {
            Some(k) => from += k,
            None => return (0, 0),
        }
        for idx in part.split('[').skip(1) {
            let Ok(n) = idx.trim_end_matches(']').parse::<usize>() else {
                return (0, 0);
            };
            match nth_element(bytes, from, n) {
                Some(k) => from = k,
                None => return (0, 0),
            }
        }
    }
    let line = text[..from].matches('\n').count() + 1;
    let column = from - text[..from].rfind('\n').map_or(0, |k| k + 1) + 1;
    (line, column)
}

/// Where the `n`-th element of the first array at or after `from` starts.
fn nth_element(bytes: &[u8], from: usize, n: usize) -> Option<usize> {
    let open = from + bytes[from..].iter().position(|&b| b == b'[')?;
    // `depth` counts brackets inside the array's own.
    let (mut depth, mut count, mut in_string, mut escaped) = (0usize, 0usize, false, false);
    for (k, &b) in bytes.iter().enumerate().skip(open + 1) {
        if in_string {
            match b {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => in_string = false,
                _ => {}
            }
            continue;
        }
        if depth == 0 && count == n && !b.is_ascii_whitespace() && b != b',' && b != b']' {
            return Some(k);
        }
        match b {
            b'"' => in_string = true,
            b'[' | b'{' => depth += 1,
            b']' | b'}' if depth == 0 => return None,
            b']' | b'}' => depth -= 1,
            b',' if depth == 0 => count += 1,
            _ => {}
        }
    }
    None
}
