"""texfrac: fBm, fractal terrain and a cross-validated renderer, as numpy arrays.

The functions call the same Rust code as the ``texfrac`` command line, so the same
parameters give the same bits (and the same seed the same bits on any thread count).
Every long call runs with the GIL released and stops on Ctrl-C with KeyboardInterrupt.

>>> import texfrac
>>> x = texfrac.fbm(h=0.7, levels=12, seed=1, method="exact")
>>> x.shape, x.dtype
((4097,), dtype('float64'))
>>> round(texfrac.hurst_variogram(x), 2)
0.71
>>> texfrac.terrain(h=0.8, levels=4).shape
(17, 17)
>>> texfrac.fbm(h=1.5, levels=4)
Traceback (most recent call last):
    ...
texfrac.ParameterError: h: h (Hurst exponent) must lie strictly between 0 and 1, got 1.5

``texfrac.verify`` holds a scene's render against POV-Ray's and Mitsuba's, as
``texfrac verify`` does. ``texfrac.dask`` (with ``pip install 'texfrac[dask]'``) builds
terrains of any level as chunked dask arrays and writes them to Zarr stores, renders
images as dask arrays of tiles, and verifies many scenes as tasks.
"""

from ._errors import ParameterError, RenderError, SceneError, TexfracError, VerifyError
from ._native import (
    Spheres,
    __version__,
    box_counting,
    fbm,
    hurst_fit,
    hurst_variogram,
    render,
    similarity_dimension,
    spheres,
    terrain,
    terrain_mesh,
    terrain_tile,
    verify,
)

__all__ = [
    "__version__",
    "box_counting",
    "fbm",
    "hurst_fit",
    "hurst_variogram",
    "render",
    "similarity_dimension",
    "spheres",
    "terrain",
    "terrain_mesh",
    "terrain_tile",
    "verify",
    "ParameterError",
    "RenderError",
    "SceneError",
    "Spheres",
    "TexfracError",
    "VerifyError",
]
