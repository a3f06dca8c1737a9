//! The driver: export, render with each renderer, compare, judge.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use serde::Serialize;
use texfrac_export::{MitsubaMode, MitsubaOptions, to_mitsuba, to_povray};
use texfrac_framebuffer::{PngEncoding, Rgb8Image};
use texfrac_geometry::Hit;
use texfrac_render::{Control, Progress, SceneWorld, Step};
use texfrac_scene::{FIGURES, Scene, ShapeSpec};
use texfrac_shading::{Light, Material, World, phong};

use texfrac_report::Percentiles;

use crate::compare::{
    DiffuseStats, ImageStats, compare_diffuse, compare_images, diff_view, silhouettes, to_srgb,
    view,
};

/// Why a run could not finish (a failed comparison is not an error: see
/// [`Report::passed`]).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An external renderer is missing.
    #[error("{0}")]
    Missing(String),
    /// An external renderer failed.
    #[error("{renderer} failed on {figure}: {reason}")]
    Renderer {
        /// Which renderer.
        renderer: &'static str,
        /// Which figure.
        figure: String,
        /// What it printed.
        reason: String,
    },
    /// Files could not be written or read.
    #[error("{0}")]
    Io(String),
    /// A built-in figure did not build or render.
    #[error("{0}")]
    Figure(String),
}

fn io(e: impl std::fmt::Display) -> Error {
    Error::Io(e.to_string())
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// Image width and height.
    pub size: u32,
    /// Compare against POV-Ray.
    pub povray: bool,
    /// Compare against Mitsuba.
    pub mitsuba: bool,
    /// The Python with Mitsuba (the project venv's).
    pub python: PathBuf,
    /// The Mitsuba driver script.
    pub script: PathBuf,
    /// Mitsuba samples per pixel: 1 puts the sample at the pixel centre, as texfrac's
    /// primary ray; more average the pixel (box filter).
    pub mitsuba_spp: u32,
    /// Only these figures (all when empty).
    pub only: Vec<String>,
}

impl Options {
    /// 512 x 512, both renderers, the project's venv and driver (paths relative to the
    /// repository root).
    pub fn full() -> Self {
        Self {
            size: 512,
            povray: true,
            mitsuba: true,
            python: PathBuf::from(".venv/bin/python"),
            script: PathBuf::from("tools/mitsuba-render.py"),
            mitsuba_spp: 1,
            only: Vec::new(),
        }
    }

    /// [`Options::full`] at 128 x 128 (the CI regression size).
    pub fn quick() -> Self {
        Self {
            size: 128,
            ..Self::full()
        }
    }
}

/// POV-Ray limits at one image size.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PovLimits {
    /// Least PSNR away from silhouettes, dB.
    pub psnr_db: f64,
    /// Largest fraction of pixels more than 8 codes apart, away from silhouettes.
    pub over: f64,
    /// Largest mean FLIP.
    pub flip: f64,
}

/// The limits one figure must meet, each with its reason (see [`THRESHOLDS`]).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Threshold {
    /// Figure name.
    pub figure: &'static str,
    /// POV-Ray limits at 128 x 128 (any size up to 256).
    pub pov_quick: PovLimits,
    /// POV-Ray limits at 512 x 512 (any size over 256).
    pub pov_full: PovLimits,
    /// Why these POV-Ray limits.
    pub pov_why: &'static str,
    /// Largest 99th percentile of Mitsuba's depth error relative to the depth.
    pub depth_p99: f64,
    /// Largest 99th percentile of the angle between Mitsuba's shading normal and texfrac's
    /// unbumped one, degrees.
    pub normal_p99_deg: f64,
    /// Largest fraction of pixels more than 3% of the peak from Mitsuba's diffuse render
    /// (bump-model pixels apart).
    pub diffuse_over: f64,
    /// Why these Mitsuba limits.
    pub mitsuba_why: &'static str,
}

impl Threshold {
    /// The POV-Ray limits for images of `size` x `size`.
    pub fn pov(&self, size: u32) -> PovLimits {
        if size <= 256 {
            self.pov_quick
        } else {
            self.pov_full
        }
    }
}

const fn pov(psnr_db: f64, over: f64, flip: f64) -> PovLimits {
    PovLimits {
        psnr_db,
        over,
        flip,
    }
}

/// Tessellation of the Mitsuba export (128 x 128 per part) bounds what Mitsuba can agree
/// on for anything but spheres, planes and meshes.
const TESSELLATED: &str = "Mitsuba sees the bodies and patches as 128 x 128 \
    tessellations: a chord of pi/128 leaves about 3e-4 of the radius between chord and \
    arc (measured depth p99 3e-5 to 7e-5 of the depth) and interpolated normals within \
    0.04 degrees (p99); the diffuse renders agree but for shadow-edge pixels";

/// Every figure's limits, for 128 x 128 (CI) and 512 x 512 (`texfrac verify`). Each
/// leaves the value measured on this project's machines (in README and beside each reason)
/// a margin that rounding and platform differences cannot use up, and sits where a
/// convention error (a mirrored axis, a half-pixel shift, a wrong fall-off, dents for
/// bumps) fails by far: a half-pixel camera shift alone costs the quadrics 60 dB.
pub const THRESHOLDS: &[Threshold] = &[
    Threshold {
        figure: "quadrics",
        pov_quick: pov(60.0, 0.0005, 0.002),
        pov_full: pov(60.0, 0.0005, 0.002),
        pov_why: "the same Phong model, lights and camera: only rounding differs (identical \
                  at 128, 104 dB at 512 with at most 1 code)",
        depth_p99: 2e-4,
        normal_p99_deg: 0.2,
        diffuse_over: 0.005,
        mitsuba_why: TESSELLATED,
    },
    Threshold {
        figure: "texture-cylinder",
        pov_quick: pov(60.0, 0.0005, 0.002),
        pov_full: pov(60.0, 0.0005, 0.002),
        pov_why: "the grid texture as a function pigment over the same (theta, h): identical \
                  pixels at both sizes",
        depth_p99: 2e-4,
        normal_p99_deg: 0.2,
        diffuse_over: 0.005,
        mitsuba_why: TESSELLATED,
    },
    Threshold {
        figure: "bump-sphere",
        pov_quick: pov(34.0, 0.015, 0.025),
        pov_full: pov(33.0, 0.02, 0.02),
        pov_why: "a model difference, not a bug: POV-Ray perturbs by the gradient of the \
                  pattern in space (Amount 7.5 makes it Blinn's first order), texfrac by \
                  Blinn's formula, and texfrac shades with the geometric normal where the \
                  perturbed one faces away; they part on the limb (measured 37.8 / 36.5 dB, \
                  0.99% / 1.31% of pixels over 8 codes at 128 / 512)",
        depth_p99: 1e-5,
        normal_p99_deg: 0.05,
        diffuse_over: 0.005,
        mitsuba_why: "Mitsuba's analytic sphere; its bumpmap is Blinn's formula over a \
                      2048 x 1024 bitmap of F, the oracle for texfrac's bump normals (0.06% / \
                      0.08% of pixels over 3%); pixels where Mitsuba's bumpmap attenuates \
                      grazing light or the perturbed normal faces away are counted apart",
    },
    Threshold {
        figure: "bezier",
        pov_quick: pov(35.0, 0.003, 0.012),
        pov_full: pov(42.0, 0.001, 0.005),
        pov_why: "texfrac's visible-priority renderer shades sub-pixel pieces of the patches \
                  and POV-Ray ray-traces bicubic_patch tessellated 32 x 32: isolated \
                  shadow-edge pixels differ, fewer as pixels shrink (38.3 / 45.6 dB at 128 / \
                  512; ray-traced by texfrac 65 dB at 512)",
        depth_p99: 2e-4,
        normal_p99_deg: 0.2,
        diffuse_over: 0.005,
        mitsuba_why: TESSELLATED,
    },
    Threshold {
        figure: "terrain",
        pov_quick: pov(33.0, 0.025, 0.022),
        pov_full: pov(38.0, 0.008, 0.01),
        pov_why: "the same triangles and vertex normals, but texfrac's visible-priority \
                  renderer shades the terrain's sub-pixel triangles at their own sample \
                  points where POV-Ray shades the pixel-centre hit: a rough surface's pixels \
                  scatter (36.8 / 41.2 dB at 128 / 512; the ray-traced figure is 50.6 dB)",
        depth_p99: 1e-5,
        normal_p99_deg: 0.05,
        diffuse_over: 0.005,
        mitsuba_why: "the same f32 triangles and vertex normals, pixel-centre samples",
    },
    Threshold {
        figure: "terrain-raytrace",
        pov_quick: pov(45.0, 0.001, 0.003),
        pov_full: pov(45.0, 0.001, 0.003),
        pov_why: "the same triangles, vertex normals, lights and shadows: scattered shadow \
                  pixels over smoothed normals (51.4 / 50.6 dB at 128 / 512)",
        depth_p99: 1e-5,
        normal_p99_deg: 0.05,
        diffuse_over: 0.005,
        mitsuba_why: "the same f32 triangles and vertex normals, pixel-centre samples",
    },
    Threshold {
        figure: "textured",
        pov_quick: pov(39.0, 0.03, 0.016),
        pov_full: pov(39.0, 0.03, 0.016),
        pov_why: "image texture, checker and plain caps agree exactly; the bump tables \
                  differ by model: POV-Ray differentiates the interpolated heights, texfrac \
                  takes central differences one texel wide (42.0 / 41.7 dB at 128 / 512, all \
                  of it on the bumped surfaces; with texfrac switched to the interpolant's \
                  derivative, as an experiment, 47.8 dB)",
        depth_p99: 2e-4,
        normal_p99_deg: 0.2,
        diffuse_over: 0.08,
        mitsuba_why: "tessellated cone; the bump tables resampled on (u, v) for bumpmap: \
                      Mitsuba differentiates the interpolated heights, texfrac takes central \
                      differences a texel wide (5.3% / 5.7% of pixels over 3% at 128 / 512; \
                      2.2% with texfrac switched to the interpolant's derivative)",
    },
];

/// The limits for figure `name`.
pub fn threshold(name: &str) -> Option<&'static Threshold> {
    THRESHOLDS.iter().find(|t| t.figure == name)
}

/// One judged figure: `value` against `limit`.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// What was measured.
    pub what: String,
    /// Measured value.
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// `true` when a larger value is better (PSNR), `false` for errors.
    pub at_least: bool,
    /// Whether it held.
    pub passed: bool,
}

impl Check {
    fn new(what: &str, value: f64, limit: f64, at_least: bool) -> Self {
        let passed = if at_least {
            value >= limit
        } else {
            value <= limit
        };
        Self {
            what: what.into(),
            value,
            limit,
            at_least,
            passed,
        }
    }
}

/// The POV-Ray comparison of one figure.
#[derive(Clone, Debug, Serialize)]
pub struct PovResult {
    /// Image figures.
    pub stats: ImageStats,
    /// POV-Ray's run time, seconds.
    pub seconds: f64,
}

/// The Mitsuba comparisons of one figure.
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
    /// Diffuse-only render against [`diffuse_oracle`].
    pub diffuse: DiffuseStats,
    /// Mitsuba's run time for both renders, seconds.
    pub seconds: f64,
}

/// Everything measured for one figure.
#[derive(Clone, Debug, Serialize)]
pub struct FigureReport {
    /// Figure name.
    pub name: String,
    /// Its caption.
    pub caption: String,
    /// texfrac's renderer for it.
    pub renderer: String,
    /// POV-Ray comparison.
    pub povray: Option<PovResult>,
    /// Mitsuba comparisons.
    pub mitsuba: Option<MitsubaResult>,
    /// The limits applied and the outcome.
    pub checks: Vec<Check>,
    /// The reasons for the limits.
    pub threshold: Threshold,
}

/// A whole run.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Image size.
    pub size: u32,
    /// `povray --version`'s first line.
    pub povray_version: Option<String>,
    /// Mitsuba's version.
    pub mitsuba_version: Option<String>,
    /// POV-Ray's pixel convention, found empirically (see [`povray_pixel_centres`]).
    pub povray_pixels: Option<PixelConvention>,
    /// Per figure.
    pub figures: Vec<FigureReport>,
    /// Every failed check, as text.
    pub failures: Vec<String>,
}

/// What a symmetric scene says about POV-Ray's primary rays.
#[derive(Clone, Debug, Serialize)]
pub struct PixelConvention {
    /// Whether its image of a scene symmetric about the view axis, at an even size, is
    /// mirror-symmetric in every pixel (rays through pixel centres, as texfrac's) rather
    /// than one pixel off (rays through corners).
    pub centres: bool,
    /// Pixels (of all) differing from their left-right mirror image.
    pub asymmetric_x: u32,
    /// Pixels differing from their top-bottom mirror image.
    pub asymmetric_y: u32,
    /// Pixels differing from texfrac's render of the same scene by more than one code.
    pub differ_from_texfrac: u32,
}

/// A sphere on the view axis lit from the eye, 64 x 64: symmetric about both image axes.
const SYMMETRIC: &str = "[camera]\neye = [0.0, 0.0, 6.0]\nlook_at = [0.0, 0.0, 0.0]\n\
    fov_deg = 30.0\n[render]\nwidth = 64\nheight = 64\n[[light]]\ntype = \"point\"\n\
    position = [0.0, 0.0, 10.0]\nintensity = 1.0\n[material.m]\ncolor = [1.0, 1.0, 1.0]\n\
    ka = 0.1\nkd = 0.8\nks = 0.3\nshininess = 20.0\n[[object]]\nname = \"ball\"\n\
    shape = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"m\"\n";

/// Renders a sphere on the view axis, lit from the eye, at 64 x 64 with POV-Ray through the exporter into `dir` and reports its
/// pixel convention: with rays through pixel centres an even-sized image of it is
/// mirror-symmetric in every pixel; through corners it is one pixel off.
pub fn povray_pixel_centres(dir: &Path) -> Result<PixelConvention, Error> {
    let scene = texfrac_scene::parse_scene(SYMMETRIC, "symmetric.toml")
        .map_err(|e| Error::Figure(e.to_string()))?;
    std::fs::create_dir_all(dir).map_err(io)?;
    let pov = dir.join("symmetric.pov");
    to_povray(&scene, "symmetric")
        .map_err(|e| Error::Figure(e.to_string()))?
        .write(&pov)
        .map_err(io)?;
    let png = dir.join("symmetric-povray.png");
    let out = povray_command(&pov, &png, 64, false).output().map_err(io)?;
    if !out.status.success() || !png.exists() {
        return Err(Error::Renderer {
            renderer: "POV-Ray",
            figure: "symmetric".into(),
            reason: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    let img = Rgb8Image::load_png(&png).map_err(io)?;
    let (w, h) = (img.width(), img.height());
    let (fb, _) = texfrac_render::render(&scene, &Control::new())
        .map_err(|e| Error::Figure(e.to_string()))?;
    let ours = fb.to_rgb8(PngEncoding::Linear);
    let (mut ax, mut ay, mut dt) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let p = img.pixel(x, y);
            ax += u32::from(p != img.pixel(w - 1 - x, y));
            ay += u32::from(p != img.pixel(x, h - 1 - y));
            let q = ours.pixel(x, y);
            dt += u32::from((0..3).any(|c| p[c].abs_diff(q[c]) > 1));
        }
    }
    Ok(PixelConvention {
        centres: ax == 0 && ay == 0,
        asymmetric_x: ax,
        asymmetric_y: ay,
        differ_from_texfrac: dt,
    })
}

impl Report {
    /// Whether every check held.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

fn povray_version() -> Result<String, Error> {
    let out = Command::new("povray")
        .arg("--version")
        .output()
        .map_err(|_| {
            Error::Missing(
                "POV-Ray is not installed: apt-get install povray (Debian's 3.7.0.10), or run \
             tools/test, which installs it"
                    .into(),
            )
        })?;
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    Ok(text
        .lines()
        .find(|l| l.contains("POV-Ray"))
        .unwrap_or("POV-Ray (version unknown)")
        .trim()
        .to_owned())
}

fn mitsuba_version(o: &Options) -> Result<String, Error> {
    let missing = || {
        Error::Missing(format!(
            "Mitsuba is not installed: run tools/setup-python (mitsuba==3.9.1 in .venv); \
             looked for {} and {}",
            o.python.display(),
            o.script.display()
        ))
    };
    if !o.python.exists() || !o.script.exists() {
        return Err(missing());
    }
    let out = Command::new(&o.python)
        .args(["-c", "import mitsuba; print(mitsuba.__version__)"])
        .output()
        .map_err(|_| missing())?;
    if !out.status.success() {
        return Err(missing());
    }
    Ok(format!(
        "Mitsuba {}",
        String::from_utf8_lossy(&out.stdout).trim()
    ))
}

/// texfrac's primary hit (bump applied) through every pixel centre, row-major.
pub fn primary_hits(scene: &Scene) -> Result<Vec<Option<Hit>>, Error> {
    let cam = scene
        .build_camera()
        .map_err(|e| Error::Figure(e.to_string()))?;
    let (w, h) = (scene.settings.width, scene.settings.height);
    let world = SceneWorld::new(scene);
    Ok((0..w * h)
        .into_par_iter()
        .map(|k| world.shading_hit(&cam.primary_ray(k % w, k / w), f64::INFINITY))
        .collect())
}

/// texfrac's diffuse-only image of `scene` in Mitsuba's terms: every surface white
/// Lambertian (`kd = 1`, no ambient or highlight), lights falling off as `1 / r^2`,
/// shading by texfrac's own [`phong`] at its own primary hits (bumps, two-sided normals,
/// shadow rays), so only the fall-off is new.
pub fn diffuse_oracle(scene: &Scene, hits: &[Option<Hit>]) -> Result<Vec<[f32; 3]>, Error> {
    let cam = scene
        .build_camera()
        .map_err(|e| Error::Figure(e.to_string()))?;
    let w = scene.settings.width;
    let world = SceneWorld::new(scene);
    let white = Material {
        color: DVec3::ONE,
        ka: 0.0,
        kd: 1.0,
        ks: 0.0,
        reflect: 0.0,
        transmit: 0.0,
        ..Material::default()
    };
    Ok(hits
        .par_iter()
        .enumerate()
        .map(|(k, hit)| {
            let Some(hit) = hit else {
                return [0.0; 3];
            };
            let k = k as u32;
            let ray = cam.primary_ray(k % w, k / w);
            let lights: Vec<Light> = scene
                .lights
                .iter()
                .map(|l| match *l {
                    Light::Point {
                        position,
                        intensity,
                    } => Light::Point {
                        position,
                        intensity: intensity / (position - hit.p).length_squared(),
                    },
                    d => d,
                })
                .collect();
            let c = phong(
                &white,
                DVec3::ONE,
                hit,
                ray.dir,
                DVec3::ZERO,
                &lights,
                |i, h, l| {
                    !scene.settings.shadows
                        || !match lights[i] {
                            Light::Point { position, .. } => {
                                world.occluded(&h.spawn_ray_to(position), 1.0)
                            }
                            Light::Directional { .. } => {
                                world.occluded(&h.spawn_ray(l), f64::INFINITY)
                            }
                        }
                },
            );
            c.as_vec3().to_array()
        })
        .collect())
}

/// Cosine between the geometric normal and a light below which Mitsuba 3.9.1's `bumpmap`
/// is not Blinn's model. Probed through Mitsuba's own Python API at one pixel of the
/// bump sphere, with the perturbed normal fixed: its diffuse value is Blinn's `n' . l`
/// times 0.983 at a geometric cosine of 0.59, 0.81 at 0.19, 0.58 at 0.095 and 0.047 at
/// 0.005 (and exactly Blinn's with a zero bump map). At 0.6 and above the factor is within
/// 2% of 1, under the 3% the comparison counts.
pub const BUMP_GRAZING_COS: f64 = 0.6;

/// Pixels of bumped surfaces where Mitsuba's bump model is known to part from Blinn's and
/// texfrac's, counted apart in the diffuse comparison: where a light is above the
/// geometric horizon but within [`BUMP_GRAZING_COS`] of it (Mitsuba attenuates there),
/// and where the perturbed normal faces away from the eye (texfrac shades with the
/// geometric normal there, Mitsuba's `bumpmap` gives black).
pub fn bump_model_mask(scene: &Scene, hits: &[Option<Hit>]) -> Result<Vec<bool>, Error> {
    let cam = scene
        .build_camera()
        .map_err(|e| Error::Figure(e.to_string()))?;
    let w = scene.settings.width;
    Ok(hits
        .iter()
        .enumerate()
        .map(|(k, hit)| {
            let Some(hit) = hit else { return false };
            let o = &scene.objects[hit.object_id as usize];
            if scene.materials[o.material].bump.is_none() || hit.ns == hit.ng {
                return false;
            }
            let v = -cam.primary_ray(k as u32 % w, k as u32 / w).dir.normalize();
            let facing = if hit.ng.dot(v) >= 0.0 { 1.0 } else { -1.0 };
            let ng = hit.ng * facing;
            let away = (hit.ns * facing).dot(v) < 0.0;
            let grazing = scene.lights.iter().any(|l| {
                l.toward(hit.p).is_some_and(|(d, _)| {
                    let c = ng.dot(d);
                    c > 0.0 && c < BUMP_GRAZING_COS
                })
            });
            away || grazing
        })
        .collect())
}

fn write_png(img: &Rgb8Image, path: &Path) -> Result<(), Error> {
    img.write_png(path).map_err(io)
}

/// Runs the comparisons named in `o` for every figure, writing images into `dir/FIGURE/`
/// and `dir/report.json`, `dir/report.html`; `progress` hears each step.
pub fn run(o: &Options, dir: &Path, progress: Progress<'_>) -> Result<Report, Error> {
    if !(16..=2048).contains(&o.size) {
        return Err(Error::Figure(format!(
            "size: must be between 16 and 2048, got {}",
            o.size
        )));
    }
    let povray_version = if o.povray {
        Some(povray_version()?)
    } else {
        None
    };
    let mitsuba_version = if o.mitsuba {
        Some(mitsuba_version(o)?)
    } else {
        None
    };
    std::fs::create_dir_all(dir).map_err(|e| Error::Io(format!("{}: {e}", dir.display())))?;
    let mut figures = Vec::new();
    let mut failures = Vec::new();
    let chosen: Vec<_> = FIGURES
        .iter()
        .filter(|f| o.only.is_empty() || o.only.iter().any(|n| n == f.name))
        .collect();
    let per_figure = 1 + u64::from(o.povray) + u64::from(o.mitsuba);
    let total = u64::from(o.povray) + chosen.len() as u64 * per_figure;
    let done = std::cell::Cell::new(0u64);
    let step = |what: &str| {
        progress(Step {
            done: done.get(),
            total,
            what,
        });
        done.set(done.get() + 1);
    };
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
    for f in chosen {
        let t = threshold(f.name)
            .ok_or_else(|| Error::Figure(format!("{}: no thresholds in THRESHOLDS", f.name)))?;
        let fig_dir = dir.join(f.name);
        std::fs::create_dir_all(&fig_dir).map_err(io)?;
        let scene = figure_scene(f.name, o.size, 1)?;
        step(&format!("{}: texfrac", f.name));
        let (fb, _) = texfrac_render::render(&scene, &Control::new())
            .map_err(|e| Error::Figure(format!("{}: {e}", f.name)))?;
        let ours = fb.to_rgb8(PngEncoding::Linear);
        write_png(&ours, &fig_dir.join("texfrac-linear.png"))?;
        write_png(&to_srgb(&ours), &fig_dir.join("texfrac.png"))?;
        let mask = silhouettes(&fb);
        let povray = if o.povray {
            step(&format!("{}: POV-Ray", f.name));
            Some(run_povray(&scene, f.name, &fig_dir, o.size, &ours, &mask)?)
        } else {
            None
        };
        let mitsuba = if o.mitsuba {
            step(&format!("{}: Mitsuba", f.name));
            Some(run_mitsuba(o, &scene, f.name, &fig_dir, &fb, &mask)?)
        } else {
            None
        };
        let checks = judge(t, o.size, povray.as_ref(), mitsuba.as_ref());
        for c in checks.iter().filter(|c| !c.passed) {
            failures.push(format!(
                "{}: {} = {:.4e}, limit {} {:.4e}",
                f.name,
                c.what,
                c.value,
                if c.at_least { ">=" } else { "<=" },
                c.limit
            ));
        }
        figures.push(FigureReport {
            name: f.name.into(),
            caption: f.caption.into(),
            renderer: format!("{:?}", scene.settings.renderer).to_lowercase(),
            povray,
            mitsuba,
            checks,
            threshold: *t,
        });
    }
    let report = Report {
        size: o.size,
        povray_version,
        mitsuba_version,
        povray_pixels,
        figures,
        failures,
    };
    let json = serde_json::to_string_pretty(&report).map_err(io)?;
    write_text(&dir.join("report.json"), &json)?;
    write_text(&dir.join("report.html"), &crate::report::to_html(&report))?;
    Ok(report)
}

/// Built-in figure `name` at `size` x `size`, `spp` samples a pixel, its own renderer.
pub fn figure_scene(name: &str, size: u32, spp: u32) -> Result<Scene, Error> {
    let f = texfrac_scene::figure(name)
        .ok_or_else(|| Error::Figure(format!("no built-in figure named {name}")))?;
    let mut scene = f
        .scene()
        .map_err(|e| Error::Figure(format!("built-in figure {name}: {e}")))?;
    scene
        .override_settings(Some(size), Some(size), Some(spp))
        .map_err(|e| Error::Figure(e.to_string()))?;
    Ok(scene)
}

/// The checks of one figure at `size`: its [`Threshold`] applied to what was measured.
pub fn judge(
    t: &Threshold,
    size: u32,
    povray: Option<&PovResult>,
    mitsuba: Option<&MitsubaResult>,
) -> Vec<Check> {
    let mut checks = Vec::new();
    if let Some(r) = povray {
        let lim = t.pov(size);
        checks.push(Check::new(
            "POV-Ray PSNR away from silhouettes (dB)",
            r.stats.psnr_db.unwrap_or(f64::INFINITY),
            lim.psnr_db,
            true,
        ));
        checks.push(Check::new(
            "POV-Ray fraction of pixels over 8 codes",
            r.stats.over_fraction,
            lim.over,
            false,
        ));
        checks.push(Check::new(
            "POV-Ray FLIP mean",
            r.stats.flip_mean,
            lim.flip,
            false,
        ));
    }
    if let Some(r) = mitsuba {
        checks.push(Check::new(
            "Mitsuba depth relative error p99",
            r.depth_rel.p99,
            t.depth_p99,
            false,
        ));
        checks.push(Check::new(
            "Mitsuba normal angle p99 (degrees)",
            r.normal_deg.p99,
            t.normal_p99_deg,
            false,
        ));
        checks.push(Check::new(
            "Mitsuba diffuse fraction of pixels over 3%",
            r.diffuse.over_fraction,
            t.diffuse_over,
            false,
        ));
    }
    checks
}

fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    texfrac_framebuffer::write_bytes_atomically(path, text.as_bytes()).map_err(io)
}

/// The POV-Ray command line: linear 8-bit PNG, no display, images read from the scene's
/// folder, two threads; without antialiasing, or with `antialias` every pixel
/// supersampled 4 x 4 (`+A0.0 +AM1 +R4`: 16 samples, as texfrac's `--spp 16`). Its
/// statistics (render and trace times) go to stderr.
pub fn povray_command(pov: &Path, png: &Path, size: u32, antialias: bool) -> Command {
    let mut c = Command::new("povray");
    c.arg(format!("+I{}", pov.display()))
        .arg(format!("+O{}", png.display()))
        .arg(format!(
            "+L{}",
            pov.parent().unwrap_or(Path::new(".")).display()
        ))
        .args([
            &format!("+W{size}"),
            &format!("+H{size}"),
            "-D",
            "+FN8",
            "File_Gamma=1.0",
            "+WT2",
        ]);
    if antialias {
        c.args(["+A0.0", "+AM1", "+R4"]);
    } else {
        c.arg("-A");
    }
    c
}

fn run_povray(
    scene: &Scene,
    name: &str,
    dir: &Path,
    size: u32,
    ours: &Rgb8Image,
    mask: &[bool],
) -> Result<PovResult, Error> {
    let export = to_povray(scene, name).map_err(|e| Error::Figure(format!("{name}: {e}")))?;
    let pov = dir.join(format!("{name}.pov"));
    export.write(&pov).map_err(io)?;
    let png = dir.join("povray-linear.png");
    let start = std::time::Instant::now();
    let out = povray_command(&pov, &png, size, false)
        .output()
        .map_err(io)?;
    let seconds = start.elapsed().as_secs_f64();
    if !out.status.success() || !png.exists() {
        return Err(Error::Renderer {
            renderer: "POV-Ray",
            figure: name.into(),
            reason: String::from_utf8_lossy(&out.stderr)
                .lines()
                .rev()
                .take(8)
                .collect::<Vec<_>>()
                .join("\n"),
        });
    }
    let theirs = Rgb8Image::load_png(&png).map_err(io)?;
    if (theirs.width(), theirs.height()) != (ours.width(), ours.height()) {
        return Err(Error::Renderer {
            renderer: "POV-Ray",
            figure: name.into(),
            reason: format!("wrote a {}x{} image", theirs.width(), theirs.height()),
        });
    }
    let mut r = compare_povray(ours, &theirs, mask, Some(dir))?;
    r.seconds = seconds;
    Ok(r)
}

/// texfrac's linear render `ours` against POV-Ray's `theirs` (silhouettes `mask` apart);
/// with `dir`, writes the sRGB view, the difference and the FLIP maps there.
pub fn compare_povray(
    ours: &Rgb8Image,
    theirs: &Rgb8Image,
    mask: &[bool],
    dir: Option<&Path>,
) -> Result<PovResult, Error> {
    if (theirs.width(), theirs.height()) != (ours.width(), ours.height()) {
        return Err(Error::Figure(format!(
            "POV-Ray image is {}x{}, texfrac's {}x{}",
            theirs.width(),
            theirs.height(),
            ours.width(),
            ours.height()
        )));
    }
    let (stats, flip) = compare_images(ours, theirs, mask);
    if let Some(dir) = dir {
        write_png(&to_srgb(theirs), &dir.join("povray.png"))?;
        write_png(&flip, &dir.join("povray-flip.png"))?;
        write_png(
            &ours.diff_image(theirs, 8.0).map_err(io)?,
            &dir.join("povray-diff.png"),
        )?;
    }
    Ok(PovResult {
        stats,
        seconds: 0.0,
    })
}

/// Renders a Mitsuba export with the driver script; returns the EXR's channels.
fn mitsuba_render(
    o: &Options,
    scene: &Scene,
    name: &str,
    dir: &Path,
    mode: MitsubaMode,
) -> Result<std::collections::BTreeMap<String, Vec<f32>>, Error> {
    let opt = MitsubaOptions {
        spp: o.mitsuba_spp,
        mode,
        ..MitsubaOptions::default()
    };
    let tag = match mode {
        MitsubaMode::Aov => "aov",
        MitsubaMode::Diffuse => "diffuse",
    };
    let sub = dir.join(format!("mitsuba-{tag}"));
    std::fs::create_dir_all(&sub).map_err(io)?;
    let xml = sub.join("scene.xml");
    to_mitsuba(scene, &opt).write(&xml).map_err(io)?;
    let exr = dir.join(format!("mitsuba-{tag}.exr"));
    let out = Command::new(&o.python)
        .arg(&o.script)
        .arg(&xml)
        .arg(&exr)
        .output()
        .map_err(io)?;
    if !out.status.success() {
        return Err(Error::Renderer {
            renderer: "Mitsuba",
            figure: name.into(),
            reason: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    let (w, h, ch) = texfrac_framebuffer::read_exr_channels(&exr).map_err(io)?;
    if (w, h) != (scene.settings.width, scene.settings.height) {
        return Err(Error::Renderer {
            renderer: "Mitsuba",
            figure: name.into(),
            reason: format!("wrote a {w}x{h} image"),
        });
    }
    Ok(ch)
}

fn channel<'a>(
    ch: &'a std::collections::BTreeMap<String, Vec<f32>>,
    name: &str,
    fig: &str,
) -> Result<&'a [f32], Error> {
    ch.get(name)
        .map(Vec::as_slice)
        .ok_or_else(|| Error::Renderer {
            renderer: "Mitsuba",
            figure: fig.into(),
            reason: format!("no channel {name} in its output"),
        })
}

/// Mitsuba's `(u, v)` at a hit of object `o` in our `(u, v)`: the analytic sphere's
/// `(phi / 2 pi, theta / pi)` about its turned frame, or our own on tessellations.
fn mitsuba_uv_to_ours(scene: &Scene, o: usize, uv: DVec2) -> Option<DVec2> {
    let obj = &scene.objects[o];
    match &obj.spec {
        ShapeSpec::Sphere { theta, .. } if theta.span() >= TAU - 1e-12 => {
            let t0 = theta.min();
            let th = TAU * uv.x;
            let th = t0 + (th - t0).rem_euclid(TAU);
            let phi = FRAC_PI_2 - PI * uv.y;
            Some(DVec2::new((th - t0) / theta.span(), (phi + FRAC_PI_2) / PI))
        }
        ShapeSpec::Mesh { .. }
        | ShapeSpec::Terrain { .. }
        | ShapeSpec::Plane { size: None, .. } => None,
        _ => Some(uv),
    }
}

fn run_mitsuba(
    o: &Options,
    scene: &Scene,
    name: &str,
    dir: &Path,
    fb: &texfrac_framebuffer::Framebuffer,
    mask: &[bool],
) -> Result<MitsubaResult, Error> {
    let start = std::time::Instant::now();
    let aov = mitsuba_render(o, scene, name, dir, MitsubaMode::Aov)?;
    let diffuse = mitsuba_render(o, scene, name, dir, MitsubaMode::Diffuse)?;
    let seconds = start.elapsed().as_secs_f64();
    let mut r = compare_mitsuba(scene, name, fb, mask, &aov, &diffuse, Some(dir))?;
    r.seconds = seconds;
    Ok(r)
}

/// Mitsuba's AOV and diffuse renders (EXR channels) of `scene` against texfrac's render
/// `fb` (silhouettes `mask` apart); with `dir`, writes the diffuse images there.
pub fn compare_mitsuba(
    scene: &Scene,
    name: &str,
    fb: &texfrac_framebuffer::Framebuffer,
    mask: &[bool],
    aov: &texfrac_framebuffer::ExrChannels,
    diffuse: &texfrac_framebuffer::ExrChannels,
    dir: Option<&Path>,
) -> Result<MitsubaResult, Error> {
    let n = (fb.width() * fb.height()) as usize;
    if let Some((c, v)) = aov.iter().chain(diffuse).find(|(_, v)| v.len() != n) {
        return Err(Error::Figure(format!(
            "{name}: Mitsuba channel {c} has {} values for a {}x{} image",
            v.len(),
            fb.width(),
            fb.height()
        )));
    }
    let hits = primary_hits(scene)?;
    let cam = scene
        .build_camera()
        .map_err(|e| Error::Figure(e.to_string()))?;
    let (w, h) = (fb.width(), fb.height());
    let get = |n: &str| channel(aov, n, name);
    let depth = get("depth")?;
    let (sx, sy, sz) = (get("sn.x")?, get("sn.y")?, get("sn.z")?);
    let (px, py, pz) = (get("p.x")?, get("p.y")?, get("p.z")?);
    let (uu, uv_v) = (get("uv.u")?, get("uv.v")?);
    let (gx, gy, gz) = (get("gn.x")?, get("gn.y")?, get("gn.z")?);
    let (mut dz, mut dp, mut dn, mut dg, mut duv) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..(w * h) as usize {
        let Some(hit) = &hits[k] else { continue };
        if mask[k] || depth[k] <= 0.0 {
            continue;
        }
        let t = hit.t;
        // Mitsuba's depth starts at the near clip plane (near_clip along the view axis).
        let (x, y) = ((k as u32) % w, (k as u32) / w);
        let along = cam.primary_ray(x, y).dir.normalize().dot(cam.forward());
        let tm = f64::from(depth[k]) + texfrac_export::MITSUBA_NEAR_CLIP / along;
        dz.push((tm - t).abs() / t);
        let pm = DVec3::new(f64::from(px[k]), f64::from(py[k]), f64::from(pz[k]));
        dp.push((pm - hit.p).length() / t);
        let bumped = scene.materials[scene.objects[hit.object_id as usize].material]
            .bump
            .is_some();
        let reference = if bumped { hit.ng } else { hit.ns };
        let nm = DVec3::new(f64::from(sx[k]), f64::from(sy[k]), f64::from(sz[k]));
        if nm.length() > 0.5 {
            // |cos|: which way a tessellation's normals face is the winding's business.
            let c = (nm.normalize().dot(reference)).abs().min(1.0);
            dn.push(c.acos().to_degrees());
        }
        let gm = DVec3::new(f64::from(gx[k]), f64::from(gy[k]), f64::from(gz[k]));
        if gm.length() > 0.5 {
            let c = (gm.normalize().dot(hit.ng)).abs().min(1.0);
            dg.push(c.acos().to_degrees());
        }
        // uv where the parameterisation is smooth across the pixel's neighbourhood (no
        // seam or part change next to it).
        let smooth = (y.saturating_sub(1)..=(y + 1).min(h - 1)).all(|yy| {
            (x.saturating_sub(1)..=(x + 1).min(w - 1)).all(|xx| {
                hits[(yy * w + xx) as usize].as_ref().is_some_and(|n| {
                    n.part == hit.part && (n.uv - hit.uv).abs().max_element() < 0.05
                })
            })
        });
        if smooth {
            let m = DVec2::new(f64::from(uu[k]), f64::from(uv_v[k]));
            if let Some(ours) = mitsuba_uv_to_ours(scene, hit.object_id as usize, m) {
                duv.push((ours - hit.uv).abs().max_element());
            }
        }
    }
    let mr = channel(diffuse, "R", name)?;
    let mg = channel(diffuse, "G", name)?;
    let mb = channel(diffuse, "B", name)?;
    let theirs: Vec<[f32; 3]> = (0..mr.len()).map(|k| [mr[k], mg[k], mb[k]]).collect();
    let ours = diffuse_oracle(scene, &hits)?;
    let model = bump_model_mask(scene, &hits)?;
    let stats = compare_diffuse(&ours, &theirs, mask, &model);
    if let Some(dir) = dir {
        let plane = |c: usize| ours.iter().map(|p| p[c]).collect::<Vec<f32>>();
        texfrac_framebuffer::write_exr_channels(
            &dir.join("texfrac-diffuse.exr"),
            w,
            h,
            &[("R", &plane(0)), ("G", &plane(1)), ("B", &plane(2))],
        )
        .map_err(io)?;
        write_png(
            &view(&ours, w, h, stats.peak),
            &dir.join("texfrac-diffuse.png"),
        )?;
        write_png(
            &view(&theirs, w, h, stats.peak),
            &dir.join("mitsuba-diffuse.png"),
        )?;
        write_png(
            &diff_view(&ours, &theirs, w, h, stats.peak, 8.0),
            &dir.join("mitsuba-diffuse-diff.png"),
        )?;
    }
    Ok(MitsubaResult {
        depth_rel: Percentiles::of(&mut dz),
        position_rel: Percentiles::of(&mut dp),
        normal_deg: Percentiles::of(&mut dn),
        geo_normal_deg: Percentiles::of(&mut dg),
        uv: Percentiles::of(&mut duv),
        diffuse: stats,
        seconds: 0.0,
    })
}
