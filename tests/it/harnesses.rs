//! Targets that cargo builds without a test harness (`test = false` in their manifest, to
//! spare a build and a link of an empty one) must have no unit tests, or those tests would
//! never run.

use std::path::Path;

use texfrac_tests::{manifest, package_dirs, rust_files};

/// Whether the manifest turns the test harness off for its `[lib]` or any `[[bin]]`.
fn harness_off(m: &toml::Table) -> bool {
    let off = |t: &toml::Value| t.get("test").and_then(toml::Value::as_bool) == Some(false);
    let lib = m.get("lib").is_some_and(off);
    let bins = m
        .get("bin")
        .and_then(toml::Value::as_array)
        .is_some_and(|b| b.iter().any(off));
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
