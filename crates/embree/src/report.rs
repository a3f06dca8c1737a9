//! The whole Embree verification: every case, the mixed scenes, the verdict, and the
//! report (`report.json` and a readable `report.html`).

use std::fmt::Write as _;

use serde::Serialize;

use crate::cases;
use crate::rt::{Device, EmbreeError};
use crate::user::{self, MixedAgreement};
use crate::verify::{self, RayFamily, Representation, Tally};
use texfrac_scene::Scene;

/// How big a run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Size {
    /// Rays per ray family per case (6 families, 5 for open shapes).
    pub rays_per_family: usize,
    /// Seed of the rays.
    pub seed: u64,
    /// Tessellation grid per part for the meshed quadrics and patches.
    pub tessellation: usize,
    /// Terrain level of the identical-triangle cases.
    pub terrain_levels: u32,
    /// Pixels a side of the mixed user-geometry scenes.
    pub mixed_pixels: u32,
}

impl Size {
    /// The full verification: 200,000 rays per family (1.0 to 1.2 million per case).
    pub const FULL: Size = Size {
        rays_per_family: 200_000,
        seed: 20261213,
        tessellation: 48,
        terrain_levels: 8,
        mixed_pixels: 256,
    };
    /// The quick size the test suite runs.
    pub const QUICK: Size = Size {
        rays_per_family: 5_000,
        seed: 20261213,
        tessellation: 32,
        terrain_levels: 5,
        mixed_pixels: 64,
    };
}

/// One ray family's tally.
#[derive(Clone, Debug, Serialize)]
pub struct FamilyRow {
    /// The family.
    pub family: RayFamily,
    /// Its tally.
    #[serde(flatten)]
    pub tally: Tally,
}

/// One case's results.
#[derive(Clone, Debug, Serialize)]
pub struct CaseReport {
    /// Name.
    pub name: String,
    /// What was compared.
    pub description: String,
    /// `analytic`, `tessellated` or `same-triangles`.
    pub representation: &'static str,
    /// The tessellation's sagitta bound relative to the scene scale, if tessellated.
    pub sagitta_rel: Option<f64>,
    /// Scene scale `S` (bounding radius).
    pub scale: f64,
    /// Whether `RTC_SCENE_FLAG_ROBUST` was on.
    pub robust: bool,
    /// Whether Embree's stand-in was judged (`false`: only our side, against the oracle).
    pub embree_trusted: bool,
    /// Per ray family.
    pub families: Vec<FamilyRow>,
    /// What failed its threshold (empty when the case passed).
    pub failures: Vec<String>,
}

/// The verification's results.
#[derive(Clone, Debug, Serialize)]
pub struct EmbreeReport {
    /// Embree's version as the loaded library reports it.
    pub embree_version: String,
    /// The run's size.
    pub size: Size,
    /// Per case.
    pub cases: Vec<CaseReport>,
    /// Figures traced through Embree's BVH with our shapes as user geometry.
    pub mixed: Vec<MixedAgreement>,
    /// Objects of scene files without a stand-in in Embree, with the reason.
    pub not_compared: Vec<String>,
    /// Every failure, for the exit status.
    pub failures: Vec<String>,
}

impl EmbreeReport {
    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

/// The thresholds, per case and ray family:
///
/// * no mismatch (one side hits, the other not) outside the silhouette / edge band;
/// * no pair of hits farther apart than [`verify::threshold`] unless the implicit oracle
///   shows that Embree left the surface (counted apart, reported);
/// * no ray aimed through a surface point that we miss or overshoot (`slips_ours`);
///   Embree's own slips are reported, not failed;
/// * Embree off the surface (by the implicit oracle) on at most 0.1% of the hits: its
///   cone-curve intersector does leave the surface, by up to 3.3e-4 S on about 0.005% of
///   hits near a segment's ends (measured, 1.2 million rays a case), but a stand-in that
///   is simply wrong (another radius) is off the surface everywhere;
/// * normals of identical triangles within 0.01 degree at the 99th percentile (a hit
///   within single precision of an edge may report the neighbour's normal, so the
///   maximum is reported only); of analytic shapes within 0.01 degree at the 99th
///   percentile for rays from within 3 S (far rays see f32-rounded hit points).
pub fn judge(case: &verify::Case, families: &[(RayFamily, Tally)]) -> Vec<String> {
    let mut f = Vec::new();
    for (family, t) in families {
        let at = format!("{} {family:?}", case.name);
        if !case.embree_trusted {
            // Only our side: every ray aimed at the surface hit it, and every hit of ours
            // is on the surface by the implicit oracle (1e-12 S).
            if t.slips_ours > 0 {
                f.push(format!(
                    "{at}: {} rays aimed at the surface that texfrac missed",
                    t.slips_ours
                ));
            }
            if t.ours_residual_max > 1e-12 {
                f.push(format!(
                    "{at}: a texfrac hit is {:.2e} S off the surface",
                    t.ours_residual_max
                ));
            }
            continue;
        }
        if t.mismatches() > 0 {
            f.push(format!(
                "{at}: {} hit/miss mismatches outside the band ({} only ours, {} only Embree)",
                t.mismatches(),
                t.ours_only,
                t.embree_only
            ));
        }
        if t.t_over > 0 {
            f.push(format!(
                "{at}: {} hits farther apart than the threshold",
                t.t_over
            ));
        }
        if t.embree_off_surface * 1000 > t.both_hit {
            f.push(format!(
                "{at}: Embree's hit is off the surface on {} of {} hits (more than 0.1%: is the stand-in right?)",
                t.embree_off_surface, t.both_hit
            ));
        }
        if t.slips_ours > 0 {
            f.push(format!(
                "{at}: {} rays aimed at the surface that texfrac missed or overshot",
                t.slips_ours
            ));
        }
        let exact = !matches!(case.representation, Representation::Tessellated { .. });
        if exact && *family != RayFamily::Far && t.normal_error_deg.p99 > 0.01 {
            f.push(format!(
                "{at}: normals differ by {:.4} degrees at the 99th percentile",
                t.normal_error_deg.p99
            ));
        }
    }
    f
}

/// Runs the whole verification at `size`, reporting each case and figure to `progress`.
pub fn run(size: Size, progress: Progress<'_>) -> Result<EmbreeReport, EmbreeError> {
    let device = Device::new()?;
    let all = cases::all(size.tessellation, size.terrain_levels);
    let total = all.len() + 3;
    let (reports, mut failures) = run_cases(&device, &all, size, total, progress)?;
    let progress = |done: usize, total: usize, what: &str| {
        progress(Step {
            done: done as u64,
            total: total as u64,
            what,
        })
    };
    let mut mixed = Vec::new();
    for (k, fig) in ["quadrics", "bezier", "terrain-raytrace"]
        .iter()
        .enumerate()
    {
        progress(all.len() + k, total, fig);
        let m = user::mixed_scene(fig, size.mixed_pixels, size.mixed_pixels).map_err(|_| {
            EmbreeError {
                what: "user-geometry scene",
                code: embree4_sys::RTCError::UNKNOWN,
            }
        })?;
        if m.object_mismatches > m.ties {
            failures.push(format!(
                "mixed scene {fig}: {} pixels see a different object through Embree's traversal ({} are f32 ties)",
                m.object_mismatches, m.ties
            ));
        }
        if m.t_rel_max > 2.0 * f64::from(f32::EPSILON) {
            failures.push(format!(
                "mixed scene {fig}: distances differ by {:.2e} relative (more than f32 rounding)",
                m.t_rel_max
            ));
        }
        mixed.push(m);
    }
    progress(total, total, "done");
    Ok(EmbreeReport {
        embree_version: device.version(),
        size,
        cases: reports,
        mixed,
        not_compared: Vec::new(),
        failures,
    })
}

/// Compares every case of `all` (steps 0 to `all.len() - 1` of `total`); the reports and
/// every failure.
fn run_cases(
    device: &Device,
    all: &[verify::Case],
    size: Size,
    total: usize,
    progress: Progress<'_>,
) -> Result<(Vec<CaseReport>, Vec<String>), EmbreeError> {
    let mut reports = Vec::new();
    let mut failures = Vec::new();
    for (k, case) in all.iter().enumerate() {
        progress(Step {
            done: k as u64,
            total: total as u64,
            what: &case.name,
        });
        let families = verify::compare(device, case, size.rays_per_family, size.seed)?;
        let fails = judge(case, &families);
        failures.extend(fails.iter().cloned());
        reports.push(CaseReport {
            name: case.name.clone(),
            description: case.description.clone(),
            representation: match case.representation {
                Representation::Analytic => "analytic",
                Representation::Tessellated { .. } => "tessellated",
                Representation::SameTriangles => "same-triangles",
            },
            sagitta_rel: match case.representation {
                Representation::Tessellated { sagitta, .. } => Some(sagitta / case.scale),
                _ => None,
            },
            scale: case.scale,
            robust: case.robust,
            embree_trusted: case.embree_trusted,
            families: families
                .into_iter()
                .map(|(family, tally)| FamilyRow { family, tally })
                .collect(),
            failures: fails,
        });
    }
    Ok((reports, failures))
}

/// The verification of every object of the scenes `(name, scene)` (see
/// [`crate::scene_cases`]): the same ray families, tallies and thresholds as the built-in
/// cases; no user-geometry figures.
pub fn run_scenes(
    size: Size,
    scenes: &[(String, Scene)],
    progress: Progress<'_>,
) -> Result<EmbreeReport, EmbreeError> {
    let device = Device::new()?;
    let mut all = Vec::new();
    let mut not_compared = Vec::new();
    for (name, scene) in scenes {
        let (cases, skipped) = crate::scene_cases::scene_cases(name, scene, size.tessellation);
        all.extend(cases);
        not_compared.extend(skipped);
    }
    let (reports, failures) = run_cases(&device, &all, size, all.len(), progress)?;
    progress(Step {
        done: all.len() as u64,
        total: all.len() as u64,
        what: "done",
    });
    Ok(EmbreeReport {
        embree_version: device.version(),
        size,
        cases: reports,
        mixed: Vec::new(),
        not_compared,
        failures,
    })
}

use texfrac_render::{Progress, Step};
use texfrac_report::html::{self, Page};
use texfrac_report::html_escape as esc;

/// The report page's style sheet.
const CSS: &str = "body{font:14px/1.4 system-ui,sans-serif;margin:2em;max-width:1200px}\
    table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #ccc;white-space:nowrap;\
    padding:3px 7px;text-align:right}th{background:#f2f2f2}td:first-child,th:first-child\
    {text-align:left}.bad{background:#fdd}.ok{color:#070}.fail{color:#b00}\
    h2{margin-top:1.5em}";

/// The columns of a case's table, one row a ray family.
const FAMILY_COLUMNS: [&str; 16] = [
    "rays",
    "count",
    "both hit",
    "both miss",
    "only ours",
    "only Embree",
    "band",
    "slips ours / Embree",
    "t over",
    "Embree off surface",
    "|&Delta;t|/S median",
    "p99",
    "max",
    "ulps p99",
    "normal &deg; p99",
    "max",
];

/// A readable HTML page of the report.
pub fn to_html(r: &EmbreeReport) -> String {
    let mut page = Page::new("texfrac vs Embree", CSS);
    page.write(format_args!(
        "<h1>texfrac intersections against Intel Embree {}</h1>\
         <p class={}>{}</p><p>{} rays per family and case, seed {}; distances and points are \
         relative to each case's scene scale S; one \"ulp\" is 2<sup>-24</sup> of the \
         coordinates' magnitude over the cosine (see <code>texfrac_embree::verify::threshold</code>). \
         Band: mismatches within single-precision (or tessellation) reach of a silhouette, rim or \
         mesh edge, counted apart. Slips: rays aimed through a surface point that a side missed \
         or overshot. Off-surface: distance disagreements where the implicit-surface oracle puts \
         Embree's point off the surface and ours on it.</p>",
        esc(&r.embree_version),
        if r.passed() { "ok" } else { "fail" },
        if r.passed() {
            "All checks passed.".to_owned()
        } else {
            format!("{} checks failed.", r.failures.len())
        },
        r.size.rays_per_family,
        r.size.seed
    ));
    if !r.not_compared.is_empty() {
        page.push(&html::list(Some("fail"), &r.not_compared));
    }
    for c in &r.cases {
        case_section(&mut page, c);
    }
    page.push(
        "<h2>Our shapes as Embree user geometry</h2><p>Primary rays of each figure traced by \
         Embree's BVH calling texfrac's intersectors, against texfrac's own traversal.</p><table>",
    );
    page.push(&html::header_row(&[
        "figure",
        "pixels",
        "different object",
        "of which f32 ties",
        "max relative |&Delta;t|",
    ]));
    for m in &r.mixed {
        page.push(&html::row(
            None,
            [
                esc(&m.figure),
                m.pixels.to_string(),
                m.object_mismatches.to_string(),
                m.ties.to_string(),
                format!("{:.2e}", m.t_rel_max),
            ],
        ));
    }
    page.push("</table>");
    if !r.failures.is_empty() {
        page.push("<h2>Failures</h2>");
        page.push(&html::list(None, &r.failures));
    }
    page.finish()
}

/// A case's heading, its table (a row a ray family, marked where it failed) and its
/// failures.
fn case_section(page: &mut Page, c: &CaseReport) {
    page.write(format_args!(
        "<h2>{} <small>({}{}{})</small></h2><p>{}</p><table>{}",
        esc(&c.name),
        c.representation,
        c.sagitta_rel
            .map(|s| format!(", sagitta {s:.2e} S"))
            .unwrap_or_default(),
        if c.embree_trusted {
            ""
        } else {
            "; informational: only texfrac's side is judged"
        },
        esc(&c.description),
        html::header_row(&FAMILY_COLUMNS)
    ));
    for FamilyRow {
        family: f,
        tally: t,
    } in &c.families
    {
        let bad = c.embree_trusted && (t.mismatches() > 0 || t.t_over > 0) || t.slips_ours > 0;
        let cells = [
            format!("{f:?}"),
            t.rays.to_string(),
            t.both_hit.to_string(),
            t.both_miss.to_string(),
            t.ours_only.to_string(),
            t.embree_only.to_string(),
            t.band_mismatches.to_string(),
            format!("{} / {}", t.slips_ours, t.slips_embree),
            t.t_over.to_string(),
            t.embree_off_surface.to_string(),
            format!("{:.1e}", t.t_error.p50),
            format!("{:.1e}", t.t_error.p99),
            format!("{:.1e}", t.t_error.max),
            format!("{:.1}", t.t_error_ulps.p99),
            format!("{:.1e}", t.normal_error_deg.p99),
            format!("{:.1e}", t.normal_error_deg.max),
        ];
        page.push(&html::row(bad.then_some("bad"), cells));
    }
    page.push("</table>");
    for fail in &c.failures {
        page.write(format_args!("<p class=fail>{}</p>", esc(fail)));
    }
}

/// A plain-text table of the report for the terminal.
pub fn to_text(r: &EmbreeReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Embree {}: {} rays per family and case",
        r.embree_version, r.size.rays_per_family
    );
    let _ = writeln!(
        s,
        "{:<30} {:>8} {:>9} {:>7} {:>6} {:>9} {:>7} {:>10} {:>10} {:>10} {:>9}",
        "case",
        "rays",
        "mismatch",
        "band",
        "t over",
        "slips o/e",
        "off",
        "dt/S p50",
        "dt/S p99",
        "dt/S max",
        "n deg p99"
    );
    for c in &r.cases {
        let sum = |f: &dyn Fn(&Tally) -> u64| c.families.iter().map(|r| f(&r.tally)).sum::<u64>();
        let worst = |f: &dyn Fn(&Tally) -> f64| {
            c.families
                .iter()
                .filter(|r| r.family != RayFamily::Far)
                .map(|r| f(&r.tally))
                .fold(0.0, f64::max)
        };
        let _ = writeln!(
            s,
            "{:<30} {:>8} {:>9} {:>7} {:>6} {:>9} {:>7} {:>10.1e} {:>10.1e} {:>10.1e} {:>9.1e}",
            if c.embree_trusted {
                c.name.clone()
            } else {
                format!("{} (info)", c.name)
            },
            sum(&|t| t.rays),
            sum(&|t| t.mismatches()),
            sum(&|t| t.band_mismatches),
            sum(&|t| t.t_over),
            format!("{}/{}", sum(&|t| t.slips_ours), sum(&|t| t.slips_embree)),
            sum(&|t| t.embree_off_surface),
            worst(&|t| t.t_error.p50),
            worst(&|t| t.t_error.p99),
            worst(&|t| t.t_error.max),
            worst(&|t| t.normal_error_deg.p99),
        );
    }
    let _ = writeln!(
        s,
        "(distance and normal columns: worst family within 3 S; far rays in the report)"
    );
    for m in &r.mixed {
        let _ = writeln!(
            s,
            "user geometry {}: {} pixels, {} see another object ({} f32 ties), max relative dt {:.2e}",
            m.figure, m.pixels, m.object_mismatches, m.ties, m.t_rel_max
        );
    }
    for n in &r.not_compared {
        let _ = writeln!(s, "{n}");
    }
    s
}
