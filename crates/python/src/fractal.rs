//! fBm, terrains and their tiles and meshes, and the estimators of `h` and of dimension.

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use texfrac_fractal::{
    FbmMethod, FbmSpec, FractalError, MAX_ROOT, MAX_TILE_LEVELS, MAX_TILE_VERTICES, Moment,
    Schedule, Terrain, TerrainParams, Tile, TileWindow,
};

use crate::args::{self, Arg};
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

/// Runs a generator off the interpreter (see [`detached::run`]); a refusal names the
/// argument as [`errors::fractal`] does (terrain_tile's `level` is the library's `levels`).
fn generate<T: Send + 'static>(
    py: Python<'_>,
    threads: Option<usize>,
    renames: &[(&str, &'static str)],
    work: impl FnOnce() -> Result<T, FractalError> + Send + 'static,
) -> PyResult<T> {
    detached::run(py, threads, |_| work(), |_| Ok(()))?.map_err(|e| errors::fractal(&e, renames))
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
#[pyo3(
    signature = (h, levels, *, seed=None, sigma=None, schedule=None, method=None, dim=None, threads=None),
    text_signature = "(h, levels, *, seed=0, sigma=1.0, schedule=None, method='midpoint', dim=1, threads=None)"
)]
#[allow(clippy::too_many_arguments)]
fn fbm<'py>(
    py: Python<'py>,
    h: Arg<'_, 'py>,
    levels: Arg<'_, 'py>,
    seed: Option<Arg<'_, 'py>>,
    sigma: Option<Arg<'_, 'py>>,
    schedule: Option<Arg<'_, 'py>>,
    method: Option<Arg<'_, 'py>>,
    dim: Option<Arg<'_, 'py>>,
    threads: Option<Arg<'_, 'py>>,
) -> PyResult<Bound<'py, PyAny>> {
    let h = args::number(h, "h")?;
    let levels = args::at_least(levels, "levels", 1)?;
    let seed = args::optional_at_least(seed, "seed", 0)?.unwrap_or(0);
    let sigma = args::optional_number(sigma, "sigma")?.unwrap_or(1.0);
    let schedule = args::optional_text(schedule, "schedule")?;
    let method = args::optional_text(method, "method")?;
    let dim = dim.map(|d| args::integer(d, "dim", 1..=2)).transpose()?;
    let threads = args::optional_at_least(threads, "threads", 1)?;
    let spec = FbmSpec {
        dim: dim.unwrap_or(1),
        method: method
            .as_deref()
            .unwrap_or("midpoint")
            .parse::<FbmMethod>()
            .map_err(|e| errors::parameter("method", &e))?,
        schedule: schedule.as_deref().map(self::schedule).transpose()?,
        levels,
        h,
        sigma,
        seed,
    };
    let values = generate(py, threads, &[], move || spec.generate())?;
    Ok(if spec.dim == 1 {
        PyArray1::from_vec(py, values).into_any()
    } else {
        let side = spec.row_len();
        grid(py, side, side, values).into_any()
    })
}

/// The arguments every terrain function takes, checked: the terrain's parameters (its
/// `levels` as the function calls them) and the thread count.
struct TerrainArgs<'a, 'py> {
    h: Arg<'a, 'py>,
    levels: (Arg<'a, 'py>, &'static str),
    seed: Option<Arg<'a, 'py>>,
    sigma: Option<Arg<'a, 'py>>,
    schedule: Option<Arg<'a, 'py>>,
    threads: Option<Arg<'a, 'py>>,
}

impl TerrainArgs<'_, '_> {
    fn check(&self) -> PyResult<(TerrainParams, Option<usize>)> {
        let (levels, levels_field) = self.levels;
        let params = TerrainParams {
            h: args::number(self.h, "h")?,
            levels: args::at_least(levels, levels_field, 1)?,
            seed: args::optional_at_least(self.seed, "seed", 0)?.unwrap_or(0),
            sigma: args::optional_number(self.sigma, "sigma")?.unwrap_or(0.25),
            schedule: match args::optional_text(self.schedule, "schedule")? {
                Some(name) => self::schedule(&name)?,
                None => Schedule::Paper,
            },
        };
        Ok((params, args::optional_at_least(self.threads, "threads", 1)?))
    }
}

/// What `then` makes of the whole terrain of root square (0, 0), flooded up to
/// `sea_level` if given.
fn whole_terrain<T: Send + 'static>(
    py: Python<'_>,
    (p, threads): (TerrainParams, Option<usize>),
    sea_level: Option<f64>,
    then: impl FnOnce(Terrain) -> T + Send + 'static,
) -> PyResult<T> {
    generate(py, threads, &[], move || {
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
#[pyo3(
    signature = (h, levels, *, seed=None, sigma=None, schedule=None, sea_level=None, threads=None),
    text_signature = "(h, levels, *, seed=0, sigma=0.25, schedule='paper', sea_level=None, threads=None)"
)]
#[allow(clippy::too_many_arguments)]
fn terrain<'py>(
    py: Python<'py>,
    h: Arg<'_, 'py>,
    levels: Arg<'_, 'py>,
    seed: Option<Arg<'_, 'py>>,
    sigma: Option<Arg<'_, 'py>>,
    schedule: Option<Arg<'_, 'py>>,
    sea_level: Option<Arg<'_, 'py>>,
    threads: Option<Arg<'_, 'py>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let terrain = TerrainArgs {
        h,
        levels: (levels, "levels"),
        seed,
        sigma,
        schedule,
        threads,
    }
    .check()?;
    let sea_level = args::optional_number(sea_level, "sea_level")?;
    let (side, heights) = whole_terrain(py, terrain, sea_level, |t| (t.side(), t.into_heights()))?;
    Ok(grid(py, side, side, heights))
}

/// terrain_tile's window, each part checked against the lattice of `level`, so that a
/// refusal names the argument to change (the generator checks the same bounds, and the
/// level's cap, again).
fn tile_window(level: u32, x0: i64, z0: i64, nx: usize, nz: usize) -> PyResult<TileWindow> {
    let window = TileWindow { x0, z0, nx, nz };
    if level > MAX_TILE_LEVELS {
        return Ok(window);
    }
    let vertices = (window.width() as u64).saturating_mul(window.depth() as u64);
    if vertices > MAX_TILE_VERTICES {
        return Err(errors::parameter(
            if nx >= nz { "n" } else { "nz" },
            &format!(
                "a tile holds at most {MAX_TILE_VERTICES} vertices, got n = {nx} and nz = {nz}, \
                 that is {} x {}: ask for smaller tiles",
                window.width(),
                window.depth()
            ),
        ));
    }
    let reach = i128::from(MAX_ROOT << level);
    for (field, start, cells, count) in [("x0", x0, nx, "n"), ("z0", z0, nz, "nz")] {
        let end = i128::from(start) + cells as i128;
        if i128::from(start) < -reach || end > reach {
            return Err(errors::parameter(
                field,
                &format!(
                    "the window ({field} to {field} + {count}) must lie within vertex indices \
                     -{reach} to {reach} at level {level}, got {field} = {start}, {count} = {cells}"
                ),
            ));
        }
    }
    Ok(window)
}

/// A window of the level-`level` grid (level 1 to 32) of the unbounded terrain: the
/// (nz + 1) x (n + 1) vertices (x0 + i, z0 + j), i in 0..=n along a row and j in 0..=nz
/// (nz defaults to n), at world (x, z) = (x0 + i, z0 + j) / 2**level root sides. Computed
/// from the window's own ancestry alone, it holds exactly the bits that the same vertices
/// have in any other window or in terrain(); a coarser level's tile is an exact subsample.
/// Neighbouring windows share their edge vertices.
#[pyfunction]
#[pyo3(
    signature = (level, x0, z0, n, h, *, seed=None, sigma=None, schedule=None, nz=None, threads=None),
    text_signature = "(level, x0, z0, n, h, *, seed=0, sigma=0.25, schedule='paper', nz=None, threads=None)"
)]
#[allow(clippy::too_many_arguments)]
fn terrain_tile<'py>(
    py: Python<'py>,
    level: Arg<'_, 'py>,
    x0: Arg<'_, 'py>,
    z0: Arg<'_, 'py>,
    n: Arg<'_, 'py>,
    h: Arg<'_, 'py>,
    seed: Option<Arg<'_, 'py>>,
    sigma: Option<Arg<'_, 'py>>,
    schedule: Option<Arg<'_, 'py>>,
    nz: Option<Arg<'_, 'py>>,
    threads: Option<Arg<'_, 'py>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (p, threads) = TerrainArgs {
        h,
        levels: (level, "level"),
        seed,
        sigma,
        schedule,
        threads,
    }
    .check()?;
    let (x0, z0) = (
        args::at_least(x0, "x0", i64::MIN)?,
        args::at_least(z0, "z0", i64::MIN)?,
    );
    let nx = args::at_least(n, "n", 1)?;
    let nz = args::optional_at_least(nz, "nz", 1)?.unwrap_or(nx);
    let window = tile_window(p.levels, x0, z0, nx, nz)?;
    let tile = generate(py, threads, &[("levels", "level")], move || {
        Tile::generate(&p, window)
    })?;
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
#[pyo3(
    signature = (h, levels, *, seed=None, sigma=None, schedule=None, size=None, sea_level=None, threads=None),
    text_signature = "(h, levels, *, seed=0, sigma=0.25, schedule='paper', size=1.0, sea_level=None, threads=None)"
)]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn terrain_mesh<'py>(
    py: Python<'py>,
    h: Arg<'_, 'py>,
    levels: Arg<'_, 'py>,
    seed: Option<Arg<'_, 'py>>,
    sigma: Option<Arg<'_, 'py>>,
    schedule: Option<Arg<'_, 'py>>,
    size: Option<Arg<'_, 'py>>,
    sea_level: Option<Arg<'_, 'py>>,
    threads: Option<Arg<'_, 'py>>,
) -> PyResult<(
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray2<u32>>,
)> {
    let terrain = TerrainArgs {
        h,
        levels: (levels, "levels"),
        seed,
        sigma,
        schedule,
        threads,
    }
    .check()?;
    let size = args::optional_number(size, "size")?.unwrap_or(1.0);
    if size <= 0.0 {
        return Err(errors::parameter(
            "size",
            &format!("must be positive and finite, got {size}"),
        ));
    }
    let sea_level = args::optional_number(sea_level, "sea_level")?;
    let mesh = whole_terrain(py, terrain, sea_level, move |t| t.mesh(size))?;
    let (nv, nt) = (mesh.positions.len(), mesh.triangles.len());
    Ok((
        grid(py, nv, 3, mesh.positions.into_flattened()),
        grid(py, nv, 3, mesh.normals.into_flattened()),
        grid(py, nt, 3, mesh.triangles.into_flattened()),
    ))
}

/// An estimate of h, or a refusal when the trace has no increments to compare at some lag
/// (a constant trace, or one that repeats with the lag's period), where it is undefined.
fn estimate(h: f64) -> PyResult<f64> {
    if h.is_finite() {
        Ok(h)
    } else {
        Err(errors::parameter(
            "x",
            &format!(
                "h is undefined for this trace (the estimate is {h}): its increments are all 0 \
                 at some lag, as in a constant or periodic trace"
            ),
        ))
    }
}

/// The variogram estimate of the Hurst exponent of the trace x from lags 1 and 2:
/// h = 1/2 log2(V(2) / V(1)), V(s) the mean squared increment at lag s. Needs at least 3
/// finite samples.
#[pyfunction]
fn hurst_variogram(py: Python<'_>, x: Arg<'_, '_>) -> PyResult<f64> {
    let x = args::samples(x, "x")?;
    if x.len() < 3 {
        return Err(errors::parameter(
            "x",
            &format!("needs at least 3 samples, got {}", x.len()),
        ));
    }
    estimate(detached::run(
        py,
        None,
        move |_| texfrac_fractal::hurst_variogram(&x),
        |_| Ok(()),
    )?)
}

/// The Hurst exponent of the trace x as the least-squares slope of log moment(s) against
/// log s over the lags (in samples), divided by the moment's order: moment "variogram"
/// (mean squared increments, order 2) or "madogram" (mean absolute increments, order 1).
/// Needs finite samples and two distinct lags, each at least 1 and shorter than the trace.
#[pyfunction]
#[pyo3(signature = (x, lags, moment=None), text_signature = "(x, lags, moment='variogram')")]
fn hurst_fit(
    py: Python<'_>,
    x: Arg<'_, '_>,
    lags: Arg<'_, '_>,
    moment: Option<Arg<'_, '_>>,
) -> PyResult<f64> {
    let x = args::samples(x, "x")?;
    let lags: Vec<usize> = args::integers_at_least(lags, "lags", 1)?;
    let moment = match args::optional_text(moment, "moment")?.as_deref() {
        None | Some("variogram") => Moment::Variogram,
        Some("madogram") => Moment::Madogram,
        Some(other) => {
            return Err(errors::parameter(
                "moment",
                &format!("must be variogram or madogram, got {other:?}"),
            ));
        }
    };
    if let Some(&bad) = lags.iter().find(|&&s| s >= x.len()) {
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
    estimate(detached::run(
        py,
        None,
        move |_| texfrac_fractal::hurst_fit(&x, &lags, moment),
        |_| Ok(()),
    )?)
}

/// The box-counting dimension of a rasterised set (a 2-D array of booleans, or of 0 and
/// 1, true where the set is): the least-squares slope of log N(s) against log(1/s), N(s)
/// the boxes of side s pixels, laid from the origin, that hold a set pixel. sizes
/// defaults to 1, 2, 4, ... up to a quarter of the smaller side (the mask must then be at
/// least 8 x 8). Returns (dimension, sizes, counts).
#[pyfunction]
#[pyo3(signature = (mask, sizes=None))]
#[allow(clippy::type_complexity)]
fn box_counting<'py>(
    py: Python<'py>,
    mask: Arg<'_, 'py>,
    sizes: Option<Arg<'_, 'py>>,
) -> PyResult<(f64, Bound<'py, PyArray1<u64>>, Bound<'py, PyArray1<u64>>)> {
    let (cells, (height, width)) = args::mask(mask, "mask")?;
    let sizes: Option<Vec<usize>> = sizes
        .map(|s| args::integers_at_least(s, "sizes", 1))
        .transpose()?;
    if let Some(s) = &sizes {
        if !s.iter().any(|&v| v != s[0]) {
            return Err(errors::parameter(
                "sizes",
                "needs at least two distinct box sides",
            ));
        }
        if width == 0 || height == 0 {
            return Err(errors::parameter(
                "mask",
                &format!("needs at least one row and one column, got {height} x {width}"),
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
    pieces: Option<Arg<'_, '_>>,
    ratio: Option<Arg<'_, '_>>,
    ratios: Option<Arg<'_, '_>>,
) -> PyResult<f64> {
    let in_range = |r: f64| r > 0.0 && r < 1.0;
    let pieces: Option<u32> = args::optional_at_least(pieces, "pieces", 1)?;
    let ratio = args::optional_number(ratio, "ratio")?;
    let ratios = ratios.map(|r| args::numbers(r, "ratios")).transpose()?;
    match (pieces, ratio, ratios) {
        (Some(n), Some(r), None) => {
            if !in_range(r) {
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
