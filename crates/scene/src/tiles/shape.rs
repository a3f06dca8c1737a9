//! A tile set as one shape to ray-trace: a BVH over the tiles, each tile's mesh loaded
//! when a ray first reaches it and dropped, least recently used first, past a memory
//! budget.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use glam::{DVec2, DVec3};
use texfrac_fractal::grid_triangles;
use texfrac_geometry::{
    Aabb, BasicHit, Bvh, Hit, Part, Parts, Ray, Shape, SurfacePoint, TriangleMesh,
};

use super::{TileEntry, TileError, TilePlace, TileSetIndex, read_tile_heights};

/// Bytes of tile meshes a [`TileSetShape`] keeps by default.
pub const DEFAULT_TILE_BUDGET: u64 = 2 << 30;

/// Most triangles a tile set can have to be rendered: a hit names its triangle by one
/// `u32` across the whole set.
pub const MAX_RENDERED_TRIANGLES: u64 = u32::MAX as u64;

/// One tile's mesh, when loaded.
#[derive(Debug, Default)]
struct Slot {
    mesh: Mutex<Option<Arc<TriangleMesh>>>,
    last_used: AtomicU64,
    bytes: AtomicU64,
}

/// One level of a tile set as a [`Shape`]: vertex `(x, z)` at world
/// `(x, height, z) * spacing` (`spacing = root_size / 2^level`), so the set's own
/// coordinates, which a scene's transform places. Rays walk a BVH over the tiles' boxes
/// (from the index's height ranges) front to back and each tile's mesh through its
/// height-field quadtree, so a tile set renders exactly as one mesh of the same grid would.
/// Shaded with face normals (a tile's file holds no neighbour heights for vertex normals).
///
/// A tile's mesh is read when a ray first meets its box; past `budget` bytes the least
/// recently used ones are dropped (and read again if needed), so a terrain larger than
/// memory can still be rendered. A tile that cannot be read is kept as an error
/// ([`TileSetShape::failure`]) and hit by nothing, so renderers can refuse the image.
#[derive(Debug)]
pub struct TileSetShape {
    dir: PathBuf,
    index: TileSetIndex,
    tiles: Vec<TileEntry>,
    spacing: f64,
    bvh: Bvh,
    slots: Vec<Slot>,
    stride: u32,
    clock: AtomicU64,
    held: AtomicU64,
    budget: u64,
    failure: Mutex<Option<TileError>>,
}

impl TileSetShape {
    /// Level `level` (by default the finest) of the tile set in `dir`, keeping at most
    /// `budget` bytes of meshes. Reads the index and checks that every tile's file is
    /// there; tiles are read later.
    pub fn open(dir: &Path, level: Option<u32>, budget: u64) -> Result<TileSetShape, TileError> {
        let index = TileSetIndex::read(dir)?;
        let finest = match level {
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
        let tiles = finest.tiles.clone();
        if tiles.is_empty() {
            return Err(TileError::Tile {
                path: dir.join(super::INDEX_FILE),
                reason: "the finest level has no tile".into(),
            });
        }
        for t in &tiles {
            let path = TileSetIndex::tile_path(dir, t);
            if !path.is_file() {
                return Err(TileError::Io {
                    path,
                    reason: "missing".into(),
                });
            }
        }
        let cells = index.tile_cells as u64;
        let stride = 2 * cells * cells;
        if stride * tiles.len() as u64 > MAX_RENDERED_TRIANGLES {
            return Err(TileError::Tile {
                path: dir.join(super::INDEX_FILE),
                reason: format!(
                    "{} tiles of {stride} triangles are over the {MAX_RENDERED_TRIANGLES} a rendered tile set can have",
                    tiles.len()
                ),
            });
        }
        let spacing = index.root_size / 2f64.powi(finest.level as i32);
        let boxes: Vec<Aabb> = tiles
            .iter()
            .map(|t| {
                let lo = DVec3::new(t.x0 as f64 * spacing, t.min, t.z0 as f64 * spacing);
                let hi = DVec3::new(
                    (t.x0 + t.nx as i64) as f64 * spacing,
                    t.max,
                    (t.z0 + t.nz as i64) as f64 * spacing,
                );
                Aabb::new(lo, hi)
            })
            .collect();
        Ok(TileSetShape {
            dir: dir.to_path_buf(),
            bvh: Bvh::build(&boxes),
            slots: tiles.iter().map(|_| Slot::default()).collect(),
            tiles,
            spacing,
            index,
            stride: stride as u32,
            clock: AtomicU64::new(0),
            held: AtomicU64::new(0),
            budget,
            failure: Mutex::new(None),
        })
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

    /// Bytes of tile meshes held now.
    pub fn held_bytes(&self) -> u64 {
        self.held.load(Ordering::Relaxed)
    }

    /// Tile `k`'s mesh, read now if it is not held.
    fn mesh(&self, k: usize) -> Option<Arc<TriangleMesh>> {
        let slot = &self.slots[k];
        slot.last_used.store(
            self.clock.fetch_add(1, Ordering::Relaxed),
            Ordering::Relaxed,
        );
        let loaded = {
            let mut held = slot.mesh.lock().expect("no panic holds a slot");
            if let Some(m) = held.as_ref() {
                return Some(m.clone());
            }
            let mesh = match self.load(&self.tiles[k]) {
                Ok(m) => Arc::new(m),
                Err(e) => {
                    self.failure
                        .lock()
                        .expect("no panic holds it")
                        .get_or_insert(e);
                    return None;
                }
            };
            let bytes = mesh_bytes(&mesh);
            slot.bytes.store(bytes, Ordering::Relaxed);
            self.held.fetch_add(bytes, Ordering::Relaxed);
            *held = Some(mesh.clone());
            mesh
        };
        self.evict(k);
        Some(loaded)
    }

    /// Drops the least recently used meshes but `keep` until the budget holds.
    fn evict(&self, keep: usize) {
        while self.held.load(Ordering::Relaxed) > self.budget {
            let oldest = (0..self.slots.len())
                .filter(|&k| k != keep && self.slots[k].bytes.load(Ordering::Relaxed) > 0)
                .min_by_key(|&k| self.slots[k].last_used.load(Ordering::Relaxed));
            let Some(k) = oldest else { return };
            let slot = &self.slots[k];
            if slot
                .mesh
                .lock()
                .expect("no panic holds a slot")
                .take()
                .is_some()
            {
                self.held
                    .fetch_sub(slot.bytes.swap(0, Ordering::Relaxed), Ordering::Relaxed);
            }
        }
    }

    fn load(&self, t: &TileEntry) -> Result<TriangleMesh, TileError> {
        let path = TileSetIndex::tile_path(&self.dir, t);
        let w = t.window();
        let place = TilePlace {
            spacing: self.spacing,
            window: w,
        };
        let heights = read_tile_heights(&path, self.index.format, &place, self.index.quantisation)?;
        let s = self.spacing;
        let positions = heights
            .iter()
            .enumerate()
            .map(|(k, &y)| {
                let (i, j) = ((k % w.width()) as i64, (k / w.width()) as i64);
                DVec3::new((w.x0 + i) as f64 * s, y, (w.z0 + j) as f64 * s)
            })
            .collect();
        TriangleMesh::new(positions, grid_triangles(w.width(), w.depth()), None).map_err(|e| {
            TileError::Tile {
                path,
                reason: e.to_string(),
            }
        })
    }

    /// The tile and its own triangle of a set-wide face.
    fn split(&self, part: Part) -> Option<(usize, Part)> {
        let Part::Face(f) = part else { return None };
        let k = (f / self.stride) as usize;
        (k < self.tiles.len()).then_some((k, Part::Face(f % self.stride)))
    }
}

fn mesh_bytes(m: &TriangleMesh) -> u64 {
    // Positions and triangles, and about as much again for the quadtree.
    2 * (m.positions().len() as u64 * 24 + m.triangles().len() as u64 * 12)
}

impl Shape for TileSetShape {
    fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    fn basic_intersect(&self, ray: &Ray, t_max: f64) -> Option<BasicHit> {
        let mut best = None;
        self.bvh.closest(ray, t_max, |k, tn| {
            let hit = self.mesh(k as usize)?.basic_intersect(ray, tn)?;
            let Part::Face(f) = hit.part else { return None };
            best = Some(BasicHit {
                part: Part::Face(k * self.stride + f),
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
            .expect("a tile set's hit names its tile");
        let mesh = self.mesh(k).expect("the tile was read to be hit");
        let mut hit = mesh.hit_record(ray, &BasicHit { part, ..*basic });
        hit.part = basic.part;
        hit
    }

    fn surface(&self, part: Part, uv: DVec2) -> Option<SurfacePoint> {
        let (k, part) = self.split(part)?;
        self.mesh(k)?.surface(part, uv)
    }

    fn parts(&self) -> Parts {
        Parts {
            faces: self.stride * self.tiles.len() as u32,
            ..Parts::default()
        }
    }

    fn is_closed(&self) -> bool {
        false
    }
}
