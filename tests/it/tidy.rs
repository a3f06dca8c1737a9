//! Tidiness that no compiler checks, as rust-analyzer's `tidy.rs` does: doc comments and
//! `--help` texts (clap takes them from doc comments) say nothing is unfinished, every
//! library crate opens with a page (its `//!` text or its README) that has an example, and no crate depends on one
//! that `docs/architecture.md`'s code map says it must not.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use texfrac_tests::{dependency_names, manifest, rust_files, workspace_root};

/// Words that mark unfinished work.
const UNFINISHED: [&str; 4] = ["work in progress", "not yet", "TODO", "WIP"];

/// The doc-comment lines of `text` that mark unfinished work, as `(line, text)`.
fn unfinished(text: &str) -> Vec<(usize, String)> {
    let is_word = |line: &str, w: &str| {
        line.match_indices(w).any(|(i, _)| {
            let before = line[..i].chars().next_back();
            let after = line[i + w.len()..].chars().next();
            !before.is_some_and(char::is_alphanumeric) && !after.is_some_and(char::is_alphanumeric)
        })
    };
    text.lines()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            t.starts_with("///") || t.starts_with("//!")
        })
        .filter(|(_, l)| {
            let lower = l.to_lowercase();
            UNFINISHED.iter().any(|w| {
                if w.chars().all(char::is_uppercase) {
                    is_word(l, w)
                } else {
                    is_word(&lower, w)
                }
            })
        })
        .map(|(i, l)| (i + 1, l.trim().to_owned()))
        .collect()
}

#[test]
fn docs_and_help_texts_mark_nothing_unfinished() {
    let root = workspace_root();
    let mut files = Vec::new();
    for dir in ["crates", "tests", "fuzz/fuzz_targets"] {
        assert!(root.join(dir).is_dir(), "{dir} is gone");
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.len() > 50, "{} files", files.len());
    let mut found = Vec::new();
    for f in &files {
        if f.ends_with("tests/it/tidy.rs") {
            continue; // it names the words it looks for
        }
        let text = std::fs::read_to_string(f).unwrap();
        for (line, l) in unfinished(&text) {
            found.push(format!(
                "{}:{line}: {l}",
                f.strip_prefix(&root).unwrap().display()
            ));
        }
    }
    assert!(
        found.is_empty(),
        "unfinished work in docs:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_unfinished_check_finds_what_it_looks_for() {
    assert_eq!(
        unfinished("/// Exports (work in progress).\nfn f() {}").len(),
        1
    );
    assert_eq!(unfinished("//! Caps are not yet textured.").len(), 1);
    assert_eq!(unfinished("/// TODO: split.").len(), 1);
    assert!(
        unfinished("/// Wipe the WIPED buffer; a TODOS list.\n// not yet: a plain comment")
            .is_empty()
    );
}

/// The library crates: every `crates/*` with a `src/lib.rs`.
fn library_crates() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(workspace_root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("src/lib.rs").exists())
        .collect();
    out.sort();
    out
}

#[test]
fn every_library_crate_has_a_front_page_with_an_example() {
    let crates = library_crates();
    assert!(crates.len() >= 10, "{crates:?}");
    for c in crates {
        let text = std::fs::read_to_string(c.join("src/lib.rs")).unwrap();
        // Published crates open with their README (its example is checked in packaging.rs).
        let page = if text.starts_with("#![doc = include_str!(\"../README.md\")]") {
            std::fs::read_to_string(c.join("README.md")).unwrap()
        } else {
            let lines: Vec<&str> = text.lines().take_while(|l| l.starts_with("//!")).collect();
            assert!(lines.len() >= 3, "{}: no //! page", c.display());
            lines.join("\n")
        };
        assert!(
            page.contains("# Example") && page.contains("```"),
            "{}: the crate page has no example",
            c.display()
        );
    }
}

/// `docs/architecture.md`'s code map: each crate directory's forbidden dependencies.
fn forbidden() -> BTreeMap<String, Vec<String>> {
    let text = std::fs::read_to_string(workspace_root().join("docs/architecture.md")).unwrap();
    let mut out = BTreeMap::new();
    for row in text.lines().filter(|l| l.starts_with("| `crates/")) {
        let cells: Vec<&str> = row.split(" | ").collect();
        let path = cells[0]
            .trim_start_matches("| ")
            .trim_matches('`')
            .to_owned();
        let last = cells
            .last()
            .unwrap()
            .trim_end_matches(" |")
            .trim_end_matches('|');
        let names = last
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_owned)
            .collect();
        out.insert(path, names);
    }
    out
}

/// A crate's normal dependencies (with `[dependencies]` and `[build-dependencies]`).
fn dependencies(dir: &Path) -> Vec<String> {
    let m = manifest(dir);
    let mut out = dependency_names(&m, "dependencies");
    out.extend(dependency_names(&m, "build-dependencies"));
    out
}

/// The violations of `forbidden` by the manifests under `root`.
fn violations(forbidden: &BTreeMap<String, Vec<String>>, root: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for (path, banned) in forbidden {
        for dep in dependencies(&root.join(path)) {
            if banned.contains(&dep) {
                out.push(format!("{path} depends on {dep}"));
            }
        }
    }
    out
}

#[test]
fn no_crate_depends_on_what_the_code_map_forbids() {
    let map = forbidden();
    let dirs: Vec<String> = std::fs::read_dir(workspace_root().join("crates"))
        .unwrap()
        .map(|e| format!("crates/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    for d in &dirs {
        assert!(map.contains_key(d), "{d} has no row in the code map");
    }
    assert!(
        map.values().any(|v| v.len() > 5),
        "the table was not read: {map:?}"
    );
    let bad = violations(&map, &workspace_root());
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn the_dependency_check_finds_a_forbidden_arrow() {
    // The scene model must not know the renderers: a manifest that says otherwise fails.
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("crates/scene");
    std::fs::create_dir_all(&c).unwrap();
    std::fs::write(
        c.join("Cargo.toml"),
        "[package]\nname = \"texfrac-scene\"\n[dependencies]\ntexfrac-render.workspace = true\n",
    )
    .unwrap();
    let map = BTreeMap::from([(
        "crates/scene".to_owned(),
        forbidden()["crates/scene"].clone(),
    )]);
    assert_eq!(
        violations(&map, dir.path()),
        ["crates/scene depends on texfrac-render"]
    );
}
