//! The driver: choose the scenes, export, render with each renderer, compare, judge,
//! hold against a baseline.

use std::path::{Path, PathBuf};

use serde::Serialize;
use texfrac_export::{ExportError, Refusal};
use texfrac_framebuffer::{ExrChannels, PngEncoding, Rgb8Image};
use texfrac_render::{Control, Progress, Step};
use texfrac_scene::{FIGURES, Scene, SceneError};

use texfrac_report::Percentiles;

use crate::baseline::{self, BaselineComparison, Fresh, InputHash, Stored};
use crate::compare::{DiffuseStats, ImageStats, silhouettes, to_srgb};
use crate::limits::{Check, Limit, figure_limits, judge, scene_limits, threshold};
use crate::mitsuba::{MitsubaRun, compare_mitsuba, render_mitsuba};
use crate::peers::{find_mitsuba, povray_version, write_driver};
use crate::povray::{PixelConvention, compare_povray, povray_pixel_centres, render_povray};

/// Why a run could not finish (a failed comparison is not an error: see
/// [`Report::passed`]).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An external renderer is missing or of the wrong version.
    #[error("{0}")]
    Missing(String),
    /// An external renderer failed.
    #[error("{renderer} failed on {figure}: {reason}")]
    Renderer {
        /// Which renderer.
        renderer: &'static str,
        /// Which scene.
        figure: String,
        /// What it printed.
        reason: String,
    },
    /// Files could not be written or read.
    #[error("{0}")]
    Io(String),
    /// A built-in figure did not build or render, or the options are wrong.
    #[error("{0}")]
    Figure(String),
    /// A scene file is bad.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The baseline is missing a scene or is unreadable.
    #[error("{0}")]
    Baseline(String),
}

pub(crate) fn io(e: impl std::fmt::Display) -> Error {
    Error::Io(e.to_string())
}

/// An exporter's result for scene `name`, its refusals (the scene is then not compared
/// with that peer) set apart from its errors.
pub(crate) fn refusals_apart<T>(
    exported: Result<T, ExportError>,
    name: &str,
) -> Result<Result<T, Vec<Refusal>>, Error> {
    match exported {
        Ok(e) => Ok(Ok(e)),
        Err(ExportError::Unsupported(refusals)) => Ok(Err(refusals)),
        Err(e) => Err(Error::Figure(format!("{name}: {e}"))),
    }
}

/// What to verify: a built-in figure or a scene file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Subject {
    /// A built-in figure, by name.
    Figure(String),
    /// A scene file.
    File(PathBuf),
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// Pixels on the longer side of every image (the aspect ratio kept); `None`: 512 for
    /// the figures and each scene file's own `[render]` size.
    pub size: Option<u32>,
    /// Compare against POV-Ray, rendered now.
    pub povray: bool,
    /// Compare against Mitsuba, rendered now.
    pub mitsuba: bool,
    /// The Python with Mitsuba; `None`: found as [`crate::peers::find_mitsuba`] says.
    pub python: Option<PathBuf>,
    /// Mitsuba samples per pixel: 1 puts the sample at the pixel centre, as texfrac's
    /// primary ray; more average the pixel (box filter).
    pub mitsuba_spp: u32,
    /// What to verify, in order; empty: every figure.
    pub subjects: Vec<Subject>,
    /// Fail when something is not compared (an exporter refused part of a scene).
    pub strict: bool,
    /// A baseline to hold the run against (see [`crate::baseline`]).
    pub baseline: Option<PathBuf>,
    /// Write the baseline instead of holding the run against it.
    pub update_baseline: bool,
}

impl Options {
    /// Every figure at 512 x 512 (scene files at their own size), both renderers.
    pub fn full() -> Self {
        Self {
            size: None,
            povray: true,
            mitsuba: true,
            python: None,
            mitsuba_spp: 1,
            subjects: Vec::new(),
            strict: false,
            baseline: None,
            update_baseline: false,
        }
    }

    /// [`Options::full`] at 128 pixels on the longer side (the CI regression size).
    pub fn quick() -> Self {
        Self {
            size: Some(128),
            ..Self::full()
        }
    }
}

/// The POV-Ray comparison of one scene.
#[derive(Clone, Debug, Serialize)]
pub struct PovResult {
    /// Image figures.
    pub stats: ImageStats,
    /// POV-Ray's run time, seconds (0 for a stored render).
    pub seconds: f64,
}

/// The Mitsuba comparisons of one scene.
#[derive(Clone, Debug, Serialize)]
pub struct MitsubaResult {
    /// |depth - t| / t.
    pub depth_rel: Percentiles,
    /// |position - p| / t.
    pub position_rel: Percentiles,
    /// Angle between Mitsuba's shading normal and texfrac's unbumped one, degrees.
    pub normal_deg: Percentiles,
    /// Angle between Mitsuba's geometric normal and texfrac's, degrees (reported, not
    /// judged: on tessellations Mitsuba's is the facet's, up to half a facet's angle off).
    pub geo_normal_deg: Percentiles,
    /// |uv - ours| in our (u, v) units (objects with a parameterisation; seams apart).
    pub uv: Percentiles,
    /// Diffuse-only render against [`crate::diffuse_oracle`].
    pub diffuse: DiffuseStats,
    /// Mitsuba's run time for all its renders, seconds (0 for stored renders).
    pub seconds: f64,
}

/// Where a peer's images came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PeerSource {
    /// Rendered in this run.
    Live,
    /// Read from the baseline.
    Baseline,
}

/// Everything measured for one scene.
#[derive(Clone, Debug, Serialize)]
pub struct CaseReport {
    /// Its name: the figure's, or the scene file's stem (made unique in the run).
    pub name: String,
    /// The scene file, for scene files.
    pub source: Option<String>,
    /// The figure's caption, or the file's path.
    pub caption: String,
    /// texfrac's renderer for it.
    pub renderer: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// POV-Ray comparison.
    pub povray: Option<PovResult>,
    /// Where POV-Ray's image came from.
    pub povray_source: Option<PeerSource>,
    /// Mitsuba comparisons.
    pub mitsuba: Option<MitsubaResult>,
    /// Where Mitsuba's images came from.
    pub mitsuba_source: Option<PeerSource>,
    /// The limits applied and the outcome, each with its reason.
    pub checks: Vec<Check>,
    /// What could not be compared, and why (`RENDERER: not compared: ...`).
    pub not_compared: Vec<String>,
    /// The comparison with the baseline, when one was given.
    pub baseline: Option<BaselineComparison>,
    /// The hashes of the scene file and of the files it reads (none for figures).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<InputHash>,
}

impl CaseReport {
    /// Whether every check held and nothing got worse than the baseline.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
            && self
                .baseline
                .as_ref()
                .is_none_or(|b| b.regressions.is_empty())
    }
}

/// A whole run.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Pixels on the longer side, when the run fixed it.
    pub size: Option<u32>,
    /// `povray --version`'s first line.
    pub povray_version: Option<String>,
    /// Mitsuba's version.
    pub mitsuba_version: Option<String>,
    /// POV-Ray's pixel convention, found empirically (see [`povray_pixel_centres`]).
    pub povray_pixels: Option<PixelConvention>,
    /// Per scene.
    pub cases: Vec<CaseReport>,
    /// Every failed check, baseline regression (and with `strict`, everything not
    /// compared), as text.
    pub failures: Vec<String>,
}

impl Report {
    /// Whether every check held.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

/// One scene to verify.
struct Case {
    name: String,
    source: Option<String>,
    caption: String,
    scene: Scene,
    limits: Vec<Limit>,
    inputs: Vec<InputHash>,
}

/// Built-in figure `name` at `size` x `size`, `spp` samples a pixel, its own renderer,
/// textures and bumps read by their point lookups ([`Scene::point_sampled`]): neither peer
/// filters textures, so point samples are what compares.
pub fn figure_scene(name: &str, size: u32, spp: u32) -> Result<Scene, Error> {
    let f = texfrac_scene::figure(name)
        .ok_or_else(|| Error::Figure(format!("no built-in figure named {name}")))?;
    let mut scene = f
        .scene()
        .map_err(|e| Error::Figure(format!("built-in figure {name}: {e}")))?;
    scene
        .override_settings(Some(size), Some(size), Some(spp))
        .map_err(|e| Error::Figure(e.to_string()))?;
    Ok(scene.point_sampled())
}

/// The scene files named by `paths`: files as given, folders' `*.toml` files (not
/// recursively) in name order.
pub fn scene_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, Error> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| Error::Io(format!("{}: {e}", p.display())))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && f.extension().is_some_and(|x| x == "toml"))
                .collect();
            if found.is_empty() {
                return Err(Error::Figure(format!(
                    "{}: a folder without scene files (*.toml)",
                    p.display()
                )));
            }
            found.sort();
            out.extend(found);
        } else if p.is_file() {
            out.push(p.clone());
        } else {
            return Err(Error::Figure(format!(
                "{}: no such scene file or folder",
                p.display()
            )));
        }
    }
    Ok(out)
}

/// Image size with `longer` pixels on the longer side of `(w, h)`, aspect kept.
fn scaled(w: u32, h: u32, longer: u32) -> (u32, u32) {
    let m = f64::from(w.max(h));
    let side = |s: u32| ((f64::from(s) * f64::from(longer) / m).round() as u32).max(1);
    (side(w), side(h))
}

/// The cases of `o`, with unique names, at one sample a pixel.
fn cases(o: &Options) -> Result<Vec<Case>, Error> {
    let subjects: Vec<Subject> = if o.subjects.is_empty() {
        FIGURES
            .iter()
            .map(|f| Subject::Figure(f.name.into()))
            .collect()
    } else {
        o.subjects.clone()
    };
    let mut out: Vec<Case> = Vec::new();
    for s in subjects {
        let mut case = match s {
            Subject::Figure(name) => {
                let size = o.size.unwrap_or(512);
                let t = threshold(&name)
                    .ok_or_else(|| Error::Figure(format!("{name}: no thresholds in THRESHOLDS")))?;
                let f = texfrac_scene::figure(&name).expect("threshold names are figures");
                Case {
                    caption: f.caption.into(),
                    scene: figure_scene(&name, size, 1)?,
                    limits: figure_limits(t, size),
                    source: None,
                    name,
                    inputs: Vec::new(),
                }
            }
            Subject::File(path) => {
                let mut scene = texfrac_scene::load_scene(&path)?;
                let (w, h) = (scene.settings.width, scene.settings.height);
                let (w, h) = o.size.map_or((w, h), |n| scaled(w, h, n));
                scene
                    .override_settings(Some(w), Some(h), Some(1))
                    .map_err(|e| Error::Figure(format!("{}: {e}", path.display())))?;
                let stem = path
                    .file_stem()
                    .map_or("scene".into(), |s| s.to_string_lossy());
                Case {
                    name: stem.into_owned(),
                    source: Some(path.display().to_string()),
                    caption: path.display().to_string(),
                    limits: scene_limits(&scene),
                    inputs: baseline::input_hashes(&path, &scene.inputs)?,
                    scene: scene.point_sampled(),
                }
            }
        };
        let base = case.name.clone();
        let mut k = 2;
        while out.iter().any(|c| c.name == case.name) {
            case.name = format!("{base}-{k}");
            k += 1;
        }
        out.push(case);
    }
    Ok(out)
}

pub(crate) fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    texfrac_framebuffer::write_bytes_atomically(path, text.as_bytes()).map_err(io)
}

pub(crate) fn write_png(img: &Rgb8Image, path: &Path) -> Result<(), Error> {
    img.write_png(path).map_err(io)
}

/// The peers as this run finds them.
struct Peers {
    povray_version: Option<String>,
    mitsuba: Option<MitsubaRun>,
    mitsuba_version: Option<String>,
}

/// Finds the peers `o` asks for (failing before anything is written when one is missing
/// or of the wrong version), then creates `dir` and writes the Mitsuba driver there.
fn find_peers(o: &Options, dir: &Path) -> Result<Peers, Error> {
    let povray_version = o.povray.then(povray_version).transpose()?;
    let found = o
        .mitsuba
        .then(|| find_mitsuba(o.python.as_deref()))
        .transpose()?;
    std::fs::create_dir_all(dir).map_err(|e| Error::Io(format!("{}: {e}", dir.display())))?;
    let (mitsuba, mitsuba_version) = match found {
        Some(found) => {
            let run = MitsubaRun {
                python: found.python,
                driver: write_driver(dir)?,
                spp: o.mitsuba_spp,
            };
            (Some(run), Some(format!("Mitsuba {}", found.version)))
        }
        None => (None, None),
    };
    Ok(Peers {
        povray_version,
        mitsuba,
        mitsuba_version,
    })
}

/// Runs the comparisons named in `o` for every case, writing images into `dir/NAME/`
/// and `dir/report.json`, `dir/report.html`; `progress` hears each step.
pub fn run(o: &Options, dir: &Path, progress: Progress<'_>) -> Result<Report, Error> {
    if let Some(s) = o.size.filter(|s| !(16..=2048).contains(s)) {
        return Err(Error::Figure(format!(
            "size: must be between 16 and 2048, got {s}"
        )));
    }
    let cases = cases(o)?;
    let peers = find_peers(o, dir)?;
    let stored = match &o.baseline {
        Some(b) => Some(baseline::read(b, o.update_baseline)?),
        None => None,
    };
    let per_case = 1 + u64::from(o.povray) + u64::from(o.mitsuba);
    let total = u64::from(o.povray) + cases.len() as u64 * per_case;
    let done = std::cell::Cell::new(0u64);
    let step = |what: &str| {
        progress(Step {
            done: done.get(),
            total,
            what,
        });
        done.set(done.get() + 1);
    };
    let mut failures = Vec::new();
    let povray_pixels = if o.povray {
        step("POV-Ray's pixel convention (a symmetric scene)");
        let c = povray_pixel_centres(&dir.join("conventions"))?;
        if !c.centres || c.differ_from_texfrac > 0 {
            failures.push(format!(
                "POV-Ray's image of a symmetric scene: {} / {} pixels differ from their mirror \
                 images, {} from texfrac's (texfrac's rays go through pixel centres)",
                c.asymmetric_x, c.asymmetric_y, c.differ_from_texfrac
            ));
        }
        Some(c)
    } else {
        None
    };
    let stored_cases = match &stored {
        Some(b) => cases
            .iter()
            .map(|c| stored_at_size(b, c).map(Some))
            .collect::<Result<Vec<_>, _>>()?,
        None => vec![None; cases.len()],
    };
    let mut reports = Vec::new();
    for (case, stored_case) in cases.iter().zip(&stored_cases) {
        let refresh = refresh_command(o, case);
        let r = verify_case(case, &peers, stored_case.as_ref(), &refresh, dir, &step)?;
        for c in r.checks.iter().filter(|c| !c.passed) {
            failures.push(format!(
                "{}: {} = {:.4e}, limit {} {:.4e} ({})",
                r.name,
                c.name,
                c.value,
                if c.at_least { ">=" } else { "<=" },
                c.limit,
                c.what
            ));
        }
        if let Some(b) = &r.baseline {
            failures.extend(b.regressions.iter().map(|g| format!("{}: {g}", r.name)));
        }
        if o.strict {
            failures.extend(
                r.not_compared
                    .iter()
                    .map(|n| format!("{}: {n} (--strict)", r.name)),
            );
        }
        reports.push(r);
    }
    let report = Report {
        size: o.size,
        povray_version: peers.povray_version,
        mitsuba_version: peers.mitsuba_version,
        povray_pixels,
        cases: reports,
        failures,
    };
    if let (Some(b), true) = (&stored, o.update_baseline) {
        baseline::write(b, dir, &report)?;
    }
    let json = serde_json::to_string_pretty(&report).map_err(io)?;
    write_text(&dir.join("report.json"), &json)?;
    write_text(&dir.join("report.html"), &crate::report::to_html(&report))?;
    Ok(report)
}

/// What `baseline` holds for `case`, which must be of the size the case renders at.
fn stored_at_size(baseline: &baseline::Baseline, case: &Case) -> Result<Stored, Error> {
    let stored = baseline.case(&case.name)?;
    let (w, h) = (case.scene.settings.width, case.scene.settings.height);
    if let Some(c) = &stored.checks
        && (c.width, c.height) != (w, h)
    {
        return Err(Error::Baseline(format!(
            "{}: `{}` is stored at {} x {}, this run renders it at {w} x {h}: verify at the \
             baseline's size (--size {}) or write the baseline again with --update-baseline",
            baseline.path().display(),
            case.name,
            c.width,
            c.height,
            c.width.max(c.height)
        )));
    }
    Ok(stored)
}

/// The command line that writes `case`'s baseline again with `o`'s peers and size.
fn refresh_command(o: &Options, case: &Case) -> String {
    let mut cmd = String::from("texfrac verify");
    match &case.source {
        Some(file) => cmd += &format!(" {file}"),
        None => cmd += &format!(" --figure {}", case.name),
    }
    for (on, flag) in [(o.povray, " --povray"), (o.mitsuba, " --mitsuba")] {
        if on {
            cmd += flag;
        }
    }
    if let Some(size) = o.size {
        cmd += &format!(" --size {size}");
    }
    if let Some(b) = &o.baseline {
        cmd += &format!(" --baseline {} --update-baseline", b.display());
    }
    cmd
}

/// Renders, compares and judges one case into `dir/NAME/`.
fn verify_case(
    case: &Case,
    peers: &Peers,
    stored: Option<&Stored>,
    refresh: &str,
    dir: &Path,
    step: &dyn Fn(&str),
) -> Result<CaseReport, Error> {
    let (name, scene) = (&case.name, &case.scene);
    let case_dir = dir.join(name);
    std::fs::create_dir_all(&case_dir).map_err(io)?;
    step(&format!("{name}: texfrac"));
    let (fb, _) = texfrac_render::render(scene, &Control::new())
        .map_err(|e| Error::Figure(format!("{name}: {e}")))?;
    let ours = fb.to_rgb8(PngEncoding::Linear);
    write_png(&ours, &case_dir.join("texfrac-linear.png"))?;
    write_png(&to_srgb(&ours), &case_dir.join("texfrac.png"))?;
    let mask = silhouettes(&fb);
    let mut not_compared = Vec::new();

    let pov_image = if peers.povray_version.is_some() {
        step(&format!("{name}: POV-Ray"));
        match render_povray(scene, name, &case_dir)? {
            Ok((img, s)) => Some((img, s, PeerSource::Live)),
            Err(refusals) => {
                not_compared.extend(
                    refusals
                        .iter()
                        .map(|r| format!("POV-Ray: not compared: {r}")),
                );
                None
            }
        }
    } else {
        stored
            .and_then(|s| s.povray.clone())
            .map(|img| (img, 0.0, PeerSource::Baseline))
    };
    let povray = match &pov_image {
        Some((theirs, seconds, _)) => {
            let mut r = compare_povray(&ours, theirs, &mask, Some(&case_dir))?;
            r.seconds = *seconds;
            Some(r)
        }
        None => None,
    };

    let mitsuba_images: Option<(ExrChannels, ExrChannels, f64, PeerSource)> = match &peers.mitsuba {
        Some(m) => {
            step(&format!("{name}: Mitsuba"));
            match render_mitsuba(m, scene, name, &case_dir)? {
                Ok((aov, diffuse, s)) => Some((aov, diffuse, s, PeerSource::Live)),
                Err(refusals) => {
                    not_compared.extend(
                        refusals
                            .iter()
                            .map(|r| format!("Mitsuba: not compared: {r}")),
                    );
                    None
                }
            }
        }
        None => stored
            .and_then(|s| s.mitsuba.clone())
            .map(|(a, d)| (a, d, 0.0, PeerSource::Baseline)),
    };
    let mitsuba = match &mitsuba_images {
        Some((aov, diffuse, seconds, _)) => {
            let mut r = compare_mitsuba(scene, name, &fb, &mask, aov, diffuse, Some(&case_dir))?;
            r.seconds = *seconds;
            Some(r)
        }
        None => None,
    };
    let checks = judge(&case.limits, povray.as_ref(), mitsuba.as_ref());
    let fresh = Fresh {
        render: &ours,
        inputs: &case.inputs,
        refresh,
    };
    let baseline = stored
        .filter(|s| s.checks.is_some())
        .map(|s| baseline::compare(s, &checks, &fresh));
    Ok(CaseReport {
        name: name.clone(),
        source: case.source.clone(),
        caption: case.caption.clone(),
        renderer: format!("{:?}", scene.settings.renderer).to_lowercase(),
        width: scene.settings.width,
        height: scene.settings.height,
        povray_source: pov_image.as_ref().map(|p| p.2),
        povray,
        mitsuba_source: mitsuba_images.as_ref().map(|m| m.3),
        mitsuba,
        checks,
        not_compared,
        baseline,
        inputs: case.inputs.clone(),
    })
}
