//! Baselines: a run's measured values and images, stored so that a later run can be held
//! against them.
//!
//! A baseline folder holds `baseline.json` (the format version and, per case, its image
//! size and the value of every check, in run order) and one folder a case with
//! `texfrac.png` (texfrac's linear 8-bit render), `povray.png` (POV-Ray's, re-encoded so
//! that no date stamp of POV-Ray's is kept), `mitsuba-aov.exr` and `mitsuba-diffuse.exr`
//! (Mitsuba's AOVs and its diffuse render summed over the lights, written by texfrac).
//! Nothing in them depends on the time or the machine's paths, and a case that measures
//! as stored keeps its stored bytes (see [`write()`]), so writing the baseline again after a
//! run that changed nothing leaves every byte as it was, on any machine.
//!
//! Held against a baseline, a run fails where a check's value is worse than the stored
//! one by more than its [`BASELINE_TOLERANCES`] entry, even while it is inside its
//! absolute limit; the stored peer images stand in for a peer that is not run live, so
//! that a machine without POV-Ray or Mitsuba can still verify against their renders.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use texfrac_framebuffer::{ExrChannels, Rgb8Image, read_exr_channels, write_exr_channels};

use crate::limits::Check;
use crate::run::{Error, Report, io, write_png, write_text};

/// The version of the baseline format written. Format 1 (without [`InputHash`]es) is
/// still read, and held without hashes until written again.
pub const BASELINE_FORMAT: u32 = 2;

/// The oldest baseline format read.
const OLDEST_FORMAT: u32 = 1;

/// The largest fraction of texfrac's pixels that may differ (in any channel, by any
/// amount) from its stored render before the case is a regression: texfrac's renders are
/// deterministic, so on one machine a rerun changes none; this allows for another
/// platform's rounding in a few edge pixels (8 of 128 x 128), and a changed colour,
/// texture or shape changes thousands.
pub const TEXFRAC_CHANGED_TOLERANCE: f64 = 0.0005;

/// How much worse than its baseline a check may get, `(name, absolute, relative)`: worse
/// means lower by more than `absolute` for the PSNR, higher by more than `absolute +
/// relative * baseline` for the rest. Renders are deterministic, so on one machine a rerun
/// repeats every value exactly; these allow for the peers' and the platform's rounding on
/// another machine and are far below what a changed scene or renderer moves (a sphere
/// 0.1% larger raises the quadrics' Mitsuba depth p99 6.4-fold at 128 x 128, from 2.7e-5
/// to 1.7e-4, still inside its limit of 2e-4: crates/crossval/tests/it/baseline.rs).
pub const BASELINE_TOLERANCES: &[(&str, f64, f64)] = &[
    ("povray_psnr_db", 1.0, 0.0),
    ("povray_over", 0.0005, 0.25),
    ("povray_flip", 0.0005, 0.25),
    ("mitsuba_depth_p99", 1e-7, 0.25),
    ("mitsuba_normal_p99_deg", 1e-3, 0.25),
    ("mitsuba_diffuse_over", 0.0005, 0.25),
];

/// PSNR values are stored up to this (identical images measure infinite).
const PSNR_CAP: f64 = 200.0;

/// `baseline.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BaselineFile {
    /// [`BASELINE_FORMAT`].
    pub format: u32,
    /// Per case, in run order.
    pub cases: Vec<BaselineCase>,
}

/// One case of `baseline.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BaselineCase {
    /// The case's name (its folder).
    pub name: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Every check's value (`None` where it was not a number).
    pub checks: Vec<BaselineValue>,
    /// The scene file's and its inputs' hashes (none for built-in figures).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<InputHash>,
}

/// A file a scene was read from, and its SHA-256.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputHash {
    /// Its path relative to the scene file's folder, `/`-separated.
    pub path: String,
    /// Its SHA-256, in hex (as `sha256sum` prints it).
    pub sha256: String,
}

/// The hashes of `scene_file` and of `inputs` (paths as the scene loader resolved them:
/// [`texfrac_scene::Scene::inputs`]), in that order.
pub fn input_hashes(scene_file: &Path, inputs: &[PathBuf]) -> Result<Vec<InputHash>, Error> {
    use sha2::Digest as _;
    let folder = scene_file.parent().unwrap_or(Path::new(""));
    std::iter::once(scene_file)
        .chain(inputs.iter().map(PathBuf::as_path))
        .map(|p| {
            let bytes = std::fs::read(p).map_err(|e| Error::Io(format!("{}: {e}", p.display())))?;
            let digest = sha2::Sha256::digest(&bytes);
            let rel = p.strip_prefix(folder).unwrap_or(p);
            Ok(InputHash {
                path: rel.to_string_lossy().replace('\\', "/"),
                sha256: digest.iter().map(|b| format!("{b:02x}")).collect(),
            })
        })
        .collect()
}

/// One stored check value.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BaselineValue {
    /// The check's name.
    pub name: String,
    /// Its value.
    pub value: Option<f64>,
}

/// A case as the baseline has it.
#[derive(Clone, Debug, Default)]
pub struct Stored {
    /// The stored check values (`None` while the baseline is being written).
    pub checks: Option<BaselineCase>,
    /// texfrac's stored render.
    pub texfrac: Option<Rgb8Image>,
    /// POV-Ray's stored render.
    pub povray: Option<Rgb8Image>,
    /// Mitsuba's stored AOVs and diffuse render.
    pub mitsuba: Option<(ExrChannels, ExrChannels)>,
}

/// A baseline folder, read.
pub struct Baseline {
    dir: PathBuf,
    file: Option<BaselineFile>,
    updating: bool,
}

/// Reads the baseline in `dir`. When `updating`, a missing baseline is an empty one (its
/// stored peer images, if any, still stand in for peers not run live).
pub fn read(dir: &Path, updating: bool) -> Result<Baseline, Error> {
    let path = dir.join("baseline.json");
    let file = match std::fs::read_to_string(&path) {
        Ok(text) => {
            let f: BaselineFile = serde_json::from_str(&text)
                .map_err(|e| Error::Baseline(format!("{}: {e}", path.display())))?;
            if !(OLDEST_FORMAT..=BASELINE_FORMAT).contains(&f.format) {
                return Err(Error::Baseline(format!(
                    "{}: format {}, this texfrac reads {OLDEST_FORMAT} to {BASELINE_FORMAT}: \
                     write it again with --update-baseline",
                    path.display(),
                    f.format
                )));
            }
            Some(f)
        }
        Err(_) if updating => None,
        Err(e) => {
            return Err(Error::Baseline(format!(
                "{}: {e} (write a baseline first with --update-baseline)",
                path.display()
            )));
        }
    };
    Ok(Baseline {
        dir: dir.to_path_buf(),
        file,
        updating,
    })
}

impl Baseline {
    /// Its `baseline.json`.
    pub fn path(&self) -> PathBuf {
        self.dir.join("baseline.json")
    }

    /// What the baseline holds for case `name`.
    pub fn case(&self, name: &str) -> Result<Stored, Error> {
        let entry = self
            .file
            .as_ref()
            .and_then(|f| f.cases.iter().find(|c| c.name == name));
        if entry.is_none() && !self.updating {
            return Err(Error::Baseline(format!(
                "{}: no baseline for `{name}` (add it with --update-baseline)",
                self.dir.join("baseline.json").display()
            )));
        }
        let d = self.dir.join(name);
        let png = |f: &str| {
            d.join(f)
                .exists()
                .then(|| Rgb8Image::load_png(&d.join(f)))
                .transpose()
        };
        let exr = |f: &str| read_exr_channels(&d.join(f)).map(|(_, _, c)| c);
        let mitsuba = if d.join("mitsuba-aov.exr").exists() {
            Some((
                exr("mitsuba-aov.exr").map_err(io)?,
                exr("mitsuba-diffuse.exr").map_err(io)?,
            ))
        } else {
            None
        };
        Ok(Stored {
            checks: if self.updating { None } else { entry.cloned() },
            texfrac: png("texfrac.png").map_err(io)?,
            povray: png("povray.png").map_err(io)?,
            mitsuba,
        })
    }
}

/// A case held against its baseline.
#[derive(Clone, Debug, Serialize)]
pub struct BaselineComparison {
    /// What got worse than the baseline by more than its tolerance, as text: a stale
    /// baseline, texfrac's render changed, each check worse than stored.
    pub regressions: Vec<String>,
    /// Pixels of texfrac's render that differ from the stored one (any channel).
    pub texfrac_changed_pixels: Option<u64>,
    /// Whether the scene file or one of its inputs changed since the baseline was written.
    pub stale: bool,
}

/// What a case is held against its baseline with, besides its checks.
pub struct Fresh<'a> {
    /// texfrac's render, linear 8-bit.
    pub render: &'a Rgb8Image,
    /// The hashes of the scene file and its inputs ([`input_hashes`]).
    pub inputs: &'a [InputHash],
    /// The command that writes this case's baseline again.
    pub refresh: &'a str,
}

/// Why `stored` no longer describes a scene whose files hash to `now`, if it does not.
/// An entry without hashes (format 1, or a built-in figure) is not stale: texfrac's
/// stored render still catches a changed scene, and writing the entry again adds them.
fn staleness(stored: &[InputHash], now: &[InputHash]) -> Option<String> {
    if stored == now || stored.is_empty() {
        return None;
    }
    let changed: Vec<String> = now
        .iter()
        .filter(|n| !stored.contains(n))
        .map(|n| match stored.iter().find(|s| s.path == n.path) {
            Some(s) => format!(
                "{} (sha256 {:.12} then, {:.12} now)",
                n.path, s.sha256, n.sha256
            ),
            None => format!("{} (new)", n.path),
        })
        .chain(
            stored
                .iter()
                .filter(|s| !now.iter().any(|n| n.path == s.path))
                .map(|s| format!("{} (no longer read)", s.path)),
        )
        .collect();
    Some(format!(
        "changed since the baseline was written: {}",
        changed.join(", ")
    ))
}

fn stored_value(c: &Check) -> Option<f64> {
    let v = if c.name == "povray_psnr_db" {
        c.value.min(PSNR_CAP)
    } else {
        c.value
    };
    v.is_finite().then_some(v)
}

/// `checks` and the `fresh` render and inputs against the stored case.
pub fn compare(stored: &Stored, checks: &[Check], fresh: &Fresh<'_>) -> BaselineComparison {
    let base = stored.checks.as_ref().expect("compared only when stored");
    let mut regressions = Vec::new();
    let stale = staleness(&base.inputs, fresh.inputs);
    if let Some(why) = &stale {
        regressions.push(format!(
            "stale baseline: {why}; if the change is meant, write the baseline again: {}",
            fresh.refresh
        ));
    }
    let texfrac_changed_pixels = stored
        .texfrac
        .as_ref()
        .map(|t| changed_pixels(t, fresh.render));
    let pixels = u64::from(fresh.render.width()) * u64::from(fresh.render.height());
    match texfrac_changed_pixels {
        Some(n) if n as f64 > TEXFRAC_CHANGED_TOLERANCE * pixels as f64 => {
            regressions.push(format!(
                "texfrac's render differs from the stored one in {n} of {pixels} pixels \
                 ({:.2}%, tolerance {}%)",
                100.0 * n as f64 / pixels as f64,
                100.0 * TEXFRAC_CHANGED_TOLERANCE
            ));
        }
        Some(_) => {}
        None => regressions.push("texfrac's render is missing from the baseline".into()),
    }
    for c in checks {
        let Some(b) = base.checks.iter().find(|b| b.name == c.name) else {
            regressions.push(format!("{}: not in the baseline", c.name));
            continue;
        };
        let (Some(v), Some(bv)) = (stored_value(c), b.value) else {
            if stored_value(c).is_some() != b.value.is_some() {
                regressions.push(format!(
                    "{}: {} now, {:?} in the baseline",
                    c.name, c.value, b.value
                ));
            }
            continue;
        };
        let (abs, rel) = tolerance(c.name);
        let worse = if c.at_least {
            v < bv - abs
        } else {
            v > bv + abs + rel * bv
        };
        if worse {
            regressions.push(format!(
                "{} = {v:.4e}, worse than the baseline's {bv:.4e} by more than its tolerance \
                 ({abs:e} + {rel} x baseline), though {} its limit {:.4e}",
                c.name,
                if c.passed { "inside" } else { "also outside" },
                c.limit
            ));
        }
    }
    BaselineComparison {
        regressions,
        texfrac_changed_pixels,
        stale: stale.is_some(),
    }
}

/// Whether the PNGs at `a` and `b` both load and hold the same pixels.
fn same_render(a: &Path, b: &Path) -> bool {
    match (Rgb8Image::load_png(a), Rgb8Image::load_png(b)) {
        (Ok(x), Ok(y)) => changed_pixels(&x, &y) == 0,
        _ => false,
    }
}

/// Pixels of `a` and `b` that differ in any channel (all of them when the sizes differ).
fn changed_pixels(a: &Rgb8Image, b: &Rgb8Image) -> u64 {
    match a.diff(b) {
        Ok(d) => d.pixels - d.histogram[0],
        Err(_) => u64::from(a.width() * a.height()).max(u64::from(b.width() * b.height())),
    }
}

/// `(absolute, relative)` tolerance of check `name` ([`BASELINE_TOLERANCES`]; none for
/// the others).
fn tolerance(name: &str) -> (f64, f64) {
    BASELINE_TOLERANCES
        .iter()
        .find(|t| t.0 == name)
        .map_or((0.0, 0.0), |t| (t.1, t.2))
}

/// Whether a fresh run of a case measured what `stored` holds, to within the tolerances
/// either way: same image size, same checks, every value no more than its tolerance
/// better or worse.
fn measures_as_stored(stored: &BaselineCase, fresh: &BaselineCase) -> bool {
    let same_value = |a: &BaselineValue, b: &BaselineValue| {
        a.name == b.name
            && match (a.value, b.value) {
                (Some(v), Some(bv)) => {
                    let (abs, rel) = tolerance(&a.name);
                    (v - bv).abs() <= abs + rel * bv.abs()
                }
                (None, None) => true,
                _ => false,
            }
    };
    (stored.width, stored.height) == (fresh.width, fresh.height)
        && stored.checks.len() == fresh.checks.len()
        && fresh
            .checks
            .iter()
            .zip(&stored.checks)
            .all(|(a, b)| same_value(a, b))
}

/// Writes `report`'s cases as the baseline in `stored`'s folder (read by [`read`] before
/// the run, with `updating`), reading the images of the run from `run_dir/NAME/`; peers
/// not run live keep their stored images, and cases the run did not cover keep their
/// entries.
///
/// A case whose texfrac render is the stored one pixel for pixel and whose values all
/// measure as stored (within [`BASELINE_TOLERANCES`], better or worse) keeps its stored
/// values and images: the peers round differently on other processors (Mitsuba's
/// renders on an AMD EPYC differ in their last bits from another machine's), and a
/// baseline written again with nothing changed must stay the same bytes
/// wherever it is written. To write such a case afresh, remove its folder first.
pub fn write(stored: &Baseline, run_dir: &Path, report: &Report) -> Result<(), Error> {
    let dir = stored.dir.as_path();
    let mut cases = Vec::new();
    for c in &report.cases {
        let (from, to) = (run_dir.join(&c.name), dir.join(&c.name));
        let fresh = BaselineCase {
            name: c.name.clone(),
            width: c.width,
            height: c.height,
            checks: c
                .checks
                .iter()
                .map(|k| BaselineValue {
                    name: k.name.into(),
                    value: stored_value(k),
                })
                .collect(),
            inputs: c.inputs.clone(),
        };
        let kept = stored
            .file
            .as_ref()
            .and_then(|f| f.cases.iter().find(|s| s.name == c.name));
        if let Some(s) = kept
            && measures_as_stored(s, &fresh)
            && same_render(&from.join("texfrac-linear.png"), &to.join("texfrac.png"))
        {
            // The measures and images stay, the hashes are the files' now.
            cases.push(BaselineCase {
                inputs: fresh.inputs,
                ..s.clone()
            });
            continue;
        }
        std::fs::create_dir_all(&to).map_err(io)?;
        let copy_png = |src: &str, dst: &str| -> Result<(), Error> {
            write_png(
                &Rgb8Image::load_png(&from.join(src)).map_err(io)?,
                &to.join(dst),
            )
        };
        copy_png("texfrac-linear.png", "texfrac.png")?;
        if c.povray_source == Some(crate::PeerSource::Live) {
            copy_png("povray-linear.png", "povray.png")?;
        }
        if c.mitsuba_source == Some(crate::PeerSource::Live) {
            for f in ["mitsuba-aov.exr", "mitsuba-diffuse.exr"] {
                let (w, h, ch) = read_exr_channels(&from.join(f)).map_err(io)?;
                let planes: Vec<(&str, &[f32])> =
                    ch.iter().map(|(k, v)| (k.as_str(), v.as_slice())).collect();
                write_exr_channels(&to.join(f), w, h, &planes).map_err(io)?;
            }
        }
        cases.push(fresh);
    }
    // Cases the run did not cover keep their entries (and folders), so that one scene's
    // entry can be written again alone.
    let mut merged: Vec<BaselineCase> =
        stored.file.as_ref().map_or(Vec::new(), |f| f.cases.clone());
    for c in cases {
        match merged.iter().position(|old| old.name == c.name) {
            Some(k) => merged[k] = c,
            None => merged.push(c),
        }
    }
    let file = BaselineFile {
        format: BASELINE_FORMAT,
        cases: merged,
    };
    let json = serde_json::to_string_pretty(&file).map_err(io)? + "\n";
    write_text(&dir.join("baseline.json"), &json)
}
