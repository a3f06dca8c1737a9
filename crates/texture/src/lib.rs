//! Texture mapping and bump mapping (section 3 of the paper); not yet implemented.
//!
//! `texfrac-texture` will own texture samples (procedural grid and checker, image
//! textures with filtering), the paper's linear maps between texture space `[0, 1]^2`
//! and a surface's parameters (`theta = A x_i + B`, `phi = C y_i + D`, with inverse),
//! wrap modes, and Blinn's bump functions `F(u, v)` (closed form, seeded random, lookup
//! table) together with the perturbed normal `N* = N + D`,
//! `D = [F_u (N x P_v) - F_v (N x P_u)] / |N|`. It sees a surface only through `(u, v)`,
//! `P_u`, `P_v` and `N` from a `texfrac_geometry::Hit`, never through a shape's internals.

#![warn(missing_docs)]
