//! `texfrac verify`: the image cross-validation (crates/crossval) and the Embree one
//! (crates/embree), of the built-in figures or of scene files.

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use texfrac_crossval::{Error, Options, Report, Subject, scene_files};
use texfrac_render::Step;
use texfrac_scene::FIGURES;

use crate::report_dir::Staging;
use crate::status::{Failure, bad_input, failed, note, print_out};

/// `texfrac verify` arguments.
#[derive(clap::Args)]
pub(crate) struct VerifyArgs {
    /// Scene files or folders of them (*.toml); default: every built-in figure.
    scenes: Vec<PathBuf>,
    /// Compare every intersection against Intel Embree 4 (build with
    /// `--features embree` after tools/setup-embree).
    #[arg(long)]
    embree: bool,
    /// Compare against POV-Ray 3.7 renders.
    #[arg(long)]
    povray: bool,
    /// Compare against Mitsuba 3 renders and AOVs.
    #[arg(long)]
    mitsuba: bool,
    /// Report directory.
    #[arg(long, default_value = "target/verify")]
    report: PathBuf,
    /// Rays per ray family and shape (6 families; default 200000, over 10^6 a shape).
    #[arg(long, default_value_t = 200_000)]
    rays: usize,
    /// The test suite's small size (Embree: 5000 rays a family; images: 128 pixels on
    /// the longer side).
    #[arg(long)]
    quick: bool,
    /// Pixels on the longer side of every image, aspect kept (default: 512 for the
    /// figures, each scene file's own size).
    #[arg(long)]
    size: Option<u32>,
    /// Only this figure in the image checks (repeatable; default all).
    #[arg(long = "figure", value_name = "FIGURE")]
    figures: Vec<String>,
    /// Fail when part of a scene cannot be compared (an exporter cannot express it, or
    /// Embree has no stand-in for it), which is otherwise listed as not compared.
    #[arg(long)]
    strict: bool,
    /// Hold the run against the baseline in DIR (its stored renders stand in for a
    /// peer not run); fails where a check got worse than stored by its tolerance.
    #[arg(long, value_name = "DIR")]
    baseline: Option<PathBuf>,
    /// Write this run as the baseline in --baseline DIR instead (a scene that
    /// measures as stored, within the tolerances, keeps its stored entry).
    #[arg(long)]
    update_baseline: bool,
    /// Also write the checks as JUnit XML (one test case a scene and check).
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
}

pub(crate) fn run(a: VerifyArgs) -> Result<(), Failure> {
    let dir = a.report.as_path();
    if !(a.embree || a.povray || a.mitsuba || a.baseline.is_some()) {
        return Err(bad_input(
            "name the checks to run: --embree, --povray and/or --mitsuba (or --baseline DIR \
             to compare against its stored renders)",
        ));
    }
    if a.update_baseline && a.baseline.is_none() {
        return Err(bad_input("--update-baseline needs --baseline DIR"));
    }
    if !a.scenes.is_empty() && !a.figures.is_empty() {
        return Err(bad_input(
            "name scene files or --figure NAME, not both (figures are the default)",
        ));
    }
    if a.embree && (a.rays == 0 || a.rays > 100_000_000) {
        return Err(bad_input(format!(
            "--rays: must be between 1 and 100000000, got {}",
            a.rays
        )));
    }
    if let Some(j) = &a.junit
        && !j.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml"))
    {
        return Err(bad_input(format!(
            "--junit {}: expected a .xml file",
            j.display()
        )));
    }
    let files = scene_files(&a.scenes).map_err(|e| bad_input(e.to_string()))?;
    let images = a.povray || a.mitsuba || a.baseline.is_some();
    let start = Instant::now();
    let staging = Staging::begin(dir)?;
    let work = staging.path().to_path_buf();
    // Run everything asked for, then report every failure: the image checks own
    // DIR/report.*, so with them Embree's report goes to DIR/embree/.
    let first = match images.then(|| verify_images(&a, &files, &work)) {
        // A check that cannot start (a peer missing: exit 2) ends the run before the
        // others run or anything is written, as it would alone.
        Some(Err(f)) if f.code == 2 => {
            staging.abandon();
            return Err(f);
        }
        other => other.transpose(),
    };
    let second = if a.embree {
        let embree_dir = if images {
            work.join("embree")
        } else {
            work.clone()
        };
        crate::embree::verify_embree(a.quick, a.strict, a.rays, &files, &embree_dir)
    } else {
        Ok(())
    };
    let code = |r: Option<&Failure>| r.map(|f| f.code);
    let interrupted =
        [code(first.as_ref().err()), code(second.as_ref().err())].contains(&Some(130));
    if interrupted || !staging.has_report() {
        staging.abandon();
    } else {
        staging.commit()?;
        note(&format!(
            "wrote the report in {} in {:.1} s",
            dir.display(),
            start.elapsed().as_secs_f64()
        ));
    }
    let image_checks = match first? {
        Some(report) => {
            if let Some(j) = &a.junit {
                write_junit(j, &report, a.strict)?;
            }
            checks_failed("image", &report.failures)
        }
        None => Ok(()),
    };
    image_checks.and(second)
}

/// Writes `report` as JUnit XML to `path`, creating its folder.
fn write_junit(path: &Path, report: &Report, strict: bool) -> Result<(), Failure> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| failed(format!("--junit: cannot create {}: {e}", parent.display())))?;
    }
    let xml = texfrac_crossval::to_junit(report, strict);
    texfrac_framebuffer::write_bytes_atomically(path, xml.as_bytes())
        .map_err(|e| failed(format!("--junit {}: {e}", path.display())))?;
    note(&format!("wrote {}", path.display()));
    Ok(())
}

/// Exit 1 listing `failures` (of the `kind` checks), if any.
pub(crate) fn checks_failed(kind: &str, failures: &[String]) -> Result<(), Failure> {
    if failures.is_empty() {
        Ok(())
    } else {
        Err(failed(format!(
            "{} {kind} checks failed:\n  {}",
            failures.len(),
            failures.join("\n  ")
        )))
    }
}

/// A progress bar on a terminal, else one line a step on stderr (unless quiet).
pub(crate) fn step_reporter(prefix: &'static str) -> (ProgressBar, impl Fn(Step<'_>)) {
    let bar = if crate::status::progress_shown() {
        let b = ProgressBar::new(1);
        b.set_style(
            ProgressStyle::with_template(&format!("{prefix} [{{bar:40}}] {{pos}}/{{len}} {{msg}}"))
                .expect("static template")
                .progress_chars("=> "),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let b = bar.clone();
    let report = move |step: Step<'_>| {
        b.set_length(step.total);
        b.set_position(step.done);
        b.set_message(step.what.to_owned());
        if b.is_hidden() && step.done < step.total {
            note(&format!(
                "{prefix}: {} ({}/{})",
                step.what,
                step.done + 1,
                step.total
            ));
        }
    };
    (bar, report)
}

fn options(a: &VerifyArgs, files: &[PathBuf]) -> Result<Options, Failure> {
    if let Some(bad) = a
        .figures
        .iter()
        .find(|n| texfrac_scene::figure(n).is_none())
    {
        return Err(bad_input(format!(
            "--figure: no figure named `{bad}` (figures: {})",
            FIGURES
                .iter()
                .map(|f| f.name)
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let mut o = if a.quick {
        Options::quick()
    } else {
        Options::full()
    };
    if a.size.is_some() {
        o.size = a.size;
    }
    o.povray = a.povray;
    o.mitsuba = a.mitsuba;
    o.strict = a.strict;
    o.baseline = a.baseline.clone();
    o.update_baseline = a.update_baseline;
    o.subjects = if files.is_empty() {
        a.figures
            .iter()
            .map(|f| Subject::Figure(f.clone()))
            .collect()
    } else {
        files.iter().map(|f| Subject::File(f.clone())).collect()
    };
    Ok(o)
}

/// `texfrac verify --povray/--mitsuba [SCENE...]`: the scenes (default: every figure)
/// against POV-Ray 3.7 and/or Mitsuba 3, `DIR/report.json` and `DIR/report.html`, and the
/// report (whose failures are what got outside its limits or worse than the baseline).
fn verify_images(a: &VerifyArgs, files: &[PathBuf], dir: &Path) -> Result<Report, Failure> {
    let o = options(a, files)?;
    let (bar, progress) = step_reporter("verify");
    let report = texfrac_crossval::run(&o, dir, &progress).map_err(|e| match e {
        Error::Missing(_) | Error::Scene(_) | Error::Baseline(_) | Error::Figure(_) => {
            bad_input(e.to_string())
        }
        e => failed(e.to_string()),
    });
    bar.finish_and_clear();
    let report = report?;
    print_out(&summary(&report))?;
    if a.update_baseline
        && let Some(b) = &a.baseline
    {
        note(&format!("wrote the baseline in {}", b.display()));
    }
    Ok(report)
}

/// One line a case (and one a thing not compared), for stdout.
fn summary(report: &Report) -> String {
    let mut out = String::new();
    for f in &report.cases {
        let mut line = format!("{:<17}", f.name);
        if let Some(p) = &f.povray {
            line += &format!(
                " POV-Ray {:>9} {:>6.3}% over 8, FLIP {:.4}",
                p.stats
                    .psnr_db
                    .map_or("identical".into(), |v| format!("{v:.1} dB")),
                100.0 * p.stats.over_fraction,
                p.stats.flip_mean
            );
        }
        if let Some(m) = &f.mitsuba {
            line += &format!(
                " | Mitsuba depth p50/p99 {:.1e}/{:.1e}, normal p99 {:.3} deg, uv p99 {:.1e}, diffuse {:.2}% over 3%",
                m.depth_rel.p50,
                m.depth_rel.p99,
                m.normal_deg.p99,
                m.uv.p99, // NaN where no object has a parameterisation (meshes)
                100.0 * m.diffuse.over_fraction
            );
        }
        if let Some(b) = &f.baseline {
            line += &format!(" | baseline: {} regressions", b.regressions.len());
        }
        out += &line;
        out.push('\n');
        for g in f.baseline.iter().flat_map(|b| &b.regressions) {
            out += &format!("{:<17} baseline: {g}\n", "");
        }
        for n in &f.not_compared {
            out += &format!("{:<17} {n}\n", "");
        }
    }
    out
}
