//! What a scene-file user expects of the command line: a scene from standard input, an
//! EXR without a PNG, `--quiet`, SIGTERM handled like Ctrl-C, a reader that stops early,
//! and `verify` on scene files from any folder, held against a baseline and written as
//! JUnit XML.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use crate::common::files_in;
use texfrac_framebuffer::Rgb8Image;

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
    store_quadrics_renders(&stored);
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
    // The edit makes the baseline stale, changes texfrac's render and worsens four checks:
    // each is a line on stdout.
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("baseline: 6 regressions"), "{stdout}");
    assert!(
        stdout.contains(
            "baseline: stale baseline: changed since the baseline was written: quadrics.toml"
        ) && stdout.contains("baseline: texfrac's render differs from the stored one in "),
        "{stdout}"
    );
    assert!(
        stderr(&o).contains("quadrics: mitsuba_depth_p99 = "),
        "{}",
        stderr(&o)
    );
    let junit = std::fs::read_to_string(elsewhere.join("j.xml")).unwrap();
    assert!(
        junit.contains("failures=\"6\"") && junit.contains("<failure"),
        "{junit}"
    );
    let report = std::fs::read_to_string(elsewhere.join("out/report.json")).unwrap();
    assert!(report.contains("\"regressions\""));
}

/// Puts the stored 128 x 128 quadrics renders of POV-Ray and Mitsuba (reference/quadrics/)
/// in `stored` under the names a baseline gives them.
fn store_quadrics_renders(stored: &Path) {
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reference/quadrics");
    for (from, to) in [
        ("povray-128.png", "povray.png"),
        ("mitsuba-aov-128.exr", "mitsuba-aov.exr"),
        ("mitsuba-diffuse-128.exr", "mitsuba-diffuse.exr"),
    ] {
        std::fs::copy(reference.join(from), stored.join(to)).unwrap();
    }
}

/// A project folder with the quadrics scene and a baseline made of the stored quadrics
/// renders (so no peer runs); returns the project's folder.
fn project_with_baseline(tmp: &Path) -> std::path::PathBuf {
    let project = tmp.join("project");
    let stored = project.join("baseline/quadrics");
    std::fs::create_dir_all(&stored).unwrap();
    std::fs::create_dir_all(project.join("scenes")).unwrap();
    store_quadrics_renders(&stored);
    std::fs::write(project.join("scenes/quadrics.toml"), QUADRICS()).unwrap();
    let o = texfrac(
        &[
            "verify",
            "scenes",
            "--baseline",
            "baseline",
            "--size",
            "128",
            "--update-baseline",
            "--report",
            "target/update",
            "--quiet",
        ],
        &project,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    project
}

/// A report folder holds the latest run's files only, `--junit` makes its own folder
/// (inside the report folder, as docs/ci.md lays them out), a folder that is not a report
/// is refused untouched, and a baseline of another size is exit 2 with both sizes.
#[test]
fn verify_replaces_its_report_folder_and_makes_the_junit_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let project = project_with_baseline(tmp.path());
    let gate = |extra: &[&str]| {
        let mut args = vec![
            "verify",
            "scenes",
            "--baseline",
            "baseline",
            "--size",
            "128",
            "--quiet",
        ];
        args.extend(extra);
        texfrac(&args, &project)
    };
    let report = [
        "--report",
        "target/rep",
        "--junit",
        "target/rep/ci/junit.xml",
    ];
    let o = gate(&report);
    assert!(o.status.success(), "{}", stderr(&o));
    let rep = project.join("target/rep");
    assert!(rep.join("ci/junit.xml").exists() && rep.join("report.json").exists());
    std::fs::write(rep.join("quadrics/left-over.png"), b"old").unwrap();
    std::fs::create_dir_all(rep.join("gone-scene")).unwrap();
    let o = gate(&report);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        files_in(&rep),
        ["ci", "quadrics", "report.html", "report.json"]
    );
    assert!(!rep.join("quadrics/left-over.png").exists());
    assert!(
        !files_in(&project.join("target"))
            .iter()
            .any(|f| f.contains("staging")),
        "{:?}",
        files_in(&project.join("target"))
    );

    let mine = project.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), b"keep").unwrap();
    let o = gate(&["--report", "mine"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--report mine: holds files that are not a texfrac report"));
    assert_eq!(files_in(&mine), ["notes.txt"]);

    let o = texfrac(
        &[
            "verify",
            "scenes",
            "--baseline",
            "baseline",
            "--size",
            "96",
            "--report",
            "target/rep",
        ],
        &project,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`quadrics` is stored at 128 x 128, this run renders it at 96 x 96"),
        "{}",
        stderr(&o)
    );
    assert!(
        rep.join("ci/junit.xml").exists(),
        "a refused run replaced the report"
    );
}

/// Runs texfrac with stdout and stderr going to pipes whose reading ends are closed
/// before it writes anything, and returns its exit code.
fn with_closed_pipes(args: &[&str], dir: &Path) -> Option<i32> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args(args)
        .current_dir(dir)
        .env_remove("TEXFRAC_PYTHON")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    drop(child.stderr.take());
    child.wait().unwrap().code()
}

/// With stdout and stderr closed (`texfrac ... 2>&1 | head -1`), render, verify and
/// terrain still write their files and exit as they would have.
#[test]
fn closed_output_pipes_change_neither_the_files_nor_the_exit() {
    let tmp = tempfile::tempdir().unwrap();
    let project = project_with_baseline(tmp.path());
    let code = with_closed_pipes(
        &["render", "scenes/quadrics.toml", "--out", "o.png"],
        &project,
    );
    assert_eq!(code, Some(0));
    assert!(Rgb8Image::load_png(&project.join("o.png")).is_ok());
    let verify = [
        "verify",
        "scenes",
        "--baseline",
        "baseline",
        "--size",
        "128",
        "--report",
        "rep",
        "--junit",
        "rep/junit.xml",
    ];
    assert_eq!(with_closed_pipes(&verify, &project), Some(0));
    assert!(project.join("rep/report.json").exists() && project.join("rep/junit.xml").exists());
    // A regression is still exit 1, its report still written.
    std::fs::write(
        project.join("scenes/quadrics.toml"),
        QUADRICS().replacen("radius = 1.0\n", "radius = 1.001\n", 1),
    )
    .unwrap();
    std::fs::remove_dir_all(project.join("rep")).unwrap();
    assert_eq!(with_closed_pipes(&verify, &project), Some(1));
    assert!(project.join("rep/report.json").exists() && project.join("rep/junit.xml").exists());
    let terrain = [
        "terrain", "--h", "0.8", "--levels", "5", "--seed", "1", "--out", "t.obj",
    ];
    assert_eq!(with_closed_pipes(&terrain, &project), Some(0));
    let tiles = [
        "terrain", "--h", "0.8", "--levels", "5", "--seed", "1", "--tile", "16", "--out", "tiles",
    ];
    assert_eq!(with_closed_pipes(&tiles, &project), Some(0));
    assert!(project.join("t.obj").exists() && project.join("tiles/tiles.json").exists());
}

/// A scene one exporter refuses (a tile set, for Mitsuba) is "not compared" for that peer,
/// in the report, on stdout and as `<skipped>` in JUnit, and the run writes everything;
/// with `--strict` it fails. Where Mitsuba is not installed, exit 2 says so.
#[test]
fn a_scene_one_peer_refuses_is_not_compared_there() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let o = texfrac(
        &[
            "terrain", "--h", "0.8", "--levels", "5", "--seed", "1", "--tile", "16", "--out",
            "tiles", "--quiet",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(
        dir.join("land.toml"),
        "[camera]\neye = [0.5, 1.5, 2.0]\nlook_at = [0.5, 0.0, 0.5]\nfov_deg = 40.0\n\
         [render]\nwidth = 32\nheight = 32\n\
         [[light]]\ntype = \"directional\"\ndirection = [-0.6, -0.8, -0.3]\n\
         [[object]]\nname = \"land\"\nshape = \"terrain\"\ntiles = \"tiles\"\n",
    )
    .unwrap();
    let run = |strict: bool| {
        let mut args = vec![
            "verify",
            "land.toml",
            "--mitsuba",
            "--report",
            "rep",
            "--junit",
            "rep/junit.xml",
        ];
        if strict {
            args.push("--strict");
        }
        texfrac(&args, dir)
    };
    let o = run(false);
    if o.status.code() == Some(2) && stderr(&o).contains("texfrac: error: Mitsuba: ") {
        eprintln!("Mitsuba is not installed here: {}", stderr(&o));
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("Mitsuba: not compared: "), "{stdout}");
    let junit = std::fs::read_to_string(dir.join("rep/junit.xml")).unwrap();
    assert!(
        junit.contains("<skipped message=\"Mitsuba: not compared"),
        "{junit}"
    );
    assert!(dir.join("rep/report.html").exists() && dir.join("rep/land/texfrac.png").exists());
    let o = run(true);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("(--strict)"), "{}", stderr(&o));
}
