//! A tile set as one shape to ray-trace: a BVH over blocks of its tiles, each block's mesh
//! built when a ray first reaches it and dropped, least recently used first, past a memory
//! budget.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use texfrac_fractal::{TileWindow, grid_triangles};
use texfrac_geometry::{
    Aabb, BasicHit, Bvh, Hit, Part, Parts, Ray, Shape, SurfacePoint, TriangleMesh,
};

use super::{TileEntry, TileError, TilePlace, TileSetIndex, read_tile_heights};

/// Bytes of block meshes and read tiles a [`TileSetShape`] keeps by default.
pub const DEFAULT_TILE_BUDGET: u64 = 2 << 30;

/// Most triangles a tile set can have to be rendered: a hit names its triangle by one
/// `u32` across the whole set.
pub const MAX_RENDERED_TRIANGLES: u64 = u32::MAX as u64;

/// Cells along a block's side: small enough that a ray passing near the ground builds
/// little it does not hit, large enough that a block's quadtree pays.
const BLOCK_CELLS: usize = 32;

/// Loaded values by slot, dropped least recently used first past a byte budget.
#[derive(Debug)]
struct Lru<T> {
    slots: Vec<Mutex<Option<Arc<T>>>>,
    last_used: Vec<AtomicU64>,
    bytes: Vec<AtomicU64>,
    clock: AtomicU64,
    held: AtomicU64,
    budget: u64,
    evicting: Mutex<()>,
}

impl<T> Lru<T> {
    fn new(n: usize, budget: u64) -> Self {
        Lru {
            slots: (0..n).map(|_| Mutex::new(None)).collect(),
            last_used: (0..n).map(|_| AtomicU64::new(0)).collect(),
            bytes: (0..n).map(|_| AtomicU64::new(0)).collect(),
            clock: AtomicU64::new(0),
            held: AtomicU64::new(0),
            budget,
            evicting: Mutex::new(()),
        }
    }

    /// Slot `k`'s value, made by `load` (value and bytes) when it is not held. One thread
    /// loads a slot while others wanting it wait; other slots load in parallel.
    fn get<E>(&self, k: usize, load: impl FnOnce() -> Result<(T, u64), E>) -> Result<Arc<T>, E> {
        let now = self.clock.fetch_add(1, Ordering::Relaxed);
        self.last_used[k].store(now, Ordering::Relaxed);
        let value = {
            let mut slot = self.slots[k].lock().expect("no panic holds a slot");
            if let Some(v) = slot.as_ref() {
                return Ok(v.clone());
            }
            let (v, bytes) = load()?;
            let v = Arc::new(v);
            self.bytes[k].store(bytes, Ordering::Relaxed);
            self.held.fetch_add(bytes, Ordering::Relaxed);
            *slot = Some(v.clone());
            v
        };
        self.evict(k);
        Ok(value)
    }

    /// Past the budget, drops the least recently used values but `keep` until a quarter
    /// of the budget is free again: one scan and sort of the held slots pays for many
    /// loads. One thread evicts at a time; the others go on.
    fn evict(&self, keep: usize) {
        if self.held.load(Ordering::Relaxed) <= self.budget {
            return;
        }
        let Ok(_evicting) = self.evicting.try_lock() else {
            return;
        };
        let mut held: Vec<(u64, usize)> = (0..self.slots.len())
            .filter(|&k| k != keep && self.bytes[k].load(Ordering::Relaxed) > 0)
            .map(|k| (self.last_used[k].load(Ordering::Relaxed), k))
            .collect();
        held.sort_unstable();
        for (_, k) in held {
            if self.held.load(Ordering::Relaxed) <= self.budget - self.budget / 4 {
                break;
            }
            if self.slots[k]
                .lock()
                .expect("no panic holds a slot")
                .take()
                .is_some()
            {
                self.held
                    .fetch_sub(self.bytes[k].swap(0, Ordering::Relaxed), Ordering::Relaxed);
            }
        }
    }
}

/// A block of a tile: its cells' window and the tile it is cut from.
#[derive(Clone, Copy, Debug)]
struct Block {
    tile: usize,
    window: TileWindow,
}

/// One level of a tile set as a [`Shape`]: vertex `(x, z)` at world
/// `(x, height, z) * spacing` (`spacing = root_size / 2^level`), so the set's own
/// coordinates, which a scene's transform places. Rays walk a BVH over blocks of 32 x 32
/// cells (their boxes found when the set is opened, by reading every tile once) front to
/// back, and each block's mesh through its height-field quadtree, so a tile set renders
/// exactly as one mesh of the same grid would. Shaded with face normals (a tile's file
/// holds no neighbour heights for vertex normals).
///
/// A block's mesh is built when a ray first meets its box, from its tile's heights (read
/// again when they were dropped); past `budget` bytes (a quarter of it for read tiles) the
/// least recently used are dropped, so a terrain larger than memory can still be
/// rendered. A tile that cannot be read is kept as an error ([`TileSetShape::failure`])
/// and hit by nothing, so renderers can refuse the image.
#[derive(Debug)]
pub struct TileSetShape {
    dir: PathBuf,
    index: TileSetIndex,
    tiles: Vec<TileEntry>,
    spacing: f64,
    blocks: Vec<Block>,
    bvh: Bvh,
    meshes: Lru<TriangleMesh>,
    heights: Lru<Vec<f64>>,
    failure: Mutex<Option<TileError>>,
}

/// The blocks of a tile's window.
fn blocks_of(tile: usize, w: TileWindow) -> impl Iterator<Item = Block> {
    let (bx, bz) = (w.nx.div_ceil(BLOCK_CELLS), w.nz.div_ceil(BLOCK_CELLS));
    (0..bz).flat_map(move |j| {
        (0..bx).map(move |i| Block {
            tile,
            window: TileWindow {
                x0: w.x0 + (i * BLOCK_CELLS) as i64,
                z0: w.z0 + (j * BLOCK_CELLS) as i64,
                nx: BLOCK_CELLS.min(w.nx - i * BLOCK_CELLS),
                nz: BLOCK_CELLS.min(w.nz - j * BLOCK_CELLS),
            },
        })
    })
}

/// The heights of `block` out of its tile's (`tile` its window).
fn block_heights<'a>(
    heights: &'a [f64],
    tile: TileWindow,
    block: TileWindow,
) -> impl Iterator<Item = f64> + 'a {
    let (di, dj) = ((block.x0 - tile.x0) as usize, (block.z0 - tile.z0) as usize);
    (0..block.depth()).flat_map(move |j| {
        let row = (dj + j) * tile.width() + di;
        heights[row..row + block.width()].iter().copied()
    })
}

impl TileSetShape {
    /// Level `level` (by default the finest) of the tile set in `dir`, keeping at most
    /// `budget` bytes of meshes and tiles. Reads the index and every tile once, for the
    /// blocks' boxes.
    pub fn open(dir: &Path, level: Option<u32>, budget: u64) -> Result<TileSetShape, TileError> {
        let index = TileSetIndex::read(dir)?;
        let record = match level {
            None => index
                .levels
                .iter()
                .max_by_key(|l| l.level)
                .expect("an index has a level"),
            Some(l) => index.level(l).ok_or_else(|| {
                let have: Vec<String> = index.levels.iter().map(|l| l.level.to_string()).collect();
                TileError::Spec {
                    field: "level".into(),
                    reason: format!(
                        "the tile set {} has levels {}, not {l}",
                        dir.display(),
                        have.join(", ")
                    ),
                }
            })?,
        };
        let tiles = record.tiles.clone();
        let spacing = index.root_size / 2f64.powi(record.level as i32);
        let blocks: Vec<Block> = tiles
            .iter()
            .enumerate()
            .flat_map(|(k, t)| blocks_of(k, t.window()))
            .collect();
        if blocks.is_empty() {
            return Err(TileError::Tile {
                path: dir.join(super::INDEX_FILE),
                reason: "the level has no tile".into(),
            });
        }
        let stride = (2 * BLOCK_CELLS * BLOCK_CELLS) as u64;
        if stride * blocks.len() as u64 > MAX_RENDERED_TRIANGLES {
            return Err(TileError::Tile {
                path: dir.join(super::INDEX_FILE),
                reason: format!(
                    "{} blocks of up to {stride} triangles are over the {MAX_RENDERED_TRIANGLES} a rendered tile set can have",
                    blocks.len()
                ),
            });
        }
        let mut shape = TileSetShape {
            dir: dir.to_path_buf(),
            meshes: Lru::new(blocks.len(), budget - budget / 4),
            heights: Lru::new(tiles.len(), budget / 4),
            bvh: Bvh::build(&[]),
            blocks,
            tiles,
            spacing,
            index,
            failure: Mutex::new(None),
        };
        let boxes = shape.block_boxes()?;
        shape.bvh = Bvh::build(&boxes);
        Ok(shape)
    }

    /// Every block's box, from every tile read once (in parallel).
    fn block_boxes(&self) -> Result<Vec<Aabb>, TileError> {
        let s = self.spacing;
        let per_tile: Vec<Vec<Aabb>> = (0..self.tiles.len())
            .into_par_iter()
            .map(|k| {
                let tw = self.tiles[k].window();
                let h = self.read(k)?;
                Ok(blocks_of(k, tw)
                    .map(|b| {
                        let w = b.window;
                        let (lo, hi) = block_heights(&h, tw, w)
                            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
                                (lo.min(y), hi.max(y))
                            });
                        Aabb::new(
                            DVec3::new(w.x0 as f64 * s, lo, w.z0 as f64 * s),
                            DVec3::new(
                                (w.x0 + w.nx as i64) as f64 * s,
                                hi,
                                (w.z0 + w.nz as i64) as f64 * s,
                            ),
                        )
                    })
                    .collect())
            })
            .collect::<Result<_, TileError>>()?;
        Ok(per_tile.into_iter().flatten().collect())
    }

    /// The tile set's index.
    pub fn index(&self) -> &TileSetIndex {
        &self.index
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The first tile that could not be read while rendering, if any.
    pub fn failure(&self) -> Option<TileError> {
        self.failure.lock().expect("no panic holds it").clone()
    }

    /// Bytes of block meshes and tiles held now.
    pub fn held_bytes(&self) -> u64 {
        self.meshes.held.load(Ordering::Relaxed) + self.heights.held.load(Ordering::Relaxed)
    }

    /// Tile `k`'s heights from its file.
    fn read(&self, k: usize) -> Result<Vec<f64>, TileError> {
        let t = &self.tiles[k];
        let place = TilePlace {
            spacing: self.spacing,
            window: t.window(),
        };
        read_tile_heights(
            &TileSetIndex::tile_path(&self.dir, t),
            self.index.format,
            &place,
            self.index.quantisation,
        )
    }

    /// Block `k`'s mesh, built now if it is not held; `None` (and the error kept) when its
    /// tile cannot be read.
    fn mesh(&self, k: usize) -> Option<Arc<TriangleMesh>> {
        let got = self.meshes.get(k, || {
            let b = self.blocks[k];
            let heights = self.heights.get(b.tile, || {
                let h = self.read(b.tile)?;
                let bytes = 8 * h.len() as u64;
                Ok((h, bytes))
            })?;
            let tw = self.tiles[b.tile].window();
            let w = b.window;
            let s = self.spacing;
            let positions = block_heights(&heights, tw, w)
                .enumerate()
                .map(|(n, y)| {
                    let (i, j) = ((n % w.width()) as i64, (n / w.width()) as i64);
                    DVec3::new((w.x0 + i) as f64 * s, y, (w.z0 + j) as f64 * s)
                })
                .collect();
            let mesh = TriangleMesh::new(positions, grid_triangles(w.width(), w.depth()), None)
                .map_err(|e| TileError::Tile {
                    path: TileSetIndex::tile_path(&self.dir, &self.tiles[b.tile]),
                    reason: e.to_string(),
                })?;
            let bytes =
                2 * (mesh.positions().len() as u64 * 24 + mesh.triangles().len() as u64 * 12);
            Ok((mesh, bytes))
        });
        match got {
            Ok(m) => Some(m),
            Err(e) => {
                self.failure
                    .lock()
                    .expect("no panic holds it")
                    .get_or_insert(e);
                None
            }
        }
    }

    /// The block and its own triangle of a set-wide face.
    fn split(&self, part: Part) -> Option<(usize, Part)> {
        let Part::Face(f) = part else { return None };
        let stride = (2 * BLOCK_CELLS * BLOCK_CELLS) as u32;
        let k = (f / stride) as usize;
        (k < self.blocks.len()).then_some((k, Part::Face(f % stride)))
    }
}

impl Shape for TileSetShape {
    fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        let stride = (2 * BLOCK_CELLS * BLOCK_CELLS) as u32;
        let mut best = None;
        self.bvh.closest(ray, t_max, |k, tn| {
            let hit = self.mesh(k as usize)?.basic_intersect(ray, tn)?;
            let Part::Face(f) = hit.part else { return None };
            best = Some(BasicHit {
                part: Part::Face(k * stride + f),
                ..hit
            });
            Some(hit.t)
        })?;
        best
    }

    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        self.bvh.any(ray, t_max, |k, tn| {
            self.mesh(k as usize).is_some_and(|m| m.occluded(ray, tn))
        })
    }

    fn hit_record(&self, ray: &Ray, basic: &BasicHit) -> Hit {
        let (k, part) = self
            .split(basic.part)
            .expect("a tile set's hit names its block");
        let mesh = self.mesh(k).expect("the block was built to be hit");
        let mut hit = mesh.hit_record(ray, &BasicHit { part, ..*basic });
        hit.part = basic.part;
        hit
    }

    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
        let (k, part) = self.split(part)?;
        self.mesh(k)?.surface(part, uv)
    }

    fn parts(&self) -> Parts {
        let stride = (2 * BLOCK_CELLS * BLOCK_CELLS) as u32;
        Parts {
            faces: stride * self.blocks.len() as u32,
            ..Parts::default()
        }
    }

    fn is_closed(&self) -> bool {
        false
    }
}
