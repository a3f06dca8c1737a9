"""Terrains, images and verifications on Dask: terrains as chunked dask arrays whose
chunks are tiles (and written to Zarr stores), images as dask arrays whose chunks are
windows of the image, and many scenes' verifications as tasks gathered into one report.

A terrain's tiles are independent by construction (each is computed from its own
ancestry, bit for bit what the same vertices are in any other tile), and so are an
image's windows (a pixel's rays and jitter depend on its place in the whole image
alone), so both map onto dask arrays chunk for chunk, and any Dask scheduler computes
them: the threaded one, a ``distributed.LocalCluster`` of worker processes, or a cluster
of many machines. Needs ``pip install 'texfrac[dask]'`` (dask, distributed, zarr).

>>> import numpy as np, texfrac, texfrac.dask
>>> a = texfrac.dask.terrain_array(h=0.8, levels=6, chunk=16)
>>> a.shape, a.chunksize
((65, 65), (16, 16))
>>> bool(np.array_equal(a.compute(), texfrac.terrain(h=0.8, levels=6)))
True
>>> scene = '''
... [camera]
... eye = [0.0, 1.0, 4.0]
... look_at = [0.0, 0.0, 0.0]
... fov_deg = 40.0
... [[light]]
... type = "point"
... position = [2.0, 4.0, 3.0]
... [[object]]
... shape = "sphere"
... center = [0.0, 0.0, 0.0]
... radius = 1.0
... '''
>>> image = texfrac.dask.render(scene, chunks=24, width=64, height=48)
>>> image.shape, image.dtype, image.chunks[:2]
((48, 64, 3), dtype('float32'), ((24, 24), (24, 24, 16)))
>>> color, _ = texfrac.render(scene, width=64, height=48)
>>> bool(np.array_equal(image.compute(), color))
True
"""

from __future__ import annotations

import math
import operator
import os
from pathlib import Path
from typing import Any

import dask
import dask.array as da
import numpy as np
from dask.base import tokenize

from . import _native
from ._errors import ParameterError, RenderError, SceneError, VerifyError

#: Deepest level of the lattice (``terrain_tile``'s limit).
MAX_LEVEL = 32


def terrain_array(
    h: float,
    levels: int,
    *,
    chunk: int = 1024,
    window: tuple[int, int, int, int] | None = None,
    seed: int = 0,
    sigma: float = 0.25,
    schedule: str = "paper",
    threads_per_chunk: int = 1,
) -> da.Array:
    """The heights of a terrain of level ``levels`` (1 to 32) as a float64 dask array.

    Element ``[j, i]`` is vertex ``(x0 + i, z0 + j)`` of the level's grid, at world
    ``(x, z) = (x0 + i, z0 + j) / 2**levels`` root sides, as in ``texfrac.terrain_tile``.
    ``window = (x0, z0, nx, nz)`` picks the cells (default: root square (0, 0), that is
    ``(0, 0, 2**levels, 2**levels)``, the same array as ``texfrac.terrain``). Chunks are
    ``chunk x chunk`` vertices (the last ones smaller), one task each, each computed by
    ``terrain_tile`` on ``threads_per_chunk`` threads: with Dask's workers already one a
    core, one thread a chunk is the fastest. Every argument is checked here, before any
    task is built, with the errors ``texfrac.terrain_tile`` raises (named by this
    function's arguments: ``levels``, ``window``, ``threads_per_chunk``).
    """
    levels, chunk = _levels(levels), _integer(chunk, "chunk", 2)
    x0, z0, nx, nz = (0, 0, 1 << levels, 1 << levels) if window is None else _window(window)
    params = dict(h=h, seed=seed, sigma=sigma, schedule=schedule, threads=threads_per_chunk)
    # One small tile at each far corner checks the parameters and the window's reach.
    for cx, cz in ((x0, z0), (x0 + nx - 1, z0 + nz - 1)):
        try:
            _native.terrain_tile(levels, cx, cz, 1, **params)
        except ParameterError as e:
            raise _as_argument(e) from None
    rows, cols = _sides(nz + 1, chunk), _sides(nx + 1, chunk)
    name = "texfrac-terrain-" + tokenize(levels, x0, z0, nx, nz, chunk, params)
    return da.map_blocks(
        _tile_block,
        chunks=(rows, cols),
        dtype=np.float64,
        meta=np.empty((0, 0), np.float64),
        name=name,
        level=levels,
        x0=x0,
        z0=z0,
        params=params,
    )


def _integer(value, field: str, lo: int, hi: int | None = None) -> int:
    """``value`` as an int from ``lo`` (to ``hi``), as texfrac's own functions take
    counts: any integer (a numpy one too), not a bool or a float."""
    accepted = f"an integer of at least {lo}" if hi is None else f"an integer from {lo} to {hi}"
    try:
        if isinstance(value, bool):
            raise TypeError
        v = operator.index(value)
    except TypeError:
        raise ParameterError(
            f"{field}: must be {accepted}, got {type(value).__name__} {value!r}", field
        ) from None
    if v < lo or hi is not None and v > hi:
        raise ParameterError(f"{field}: must be {accepted}, got {v}", field)
    return v


def _levels(levels) -> int:
    return _integer(levels, "levels", 1, MAX_LEVEL)


# terrain_tile's arguments, as the corner tiles of terrain_array call it, and the
# arguments of terrain_array they come from.
_ARGUMENTS = {
    "level": "levels",
    "x0": "window",
    "z0": "window",
    "n": "window",
    "nz": "window",
    "threads": "threads_per_chunk",
}


def _as_argument(e: ParameterError) -> ParameterError:
    """terrain_tile's refusal named by terrain_array's argument."""
    field = _ARGUMENTS.get(e.field)
    if field is None:
        return e
    reason = e.message.removeprefix(f"{e.field}: ")
    return ParameterError(f"{field}: {reason}", field)


def _window(window) -> tuple[int, int, int, int]:
    try:
        if isinstance(window, (str, bytes)) or any(isinstance(v, bool) for v in window):
            raise TypeError
        x0, z0, nx, nz = (operator.index(v) for v in window)
    except (TypeError, ValueError):
        raise ParameterError(
            f"window: must be four integers (x0, z0, nx, nz), got {window!r}", "window"
        ) from None
    if nx < 1 or nz < 1:
        raise ParameterError(
            f"window: needs at least one cell each way, got nx = {nx}, nz = {nz}", "window"
        )
    return x0, z0, nx, nz


def _sides(n: int, chunk: int) -> tuple[int, ...]:
    full, rest = divmod(n, chunk)
    return (chunk,) * full + ((rest,) if rest else ())


def _tile_block(level: int, x0: int, z0: int, params: dict, block_info=None) -> np.ndarray:
    rows, cols = block_info[None]["array-location"]
    return _chunk(level, x0, z0, rows, cols, params)


def _chunk(
    level: int, x0: int, z0: int, rows: tuple[int, int], cols: tuple[int, int], params: dict
) -> np.ndarray:
    """Rows ``r0 .. r1`` and columns ``c0 .. c1`` of the window from ``(x0, z0)``, by
    ``terrain_tile``; ``params`` are its keyword arguments."""
    (r0, r1), (c0, c1) = rows, cols
    # A window has at least one cell each way: a chunk one vertex wide (the last one of
    # 2**L + 1 vertices) is the far column or row of the one-cell tile before it.
    back_x, back_z = int(c1 - c0 == 1), int(r1 - r0 == 1)
    nx, nz = c1 - c0 - 1 + back_x, r1 - r0 - 1 + back_z
    tile = _native.terrain_tile(level, x0 + c0 - back_x, z0 + r0 - back_z, nx, nz=nz, **params)
    return tile[back_z:, back_x:]


def write_terrain(
    store: Any,
    h: float,
    levels: int,
    *,
    chunk: int = 1024,
    window: tuple[int, int, int, int] | None = None,
    seed: int = 0,
    sigma: float = 0.25,
    schedule: str = "paper",
    threads_per_chunk: int = 1,
    overwrite: bool = False,
    **zarr_options: Any,
):
    """Computes ``terrain_array(h, levels, ...)`` into the Zarr store ``store`` (a path,
    an ``s3://`` or other fsspec URL, or a zarr store) on whatever Dask scheduler is
    active (a ``distributed.Client`` when one exists), one Zarr chunk a dask chunk, and
    returns the Zarr array opened for reading. Its attributes record the terrain's
    parameters, so a reader knows what it holds. An existing array is an error unless
    ``overwrite``; ``zarr_options`` go to ``zarr.create`` (``compressor=None`` stores
    the heights uncompressed).
    """
    import zarr

    terrain = dict(window=window, seed=seed, sigma=sigma, schedule=schedule)
    array = terrain_array(h, levels, chunk=chunk, threads_per_chunk=threads_per_chunk, **terrain)
    if window is None:
        terrain["window"] = (0, 0, 1 << levels, 1 << levels)
    da.to_zarr(array, store, overwrite=overwrite, **zarr_options)
    written = zarr.open_array(store, mode="r+")
    written.attrs.update(
        {
            "texfrac_version": _native.__version__,
            "h": h,
            "levels": levels,
            **terrain,
            "window": list(terrain["window"]),
            "element": "[j, i] is vertex (x0 + i, z0 + j) of the level's grid, at world "
            "(x, z) = (x0 + i, z0 + j) / 2**levels root sides",
        }
    )
    return zarr.open_array(store, mode="r")


def store_bytes(levels: int) -> int:
    """Bytes of the float64 heights of a whole root square at ``levels`` (1 to 32),
    uncompressed: ``8 (2**levels + 1)**2``."""
    return 8 * (2 ** _levels(levels) + 1) ** 2


def chunk_count(levels: int, chunk: int = 1024) -> int:
    """Tasks (chunks) of a whole root square at ``levels`` (1 to 32) in chunks of
    ``chunk`` (at least 2)."""
    return math.ceil((2 ** _levels(levels) + 1) / _integer(chunk, "chunk", 2)) ** 2


# The planes of an image, as texfrac.render returns them: channels and dtype.
_PLANES = {
    "color": (3, np.float32),
    "depth": (1, np.float32),
    "normal": (3, np.float32),
    "uv": (2, np.float32),
    "id": (1, np.uint32),
}


def render(
    scene: str | os.PathLike,
    chunks: int | tuple[int, int] = 256,
    *,
    width: int | None = None,
    height: int | None = None,
    spp: int | None = None,
    renderer: str | None = None,
    aovs: bool = False,
    threads_per_chunk: int = 1,
):
    """The image of ``scene`` as a dask array of windows: ``texfrac.render``'s colour, a
    ``(height, width, 3)`` float32 array of linear RGB, whose chunks are windows of
    ``chunks`` pixels (an int for square ones, or ``(rows, columns)``; the last row and
    column of windows smaller), each one task rendering ``texfrac.render(...,
    window=...)`` on ``threads_per_chunk`` threads. Computed, it equals
    ``texfrac.render`` of the whole image (and ``texfrac render --exr``) bit for bit.

    ``scene`` is what ``texfrac.render`` takes: a path to a scene file, which every
    worker reads (it is made absolute here, so on a cluster of machines it must lie at
    the same place on every one, with the files it names), or the scene's TOML text,
    which goes to the workers with the tasks (relative paths in it resolve against each
    worker's working directory). ``width``, ``height``, ``spp`` and ``renderer`` override
    the scene's ``[render]`` table. With ``aovs=True`` it returns ``(color, aovs)``,
    ``aovs`` a dict of dask arrays ``"depth"``, ``"normal"``, ``"uv"`` and ``"id"`` as
    ``texfrac.render``'s, from the same tasks. The scene is loaded and every argument
    checked here, before any task is built; each worker process loads it once for all
    the windows it renders (again if the scene file or a file it names changes); a render
    that fails (a tile set that cannot be read) raises ``RenderError`` when computed. Array names are deterministic: a
    token of the scene (its path and the file's bytes, or its text) and the arguments.
    """
    settings = _native._settings(scene, width, height, spp, renderer)
    rows, cols = _chunks(chunks)
    threads = _integer(threads_per_chunk, "threads_per_chunk", 1)
    if not isinstance(aovs, (bool, np.bool_)):
        raise ParameterError(f"aovs: must be True or False, got {aovs!r}", "aovs")
    source, content = _scene_source(scene)
    fixed = dict(settings, threads=threads)
    row_sides = _sides(settings["height"], rows)
    col_sides = _sides(settings["width"], cols)
    token = tokenize(source, content, fixed, row_sides, col_sides)
    tiles = _tiles(source, fixed, row_sides, col_sides, token)
    planes = {name: _plane(tiles, name, token) for name in (_PLANES if aovs else ["color"])}
    color = planes.pop("color")
    return (color, planes) if aovs else color


def _chunks(chunks) -> tuple[int, int]:
    """Argument ``chunks``: one integer of at least 1, or two (rows, columns)."""
    if isinstance(chunks, (tuple, list)):
        if len(chunks) != 2:
            raise ParameterError(
                f"chunks: must be an integer or two (rows, columns), got {chunks!r}", "chunks"
            )
        return _integer(chunks[0], "chunks", 1), _integer(chunks[1], "chunks", 1)
    side = _integer(chunks, "chunks", 1)
    return side, side


def _scene_source(scene) -> tuple[str, bytes | str]:
    """What the workers load ``scene`` from (its TOML text, or its file's absolute path)
    and what its token is made of (the text, or the file's bytes)."""
    if isinstance(scene, str) and "\n" in scene:
        return scene, scene
    path = os.path.abspath(os.fspath(scene))
    return path, Path(path).read_bytes()


def _tiles(source: str, fixed: dict, row_sides, col_sides, token: str) -> list:
    """One delayed render a window with the window's ``(width, height)``, in rows, with
    deterministic keys."""
    tile = dask.delayed(_render_window, pure=True)
    out, y = [], 0
    for i, h in enumerate(row_sides):
        row, x = [], 0
        for j, w in enumerate(col_sides):
            key = (f"texfrac-window-{token}", i, j)
            row.append((tile(source, (x, y, w, h), fixed, dask_key_name=key), (w, h)))
            x += w
        out.append(row)
        y += h
    return out


def _render_window(source: str, window: tuple[int, int, int, int], fixed: dict) -> dict:
    """The planes of ``window`` of the image: a task's work. The worker process keeps
    the scene loaded for its next window of the same image."""
    color, aovs = _native._render_cached(
        source,
        fixed["width"],
        fixed["height"],
        fixed["spp"],
        fixed["renderer"],
        window=window,
        threads=fixed["threads"],
    )
    return dict(aovs, color=color)


def _plane(tiles: list, name: str, token: str) -> da.Array:
    """Plane ``name`` of every window, as one dask array whose chunks are the windows."""
    channels, dtype = _PLANES[name]
    rows = []
    for i, row in enumerate(tiles):
        blocks = []
        for j, (t, (w, h)) in enumerate(row):
            shape = (h, w) if channels == 1 else (h, w, channels)
            block_name = f"texfrac-{name}-{token}-{i}-{j}"
            blocks.append(da.from_delayed(t[name], shape, dtype=dtype, name=block_name))
        rows.append(da.concatenate(blocks, axis=1))
    return da.concatenate(rows, axis=0)


# What a scene's verification may fail with and still leave the others' to report: the
# scene's own trouble (a bad file, a render or a peer that fails on it). A bad argument
# is the caller's and raises.
_SCENE_ERRORS = (SceneError, RenderError, VerifyError)


def verify(
    scenes=(),
    *,
    out_dir: str | os.PathLike,
    figures=(),
    povray: bool = False,
    mitsuba: bool = False,
    size: int | None = None,
    strict: bool = False,
    python: str | os.PathLike | None = None,
    mitsuba_spp: int = 1,
    raise_errors: bool = False,
) -> dict:
    """Verifies every scene file of ``scenes`` and built-in figure of ``figures``, each
    one task calling ``texfrac.verify`` (with ``povray``, ``mitsuba``, ``size``,
    ``strict``, ``python`` and ``mitsuba_spp``) on whatever Dask scheduler is active,
    and gathers one report. Scene ``k`` writes its report folder in
    ``out_dir/KKK-NAME`` (three digits, then the file's stem or the figure's name); on a
    cluster of machines each worker writes on its own file system unless ``out_dir`` is
    shared, and reads the scene files at their (absolute) paths.

    Returns a dict: ``"passed"`` (no check failed and no scene failed to run),
    ``"cases"`` (every scene's cases, in order, as ``report.json`` holds them),
    ``"failures"`` (every failed check, and every scene that could not run as
    ``SCENE: MESSAGE``), ``"errors"`` (``{"scene", "type", "message"}`` of each scene
    that could not run: a bad scene file, a peer missing or failing), ``"scenes"`` (one
    ``{"scene", "kind", "report_dir", "passed", "cases", "error"}`` a scene, ``kind``
    ``"file"`` or ``"figure"``, ``cases`` its case names), ``"size"`` and the peers'
    distinct ``"povray_versions"`` and ``"mitsuba_versions"``. A scene that cannot run
    is reported, not raised, unless ``raise_errors``; a bad argument raises
    ``ParameterError`` before any task is built.
    """
    subjects = _subjects(scenes, "scenes", "file") + _subjects(figures, "figures", "figure")
    if not subjects:
        raise ParameterError("scenes: name at least one scene file or figure", "scenes")
    options = dict(
        povray=_flag(povray, "povray"),
        mitsuba=_flag(mitsuba, "mitsuba"),
        size=None if size is None else _integer(size, "size", 16, 2048),
        strict=_flag(strict, "strict"),
        python=None if python is None else _path(python, "python"),
        mitsuba_spp=_integer(mitsuba_spp, "mitsuba_spp", 1),
    )
    if not (options["povray"] or options["mitsuba"]):
        raise ParameterError(
            "povray: name the peers to compare with: povray=True and/or mitsuba=True", "povray"
        )
    out = os.path.abspath(_path(out_dir, "out_dir"))
    raising = _flag(raise_errors, "raise_errors")
    # Verifying writes files: a task is run each time it is asked for, never shared.
    task = dask.delayed(_verify_one, pure=False)
    tasks = []
    for k, (kind, subject) in enumerate(subjects):
        folder = os.path.join(out, f"{k:03d}-{_stem(kind, subject)}")
        tasks.append(task(kind, subject, folder, options, raising))
    return _gathered(dask.compute(*tasks), options["size"])


def _path(value, field: str) -> str:
    if not isinstance(value, (str, os.PathLike)):
        raise ParameterError(
            f"{field}: must be a path (str or os.PathLike), got {value!r}", field
        )
    return os.fspath(value)


def _flag(value, field: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{field}: must be True or False, got {value!r}", field)
    return bool(value)


def _subjects(items, field: str, kind: str) -> list[tuple[str, str]]:
    """Argument ``field``, a list of scene files (absolute paths) or figure names, as
    ``(kind, subject)`` pairs."""
    if isinstance(items, (str, bytes, os.PathLike)):
        raise ParameterError(
            f"{field}: must be a list, got the single {type(items).__name__} {items!r}", field
        )
    try:
        items = list(items)
    except TypeError:
        raise ParameterError(
            f"{field}: must be a list, got {type(items).__name__} {items!r}", field
        ) from None
    out = []
    for item in items:
        if kind == "file" and isinstance(item, (str, os.PathLike)):
            out.append((kind, os.path.abspath(os.fspath(item))))
        elif kind == "figure" and isinstance(item, str):
            out.append((kind, item))
        else:
            accepted = "paths" if kind == "file" else "figure names"
            raise ParameterError(f"{field}: must be a list of {accepted}, got {item!r}", field)
    return out


def _stem(kind: str, subject: str) -> str:
    return Path(subject).stem if kind == "file" else subject


def _verify_one(kind: str, subject: str, out_dir: str, options: dict, raise_errors: bool):
    """One scene's verification, a task's work: its entry of the gathered report and its
    report (``None`` when it could not run)."""
    entry = dict(scene=subject, kind=kind, report_dir=out_dir, error=None)
    where = dict(scene=subject) if kind == "file" else dict(figure=subject)
    try:
        report = _native.verify(**where, out_dir=out_dir, **options)
    except _SCENE_ERRORS as e:
        if raise_errors:
            raise
        entry["error"] = dict(scene=subject, type=type(e).__name__, message=str(e))
        return entry, None
    return entry, report


def _gathered(results, size: int | None) -> dict:
    """The scenes' entries and reports as one report."""
    scenes, cases, failures, errors = [], [], [], []
    versions = {"povray_version": set(), "mitsuba_version": set()}
    for entry, report in results:
        if report is None:
            errors.append(entry["error"])
            message = entry["error"]["message"]
            # A scene file's errors start with its path already.
            named = message if message.startswith(entry["scene"]) else f"{entry['scene']}: {message}"
            failures.append(named)
            scenes.append(dict(entry, passed=False, cases=[]))
            continue
        cases.extend(report["cases"])
        failures.extend(report["failures"])
        for key, seen in versions.items():
            if report[key] is not None:
                seen.add(report[key])
        names = [c["name"] for c in report["cases"]]
        scenes.append(dict(entry, passed=not report["failures"], cases=names))
    return {
        "passed": not failures,
        "size": size,
        "povray_versions": sorted(versions["povray_version"]),
        "mitsuba_versions": sorted(versions["mitsuba_version"]),
        "scenes": scenes,
        "cases": cases,
        "failures": failures,
        "errors": errors,
    }
