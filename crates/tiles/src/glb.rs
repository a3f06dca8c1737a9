//! Binary glTF tiles: one node a tile, its translation holding the tile's first vertex and
//! base height, so positions stay small and `f32` keeps its precision however far the tile
//! lies from the origin.
//!
//! Heights are whole multiples of the set's height step (a power of two, in `tiles.json`)
//! counted from the tile's base height (also a multiple), so `base + stored` is exact and
//! is the same number in every tile holding a vertex: neighbours' edges and the levels of
//! detail agree bit for bit although each tile has its own base.

use std::path::Path;

use super::{TileError, TilePlace};
use texfrac_fractal::TileWindow;

/// Most height codes (multiples of the step from the base) `f32` positions hold exactly.
const F32_CODES: i64 = 1 << 24;

/// Most height codes `i16` positions (the quantised form) hold.
const I16_CODES: i64 = i16::MAX as i64;

/// How the tiles of one set are stored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GlbLayout {
    /// Heights are whole multiples of this (world units, a power of two).
    pub step: f64,
    /// Skirt depth in steps (0: no skirts).
    pub skirt_steps: i64,
    /// `KHR_mesh_quantization`: `i16` positions scaled by the node, `i8` normals and
    /// `u16` UVs.
    pub quantized: bool,
}

impl GlbLayout {
    /// The layout for a set whose tiles each span at most `span` in height (a bound), with
    /// heights up to `magnitude` from zero, and skirts `skirt` deep.
    pub fn new(span: f64, magnitude: f64, skirt: f64, quantized: bool) -> GlbLayout {
        let codes = if quantized { I16_CODES } else { F32_CODES };
        // The base is the tile's mid-height, so codes reach half the span, plus the skirt
        // below, plus a step or two of rounding; the floor keeps `height / step` well
        // inside f64's integers.
        let need = (span + 2.0 * skirt).max(magnitude * 2f64.powi(-20));
        let step = if need > 0.0 {
            2f64.powi((need / (2.0 * (codes - 4) as f64)).log2().ceil() as i32)
        } else {
            1.0
        };
        GlbLayout {
            step,
            skirt_steps: if skirt > 0.0 {
                (skirt / step).round().max(1.0) as i64
            } else {
                0
            },
            quantized,
        }
    }
}

/// One tile's mesh to store: its grid heights (world units, row-major) and the normals and
/// triangles of its grid, and the level's extent, over which UVs run from 0 to 1.
pub(crate) struct GlbTile<'a> {
    pub place: &'a TilePlace,
    pub heights: &'a [f64],
    pub normals: &'a [[f32; 3]],
    pub triangles: &'a [[u32; 3]],
    pub extent: TileWindow,
    pub name: String,
}

/// The grid's border, walked so that each step `e` has the outside on the side of
/// `y x e`: north edge towards `+x`, east towards `+z`, south towards `-x`, west towards
/// `-z`. Grid indices.
fn border_loop(w: usize, d: usize) -> Vec<u32> {
    let at = |i: usize, j: usize| (j * w + i) as u32;
    let mut out: Vec<u32> = (0..w).map(|i| at(i, 0)).collect();
    out.extend((1..d).map(|j| at(w - 1, j)));
    out.extend((0..w - 1).rev().map(|i| at(i, d - 1)));
    out.extend((1..d - 1).rev().map(|j| at(0, j)));
    out
}

/// A normal as `i8` normalised components, nudged by a code where rounding leaves it too
/// far from unit length for glTF validators (they allow 0.00674).
fn normal_i8(n: [f32; 3]) -> [i8; 3] {
    let q = n.map(|v| (v * 127.0).round().clamp(-127.0, 127.0) as i32);
    let error = |c: [i32; 3]| {
        let l: f64 = c.iter().map(|&v| (f64::from(v) / 127.0).powi(2)).sum();
        (l.sqrt() - 1.0).abs()
    };
    let mut best = q;
    if error(q) > 0.005 {
        for d in 0..27 {
            let c = [q[0] + d % 3 - 1, q[1] + d / 3 % 3 - 1, q[2] + d / 9 - 1];
            if c.iter().all(|v| v.abs() <= 127) && error(c) < error(best) {
                best = c;
            }
        }
    }
    best.map(|v| v as i8)
}

/// A vertex to store: grid indices, height code, and the grid vertex whose normal and UV
/// it has (itself, or the border vertex a skirt vertex hangs from).
#[derive(Clone, Copy)]
struct Vertex {
    i: usize,
    j: usize,
    code: i64,
    of: usize,
}

/// The tile's base height code and its grid's height codes from it; an error when one
/// is beyond what the layout stores.
fn height_codes(heights: &[f64], layout: &GlbLayout) -> Result<(i64, Vec<i64>), String> {
    let q = layout.step;
    let (lo, hi) = texfrac_fractal::height_range(heights);
    let base = ((lo + hi) / 2.0 / q).round() as i64;
    let codes: Vec<i64> = heights
        .iter()
        .map(|&h| (h / q).round() as i64 - base)
        .collect();
    let most = if layout.quantized {
        I16_CODES
    } else {
        F32_CODES
    };
    let reach = codes.iter().map(|c| c.abs()).max().unwrap_or(0) + layout.skirt_steps;
    if reach > most {
        return Err(format!(
            "heights {lo} to {hi} reach {reach} height steps of {q} from the tile's base, more than the {most} a glb tile holds"
        ));
    }
    Ok((base, codes))
}

/// The vertices (the grid row by row, then one skirt vertex under each border vertex) and
/// triangles (the grid's, then two a border edge for the skirt, facing outwards).
fn with_skirts(tile: &GlbTile, codes: &[i64], skirt: i64) -> (Vec<Vertex>, Vec<[u32; 3]>) {
    let w = tile.place.window;
    let (nw, nd) = (w.width(), w.depth());
    let border = if skirt > 0 {
        border_loop(nw, nd)
    } else {
        Vec::new()
    };
    let at = |k: usize, code: i64| Vertex {
        i: k % nw,
        j: k / nw,
        code,
        of: k,
    };
    let grid = (0..nw * nd).map(|k| at(k, codes[k]));
    let below = border
        .iter()
        .map(|&b| at(b as usize, codes[b as usize] - skirt));
    let vertices = grid.chain(below).collect();
    let mut triangles: Vec<[u32; 3]> = tile.triangles.to_vec();
    let (n, m) = ((nw * nd) as u32, border.len() as u32);
    for k in 0..m {
        let (p, pq) = (border[k as usize], border[((k + 1) % m) as usize]);
        let (s, sq) = (n + k, n + (k + 1) % m);
        triangles.push([p, pq, sq]);
        triangles.push([p, sq, s]);
    }
    (vertices, triangles)
}

/// The per-component least and greatest of `values`.
fn bounds<T: Copy + PartialOrd>(values: &[[T; 3]]) -> ([T; 3], [T; 3]) {
    let (mut lo, mut hi) = (values[0], values[0]);
    for v in values {
        for k in 0..3 {
            if v[k] < lo[k] {
                lo[k] = v[k];
            }
            if v[k] > hi[k] {
                hi[k] = v[k];
            }
        }
    }
    (lo, hi)
}

/// `KHR_mesh_quantization` attributes: `i16` positions (grid indices and height codes,
/// which the node's scale makes world units), `i8` normals, `u16` UVs. Their accessors.
fn quantized_attributes(
    out: &mut GlbBuilder,
    vertices: &[Vertex],
    tile: &GlbTile,
    uv: impl Fn(&Vertex) -> [f64; 2],
) -> [usize; 3] {
    let n = vertices.len();
    let pos: Vec<[i16; 3]> = vertices
        .iter()
        .map(|v| [v.i as i16, v.code as i16, v.j as i16])
        .collect();
    let (lo, hi) = bounds(&pos);
    let bytes = pos.iter().flat_map(|p| {
        let [a, b, c] = p.map(i16::to_le_bytes);
        [a[0], a[1], b[0], b[1], c[0], c[1], 0, 0] // padded to 4-byte elements
    });
    let position = out.attribute(bytes.collect(), 8, 5122, false, "VEC3", n);
    out.accessors[position]["min"] = serde_json::json!(lo);
    out.accessors[position]["max"] = serde_json::json!(hi);
    let normals = vertices.iter().flat_map(|v| {
        let [a, b, c] = normal_i8(tile.normals[v.of]);
        [a as u8, b as u8, c as u8, 0]
    });
    let normal = out.attribute(normals.collect(), 4, 5120, true, "VEC3", n);
    let uvs = vertices.iter().flat_map(|v| {
        uv(v)
            .map(|t| ((t * 65535.0).round() as u16).to_le_bytes())
            .concat()
    });
    let texcoord = out.attribute(uvs.collect(), 4, 5123, true, "VEC2", n);
    [position, normal, texcoord]
}

/// `f32` attributes: positions relative to the node (heights `code * step`, exact),
/// normals, UVs. Their accessors.
fn float_attributes(
    out: &mut GlbBuilder,
    vertices: &[Vertex],
    tile: &GlbTile,
    uv: impl Fn(&Vertex) -> [f64; 2],
    step: f64,
) -> [usize; 3] {
    let (n, s) = (vertices.len(), tile.place.spacing);
    let pos: Vec<[f32; 3]> = vertices
        .iter()
        .map(|v| {
            let y = v.code as f64 * step;
            [(v.i as f64 * s) as f32, y as f32, (v.j as f64 * s) as f32]
        })
        .collect();
    let (lo, hi) = bounds(&pos);
    let bytes = pos.iter().flatten().flat_map(|v| v.to_le_bytes());
    let position = out.attribute(bytes.collect(), 12, 5126, false, "VEC3", n);
    out.accessors[position]["min"] = serde_json::json!(lo);
    out.accessors[position]["max"] = serde_json::json!(hi);
    let normals = vertices
        .iter()
        .flat_map(|v| tile.normals[v.of])
        .flat_map(f32::to_le_bytes);
    let normal = out.attribute(normals.collect(), 12, 5126, false, "VEC3", n);
    let uvs = vertices
        .iter()
        .flat_map(|v| uv(v).map(|t| t as f32))
        .flat_map(f32::to_le_bytes);
    let texcoord = out.attribute(uvs.collect(), 8, 5126, false, "VEC2", n);
    [position, normal, texcoord]
}

/// The binary glTF of a tile (positions relative to the node's translation, which holds
/// the tile's first vertex and base height), and the heights it stores (`base + code *
/// step`) for the grid's vertices; an error when a height is too far from the base for
/// the layout.
pub(crate) fn glb_bytes(tile: &GlbTile, layout: &GlbLayout) -> Result<(Vec<u8>, Vec<f64>), String> {
    let q = layout.step;
    let (base, codes) = height_codes(tile.heights, layout)?;
    let stored: Vec<f64> = codes.iter().map(|&c| (base + c) as f64 * q).collect();
    let (vertices, triangles) = with_skirts(tile, &codes, layout.skirt_steps);
    let (w, e) = (tile.place.window, tile.extent);
    let uv = |v: &Vertex| {
        [
            (w.x0 + v.i as i64 - e.x0) as f64 / e.nx as f64,
            (w.z0 + v.j as i64 - e.z0) as f64 / e.nz as f64,
        ]
    };
    let mut out = GlbBuilder::default();
    let [position, normal, texcoord] = if layout.quantized {
        quantized_attributes(&mut out, &vertices, tile, uv)
    } else {
        float_attributes(&mut out, &vertices, tile, uv, q)
    };
    let indices = out.indices(&triangles, layout.quantized && vertices.len() < 65535);
    let ((x, z), s) = (tile.place.origin(), tile.place.spacing);
    let mut node = serde_json::json!({
        "name": tile.name, "mesh": 0, "translation": [x, base as f64 * q, z]
    });
    if layout.quantized {
        node["scale"] = serde_json::json!([s, q, s]);
    }
    let mut json = serde_json::json!({
        "asset": {"version": "2.0", "generator": concat!("texfrac ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [node],
        "materials": [{"name": "terrain", "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0}}],
        "meshes": [{"name": tile.name, "primitives": [{
            "attributes": {"POSITION": position, "NORMAL": normal, "TEXCOORD_0": texcoord},
            "indices": indices, "material": 0, "mode": 4
        }]}],
    });
    if layout.quantized {
        json["extensionsUsed"] = serde_json::json!(["KHR_mesh_quantization"]);
        json["extensionsRequired"] = serde_json::json!(["KHR_mesh_quantization"]);
    }
    Ok((out.finish(json), stored))
}

/// A glb's binary chunk and the buffer views and accessors that point into it.
#[derive(Default)]
struct GlbBuilder {
    bin: Vec<u8>,
    views: Vec<serde_json::Value>,
    accessors: Vec<serde_json::Value>,
}

impl GlbBuilder {
    /// Appends `bytes` as a view (4-byte aligned) and an accessor over it; its index.
    fn view(
        &mut self,
        bytes: Vec<u8>,
        view: serde_json::Value,
        accessor: serde_json::Value,
    ) -> usize {
        let mut view = view;
        view["buffer"] = 0.into();
        view["byteOffset"] = self.bin.len().into();
        view["byteLength"] = bytes.len().into();
        self.bin.extend(bytes);
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut accessor = accessor;
        accessor["bufferView"] = self.views.len().into();
        self.views.push(view);
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// A vertex attribute of `count` elements `stride` bytes apart.
    fn attribute(
        &mut self,
        bytes: Vec<u8>,
        stride: usize,
        component: u32,
        normalized: bool,
        kind: &str,
        count: usize,
    ) -> usize {
        let mut accessor =
            serde_json::json!({"componentType": component, "count": count, "type": kind});
        if normalized {
            accessor["normalized"] = true.into();
        }
        self.view(
            bytes,
            serde_json::json!({"byteStride": stride, "target": 34962}),
            accessor,
        )
    }

    /// The triangles' indices, `u16` when `short` (fewer than 65535 vertices), else `u32`.
    fn indices(&mut self, triangles: &[[u32; 3]], short: bool) -> usize {
        let flat = triangles.iter().flatten();
        let (bytes, component): (Vec<u8>, u32) = if short {
            (flat.flat_map(|&v| (v as u16).to_le_bytes()).collect(), 5123)
        } else {
            (flat.flat_map(|&v| v.to_le_bytes()).collect(), 5125)
        };
        let accessor = serde_json::json!({"componentType": component, "count": 3 * triangles.len(), "type": "SCALAR"});
        self.view(bytes, serde_json::json!({"target": 34963}), accessor)
    }

    /// The glb file of `json` with this binary chunk.
    fn finish(self, mut json: serde_json::Value) -> Vec<u8> {
        json["buffers"] = serde_json::json!([{"byteLength": self.bin.len()}]);
        json["bufferViews"] = self.views.into();
        json["accessors"] = self.accessors.into();
        let mut text = json.to_string().into_bytes();
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + 8 + self.bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((text.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(text);
        out.extend((self.bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(self.bin);
        out
    }
}

fn bad_tile(path: &Path, reason: impl Into<String>) -> TileError {
    TileError::Tile {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// The heights of the first `n` vertices (the grid, row by row, as [`glb_bytes`] writes
/// them; skirt vertices follow): the node's translation `y` plus its scale times the
/// stored `y`, `f32` or `i16`/`u16` as `KHR_mesh_quantization` allows.
pub(crate) fn glb_heights(path: &Path, n: usize) -> Result<Vec<f64>, TileError> {
    let bytes = std::fs::read(path).map_err(|e| TileError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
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
    let node = &json["nodes"][0];
    let number = |v: &serde_json::Value, default: f64| {
        if v.is_null() {
            Some(default)
        } else {
            v.as_f64()
        }
    };
    let (Some(ty), Some(sy)) = (
        number(&node["translation"][1], 0.0),
        number(&node["scale"][1], 1.0),
    ) else {
        return Err(bad_tile(
            path,
            "node 0's translation or scale is not numbers",
        ));
    };
    let mesh = node["mesh"].as_u64().unwrap_or(u64::MAX) as usize;
    let at = json["meshes"][mesh]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap_or(u64::MAX) as usize;
    let accessor = &json["accessors"][at];
    let view = &json["bufferViews"][accessor["bufferView"].as_u64().unwrap_or(u64::MAX) as usize];
    let (Some(count), Some(offset), Some(component)) = (
        accessor["count"].as_u64(),
        view["byteOffset"]
            .as_u64()
            .or(Some(0))
            .filter(|_| view.is_object()),
        accessor["componentType"].as_u64(),
    ) else {
        return Err(bad_tile(path, "no position accessor"));
    };
    let (size, read): (usize, fn(&[u8]) -> f64) = match (
        component,
        accessor["normalized"].as_bool(),
    ) {
        (5126, _) => (4, |b| {
            f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        }),
        (5122, None | Some(false)) => (2, |b| f64::from(i16::from_le_bytes([b[0], b[1]]))),
        (5123, None | Some(false)) => (2, |b| f64::from(u16::from_le_bytes([b[0], b[1]]))),
        (c, _) => {
            return Err(bad_tile(
                path,
                format!(
                    "positions of component type {c} (texfrac reads float, short and unsigned short)"
                ),
            ));
        }
    };
    let stride = view["byteStride"].as_u64().map_or(3 * size, |s| s as usize);
    if (count as usize) < n {
        return Err(bad_tile(
            path,
            format!("{count} vertices for a grid of {n}"),
        ));
    }
    let start = bin_at + offset as usize + accessor["byteOffset"].as_u64().unwrap_or(0) as usize;
    let end = start + stride * (n.max(1) - 1) + 3 * size;
    let data = bytes
        .get(start..end)
        .ok_or_else(|| bad_tile(path, "positions run past the file"))?;
    Ok((0..n)
        .map(|k| ty + sy * read(&data[k * stride + size..]))
        .collect())
}
