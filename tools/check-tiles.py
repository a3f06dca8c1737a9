"""Reads texfrac tile sets with libraries texfrac does not use and checks them.

Usage: check-tiles.py ROOT, where ROOT holds one tile set a format (png16, exr, tiff, glb)
of one terrain, and the sets tiff-map (--crs EPSG:32633 --origin 500000,4000000) and
glb-quantized (--glb-quantize --skirts), as tools/test writes them. Each tile is read by
an independent library: Pillow (16-bit PNG and its text chunks), OpenEXR (values and the
tile's place in the header), rasterio (GeoTIFF: CRS, pixel-is-point transform, unit,
no-data, compression, values) and pygltflib (binary glTF: node translation and scale,
accessors as KHR_mesh_quantization reads them, UVs, material, skirts). Checks: every
tile's size and height range are the index's; neighbouring tiles share their edge values
exactly; EXR and GeoTIFF hold the same f32 heights; the PNG codes decode to within half a
code of them and glb heights to within half a height step; glTF positions are the grid,
placed by the node. Exits 1 with the reasons on any failure.
"""

import json
import sys
from pathlib import Path

import numpy as np
import OpenEXR
import pygltflib
import rasterio
from PIL import Image

problems = []


def fail(message):
    problems.append(message)


def index_of(folder):
    return json.loads((folder / "tiles.json").read_text())


def finest(index):
    return max(index["levels"], key=lambda l: l["level"])


def read_png(path, tile, index):
    im = Image.open(path)
    q = index["quantisation"]
    if im.mode not in ("I;16", "I;16B", "I"):
        fail(f"{path}: mode {im.mode}, not 16-bit greyscale")
    for key, want in (("texfrac:height_scale", q["scale"]), ("texfrac:height_offset", q["offset"])):
        got = float(im.text.get(key, "nan"))
        if got != want:
            fail(f"{path}: text chunk {key} = {got}, the index says {want}")
    codes = np.asarray(im, dtype=np.float64)
    return q["offset"] + q["scale"] * codes


def read_exr(path, tile, index):
    with OpenEXR.File(str(path)) as f:
        header = f.header()
        level = finest(index)["level"]
        d = index["root_size"] / 2 ** level
        want = {"texfrac:x0": tile["x0"], "texfrac:z0": tile["z0"], "texfrac:nx": tile["nx"], "texfrac:nz": tile["nz"],
                "texfrac:level": level, "texfrac:spacing": d, "texfrac:world_x": tile["x0"] * d, "texfrac:world_z": tile["z0"] * d}
        for key, value in want.items():
            if header.get(key) != value:
                fail(f"{path}: header attribute {key} = {header.get(key)}, the tile's is {value}")
        channels = f.channels()
        return np.asarray(channels["Y"].pixels, dtype=np.float32).astype(np.float64)


def read_tiff(path, tile, index, crs=None, origin=(0.0, 0.0)):
    with rasterio.open(path) as src:
        level = finest(index)["level"]
        d = index["root_size"] / 2 ** level
        if crs is None:
            if src.crs is None or "ENGCRS" not in src.crs.to_wkt(version="WKT2_2019") or "metre" not in src.crs.to_wkt():
                fail(f"{path}: CRS {src.crs} is not a local engineering one in metres")
        elif src.crs != rasterio.crs.CRS.from_string(crs):
            fail(f"{path}: CRS {src.crs}, not {crs}")
        if src.tags().get("AREA_OR_POINT") != "Point":
            fail(f"{path}: not pixel-is-point: {src.tags()}")
        if src.units != ("metre",) or src.nodata != float(np.finfo(np.float32).min):
            fail(f"{path}: band unit {src.units} and no-data {src.nodata}, not metre and the lowest f32")
        structure = src.tags(ns="IMAGE_STRUCTURE")
        if structure.get("COMPRESSION") != "DEFLATE" or structure.get("PREDICTOR") != "3":
            fail(f"{path}: compression {structure}, not DEFLATE with the float predictor")
        # GDAL moves a pixel-is-point tie point to the pixel's corner: half a pixel up-left.
        want = (origin[0] + tile["x0"] * d - d / 2, origin[1] - tile["z0"] * d + d / 2)
        t = src.transform
        if not (np.isclose(t.c, want[0]) and np.isclose(t.f, want[1]) and np.isclose(t.a, d) and np.isclose(t.e, -d)):
            fail(f"{path}: transform {t} is not spacing {d} from {want}")
        return src.read(1).astype(np.float64)


def read_tiff_on_map(path, tile, index):
    return read_tiff(path, tile, index, crs="EPSG:32633", origin=(500000.0, 4000000.0))


COMPONENTS = {5126: "<f4", 5122: "<i2", 5123: "<u2", 5120: "i1", 5125: "<u4"}
NORMALISED = {5122: 32767.0, 5123: 65535.0, 5120: 127.0}


def accessor(g, k):
    """Accessor k's elements, as glTF and KHR_mesh_quantization define them."""
    acc = g.accessors[k]
    view = g.bufferViews[acc.bufferView]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[acc.type]
    dtype = np.dtype(COMPONENTS[acc.componentType])
    stride = view.byteStride or width * dtype.itemsize
    blob = g.binary_blob()
    raw = np.ndarray((acc.count, width), dtype=dtype, buffer=blob, offset=view.byteOffset + (acc.byteOffset or 0), strides=(stride, dtype.itemsize))
    out = raw.astype(np.float64)
    return out / NORMALISED[acc.componentType] if acc.normalized else out


def read_glb(path, tile, index):
    g = pygltflib.GLTF2().load(str(path))
    level = finest(index)["level"]
    d = index["root_size"] / 2 ** level
    step = index["height_step"]
    node = g.nodes[0]
    t = node.translation
    scale = node.scale or [1.0, 1.0, 1.0]
    if not np.allclose([t[0], t[2]], [tile["x0"] * d, tile["z0"] * d]) or t[1] / step != round(t[1] / step):
        fail(f"{path}: node translation {t} is not the first vertex and a whole number of height steps")
    prim = g.meshes[node.mesh].primitives[0]
    material = g.materials[prim.material].pbrMetallicRoughness
    if material.metallicFactor != 0:
        fail(f"{path}: the material is metallic ({material.metallicFactor})")
    pos = accessor(g, prim.attributes.POSITION) * scale
    w, h = tile["nx"] + 1, tile["nz"] + 1
    grid, skirt = pos[: w * h], pos[w * h :]
    i, j = np.meshgrid(np.arange(w), np.arange(h))
    if not (np.allclose(grid[:, 0], i.ravel() * d) and np.allclose(grid[:, 2], j.ravel() * d)):
        fail(f"{path}: positions are not the tile's grid")
    extent = finest(index)["tiles"]
    ex0, ez0 = min(e["x0"] for e in extent), min(e["z0"] for e in extent)
    enx = max(e["x0"] + e["nx"] for e in extent) - ex0
    enz = max(e["z0"] + e["nz"] for e in extent) - ez0
    uv = accessor(g, prim.attributes.TEXCOORD_0)[: w * h]
    want = np.stack([(tile["x0"] + i.ravel() - ex0) / enx, (tile["z0"] + j.ravel() - ez0) / enz], axis=1)
    if not np.allclose(uv, want, atol=1e-5):
        fail(f"{path}: UVs do not run 0 to 1 over the set")
    cells = 6 * tile["nx"] * tile["nz"]
    borders = 2 * (tile["nx"] + tile["nz"])
    idx_acc = g.accessors[prim.indices]
    if len(skirt) not in (0, borders) or idx_acc.count != cells + 6 * len(skirt):
        fail(f"{path}: {idx_acc.count} indices, {len(skirt)} skirt vertices for {tile['nx']} x {tile['nz']} cells")
    if len(skirt) and not np.all(skirt[:, 1] < grid[:, 1].max()):
        fail(f"{path}: skirt vertices do not hang below the tile")
    return (t[1] + grid[:, 1]).reshape(h, w)


READERS = {"png16": read_png, "exr": read_exr, "tiff": read_tiff, "glb": read_glb}
# Further sets tools/test writes, and how to read them: GeoTIFF on a map (EPSG:32633,
# origin 500000,4000000) and quantised glb with skirts.
EXTRA = {"tiff-map": read_tiff_on_map, "glb-quantized": read_glb}


def read_set(folder, reader):
    index = index_of(folder)
    tiles = {}
    for tile in finest(index)["tiles"]:
        path = folder / tile["file"]
        h = reader(path, tile, index)
        if h.shape != (tile["nz"] + 1, tile["nx"] + 1):
            fail(f"{path}: {h.shape} samples for a {tile['nx']} x {tile['nz']}-cell tile")
            continue
        if (h.min(), h.max()) != (tile["min"], tile["max"]):
            fail(f"{path}: range {h.min()} to {h.max()}, the index says {tile['min']} to {tile['max']}")
        tiles[(tile["x0"], tile["z0"])] = (tile, h)
    return index, tiles


def check_edges(name, tiles):
    shared = 0
    for (x0, z0), (tile, h) in tiles.items():
        right = tiles.get((x0 + tile["nx"], z0))
        if right is not None:
            shared += 1
            if not np.array_equal(h[:, -1], right[1][:, 0]):
                fail(f"{name}: {tile['file']} and {right[0]['file']} differ on their shared edge")
        below = tiles.get((x0, z0 + tile["nz"]))
        if below is not None:
            shared += 1
            if not np.array_equal(h[-1, :], below[1][0, :]):
                fail(f"{name}: {tile['file']} and {below[0]['file']} differ on their shared edge")
    return shared


def main():
    root = Path(sys.argv[1])
    sets = {name: read_set(root / name, reader) for name, reader in {**READERS, **EXTRA}.items()}
    for name, (_, tiles) in sets.items():
        print(f"{name}: {len(tiles)} tiles, {check_edges(name, tiles)} shared edges compared")
    exr = sets["exr"][1]
    q = sets["png16"][0]["quantisation"]
    for key, (tile, h) in exr.items():
        if not np.array_equal(sets["tiff"][1][key][1], h) or not np.array_equal(sets["tiff-map"][1][key][1], h):
            fail(f"tiff tile at {key}: heights differ from the EXR tile {tile['file']}")
        # glb heights are whole height steps from the tile's base: within half a step of
        # the terrain's, whose f32 rounding the EXR holds.
        for name in ("glb", "glb-quantized"):
            step = sets[name][0]["height_step"]
            err = np.abs(sets[name][1][key][1] - h).max()
            if err > 0.5 * step + np.abs(h).max() * 2.0**-24:
                fail(f"{name} tile at {key}: {err} from the EXR heights, over half a height step ({step})")
        err = np.abs(sets["png16"][1][key][1] - h).max()
        if err > 0.5 * q["scale"] * (1 + 1e-6) + 1e-7 * np.abs(h).max():
            fail(f"png16 {tile['file']}: {err} from the EXR heights, over half a code ({q['scale'] / 2})")
    for p in problems:
        print("check-tiles:", p, file=sys.stderr)
    if problems:
        sys.exit(1)
    print(f"check-tiles: all {sum(len(t) for _, t in sets.values())} tiles read back by Pillow, OpenEXR, rasterio and pygltflib agree")


if __name__ == "__main__":
    main()
