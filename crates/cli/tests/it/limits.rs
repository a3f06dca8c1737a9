//! Every documented cap refuses an over-cap request before any work or allocation, with a
//! message that states the cap and how to stay within it (and names no source file: its
//! readers installed texfrac); exit 2 and no output.

use std::process::Command;
use std::time::{Duration, Instant};

// The time to refusal is printed, not asserted (a refusal before the work is quick).

fn texfrac(args: &[&str], dir: &std::path::Path) -> (Option<i32>, String, Duration) {
    let t0 = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        t0.elapsed(),
    )
}

#[test]
fn over_cap_requests_are_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let scene = texfrac_scene::figure("quadrics").unwrap().toml;
    std::fs::write(dir.path().join("q.toml"), scene).unwrap();
    // One past the cap, tersely (a 38 MB file).
    let one_too_many = texfrac_scene::limits::MAX_OBJECTS + 1;
    let many_objects = "[[object]]\nshape=\"sphere\"\nradius=1.0\n".repeat(one_too_many);
    std::fs::write(
        dir.path().join("many.toml"),
        format!("{scene}\n{many_objects}"),
    )
    .unwrap();
    let deep = scene.replace("max_depth = 5", "max_depth = 65");
    std::fs::write(dir.path().join("deep.toml"), deep).unwrap();
    let terrain = texfrac_scene::figure("terrain")
        .unwrap()
        .toml
        .replace("levels = 8", "levels = 11");
    std::fs::write(dir.path().join("terrain.toml"), terrain).unwrap();
    let cases: &[(&[&str], &str, &str)] = &[
        (
            &["render", "q.toml", "--out", "o.png", "--width", "16385"],
            "16384",
            "smaller image",
        ),
        (
            &[
                "render", "q.toml", "--out", "o.png", "--width", "16384", "--height", "16384",
            ],
            "67108864",
            "smaller image",
        ),
        (
            &["render", "q.toml", "--out", "o.png", "--spp", "4097"],
            "4096",
            "fewer samples",
        ),
        (
            &["render", "deep.toml", "--out", "o.png"],
            "64",
            "fewer bounces",
        ),
        (
            &["render", "many.toml", "--out", "o.png"],
            "cap of 1000000",
            "merge small objects",
        ),
        (
            &["render", "terrain.toml", "--out", "o.png"],
            "cap of 10",
            "use fewer levels",
        ),
        (
            &["terrain", "--h", "0.5", "--levels", "13", "--out", "t.obj"],
            "12",
            "fewer levels",
        ),
        (
            &["fbm", "--h", "0.5", "--levels", "25", "--out", "f.csv"],
            "24",
            "fewer levels",
        ),
        (
            &[
                "fbm", "--h", "0.5", "--levels", "13", "--dim", "2", "--out", "f.csv",
            ],
            "12",
            "fewer levels",
        ),
    ];
    for (args, cap, advice) in cases {
        let (code, err, took) = texfrac(args, dir.path());
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(
            err.contains(cap),
            "{args:?} does not state the cap {cap}: {err}"
        );
        assert!(
            err.contains(advice),
            "{args:?} does not say how to stay within the cap: {err}"
        );
        assert!(
            !err.contains(".rs") && !err.contains("crates/"),
            "{args:?} names a source file: {err}"
        );
        println!("{args:?}: refused in {took:?}");
        for out in ["o.png", "t.obj", "f.csv"] {
            assert!(!dir.path().join(out).exists(), "{args:?} wrote {out}");
        }
    }
}
