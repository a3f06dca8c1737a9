//! Errors raised when a shape or camera is built from invalid parameters.

/// Why a shape, transform or camera could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A length (radius, height, extent) that must be positive and finite was not.
    #[error("{name} must be positive and finite, got {value}")]
    NotPositive {
        /// Which parameter.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A length that must be non-negative and finite was not.
    #[error("{name} must be non-negative and finite, got {value}")]
    Negative {
        /// Which parameter.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A value that must be finite was NaN or infinite.
    #[error("{name} must be finite, got {value}")]
    NotFinite {
        /// Which parameter.
        name: &'static str,
        /// The value given (first offending component for vectors).
        value: f64,
    },
    /// An angular range was empty, reversed or wider than a full turn.
    #[error(
        "theta range must satisfy theta_min < theta_max <= theta_min + 2 pi, got [{min}, {max}]"
    )]
    BadThetaRange {
        /// Lower end, radians.
        min: f64,
        /// Upper end, radians.
        max: f64,
    },
    /// A direction vector (axis, normal, view direction) had zero length.
    #[error("{name} must have non-zero length")]
    ZeroVector {
        /// Which vector.
        name: &'static str,
    },
    /// Two vectors that must not be parallel were (camera view and up vectors).
    #[error("{a} and {b} must not be parallel")]
    Parallel {
        /// First vector.
        a: &'static str,
        /// Second vector.
        b: &'static str,
    },
    /// A transform's linear part could not be inverted.
    #[error("transform is singular (determinant {det}) or not finite")]
    SingularTransform {
        /// Determinant of the linear part.
        det: f64,
    },
    /// The field of view was outside (0, 180) degrees.
    #[error("field of view must lie strictly between 0 and 180 degrees, got {degrees}")]
    BadFov {
        /// The value given, degrees.
        degrees: f64,
    },
    /// A mesh had no triangles.
    #[error("a mesh needs at least one triangle")]
    EmptyMesh,
    /// A sphere set with no spheres, or more than a `u32` can number.
    #[error("a sphere set needs 1 to 4294967294 spheres, got {count}")]
    SphereCount {
        /// How many were given.
        count: u64,
    },
    /// A mesh index (or normal count) did not match the vertices.
    #[error("vertex index {index} out of range for {vertices} vertices")]
    MeshIndex {
        /// The offending index (or normal count).
        index: u64,
        /// Number of vertices.
        vertices: u64,
    },
    /// An image dimension was zero.
    #[error("image size must be at least 1x1, got {width}x{height}")]
    EmptyImage {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
}

/// Checks that `value` is positive and finite.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, GeometryError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(GeometryError::NotPositive { name, value })
    }
}

/// Checks that `value` is non-negative and finite.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, GeometryError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(GeometryError::Negative { name, value })
    }
}

/// Checks that every component of `v` is finite.
pub(crate) fn finite_vec(name: &'static str, v: glam::DVec3) -> Result<glam::DVec3, GeometryError> {
    match v.to_array().into_iter().find(|c| !c.is_finite()) {
        Some(value) => Err(GeometryError::NotFinite { name, value }),
        None => Ok(v),
    }
}
