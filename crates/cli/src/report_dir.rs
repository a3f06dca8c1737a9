//! Report folders: a run writes into a staging folder beside the report folder and swaps
//! it in when done, so the folder holds exactly the latest run's files, and a run that
//! stops early (bad input, Ctrl-C) leaves the previous report as it was.

use std::path::{Path, PathBuf};

use crate::status::{Failure, bad_input, failed};

/// A run's staging folder for the report folder `dir`.
pub(crate) struct Staging {
    dir: PathBuf,
    work: PathBuf,
    /// The folders made to hold the staging folder, innermost first (removed again,
    /// when empty, if the run writes nothing).
    made: Vec<PathBuf>,
}

/// Files that mark a folder as a texfrac report folder (the image and Embree reports).
const MARKERS: &[&str] = &["report.json", "embree/report.json"];

impl Staging {
    /// Makes a fresh staging folder for `dir`, refusing a `dir` that holds anything but a
    /// texfrac report (so that no folder of the user's is ever replaced) or that holds
    /// the working directory.
    pub(crate) fn begin(dir: &Path) -> Result<Staging, Failure> {
        if dir.exists() {
            refuse_foreign(dir)?;
        }
        let name = dir
            .file_name()
            .ok_or_else(|| bad_input(format!("--report {}: name a folder", dir.display())))?;
        let parent = dir
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let work = parent.join(format!(
            ".{}.staging-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        let made: Vec<PathBuf> = parent
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
            .map(Path::to_path_buf)
            .collect();
        let _ = std::fs::remove_dir_all(&work);
        std::fs::create_dir_all(&work)
            .map_err(|e| failed(format!("--report: cannot create {}: {e}", work.display())))?;
        Ok(Staging {
            dir: dir.to_path_buf(),
            work,
            made,
        })
    }

    /// Where the run writes.
    pub(crate) fn path(&self) -> &Path {
        &self.work
    }

    /// Whether the run wrote a report.
    pub(crate) fn has_report(&self) -> bool {
        MARKERS.iter().any(|m| self.work.join(m).exists())
    }

    /// Puts the staged report in the report folder's place; the old one is removed.
    pub(crate) fn commit(self) -> Result<(), Failure> {
        let old = self.work.with_extension("old");
        if self.dir.exists() {
            std::fs::rename(&self.dir, &old).map_err(|e| self.cannot_replace(e))?;
        }
        std::fs::rename(&self.work, &self.dir).map_err(|e| self.cannot_replace(e))?;
        let _ = std::fs::remove_dir_all(&old);
        Ok(())
    }

    /// Removes the staging folder, leaving the report folder as it was.
    pub(crate) fn abandon(self) {
        let _ = std::fs::remove_dir_all(&self.work);
        for folder in &self.made {
            let _ = std::fs::remove_dir(folder);
        }
    }

    fn cannot_replace(&self, e: std::io::Error) -> Failure {
        failed(format!(
            "--report {}: cannot replace it with the new report in {}: {e}",
            self.dir.display(),
            self.work.display()
        ))
    }
}

/// Refuses an existing `dir` that is not empty and not a report folder, or that holds
/// the working directory.
fn refuse_foreign(dir: &Path) -> Result<(), Failure> {
    if !dir.is_dir() {
        return Err(bad_input(format!(
            "--report {}: exists and is not a folder",
            dir.display()
        )));
    }
    let here = std::env::current_dir().and_then(|d| d.canonicalize());
    if let (Ok(d), Ok(here)) = (dir.canonicalize(), here)
        && here.starts_with(&d)
    {
        return Err(bad_input(format!(
            "--report {}: holds the working directory; name a folder of its own (it is \
             replaced by each run)",
            dir.display()
        )));
    }
    let empty = std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_none());
    if empty || MARKERS.iter().any(|m| dir.join(m).exists()) {
        return Ok(());
    }
    Err(bad_input(format!(
        "--report {}: holds files that are not a texfrac report (no report.json); each run \
         replaces the report folder, so name a new or empty folder",
        dir.display()
    )))
}
