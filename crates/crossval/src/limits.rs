//! The limits a comparison is judged by, each with its reason: per built-in figure
//! ([`THRESHOLDS`]), the defaults for scene files ([`SCENE_DEFAULTS`]) and what a scene's
//! `[verify]` table sets.

use serde::Serialize;
use texfrac_scene::Scene;

use crate::{MitsubaResult, PovResult};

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
                      2048 x 1024 bitmap of F, the oracle for texfrac's bump normals, and \
                      texfrac's diffuse oracle shades bumps as bumpmap does by default \
                      (Estevez et al.'s shadowing term, flipped normals) (0.01% of pixels \
                      over 3% at 512); the pixels where the two would part under Blinn's \
                      shading are still counted apart: 0.05% of them over 3% (26.3% with \
                      Blinn's shading)",
    },
    Threshold {
        figure: "bezier",
        pov_quick: pov(62.0, 0.0005, 0.005),
        pov_full: pov(58.0, 0.0005, 0.003),
        pov_why: "texfrac's visible-priority renderer shades each pixel at the pre-image of \
                  its centre in a piece flat to 0.05 pixel, and POV-Ray ray-traces \
                  bicubic_patch tessellated 32 x 32: a few shadow-edge pixels differ \
                  (69.9 / 64.8 dB at 128 / 512; ray-traced by texfrac 65 dB at 512)",
        depth_p99: 2e-4,
        normal_p99_deg: 0.2,
        diffuse_over: 0.005,
        mitsuba_why: TESSELLATED,
    },
    Threshold {
        figure: "terrain",
        pov_quick: pov(45.0, 0.001, 0.003),
        pov_full: pov(45.0, 0.001, 0.003),
        pov_why: "the same triangles, vertex normals, lights and shadows; texfrac's \
                  visible-priority renderer shades each pixel where its centre's ray meets \
                  the face, so its image is the ray-traced figure's: scattered shadow pixels \
                  over smoothed normals (51.4 / 50.6 dB at 128 / 512)",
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
    Threshold {
        figure: "minification",
        pov_quick: pov(60.0, 0.0005, 0.002),
        pov_full: pov(60.0, 0.0005, 0.002),
        pov_why: "point lookups on both sides (POV-Ray does not filter): the grid and the \
                  checker as function pigments and the image as a uv-mapped image_map agree \
                  to rounding (85.7 / 88.5 dB at 128 / 512, no pixel over 8 codes)",
        depth_p99: 2e-4,
        normal_p99_deg: 0.2,
        diffuse_over: 0.005,
        mitsuba_why: "Mitsuba's rectangles are exact: depth p99 3.6e-7 / 4.1e-7, normals and \
                      (u, v) to rounding, no diffuse pixel over 3% at 128 / 512",
    },
];

/// The limits for figure `name`.
pub fn threshold(name: &str) -> Option<&'static Threshold> {
    THRESHOLDS.iter().find(|t| t.figure == name)
}

/// Where a limit comes from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitSource {
    /// A built-in figure's entry in [`THRESHOLDS`].
    Figure,
    /// [`SCENE_DEFAULTS`].
    Default,
    /// The scene file's `[verify]` table, at this place (`FILE:LINE:COL`).
    Scene(String),
}

/// One limit: a name of [`texfrac_scene::VERIFY_LIMITS`], its value and its reason.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Limit {
    /// Its name (`povray_psnr_db`, ...).
    pub name: &'static str,
    /// What it bounds.
    pub what: &'static str,
    /// The limit.
    pub value: f64,
    /// `true` for a least value (PSNR), `false` for a largest one.
    pub at_least: bool,
    /// Why this value.
    pub reason: String,
    /// Where it was set.
    pub source: LimitSource,
}

/// Why scene files get [`SCENE_DEFAULTS`].
const DEFAULT_WHY: &str = "the default for scene files: on each measure the loosest limit \
    of the built-in figures, which covers Mitsuba's tessellations, the visible-priority \
    renderer's pieces and POV-Ray's bump model, except the diffuse fraction, whose loosest \
    figure value (0.08) is for bump tables alone: a scene with them sets its own, with \
    the reason, in its [verify] table";

/// The limits of a scene file without a `[verify]` table: `(name, value)`, in
/// [`texfrac_scene::VERIFY_LIMITS`] order (see [`scene_limits`] for the reason).
pub const SCENE_DEFAULTS: &[(&str, f64)] = &[
    ("povray_psnr_db", 33.0),
    ("povray_over", 0.03),
    ("povray_flip", 0.025),
    ("mitsuba_depth_p99", 2e-4),
    ("mitsuba_normal_p99_deg", 0.2),
    ("mitsuba_diffuse_over", 0.01),
];

fn limit(name: &'static str, value: f64, reason: String, source: LimitSource) -> Limit {
    let what = texfrac_scene::VERIFY_LIMITS
        .iter()
        .find(|(n, _)| *n == name)
        .map_or("", |(_, w)| *w);
    Limit {
        name,
        what,
        value,
        at_least: name == "povray_psnr_db",
        reason,
        source,
    }
}

/// Figure `t`'s limits at images of `size` pixels on the longer side.
pub fn figure_limits(t: &Threshold, size: u32) -> Vec<Limit> {
    let p = t.pov(size);
    let pov = |name, v| limit(name, v, t.pov_why.into(), LimitSource::Figure);
    let mit = |name, v| limit(name, v, t.mitsuba_why.into(), LimitSource::Figure);
    vec![
        pov("povray_psnr_db", p.psnr_db),
        pov("povray_over", p.over),
        pov("povray_flip", p.flip),
        mit("mitsuba_depth_p99", t.depth_p99),
        mit("mitsuba_normal_p99_deg", t.normal_p99_deg),
        mit("mitsuba_diffuse_over", t.diffuse_over),
    ]
}

/// A scene file's limits: [`SCENE_DEFAULTS`], each replaced by its `[verify]` entry when
/// the file has one.
pub fn scene_limits(scene: &Scene) -> Vec<Limit> {
    SCENE_DEFAULTS
        .iter()
        .map(
            |&(name, value)| match scene.verify.iter().find(|v| v.name == name) {
                Some(v) => limit(
                    v.name,
                    v.limit,
                    v.reason.clone(),
                    LimitSource::Scene(v.origin.to_string()),
                ),
                None => limit(name, value, DEFAULT_WHY.into(), LimitSource::Default),
            },
        )
        .collect()
}

/// One judged measure: `value` against its [`Limit`].
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// The limit's name.
    pub name: &'static str,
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
    /// Why this limit.
    pub reason: String,
    /// Where the limit was set.
    pub source: LimitSource,
}

impl Check {
    fn new(l: &Limit, value: f64) -> Self {
        let passed = if l.at_least {
            value >= l.value
        } else {
            value <= l.value
        };
        Self {
            name: l.name,
            what: l.what.into(),
            value,
            limit: l.value,
            at_least: l.at_least,
            passed,
            reason: l.reason.clone(),
            source: l.source.clone(),
        }
    }
}

/// The checks of one comparison: `limits` applied to what was measured (POV-Ray's three
/// when it ran, Mitsuba's three when it ran).
pub fn judge(
    limits: &[Limit],
    povray: Option<&PovResult>,
    mitsuba: Option<&MitsubaResult>,
) -> Vec<Check> {
    let mut measured: Vec<(&str, f64)> = Vec::new();
    if let Some(r) = povray {
        measured.push(("povray_psnr_db", r.stats.psnr_db.unwrap_or(f64::INFINITY)));
        measured.push(("povray_over", r.stats.over_fraction));
        measured.push(("povray_flip", r.stats.flip_mean));
    }
    if let Some(r) = mitsuba {
        measured.push(("mitsuba_depth_p99", r.depth_rel.p99));
        measured.push(("mitsuba_normal_p99_deg", r.normal_deg.p99));
        measured.push(("mitsuba_diffuse_over", r.diffuse.over_fraction));
    }
    measured
        .into_iter()
        .filter_map(|(name, v)| {
            limits
                .iter()
                .find(|l| l.name == name)
                .map(|l| Check::new(l, v))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/scene-format.md states the defaults for scene files (from the schema); they
    /// are these, name for name, and every name the `[verify]` table takes has one.
    #[test]
    fn the_documented_defaults_are_the_ones_applied() {
        let table = texfrac_scene::format::TABLES
            .iter()
            .find(|t| t.path == "verify")
            .unwrap();
        let names: Vec<&str> = table.keys.iter().map(|k| k.name).collect();
        let ours: Vec<&str> = SCENE_DEFAULTS.iter().map(|d| d.0).collect();
        assert_eq!(names, ours);
        let limit_names: Vec<&str> = texfrac_scene::VERIFY_LIMITS.iter().map(|l| l.0).collect();
        assert_eq!(limit_names, ours);
        for (k, (_, v)) in table.keys.iter().zip(SCENE_DEFAULTS) {
            assert_eq!(k.default.parse::<f64>().unwrap(), *v, "{}", k.name);
        }
    }

    /// A `[verify]` entry replaces its default, with its reason and place; the others
    /// keep the default's reason.
    #[test]
    fn a_scene_limit_carries_its_reason_and_place() {
        let text = format!(
            "{}\n[verify]\npovray_flip = {{ limit = 0.05, reason = \"fine grid lines\" }}\n",
            texfrac_scene::figure("quadrics").unwrap().toml
        );
        let scene = texfrac_scene::parse_scene(&text, "q.toml").unwrap();
        let limits = scene_limits(&scene);
        let flip = limits.iter().find(|l| l.name == "povray_flip").unwrap();
        assert_eq!(flip.value, 0.05);
        assert_eq!(flip.reason, "fine grid lines");
        let line = text.lines().count();
        // The place of its value (`povray_flip = ` is 14 characters).
        assert_eq!(flip.source, LimitSource::Scene(format!("q.toml:{line}:15")));
        let psnr = limits.iter().find(|l| l.name == "povray_psnr_db").unwrap();
        assert!(psnr.at_least && psnr.source == LimitSource::Default);
    }
}
