//! Fractals (section 4 of the paper).
//!
//! `texfrac-fractal` owns fractional Brownian motion by recursive midpoint displacement,
//! and, as later work lands, an exact fBm generator used as an oracle, Hurst-exponent and
//! fractal-dimension estimators, the self-similar dimension `D = log N / log(1/r)`,
//! fractal terrain by the paper's triangle midpoint subdivision, and escape-time fractals
//! of iterated algebraic functions. It returns numbers and meshes and knows nothing of
//! rendering. Every generator is a pure function of its parameters and a seed (PCG64 from
//! `rand_pcg`, Gaussians from `rand_distr::Normal`): the same seed gives the same bits.
//!
//! So far: [`periodic_midpoint_2d`], a seamless (toroidal) 2-D fBm-like height field,
//! used as a random bump function by the texture crate's lookup tables.
//!
//! ```
//! let a = texfrac_fractal::periodic_midpoint_2d(6, 0.7, 42).unwrap();
//! let b = texfrac_fractal::periodic_midpoint_2d(6, 0.7, 42).unwrap();
//! assert_eq!(a, b); // same seed, same bits
//! assert_eq!(a.len(), 64 * 64);
//! ```

#![warn(missing_docs)]

mod midpoint;

pub use midpoint::{FractalError, MAX_GRID_LEVELS, periodic_midpoint_2d};
