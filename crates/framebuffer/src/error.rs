//! Errors of image I/O.

use std::path::PathBuf;

/// Why an image could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum FramebufferError {
    /// The file system refused.
    #[error("{path}: {source}")]
    Io {
        /// File concerned.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// PNG encoding or decoding failed.
    #[error("{path}: PNG: {reason}")]
    Png {
        /// File concerned.
        path: PathBuf,
        /// What the codec said.
        reason: String,
    },
    /// OpenEXR encoding failed.
    #[error("{path}: OpenEXR: {reason}")]
    Exr {
        /// File concerned.
        path: PathBuf,
        /// What the codec said.
        reason: String,
    },
    /// Two images compared had different sizes.
    #[error("image sizes differ: {a:?} vs {b:?}")]
    SizeMismatch {
        /// First size.
        a: (u32, u32),
        /// Second size.
        b: (u32, u32),
    },
}
