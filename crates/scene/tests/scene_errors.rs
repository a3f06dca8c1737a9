//! Bad scene files give errors naming the file, the line and column, the field and the
//! reason. Each case mutates the built-in quadrics scene in one place and checks all four.

use texfrac_scene::{figure, load_scene, parse_scene};

/// The quadrics figure's text with the first occurrence of `from` (which must exist)
/// replaced by `to`, and the 1-based line on which the replacement starts.
fn mutate(from: &str, to: &str) -> (String, usize) {
    let base = figure("quadrics").unwrap().toml;
    let at = base
        .find(from)
        .unwrap_or_else(|| panic!("`{from}` not in the scene"));
    let line = base[..at].matches('\n').count() + 1;
    (
        format!("{}{}{}", &base[..at], to, &base[at + from.len()..]),
        line,
    )
}

struct Case {
    from: &'static str,
    to: &'static str,
    field: &'static str,
    reason: &'static str,
}

const CASES: &[Case] = &[
    Case {
        from: "radius = 1.0",
        to: "radius = -1.0",
        field: "object[0].radius",
        reason: "must be positive and finite, got -1",
    },
    Case {
        from: "radius = 1.0",
        to: "radius = nan",
        field: "object[0].radius",
        reason: "must be positive and finite, got NaN",
    },
    Case {
        from: "radius = 0.8",
        to: "radius = inf",
        field: "object[1].radius",
        reason: "must be positive and finite, got inf",
    },
    Case {
        from: "axis = [0.0, 2.2, 0.0]",
        to: "axis = [0.0, 0.0, 0.0]",
        field: "object[1].axis",
        reason: "must be a non-zero vector",
    },
    Case {
        from: "axis = [0.0, 2.3, 0.0]",
        to: "axis = [0.0, nan, 0.0]",
        field: "object[2].axis",
        reason: "component 1 must be finite",
    },
    Case {
        from: "radius_top = 0.0",
        to: "radius_top = -0.5",
        field: "object[2].radius_top",
        reason: "non-negative",
    },
    Case {
        from: "fov_deg = 38.0",
        to: "fov_deg = 180.0",
        field: "camera.fov_deg",
        reason: "strictly between 0 and 180",
    },
    Case {
        from: "fov_deg = 38.0",
        to: "fov_deg = -3.0",
        field: "camera.fov_deg",
        reason: "strictly between 0 and 180",
    },
    Case {
        from: "width = 512",
        to: "width = 100000",
        field: "render.width",
        reason: "between 1 and 16384",
    },
    Case {
        from: "width = 512",
        to: "width = 0",
        field: "render.width",
        reason: "between 1 and 16384",
    },
    Case {
        from: "width = 512\nheight = 512",
        to: "width = 16000\nheight = 16000",
        field: "render.width",
        reason: "over the cap of 67108864",
    },
    Case {
        from: "spp = 1 ",
        to: "spp = 100000 ",
        field: "render.spp",
        reason: "between 1 and 4096",
    },
    Case {
        from: "spp = 1 ",
        to: "spp = -1 ",
        field: "render.spp",
        reason: "invalid value",
    },
    Case {
        from: "max_depth = 5",
        to: "max_depth = 1000",
        field: "render.max_depth",
        reason: "at most 64",
    },
    Case {
        from: "radius = 0.8",
        to: "radis = 0.8",
        field: "object[1].radis",
        reason: "unknown field `radis`",
    },
    Case {
        from: "radius = 0.8",
        to: "radius = \"big\"",
        field: "object[1].radius",
        reason: "invalid type: string",
    },
    Case {
        from: "material = \"green\"",
        to: "material = \"purple\"",
        field: "object[1].material",
        reason: "no material named `purple`",
    },
    Case {
        from: "shape = \"cone\"",
        to: "shape = \"torus\"",
        field: "object[2].shape",
        reason: "unknown shape `torus`",
    },
    Case {
        from: "caps = \"both\"",
        to: "caps = \"lid\"",
        field: "object[1].caps",
        reason: "unknown caps `lid`",
    },
    Case {
        from: "radius = 0.8",
        to: "radius = 0.8\ncenter = [0.0, 0.0, 0.0]",
        field: "object[1].center",
        reason: "does not apply to a cylinder",
    },
    Case {
        from: "type = \"point\"",
        to: "type = \"spot\"",
        field: "light[0].type",
        reason: "unknown light type `spot`",
    },
    Case {
        from: "intensity = 1.0",
        to: "intensity = -2.0",
        field: "light[0].intensity",
        reason: "non-negative",
    },
    Case {
        from: "look_at = [0.0, 0.9, 0.0]",
        to: "look_at = [0.0, 3.8, 11.5]",
        field: "camera.look_at",
        reason: "must differ from `eye`",
    },
    Case {
        from: "up = [0.0, 1.0, 0.0]",
        to: "up = [0.0, -2.9, -11.5]",
        field: "camera.up",
        reason: "parallel",
    },
    Case {
        from: "kd = 0.75",
        to: "kd = -0.75",
        field: "material.red.kd",
        reason: "must be finite and non-negative, got -0.75",
    },
    Case {
        from: "color = [0.75, 0.08, 0.06]",
        to: "color = [0.75, -1.0, 0.06]",
        field: "material.red.color",
        reason: "component 1",
    },
    Case {
        from: "size = [40.0, 40.0]",
        to: "size = [40.0, 0.0]",
        field: "object[3].size",
        reason: "must be positive",
    },
    Case {
        from: "[camera]",
        to: "[camra]",
        field: "camra",
        reason: "unknown field `camra`",
    },
];

#[test]
fn every_bad_field_is_named_with_its_line() {
    for c in CASES {
        let (text, line) = mutate(c.from, c.to);
        let err = match parse_scene(&text, "my.toml") {
            Ok(_) => panic!("`{}` -> `{}` was accepted", c.from, c.to),
            Err(e) => e,
        };
        let shown = err.to_string();
        assert_eq!(err.file, "my.toml", "{shown}");
        assert_eq!(err.field, c.field, "{shown}");
        assert!(
            err.reason.contains(c.reason),
            "`{}` -> `{}`: {shown}",
            c.from,
            c.to
        );
        let (l, col) = err
            .position
            .unwrap_or_else(|| panic!("no position: {shown}"));
        // The error points at the mutated line, or (for a field that is missing or not
        // allowed) the line it is on; a whole-table error points at the table's start.
        let lines_changed = c.to.matches('\n').count();
        assert!(
            (line..=line + lines_changed).contains(&l) || c.field.starts_with("camra"),
            "`{}`: reported line {l}, mutated line {line}: {shown}",
            c.from
        );
        assert!(col >= 1);
        assert!(
            shown.starts_with(&format!("my.toml:{l}:{col}: {}: ", c.field)),
            "{shown}"
        );
    }
}

#[test]
fn syntax_errors_have_positions() {
    let (text, line) = mutate("center = [-2.3, 1.0, 0.3]", "center = [-2.3, 1.0, 0.3");
    let err = parse_scene(&text, "s.toml").unwrap_err();
    let (l, _) = err.position.expect("position");
    assert!(l == line || l == line + 1, "{err}");
    assert!(err.to_string().starts_with("s.toml:"), "{err}");
}

#[test]
fn missing_required_fields_are_named() {
    let (text, _) = mutate("radius = 1.0\n", "");
    let err = parse_scene(&text, "s.toml").unwrap_err();
    assert_eq!(err.field, "object[0]");
    assert!(err.reason.contains("missing field `radius`"), "{err}");
    let (text, _) = mutate("fov_deg = 38.0", "");
    let err = parse_scene(&text, "s.toml").unwrap_err();
    assert!(err.reason.contains("missing field `fov_deg`"), "{err}");
}

#[test]
fn missing_and_unreadable_files_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.toml");
    let err = load_scene(&missing).unwrap_err();
    assert!(
        err.to_string().contains("nope.toml") && err.reason.contains("cannot read"),
        "{err}"
    );
    let binary = dir.path().join("bin.toml");
    std::fs::write(&binary, [0xff, 0xfe, 0x00]).unwrap();
    let err = load_scene(&binary).unwrap_err();
    assert!(err.reason.contains("UTF-8"), "{err}");
}

#[test]
fn the_builtin_scene_round_trips_through_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("q.toml");
    std::fs::write(&path, figure("quadrics").unwrap().toml).unwrap();
    let scene = load_scene(&path).unwrap();
    assert_eq!(scene.objects.len(), 4);
    assert_eq!(scene.settings.width, 512);
}
