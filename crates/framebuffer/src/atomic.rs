//! Atomic file output: write to a temporary file beside the target, then rename.

use std::fs::File;
use std::path::Path;

use crate::FramebufferError;

/// Writes `path` through `write`, atomically: the bytes go to a temporary file in the same
/// directory, which is flushed and renamed over `path` only when `write` succeeds. On any
/// error (or a crash) `path` is untouched and the temporary file is removed (or, after a
/// crash, left as a hidden `.NAME.*.tmp` file), so no half-written output ever appears.
pub fn write_atomically<F>(path: &Path, write: F) -> Result<(), FramebufferError>
where
    F: FnOnce(&mut File) -> Result<(), FramebufferError>,
{
    let io = |source| FramebufferError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut builder = tempfile::Builder::new();
    let prefix = format!(".{name}.");
    builder.prefix(&prefix).suffix(".tmp");
    // A temporary file is private (0600) by default; the output should get the ordinary
    // permissions a newly created file gets (0666 less the umask).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(io)?;
    write(tmp.as_file_mut())?;
    tmp.as_file_mut().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// Writes `bytes` to `path` through [`write_atomically`].
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> Result<(), FramebufferError> {
    write_atomically(path, |f| {
        use std::io::Write;
        f.write_all(bytes).map_err(|source| FramebufferError::Io {
            path: path.to_path_buf(),
            source,
        })
    })
}
