//! Errors of texture construction and image loading.

use std::path::PathBuf;

/// Why a texture, mapping or bump function could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TextureError {
    /// An image file could not be opened or decoded.
    #[error("{path}: cannot load image: {reason}")]
    Image {
        /// The file.
        path: PathBuf,
        /// What the decoder or file system said.
        reason: String,
    },
    /// A parameter was out of range.
    #[error("{name} {reason}, got {value}")]
    Parameter {
        /// Which parameter.
        name: &'static str,
        /// What is required.
        reason: &'static str,
        /// The value given.
        value: f64,
    },
}

pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    reason: &'static str,
) -> Result<f64, TextureError> {
    if ok && value.is_finite() {
        Ok(value)
    } else {
        Err(TextureError::Parameter {
            name,
            reason,
            value,
        })
    }
}
