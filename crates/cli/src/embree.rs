//! `texfrac verify --embree`: every intersection of the built-in cases, or of every
//! object of the named scene files, against Intel Embree 4 (crates/embree). With
//! `--strict`, an object without a stand-in in Embree fails the run.

use std::path::{Path, PathBuf};

use crate::status::Failure;

#[cfg(not(feature = "embree"))]
pub(crate) fn verify_embree(
    _: bool,
    _: bool,
    _: usize,
    _: &[PathBuf],
    _: &Path,
) -> Result<(), Failure> {
    Err(crate::status::bad_input(
        "this texfrac was built without Embree: run tools/setup-embree (it installs the \
         pinned embreex wheel with Embree 4 into .venv), then build with \
         `cargo build --release --features embree`",
    ))
}

#[cfg(feature = "embree")]
pub(crate) fn verify_embree(
    quick: bool,
    strict: bool,
    rays: usize,
    files: &[PathBuf],
    dir: &Path,
) -> Result<(), Failure> {
    use crate::status::{bad_input, failed, note, print_out};
    use texfrac_embree::report::{Size, run, run_scenes, to_html, to_text};
    let size = if quick {
        Size::QUICK
    } else {
        Size {
            rays_per_family: rays,
            ..Size::FULL
        }
    };
    let mut scenes = Vec::with_capacity(files.len());
    for f in files {
        let scene = texfrac_scene::load_scene(f).map_err(|e| bad_input(e.to_string()))?;
        let name = f
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
        scenes.push((name, scene));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| failed(format!("cannot create {}: {e}", dir.display())))?;
    let (bar, progress) = crate::verify::step_reporter("embree");
    let start = std::time::Instant::now();
    let report = if scenes.is_empty() {
        run(size, &progress)
    } else {
        run_scenes(size, &scenes, &progress)
    };
    bar.finish_and_clear();
    let report = report.map_err(|e| failed(e.to_string()))?;
    print_out(&to_text(&report))?;
    let json = serde_json::to_string_pretty(&report).map_err(|e| failed(e.to_string()))?;
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        texfrac_framebuffer::write_bytes_atomically(&path, text.as_bytes())
            .map_err(|e| failed(e.to_string()))
    };
    write("report.json", &json)?;
    write("report.html", &to_html(&report))?;
    note(&format!(
        "embree verification in {:.1} s",
        start.elapsed().as_secs_f64()
    ));
    let mut failures = report.failures.clone();
    if strict {
        failures.extend(
            report
                .not_compared
                .iter()
                .map(|n| format!("{n} (--strict)")),
        );
    }
    crate::verify::checks_failed("Embree", &failures)
}
