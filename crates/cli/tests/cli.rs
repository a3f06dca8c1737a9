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

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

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
    want.sort();
    for name in ["quadrics", "texture-cylinder", "bump-sphere"] {
        assert!(
            want.contains(&format!("{name}.png")),
            "the paper's {name} figure is missing"
        );
    }
    assert_eq!(files_in(&dir.path().join("figs")), want);
}

#[test]
fn scene_prints_a_file_that_renders() {
    let dir = tempfile::tempdir().unwrap();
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
