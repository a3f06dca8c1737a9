#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! Fractals (section 4 of the paper).
//!
//! `texfrac-fractal` owns fractional Brownian motion (fBm) and fractal terrain. It returns
//! numbers and meshes and knows nothing of rendering. Every generator is a pure function
//! of its parameters and a seed (PCG generators from `rand_pcg`, Gaussians from
//! `rand_distr`'s ziggurat sampler, never sums of uniforms): the same seed gives the same
//! bits on every run and every thread count.
//!
//! - **1-D fBm**: [`midpoint_1d`], the paper's recursive midpoint displacement with a
//!   choice of [`Schedule`] (the paper's reading or Saupe's exact-increment one), and
//!   [`exact_fbm_1d`], exact fBm by circulant embedding (Davies-Harte), the oracle that
//!   the estimators and the midpoint generator are measured against.
//! - **2-D fBm**: [`midpoint_2d`] (diamond-square), [`spectral_2d`] (spectral synthesis,
//!   crease-free) and [`periodic_midpoint_2d`] (seamless, for bump tables).
//! - **Terrain**: [`Terrain`], the paper's triangle midpoint subdivision with vertical
//!   displacements, crack-free by construction, as an indexed [`TerrainMesh`]; and
//!   [`Tile`], any window of any level (up to 32) of an unbounded plane of root squares,
//!   made from its own ancestry alone, bit for bit what the same vertices are anywhere
//!   else (the in-core terrain is root square `(0, 0)`).
//! - **Dimension**: [`similarity_dimension`] (`D = log N / log(1/r)`), [`box_counting`],
//!   and Hurst estimators ([`hurst_variogram`], [`hurst_fit`], [`hurst_grid`]) with
//!   `D = 2 - h` for a graph and `3 - h` for a surface.
//! - **Iterated algebraic functions**: [`smooth_escape`] and [`escape_image`] for the
//!   Mandelbrot and Julia sets.
//!
//! How close midpoint displacement comes to fBm is measured, not assumed (the
//! `statistics` tests print these figures). The variogram estimate `1/2 log2(V2/V1)` of
//! `h`, mean over 32 seeds of 4097-sample traces:
//!
//! | requested h | midpoint, exact schedule: bias (sd) | exact generator: bias (sd) |
//! |---|---|---|
//! | 0.2 | +0.135 (0.012) | -0.000 (0.014) |
//! | 0.5 | -0.000 (0.011) | +0.001 (0.011) |
//! | 0.8 | -0.046 (0.020) | +0.006 (0.016) |
//!
//! Midpoint displacement gets every increment over one of its own cells right (exactly
//! `sigma^2 2^(-2nh)` with the exact schedule) but not increments that straddle cell
//! boundaries, except at `h = 1/2`, where it is Levy's construction of Brownian motion.

#![warn(missing_docs)]

mod error;
mod escape;
mod estimate;
mod exact;
mod fbm;
mod lattice;
mod midpoint;
mod schedule;
mod terrain;
mod tile;

// The integration tests (tests/it) build into this crate's one test binary beside its unit
// tests, and reach the crate by its name, as a user's code does.
#[cfg(test)]
extern crate self as texfrac_fractal;
#[cfg(test)]
#[path = "../tests/it/main.rs"]
mod it;

pub use error::{FractalError, MAX_GRID_LEVELS, MAX_TERRAIN_LEVELS, MAX_TRACE_LEVELS};
pub use escape::{EscapeSet, escape_image, smooth_escape};
pub use estimate::{
    BoxCount, Moment, box_counting, box_counting_sizes, graph_dimension, hurst_fit, hurst_grid,
    hurst_grid_at, hurst_variogram, mean_absolute_increment, mean_squared_increment,
    similarity_dimension, similarity_dimension_of, surface_dimension,
};
pub use exact::{exact_fbm_1d, fgn_autocovariance, spectral_2d};
pub use fbm::{FbmMethod, FbmSpec};
pub use lattice::{LATTICE_BITS, MAX_ROOT};
pub use midpoint::{midpoint_1d, midpoint_2d, periodic_midpoint_2d};
pub use schedule::{Schedule, keyed_gaussian};
pub use terrain::{GridVertex, Terrain, TerrainMesh, TerrainParams, grid_mesh, grid_triangles};
pub use tile::{MAX_TILE_LEVELS, MAX_TILE_VERTICES, Tile, TileWindow, height_range};

/// The crate of [`TriangleMesh`](texfrac_geometry::TriangleMesh), which a [`TerrainMesh`]
/// converts into (`TriangleMesh::try_from(&mesh)`).
pub use texfrac_geometry as geometry;
