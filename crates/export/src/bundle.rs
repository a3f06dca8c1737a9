//! One writer for an exported scene: the main file and the side files it names.

use std::path::{Path, PathBuf};

use crate::ExportError;

/// A file an exported scene reads beside it (an image, a mesh, a bitmap).
pub(crate) trait SideFile {
    /// Its name, relative to the main file.
    fn name(&self) -> &str;
    /// Writes it to `path`, atomically.
    fn write_to(&self, path: &Path) -> Result<(), ExportError>;
}

/// Writes the side files beside `main` (in its directory), then `main` itself with
/// `text`, each atomically; returns the paths written, `main` last.
pub(crate) fn write_bundle(
    main: &Path,
    text: &str,
    sides: &[&dyn SideFile],
) -> Result<Vec<PathBuf>, ExportError> {
    let dir = main
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut written = Vec::with_capacity(sides.len() + 1);
    for side in sides {
        let path = dir.join(side.name());
        side.write_to(&path)?;
        written.push(path);
    }
    texfrac_framebuffer::write_bytes_atomically(main, text.as_bytes())?;
    written.push(main.to_path_buf());
    Ok(written)
}
