//! The files of a tile: heightmaps (16-bit PNG, 32-bit float EXR, GeoTIFF) and meshes
//! (binary glTF, OBJ, PLY), written and read back.

use std::io::Cursor;
use std::path::Path;

use serde::{Deserialize, Serialize};
use texfrac_fractal::TileWindow;

use super::{Quantisation, TileError};

/// A tile file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TileFormat {
    /// 16-bit greyscale PNG: codes `height = offset + scale * code` (the index's
    /// `quantisation`, also in the file's `tEXt` chunks); row `r` is `z = z0 + r`.
    Png16,
    /// OpenEXR, one 32-bit float channel `Y` of heights; the header holds the tile's
    /// place (`texfrac:x0`, `texfrac:z0`, `texfrac:nx`, `texfrac:nz`, `texfrac:level`,
    /// `texfrac:spacing`, `texfrac:world_x`, `texfrac:world_z`).
    Exr,
    /// GeoTIFF, 32-bit float heights in metres (GDAL's unit and no-data tags), DEFLATE
    /// with the floating-point predictor; pixel-is-point, tie point at the tile's first
    /// vertex; model `X = x`, `Y = -z` (north is `-z`, so rows run south) in a local
    /// engineering CRS in metres, or a projected EPSG CRS with the world origin at a map
    /// position ([`MapPlace`]).
    Tiff,
    /// Binary glTF 2.0: one node a tile, translated to the tile's first vertex and base
    /// height; positions relative to it, normals, UVs over the level's extent, indices and
    /// a non-metal material, `y` up; optionally skirts and `KHR_mesh_quantization`.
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

/// Where GeoTIFF tiles lie on a map: by default the local engineering CRS (model
/// coordinates are the world's own, in metres); with an EPSG code, that projected CRS,
/// the world origin `(x, z) = (0, 0)` at map `origin` (easting, northing).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MapPlace {
    /// EPSG code of a projected CRS in metres (`None`: the local CRS).
    pub epsg: Option<u16>,
    /// Map easting and northing of the world origin.
    pub origin: (f64, f64),
}

/// What GeoTIFF tiles store for no data (GDAL's `GDAL_NODATA`): the lowest `f32`, which no
/// height is.
pub const TIFF_NODATA: &str = "-3.4028234663852886e+38";

/// Rows in each compressed strip (about 64 KiB of a 1024-cell tile).
const TIFF_ROWS_PER_STRIP: usize = 16;

/// The local CRS as WKT 1, for GDAL's reading of a PCS citation ("ESRI PE String = "), so
/// that its datum has a name: GeoTIFF's keys have none for an engineering datum.
const LOCAL_CRS_WKT: &str = "LOCAL_CS[\"texfrac local terrain grid\",\
LOCAL_DATUM[\"texfrac terrain, world origin (x, z) = (0, 0)\",32767],\
UNIT[\"metre\",1,AUTHORITY[\"EPSG\",\"9001\"]],AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH]]";

/// The GeoKey directory and its ASCII parameters for `map`.
fn geo_keys(map: &MapPlace) -> (Vec<u16>, String) {
    // (key, location, count, value), in key order: GTModelType, GTRasterType =
    // pixel-is-point (2), GTCitation, the CRS, and VerticalUnits = metre (9001).
    let ascii = |at: usize, text: &str| [34737, text.len() as u16, at as u16];
    let mut keys: Vec<[u16; 4]> = Vec::new();
    let mut params = String::new();
    let mut cite = |key: u16, text: String, keys: &mut Vec<[u16; 4]>| {
        let [tag, count, at] = ascii(params.len(), &text);
        keys.push([key, tag, count, at]);
        params.push_str(&text);
    };
    match map.epsg {
        Some(code) => {
            keys.push([1024, 0, 1, 1]); // projected
            keys.push([1025, 0, 1, 2]);
            cite(
                1026,
                format!("texfrac terrain tiles, EPSG:{code}|"),
                &mut keys,
            );
            keys.push([3072, 0, 1, code]);
        }
        None => {
            // User-defined model type: GDAL and PROJ read it as an engineering (local)
            // CRS named by the citation, in ProjLinearUnits.
            keys.push([1024, 0, 1, 32767]);
            keys.push([1025, 0, 1, 2]);
            cite(1026, "texfrac local terrain grid|".into(), &mut keys);
            cite(
                3073,
                format!("ESRI PE String = {LOCAL_CRS_WKT}|"),
                &mut keys,
            );
            keys.push([3076, 0, 1, 9001]);
        }
    }
    keys.push([4099, 0, 1, 9001]);
    let mut dir = vec![1, 1, 0, keys.len() as u16];
    dir.extend(keys.iter().flatten());
    (dir, params)
}

/// A row of `f32` as TIFF's floating-point predictor (3) stores it: the samples' bytes
/// split into planes, most significant first, then each byte less the one before.
fn float_predicted(row: &[f32], out: &mut Vec<u8>) {
    let at = out.len();
    let n = row.len();
    out.resize(at + 4 * n, 0);
    for (k, v) in row.iter().enumerate() {
        for (p, b) in v.to_be_bytes().into_iter().enumerate() {
            out[at + p * n + k] = b;
        }
    }
    for i in (at + 1..at + 4 * n).rev() {
        out[i] = out[i].wrapping_sub(out[i - 1]);
    }
}

/// A GeoTIFF of f32 heights (see [`TileFormat::Tiff`]): strips of 16 rows, DEFLATE with
/// the floating-point predictor, the band's unit (metre) and no-data value in GDAL's tags.
pub(crate) fn geotiff_bytes(heights: &[f32], place: &TilePlace, map: &MapPlace) -> Vec<u8> {
    use std::io::Write;
    use tiff::encoder::TiffEncoder;
    use tiff::tags::Tag;
    let (w, d) = (place.window.width(), place.window.depth());
    let (x, z) = place.origin();
    let mut out = Cursor::new(Vec::new());
    let mut enc = TiffEncoder::new(&mut out).expect("writing to memory cannot fail");
    let mut dir = enc.image_directory().expect("in memory");
    let (mut offsets, mut counts) = (Vec::new(), Vec::new());
    let mut raw = Vec::with_capacity(4 * w * TIFF_ROWS_PER_STRIP);
    for strip in heights.chunks(w * TIFF_ROWS_PER_STRIP) {
        raw.clear();
        strip
            .chunks(w)
            .for_each(|row| float_predicted(row, &mut raw));
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&raw).expect("in memory");
        let packed = z.finish().expect("in memory");
        offsets.push(dir.write_data(&packed[..]).expect("in memory") as u32);
        counts.push(packed.len() as u32);
    }
    let s = place.spacing;
    let (e, n) = map.origin;
    let (keys, citation) = geo_keys(map);
    let t = |r: tiff::TiffResult<()>| r.expect("in memory");
    t(dir.write_tag(Tag::ImageWidth, w as u32));
    t(dir.write_tag(Tag::ImageLength, d as u32));
    t(dir.write_tag(Tag::BitsPerSample, 32u16));
    t(dir.write_tag(Tag::Compression, 8u16)); // Adobe DEFLATE
    t(dir.write_tag(Tag::PhotometricInterpretation, 1u16)); // black is zero
    t(dir.write_tag(Tag::StripOffsets, &offsets[..]));
    t(dir.write_tag(Tag::SamplesPerPixel, 1u16));
    t(dir.write_tag(Tag::RowsPerStrip, TIFF_ROWS_PER_STRIP as u32));
    t(dir.write_tag(Tag::StripByteCounts, &counts[..]));
    t(dir.write_tag(Tag::PlanarConfiguration, 1u16));
    t(dir.write_tag(Tag::Predictor, 3u16)); // floating point
    t(dir.write_tag(Tag::SampleFormat, 3u16)); // IEEE float
    t(dir.write_tag(Tag::ModelPixelScaleTag, &[s, s, 0.0][..]));
    t(dir.write_tag(
        Tag::ModelTiepointTag,
        &[0.0, 0.0, 0.0, e + x, n - z, 0.0][..],
    ));
    t(dir.write_tag(Tag::GeoKeyDirectoryTag, &keys[..]));
    t(dir.write_tag(Tag::GeoAsciiParamsTag, &citation[..]));
    let unit = "<GDALMetadata>\n  <Item name=\"UNITTYPE\" sample=\"0\" role=\"unittype\">metre</Item>\n</GDALMetadata>\n";
    t(dir.write_tag(Tag::Unknown(42112), unit)); // GDAL_METADATA
    t(dir.write_tag(Tag::Unknown(42113), TIFF_NODATA)); // GDAL_NODATA
    dir.finish().expect("in memory");
    out.into_inner()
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
        TileFormat::Glb => super::glb::glb_heights(path, n)?,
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
    let faces = texfrac_meshio::ObjFaces::Skip;
    let count = texfrac_meshio::stream_vertices(file, format.extension(), faces, &mut put)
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
