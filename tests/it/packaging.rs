//! What a registry and a user of one crate see: the declared `rust-version` is at least
//! that of every dependency (from `cargo metadata`), every published crate carries its
//! metadata, licences, README front page and examples, its examples use nothing but the
//! crate itself, and no crate lists a dependency it does not use. Each check is also run
//! on a crate made wrong on purpose, to show it fails.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use texfrac_tests::{dependency_names, manifest, package_dirs, rust_files, workspace_root};

/// A `major.minor[.patch]` version as numbers (missing parts are 0).
fn version(v: &str) -> Vec<u64> {
    let mut parts: Vec<u64> = v.split('.').map(|p| p.parse().unwrap_or(0)).collect();
    parts.resize(3, 0);
    parts
}

fn cargo_metadata() -> Value {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--locked"])
        .current_dir(workspace_root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON")
}

/// Each workspace member's shortfalls: the dependencies (normal, build and, for the
/// member itself, dev; then everything they need in turn) whose `rust-version` is above
/// the member's, or `declared` in place of every member's own claim when given.
fn msrv_shortfalls(meta: &Value, declared: Option<&str>) -> Vec<String> {
    let packages: BTreeMap<&str, &Value> = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["id"].as_str().unwrap(), p))
        .collect();
    let nodes: BTreeMap<&str, &Value> = meta["resolve"]["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| (n["id"].as_str().unwrap(), n))
        .collect();
    let deps_of = |id: &str, with_dev: bool| -> Vec<String> {
        let kinds = |d: &Value| -> bool {
            d["dep_kinds"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| with_dev || k["kind"].as_str() != Some("dev"))
        };
        nodes[id]["deps"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|d| kinds(d))
            .map(|d| d["pkg"].as_str().unwrap().to_owned())
            .collect()
    };
    let mut out = Vec::new();
    for member in meta["workspace_members"].as_array().unwrap() {
        let member = member.as_str().unwrap();
        let pkg = packages[member];
        let claim = declared.or(pkg["rust_version"].as_str()).unwrap_or("0");
        let mut seen = BTreeSet::new();
        let mut todo = deps_of(member, true);
        while let Some(id) = todo.pop() {
            if !seen.insert(id.clone()) {
                continue;
            }
            let dep = packages[id.as_str()];
            if let Some(needs) = dep["rust_version"].as_str()
                && version(needs) > version(claim)
            {
                out.push(format!(
                    "{} declares rust-version {claim} but depends on {} {}, which needs {needs}",
                    pkg["name"].as_str().unwrap(),
                    dep["name"].as_str().unwrap(),
                    dep["version"].as_str().unwrap()
                ));
            }
            todo.extend(deps_of(&id, false));
        }
    }
    out
}

#[test]
fn the_declared_rust_version_covers_every_dependency() {
    let meta = cargo_metadata();
    let short = msrv_shortfalls(&meta, None);
    assert!(short.is_empty(), "{}", short.join("\n"));
}

#[test]
fn the_rust_version_check_finds_a_claim_too_low() {
    // The claim this project once made: statrs 0.19 (a dev-dependency of texfrac-fractal)
    // and proptest 1.12 need more.
    let short = msrv_shortfalls(&cargo_metadata(), Some("1.85"));
    assert!(
        short
            .iter()
            .any(|s| s.starts_with("texfrac-fractal ") && s.contains("statrs 0.19")),
        "{short:?}"
    );
    assert!(short.iter().any(|s| s.contains("proptest")), "{short:?}");
}

/// The crates under `root/crates` that may be published (no `publish = false`).
fn published_crates(root: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|d| d.join("Cargo.toml").exists())
        .filter(|d| {
            manifest(d)["package"]
                .get("publish")
                .and_then(|p| p.as_bool())
                != Some(false)
        })
        .collect();
    out.sort();
    out
}

/// The workspace's `glam` requirement, as `major.minor` (what a user must match).
fn glam_series(root: &Path) -> String {
    let m = manifest(root);
    let glam = &m["workspace"]["dependencies"]["glam"];
    glam.as_str()
        .or_else(|| glam.get("version")?.as_str())
        .unwrap()
        .to_owned()
}

/// Whether a crate's public items mention glam's vector and matrix types (a crate that
/// only uses glam inside need not re-export it).
fn exposes_glam(dir: &Path) -> bool {
    let mut files = Vec::new();
    rust_files(&dir.join("src"), &mut files);
    let types = ["DVec", "DMat", "DAffine", "DQuat", "Vec2", "Vec3"];
    files.iter().any(|f| {
        let text = std::fs::read_to_string(f).unwrap();
        text.lines()
            .map(str::trim_start)
            .filter(|l| l.starts_with("pub "))
            .any(|l| types.iter().any(|t| l.contains(t)))
    })
}

/// What a published crate lacks for a registry and for its users.
fn package_problems(dir: &Path, glam: &str) -> Vec<String> {
    let m = manifest(dir);
    let pkg = m["package"].as_table().unwrap();
    let name = pkg["name"].as_str().unwrap();
    let mut out = Vec::new();
    let mut need = |ok: bool, what: &str| {
        if !ok {
            out.push(format!("{name}: {what}"));
        }
    };
    for key in ["description", "license", "repository", "rust-version"] {
        need(pkg.contains_key(key), &format!("no `{key}`"));
    }
    need(
        pkg.get("readme").and_then(|r| r.as_str()) == Some("README.md"),
        "readme is not README.md",
    );
    let docs = format!("https://docs.rs/{name}");
    need(
        pkg.get("documentation").and_then(|d| d.as_str()) == Some(docs.as_str()),
        "documentation is not its docs.rs page",
    );
    let count = |key: &str| pkg.get(key).and_then(|k| k.as_array()).map_or(0, Vec::len);
    need(
        (1..=5).contains(&count("keywords")),
        "needs 1 to 5 keywords",
    );
    need(count("categories") >= 1, "no categories");
    for licence in ["LICENSE-MIT", "LICENSE-APACHE"] {
        need(
            dir.join(licence).is_file(),
            &format!("no {licence} in the package"),
        );
    }
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap_or_default();
    need(readme.contains("```rust"), "README has no Rust example");
    need(
        readme.contains("## Conventions"),
        "README has no Conventions section",
    );
    need(
        readme.contains("docs/architecture.md"),
        "README does not link the architecture",
    );
    let lib = std::fs::read_to_string(dir.join("src/lib.rs")).unwrap_or_default();
    need(
        lib.starts_with("#![doc = include_str!(\"../README.md\")]"),
        "its crate page does not open with the README",
    );
    let examples = std::fs::read_dir(dir.join("examples")).map_or(0, |d| d.count());
    need(examples > 0, "no examples/ program");
    if exposes_glam(dir) {
        need(
            lib.contains("pub use glam;"),
            "has glam types in its API but does not re-export glam",
        );
        need(
            readme.contains(&format!("glam {glam}"))
                || readme.contains(&format!("glam](https://crates.io/crates/glam) {glam}")),
            &format!("README does not say glam {glam}"),
        );
    }
    out
}

#[test]
fn every_published_crate_is_described_for_a_registry() {
    let root = workspace_root();
    let crates = published_crates(&root);
    let names: Vec<String> = crates
        .iter()
        .map(|d| d.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "export",
            "fractal",
            "framebuffer",
            "geometry",
            "meshio",
            "render",
            "scene",
            "shading",
            "texture",
            "tiles"
        ]
    );
    let glam = glam_series(&root);
    let problems: Vec<String> = crates
        .iter()
        .flat_map(|d| package_problems(d, &glam))
        .collect();
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The `PATH::` roots used by Rust code in `text`, e.g. `glam` in `glam::DVec3`.
fn path_roots(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in text.match_indices("::") {
        let before = &text[..i];
        let start = before
            .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
            .map_or(0, |k| k + 1);
        let word = &before[start..];
        let prev = before[..start].chars().next_back();
        if !word.is_empty() && prev != Some(':') {
            out.insert(word.to_owned());
        }
    }
    out
}

/// The Rust code a user would copy from a crate, as `(file, code, is an example
/// program)`: its README's code blocks, its examples, and its doc comments' code blocks.
fn user_code(dir: &Path) -> Vec<(String, String, bool)> {
    let mut out = Vec::new();
    let fenced = |lines: Vec<String>| -> String {
        let mut code = String::new();
        let mut inside = false;
        for l in lines {
            if l.trim_start().starts_with("```") {
                inside = !inside;
            } else if inside {
                code.push_str(&l);
                code.push('\n');
            }
        }
        code
    };
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap_or_default();
    out.push((
        "README.md".to_owned(),
        fenced(readme.lines().map(str::to_owned).collect()),
        false,
    ));
    for sub in ["examples", "src"] {
        let mut files = Vec::new();
        rust_files(&dir.join(sub), &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            let code = if sub == "examples" {
                text
            } else {
                let docs = text
                    .lines()
                    .map(str::trim_start)
                    .filter(|l| l.starts_with("///") || l.starts_with("//!"));
                fenced(docs.map(|l| l[3..].to_owned()).collect())
            };
            out.push((
                f.strip_prefix(dir).unwrap().display().to_string(),
                code,
                sub == "examples",
            ));
        }
    }
    out
}

/// Dependencies named in a published crate's user code, other than the crate itself:
/// each is one its user must add (and match) by hand. Doc and README examples may name
/// none; example programs may name the crate's own dependencies, but not glam or other
/// texfrac crates, which it re-exports.
fn foreign_paths(dir: &Path, all_deps: &[String]) -> Vec<String> {
    let own = manifest(dir)["package"]["name"]
        .as_str()
        .unwrap()
        .replace('-', "_");
    let deps: BTreeSet<String> = all_deps.iter().map(|d| d.replace('-', "_")).collect();
    let re_exported = |d: &str| d == "glam" || d.starts_with("texfrac_");
    let mut out = Vec::new();
    for (file, code, example) in user_code(dir) {
        for root in path_roots(&code) {
            if root != own && deps.contains(&root) && (!example || re_exported(&root)) {
                out.push(format!(
                    "{own}: {file} uses `{root}::` (re-export it and use {own}::...)"
                ));
            }
        }
    }
    out
}

#[test]
fn user_code_compiles_with_the_crate_alone() {
    let root = workspace_root();
    let mut bad = Vec::new();
    for dir in published_crates(&root) {
        let m = manifest(&dir);
        let deps: Vec<String> = ["dependencies", "dev-dependencies"]
            .iter()
            .flat_map(|t| dependency_names(&m, t))
            .collect();
        bad.extend(foreign_paths(&dir, &deps));
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// A crate's dependencies that none of its code names, and those listed both as normal
/// and as dev-dependencies.
fn unused_dependencies(dir: &Path) -> Vec<String> {
    let m = manifest(dir);
    let name = m["package"]["name"].as_str().unwrap().to_owned();
    let read = |subs: &[&str]| -> String {
        let mut files = Vec::new();
        for s in subs {
            let p = dir.join(s);
            if p.is_file() {
                files.push(p);
            } else {
                rust_files(&p, &mut files);
            }
        }
        files
            .iter()
            .map(|f| std::fs::read_to_string(f).unwrap())
            .collect()
    };
    let named = |code: &str, dep: &str| {
        path_roots(code).contains(&dep.replace('-', "_"))
            || code.contains(&format!("use {}", dep.replace('-', "_")))
    };
    // The library's code: `src/` and the build script, and `[lib] path` when that lies
    // elsewhere (the tests crate's `lib.rs`).
    let lib_path = m.get("lib").and_then(|l| l.get("path")?.as_str());
    let lib_code = read(&["src", "build.rs"]) + &lib_path.map_or(String::new(), |p| read(&[p]));
    let top_level: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".rs"))
        .collect();
    // `[[test]] path`s too: the tests crate's one test binary lives in `it/`.
    let test_paths: Vec<&str> = m
        .get("test")
        .and_then(|t| t.as_array())
        .into_iter()
        .flatten()
        .filter_map(|t| Path::new(t.get("path")?.as_str()?).parent()?.to_str())
        .collect();
    let mut everything = vec!["src", "tests", "benches", "examples"];
    everything.extend(top_level.iter().map(String::as_str));
    everything.extend(test_paths);
    let all_code = read(&everything);
    let normal = dependency_names(&m, "dependencies");
    let mut out = Vec::new();
    for d in &normal {
        if !named(&lib_code, d) {
            out.push(format!("{name}: dependency {d} is not used by its library"));
        }
    }
    for d in dependency_names(&m, "build-dependencies") {
        if !named(&lib_code, &d) {
            out.push(format!("{name}: build-dependency {d} is not used"));
        }
    }
    for d in dependency_names(&m, "dev-dependencies") {
        if normal.contains(&d) {
            out.push(format!(
                "{name}: {d} is both a dependency and a dev-dependency"
            ));
        } else if !named(&all_code, &d) {
            out.push(format!("{name}: dev-dependency {d} is not used"));
        }
    }
    out
}

#[test]
fn no_crate_lists_a_dependency_it_does_not_use() {
    let dirs = package_dirs();
    let bad: Vec<String> = dirs.iter().flat_map(|d| unused_dependencies(d)).collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn the_package_checks_find_what_they_look_for() {
    // A crate with everything wrong: no metadata, no README or licences, glam used but not
    // re-exported, an example that names glam itself, an unused and a doubled dependency.
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("crates/bad");
    std::fs::create_dir_all(c.join("src")).unwrap();
    std::fs::create_dir_all(c.join("examples")).unwrap();
    std::fs::write(
        c.join("Cargo.toml"),
        "[package]\nname = \"texfrac-bad\"\n[dependencies]\nglam = \"0.34\"\nrayon = \"1\"\n\
         [dev-dependencies]\nglam = \"0.34\"\n",
    )
    .unwrap();
    std::fs::write(
        c.join("src/lib.rs"),
        "//! Bad.\npub fn f() -> glam::DVec3 { glam::DVec3::ZERO }\n",
    )
    .unwrap();
    std::fs::write(
        c.join("examples/e.rs"),
        "use glam::DVec3;\nfn main() { let _ = DVec3::ONE; }\n",
    )
    .unwrap();
    assert_eq!(published_crates(dir.path()), std::slice::from_ref(&c));
    let p = package_problems(&c, "0.34");
    for want in [
        "no `repository`",
        "no LICENSE-MIT",
        "README has no Rust example",
        "does not open with the README",
        "does not re-export",
        "README does not say glam 0.34",
    ] {
        assert!(p.iter().any(|s| s.contains(want)), "{want}: {p:?}");
    }
    let deps = vec!["glam".to_owned(), "rayon".to_owned()];
    assert_eq!(
        foreign_paths(&c, &deps),
        ["texfrac_bad: examples/e.rs uses `glam::` (re-export it and use texfrac_bad::...)"]
    );
    assert_eq!(
        unused_dependencies(&c),
        [
            "texfrac-bad: dependency rayon is not used by its library",
            "texfrac-bad: glam is both a dependency and a dev-dependency"
        ]
    );
}
