//! fBm, terrains and their tiles and meshes, and the estimators of `h` and of dimension.

use numpy::ndarray::{Array1, Array2, ArrayView1};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use texfrac_fractal::{
    FbmMethod, FbmSpec, FractalError, Moment, Schedule, Terrain, TerrainParams, Tile, TileWindow,
};

use crate::{detached, errors};

/// Adds the functions of this module to `m`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fbm, m)?)?;
    m.add_function(wrap_pyfunction!(terrain, m)?)?;
    m.add_function(wrap_pyfunction!(terrain_tile, m)?)?;
    m.add_function(wrap_pyfunction!(terrain_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(hurst_variogram, m)?)?;
    m.add_function(wrap_pyfunction!(hurst_fit, m)?)?;
    m.add_function(wrap_pyfunction!(box_counting, m)?)?;
    m.add_function(wrap_pyfunction!(similarity_dimension, m)?)?;
    Ok(())
}

fn schedule(name: &str) -> PyResult<Schedule> {
    name.parse()
        .map_err(|e: String| errors::parameter("schedule", &e))
}

/// Runs a generator off the interpreter (see [`detached::run`]).
fn generate<T: Send + 'static>(
    py: Python<'_>,
    threads: Option<usize>,
    work: impl FnOnce() -> Result<T, FractalError> + Send + 'static,
) -> PyResult<T> {
    detached::run(py, threads, |_| work(), |_| Ok(()))?.map_err(|e| errors::fractal(&e))
}

/// A row-major grid of `rows x cols` as a 2-D numpy array that owns `values`' buffer.
fn grid<'py, T: numpy::Element>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    values: Vec<T>,
) -> Bound<'py, PyArray2<T>> {
    Array2::from_shape_vec((rows, cols), values)
        .expect("a generator's output has the size it promises")
        .into_pyarray(py)
}

/// Fractional Brownian motion: a trace of 2**levels + 1 samples (dim=1), or a square grid
/// of 2**levels + 1 samples a side (dim=2), as float64. method: "midpoint" (recursive
/// midpoint displacement; diamond-square in 2-D), "exact" (circulant embedding, 1-D only)
/// or "spectral" (spectral synthesis, 2-D only). schedule ("exact" or "paper") is the
/// midpoint method's variance schedule; None means "exact". sigma is the standard
/// deviation of the increment over the whole domain's side. The same seed gives the same
/// bits as `texfrac fbm` with the same flags, on any thread count.
#[pyfunction]
#[pyo3(signature = (h, levels, *, seed=0, sigma=1.0, schedule=None, method="midpoint", dim=1, threads=None))]
#[allow(clippy::too_many_arguments)]
fn fbm<'py>(
    py: Python<'py>,
    h: f64,
    levels: u32,
    seed: u64,
    sigma: f64,
    schedule: Option<&str>,
    method: &str,
    dim: u8,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = FbmSpec {
        dim,
        method: method
            .parse::<FbmMethod>()
            .map_err(|e| errors::parameter("method", &e))?,
        schedule: schedule.map(self::schedule).transpose()?,
        levels,
        h,
        sigma,
        seed,
    };
    let values = generate(py, threads, move || spec.generate())?;
    Ok(if dim == 1 {
        PyArray1::from_vec(py, values).into_any()
    } else {
        let side = spec.row_len();
        grid(py, side, side, values).into_any()
    })
}

/// The terrain parameters every terrain function takes.
fn terrain_params(
    level: u32,
    h: f64,
    seed: u64,
    sigma: f64,
    schedule: &str,
) -> PyResult<TerrainParams> {
    Ok(TerrainParams {
        levels: level,
        h,
        sigma,
        schedule: self::schedule(schedule)?,
        seed,
    })
}

fn check_sea_level(sea_level: Option<f64>) -> PyResult<()> {
    match sea_level {
        Some(s) if !s.is_finite() => Err(errors::parameter(
            "sea_level",
            &format!("must be finite, got {s}"),
        )),
        _ => Ok(()),
    }
}

/// What `then` makes of the whole terrain of root square (0, 0), flooded up to
/// `sea_level` if given.
fn whole_terrain<T: Send + 'static>(
    py: Python<'_>,
    p: TerrainParams,
    sea_level: Option<f64>,
    threads: Option<usize>,
    then: impl FnOnce(Terrain) -> T + Send + 'static,
) -> PyResult<T> {
    check_sea_level(sea_level)?;
    generate(py, threads, move || {
        let mut t = Terrain::generate(&p)?;
        if let Some(sea) = sea_level {
            t.flood(sea);
        }
        Ok(then(t))
    })
}

/// The fractal terrain of the paper's triangle midpoint subdivision: the heights of the
/// (2**levels + 1) x (2**levels + 1) vertex grid of root square (0, 0) as a float64 array,
/// row j and column i being vertex (i, j), that is world (x, z) = (i, j) / 2**levels root
/// sides. levels is at most 12 (a whole grid in memory; terrain_tile reaches level 32).
/// Heights below sea_level are raised to it. The same heights as `texfrac terrain`.
#[pyfunction]
#[pyo3(signature = (h, levels, *, seed=0, sigma=0.25, schedule="paper", sea_level=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn terrain<'py>(
    py: Python<'py>,
    h: f64,
    levels: u32,
    seed: u64,
    sigma: f64,
    schedule: &str,
    sea_level: Option<f64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = terrain_params(levels, h, seed, sigma, schedule)?;
    let (side, heights) =
        whole_terrain(py, p, sea_level, threads, |t| (t.side(), t.into_heights()))?;
    Ok(grid(py, side, side, heights))
}

/// A window of the level-`level` grid (level 1 to 32) of the unbounded terrain: the
/// (nz + 1) x (n + 1) vertices (x0 + i, z0 + j), i in 0..=n along a row and j in 0..=nz
/// (nz defaults to n), at world (x, z) = (x0 + i, z0 + j) / 2**level root sides. Computed
/// from the window's own ancestry alone, it holds exactly the bits that the same vertices
/// have in any other window or in terrain(); a coarser level's tile is an exact subsample.
/// Neighbouring windows share their edge vertices.
#[pyfunction]
#[pyo3(signature = (level, x0, z0, n, h, *, seed=0, sigma=0.25, schedule="paper", nz=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn terrain_tile<'py>(
    py: Python<'py>,
    level: u32,
    x0: i64,
    z0: i64,
    n: usize,
    h: f64,
    seed: u64,
    sigma: f64,
    schedule: &str,
    nz: Option<usize>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = terrain_params(level, h, seed, sigma, schedule)?;
    let window = TileWindow {
        x0,
        z0,
        nx: n,
        nz: nz.unwrap_or(n),
    };
    let tile = generate(py, threads, move || Tile::generate(&p, window))?;
    Ok(grid(
        py,
        window.depth(),
        window.width(),
        tile.into_heights(),
    ))
}

/// The terrain of terrain() as an indexed triangle mesh over a size x size square centred
/// on the origin in the xz plane, y up: (vertices, normals, faces), float32 (N, 3),
/// float32 (N, 3) unit vertex normals, and uint32 (M, 3) counter-clockwise seen from
/// above. The same mesh as `texfrac terrain --out FILE.obj`.
#[pyfunction]
#[pyo3(signature = (h, levels, *, seed=0, sigma=0.25, schedule="paper", size=1.0, sea_level=None, threads=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn terrain_mesh<'py>(
    py: Python<'py>,
    h: f64,
    levels: u32,
    seed: u64,
    sigma: f64,
    schedule: &str,
    size: f64,
    sea_level: Option<f64>,
    threads: Option<usize>,
) -> PyResult<(
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray2<u32>>,
)> {
    if !(size.is_finite() && size > 0.0) {
        return Err(errors::parameter(
            "size",
            &format!("must be positive and finite, got {size}"),
        ));
    }
    let p = terrain_params(levels, h, seed, sigma, schedule)?;
    let mesh = whole_terrain(py, p, sea_level, threads, move |t| t.mesh(size))?;
    let (nv, nt) = (mesh.positions.len(), mesh.triangles.len());
    Ok((
        grid(py, nv, 3, mesh.positions.into_flattened()),
        grid(py, nv, 3, mesh.normals.into_flattened()),
        grid(py, nt, 3, mesh.triangles.into_flattened()),
    ))
}

/// The samples of a 1-D array-like, as one buffer the worker thread can own.
fn samples(x: &PyArrayLike1<'_, f64, AllowTypeChange>) -> Vec<f64> {
    let view: ArrayView1<'_, f64> = x.as_array();
    view.to_vec()
}

/// The variogram estimate of the Hurst exponent of the trace x from lags 1 and 2:
/// h = 1/2 log2(V(2) / V(1)), V(s) the mean squared increment at lag s. Needs at least 3
/// samples.
#[pyfunction]
fn hurst_variogram(py: Python<'_>, x: PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<f64> {
    let x = samples(&x);
    if x.len() < 3 {
        return Err(errors::parameter(
            "x",
            &format!("needs at least 3 samples, got {}", x.len()),
        ));
    }
    detached::run(
        py,
        None,
        move |_| texfrac_fractal::hurst_variogram(&x),
        |_| Ok(()),
    )
}

/// The Hurst exponent of the trace x as the least-squares slope of log moment(s) against
/// log s over the lags (in samples), divided by the moment's order: moment "variogram"
/// (mean squared increments, order 2) or "madogram" (mean absolute increments, order 1).
/// Needs two distinct lags, each at least 1 and shorter than the trace.
#[pyfunction]
#[pyo3(signature = (x, lags, moment="variogram"))]
fn hurst_fit(
    py: Python<'_>,
    x: PyArrayLike1<'_, f64, AllowTypeChange>,
    lags: Vec<usize>,
    moment: &str,
) -> PyResult<f64> {
    let moment = match moment {
        "variogram" => Moment::Variogram,
        "madogram" => Moment::Madogram,
        other => {
            return Err(errors::parameter(
                "moment",
                &format!("must be variogram or madogram, got {other:?}"),
            ));
        }
    };
    let x = samples(&x);
    if let Some(&bad) = lags.iter().find(|&&s| s == 0 || s >= x.len()) {
        return Err(errors::parameter(
            "lags",
            &format!(
                "each lag must be at least 1 and below the {} samples, got {bad}",
                x.len()
            ),
        ));
    }
    if !lags.iter().any(|&s| s != lags[0]) {
        return Err(errors::parameter(
            "lags",
            "needs at least two distinct lags",
        ));
    }
    detached::run(
        py,
        None,
        move |_| texfrac_fractal::hurst_fit(&x, &lags, moment),
        |_| Ok(()),
    )
}

/// The box-counting dimension of a rasterised set (a 2-D array, true where the set is):
/// the least-squares slope of log N(s) against log(1/s), N(s) the boxes of side s pixels,
/// laid from the origin, that hold a set pixel. sizes defaults to 1, 2, 4, ... up to a
/// quarter of the smaller side (the mask must then be at least 8 x 8). Returns
/// (dimension, sizes, counts).
#[pyfunction]
#[pyo3(signature = (mask, sizes=None))]
#[allow(clippy::type_complexity)]
fn box_counting<'py>(
    py: Python<'py>,
    mask: PyArrayLike2<'py, bool, AllowTypeChange>,
    sizes: Option<Vec<usize>>,
) -> PyResult<(f64, Bound<'py, PyArray1<u64>>, Bound<'py, PyArray1<u64>>)> {
    let view = mask.as_array();
    let (height, width) = view.dim();
    let cells: Vec<bool> = view.iter().copied().collect();
    if let Some(s) = &sizes {
        if s.contains(&0) {
            return Err(errors::parameter("sizes", "box sides must be at least 1"));
        }
        if !s.iter().any(|&v| v != s[0]) {
            return Err(errors::parameter(
                "sizes",
                "needs at least two distinct box sides",
            ));
        }
    } else if width < 8 || height < 8 {
        return Err(errors::parameter(
            "mask",
            &format!("must be at least 8 x 8 for the default box sides, got {height} x {width}"),
        ));
    }
    let count = detached::run(
        py,
        None,
        move |_| match sizes {
            Some(s) => texfrac_fractal::box_counting_sizes(&cells, width, &s),
            None => texfrac_fractal::box_counting(&cells, width),
        },
        |_| Ok(()),
    )?;
    let as_u64 = |v: Vec<usize>| Array1::from_iter(v.into_iter().map(|c| c as u64));
    Ok((
        count.dimension,
        as_u64(count.sizes).into_pyarray(py),
        as_u64(count.counts).into_pyarray(py),
    ))
}

/// The similarity dimension of a set made of copies of itself: D = log N / log(1/r) for
/// `pieces` copies each scaled by `ratio` (the Cantor set: pieces=2, ratio=1/3), or, for
/// copies of unequal scales, the D with sum(r**D) = 1 over `ratios`. Ratios lie in (0, 1).
#[pyfunction]
#[pyo3(signature = (pieces=None, ratio=None, *, ratios=None))]
fn similarity_dimension(
    pieces: Option<u32>,
    ratio: Option<f64>,
    ratios: Option<Vec<f64>>,
) -> PyResult<f64> {
    let in_range = |r: f64| r > 0.0 && r < 1.0;
    match (pieces, ratio, ratios) {
        (Some(n), Some(r), None) => {
            if n == 0 {
                Err(errors::parameter("pieces", "must be at least 1, got 0"))
            } else if !in_range(r) {
                Err(errors::parameter(
                    "ratio",
                    &format!("must lie strictly between 0 and 1, got {r}"),
                ))
            } else {
                Ok(texfrac_fractal::similarity_dimension(n, r))
            }
        }
        (None, None, Some(rs)) => match rs.iter().find(|&&r| !in_range(r)) {
            _ if rs.is_empty() => Err(errors::parameter("ratios", "needs at least one ratio")),
            Some(r) => Err(errors::parameter(
                "ratios",
                &format!("each must lie strictly between 0 and 1, got {r}"),
            )),
            None => Ok(texfrac_fractal::similarity_dimension_of(&rs)),
        },
        _ => Err(errors::parameter(
            "ratios",
            "give pieces and ratio together, or ratios alone",
        )),
    }
}
