//! The files of a tile: heightmaps (16-bit PNG, 32-bit float EXR, GeoTIFF) and meshes
//! (binary glTF, OBJ, PLY), written and read back.

use std::io::Cursor;
use std::path::Path;

use serde::{Deserialize, Serialize};
use texfrac_fractal::{TerrainMesh, TileWindow};

use super::{Quantisation, TileError};

/// A tile file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TileFormat {
    /// 16-bit greyscale PNG: codes `height = offset + scale * code` (the index's
    /// `quantisation`, also in the file's `tEXt` chunks); row `r` is `z = z0 + r`.
    Png16,
    /// OpenEXR, one 32-bit float channel `Y` of heights.
    Exr,
    /// GeoTIFF, 32-bit float heights with a local projected CRS in metres (GeoKeys:
    /// user-defined projection, linear unit metre), pixel-is-point, tie point at the
    /// tile's first vertex; model `X = x`, `Y = -z` (north is `-z`, so rows run south).
    Tiff,
    /// Binary glTF 2.0: one node a tile (translated to the tile's first vertex), positions,
    /// normals and indices, `y` up.
    Glb,
    /// Wavefront OBJ with normals, world positions.
    Obj,
    /// Binary PLY with normals, world positions.
    Ply,
}

/// Every format, in the order `--help` lists them.
pub const TILE_FORMATS: [TileFormat; 6] = [
    TileFormat::Png16,
    TileFormat::Exr,
    TileFormat::Tiff,
    TileFormat::Glb,
    TileFormat::Obj,
    TileFormat::Ply,
];

impl TileFormat {
    /// The name in `tiles.json` and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TileFormat::Png16 => "png16",
            TileFormat::Exr => "exr",
            TileFormat::Tiff => "tiff",
            TileFormat::Glb => "glb",
            TileFormat::Obj => "obj",
            TileFormat::Ply => "ply",
        }
    }

    /// The files' extension.
    pub fn extension(self) -> &'static str {
        match self {
            TileFormat::Png16 => "png",
            TileFormat::Tiff => "tif",
            other => other.name(),
        }
    }

    /// Whether the files are heightmaps (else meshes).
    pub fn is_heightmap(self) -> bool {
        matches!(self, TileFormat::Png16 | TileFormat::Exr | TileFormat::Tiff)
    }
}

impl std::str::FromStr for TileFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        TILE_FORMATS
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = TILE_FORMATS.iter().map(|f| f.name()).collect();
                format!(
                    "unknown tile format `{s}` (expected one of {})",
                    names.join(", ")
                )
            })
    }
}

/// Where a tile lies: its level's grid spacing and its window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TilePlace {
    /// World units between neighbouring vertices (`root_size / 2^level`).
    pub spacing: f64,
    /// The window on the level's grid.
    pub window: TileWindow,
}

impl TilePlace {
    /// World `(x, z)` of the tile's first vertex.
    pub fn origin(&self) -> (f64, f64) {
        (
            self.window.x0 as f64 * self.spacing,
            self.window.z0 as f64 * self.spacing,
        )
    }
}

fn io_error(path: &Path, e: impl std::fmt::Display) -> TileError {
    TileError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

fn bad_tile(path: &Path, reason: impl Into<String>) -> TileError {
    TileError::Tile {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// A 16-bit PNG of `codes` (row-major, `width x depth`), with the quantisation and place
/// in `tEXt` chunks.
pub(crate) fn png16_bytes(
    codes: &[u16],
    place: &TilePlace,
    q: &Quantisation,
    level: u32,
) -> Vec<u8> {
    let (w, d) = (place.window.width() as u32, place.window.depth() as u32);
    let mut out = Vec::with_capacity(codes.len() * 2 / 3);
    let mut enc = png::Encoder::new(&mut out, w, d);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    enc.set_compression(png::Compression::Fast);
    for (key, value) in [
        ("texfrac:height_scale", q.scale.to_string()),
        ("texfrac:height_offset", q.offset.to_string()),
        ("texfrac:level", level.to_string()),
        ("texfrac:x0", place.window.x0.to_string()),
        ("texfrac:z0", place.window.z0.to_string()),
        ("texfrac:spacing", place.spacing.to_string()),
    ] {
        enc.add_text_chunk(key.to_string(), value)
            .expect("ASCII keys and values");
    }
    let mut writer = enc.write_header().expect("writing to memory cannot fail");
    let big_endian: Vec<u8> = codes.iter().flat_map(|c| c.to_be_bytes()).collect();
    writer
        .write_image_data(&big_endian)
        .expect("the image has the size of its header");
    writer.finish().expect("writing to memory cannot fail");
    out
}

/// A GeoTIFF of f32 heights (see [`TileFormat::Tiff`]).
pub(crate) fn geotiff_bytes(heights: &[f32], place: &TilePlace) -> Vec<u8> {
    use tiff::encoder::{TiffEncoder, colortype::Gray32Float};
    use tiff::tags::Tag;
    let (w, d) = (place.window.width() as u32, place.window.depth() as u32);
    let (x, z) = place.origin();
    let mut out = Cursor::new(Vec::new());
    let mut enc = TiffEncoder::new(&mut out).expect("writing to memory cannot fail");
    let mut image = enc.new_image::<Gray32Float>(w, d).expect("a valid size");
    let tags = image.encoder();
    let s = place.spacing;
    tags.write_tag(Tag::ModelPixelScaleTag, &[s, s, 0.0][..])
        .expect("in memory");
    tags.write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, x, -z, 0.0][..])
        .expect("in memory");
    // GeoKey directory: version 1.1.0, 5 keys: GTModelType = projected (1),
    // GTRasterType = pixel-is-point (2), GTCitation (ASCII params), ProjectedCSType =
    // user-defined (32767), ProjLinearUnits = metre (9001).
    let citation = "texfrac local terrain grid|";
    let keys: [u16; 24] = [
        1,
        1,
        0,
        5, //
        1024,
        0,
        1,
        1, //
        1025,
        0,
        1,
        2, //
        1026,
        34737,
        citation.len() as u16,
        0, //
        3072,
        0,
        1,
        32767, //
        3076,
        0,
        1,
        9001,
    ];
    tags.write_tag(Tag::GeoKeyDirectoryTag, &keys[..])
        .expect("in memory");
    tags.write_tag(Tag::GeoAsciiParamsTag, citation)
        .expect("in memory");
    image
        .write_data(heights)
        .expect("the image has its header's size");
    out.into_inner()
}

/// A binary glTF 2.0 of one tile's mesh (positions relative to the tile's first vertex,
/// which the node's translation places).
pub(crate) fn glb_bytes(mesh: &TerrainMesh, place: &TilePlace, name: &str) -> Vec<u8> {
    let (x, z) = place.origin();
    let mut bin: Vec<u8> =
        Vec::with_capacity(mesh.positions.len() * 24 + mesh.triangles.len() * 12);
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in &mesh.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
        bin.extend(p.iter().flat_map(|v| v.to_le_bytes()));
    }
    let normals_at = bin.len();
    bin.extend(mesh.normals.iter().flatten().flat_map(|v| v.to_le_bytes()));
    let indices_at = bin.len();
    bin.extend(
        mesh.triangles
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes()),
    );
    let n = mesh.positions.len();
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": concat!("texfrac ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": name, "mesh": 0, "translation": [x, 0.0, z]}],
        "meshes": [{"name": name, "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "mode": 4}]}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": normals_at, "target": 34962},
            {"buffer": 0, "byteOffset": normals_at, "byteLength": indices_at - normals_at, "target": 34962},
            {"buffer": 0, "byteOffset": indices_at, "byteLength": bin.len() - indices_at, "target": 34963}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": 3 * mesh.triangles.len(), "type": "SCALAR"}
        ]
    });
    let mut text = json.to_string().into_bytes();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((text.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(text);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}

/// The heights of a tile file, row-major, as stored: decoded codes for `png16`, the `f32`
/// values of the float formats, the vertices' `y` of the meshes (each vertex put on the
/// grid by its `x` and `z`, since mesh readers may reorder vertices). Checks the file's
/// size against the place's window.
pub fn read_tile_heights(
    path: &Path,
    format: TileFormat,
    place: &TilePlace,
    quantisation: Option<Quantisation>,
) -> Result<Vec<f64>, TileError> {
    let window = place.window;
    let n = window.width() * window.depth();
    let heights: Vec<f64> = match format {
        TileFormat::Png16 => {
            let q =
                quantisation.ok_or_else(|| bad_tile(path, "png16 tiles need a quantisation"))?;
            let bytes = std::fs::read(path).map_err(|e| io_error(path, e))?;
            let mut reader = png::Decoder::new(Cursor::new(bytes))
                .read_info()
                .map_err(|e| bad_tile(path, e.to_string()))?;
            let info = reader.info();
            if (info.color_type, info.bit_depth)
                != (png::ColorType::Grayscale, png::BitDepth::Sixteen)
            {
                return Err(bad_tile(path, "not a 16-bit greyscale PNG"));
            }
            let mut buf = vec![0u8; reader.output_buffer_size().unwrap_or(0)];
            let frame = reader
                .next_frame(&mut buf)
                .map_err(|e| bad_tile(path, e.to_string()))?;
            check_size(path, (frame.width as usize, frame.height as usize), window)?;
            buf[..frame.buffer_size()]
                .chunks_exact(2)
                .map(|c| q.decode(u16::from_be_bytes([c[0], c[1]])))
                .collect()
        }
        TileFormat::Exr => {
            let (w, d, channels) = texfrac_framebuffer::read_exr_channels(path)
                .map_err(|e| bad_tile(path, e.to_string()))?;
            check_size(path, (w as usize, d as usize), window)?;
            let y = channels
                .get("Y")
                .ok_or_else(|| bad_tile(path, "no channel Y"))?;
            y.iter().map(|&v| f64::from(v)).collect()
        }
        TileFormat::Tiff => {
            let file = std::fs::File::open(path).map_err(|e| io_error(path, e))?;
            let mut dec = tiff::decoder::Decoder::new(std::io::BufReader::new(file))
                .map_err(|e| bad_tile(path, e.to_string()))?;
            let (w, d) = dec
                .dimensions()
                .map_err(|e| bad_tile(path, e.to_string()))?;
            check_size(path, (w as usize, d as usize), window)?;
            match dec
                .read_image()
                .map_err(|e| bad_tile(path, e.to_string()))?
            {
                tiff::decoder::DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
                _ => return Err(bad_tile(path, "not 32-bit float samples")),
            }
        }
        TileFormat::Glb => glb_heights(path)?,
        TileFormat::Obj | TileFormat::Ply => mesh_heights(path, format, place)?,
    };
    if heights.len() != n {
        return Err(bad_tile(
            path,
            format!(
                "{} heights for a window of {} x {} vertices",
                heights.len(),
                window.width(),
                window.depth()
            ),
        ));
    }
    Ok(heights)
}

/// The heights of an OBJ or PLY tile: its vertices (world positions) streamed from the
/// file onto the tile's grid, every grid vertex once. Only the grid is held (8 bytes a
/// vertex and a byte to see duplicates), never the mesh.
fn mesh_heights(path: &Path, format: TileFormat, place: &TilePlace) -> Result<Vec<f64>, TileError> {
    let file = std::fs::File::open(path).map_err(|e| io_error(path, e))?;
    let w = place.window;
    let mut heights = vec![f64::NAN; w.width() * w.depth()];
    let mut seen = vec![false; heights.len()];
    let mut put = |p: glam::DVec3| -> Result<(), String> {
        let i = (p.x / place.spacing).round() as i64 - w.x0;
        let j = (p.z / place.spacing).round() as i64 - w.z0;
        if !(0..w.width() as i64).contains(&i) || !(0..w.depth() as i64).contains(&j) {
            return Err(format!("vertex at x {} z {} is outside the tile", p.x, p.z));
        }
        let k = j as usize * w.width() + i as usize;
        if std::mem::replace(&mut seen[k], true) {
            return Err(format!("two vertices at grid point ({i}, {j})"));
        }
        heights[k] = p.y;
        Ok(())
    };
    // Faces are not what a tile's heights are made of, so an OBJ's are not read.
    let faces = crate::meshio::ObjFaces::Skip;
    let count = crate::meshio::stream_vertices(file, format.extension(), faces, &mut put)
        .map_err(|e| bad_tile(path, e.to_string()))?;
    if count != heights.len() as u64 {
        return Err(bad_tile(
            path,
            format!("{count} vertices for {} grid points", heights.len()),
        ));
    }
    Ok(heights)
}

fn check_size(path: &Path, got: (usize, usize), window: TileWindow) -> Result<(), TileError> {
    if got != (window.width(), window.depth()) {
        return Err(bad_tile(
            path,
            format!(
                "{} x {} samples, the index says {} x {}",
                got.0,
                got.1,
                window.width(),
                window.depth()
            ),
        ));
    }
    Ok(())
}

/// The `y` of a glb's positions (accessor 0, as this module writes them).
fn glb_heights(path: &Path) -> Result<Vec<f64>, TileError> {
    let bytes = std::fs::read(path).map_err(|e| io_error(path, e))?;
    let word = |at: usize| -> Result<usize, TileError> {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or_else(|| bad_tile(path, "truncated glb"))
    };
    if bytes.get(..4) != Some(b"glTF") || word(4)? != 2 {
        return Err(bad_tile(path, "not a glTF 2.0 binary"));
    }
    let json_len = word(12)?;
    let json: serde_json::Value =
        serde_json::from_slice(bytes.get(20..20 + json_len).unwrap_or(&[]))
            .map_err(|e| bad_tile(path, format!("its JSON chunk: {e}")))?;
    let bin_at = 20 + json_len + 8;
    let accessor = &json["accessors"][0];
    let view = &json["bufferViews"][accessor["bufferView"].as_u64().unwrap_or(u64::MAX) as usize];
    let (Some(count), Some(offset)) = (accessor["count"].as_u64(), view["byteOffset"].as_u64())
    else {
        return Err(bad_tile(path, "no position accessor"));
    };
    let start = bin_at + offset as usize;
    let data = bytes
        .get(start..start + 12 * count as usize)
        .ok_or_else(|| bad_tile(path, "positions run past the file"))?;
    Ok(data
        .chunks_exact(12)
        .map(|c| f64::from(f32::from_le_bytes([c[4], c[5], c[6], c[7]])))
        .collect())
}
