//! Targets that cargo builds without a test harness (`test = false` in their manifest, to
//! spare a build and a link of an empty one) must have no unit tests, or those tests would
//! never run; and every package links one test binary at most.

use std::path::{Path, PathBuf};

use texfrac_tests::{manifest, package_dirs, rust_files};

/// Whether a `[lib]` or `[[bin]]` table says `test = false`.
fn no_harness(target: &toml::Value) -> bool {
    target.get("test").and_then(toml::Value::as_bool) == Some(false)
}

/// Whether cargo discovers `tests/` by itself (no `autotests = false`).
fn autotests(m: &toml::Table) -> bool {
    m["package"].get("autotests").and_then(toml::Value::as_bool) != Some(false)
}

/// Whether the manifest turns the test harness off for its `[lib]` or any `[[bin]]`.
fn harness_off(m: &toml::Table) -> bool {
    let lib = m.get("lib").is_some_and(no_harness);
    let bins = m
        .get("bin")
        .and_then(toml::Value::as_array)
        .is_some_and(|b| b.iter().any(no_harness));
    lib || bins
}

/// The unit tests in a crate whose manifest turns a harness off: `file: line` of each
/// `#[test]` or `#[cfg(test)]` in its `src/` and its `[lib] path`.
fn unrun_unit_tests(dir: &Path) -> Vec<String> {
    let m = manifest(dir);
    if !harness_off(&m) {
        return Vec::new();
    }
    let mut files = Vec::new();
    rust_files(&dir.join("src"), &mut files);
    if let Some(p) = m.get("lib").and_then(|l| l.get("path")?.as_str()) {
        files.push(dir.join(p));
    }
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let l = line.trim_start();
            if l.starts_with("#[test]") || l.starts_with("#[cfg(test)]") {
                out.push(format!("{}:{}", f.display(), i + 1));
            }
        }
    }
    out
}

#[test]
fn no_target_without_a_harness_has_unit_tests() {
    let dirs = package_dirs();
    let off = dirs.iter().filter(|d| harness_off(&manifest(d))).count();
    assert!(
        off >= 5,
        "only {off} crates turn a harness off: was the manifest read?"
    );
    let bad: Vec<String> = dirs.iter().flat_map(|d| unrun_unit_tests(d)).collect();
    assert!(
        bad.is_empty(),
        "unit tests in a target with `test = false` (they would never run):\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_harness_check_finds_a_unit_test_that_would_not_run() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("src")).unwrap();
    std::fs::write(
        dir.path().join("Cargo.toml"),
        "[package]\nname = \"x\"\n[lib]\ntest = false\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("src/lib.rs"),
        "//! x\n#[cfg(test)]\nmod tests {\n    #[test]\n    fn t() {}\n}\n",
    )
    .unwrap();
    assert_eq!(unrun_unit_tests(dir.path()).len(), 2);
    std::fs::write(dir.path().join("Cargo.toml"), "[package]\nname = \"x\"\n").unwrap();
    assert!(unrun_unit_tests(dir.path()).is_empty());
}

/// The test binaries `cargo test` links for the package in `dir`: the harness of its
/// library and of each binary (unless `test = false`), and each integration test
/// (`tests/NAME.rs` and `tests/NAME/main.rs` unless `autotests = false`, and `[[test]]`).
fn test_binaries(dir: &Path) -> Vec<String> {
    let m = manifest(dir);
    let mut out = Vec::new();
    let lib = m.get("lib");
    if (dir.join("src/lib.rs").exists() || lib.is_some()) && !lib.is_some_and(no_harness) {
        out.push("lib".to_owned());
    }
    match m.get("bin").and_then(toml::Value::as_array) {
        Some(bins) => out.extend(
            bins.iter()
                .filter(|b| !no_harness(b))
                .map(|b| format!("bin {b}")),
        ),
        None if dir.join("src/main.rs").exists() => out.push("bin src/main.rs".to_owned()),
        None => {}
    }
    // A `[[test]]` of a discovered target's name replaces it.
    let tests = m.get("test").and_then(toml::Value::as_array);
    let named: Vec<&str> = tests
        .into_iter()
        .flatten()
        .filter_map(|t| t.get("name")?.as_str())
        .collect();
    if let (true, Ok(entries)) = (autotests(&m), std::fs::read_dir(dir.join("tests"))) {
        for e in entries.map(|e| e.unwrap().path()) {
            let target = e.extension().is_some_and(|x| x == "rs") || e.join("main.rs").exists();
            let name = e.file_stem().unwrap().to_string_lossy().into_owned();
            if target && !named.contains(&name.as_str()) {
                out.push(format!("test {}", e.display()));
            }
        }
    }
    out.extend(tests.into_iter().flatten().map(|t| format!("[[test]] {t}")));
    out
}

/// `tests/it/main.rs` that no target builds: with `autotests = false`, no `[[test]]` and no
/// `#[path = "../tests/it/main.rs"]` module in the library, its tests would never run.
fn unbuilt_integration_tests(dir: &Path) -> Option<PathBuf> {
    let main = dir.join("tests/it/main.rs");
    let m = manifest(dir);
    let lib = std::fs::read_to_string(dir.join("src/lib.rs")).unwrap_or_default();
    let included = lib.contains("#[path = \"../tests/it/main.rs\"]");
    (main.exists() && !autotests(&m) && !m.contains_key("test") && !included).then_some(main)
}

#[test]
fn every_package_links_at_most_one_test_binary_and_builds_its_tests() {
    let dirs = package_dirs();
    let counts: Vec<(PathBuf, Vec<String>)> =
        dirs.iter().map(|d| (d.clone(), test_binaries(d))).collect();
    let total: usize = counts.iter().map(|(_, b)| b.len()).sum();
    assert!(
        total >= 12,
        "only {total} test binaries: were the manifests read?"
    );
    let over: Vec<String> = counts
        .iter()
        .filter(|(_, b)| b.len() > 1)
        .map(|(d, b)| format!("{}: {}", d.display(), b.join(", ")))
        .collect();
    assert!(
        over.is_empty(),
        "packages with more than one test binary:\n{}",
        over.join("\n")
    );
    let unbuilt: Vec<PathBuf> = dirs
        .iter()
        .filter_map(|d| unbuilt_integration_tests(d))
        .collect();
    assert!(
        unbuilt.is_empty(),
        "integration tests no target builds: {unbuilt:?}"
    );
}

#[test]
fn the_binary_count_finds_a_second_binary_and_unbuilt_tests() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir_all(d.join("src")).unwrap();
    std::fs::create_dir_all(d.join("tests/it")).unwrap();
    std::fs::write(d.join("src/lib.rs"), "//! x\n").unwrap();
    std::fs::write(d.join("tests/it/main.rs"), "").unwrap();
    let write = |m: &str| std::fs::write(d.join("Cargo.toml"), m).unwrap();
    write("[package]\nname = \"x\"\n");
    assert_eq!(test_binaries(d).len(), 2);
    assert_eq!(unbuilt_integration_tests(d), None);
    write("[package]\nname = \"x\"\nautotests = false\n");
    assert_eq!(test_binaries(d), ["lib"]);
    assert_eq!(
        unbuilt_integration_tests(d),
        Some(d.join("tests/it/main.rs"))
    );
    std::fs::write(
        d.join("src/lib.rs"),
        "//! x\n#[cfg(test)]\n#[path = \"../tests/it/main.rs\"]\nmod it;\n",
    )
    .unwrap();
    assert_eq!(unbuilt_integration_tests(d), None);
}
