//! `texfrac terrain --tile` and `texfrac terrain check` as users meet them: tile sets that
//! are the same bytes on any thread count, exit codes, the checker catching a tile of
//! another seed, bad flags refused with nothing written, and a scene rendering a tile set.

use std::path::Path;
use std::process::{Command, Output};

fn texfrac(args: &[&str], dir: &Path, threads: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .current_dir(dir)
        .output()
        .expect("run texfrac")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

const TILES: &[&str] = &[
    "terrain", "--h", "0.8", "--levels", "8", "--seed", "2", "--tile", "64", "--lod", "1",
];

fn write(dir: &Path, out: &str, extra: &[&str], threads: &str) -> Output {
    let mut args = TILES.to_vec();
    args.extend(extra);
    args.extend(["--out", out]);
    texfrac(&args, dir, threads)
}

/// Every file of a folder, by relative name.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for level in std::fs::read_dir(dir).unwrap() {
        let p = level.unwrap().path();
        if p.is_dir() {
            out.extend(contents(&p).into_iter().map(|(n, b)| {
                (
                    format!("{}/{n}", p.file_name().unwrap().to_string_lossy()),
                    b,
                )
            }));
        } else {
            out.push((
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            ));
        }
    }
    out.sort();
    out
}

#[test]
fn tile_sets_are_the_same_bytes_on_any_thread_count_and_check_clean() {
    let dir = tempfile::tempdir().unwrap();
    let sets: [&[&str]; 6] = [
        &["--format", "png16"],
        &["--format", "tiff"],
        &["--format", "glb"],
        &["--format", "exr"],
        &["--format", "glb", "--glb-quantize", "--skirts", "0.01"],
        &[
            "--format",
            "tiff",
            "--crs",
            "EPSG:32633",
            "--origin",
            "500000,-20.5",
        ],
    ];
    for (k, extra) in sets.into_iter().enumerate() {
        let format = extra.join(" ");
        let (a, b) = (format!("set{k}-1"), format!("set{k}-2"));
        for (out, threads) in [(&a, "1"), (&b, "2")] {
            let o = write(dir.path(), out, extra, threads);
            assert!(o.status.success(), "{}", text(&o));
        }
        let files = contents(&dir.path().join(&a));
        assert_eq!(files.len(), 16 + 4 + 1, "{format}");
        assert_eq!(
            files,
            contents(&dir.path().join(&b)),
            "{format} differs between 1 and 2 threads"
        );
        let o = texfrac(&["terrain", "check", &a], dir.path(), "2");
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        assert!(
            text(&o).contains("20 tiles: 28 shared edges"),
            "{}",
            text(&o)
        );
        assert!(text(&o).contains("0 mismatched; "), "{}", text(&o));
    }
}

/// A tile written for another seed, swapped in: the check exits 1 and names it.
#[test]
fn the_check_fails_on_a_tile_of_another_terrain() {
    let dir = tempfile::tempdir().unwrap();
    for (out, seed) in [("good", "2"), ("other", "3")] {
        let mut args = TILES.to_vec();
        args[6] = seed;
        args.extend(["--out", out]);
        assert!(texfrac(&args, dir.path(), "2").status.success());
    }
    std::fs::copy(
        dir.path().join("other/L8/64_128.png"),
        dir.path().join("good/L8/64_128.png"),
    )
    .unwrap();
    let o = texfrac(&["terrain", "check", "good"], dir.path(), "2");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("L8/64_128.png"), "{}", text(&o));
    let o = texfrac(&["terrain", "check", "nowhere"], dir.path(), "2");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("nowhere/tiles.json"), "{}", text(&o));
}

#[test]
fn bad_tile_flags_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["--format", "jpeg"],
            "--format: unknown tile format `jpeg`",
        ),
        (&["--extent", "1", "0", "64", "64"], "--extent"),
        (&["--extent", "0", "0", "-4", "64"], "--extent"),
        (&["--height-range", "1", "0"], "--height-range"),
        (&["--lod", "9"], "--lod"),
        (
            &["--extent", "0", "0", "1073741824", "1073741824"],
            "--tile: 281474976710656 tiles",
        ),
        (
            &["--skirts", "0.1"],
            "--skirts: only glb tiles have it, not png16",
        ),
        (
            &["--glb-quantize", "--format", "obj"],
            "--glb-quantize: only glb",
        ),
        (
            &["--format", "glb", "--skirts", "-1"],
            "--skirts: the depth must be positive",
        ),
        (
            &["--format", "tiff", "--crs", "UTM33"],
            "--crs: expected EPSG:N, got `UTM33`",
        ),
        (
            &["--format", "tiff", "--crs", "EPSG:99"],
            "--crs: EPSG:99 is not",
        ),
        (
            &["--format", "exr", "--crs", "EPSG:32633"],
            "--crs: only tiff",
        ),
        (
            &["--format", "tiff", "--origin", "12"],
            "--origin: expected two numbers X,Z",
        ),
    ];
    for (extra, needle) in cases {
        let o = write(dir.path(), "set", extra, "2");
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", text(&o));
        assert!(text(&o).contains(needle), "{extra:?}: {}", text(&o));
        assert!(
            std::fs::read_dir(dir.path()).unwrap().next().is_none(),
            "{extra:?} left something"
        );
    }
    // An output named like a file, where a tile set is a folder.
    let o = write(dir.path(), "t.obj", &[], "2");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("takes no file extension (`.obj`)"),
        "{}",
        text(&o)
    );
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
    std::fs::create_dir(dir.path().join("used")).unwrap();
    std::fs::write(dir.path().join("used/mine.txt"), "x").unwrap();
    let o = write(dir.path(), "used", &[], "2");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("not empty"), "{}", text(&o));
}

/// With --sea-level the printed range is the flooded one.
#[test]
fn the_printed_range_is_after_the_flood() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec![
            "terrain",
            "--h",
            "0.8",
            "--levels",
            "6",
            "--sea-level",
            "0.05",
            "--out",
            "t.ply",
        ],
        vec![
            "terrain",
            "--h",
            "0.8",
            "--levels",
            "6",
            "--sea-level",
            "0.05",
            "--tile",
            "32",
            "--out",
            "set",
        ],
    ] {
        let o = texfrac(&args, dir.path(), "2");
        assert!(o.status.success(), "{}", text(&o));
        assert!(text(&o).contains("heights 0.0500 to"), "{}", text(&o));
    }
}

/// A scene naming a tile set renders it; the priority renderer and the exporters refuse
/// it by name.
#[test]
fn scenes_render_tile_sets_and_refuse_them_elsewhere() {
    let dir = tempfile::tempdir().unwrap();
    assert!(
        write(dir.path(), "set", &["--format", "exr", "--size", "2"], "2")
            .status
            .success()
    );
    let scene = r#"
[camera]
eye = [1.0, 1.5, 3.5]
look_at = [1.0, 0.0, 1.0]
fov_deg = 45.0
[render]
width = 64
height = 48
[[light]]
type = "directional"
direction = [-0.5, -1.0, -0.3]
[material.m]
[[object]]
name = "land"
shape = "terrain"
tiles = "set"
level = 7
material = "m"
"#;
    std::fs::write(dir.path().join("s.toml"), scene).unwrap();
    let o = texfrac(&["render", "s.toml", "--out", "a.png"], dir.path(), "2");
    assert!(o.status.success(), "{}", text(&o));
    let img = texfrac_framebuffer::Rgb8Image::load_png(&dir.path().join("a.png")).unwrap();
    assert_eq!((img.width(), img.height()), (64, 48));
    // glb tiles (heights from each node's base, quantised, with skirts) render too, and
    // as the EXR tiles do but for pixels on a height step's edge.
    let glb = [
        "--format",
        "glb",
        "--size",
        "2",
        "--glb-quantize",
        "--skirts",
        "0.05",
    ];
    assert!(write(dir.path(), "glb", &glb, "2").status.success());
    std::fs::write(
        dir.path().join("g.toml"),
        scene.replace("\"set\"", "\"glb\""),
    )
    .unwrap();
    let o = texfrac(&["render", "g.toml", "--out", "g.png"], dir.path(), "2");
    assert!(o.status.success(), "{}", text(&o));
    let g = texfrac_framebuffer::Rgb8Image::load_png(&dir.path().join("g.png")).unwrap();
    let differ = g
        .data()
        .chunks(3)
        .zip(img.data().chunks(3))
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differ < 64 * 48 / 50,
        "{differ} pixels differ from the EXR set's image"
    );
    for (args, needle) in [
        (
            &[
                "render",
                "s.toml",
                "--out",
                "b.png",
                "--renderer",
                "priority",
            ][..],
            "tile set",
        ),
        (&["export", "s.toml", "--pov", "b.pov"][..], "tile set"),
    ] {
        let o = texfrac(args, dir.path(), "2");
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(needle), "{args:?}: {}", text(&o));
        assert!(!dir.path().join("b.png").exists() && !dir.path().join("b.pov").exists());
    }
    std::fs::write(
        dir.path().join("bad.toml"),
        scene.replace("level = 7", "level = 5"),
    )
    .unwrap();
    let o = texfrac(&["render", "bad.toml", "--out", "c.png"], dir.path(), "2");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("object[0].level: the tile set") && text(&o).contains("has levels 8, 7"),
        "{}",
        text(&o)
    );
    assert!(!text(&o).contains("level: level"), "{}", text(&o));
    std::fs::write(
        dir.path().join("bad2.toml"),
        scene.replace("level = 7", "h = 0.5"),
    )
    .unwrap();
    let o = texfrac(&["render", "bad2.toml", "--out", "c.png"], dir.path(), "2");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("object[0].h"), "{}", text(&o));
}

/// Heights clamped to a range the user gave: the warning says to widen it, not to give it.
#[test]
fn the_clamping_warning_names_the_remedy() {
    let dir = tempfile::tempdir().unwrap();
    let o = write(dir.path(), "narrow", &["--height-range", "0", "0.001"], "2");
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("clamped to it (widen --height-range)"),
        "{}",
        text(&o)
    );
}

/// Two parts of one terrain written by separate runs with `--extent` and default settings
/// check as one set (their png16 quantisations are the terrain's, not the parts') and
/// render side by side in one scene.
#[test]
fn parts_written_apart_with_defaults_check_and_render_together() {
    let dir = tempfile::tempdir().unwrap();
    for (out, x0) in [("west", "0"), ("east", "128")] {
        let o = write(dir.path(), out, &["--extent", x0, "0", "128", "256"], "2");
        assert!(o.status.success(), "{}", text(&o));
    }
    let o = texfrac(&["terrain", "check", "west", "east"], dir.path(), "2");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("0 mismatched; "), "{}", text(&o));
    let scene = r#"
[camera]
eye = [0.5, 1.2, 2.2]
look_at = [0.5, 0.0, 0.5]
fov_deg = 45.0
[render]
width = 48
height = 32
[[light]]
type = "directional"
direction = [-0.5, -1.0, -0.3]
[material.m]
[[object]]
name = "west"
shape = "terrain"
tiles = "west"
material = "m"
[[object]]
name = "east"
shape = "terrain"
tiles = "east"
material = "m"
"#;
    std::fs::write(dir.path().join("parts.toml"), scene).unwrap();
    let o = texfrac(&["render", "parts.toml", "--out", "p.png"], dir.path(), "2");
    assert!(o.status.success(), "{}", text(&o));
    assert!(dir.path().join("p.png").exists());
}

/// glb parts written apart: by default each part's height step follows its own heights,
/// and the check says what to pass; given one `--height-range`, they share a step and
/// check as one set. Formats without codes refuse the range.
#[test]
fn glb_parts_given_one_height_range_check_together() {
    let dir = tempfile::tempdir().unwrap();
    let part = |out: &str, x0: &str, range: &[&str]| {
        let mut extra = vec![
            "--format", "glb", "--sigma", "40", "--extent", x0, "0", "64", "256",
        ];
        extra.extend(range);
        let o = write(dir.path(), out, &extra, "2");
        assert!(o.status.success(), "{}", text(&o));
    };
    // Neighbours, x 64 to 128 and 128 to 192.
    part("w", "64", &[]);
    part("e", "128", &[]);
    let o = texfrac(&["terrain", "check", "w", "e"], dir.path(), "2");
    let step = |d: &str| {
        texfrac_tiles::TileSetIndex::read(&dir.path().join(d))
            .unwrap()
            .height_step
            .unwrap()
    };
    assert_ne!(
        step("w"),
        step("e"),
        "these parts' heights ask for other steps"
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("write every part with the same `--height-range LO HI`"),
        "{}",
        text(&o)
    );
    part("w2", "64", &["--height-range", "-300", "300"]);
    part("e2", "128", &["--height-range", "-300", "300"]);
    assert_eq!(step("w2"), step("e2"));
    let o = texfrac(&["terrain", "check", "w2", "e2"], dir.path(), "2");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("0 mismatched; "), "{}", text(&o));
    let o = write(
        dir.path(),
        "x",
        &["--format", "exr", "--height-range", "0", "1"],
        "2",
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("only png16 and glb tiles have it"),
        "{}",
        text(&o)
    );
}
