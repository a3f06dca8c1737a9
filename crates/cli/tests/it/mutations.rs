//! Mutated scene files through the real command line: whatever the mutation (a key
//! dropped, a value of the wrong type, huge numbers, NaN, infinity, negative and zero
//! values, zero vectors), `texfrac render` either renders (the mutation was harmless) or
//! exits 2 with a message naming the file, line and field, and writes no output file. It
//! never panics. Plus the hand-picked inputs: degenerate Bezier nets, empty meshes and
//! out-of-range indices.

use std::path::Path;
use std::process::Command;

use proptest::prelude::*;
use toml::{Table, Value};

fn run(dir: &Path, scene: &str) -> (Option<i32>, String) {
    std::fs::write(dir.join("m.toml"), scene).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args(["render", "m.toml", "--out", "out.png"])
        .current_dir(dir)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Every path to a value in the table: keys, and indices into arrays of tables.
fn paths(v: &Value, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                prefix.push(k.clone());
                out.push(prefix.clone());
                paths(v, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) if a.iter().all(Value::is_table) => {
            for (i, v) in a.iter().enumerate() {
                prefix.push(format!("#{i}"));
                paths(v, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

/// The value at `path`'s parent and the last step, to replace or remove it.
fn edit(root: &mut Value, path: &[String], new: Option<Value>) {
    let mut cur = root;
    for step in &path[..path.len() - 1] {
        cur = match step.strip_prefix('#') {
            Some(i) => &mut cur.as_array_mut().unwrap()[i.parse::<usize>().unwrap()],
            None => cur.as_table_mut().unwrap().get_mut(step).unwrap(),
        };
    }
    let t = cur.as_table_mut().unwrap();
    let last = &path[path.len() - 1];
    match new {
        Some(v) => {
            t.insert(last.clone(), v);
        }
        None => {
            t.remove(last);
        }
    }
}

fn bad_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::String("not a number".into())),
        Just(Value::Integer(i64::MAX)),
        Just(Value::Integer(-7)),
        Just(Value::Float(f64::NAN)),
        Just(Value::Float(f64::INFINITY)),
        Just(Value::Float(-f64::INFINITY)),
        Just(Value::Float(-1.0)),
        Just(Value::Float(0.0)),
        Just(Value::Float(1e300)),
        Just(Value::Boolean(true)),
        Just(Value::Array(vec![])),
        Just(Value::Array(vec![Value::Float(0.0); 3])),
        Just(Value::Array(vec![Value::Float(f64::NAN); 3])),
        Just(Value::Table(Table::new())),
    ]
}

fn figure_text(name: &str) -> String {
    // Small renders, so harmless mutations finish at once.
    let t = texfrac_scene::figure(name).unwrap().toml;
    t.replace("width = 512", "width = 8")
        .replace("height = 512", "height = 8")
}

fn check(code: Option<i32>, err: &str, dir: &Path, what: &str) -> Result<(), TestCaseError> {
    let out = dir.join("out.png");
    match code {
        Some(0) => {
            prop_assert!(out.exists(), "{what}: exit 0 without output");
            std::fs::remove_file(&out).unwrap();
        }
        Some(2) => {
            prop_assert!(!out.exists(), "{what}: bad input left an output file");
            prop_assert!(err.contains("texfrac: error: m.toml"), "{what}: {err}");
        }
        other => prop_assert!(false, "{what}: exit {other:?}: {err}"),
    }
    prop_assert!(!err.contains("panicked"), "{what}: {err}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mutated_scenes_are_rendered_or_refused_cleanly(
        fig in prop_oneof![Just("quadrics"), Just("texture-cylinder"), Just("bump-sphere"),
                           Just("bezier"), Just("terrain"), Just("textured")],
        pick in any::<prop::sample::Index>(),
        change in prop::option::of(bad_value()),
    ) {
        let mut root = Value::Table(figure_text(fig).parse::<Table>().unwrap());
        let mut all = Vec::new();
        paths(&root, &mut Vec::new(), &mut all);
        let path = pick.get(&all).clone();
        let what = format!("{fig}: {} -> {change:?}", path.join("."));
        edit(&mut root, &path, change);
        let text = toml::to_string(&root).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let (code, err) = run(dir.path(), &text);
        check(code, &err, dir.path(), &what)?;
        if code == Some(2) {
            // The message points at a line and names a field: FILE:LINE:COL: FIELD: ...
            let msg = err.trim_start_matches("texfrac: error: m.toml");
            prop_assert!(msg.starts_with(':'), "{what}: {err}");
        }
    }
}

/// Degenerate Bezier nets, empty meshes and out-of-range indices through the CLI.
#[test]
fn degenerate_geometry_is_rendered_or_refused_cleanly() {
    let base = figure_text("quadrics");
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).unwrap();
    write("empty.obj", "v 0 0 0\nv 1 0 0\n");
    write("bad-index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    write("nan.obj", "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    let point = "[0.0, 0.5, 0.0], ".repeat(15) + "[0.0, 0.5, 0.0]";
    let line: Vec<String> = (0..16)
        .map(|i| format!("[{}.0, 0.5, 0.0]", i % 4))
        .collect();
    let cases: Vec<(String, bool)> = vec![
        (format!("shape = \"bezier\"\npatches = [[{point}]]"), true),
        (
            format!("shape = \"bezier\"\npatches = [[{}]]", line.join(", ")),
            true,
        ),
        (
            "shape = \"bezier\"\npatches = [[[0.0, 0.0, 0.0]]]".into(),
            false,
        ),
        ("shape = \"bezier\"\npatches = []".into(), false),
        ("shape = \"mesh\"\npath = \"empty.obj\"".into(), false),
        ("shape = \"mesh\"\npath = \"bad-index.obj\"".into(), false),
        ("shape = \"mesh\"\npath = \"nan.obj\"".into(), false),
        ("shape = \"mesh\"\npath = \"flat.obj\"".into(), true),
        ("shape = \"mesh\"\npath = \"missing.obj\"".into(), false),
    ];
    for (object, may_render) in cases {
        let text = format!("{base}\n[[object]]\n{object}\n");
        let (code, err) = run(dir.path(), &text);
        check(code, &err, dir.path(), &object).unwrap();
        if !may_render {
            assert_eq!(code, Some(2), "{object}: {err}");
            assert!(err.contains("object["), "{object}: {err}");
        }
    }
}
