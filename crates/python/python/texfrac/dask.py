"""Terrains as chunked dask arrays whose chunks are tiles, and written to Zarr stores.

A terrain's tiles are independent by construction (each is computed from its own
ancestry, bit for bit what the same vertices are in any other tile), so a terrain of any
level maps onto a dask array chunk for chunk, and any Dask scheduler computes it: the
threaded one, a ``distributed.LocalCluster`` of worker processes, or a cluster of many
machines. Needs ``pip install 'texfrac[dask]'`` (dask, distributed, zarr).

>>> import numpy as np, texfrac, texfrac.dask
>>> a = texfrac.dask.terrain_array(h=0.8, levels=6, chunk=16)
>>> a.shape, a.chunksize
((65, 65), (16, 16))
>>> bool(np.array_equal(a.compute(), texfrac.terrain(h=0.8, levels=6)))
True
"""

from __future__ import annotations

import math
import operator
from typing import Any

import dask.array as da
import numpy as np
from dask.base import tokenize

from . import _native
from ._errors import ParameterError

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
