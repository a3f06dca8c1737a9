//! The scene a Dask worker process renders windows of, kept between its tasks: every
//! window of `texfrac.dask.render` names the same scene and overrides, and loading it (a
//! million objects take seconds) would otherwise be repeated a window.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

use texfrac_scene::Scene;

/// What a scene was loaded from and with: its source (a path or TOML text), the
/// overrides, and for text the working directory its relative paths resolve against.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Key {
    pub source: String,
    pub overrides: (Option<u32>, Option<u32>, Option<u32>, Option<String>),
    pub cwd: Option<PathBuf>,
}

/// Size and modification time of each file a scene was read from (its own, when it came
/// from a file, and its inputs): the cached scene stands while they do.
type Stamps = Vec<(PathBuf, Option<(u64, SystemTime)>)>;

fn stamp(path: &PathBuf) -> Option<(u64, SystemTime)> {
    let meta = std::fs::metadata(path).ok()?;
    Some((meta.len(), meta.modified().ok()?))
}

fn stamps(files: impl Iterator<Item = PathBuf>) -> Stamps {
    files.map(|f| (f.clone(), stamp(&f))).collect()
}

/// The last scene loaded through [`scene`], with its key and stamps.
static LAST: Mutex<Option<(Key, Stamps, Arc<Scene>)>> = Mutex::new(None);

/// The scene of `key`: the cached one while its key and every file's stamp are the same,
/// else `load()`'s, which replaces it. A scene from a file is stamped by that file too.
pub fn scene<E>(
    key: Key,
    file: Option<PathBuf>,
    load: impl FnOnce() -> Result<Scene, E>,
) -> Result<Arc<Scene>, E> {
    let mut last = LAST.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((k, s, scene)) = last.as_ref()
        && *k == key
        && s.iter().all(|(f, st)| stamp(f) == *st)
    {
        return Ok(scene.clone());
    }
    // Stamped before reading, so that a file changed while it is read is read again.
    let before = stamps(file.clone().into_iter());
    let scene = Arc::new(load()?);
    let mut all = before;
    all.extend(stamps(scene.inputs.iter().cloned()));
    *last = Some((key, all, scene.clone()));
    Ok(scene)
}
