//! Fractals (section 4 of the paper); not yet implemented.
//!
//! `texfrac-fractal` will own fractional Brownian motion by recursive midpoint
//! displacement in one and two dimensions (the paper's schedule and the exact one), an
//! exact fBm generator used as an oracle, Hurst-exponent and fractal-dimension
//! estimators, the self-similar dimension `D = log N / log(1/r)`, fractal terrain by the
//! paper's triangle midpoint subdivision, and escape-time fractals of iterated algebraic
//! functions. It returns numbers and meshes and knows nothing of rendering.

#![warn(missing_docs)]
