//! Errors and size caps.

/// Largest `levels` of a 2-D grid generator (a 4097 x 4097 grid of f64, 128 MiB).
pub const MAX_GRID_LEVELS: u32 = 12;

/// Largest `levels` of a 1-D trace (2^24 + 1 samples, 128 MiB of output). The midpoint
/// generator needs little more (138 MB resident for `texfrac fbm` at the cap); the exact
/// generator's circulant embedding holds two `2^25`-point complex buffers (the spectrum,
/// transformed in place, and the FFT's scratch) and the FFT's twiddles: 1.5 GiB resident
/// at the cap (measured: 1,579,008 KiB peak for `texfrac fbm --method exact --levels 24`).
pub const MAX_TRACE_LEVELS: u32 = 24;

/// Largest `levels` of a terrain (2 x 4^12 = 33.5 million triangles, about 0.9 GiB).
pub const MAX_TERRAIN_LEVELS: u32 = 12;

/// Bad parameters of a fractal generator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FractalError {
    /// The Hurst exponent must lie strictly between 0 and 1.
    #[error("h (Hurst exponent) must lie strictly between 0 and 1, got {0}")]
    Hurst(f64),
    /// The scale must be finite and not negative.
    #[error("sigma must be finite and not negative, got {0}")]
    Sigma(f64),
    /// Too many levels.
    #[error("levels must be between 1 and {max}, got {got} {}", levels_advice(*max))]
    Levels {
        /// Requested.
        got: u32,
        /// Cap.
        max: u32,
    },
    /// A tile's window is empty, too large, or reaches past the lattice.
    #[error(
        "tile window {window} at level {level} is out of range: it needs at least one cell each way, at most {max_vertices} vertices, and to lie within vertex indices -{reach} to {reach}"
    )]
    Window {
        /// Grid level.
        level: u32,
        /// The window asked for.
        window: String,
        /// Largest vertex index magnitude at this level.
        reach: i64,
        /// Most vertices of one tile.
        max_vertices: u64,
    },
    /// The circulant embedding of the exact generator has a negative eigenvalue.
    #[error(
        "the circulant embedding is not positive semi-definite (eigenvalue {0}); the exact generator cannot be used at this h and size"
    )]
    Embedding(f64),
    /// A combination of generator, dimension and schedule that does not exist.
    #[error("{reason}")]
    Unsupported {
        /// The parameter to change (`method`, `schedule`).
        field: &'static str,
        /// Why, and what to use instead.
        reason: &'static str,
    },
    /// A dimension other than 1 (a trace) or 2 (a grid).
    #[error("must be 1 (a trace) or 2 (a grid), got {0}")]
    Dimension(u8),
}

/// Why `levels` has the cap `max`, and how to stay within it.
fn levels_advice(max: u32) -> String {
    if max < crate::MAX_TILE_LEVELS {
        format!(
            "(a cap on memory, checked before allocating: ask for fewer levels, or, for a \
             terrain, for tiles, which reach level {})",
            crate::MAX_TILE_LEVELS
        )
    } else {
        "(the finest level of the terrain's lattice: ask for fewer levels)".into()
    }
}

impl FractalError {
    /// The name of the parameter the error is about (`h`, `sigma` or `levels`), for
    /// messages that point at a field or flag.
    pub fn field(&self) -> &'static str {
        match self {
            FractalError::Hurst(_) | FractalError::Embedding(_) => "h",
            FractalError::Sigma(_) => "sigma",
            FractalError::Levels { .. } => "levels",
            FractalError::Window { .. } => "window",
            FractalError::Unsupported { field, .. } => field,
            FractalError::Dimension(_) => "dim",
        }
    }
}
