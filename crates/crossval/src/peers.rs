//! Finding the external renderers: POV-Ray 3.7 on `PATH`, and a Python with Mitsuba 3
//! (`TEXFRAC_PYTHON`, else a project `.venv` in the working directory or one above it,
//! else the `.venv` of the checkout it was built from, else `python3`). The Mitsuba
//! driver script is compiled into the binary.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::Error;

/// The Mitsuba driver, written beside each report (see [`write_driver`]).
pub const MITSUBA_DRIVER: &str = include_str!("mitsuba-render.py");

/// The POV-Ray versions the exporter and the thresholds are made for.
pub const POVRAY_SERIES: &str = "3.7";

/// The Mitsuba major version the exporter writes for.
pub const MITSUBA_SERIES: &str = "3.";

const POVRAY_HOW: &str = "install POV-Ray 3.7: `apt-get install povray` (Debian's 3.7.0.10), \
    or run tools/test, which installs it";

const MITSUBA_HOW: &str = "install Mitsuba 3 into a Python 3 venv (`python3 -m venv .venv && \
    .venv/bin/pip install mitsuba==3.9.1`, which is what tools/setup-python does) and run \
    from that folder, or point TEXFRAC_PYTHON at its interpreter";

/// `povray --version`'s line naming POV-Ray, checked to be of the 3.7 series.
pub fn povray_version() -> Result<String, Error> {
    let out = Command::new("povray")
        .arg("--version")
        .output()
        .map_err(|e| {
            Error::Missing(format!(
                "POV-Ray: `povray` could not be run ({e}): {POVRAY_HOW}"
            ))
        })?;
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    let line = text
        .lines()
        .find(|l| l.contains("POV-Ray"))
        .map(str::trim)
        .unwrap_or("");
    let version = line
        .split_whitespace()
        .find(|w| w.starts_with(|c: char| c.is_ascii_digit()));
    match version {
        Some(v) if v.starts_with(POVRAY_SERIES) => Ok(line.to_owned()),
        found => Err(Error::Missing(format!(
            "POV-Ray: found version {} on PATH, need {POVRAY_SERIES}: {POVRAY_HOW}",
            found.unwrap_or("unknown")
        ))),
    }
}

/// A Python interpreter that imports Mitsuba 3, and Mitsuba's version.
#[derive(Clone, Debug)]
pub struct MitsubaPython {
    /// The interpreter.
    pub python: PathBuf,
    /// `mitsuba.__version__`.
    pub version: String,
}

/// The interpreters tried, in order: `explicit` (or `TEXFRAC_PYTHON`), else the
/// `.venv/bin/python` of the working directory or the nearest folder above it that has
/// one, then that of the checkout this crate was built from (where `tools/setup-python`
/// puts it, so an installed `texfrac` finds it from any folder), then `python3`.
fn candidates(explicit: Option<&Path>) -> Vec<PathBuf> {
    let explicit = explicit
        .map(Path::to_path_buf)
        .or_else(|| std::env::var_os("TEXFRAC_PYTHON").map(PathBuf::from));
    let checkout = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    candidates_from(explicit, std::env::current_dir().ok(), &checkout)
}

/// [`candidates`] for a given choice, working directory and checkout.
fn candidates_from(
    explicit: Option<PathBuf>,
    cwd: Option<PathBuf>,
    checkout: &Path,
) -> Vec<PathBuf> {
    if let Some(p) = explicit {
        return vec![p];
    }
    let venv = |d: &Path| d.join(".venv/bin/python");
    let mut out: Vec<PathBuf> = cwd
        .iter()
        .flat_map(|c| c.ancestors().map(venv).find(|p| p.exists()))
        .collect();
    let ours = venv(checkout);
    if ours.exists() && !out.contains(&ours) {
        out.push(ours);
    }
    out.push(PathBuf::from("python3"));
    out
}

/// Mitsuba's version through `python`, or what went wrong.
fn mitsuba_through(python: &Path) -> Result<String, String> {
    let out = Command::new(python)
        .args(["-c", "import mitsuba; print(mitsuba.__version__)"])
        .output()
        .map_err(|e| format!("{} could not be run ({e})", python.display()))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().last().unwrap_or("").trim().to_owned();
        return Err(format!(
            "{} cannot import mitsuba ({last})",
            python.display()
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

/// The first interpreter that imports a Mitsuba of the 3 series: `explicit` (or
/// `TEXFRAC_PYTHON`), else the `.venv/bin/python` of the working directory or the nearest
/// folder above it, else the built-from checkout's, else `python3`.
pub fn find_mitsuba(explicit: Option<&Path>) -> Result<MitsubaPython, Error> {
    let mut tried = Vec::new();
    for python in candidates(explicit) {
        match mitsuba_through(&python) {
            Ok(v) if v.starts_with(MITSUBA_SERIES) => {
                return Ok(MitsubaPython { python, version: v });
            }
            Ok(v) => tried.push(format!("{} has Mitsuba {v}, need 3.x", python.display())),
            Err(e) => tried.push(e),
        }
    }
    Err(Error::Missing(format!(
        "Mitsuba: {}: {MITSUBA_HOW}",
        tried.join("; ")
    )))
}

/// Writes [`MITSUBA_DRIVER`] into `dir` and returns its path.
pub fn write_driver(dir: &Path) -> Result<PathBuf, Error> {
    let path = dir.join("mitsuba-render.py");
    texfrac_framebuffer::write_bytes_atomically(&path, MITSUBA_DRIVER.as_bytes())
        .map_err(|e| Error::Io(e.to_string()))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn python_is_looked_for_near_the_work_then_in_the_checkout() {
        let root = tempfile::tempdir().unwrap();
        let (work, checkout) = (root.path().join("work/sub"), root.path().join("checkout"));
        let python = |d: &Path| d.join(".venv/bin/python");
        for d in [&work, &checkout] {
            std::fs::create_dir_all(python(d).parent().unwrap()).unwrap();
        }
        let python3 = PathBuf::from("python3");
        let found = |cwd: &Path| candidates_from(None, Some(cwd.to_path_buf()), &checkout);
        // Neither venv has its interpreter yet: only python3.
        assert_eq!(found(&work), std::slice::from_ref(&python3));
        std::fs::write(python(&checkout), "").unwrap();
        assert_eq!(found(&work), [python(&checkout), python3.clone()]);
        // A venv in a folder above the working directory comes first.
        std::fs::create_dir_all(python(root.path()).parent().unwrap()).unwrap();
        std::fs::write(python(root.path()), "").unwrap();
        assert_eq!(
            found(&work),
            [python(root.path()), python(&checkout), python3.clone()]
        );
        // In the checkout itself it is tried once.
        assert_eq!(found(&checkout), [python(&checkout), python3]);
        let mine = PathBuf::from("/opt/py");
        assert_eq!(
            candidates_from(Some(mine.clone()), Some(work), &checkout),
            [mine]
        );
    }
}
