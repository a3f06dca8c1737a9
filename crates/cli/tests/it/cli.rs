//! The `texfrac` command line as users and scripts meet it: outputs, exit codes, and no
//! output file at all when the input is bad.

use std::path::Path;
use std::process::{Command, Output};

use texfrac_framebuffer::Rgb8Image;

fn texfrac(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run texfrac")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

use crate::common::files_in;

#[test]
fn figures_writes_every_figure_at_512() {
    let dir = tempfile::tempdir().unwrap();
    let o = texfrac(&["figures", "--out", "figs", "--exr"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let mut want = Vec::new();
    for f in texfrac_scene::FIGURES {
        let img =
            Rgb8Image::load_png(&dir.path().join("figs").join(format!("{}.png", f.name))).unwrap();
        assert_eq!((img.width(), img.height()), (512, 512), "{}", f.name);
        want.push(format!("{}.exr", f.name));
        want.push(format!("{}.png", f.name));
    }
    // The plots (the binary's `plots::PLOTS`, out of a test's reach).
    for name in ["fbm", "mandelbrot"] {
        let img =
            Rgb8Image::load_png(&dir.path().join("figs").join(format!("{name}.png"))).unwrap();
        assert_eq!((img.width(), img.height()), (512, 512), "{name}");
        want.push(format!("{name}.png"));
    }
    plots_draw_what_they_say(&dir.path().join("figs"));
    want.sort();
    for name in [
        "quadrics",
        "texture-cylinder",
        "bump-sphere",
        "bezier",
        "terrain",
        "fbm",
        "mandelbrot",
    ] {
        assert!(
            want.contains(&format!("{name}.png")),
            "the paper's {name} figure is missing"
        );
    }
    assert_eq!(files_in(&dir.path().join("figs")), want);
}

/// The fBm plot has ink in each of its five bands, more (a longer trace) the rougher the
/// band's h; the Mandelbrot plot's main cardioid is black (in the set), its corner is not.
fn plots_draw_what_they_say(figs: &Path) {
    let fbm = Rgb8Image::load_png(&figs.join("fbm.png")).unwrap();
    // At 512 the labels take the first 104 columns; a band is 102 rows, its rule on top.
    let band = 512 / 5;
    let ink: Vec<usize> = (0..5)
        .map(|b| {
            (b * band + 8..(b + 1) * band - 8)
                .flat_map(|y| (104..508).map(move |x| (x, y)))
                .filter(|&(x, y)| fbm.pixel(x, y)[0] < 26)
                .count()
        })
        .collect();
    assert!(ink.windows(2).all(|w| w[0] > w[1]), "{ink:?}");
    let m = Rgb8Image::load_png(&figs.join("mandelbrot.png")).unwrap();
    assert_eq!(m.pixel(296, 256), [0; 3]);
    assert_ne!(m.pixel(0, 0), [0; 3]);
}

#[test]
fn scene_prints_a_file_that_renders() {
    let dir = tempfile::tempdir().unwrap();
    // The list: every caption starts in one column, two spaces past the longest name.
    let o = texfrac(&["scene"], dir.path());
    let list = String::from_utf8(o.stdout).unwrap();
    let longest = texfrac_scene::FIGURES
        .iter()
        .map(|f| f.name.len())
        .max()
        .unwrap();
    for (line, f) in list.lines().zip(texfrac_scene::FIGURES) {
        assert_eq!(line.find(f.caption), Some(longest + 2), "{list}");
    }
    let o = texfrac(&["scene", "quadrics"], dir.path());
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("[camera]") && text.contains("shape = \"cone\""));
    std::fs::write(
        dir.path().join("my.toml"),
        text.replace("0.75, 0.08, 0.06", "0.9, 0.8, 0.1"),
    )
    .unwrap();
    let o = texfrac(
        &[
            "render", "my.toml", "--out", "my.png", "--exr", "my.exr", "--width", "64", "--height",
            "48", "--spp", "4",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let img = Rgb8Image::load_png(&dir.path().join("my.png")).unwrap();
    assert_eq!((img.width(), img.height()), (64, 48));
    assert!(dir.path().join("my.exr").is_file());
    let o = texfrac(
        &[
            "render",
            "my.toml",
            "--out",
            "prio.png",
            "--width",
            "64",
            "--height",
            "48",
            "--renderer",
            "priority",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("visible priority"), "{}", stderr(&o));
    let prio = Rgb8Image::load_png(&dir.path().join("prio.png")).unwrap();
    let rt = texfrac(
        &[
            "render", "my.toml", "--out", "rt.png", "--width", "64", "--height", "48",
        ],
        dir.path(),
    );
    assert!(rt.status.success());
    let rt = Rgb8Image::load_png(&dir.path().join("rt.png")).unwrap();
    let d = prio.diff(&rt).unwrap();
    assert!(
        d.fraction_over(8) < 0.1,
        "the two renderers agree roughly even at 64x48: {}",
        d.fraction_over(8)
    );
    let list = texfrac(&["scene"], dir.path());
    assert!(String::from_utf8_lossy(&list.stdout).contains("quadrics"));
}

/// Each bad input exits 2, says what is wrong where, and leaves no file behind.
#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = texfrac(&["scene", "quadrics"], dir.path()).stdout;
    let scene = String::from_utf8(scene).unwrap();
    std::fs::write(
        dir.path().join("neg.toml"),
        scene.replace("radius = 1.0", "radius = -1.0"),
    )
    .unwrap();
    std::fs::write(dir.path().join("ok.toml"), &scene).unwrap();
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["render", "neg.toml", "--out", "o.png", "--exr", "o.exr"],
            &["neg.toml:", "object[0].radius", "positive"],
        ),
        (
            &["render", "missing.toml", "--out", "o.png"],
            &["missing.toml", "cannot read"],
        ),
        (
            &["render", "ok.toml", "--out", "o.png", "--width", "100000"],
            &["--width", "16384"],
        ),
        (
            &["render", "ok.toml", "--out", "o.png", "--spp", "0"],
            &["--spp", "between 1"],
        ),
        (&["render", "ok.toml", "--out", "o.jpg"], &["--out", ".png"]),
        (
            &["render", "ok.toml", "--out", "o.png", "--exr", "o.tif"],
            &["--exr", ".exr"],
        ),
        (
            &["render", "ok.toml", "--out", "no/such/dir/o.png"],
            &["no/such/dir", "does not exist"],
        ),
        (&["render", "ok.toml"], &["--out"]),
        (&["scene", "torus"], &["torus", "quadrics"]),
        (&["figures", "--out", "figs", "--spp", "0"], &["--spp"]),
        (&["bogus"], &["bogus"]),
        (
            &[
                "render",
                "ok.toml",
                "--out",
                "o.png",
                "--renderer",
                "raster",
            ],
            &["raster"],
        ),
    ];
    for (args, needles) in cases {
        let o = texfrac(args, dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{args:?}: `{n}` not in: {err}");
        }
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(
            files_in(dir.path()),
            ["neg.toml", "ok.toml"],
            "{args:?} left files"
        );
    }
}

#[test]
fn fbm_writes_the_samples_the_library_makes() {
    let dir = tempfile::tempdir().unwrap();
    let o = texfrac(
        &[
            "fbm", "--h", "0.7", "--levels", "12", "--seed", "3", "--out", "f.csv",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("f.csv")).unwrap();
    let values: Vec<f64> = text.lines().map(|l| l.parse().unwrap()).collect();
    let want =
        texfrac_fractal::midpoint_1d(12, 0.7, 1.0, texfrac_fractal::Schedule::Exact, 3).unwrap();
    assert_eq!(
        values, want,
        "CSV must round-trip the library's values bit for bit"
    );

    let o = texfrac(
        &[
            "fbm", "--h", "0.4", "--levels", "5", "--dim", "2", "--method", "spectral", "--out",
            "g.csv",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("g.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 33);
    assert!(rows.iter().all(|r| r.len() == 33));
    let want = texfrac_fractal::spectral_2d(5, 0.4, 1.0, 0).unwrap();
    assert_eq!(rows.concat(), want);

    let o = texfrac(
        &[
            "fbm", "--h", "0.3", "--levels", "6", "--method", "exact", "--out", "e.csv",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("e.csv"))
            .unwrap()
            .lines()
            .count(),
        65
    );
}

#[test]
fn terrain_writes_obj_and_ply_deterministically() {
    let dir = tempfile::tempdir().unwrap();
    let run = |out: &str, threads: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_texfrac"))
            .args([
                "terrain", "--h", "0.8", "--levels", "6", "--seed", "1", "--out", out,
            ])
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(dir.path().join(out)).unwrap()
    };
    let a = run("a.obj", "1");
    assert_eq!(a, run("b.obj", "2"), "OBJ differs between 1 and 2 threads");
    assert_eq!(run("a.ply", "1"), run("b.ply", "2"));
    let text = String::from_utf8(a).unwrap();
    let count = |p: &str| text.lines().filter(|l| l.starts_with(p)).count();
    assert_eq!(
        (count("v "), count("vn "), count("f ")),
        (65 * 65, 65 * 65, 2 * 64 * 64)
    );
}

#[test]
fn fbm_and_terrain_bad_input_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["fbm", "--h", "1.0", "--levels", "4", "--out", "x.csv"],
            "--h",
        ),
        (
            &["fbm", "--h", "0.5", "--levels", "25", "--out", "x.csv"],
            "24",
        ),
        (
            &[
                "fbm", "--h", "0.5", "--levels", "13", "--dim", "2", "--out", "x.csv",
            ],
            "12",
        ),
        (
            &[
                "fbm", "--h", "0.5", "--levels", "4", "--sigma", "-1", "--out", "x.csv",
            ],
            "--sigma",
        ),
        (
            &["fbm", "--h", "0.5", "--levels", "4", "--out", "x.txt"],
            ".csv",
        ),
        (
            &[
                "fbm", "--h", "0.5", "--levels", "4", "--dim", "2", "--method", "exact", "--out",
                "x.csv",
            ],
            "spectral",
        ),
        (
            &[
                "fbm",
                "--h",
                "0.5",
                "--levels",
                "4",
                "--method",
                "exact",
                "--schedule",
                "paper",
                "--out",
                "x.csv",
            ],
            "--schedule",
        ),
        (
            &[
                "fbm", "--h", "0.5", "--levels", "4", "--method", "spectral", "--out", "x.csv",
            ],
            "--method: spectral synthesis makes 2-D grids: set dim to 2",
        ),
        (
            &["terrain", "--h", "0.5", "--levels", "13", "--out", "x.obj"],
            "12",
        ),
        (
            &["terrain", "--h", "0", "--levels", "4", "--out", "x.obj"],
            "--h",
        ),
        (
            &["terrain", "--h", "0.5", "--levels", "4", "--out", "x.stl"],
            ".obj or .ply",
        ),
        (
            &[
                "terrain", "--h", "0.5", "--levels", "4", "--size", "-2", "--out", "x.ply",
            ],
            "--size",
        ),
        (
            &[
                "terrain",
                "--h",
                "0.5",
                "--levels",
                "4",
                "--sea-level",
                "inf",
                "--out",
                "x.ply",
            ],
            "--sea-level",
        ),
        (
            &[
                "terrain",
                "--h",
                "0.5",
                "--levels",
                "4",
                "--out",
                "missing/x.ply",
            ],
            "does not exist",
        ),
    ];
    for (args, needle) in cases {
        let o = texfrac(args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert!(files_in(dir.path()).is_empty(), "{args:?} left a file");
    }
}

/// The same scene gives the same PNG and EXR bytes on one thread and on two, for both
/// renderers (ray tracing at 4 jittered samples, visible priority).
#[test]
fn renders_are_identical_whatever_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    for fig in ["textured", "bezier"] {
        let toml = texfrac_scene::figure(fig).unwrap().toml;
        std::fs::write(dir.path().join("s.toml"), toml).unwrap();
        let run = |threads: &str| {
            let o = Command::new(env!("CARGO_BIN_EXE_texfrac"))
                .args([
                    "render", "s.toml", "--out", "a.png", "--exr", "a.exr", "--width", "160",
                    "--height", "120", "--spp", "4",
                ])
                .env("RAYON_NUM_THREADS", threads)
                .current_dir(dir.path())
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", stderr(&o));
            (
                std::fs::read(dir.path().join("a.png")).unwrap(),
                std::fs::read(dir.path().join("a.exr")).unwrap(),
            )
        };
        let one = run("1");
        assert!(
            one == run("2"),
            "{fig}: output differs between 1 and 2 threads"
        );
        assert!(one == run("2"), "{fig}: output differs between runs");
    }
}

/// A check that was asked for is never skipped silently: without Embree in the build,
/// with checks this version lacks, or with none named, `verify` says so and fails.
#[test]
fn verify_refuses_what_it_cannot_check() {
    let dir = tempfile::tempdir().unwrap();
    let o = texfrac(&["verify"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--embree"), "{}", stderr(&o));
    // A Python without Mitsuba (here: none at all): exit 2 with the set-up step, before
    // anything runs or is written (Embree included).
    for args in [
        &["verify", "--mitsuba"][..],
        &["verify", "--embree", "--mitsuba"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_texfrac"))
            .args(args)
            .current_dir(dir.path())
            .env("TEXFRAC_PYTHON", dir.path().join("no-python"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains("tools/setup-python"), "{}", stderr(&o));
        assert!(files_in(dir.path()).is_empty());
    }
    let o = texfrac(&["verify", "--povray", "--figure", "nosuch"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no figure named `nosuch`"),
        "{}",
        stderr(&o)
    );
    assert!(files_in(dir.path()).is_empty());
    // POV-Ray: where it is installed (tools/test installs it) the check runs and writes its
    // report; where not, exit 2 says how to install it.
    let o = texfrac(
        &[
            "verify", "--povray", "--quick", "--figure", "quadrics", "--report", "p",
        ],
        dir.path(),
    );
    match o.status.code() {
        Some(2) => {
            assert!(
                stderr(&o).contains("apt-get install povray"),
                "{}",
                stderr(&o)
            );
            assert!(files_in(dir.path()).is_empty());
        }
        Some(0) => {
            let report = std::fs::read_to_string(dir.path().join("p/report.json")).unwrap();
            assert!(report.contains("\"quadrics\""), "{report}");
            assert!(dir.path().join("p/report.html").exists());
            assert!(dir.path().join("p/quadrics/povray-flip.png").exists());
            std::fs::remove_dir_all(dir.path().join("p")).unwrap();
        }
        other => panic!("exit {other:?}: {}", stderr(&o)),
    }
    // Built without the `embree` feature (as `cargo test` builds it), --embree explains
    // how to get it; built with it, the quick check runs and writes its report.
    let o = texfrac(
        &["verify", "--embree", "--quick", "--report", "r"],
        dir.path(),
    );
    match o.status.code() {
        Some(2) => {
            assert!(stderr(&o).contains("tools/setup-embree"), "{}", stderr(&o));
            assert!(files_in(dir.path()).is_empty());
        }
        Some(0) => assert!(dir.path().join("r/report.json").exists()),
        other => panic!("exit {other:?}: {}", stderr(&o)),
    }
}

#[test]
fn export_writes_both_renderers_scenes_with_their_files() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("m")).unwrap();
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scene/figures/textured.toml"
    );
    let o = texfrac(
        &["export", scene, "--pov", "t.pov", "--mitsuba", "m/t.xml"][..],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let pov = std::fs::read_to_string(dir.path().join("t.pov")).unwrap();
    // The brick image and both height tables travel as 16-bit PNGs beside the scene.
    for img in ["t-o0-texture.png", "t-o0-height.png", "t-o1-height.png"] {
        assert!(pov.contains(img), "{img} not named in the scene");
        assert!(dir.path().join(img).exists(), "{img} not written");
    }
    assert!(
        pov.contains("disc {"),
        "the textured cone's caps are plain discs"
    );
    let xml = std::fs::read_to_string(dir.path().join("m/t.xml")).unwrap();
    assert!(xml.contains("type=\"aov\""));
    assert!(dir.path().join("m/o0-0.ply").exists());
    let o = texfrac(
        &["export", scene, "--mitsuba", "d.xml", "--mitsuba-diffuse"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let xml = std::fs::read_to_string(dir.path().join("d.xml")).unwrap();
    assert!(xml.contains("type=\"bumpmap\"") && xml.contains("type=\"point\""));
    assert!(
        dir.path().join("o1-bump.exr").exists(),
        "the sphere's bump bitmap"
    );
}

/// What the POV-Ray exporter used to refuse is expressed: a 240-degree textured cylinder
/// with one cap, mirror wrapping, a textured glass, a bumped Bezier surface, a textured
/// infinite plane and a textured mesh; and `--width`/`--height` reach both exports.
#[test]
fn export_expresses_every_feature_of_the_format() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("s.toml"),
        "[camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 40.0\n\
         [material.glass]\ntransmit = 0.8\n[material.glass.texture]\ntype = \"checker\"\nwrap = \"mirror\"\n\
         [material.bumpy.texture]\ntype = \"grid\"\n[material.bumpy.bump]\ntype = \"sine\"\nk1 = 0.6\nk2 = 4.0\n\
         [[object]]\nname = \"ball\"\nshape = \"sphere\"\nradius = 1.0\nmaterial = \"glass\"\n\
         [[object]]\nname = \"sheet\"\nshape = \"bezier\"\npath = \"builtin:wavy-sheet.patches\"\n\
         material = \"bumpy\"\n\
         [[object]]\nname = \"arc\"\nshape = \"cylinder\"\naxis = [0.0, 1.0, 0.0]\nradius = 1.0\n\
         caps = \"top\"\ntheta_deg = [0.0, 240.0]\nmaterial = \"bumpy\"\n\
         [[object]]\nname = \"floor\"\nshape = \"plane\"\nmaterial = \"glass\"\n\
         [[object]]\nname = \"tri\"\nshape = \"mesh\"\npath = \"m.obj\"\nmaterial = \"bumpy\"\n",
    )
    .unwrap();
    let o = texfrac(
        &[
            "export",
            "s.toml",
            "--pov",
            "s.pov",
            "--mitsuba",
            "s.xml",
            "--width",
            "320",
            "--height",
            "200",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let pov = std::fs::read_to_string(dir.path().join("s.pov")).unwrap();
    assert!(
        pov.contains("clipped_by { union {"),
        "240 degrees: a union of half-spaces"
    );
    assert!(
        pov.contains("rgbt <") && pov.contains("no_image no_reflection"),
        "glass"
    );
    assert!(pov.contains("uv_mapping"), "the textured Bezier surface");
    assert!(
        pov.contains("right x*1.6 "),
        "--width/--height set the aspect"
    );
    let xml = std::fs::read_to_string(dir.path().join("s.xml")).unwrap();
    assert!(xml.contains("name=\"width\" value=\"320\"") && xml.contains("type=\"rectangle\""));
}

/// Found by the mutation test with a new seed: an infinite plane in a visible-priority
/// scene was refused at render time without the file position.
#[test]
fn an_infinite_plane_in_a_priority_scene_is_refused_with_its_position() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("p.toml"),
        "[camera]\neye = [0.0, 1.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 40.0\n\
         [render]\nrenderer = \"priority\"\n\
         [[object]]\nname = \"ground\"\nshape = \"plane\"\n",
    )
    .unwrap();
    let o = texfrac(&["render", "p.toml", "--out", "p.png"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("p.toml:") && err.contains("finite planes"),
        "{err}"
    );
    assert!(
        err.trim_start_matches("texfrac: error: p.toml")
            .starts_with(':'),
        "FILE:LINE:COL expected: {err}"
    );
    assert!(!dir.path().join("p.png").exists());
}
