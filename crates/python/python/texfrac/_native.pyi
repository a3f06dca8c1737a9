"""Type stubs of texfrac's extension module (the functions texfrac re-exports).

Every argument is checked as these types say: a count is an int (or a numpy integer; not
a bool or a float) in its range, a float is finite, an array has the dimensions and the
numbers named. Anything else raises texfrac.ParameterError (a ValueError) whose
``.field`` is the argument's name, never TypeError or OverflowError.
"""

import os
from typing import Any, Callable, Literal

import numpy as np
import numpy.typing as npt

__version__: str

Schedule = Literal["paper", "exact"]

def fbm(
    h: float,
    levels: int,
    *,
    seed: int = 0,
    sigma: float = 1.0,
    schedule: Schedule | None = None,
    method: Literal["midpoint", "exact", "spectral"] = "midpoint",
    dim: Literal[1, 2] = 1,
    threads: int | None = None,
) -> npt.NDArray[np.float64]:
    """fBm: 2**levels + 1 samples (dim=1) or a square grid of that side (dim=2)."""

def terrain(
    h: float,
    levels: int,
    *,
    seed: int = 0,
    sigma: float = 0.25,
    schedule: Schedule = "paper",
    sea_level: float | None = None,
    threads: int | None = None,
) -> npt.NDArray[np.float64]:
    """Heights of root square (0, 0), (2**levels + 1) x (2**levels + 1), [j, i]."""

def terrain_tile(
    level: int,
    x0: int,
    z0: int,
    n: int,
    h: float,
    *,
    seed: int = 0,
    sigma: float = 0.25,
    schedule: Schedule = "paper",
    nz: int | None = None,
    threads: int | None = None,
) -> npt.NDArray[np.float64]:
    """Heights of vertices (x0 + i, z0 + j) of level `level`, (nz + 1) x (n + 1)."""

def terrain_mesh(
    h: float,
    levels: int,
    *,
    seed: int = 0,
    sigma: float = 0.25,
    schedule: Schedule = "paper",
    size: float = 1.0,
    sea_level: float | None = None,
    threads: int | None = None,
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32], npt.NDArray[np.uint32]]:
    """(vertices (N, 3), normals (N, 3), faces (M, 3)) of the terrain's mesh."""

def hurst_variogram(x: npt.ArrayLike) -> float:
    """h = 1/2 log2(V(2) / V(1)) of the trace x (1-D, finite numbers)."""

def hurst_fit(
    x: npt.ArrayLike,
    lags: list[int],
    moment: Literal["variogram", "madogram"] = "variogram",
) -> float:
    """h as the slope of log moment against log lag, over `lags`."""

def box_counting(
    mask: npt.ArrayLike, sizes: list[int] | None = None
) -> tuple[float, npt.NDArray[np.uint64], npt.NDArray[np.uint64]]:
    """(dimension, sizes, counts) of the set where `mask` (2-D, booleans or 0 and 1) is true."""

def similarity_dimension(
    pieces: int | None = None,
    ratio: float | None = None,
    *,
    ratios: list[float] | None = None,
) -> float:
    """log N / log(1/r), or the D with sum(r**D) = 1 over `ratios`."""

def render(
    scene: str | os.PathLike[str],
    width: int | None = None,
    height: int | None = None,
    spp: int | None = None,
    renderer: Literal["raytrace", "priority"] | None = None,
    *,
    window: tuple[int, int, int, int] | None = None,
    progress: Callable[[int, int], object] | None = None,
    threads: int | None = None,
    objects: list[Spheres] | None = None,
) -> tuple[npt.NDArray[np.float32], dict[str, npt.NDArray[np.float32] | npt.NDArray[np.uint32]]]:
    """(color (H, W, 3), {"depth", "normal", "uv", "id"}) of a scene file or its text;
    with window = (x, y, width, height), of those pixels of the image alone; objects
    (sets from spheres()) are added after the scene's own."""

class Spheres:
    """A set of spheres made by spheres(), for render(scene, objects=[...])."""

    @property
    def name(self) -> str: ...
    @property
    def material(self) -> str | None: ...
    @property
    def nbytes(self) -> int: ...
    def __len__(self) -> int: ...

def spheres(
    centres: npt.ArrayLike,
    radii: float | npt.ArrayLike,
    *,
    colors: npt.ArrayLike | None = None,
    material: str | None = None,
    name: str | None = None,
) -> Spheres:
    """A set of spheres: centres (N, 3), radii one number or (N,), colors None or (N, 3)
    linear RGB; each exactly a scene's sphere of its radius at its centre."""

def _render_cached(
    source: str,
    width: int | None,
    height: int | None,
    spp: int | None,
    renderer: str | None,
    *,
    window: tuple[int, int, int, int],
    threads: int,
) -> tuple[npt.NDArray[np.float32], dict[str, npt.NDArray[np.float32] | npt.NDArray[np.uint32]]]:
    """render of an absolute path or TOML text, the scene kept between calls while it,
    the overrides and the files it was read from are unchanged (texfrac.dask's tasks)."""

def _settings(
    scene: str | os.PathLike[str],
    width: int | None = None,
    height: int | None = None,
    spp: int | None = None,
    renderer: Literal["raytrace", "priority"] | None = None,
) -> dict[str, int | str]:
    """{"width", "height", "spp", "renderer"} of the scene after these overrides."""

def verify(
    scene: str | os.PathLike[str] | None = None,
    *,
    out_dir: str | os.PathLike[str],
    figure: str | None = None,
    povray: bool = False,
    mitsuba: bool = False,
    size: int | None = None,
    strict: bool = False,
    python: str | os.PathLike[str] | None = None,
    mitsuba_spp: int = 1,
    progress: Callable[[int, int], object] | None = None,
) -> dict[str, Any]:
    """The report of `texfrac verify` of a scene file or a figure (report.json's data)."""
