"""Reads texfrac tile sets with libraries texfrac does not use and checks them.

Usage: check-tiles.py ROOT, where ROOT holds one tile set a format (png16, exr, tiff, glb)
of one terrain, as tools/test writes them. Each tile is read by an independent library:
Pillow (16-bit PNG and its text chunks), OpenEXR, rasterio (GeoTIFF: CRS, pixel-is-point
transform, values) and pygltflib (binary glTF: node translation, accessors). Checks:
every tile's size and height range are the index's; neighbouring tiles share their edge
values exactly; the float formats hold the same f32 heights; the PNG codes decode to
within half a step of them; glTF positions are the grid, translated by the node. Exits 1
with the reasons on any failure.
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
        channels = f.channels()
        return np.asarray(channels["Y"].pixels, dtype=np.float32).astype(np.float64)


def read_tiff(path, tile, index):
    with rasterio.open(path) as src:
        level = finest(index)["level"]
        d = index["root_size"] / 2 ** level
        if src.crs is None or "metre" not in src.crs.to_wkt():
            fail(f"{path}: CRS {src.crs} is not a local one in metres")
        if src.tags().get("AREA_OR_POINT") != "Point":
            fail(f"{path}: not pixel-is-point: {src.tags()}")
        # GDAL moves a pixel-is-point tie point to the pixel's corner: half a pixel up-left.
        want = (tile["x0"] * d - d / 2, -tile["z0"] * d + d / 2)
        t = src.transform
        if not (np.isclose(t.c, want[0]) and np.isclose(t.f, want[1]) and np.isclose(t.a, d) and np.isclose(t.e, -d)):
            fail(f"{path}: transform {t} is not spacing {d} from {want}")
        return src.read(1).astype(np.float64)


def read_glb(path, tile, index):
    g = pygltflib.GLTF2().load(str(path))
    level = finest(index)["level"]
    d = index["root_size"] / 2 ** level
    node = g.nodes[0]
    if not np.allclose(node.translation, [tile["x0"] * d, 0.0, tile["z0"] * d]):
        fail(f"{path}: node translation {node.translation}")
    prim = g.meshes[node.mesh].primitives[0]
    acc = g.accessors[prim.attributes.POSITION]
    view = g.bufferViews[acc.bufferView]
    blob = g.binary_blob()
    pos = np.frombuffer(blob, dtype="<f4", count=3 * acc.count, offset=view.byteOffset).reshape(-1, 3)
    w, h = tile["nx"] + 1, tile["nz"] + 1
    i, j = np.meshgrid(np.arange(w), np.arange(h))
    if not (np.allclose(pos[:, 0], (i.ravel() * d).astype(np.float32)) and np.allclose(pos[:, 2], (j.ravel() * d).astype(np.float32))):
        fail(f"{path}: positions are not the tile's grid")
    idx_acc = g.accessors[prim.indices]
    if idx_acc.count != 6 * tile["nx"] * tile["nz"]:
        fail(f"{path}: {idx_acc.count} indices for {tile['nx']} x {tile['nz']} cells")
    return pos[:, 1].astype(np.float64).reshape(h, w)


READERS = {"png16": read_png, "exr": read_exr, "tiff": read_tiff, "glb": read_glb}


def read_set(folder):
    index = index_of(folder)
    reader = READERS[index["format"]]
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
    sets = {name: read_set(root / name) for name in READERS}
    for name, (_, tiles) in sets.items():
        print(f"{name}: {len(tiles)} tiles, {check_edges(name, tiles)} shared edges compared")
    exr = sets["exr"][1]
    q = sets["png16"][0]["quantisation"]
    for key, (tile, h) in exr.items():
        for other in ("tiff", "glb"):
            if not np.array_equal(sets[other][1][key][1], h):
                fail(f"{other} tile at {key}: heights differ from the EXR tile {tile['file']}")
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
