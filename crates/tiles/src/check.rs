//! Checking a tile set read back from disk: neighbouring tiles share their edge vertices
//! and each coarser level is the exact subsample of the finer one.

use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;
use texfrac_fractal::TileWindow;

use super::{TileEntry, TileError, TilePlace, TileSetIndex, read_tile_heights};

/// At most this many mismatches are described.
const DESCRIBED: usize = 20;

/// What a check found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CheckReport {
    /// Tiles read, every level.
    pub tiles: usize,
    /// Pairs of neighbouring tiles compared along their shared edge.
    pub edges: usize,
    /// Vertices compared on shared edges.
    pub edge_vertices: u64,
    /// Of those, how many differ between the two tiles.
    pub edge_mismatches: u64,
    /// Vertices of coarser levels compared with the finer level below them.
    pub lod_vertices: u64,
    /// Of those, how many differ.
    pub lod_mismatches: u64,
    /// The first mismatches, described.
    pub described: Vec<String>,
}

impl CheckReport {
    /// No mismatch anywhere.
    pub fn is_clean(&self) -> bool {
        self.edge_mismatches == 0 && self.lod_mismatches == 0
    }
}

/// One tile of the merged sets: where its file is.
#[derive(Clone, Debug)]
struct Placed {
    dir: PathBuf,
    level: u32,
    entry: TileEntry,
}

/// The tiles of one level by first vertex, and the sorted first vertices along each axis.
#[derive(Default)]
struct LevelTiles {
    by_corner: HashMap<(i64, i64), Placed>,
    xs: BTreeSet<i64>,
    zs: BTreeSet<i64>,
}

impl LevelTiles {
    /// The tile holding vertex `(x, z)` with it not on the tile's low edges unless it must
    /// be: the tile starting at or before `x` and `z`.
    fn holding(&self, x: i64, z: i64) -> Option<&Placed> {
        let tx = *self.xs.range(..=x).next_back()?;
        let tz = *self.zs.range(..=z).next_back()?;
        let t = self.by_corner.get(&(tx, tz))?;
        let w = t.entry.window();
        (x <= w.x0 + w.nx as i64 && z <= w.z0 + w.nz as i64).then_some(t)
    }
}

/// Reads the indexes of `dirs` (one tile set, or parts of one written on several machines)
/// and merges them: the terrains, root sizes, formats and quantisations must agree, and no
/// tile may be in two sets.
fn merge(dirs: &[PathBuf]) -> Result<(TileSetIndex, HashMap<u32, LevelTiles>), TileError> {
    let mut first: Option<TileSetIndex> = None;
    let mut levels: HashMap<u32, LevelTiles> = HashMap::new();
    for dir in dirs {
        let index = TileSetIndex::read(dir)?;
        if let Some(f) = &first {
            let differs = [
                ("terrain", f.terrain != index.terrain),
                ("root_size", f.root_size != index.root_size),
                ("format", f.format != index.format),
                ("quantisation", f.quantisation != index.quantisation),
                ("height_step", f.height_step != index.height_step),
            ];
            if let Some((field, _)) = differs.iter().find(|d| d.1) {
                let mut reason =
                    format!("its `{field}` differs from that of {}", dirs[0].display());
                if *field == "quantisation" {
                    // Parts whose png16 codes mean other heights cannot share an edge bit
                    // for bit: say how to write them so they do.
                    reason.push_str(
                        ": write every part with the same `--height-range LO HI` (or again \
                         with this texfrac's default range, the terrain's, which is the same \
                         for every part)",
                    );
                }
                if *field == "height_step" {
                    // A glb step follows the part's own heights unless a range fixes it.
                    reason.push_str(": write every part with the same `--height-range LO HI`");
                }
                return Err(TileError::Mismatch {
                    path: dir.join(super::INDEX_FILE),
                    reason,
                });
            }
        }
        for level in &index.levels {
            let l = levels.entry(level.level).or_default();
            for t in &level.tiles {
                let placed = Placed {
                    dir: dir.clone(),
                    level: level.level,
                    entry: t.clone(),
                };
                if let Some(old) = l.by_corner.insert((t.x0, t.z0), placed) {
                    return Err(TileError::Mismatch {
                        path: dir.join(&t.file),
                        reason: format!(
                            "level {} tile at ({}, {}) is also in {}",
                            level.level,
                            t.x0,
                            t.z0,
                            old.dir.display()
                        ),
                    });
                }
                l.xs.insert(t.x0);
                l.zs.insert(t.z0);
            }
        }
        first.get_or_insert(index);
    }
    Ok((first.expect("at least one folder"), levels))
}

/// Checks the tile sets in `dirs` as one: every pair of neighbouring tiles (same level,
/// touching along an edge) must store the same heights, bit for bit, on their shared edge,
/// and every vertex of a coarser level must equal the vertex at twice its indices on the
/// level below. `progress(tiles)` is called as tiles are read.
pub fn check_tile_sets(
    dirs: &[PathBuf],
    progress: &(dyn Fn(u64) + Sync),
) -> Result<CheckReport, TileError> {
    if dirs.is_empty() {
        return Err(TileError::Spec {
            field: "folders".into(),
            reason: "no tile set to check".into(),
        });
    }
    let (index, levels) = merge(dirs)?;
    let spacing: HashMap<u32, f64> = levels
        .keys()
        .map(|&l| (l, index.root_size / 2f64.powi(l as i32)))
        .collect();
    let read = |t: &Placed| {
        let h = read_tile_heights(
            &TileSetIndex::tile_path(&t.dir, &t.entry),
            index.format,
            &TilePlace {
                spacing: spacing[&t.level],
                window: t.entry.window(),
            },
            index.quantisation,
        );
        progress(1);
        h
    };
    let report = Mutex::new(CheckReport::default());
    let note = |line: String| {
        let mut r = report.lock().expect("no panic holds the report");
        if r.described.len() < DESCRIBED {
            r.described.push(line);
        }
    };
    let (edge_vertices, edge_bad, lod_vertices, lod_bad) = (
        AtomicU64::new(0),
        AtomicU64::new(0),
        AtomicU64::new(0),
        AtomicU64::new(0),
    );
    let mut edges = 0;
    for (&level, tiles) in &levels {
        // Edges: each tile's right and bottom borders against its neighbours'.
        let borders: HashMap<(i64, i64), Borders> = tiles
            .by_corner
            .par_iter()
            .map(|(&k, t)| read(t).map(|h| (k, Borders::of(&h, t.entry.window()))))
            .collect::<Result<_, _>>()?;
        for (&(x0, z0), b) in &borders {
            let w = tiles.by_corner[&(x0, z0)].entry.window();
            let pairs = [
                ((x0 + w.nx as i64, z0), &b.right, Side::Left, "right"),
                ((x0, z0 + w.nz as i64), &b.bottom, Side::Top, "bottom"),
            ];
            for (key, mine, theirs, side) in pairs {
                let Some(n) = borders.get(&key) else { continue };
                edges += 1;
                let other = match theirs {
                    Side::Left => &n.left,
                    Side::Top => &n.top,
                };
                edge_vertices.fetch_add(mine.len().min(other.len()) as u64, Ordering::Relaxed);
                let length_differs = mine.len() != other.len();
                let bad = mine
                    .iter()
                    .zip(other)
                    .filter(|(a, b)| a.to_bits() != b.to_bits())
                    .count()
                    + usize::from(length_differs);
                if bad > 0 {
                    edge_bad.fetch_add(bad as u64, Ordering::Relaxed);
                    let (a, c) = (
                        &tiles.by_corner[&(x0, z0)].entry.file,
                        &tiles.by_corner[&key].entry.file,
                    );
                    note(format!(
                        "level {level}: {a} and {c} differ at {bad} vertices of {a}'s {side} edge"
                    ));
                }
            }
        }
        // Levels of detail: this level against the next finer one.
        let Some(finer) = levels.get(&(level + 1)) else {
            continue;
        };
        tiles
            .by_corner
            .par_iter()
            .try_for_each(|(_, t)| -> Result<(), TileError> {
                let coarse = read(t)?;
                let w = t.entry.window();
                let mut loaded: HashMap<(i64, i64), Vec<f64>> = HashMap::new();
                let (mut compared, mut bad) = (0u64, 0u64);
                for j in 0..w.depth() {
                    for i in 0..w.width() {
                        let (x, z) = (2 * (w.x0 + i as i64), 2 * (w.z0 + j as i64));
                        let Some(f) = finer.holding(x, z) else {
                            continue;
                        };
                        let fw = f.entry.window();
                        let key = (fw.x0, fw.z0);
                        if let std::collections::hash_map::Entry::Vacant(e) = loaded.entry(key) {
                            e.insert(read(f)?);
                        }
                        let fine = &loaded[&key];
                        let v = fine[(z - fw.z0) as usize * fw.width() + (x - fw.x0) as usize];
                        compared += 1;
                        if v.to_bits() != coarse[j * w.width() + i].to_bits() {
                            bad += 1;
                        }
                    }
                }
                lod_vertices.fetch_add(compared, Ordering::Relaxed);
                if bad > 0 {
                    lod_bad.fetch_add(bad, Ordering::Relaxed);
                    note(format!(
                        "level {level}: {} differs from level {} at {bad} of {compared} vertices",
                        t.entry.file,
                        level + 1
                    ));
                }
                Ok(())
            })?;
    }
    let mut r = report.into_inner().expect("no panic holds the report");
    r.tiles = levels.values().map(|l| l.by_corner.len()).sum();
    r.edges = edges;
    r.edge_vertices = edge_vertices.into_inner();
    r.edge_mismatches = edge_bad.into_inner();
    r.lod_vertices = lod_vertices.into_inner();
    r.lod_mismatches = lod_bad.into_inner();
    r.described.sort();
    Ok(r)
}

/// The border of a neighbour that meets this tile's right or bottom one.
enum Side {
    Left,
    Top,
}

/// A tile's four borders.
struct Borders {
    left: Vec<f64>,
    right: Vec<f64>,
    top: Vec<f64>,
    bottom: Vec<f64>,
}

impl Borders {
    fn of(h: &[f64], w: TileWindow) -> Borders {
        let (nx, wd) = (w.width(), w.depth());
        Borders {
            left: (0..wd).map(|j| h[j * nx]).collect(),
            right: (0..wd).map(|j| h[j * nx + nx - 1]).collect(),
            top: h[..nx].to_vec(),
            bottom: h[(wd - 1) * nx..].to_vec(),
        }
    }
}
