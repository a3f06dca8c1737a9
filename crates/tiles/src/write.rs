//! Writing a tile set: tiles made in parallel, each from its own ancestry, streamed to a
//! staging folder that becomes the output folder only when every tile is on disk.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use glam::DVec3;
use rayon::prelude::*;
use texfrac_fractal::{TerrainParams, Tile, TileWindow, grid_mesh, height_range};
use texfrac_meshio::{MeshFormat, write_mesh};

use super::format::{MapPlace, TilePlace, geotiff_bytes, png16_bytes};
use super::glb::{GlbLayout, GlbTile, glb_bytes};
use super::{
    INDEX_FILE, INDEX_VERSION, LevelRecord, Quantisation, TerrainRecord, TileEntry, TileError,
    TileFormat, TileSetIndex,
};

/// Most cells along a tile's side.
pub const MAX_TILE_CELLS: usize = 16_384;

/// Most tiles in one set (their index entries are held in memory).
pub const MAX_TILES: u64 = 1 << 22;

/// What to write: a terrain's window at its finest level, cut into tiles, with optional
/// coarser levels of detail over the same ground.
#[derive(Clone, Debug, PartialEq)]
pub struct TileSetSpec {
    /// The terrain; `levels` is the finest level written.
    pub terrain: TerrainParams,
    /// World units a root square's side.
    pub root_size: f64,
    /// File format.
    pub format: TileFormat,
    /// Cells along a tile's side.
    pub tile_cells: usize,
    /// The window of the finest level to cover.
    pub extent: TileWindow,
    /// Coarser levels to add (`levels - 1` down to `levels - lod`), each the exact
    /// subsample of the one below; the extent's corners must lie on their grids.
    pub lod: u32,
    /// The heights `png16` codes span; by default eight times [`Tile::height_sd_bound`]
    /// either side of zero (raised to the sea level), the same for every part of a terrain.
    pub height_range: Option<(f64, f64)>,
    /// Heights below this are raised to it (a flat sea), in every tile alike.
    pub sea_level: Option<f64>,
    /// `glb` only: a skirt this deep (world units) hanging from each tile's border, to
    /// hide cracks between tiles of different levels of detail.
    pub skirts: Option<f64>,
    /// `glb` only: the compressed form (`KHR_mesh_quantization`).
    pub glb_quantized: bool,
    /// `tiff` only: where the tiles lie on a map.
    pub map: MapPlace,
}

impl TileSetSpec {
    /// Root square `(0, 0)` at level `terrain.levels`, one unit a side, no coarser levels.
    pub fn new(terrain: TerrainParams, format: TileFormat, tile_cells: usize) -> Self {
        let n = 1usize << terrain.levels.min(40);
        TileSetSpec {
            terrain,
            root_size: 1.0,
            format,
            tile_cells,
            extent: TileWindow::square(0, 0, n),
            lod: 0,
            height_range: None,
            sea_level: None,
            skirts: None,
            glb_quantized: false,
            map: MapPlace::default(),
        }
    }
}

/// What writing a tile set did.
#[derive(Clone, Debug, PartialEq)]
pub struct WriteReport {
    /// Tiles written, every level.
    pub tiles: usize,
    /// Vertices written, every level.
    pub vertices: u64,
    /// Heights outside the `png16` range, stored as its nearest end.
    pub clamped: u64,
}

fn spec_error(field: &str, reason: impl Into<String>) -> TileError {
    TileError::Spec {
        field: field.to_string(),
        reason: reason.into(),
    }
}

/// Checks a spec before anything is made.
fn check_spec(spec: &TileSetSpec) -> Result<(), TileError> {
    if !(spec.root_size.is_finite() && spec.root_size > 0.0) {
        return Err(spec_error(
            "root_size",
            format!("must be positive and finite, got {}", spec.root_size),
        ));
    }
    if !(1..=MAX_TILE_CELLS).contains(&spec.tile_cells) {
        return Err(spec_error(
            "tile",
            format!(
                "must be 1 to {MAX_TILE_CELLS} cells, got {}",
                spec.tile_cells
            ),
        ));
    }
    let across = |n: usize| (n as u64).div_ceil(spec.tile_cells as u64);
    let tiles = across(spec.extent.nx).saturating_mul(across(spec.extent.nz));
    if tiles > MAX_TILES {
        return Err(spec_error(
            "tile",
            format!(
                "{tiles} tiles of {} cells are over the {MAX_TILES} a set can have: use larger tiles",
                spec.tile_cells
            ),
        ));
    }
    if spec.lod >= spec.terrain.levels {
        return Err(spec_error(
            "lod",
            format!(
                "{} coarser levels need more than {} levels",
                spec.lod, spec.terrain.levels
            ),
        ));
    }
    let step = 1i64 << spec.lod;
    let e = spec.extent;
    if [e.x0, e.z0, e.nx as i64, e.nz as i64]
        .iter()
        .any(|v| v % step != 0)
    {
        return Err(spec_error(
            "extent",
            format!(
                "with {} coarser levels the extent's corners must be multiples of {step}, got {e:?}",
                spec.lod
            ),
        ));
    }
    if let Some(sea) = spec.sea_level.filter(|s| !s.is_finite()) {
        return Err(spec_error(
            "sea_level",
            format!("must be finite, got {sea}"),
        ));
    }
    if let Some((lo, hi)) = spec.height_range
        && !(lo.is_finite() && hi.is_finite() && lo < hi)
    {
        return Err(spec_error(
            "height_range",
            format!("{lo} to {hi} is not a range"),
        ));
    }
    check_format_options(spec)?;
    // The generator checks the parameters and the extent's reach.
    let corner = TileWindow::square(e.x0, e.z0, 1);
    let far = TileWindow::square(e.x0 + e.nx as i64 - 1, e.z0 + e.nz as i64 - 1, 1);
    for w in [corner, far] {
        Tile::generate(&spec.terrain, w).map_err(|err| spec_error(err.field(), err.to_string()))?;
    }
    Ok(())
}

/// Options that only some formats have, and their values.
fn check_format_options(spec: &TileSetSpec) -> Result<(), TileError> {
    let only = |field: &str, format: TileFormat, given: bool| {
        if given && spec.format != format {
            return Err(spec_error(
                field,
                format!(
                    "only {} tiles have it, not {}",
                    format.name(),
                    spec.format.name()
                ),
            ));
        }
        Ok(())
    };
    if spec.height_range.is_some() && !matches!(spec.format, TileFormat::Png16 | TileFormat::Glb) {
        return Err(spec_error(
            "height_range",
            format!(
                "only png16 and glb tiles have it (their codes' range), not {}",
                spec.format.name()
            ),
        ));
    }
    only("skirts", TileFormat::Glb, spec.skirts.is_some())?;
    only("glb_quantize", TileFormat::Glb, spec.glb_quantized)?;
    only("crs", TileFormat::Tiff, spec.map.epsg.is_some())?;
    only("origin", TileFormat::Tiff, spec.map.origin != (0.0, 0.0))?;
    if let Some(d) = spec.skirts.filter(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(spec_error(
            "skirts",
            format!("the depth must be positive and finite, got {d}"),
        ));
    }
    if let Some(code) = spec.map.epsg.filter(|c| !(1024..=32766).contains(c)) {
        return Err(spec_error(
            "crs",
            format!("EPSG:{code} is not a projected CRS code GeoTIFF holds (1024 to 32766)"),
        ));
    }
    let (e, n) = spec.map.origin;
    if !(e.is_finite() && n.is_finite()) {
        return Err(spec_error("origin", format!("must be finite, got {e},{n}")));
    }
    Ok(())
}

/// The glb layout: a height step fine enough for `f32` (or `i16`) codes to span the
/// given `--height-range`, or else the highest tile of the coarsest level. Each such tile's range is bounded by the range of
/// its ancestors on a coarse grid of the extent (at most 1024 cells across) widened by
/// [`Tile::refinement_bound`] on both sides; finer tiles lie inside them.
fn glb_layout(spec: &TileSetSpec) -> Result<GlbLayout, TileError> {
    if let Some((lo, hi)) = spec.height_range {
        // The user's range bounds every tile of every part alike, so parts written
        // apart share one step.
        return Ok(GlbLayout::new(
            hi - lo,
            lo.abs().max(hi.abs()),
            spec.skirts.unwrap_or(0.0),
            spec.glb_quantized,
        ));
    }
    let mut window = spec.extent;
    let mut level = spec.terrain.levels;
    while window.nx.max(window.nz) > 1024 {
        window = window.coarser();
        level -= 1;
    }
    let p = TerrainParams {
        levels: level,
        ..spec.terrain
    };
    let coarse = Tile::generate(&p, window).map_err(|e| spec_error(e.field(), e.to_string()))?;
    let b = Tile::refinement_bound(&spec.terrain, level);
    let e = spec.extent;
    let top = TileWindow {
        x0: e.x0 >> spec.lod,
        z0: e.z0 >> spec.lod,
        nx: e.nx >> spec.lod,
        nz: e.nz >> spec.lod,
    };
    let mut span: f64 = 0.0;
    for t in level_windows(top, spec.tile_cells) {
        let k = spec.lod;
        let mut ground = TileWindow {
            x0: t.x0 << k,
            z0: t.z0 << k,
            nx: t.nx << k,
            nz: t.nz << k,
        };
        for _ in level..spec.terrain.levels {
            ground = ground.coarser();
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..ground.depth() {
            for i in 0..ground.width() {
                let h = coarse.height(
                    (ground.x0 - window.x0) as usize + i,
                    (ground.z0 - window.z0) as usize + j,
                );
                (lo, hi) = (lo.min(h), hi.max(h));
            }
        }
        span = span.max(hi - lo + 2.0 * b);
    }
    let (lo, hi) = coarse.range();
    let sea = spec.sea_level.unwrap_or(0.0).abs();
    let magnitude = lo.abs().max(hi.abs()).max(sea) + b;
    Ok(GlbLayout::new(
        span,
        magnitude,
        spec.skirts.unwrap_or(0.0),
        spec.glb_quantized,
    ))
}

/// The `png16` codes' range: the spec's, or by default the terrain's own, the same for
/// every part of it written apart: eight times [`Tile::height_sd_bound`] either side of
/// zero (a Gaussian passes 8 standard deviations with probability 1.2e-15, so among the
/// 4.3 billion vertices of a level-16 root square the chance that any one is clamped is
/// under 1e-5), raised to the sea level. It depends on the terrain's parameters alone, not
/// on the window, so parts written by separate runs decode their shared edges alike.
fn quantisation(spec: &TileSetSpec) -> Quantisation {
    let (lo, hi) = spec.height_range.unwrap_or_else(|| {
        let reach = 8.0 * Tile::height_sd_bound(&spec.terrain);
        let sea = spec.sea_level.unwrap_or(f64::NEG_INFINITY);
        ((-reach).max(sea), reach.max(sea))
    });
    let scale = ((hi - lo) / 65535.0).max(f64::MIN_POSITIVE);
    Quantisation { scale, offset: lo }
}

/// The tiles of one level: `tile_cells`-wide windows across `extent`, the last ones
/// narrower where the extent does not divide.
fn level_windows(extent: TileWindow, cells: usize) -> Vec<TileWindow> {
    let mut out = Vec::new();
    for tz in 0..extent.nz.div_ceil(cells) {
        for tx in 0..extent.nx.div_ceil(cells) {
            out.push(TileWindow {
                x0: extent.x0 + (tx * cells) as i64,
                z0: extent.z0 + (tz * cells) as i64,
                nx: cells.min(extent.nx - tx * cells),
                nz: cells.min(extent.nz - tz * cells),
            });
        }
    }
    out
}

/// The staging folder beside `dir`.
fn staging_of(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.with_file_name(format!(".{name}.partial"))
}

/// Writes the tile set `spec` into the folder `dir` (which must not exist, or be empty):
/// the tiles of every level in parallel, one tile a worker at a time (memory is a few
/// tiles' worth whatever the size), then `tiles.json`. Everything goes to a staging folder
/// beside `dir` (`.NAME.partial`, removed on failure; one a killed run left is replaced)
/// which is renamed to `dir` at the end, so `dir` never holds half a tile set.
/// `progress(vertices)` is called after each tile; when `cancelled()` turns true the
/// writer stops with [`TileError::Cancelled`].
pub fn write_tile_set(
    spec: &TileSetSpec,
    dir: &Path,
    progress: &(dyn Fn(u64) + Sync),
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<(TileSetIndex, WriteReport), TileError> {
    check_spec(spec)?;
    let io = |path: &Path, e: std::io::Error| TileError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    if dir.exists()
        && std::fs::read_dir(dir)
            .map_err(|e| io(dir, e))?
            .next()
            .is_some()
    {
        return Err(TileError::Exists {
            path: dir.to_path_buf(),
        });
    }
    let quant = (spec.format == TileFormat::Png16).then(|| quantisation(spec));
    let glb = (spec.format == TileFormat::Glb)
        .then(|| glb_layout(spec))
        .transpose()?;
    let staging = staging_of(dir);
    if staging.exists() {
        std::fs::remove_dir_all(&staging).map_err(|e| io(&staging, e))?;
    }
    let result = write_levels(spec, quant, glb, &staging, progress, cancelled).and_then(
        |(index, report)| {
            let text = serde_json::to_string_pretty(&index).expect("an index serialises");
            let path = staging.join(INDEX_FILE);
            std::fs::write(&path, text + "\n").map_err(|e| io(&path, e))?;
            if dir.exists() {
                std::fs::remove_dir(dir).map_err(|e| io(dir, e))?;
            }
            std::fs::rename(&staging, dir).map_err(|e| io(dir, e))?;
            Ok((index, report))
        },
    );
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&staging);
    }
    result
}

fn write_levels(
    spec: &TileSetSpec,
    quant: Option<Quantisation>,
    glb: Option<GlbLayout>,
    staging: &Path,
    progress: &(dyn Fn(u64) + Sync),
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<(TileSetIndex, WriteReport), TileError> {
    let clamped = AtomicU64::new(0);
    let mut levels = Vec::new();
    let mut report = WriteReport {
        tiles: 0,
        vertices: 0,
        clamped: 0,
    };
    for k in 0..=spec.lod {
        let level = spec.terrain.levels - k;
        let e = spec.extent;
        let extent = TileWindow {
            x0: e.x0 >> k,
            z0: e.z0 >> k,
            nx: e.nx >> k,
            nz: e.nz >> k,
        };
        let folder = format!("L{level}");
        let path = staging.join(&folder);
        std::fs::create_dir_all(&path).map_err(|e| TileError::Io {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        let maker = Maker {
            p: TerrainParams {
                levels: level,
                ..spec.terrain
            },
            format: spec.format,
            quant,
            glb,
            map: spec.map,
            extent,
            sea_level: spec.sea_level,
            clamped: &clamped,
        };
        let place = |window| TilePlace {
            spacing: spec.root_size / 2f64.powi(level as i32),
            window,
        };
        let tiles: Vec<TileEntry> = level_windows(extent, spec.tile_cells)
            .into_par_iter()
            .map(|w| {
                if cancelled() {
                    return Err(TileError::Cancelled);
                }
                let file = format!("{folder}/{}_{}.{}", w.x0, w.z0, spec.format.extension());
                let entry = maker.write(&place(w), &staging.join(&file))?;
                progress((w.width() * w.depth()) as u64);
                Ok(TileEntry { file, ..entry })
            })
            .collect::<Result<_, _>>()?;
        report.tiles += tiles.len();
        report.vertices += tiles
            .iter()
            .map(|t| (t.nx as u64 + 1) * (t.nz as u64 + 1))
            .sum::<u64>();
        levels.push(LevelRecord { level, tiles });
    }
    report.clamped = clamped.into_inner();
    let t = &spec.terrain;
    let index = TileSetIndex {
        format_version: INDEX_VERSION,
        generator: concat!("texfrac ", env!("CARGO_PKG_VERSION")).to_string(),
        terrain: TerrainRecord {
            seed: t.seed,
            h: t.h,
            sigma: t.sigma,
            schedule: t.schedule.name().to_string(),
            sea_level: spec.sea_level,
        },
        root_size: spec.root_size,
        format: spec.format,
        tile_cells: spec.tile_cells,
        quantisation: quant,
        height_step: glb.map(|g| g.step),
        levels,
    };
    Ok((index, report))
}

/// What every tile of a level is made with.
struct Maker<'a> {
    p: TerrainParams,
    format: TileFormat,
    quant: Option<Quantisation>,
    glb: Option<GlbLayout>,
    map: MapPlace,
    /// The level's extent (glb UVs run over it).
    extent: TileWindow,
    sea_level: Option<f64>,
    clamped: &'a AtomicU64,
}

impl Maker<'_> {
    /// The (flooded) heights of window `w`.
    fn heights(&self, w: TileWindow) -> Result<Vec<f64>, TileError> {
        let mut h = Tile::generate(&self.p, w)
            .map_err(|e| spec_error(e.field(), e.to_string()))?
            .into_heights();
        if let Some(sea) = self.sea_level {
            h.iter_mut().for_each(|v| *v = v.max(sea));
        }
        Ok(h)
    }

    /// Makes and writes one tile; its entry has the stored heights' range (the file name
    /// is the caller's).
    fn write(&self, place: &TilePlace, path: &Path) -> Result<TileEntry, TileError> {
        let w = place.window;
        let io = |e: String| TileError::Io {
            path: path.to_path_buf(),
            reason: e,
        };
        let (bytes, stored) = match self.format {
            TileFormat::Png16 => {
                let q = self.quant.expect("png16 has a quantisation");
                let (mut over, mut codes) = (0, Vec::new());
                for h in self.heights(w)? {
                    let (c, out) = q.encode(h);
                    over += u64::from(out);
                    codes.push(c);
                }
                self.clamped.fetch_add(over, Ordering::Relaxed);
                let stored: Vec<f64> = codes.iter().map(|&c| q.decode(c)).collect();
                (png16_bytes(&codes, place, &q, self.p.levels), stored)
            }
            TileFormat::Exr | TileFormat::Tiff => {
                let values: Vec<f32> = self.heights(w)?.iter().map(|&h| h as f32).collect();
                let stored: Vec<f64> = values.iter().map(|&v| f64::from(v)).collect();
                if self.format == TileFormat::Exr {
                    self.write_exr(place, &values, path)
                        .map_err(|e| io(e.to_string()))?;
                    return Ok(entry(w, &stored));
                }
                (geotiff_bytes(&values, place, &self.map), stored)
            }
            TileFormat::Glb | TileFormat::Obj | TileFormat::Ply => {
                let (mesh, heights) = self.mesh(place)?;
                if let Some(layout) = &self.glb {
                    let tile = GlbTile {
                        place,
                        heights: &heights,
                        normals: &mesh.normals,
                        triangles: &mesh.triangles,
                        extent: self.extent,
                        name: format!("tile {} {}", w.x0, w.z0),
                    };
                    glb_bytes(&tile, layout).map_err(|reason| TileError::Tile {
                        path: path.to_path_buf(),
                        reason,
                    })?
                } else {
                    let stored: Vec<f64> = mesh.positions.iter().map(|p| f64::from(p[1])).collect();
                    let comment = format!(
                        "texfrac terrain tile x0={} z0={} level={}",
                        w.x0, w.z0, self.p.levels
                    );
                    let format = if self.format == TileFormat::Obj {
                        MeshFormat::Obj
                    } else {
                        MeshFormat::Ply
                    };
                    write_mesh(
                        path,
                        format,
                        &comment,
                        &mesh.positions,
                        &mesh.normals,
                        &mesh.triangles,
                    )
                    .map_err(|e| io(e.to_string()))?;
                    return Ok(entry(w, &stored));
                }
            }
        };
        std::fs::write(path, bytes).map_err(|e| io(e.to_string()))?;
        Ok(entry(w, &stored))
    }

    /// An EXR tile of `values`, with its place in the header: `texfrac:x0`, `texfrac:z0`
    /// (first vertex), `texfrac:nx`, `texfrac:nz` (cells), `texfrac:level`,
    /// `texfrac:spacing` (world units between vertices), `texfrac:world_x`,
    /// `texfrac:world_z` (the first vertex's world position).
    fn write_exr(
        &self,
        place: &TilePlace,
        values: &[f32],
        path: &Path,
    ) -> Result<(), texfrac_framebuffer::FramebufferError> {
        use texfrac_framebuffer::ExrAttribute::{Double, Int};
        let w = place.window;
        let (x, z) = place.origin();
        let attributes = [
            ("texfrac:x0", Double(w.x0 as f64)),
            ("texfrac:z0", Double(w.z0 as f64)),
            ("texfrac:nx", Int(w.nx as i32)),
            ("texfrac:nz", Int(w.nz as i32)),
            ("texfrac:level", Int(self.p.levels as i32)),
            ("texfrac:spacing", Double(place.spacing)),
            ("texfrac:world_x", Double(x)),
            ("texfrac:world_z", Double(z)),
        ];
        let size = (w.width() as u32, w.depth() as u32);
        texfrac_framebuffer::write_exr_channels_with(
            path,
            size.0,
            size.1,
            &[("Y", values)],
            &attributes,
        )
    }

    /// The tile's mesh, and its grid's heights: positions relative to its first vertex for
    /// glb (its node places it), world positions otherwise. One ring of vertices around the
    /// tile lends its heights to the border normals, so they are those of the whole
    /// terrain's mesh.
    fn mesh(
        &self,
        place: &TilePlace,
    ) -> Result<(texfrac_fractal::TerrainMesh, Vec<f64>), TileError> {
        let w = place.window;
        let halo = TileWindow {
            x0: w.x0 - 1,
            z0: w.z0 - 1,
            nx: w.nx + 2,
            nz: w.nz + 2,
        };
        let heights = self.heights(halo)?;
        let (ox, oz) = if self.format == TileFormat::Glb {
            (0, 0)
        } else {
            (w.x0, w.z0)
        };
        let s = place.spacing;
        let mesh = grid_mesh(&heights, halo.width(), halo.depth(), 1, |i, j, y| {
            DVec3::new(
                (ox + i as i64 - 1) as f64 * s,
                y,
                (oz + j as i64 - 1) as f64 * s,
            )
        });
        let inner = (0..w.width() * w.depth())
            .map(|k| heights[(k / w.width() + 1) * halo.width() + k % w.width() + 1])
            .collect();
        Ok((mesh, inner))
    }
}

fn entry(w: TileWindow, stored: &[f64]) -> TileEntry {
    let (min, max) = height_range(stored);
    TileEntry {
        file: String::new(),
        x0: w.x0,
        z0: w.z0,
        nx: w.nx,
        nz: w.nz,
        min,
        max,
    }
}
