//! Baselines: written twice with no change they are the same bytes, also when the stored
//! values are another machine's (within their tolerances); held against, an
//! unchanged scene passes and a slightly degraded one fails although every check is still
//! inside its absolute limit. The peers' renders are the stored ones of the quadrics
//! figure (reference/quadrics/), placed where a baseline keeps them, so no external
//! renderer runs here.

use std::path::{Path, PathBuf};

use texfrac_crossval::{Options, Subject, run};
use texfrac_framebuffer::Rgb8Image;

fn reference(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../reference/quadrics")
        .join(file)
}

/// Puts the stored 128 x 128 quadrics renders of the peers in `stored` (a baseline's case
/// folder, made here) under the names a baseline gives them.
fn store_quadrics_renders(stored: &Path) {
    std::fs::create_dir_all(stored).unwrap();
    for (from, to) in [
        ("povray-128.png", "povray.png"),
        ("mitsuba-aov-128.exr", "mitsuba-aov.exr"),
        ("mitsuba-diffuse-128.exr", "mitsuba-diffuse.exr"),
    ] {
        std::fs::copy(reference(from), stored.join(to)).unwrap();
    }
}

/// Every file under `dir` with its bytes, sorted by path.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(snapshot(&p));
        } else {
            out.push((p.clone(), std::fs::read(&p).unwrap()));
        }
    }
    out.sort();
    out
}

fn options(scene: &Path, baseline: &Path, update: bool) -> Options {
    Options {
        size: Some(128),
        povray: false,
        mitsuba: false,
        subjects: vec![Subject::File(scene.to_path_buf())],
        baseline: Some(baseline.to_path_buf()),
        update_baseline: update,
        ..Options::full()
    }
}

/// The stored `mitsuba_depth_p99` of the only case in a `baseline.json`.
fn depth_p99(json: &str) -> f64 {
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    v["cases"][0]["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "mitsuba_depth_p99")
        .and_then(|c| c["value"].as_f64())
        .unwrap()
}

#[test]
fn a_baseline_is_deterministic_and_catches_a_small_degradation() {
    let tmp = tempfile::tempdir().unwrap();
    let (base, out) = (tmp.path().join("baseline"), tmp.path().join("out"));
    store_quadrics_renders(&base.join("quadrics"));
    let text = texfrac_scene::figure("quadrics").unwrap().toml;
    let scene = tmp.path().join("quadrics.toml");
    std::fs::write(&scene, text).unwrap();
    let quiet = |_: texfrac_render::Step<'_>| {};

    let written = run(&options(&scene, &base, true), &out, &quiet).unwrap();
    assert!(written.passed(), "{:?}", written.failures);
    let first = snapshot(&base);
    run(&options(&scene, &base, true), &out, &quiet).unwrap();
    assert!(
        first == snapshot(&base),
        "writing the baseline again changed it"
    );

    // Another machine's peers round differently: a stored value off by a little (within
    // its tolerance) is kept when the baseline is written again, one off by more is not.
    let json = base.join("baseline.json");
    let stored = std::fs::read_to_string(&json).unwrap();
    let depth = depth_p99(&stored);
    for (factor, kept) in [(1.02, true), (2.0, false)] {
        let mut edited: serde_json::Value = serde_json::from_str(&stored).unwrap();
        for c in edited["cases"][0]["checks"].as_array_mut().unwrap() {
            if c["name"] == "mitsuba_depth_p99" {
                c["value"] = serde_json::json!(depth * factor);
            }
        }
        std::fs::write(&json, serde_json::to_string_pretty(&edited).unwrap()).unwrap();
        run(&options(&scene, &base, true), &out, &quiet).unwrap();
        let now = std::fs::read_to_string(&json).unwrap();
        let expected = if kept { depth * factor } else { depth };
        assert_eq!(depth_p99(&now), expected, "depth p99 x {factor}");
    }
    // Rewritten with the measured value, the file is the first one's bytes again.
    assert!(first == snapshot(&base));

    let same = run(&options(&scene, &base, false), &out, &quiet).unwrap();
    assert!(same.passed(), "{:?}", same.failures);
    let b = same.cases[0]
        .baseline
        .as_ref()
        .expect("held against the baseline");
    assert_eq!(b.texfrac_changed_pixels, Some(0));

    // The sphere 0.1% larger: still inside every absolute limit, but worse than stored.
    std::fs::write(
        &scene,
        text.replacen("radius = 1.0\n", "radius = 1.001\n", 1),
    )
    .unwrap();
    let worse = run(&options(&scene, &base, false), &out, &quiet).unwrap();
    let case = &worse.cases[0];
    assert!(case.checks.iter().all(|c| c.passed), "{:?}", case.checks);
    let b = case.baseline.as_ref().unwrap();
    eprintln!("{:#?}", b.regressions);
    assert!(
        b.regressions
            .iter()
            .any(|r| r.starts_with("mitsuba_depth_p99")),
        "{:?}",
        b.regressions
    );
    assert!(!worse.passed() && b.texfrac_changed_pixels.unwrap() > 0);
}

/// A scene the baseline does not hold is an error naming the remedy, not a pass.
#[test]
fn a_scene_missing_from_the_baseline_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let base = tmp.path().join("baseline");
    std::fs::create_dir_all(&base).unwrap();
    std::fs::write(base.join("baseline.json"), "{\"format\": 1, \"cases\": []}").unwrap();
    let scene = tmp.path().join("q.toml");
    std::fs::write(&scene, texfrac_scene::figure("quadrics").unwrap().toml).unwrap();
    let e = run(
        &options(&scene, &base, false),
        &tmp.path().join("out"),
        &|_| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("no baseline for `q`"), "{e}");
    assert!(e.to_string().contains("--update-baseline"), "{e}");
}

/// A baseline of the quadrics figure as scene file `q.toml` in `tmp`, with the stored
/// quadrics renders standing in for the peers; returns the scene and baseline paths.
fn written_baseline(tmp: &Path) -> (PathBuf, PathBuf) {
    let base = tmp.join("baseline");
    store_quadrics_renders(&base.join("q"));
    let scene = tmp.join("q.toml");
    std::fs::write(&scene, texfrac_scene::figure("quadrics").unwrap().toml).unwrap();
    let written = run(&options(&scene, &base, true), &tmp.join("out"), &|_| {}).unwrap();
    assert!(written.passed(), "{:?}", written.failures);
    (scene, base)
}

/// texfrac's render changed while every check measures as stored (as when live peers
/// render the changed scene too): a regression, named on its own.
#[test]
fn a_changed_texfrac_render_is_a_regression_though_the_checks_hold() {
    let tmp = tempfile::tempdir().unwrap();
    let (scene, base) = written_baseline(tmp.path());
    let stored = base.join("q/texfrac.png");
    let img = Rgb8Image::load_png(&stored).unwrap();
    let (w, h) = (img.width(), img.height());
    let mut data = img.data().to_vec();
    // A block of 24 x 24 pixels (3.5% of the image), as a changed colour would make.
    for y in h / 2 - 12..h / 2 + 12 {
        for x in w / 2 - 12..w / 2 + 12 {
            data[3 * (y * w + x) as usize] ^= 0x40;
        }
    }
    Rgb8Image::new(w, h, data).write_png(&stored).unwrap();
    let r = run(
        &options(&scene, &base, false),
        &tmp.path().join("out"),
        &|_| {},
    )
    .unwrap();
    let case = &r.cases[0];
    assert!(case.checks.iter().all(|c| c.passed), "{:?}", case.checks);
    let b = case.baseline.as_ref().unwrap();
    assert_eq!(b.texfrac_changed_pixels, Some(576));
    assert_eq!(b.regressions.len(), 1, "{:?}", b.regressions);
    assert!(
        b.regressions[0].contains("differs from the stored one in 576 of 16384 pixels"),
        "{:?}",
        b.regressions
    );
    assert!(!r.passed());
}

/// A scene file edited since its baseline was written (a comment alone, which changes no
/// pixel) makes the baseline stale, with the command that writes it again; writing it
/// again keeps the stored values and images and records the new hash.
#[test]
fn an_edited_scene_makes_its_baseline_stale() {
    let tmp = tempfile::tempdir().unwrap();
    let (scene, base) = written_baseline(tmp.path());
    let mut text = std::fs::read_to_string(&scene).unwrap();
    text.push_str("# a comment\n");
    std::fs::write(&scene, &text).unwrap();
    let r = run(
        &options(&scene, &base, false),
        &tmp.path().join("out"),
        &|_| {},
    )
    .unwrap();
    let b = r.cases[0].baseline.as_ref().unwrap();
    assert!(b.stale && b.texfrac_changed_pixels == Some(0));
    let refresh = format!("--baseline {} --update-baseline", base.display());
    let why = &b.regressions[0];
    assert!(
        why.starts_with("stale baseline: changed since the baseline was written: q.toml (sha256 ")
            && why.ends_with(&refresh),
        "{why}"
    );
    assert!(!r.passed());
    let images = snapshot(&base.join("q"));
    run(
        &options(&scene, &base, true),
        &tmp.path().join("out"),
        &|_| {},
    )
    .unwrap();
    assert!(
        images == snapshot(&base.join("q")),
        "the stored images changed"
    );
    let r = run(
        &options(&scene, &base, false),
        &tmp.path().join("out"),
        &|_| {},
    )
    .unwrap();
    assert!(r.passed(), "{:?}", r.failures);
}

/// An image the scene reads is hashed with it: a changed texture makes the baseline stale.
#[test]
fn a_changed_input_file_makes_the_baseline_stale() {
    let tmp = tempfile::tempdir().unwrap();
    let (scene, base) = written_baseline(tmp.path());
    let tex = tmp.path().join("tex.png");
    Rgb8Image::new(4, 4, vec![128; 48]).write_png(&tex).unwrap();
    let text = std::fs::read_to_string(&scene).unwrap();
    let textured = format!(
        "{text}\n[material.extra]\ncolor = [0.5, 0.5, 0.5]\n\n[material.extra.texture]\ntype = \"image\"\npath = \"tex.png\"\n"
    );
    std::fs::write(&scene, textured).unwrap();
    run(
        &options(&scene, &base, true),
        &tmp.path().join("out"),
        &|_| {},
    )
    .unwrap();
    let json = std::fs::read_to_string(base.join("baseline.json")).unwrap();
    assert!(json.contains("\"path\": \"tex.png\""), "{json}");
    let mut red = vec![128; 48];
    red[0] = 255;
    Rgb8Image::new(4, 4, red).write_png(&tex).unwrap();
    let r = run(
        &options(&scene, &base, false),
        &tmp.path().join("out"),
        &|_| {},
    )
    .unwrap();
    let b = r.cases[0].baseline.as_ref().unwrap();
    assert!(b.stale, "{:?}", b.regressions);
    assert!(
        b.regressions[0].contains("tex.png (sha256 "),
        "{:?}",
        b.regressions
    );
}

/// Held against a baseline written at another size, the run stops with the sizes named.
#[test]
fn a_baseline_of_another_size_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let (scene, base) = written_baseline(tmp.path());
    let o = Options {
        size: Some(64),
        ..options(&scene, &base, false)
    };
    let e = run(&o, &tmp.path().join("out"), &|_| {}).unwrap_err();
    assert!(
        e.to_string()
            .contains("`q` is stored at 128 x 128, this run renders it at 64 x 64"),
        "{e}"
    );
    assert!(matches!(e, texfrac_crossval::Error::Baseline(_)));
}

/// A baseline of format 1 (no hashes) still passes an unchanged scene, and its stored
/// render still catches a changed colour.
#[test]
fn a_baseline_without_hashes_is_held_by_its_stored_render() {
    let tmp = tempfile::tempdir().unwrap();
    let (scene, base) = written_baseline(tmp.path());
    let json = base.join("baseline.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    v["format"] = serde_json::json!(1);
    v["cases"][0].as_object_mut().unwrap().remove("inputs");
    std::fs::write(&json, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let out = tmp.path().join("out");
    let r = run(&options(&scene, &base, false), &out, &|_| {}).unwrap();
    assert!(r.passed(), "{:?}", r.failures);
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(
        &scene,
        text.replacen("0.75, 0.08, 0.06", "0.2, 0.7, 0.3", 1),
    )
    .unwrap();
    let r = run(&options(&scene, &base, false), &out, &|_| {}).unwrap();
    let b = r.cases[0].baseline.as_ref().unwrap();
    assert!(!b.stale);
    assert!(
        b.regressions
            .iter()
            .any(|g| g.starts_with("texfrac's render differs from the stored one")),
        "{:?}",
        b.regressions
    );
}
