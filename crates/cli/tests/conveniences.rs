//! What a scene-file user expects of the command line: a scene from standard input, an
//! EXR without a PNG, `--quiet`, SIGTERM handled like Ctrl-C, a reader that stops early,
//! and `verify` on scene files from any folder, held against a baseline and written as
//! JUnit XML.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

mod common;
use common::files_in;

fn texfrac(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args(args)
        .current_dir(dir)
        .env_remove("TEXFRAC_PYTHON")
        .output()
        .expect("run texfrac")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const QUADRICS: fn() -> &'static str = || texfrac_scene::figure("quadrics").unwrap().toml;

#[test]
fn render_reads_the_scene_from_standard_input_and_writes_an_exr_alone() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args([
            "render", "-", "--exr", "a.exr", "--width", "24", "--height", "16",
        ])
        .current_dir(dir.path())
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(QUADRICS().as_bytes())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("<stdin>: 24x16"), "{}", stderr(&o));
    assert_eq!(files_in(dir.path()), ["a.exr"]);
    let (w, h, ch) = texfrac_framebuffer::read_exr_channels(&dir.path().join("a.exr")).unwrap();
    assert_eq!((w, h), (24, 16));
    assert!(ch.contains_key("Z") && ch.contains_key("R"));

    // A bad scene on standard input is named as such, with its line.
    let mut child = Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args(["render", "-", "--out", "b.png"])
        .current_dir(dir.path())
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let bad = QUADRICS().replacen("radius = 1.0", "radius = -1.0", 1);
    child
        .stdin
        .take()
        .unwrap()
        .write_all(bad.as_bytes())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("<stdin>:59:10: object[0].radius"),
        "{}",
        stderr(&o)
    );
    assert_eq!(files_in(dir.path()), ["a.exr"]);

    let o = texfrac(&["render", "x.toml"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--out FILE.png and/or --exr FILE.exr"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn quiet_silences_the_wrote_and_timing_lines() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("q.toml"), QUADRICS()).unwrap();
    let args = [
        "render", "q.toml", "--out", "q.png", "--width", "16", "--height", "16",
    ];
    let loud = texfrac(&args, dir.path());
    assert!(stderr(&loud).contains("wrote q.png"), "{}", stderr(&loud));
    let quiet = texfrac(&[&args[..], &["--quiet"]].concat(), dir.path());
    assert!(quiet.status.success());
    assert_eq!(stderr(&quiet), "");
    // Errors still speak.
    let o = texfrac(
        &["render", "nope.toml", "--out", "n.png", "--quiet"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nope.toml"));
}

/// `texfrac scene textured | head`: the reader goes away before texfrac writes; texfrac
/// ends quietly (it panicked with `failed printing to stdout: Broken pipe`).
#[test]
fn a_reader_that_stops_early_is_not_an_error() {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args(["scene", "textured"])
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
}

/// SIGTERM stops a render as Ctrl-C does: exit 130, nothing written.
#[test]
fn sigterm_stops_a_render_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("q.toml"), QUADRICS()).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args([
            "render", "q.toml", "--out", "q.png", "--spp", "256", "--quiet",
        ])
        .current_dir(dir.path())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    assert_eq!(files_in(dir.path()), ["q.toml"]);
}

/// `verify` on a scene file in another folder, peers standing in from a baseline made
/// of the stored quadrics renders: the baseline is written, held against (exit 0), and a
/// degraded scene fails it (exit 1) in the report, on stdout and in the JUnit XML.
#[test]
fn verify_holds_scene_files_against_a_baseline_and_writes_junit() {
    let tmp = tempfile::tempdir().unwrap();
    let (project, elsewhere) = (tmp.path().join("project"), tmp.path().join("elsewhere"));
    let stored = project.join("baseline/quadrics");
    std::fs::create_dir_all(&stored).unwrap();
    std::fs::create_dir_all(project.join("scenes")).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reference/quadrics");
    for (from, to) in [
        ("povray-128.png", "povray.png"),
        ("mitsuba-aov-128.exr", "mitsuba-aov.exr"),
        ("mitsuba-diffuse-128.exr", "mitsuba-diffuse.exr"),
    ] {
        std::fs::copy(reference.join(from), stored.join(to)).unwrap();
    }
    let scene = project.join("scenes/quadrics.toml");
    std::fs::write(&scene, QUADRICS()).unwrap();
    let (scenes, base) = (project.join("scenes"), project.join("baseline"));
    let run = |extra: &[&str]| {
        let mut args = vec![
            "verify",
            scenes.to_str().unwrap(),
            "--baseline",
            base.to_str().unwrap(),
            "--size",
            "128",
            "--report",
            "out",
            "--quiet",
        ];
        args.extend(extra);
        texfrac(&args, &elsewhere)
    };
    let o = run(&["--update-baseline"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(base.join("baseline.json").exists());
    let o = run(&["--junit", "j.xml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let junit = std::fs::read_to_string(elsewhere.join("j.xml")).unwrap();
    assert!(
        junit.contains("<testsuite name=\"quadrics\" tests=\"6\" failures=\"0\""),
        "{junit}"
    );

    std::fs::write(
        &scene,
        QUADRICS().replacen("radius = 1.0\n", "radius = 1.001\n", 1),
    )
    .unwrap();
    let o = run(&["--junit", "j.xml"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("baseline: 4 regressions"));
    assert!(
        stderr(&o).contains("quadrics: mitsuba_depth_p99 = "),
        "{}",
        stderr(&o)
    );
    let junit = std::fs::read_to_string(elsewhere.join("j.xml")).unwrap();
    assert!(
        junit.contains("failures=\"4\"") && junit.contains("<failure"),
        "{junit}"
    );
    let report = std::fs::read_to_string(elsewhere.join("out/report.json")).unwrap();
    assert!(report.contains("\"regressions\""));
}
