//! Replays the fuzzers' minimised corpora (`fuzz/corpus/`) through the same entry points
//! the fuzz targets call, so every input the fuzzers ever found interesting stays a
//! regression test without running libFuzzer: no panic, no NaN in a render.

use std::path::{Path, PathBuf};

fn corpus(name: &str) -> Vec<PathBuf> {
    let dir = texfrac_tests::workspace_root()
        .join("fuzz/corpus")
        .join(name);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() > 10, "{}: corpus missing", dir.display());
    files
}

#[test]
fn scene_corpus_parses_and_renders_without_panic() {
    let base = Path::new("/nonexistent-texfrac-fuzz");
    let (mut valid, mut total) = (0, 0);
    // The whole corpus takes some 25 s.
    let every = crate::slow::or_quick("fuzz_corpus: one corpus scene in", 1, 8);
    for f in corpus("scene").into_iter().step_by(every) {
        let data = std::fs::read(&f).unwrap();
        total += 1;
        let Ok(text) = std::str::from_utf8(&data) else {
            continue;
        };
        if let Ok(mut scene) = texfrac_scene::parse_scene_in(text, "fuzz.toml", base) {
            valid += 1;
            scene.override_settings(Some(8), Some(8), Some(1)).unwrap();
            let (fb, stats) = texfrac_render::render(&scene, &texfrac_render::Control::new())
                .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            assert_eq!(stats.non_finite, 0, "{}", f.display());
            assert!(
                fb.pixels()
                    .iter()
                    .all(|p| p.color.iter().all(|c| c.is_finite())),
                "{}",
                f.display()
            );
        }
    }
    println!("{total} corpus scenes, {valid} valid and rendered");
    assert!(valid > 0);
}

#[test]
fn input_corpus_loads_without_panic() {
    let mut n = 0;
    for f in corpus("inputs") {
        let data = std::fs::read(&f).unwrap();
        let Some((&which, rest)) = data.split_first() else {
            continue;
        };
        n += 1;
        match which % 5 {
            0 => drop(texfrac_meshio::read_mesh(rest, "obj")),
            1 => drop(texfrac_meshio::read_mesh(rest, "ply")),
            2 => {
                if let Ok(t) = std::str::from_utf8(rest) {
                    drop(texfrac_meshio::read_patches(t));
                }
            }
            3 => drop(texfrac_texture::ImageTexture::decode(
                rest,
                Path::new("c.png"),
            )),
            _ => drop(texfrac_texture::HeightTable::decode(
                rest,
                Path::new("c.png"),
            )),
        }
    }
    println!("{n} corpus inputs loaded or refused");
}
