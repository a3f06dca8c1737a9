//! Tidiness that no compiler checks, as rust-analyzer's `tidy.rs` does: doc comments and
//! `--help` texts (clap takes them from doc comments) say nothing is unfinished, every
//! library crate opens with a page (its `//!` text or its README) that has an example, no
//! crate depends on one that its section of `docs/architecture.md` says it must not, that
//! page names only crates and paths that are there, and the Markdown pages' relative links
//! lead to files and headings that exist.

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

/// A crate's section of `docs/architecture.md`'s code map.
#[derive(Clone, Debug, PartialEq)]
struct Section {
    /// The package name the heading gives in parentheses.
    package: String,
    /// The crates its "Must not depend on:" paragraph names, in backticks.
    banned: Vec<String>,
}

/// The code map of an architecture page: each `` ### `crates/NAME` (package) `` heading's
/// section, by crate directory. A section without a "Must not depend on:" paragraph bans
/// nothing; one the page never closes is read to the next heading.
fn code_map(page: &str) -> BTreeMap<String, Section> {
    let mut out = BTreeMap::new();
    let mut current: Option<String> = None;
    let mut in_rule = false;
    for line in page.lines() {
        if line.starts_with('#') {
            in_rule = false;
            current = line.strip_prefix("### `crates/").and_then(|rest| {
                let (name, tail) = rest.split_once('`')?;
                let package = tail.trim().strip_prefix('(')?.strip_suffix(')')?;
                let path = format!("crates/{name}");
                out.insert(
                    path.clone(),
                    Section {
                        package: package.to_owned(),
                        banned: Vec::new(),
                    },
                );
                Some(path)
            });
            continue;
        }
        let Some(path) = &current else { continue };
        if let Some(rest) = line.strip_prefix("Must not depend on:") {
            in_rule = true;
            out.get_mut(path).unwrap().banned.extend(backticked(rest));
        } else if line.trim().is_empty() {
            in_rule = false;
        } else if in_rule {
            out.get_mut(path).unwrap().banned.extend(backticked(line));
        }
    }
    out
}

/// The spans of `text` in backticks.
fn backticked(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_owned)
        .collect()
}

/// The code map of this workspace's `docs/architecture.md`.
fn forbidden() -> BTreeMap<String, Section> {
    let text = std::fs::read_to_string(workspace_root().join("docs/architecture.md")).unwrap();
    code_map(&text)
}

/// A crate's normal dependencies (with `[dependencies]` and `[build-dependencies]`).
fn dependencies(dir: &Path) -> Vec<String> {
    let m = manifest(dir);
    let mut out = dependency_names(&m, "dependencies");
    out.extend(dependency_names(&m, "build-dependencies"));
    out
}

/// The violations of `map` by the manifests under `root`: a crate that depends on what
/// its section bans, a section of a crate that is not there or of another name, and a
/// banned name that is no crate of the workspace.
fn violations(map: &BTreeMap<String, Section>, root: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let packages: Vec<String> = map
        .keys()
        .filter(|path| root.join(path).join("Cargo.toml").exists())
        .map(|path| package_name(&root.join(path)))
        .collect();
    for (path, section) in map {
        let dir = root.join(path);
        if !dir.join("Cargo.toml").exists() {
            out.push(format!("{path} has a section but no Cargo.toml"));
            continue;
        }
        let name = package_name(&dir);
        if name != section.package {
            out.push(format!("{path} is {name}, not {}", section.package));
        }
        for banned in &section.banned {
            if !packages.contains(banned) {
                out.push(format!("{path} bans {banned}, which is no crate here"));
            }
        }
        for dep in dependencies(&dir) {
            if section.banned.contains(&dep) {
                out.push(format!("{path} depends on {dep}"));
            }
        }
    }
    out
}

/// The package name in the manifest in `dir`.
fn package_name(dir: &Path) -> String {
    manifest(dir)["package"]["name"]
        .as_str()
        .unwrap()
        .to_owned()
}

#[test]
fn no_crate_depends_on_what_the_code_map_forbids() {
    let map = forbidden();
    let dirs: Vec<String> = std::fs::read_dir(workspace_root().join("crates"))
        .unwrap()
        .map(|e| format!("crates/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    for d in &dirs {
        assert!(map.contains_key(d), "{d} has no section in the code map");
    }
    assert!(
        map.values().filter(|s| s.banned.len() > 5).count() > 5,
        "the rules were not read: {map:?}"
    );
    let bad = violations(&map, &workspace_root());
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// A workspace of one crate `crates/scene` whose manifest depends on `deps`, beside a
/// `crates/render`.
fn sample_workspace(deps: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, manifest) in [
        (
            "scene",
            format!("[package]\nname = \"texfrac-scene\"\n[dependencies]\n{deps}"),
        ),
        (
            "render",
            "[package]\nname = \"texfrac-render\"\n".to_owned(),
        ),
    ] {
        let c = dir.path().join("crates").join(name);
        std::fs::create_dir_all(&c).unwrap();
        std::fs::write(c.join("Cargo.toml"), manifest).unwrap();
    }
    dir
}

const SAMPLE_PAGE: &str = "## Code map\n\n### `crates/scene` (texfrac-scene)\n\nThe model.\n\n\
Must not depend on: `texfrac-render`,\n`texfrac-export`.\n\nTests: `crates/scene/tests/it/`.\n\n\
### `crates/render` (texfrac-render)\n\nMust not depend on: nothing here.\n";

#[test]
fn the_code_map_is_read_section_by_section() {
    let map = code_map(SAMPLE_PAGE);
    assert_eq!(map.len(), 2, "{map:?}");
    assert_eq!(map["crates/scene"].package, "texfrac-scene");
    // The rule runs over two lines and stops at the paragraph's end.
    assert_eq!(
        map["crates/scene"].banned,
        ["texfrac-render", "texfrac-export"]
    );
    assert!(map["crates/render"].banned.is_empty());
    // The page itself has a section a crate, each rule read.
    let page = forbidden();
    assert!(
        page["crates/geometry"]
            .banned
            .contains(&"texfrac-scene".to_owned())
    );
    assert_eq!(page["crates/cli"].package, "texfrac");
}

#[test]
fn the_dependency_check_finds_a_forbidden_arrow() {
    // The scene model must not know the renderers: a manifest that says otherwise fails.
    let dir = sample_workspace("texfrac-render.workspace = true\n");
    let page = "### `crates/scene` (texfrac-scene)\n\nMust not depend on: `texfrac-render`.\n\n\
### `crates/render` (texfrac-render)\n";
    assert_eq!(
        violations(&code_map(page), dir.path()),
        ["crates/scene depends on texfrac-render"]
    );
    // And the real page bans that arrow.
    assert!(
        forbidden()["crates/scene"]
            .banned
            .contains(&"texfrac-render".to_owned())
    );
}

#[test]
fn the_dependency_check_finds_a_page_out_of_date() {
    let dir = sample_workspace("");
    // A crate the workspace does not have, a crate under another name, and a banned
    // name that is no crate: each is a stale page.
    let page = "### `crates/scene` (texfrac-model)\n\nMust not depend on: `texfrac-render`,\n\
`texfrac-gone`.\n\n### `crates/render` (texfrac-render)\n\n### `crates/tiles` (texfrac-tiles)\n";
    assert_eq!(
        violations(&code_map(page), dir.path()),
        [
            "crates/scene is texfrac-scene, not texfrac-model",
            "crates/scene bans texfrac-gone, which is no crate here",
            "crates/tiles has a section but no Cargo.toml",
        ]
    );
}

/// The relative link targets of a Markdown page, outside code blocks: `[text](target)`
/// and `![alt](target)`, without web and mail addresses.
fn relative_links(page: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_code = false;
    for line in page.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        let mut rest = line;
        while let Some(i) = rest.find("](") {
            rest = &rest[i + 2..];
            let Some(end) = rest.find(')') else { break };
            let target = &rest[..end];
            if !target.contains("://") && !target.starts_with("mailto:") {
                out.push(target.to_owned());
            }
            rest = &rest[end..];
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
fn anchor(heading: &str) -> String {
    heading
        .trim_start_matches('#')
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown page's headings, outside code blocks.
fn anchors(page: &str) -> Vec<String> {
    let mut in_code = false;
    let mut out = Vec::new();
    for line in page.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
        } else if !in_code && line.starts_with('#') {
            out.push(anchor(line));
        }
    }
    out
}

/// The links of the page at `file` whose file or heading is not there.
fn broken_links(file: &Path) -> Vec<String> {
    let page = std::fs::read_to_string(file).unwrap();
    let dir = file.parent().unwrap();
    let mut out = Vec::new();
    for link in relative_links(&page) {
        let (path, fragment) = link.split_once('#').unwrap_or((&link, ""));
        let target = if path.is_empty() {
            file.to_path_buf()
        } else {
            dir.join(path)
        };
        if !target.exists() {
            out.push(format!("{}: {link}: no such file", file.display()));
        } else if !fragment.is_empty()
            && target.extension().is_some_and(|e| e == "md")
            && !anchors(&std::fs::read_to_string(&target).unwrap()).contains(&fragment.to_owned())
        {
            out.push(format!("{}: {link}: no such heading", file.display()));
        }
    }
    out
}

/// README.md, the pages in docs/ and the crates' READMEs.
fn markdown_pages() -> Vec<PathBuf> {
    let root = workspace_root();
    let mut pages = vec![root.join("README.md")];
    for dir in [root.join("docs"), root.join("crates")] {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "md") {
                pages.push(path);
            } else if path.join("README.md").exists() {
                pages.push(path.join("README.md"));
            }
        }
    }
    pages.sort();
    pages
}

#[test]
fn every_relative_link_of_the_docs_leads_somewhere() {
    let pages = markdown_pages();
    assert!(pages.len() > 15, "{pages:?}");
    let readme = std::fs::read_to_string(&pages[0]).unwrap();
    assert!(
        relative_links(&readme).len() > 20,
        "README's links were not read"
    );
    let broken: Vec<String> = pages.iter().flat_map(|p| broken_links(p)).collect();
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}

#[test]
fn the_link_check_finds_a_missing_file_and_a_missing_heading() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("a.md");
    std::fs::write(dir.path().join("b.md"), "# B\n\n## The `verify` command\n").unwrap();
    std::fs::write(
        &page,
        "# A\n\n[ok](b.md#the-verify-command) [self](#a) [web](https://example.org/x)\n\
         ![gone](images/gone.png) [no heading](b.md#verify)\n\
         ```md\n[in code](nowhere.md)\n```\n",
    )
    .unwrap();
    let shown = |s: &str| format!("{}: {s}", page.display());
    assert_eq!(
        broken_links(&page),
        [
            shown("images/gone.png: no such file"),
            shown("b.md#verify: no such heading"),
        ]
    );
}

/// The repository paths `page` names in backticks (`crates/...`, `tests/...`, and the
/// other top-level folders), leaving out patterns and placeholders in capitals.
fn named_paths(page: &str) -> Vec<String> {
    const TOP: [&str; 7] = [
        "crates/",
        "tests/",
        "tools/",
        "docs/",
        "reference/",
        "fuzz/",
        "examples/",
    ];
    backticked(page)
        .into_iter()
        .filter(|s| TOP.iter().any(|t| s.starts_with(t)))
        .filter(|s| {
            !s.chars()
                .any(|c| c.is_ascii_uppercase() || " *<".contains(c))
        })
        .collect()
}

#[test]
fn every_path_the_docs_name_is_there() {
    let root = workspace_root();
    let page = std::fs::read_to_string(root.join("docs/architecture.md")).unwrap();
    let architecture = named_paths(&page);
    assert!(architecture.len() > 30, "{architecture:?}");
    let mut missing = Vec::new();
    for path in markdown_pages() {
        let page = std::fs::read_to_string(&path).unwrap();
        let name = path.strip_prefix(&root).unwrap().display().to_string();
        for p in named_paths(&page) {
            if !root.join(&p).exists() {
                missing.push(format!("{name}: {p}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "the docs name repository paths that are not there: {missing:?}"
    );
}

#[test]
fn the_path_check_leaves_out_patterns_and_placeholders() {
    let page = "`crates/geometry/src/bvh.rs`, `crates/NAME/tests/it/`, `tests/*.rs`, `file/`, \
                `texfrac-geometry`, `tools/test --quick`";
    assert_eq!(named_paths(page), ["crates/geometry/src/bvh.rs"]);
}
