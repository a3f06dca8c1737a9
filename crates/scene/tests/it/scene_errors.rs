//! Bad scene files give errors naming the file, the line and column, the field and the
//! reason. Each case mutates the built-in quadrics scene in one place and checks all four.

use texfrac_scene::{figure, load_scene, parse_scene};

/// The quadrics figure's text with the first occurrence of `from` (which must exist)
/// replaced by `to`, and the 1-based line on which the replacement starts.
fn mutate(from: &str, to: &str) -> (String, usize) {
    mutate_in("quadrics", from, to)
}

/// As [`mutate`], in figure `name`.
fn mutate_in(name: &str, from: &str, to: &str) -> (String, usize) {
    let base = figure(name).unwrap().toml;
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
    figure: &'static str,
    from: &'static str,
    to: &'static str,
    field: &'static str,
    reason: &'static str,
}

const CASES: &[Case] = &[
    Case {
        figure: "quadrics",
        from: "radius = 1.0\n",
        to: "radius = 1e160\n",
        field: "object[0].radius",
        reason: "1e160 is too large to render: at most 1e50 in magnitude",
    },
    Case {
        figure: "quadrics",
        from: "radius = 1.0\n",
        to: "radius = 1e-60\n",
        field: "object[0].radius",
        reason: "1e-60 is too small to render: at least 1e-50",
    },
    Case {
        figure: "quadrics",
        from: "eye = [0.0,",
        to: "eye = [1e60,",
        field: "camera.eye",
        reason: "component 0: 1e60 is too large to render",
    },
    Case {
        figure: "quadrics",
        from: "[camera]",
        to: "[verify]\npovray_psnr = { limit = 30.0, reason = \"x\" }\n[camera]",
        field: "verify.povray_psnr",
        reason: "unknown field `povray_psnr`",
    },
    Case {
        figure: "quadrics",
        from: "[camera]",
        to: "[verify]\npovray_flip = { limit = -1.0, reason = \"x\" }\n[camera]",
        field: "verify.povray_flip.limit",
        reason: "must be finite and >= 0, got -1",
    },
    Case {
        figure: "quadrics",
        from: "[camera]",
        to: "[verify]\npovray_flip = { limit = 0.1, reason = \" \" }\n[camera]",
        field: "verify.povray_flip.reason",
        reason: "must say why this scene needs its own limit",
    },
    Case {
        figure: "quadrics",
        from: "[camera]",
        to: "[verify]\npovray_flip = { limit = 0.1 }\n[camera]",
        field: "verify.povray_flip",
        reason: "missing field `reason`",
    },
    Case {
        figure: "quadrics",
        from: "radius = 1.0",
        to: "radius = -1.0",
        field: "object[0].radius",
        reason: "must be positive and finite, got -1",
    },
    Case {
        figure: "quadrics",
        from: "radius = 1.0",
        to: "radius = nan",
        field: "object[0].radius",
        reason: "must be positive and finite, got NaN",
    },
    Case {
        figure: "quadrics",
        from: "radius = 0.8",
        to: "radius = inf",
        field: "object[1].radius",
        reason: "must be positive and finite, got inf",
    },
    Case {
        figure: "quadrics",
        from: "axis = [0.0, 2.2, 0.0]",
        to: "axis = [0.0, 0.0, 0.0]",
        field: "object[1].axis",
        reason: "must be a non-zero vector",
    },
    Case {
        figure: "quadrics",
        from: "axis = [0.0, 2.3, 0.0]",
        to: "axis = [0.0, nan, 0.0]",
        field: "object[2].axis",
        reason: "component 1 must be finite",
    },
    Case {
        figure: "quadrics",
        from: "radius_top = 0.0",
        to: "radius_top = -0.5",
        field: "object[2].radius_top",
        reason: "non-negative",
    },
    Case {
        figure: "quadrics",
        from: "fov_deg = 38.0",
        to: "fov_deg = 180.0",
        field: "camera.fov_deg",
        reason: "strictly between 0 and 180",
    },
    Case {
        figure: "quadrics",
        from: "fov_deg = 38.0",
        to: "fov_deg = -3.0",
        field: "camera.fov_deg",
        reason: "strictly between 0 and 180",
    },
    Case {
        figure: "quadrics",
        from: "width = 512",
        to: "width = 100000",
        field: "render.width",
        reason: "between 1 and 16384",
    },
    Case {
        figure: "quadrics",
        from: "width = 512",
        to: "width = 0",
        field: "render.width",
        reason: "between 1 and 16384",
    },
    Case {
        figure: "quadrics",
        from: "width = 512\nheight = 512",
        to: "width = 16000\nheight = 16000",
        field: "render.width",
        reason: "over the cap of 67108864",
    },
    Case {
        figure: "quadrics",
        from: "spp = 1 ",
        to: "spp = 100000 ",
        field: "render.spp",
        reason: "between 1 and 4096",
    },
    Case {
        figure: "quadrics",
        from: "spp = 1 ",
        to: "spp = -1 ",
        field: "render.spp",
        reason: "invalid value",
    },
    Case {
        figure: "quadrics",
        from: "max_depth = 5",
        to: "max_depth = 1000",
        field: "render.max_depth",
        reason: "at most 64",
    },
    Case {
        figure: "quadrics",
        from: "radius = 0.8",
        to: "radis = 0.8",
        field: "object[1].radis",
        reason: "is not a key of a cylinder object (its keys: shape, name, template, material, transform, base, axis, radius, caps, theta_deg)",
    },
    Case {
        figure: "quadrics",
        from: "radius = 0.8",
        to: "radius = \"big\"",
        field: "object[1].radius",
        reason: "invalid type: string",
    },
    Case {
        figure: "quadrics",
        from: "material = \"green\"",
        to: "material = \"purple\"",
        field: "object[1].material",
        reason: "no material named `purple`",
    },
    Case {
        figure: "quadrics",
        from: "shape = \"cone\"",
        to: "shape = \"torus\"",
        field: "object[2].shape",
        reason: "unknown shape `torus`",
    },
    Case {
        figure: "quadrics",
        from: "caps = \"both\"",
        to: "caps = \"lid\"",
        field: "object[1].caps",
        reason: "unknown caps `lid`",
    },
    Case {
        figure: "quadrics",
        from: "radius = 0.8",
        to: "radius = 0.8\ncenter = [0.0, 0.0, 0.0]",
        field: "object[1].center",
        reason: "is not a key of a cylinder object",
    },
    Case {
        figure: "quadrics",
        from: "type = \"point\"",
        to: "type = \"spot\"",
        field: "light[0].type",
        reason: "unknown light type `spot`",
    },
    Case {
        figure: "quadrics",
        from: "intensity = 1.0",
        to: "intensity = -2.0",
        field: "light[0].intensity",
        reason: "non-negative",
    },
    Case {
        figure: "quadrics",
        from: "look_at = [0.0, 0.9, 0.0]",
        to: "look_at = [0.0, 3.8, 11.5]",
        field: "camera.look_at",
        reason: "must differ from `eye`",
    },
    Case {
        figure: "quadrics",
        from: "up = [0.0, 1.0, 0.0]",
        to: "up = [0.0, -2.9, -11.5]",
        field: "camera.up",
        reason: "parallel",
    },
    Case {
        figure: "quadrics",
        from: "kd = 0.75",
        to: "kd = -0.75",
        field: "material.red.kd",
        reason: "must be finite and non-negative, got -0.75",
    },
    Case {
        figure: "quadrics",
        from: "color = [0.75, 0.08, 0.06]",
        to: "color = [0.75, -1.0, 0.06]",
        field: "material.red.color",
        reason: "component 1",
    },
    Case {
        figure: "quadrics",
        from: "size = [40.0, 40.0]",
        to: "size = [40.0, 0.0]",
        field: "object[3].size",
        reason: "must be positive",
    },
    Case {
        figure: "quadrics",
        from: "[camera]",
        to: "[camra]",
        field: "camra",
        reason: "unknown field `camra`",
    },
    // Textures, bumps and mappings.
    Case {
        figure: "textured",
        from: "path = \"builtin:bricks.png\"",
        to: "path = \"builtin:nope.png\"",
        field: "material.bricks.texture.path",
        reason: "no built-in image `nope.png`",
    },
    Case {
        figure: "textured",
        from: "path = \"builtin:bricks.png\"",
        to: "path = \"missing/wood.png\"",
        field: "material.bricks.texture.path",
        reason: "cannot read image",
    },
    Case {
        figure: "textured",
        from: "type = \"image\"",
        to: "type = \"marble\"",
        field: "material.bricks.texture.type",
        reason: "unknown texture type `marble`",
    },
    Case {
        figure: "textured",
        from: "weight = 1.0",
        to: "weight = 1.5",
        field: "material.bricks.texture.weight",
        reason: "must lie in [0, 1]",
    },
    Case {
        figure: "textured",
        from: "path = \"builtin:bricks.png\"",
        to: "path = \"builtin:bricks.png\"\nfilter = \"cubic\"",
        field: "material.bricks.texture.filter",
        reason: "unknown filter `cubic`",
    },
    Case {
        figure: "textured",
        from: "wrap = \"repeat\"",
        to: "wrap = \"tile\"",
        field: "material.bricks.texture.wrap",
        reason: "unknown wrap `tile`",
    },
    Case {
        figure: "textured",
        from: "amplitude = 0.02",
        to: "amplitude = nan",
        field: "material.bricks.bump.amplitude",
        reason: "must be finite",
    },
    Case {
        figure: "textured",
        from: "levels = 8 ",
        to: "levels = 40 ",
        field: "material.rough.bump.levels",
        reason: "levels must be between 1 and 12",
    },
    Case {
        figure: "textured",
        from: "h = 0.6 ",
        to: "h = 1.5 ",
        field: "material.rough.bump.h",
        reason: "strictly between 0 and 1",
    },
    Case {
        figure: "textured",
        from: "h = [1.3, 0.0]",
        to: "h = [1.3, 1.3]",
        field: "material.bricks.mapping.h",
        reason: "two different finite numbers",
    },
    Case {
        figure: "textured",
        from: "cells = [20.0, 20.0]",
        to: "cells = [20.0, -1.0]",
        field: "material.floor.texture.cells",
        reason: "two positive numbers",
    },
    Case {
        figure: "textured",
        from: "cells = [20.0, 20.0]",
        to: "cells = [20.0, 20.0]\nline_width = 0.1",
        field: "material.floor.texture.line_width",
        reason: "is not a key of a checker texture",
    },
    Case {
        figure: "texture-cylinder",
        from: "line_width = 0.16",
        to: "line_width = 1.5",
        field: "material.grid.texture.line_width",
        reason: "must lie in (0, 1)",
    },
    Case {
        figure: "texture-cylinder",
        from: "theta_deg = [-90.0, 90.0]    # theta",
        to: "phi_deg = [-90.0, 90.0]    # theta",
        field: "material.grid.mapping.phi_deg",
        reason: "does not apply to a cylinder",
    },
    Case {
        figure: "bump-sphere",
        from: "k2 = 16.0",
        to: "k2 = inf",
        field: "material.bumpy.bump.k2",
        reason: "must be finite",
    },
    Case {
        figure: "bump-sphere",
        from: "type = \"sine\"",
        to: "type = \"waves\"",
        field: "material.bumpy.bump.type",
        reason: "unknown bump type `waves`",
    },
    Case {
        figure: "terrain",
        from: "levels = 8",
        to: "levels = 11",
        field: "object[0].levels",
        reason: "11 is over the cap of 10 for terrain in scenes",
    },
    Case {
        figure: "terrain",
        from: "levels = 8",
        to: "levels = 0",
        field: "object[0].levels",
        reason: "must be at least 1",
    },
    Case {
        figure: "terrain",
        from: "h = 0.8 ",
        to: "h = 1.5 ",
        field: "object[0].h",
        reason: "strictly between 0 and 1, got 1.5",
    },
    Case {
        figure: "terrain",
        from: "h = 0.8 ",
        to: "h = nan ",
        field: "object[0].h",
        reason: "strictly between 0 and 1, got NaN",
    },
    Case {
        figure: "terrain",
        from: "sigma = 0.6",
        to: "sigma = -0.6",
        field: "object[0].sigma",
        reason: "must be finite and not negative, got -0.6",
    },
    Case {
        figure: "terrain",
        from: "schedule = \"paper\"",
        to: "schedule = \"saupe\"",
        field: "object[0].schedule",
        reason: "unknown schedule `saupe`",
    },
    Case {
        figure: "terrain",
        from: "size = [4.0, 4.0]",
        to: "size = [4.0, 0.0]",
        field: "object[0].size",
        reason: "must be positive and finite, got 0",
    },
    Case {
        figure: "terrain",
        from: "sea_level = 0.0",
        to: "sea_level = inf",
        field: "object[0].sea_level",
        reason: "must be finite, got inf",
    },
    Case {
        figure: "terrain",
        from: "sea_level = 0.0",
        to: "sea_level = 0.0\nradius = 2.0",
        field: "object[0].radius",
        reason: "is not a key of a terrain object",
    },
    Case {
        figure: "terrain",
        from: "[0.06,  0.20, 0.42, 0.12]",
        to: "[0.001,  0.20, 0.42, 0.12]",
        field: "material.land.ramp[2]",
        reason: "heights must increase: 0.001 follows 0.002",
    },
    Case {
        figure: "terrain",
        from: "[0.06,  0.20, 0.42, 0.12]",
        to: "[0.06,  0.20, -0.42, 0.12]",
        field: "material.land.ramp[2]",
        reason: "component 1 must be finite and non-negative, got -0.42",
    },
    Case {
        figure: "terrain",
        from: "[0.06,  0.20, 0.42, 0.12]",
        to: "[nan,  0.20, 0.42, 0.12]",
        field: "material.land.ramp[2]",
        reason: "height must be finite, got NaN",
    },
    Case {
        figure: "terrain",
        from: "ramp = [",
        to: "texture = { type = \"checker\" }\nramp = [",
        field: "material.land.ramp",
        reason: "a texture or a ramp, not both",
    },
    Case {
        figure: "quadrics",
        from: "axis = [0.0, 2.3, 0.0]",
        to: "axis = [0.0, 2.3, 0.0, 1.0]",
        field: "object[2].axis",
        reason: "invalid length 4, expected an array of exactly 3 elements",
    },
    Case {
        figure: "bump-sphere",
        from: "color = [0.78, 0.62, 0.30]",
        to: "color = [0.78, 0.62, 0.30, 0.5, 0.5]",
        field: "material.bumpy.color",
        reason: "invalid length 5, expected an array of exactly 3 elements",
    },
    Case {
        figure: "textured",
        from: "cells = [20.0, 20.0]",
        to: "cells = [20.0]",
        field: "material.floor.texture.cells",
        reason: "invalid length 1, expected an array of exactly 2 elements",
    },
    Case {
        figure: "bump-sphere",
        from: "ka = 0.12",
        to: "ka = 0.12\nreflect = 1.5",
        field: "material.bumpy.reflect",
        reason: "must lie in [0, 1], got 1.5",
    },
    Case {
        figure: "bump-sphere",
        from: "ka = 0.12",
        to: "ka = 0.12\nreflect = 0.6\ntransmit = 0.6",
        field: "material.bumpy.transmit",
        reason: "reflect + transmit must be at most 1",
    },
    Case {
        figure: "bump-sphere",
        from: "k2 = 16.0",
        to: "k2 = 16.0\nh = \"x\"",
        field: "material.bumpy.bump.h",
        reason: "is not a key of a sine bump (its keys: type, k1, k2, filter)",
    },
    Case {
        figure: "quadrics",
        from: "type = \"point\"",
        to: "type = \"point\"\ndirection = [1.0, 1.0, 1.0]",
        field: "light[0].direction",
        reason: "is not a key of a point light",
    },
];

#[test]
fn every_bad_field_is_named_with_its_line() {
    for c in CASES {
        let (text, line) = mutate_in(c.figure, c.from, c.to);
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

/// A material whose mapping does not fit a shape using it: the error points at the
/// mapping key and names the object.
#[test]
fn a_mapping_that_does_not_fit_its_object_is_named() {
    let (text, _) = mutate_in("textured", "material = \"rough\"", "material = \"bricks\"");
    let err = parse_scene(&text, "t.toml").unwrap_err();
    assert_eq!(err.field, "material.bricks.mapping.h");
    assert!(
        err.reason
            .contains("does not apply to a sphere (used by sphere)"),
        "{err}"
    );
    let key_line = text[..text.find("h = [1.3, 0.0]").unwrap()]
        .matches('\n')
        .count()
        + 1;
    assert_eq!(err.position.unwrap().0, key_line, "{err}");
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
fn image_paths_are_relative_to_the_scene_file() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("scenes");
    std::fs::create_dir(&sub).unwrap();
    // A 2x1 image: its left texel red, right texel blue.
    image::RgbImage::from_raw(2, 1, vec![255, 0, 0, 0, 0, 255])
        .unwrap()
        .save(sub.join("lr.png"))
        .unwrap();
    let text = figure("textured")
        .unwrap()
        .toml
        .replace("builtin:bricks.png", "lr.png");
    let path = sub.join("s.toml");
    std::fs::write(&path, &text).unwrap();
    let scene = load_scene(&path).unwrap();
    assert_eq!(scene.objects.len(), 3);
    // From elsewhere, the same text without the directory fails, naming the path.
    let err = parse_scene(&text, "s.toml").unwrap_err();
    assert!(
        err.reason.contains("lr.png") && err.field == "material.bricks.texture.path",
        "{err}"
    );
}

#[test]
fn bezier_and_mesh_inputs_are_checked() {
    let (base, _) = mutate_in(
        "bezier",
        "path = \"builtin:wavy-sheet.patches\"",
        "PLACEHOLDER",
    );
    let cases: &[(&str, &str, &str)] = &[
        (
            "path = \"builtin:wavy-sheet.patches\"\npatches = []",
            "object[0]",
            "exactly one of `patches` and `path`",
        ),
        (
            "patches = [[[0.0, 0.0, 0.0]]]",
            "object[0].patches[0]",
            "16 control points, got 1",
        ),
        (
            "path = \"missing.patches\"",
            "object[0].path",
            "cannot read patch file",
        ),
        (
            "path = \"builtin:bricks.png\"",
            "object[0].path",
            "not UTF-8",
        ),
    ];
    for (to, field, reason) in cases {
        let text = base.replace("PLACEHOLDER", to);
        let err = parse_scene(&text, "b.toml").unwrap_err();
        assert_eq!(err.field, *field, "{err}");
        assert!(err.reason.contains(reason), "{err}");
    }
    let mesh = base.replace("shape = \"bezier\"", "shape = \"mesh\"");
    let err = parse_scene(&mesh.replace("PLACEHOLDER", "path = \"m.stl\""), "m.toml").unwrap_err();
    assert!(err.reason.contains("cannot read mesh"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.stl"), "solid").unwrap();
    std::fs::write(dir.path().join("bad.obj"), "f 1 2 3\n").unwrap();
    let text = mesh.replace("PLACEHOLDER", "path = \"m.stl\"");
    let err = texfrac_scene::parse_scene_in(&text, "m.toml", dir.path()).unwrap_err();
    assert!(err.reason.contains("expected .obj or .ply"), "{err}");
    let text = mesh.replace("PLACEHOLDER", "path = \"bad.obj\"");
    let err = texfrac_scene::parse_scene_in(&text, "m.toml", dir.path()).unwrap_err();
    assert_eq!(err.field, "object[0].path", "{err}");
    let (text, _) = mutate_in("bezier", "renderer = \"priority\"", "renderer = \"raster\"");
    let err = parse_scene(&text, "b.toml").unwrap_err();
    assert_eq!(err.field, "render.renderer");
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

#[test]
fn cylinders_and_cones_need_an_axis() {
    // The axis is also the height: no default could be right, so leaving it out is an
    // error at the object's table, not a unit cylinder pointing up.
    for (shape, axis) in [
        ("cone", "axis = [0.0, 2.3, 0.0]"),
        ("cylinder", "axis = [0.0, 2.2, 0.0]"),
    ] {
        let (text, _) = mutate_in("quadrics", axis, "");
        let err = parse_scene(&text, "q.toml").unwrap_err();
        assert!(err.field.starts_with("object["), "{shape}: {err}");
        assert!(
            err.reason.contains("missing field `axis`"),
            "{shape}: {err}"
        );
        assert!(err.position.is_some(), "{shape}: {err}");
    }
}

#[test]
fn point_files_and_their_radii_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).unwrap();
    write("r.csv", "x,y,z,radius\n0,0,0,1\n1,0,0,2\n");
    write("c.csv", "x,y,z\n0,0,0\n1,0,0\n");
    write("neg.csv", "x,y,z,radius\n0,0,0,1\n1,0,0,-2\n");
    write("cut.csv", "x,y,z\n0,0,0\n1,0\n");
    let (base, _) = mutate(
        "shape = \"sphere\"\ncenter = [-2.3, 1.0, 0.3]\nradius = 1.0\n",
        "shape = \"spheres\"\nPLACEHOLDER\n",
    );
    let with = |keys: &str| base.replace("PLACEHOLDER", keys);
    let cases = [
        (
            "path = \"r.csv\"\nradius = 0.5",
            "object[0].radius",
            "gives every point's radius",
        ),
        ("path = \"c.csv\"", "object[0]", "missing field `radius`"),
        (
            "path = \"c.csv\"\nradius = -1.0",
            "object[0].radius",
            "must be positive",
        ),
        (
            "path = \"neg.csv\"",
            "object[0].path",
            "point 1: radius: must be positive and finite, got -2",
        ),
        (
            "path = \"cut.csv\"\nradius = 1.0",
            "object[0].path",
            "line 3: 2 values, expected 3",
        ),
        (
            "path = \"none.csv\"\nradius = 1.0",
            "object[0].path",
            "cannot read point file",
        ),
        ("radius = 1.0", "object[0]", "missing field `path`"),
    ];
    for (keys, field, reason) in cases {
        let err = texfrac_scene::parse_scene_in(&with(keys), "s.toml", dir.path()).unwrap_err();
        assert_eq!(err.field, field, "{keys}: {err}");
        assert!(err.reason.contains(reason), "{keys}: {err}");
        assert!(err.position.is_some(), "{keys}: {err}");
    }
    let fine = with("path = \"c.csv\"\nradius = 0.25");
    let scene = texfrac_scene::parse_scene_in(&fine, "s.toml", dir.path()).unwrap();
    assert_eq!(scene.inputs.len(), 1, "the point file is an input");
    // Spheres from memory are held to the same limits.
    let mut added = texfrac_scene::parse_scene_in(&fine, "s.toml", dir.path()).unwrap();
    let far = [[1e60, 0.0, 0.0, 1.0]];
    let (set, _) = texfrac_scene::geometry::SphereSet::new(&far).unwrap();
    let err = added
        .add_spheres("far".into(), set.into(), None, None)
        .unwrap_err();
    assert!(
        err.contains("centre: component 0: 1e60 is too large"),
        "{err}"
    );
    let priority = fine.replace("[render]", "[render]\nrenderer = \"priority\"");
    let err = texfrac_scene::parse_scene_in(&priority, "s.toml", dir.path()).unwrap_err();
    assert_eq!(err.field, "object[0].shape", "{err}");
    assert!(err.reason.contains("ray tracer"), "{err}");
}

/// A set that colours its spheres refuses a material that would colour them otherwise.
#[test]
fn colours_of_a_set_clash_with_a_texture_or_ramp() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("c.csv"),
        "x,y,z,radius,red,green,blue\n0,0,0,1,1,0,0\n",
    )
    .unwrap();
    let head = "[camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 40.0\n";
    let set = "[[object]]\nshape = \"spheres\"\npath = \"c.csv\"\nmaterial = \"m\"\n";
    for (material, want) in [
        (
            "[material.m.texture]\ntype = \"checker\"\n",
            "cannot also have a texture",
        ),
        (
            "[material.m]\nramp = [[0.0, 1.0, 1.0, 1.0], [1.0, 0.0, 0.0, 0.0]]\n",
            "cannot also colour by height",
        ),
    ] {
        let text = format!("{head}{material}{set}");
        let e = texfrac_scene::parse_scene_in(&text, "c.toml", dir.path())
            .unwrap_err()
            .to_string();
        let line = text
            .lines()
            .position(|l| l.starts_with("material ="))
            .unwrap()
            + 1;
        let at = format!(
            "c.toml:{line}:12: object[0].material: c.csv gives each sphere its colour: its material {want}"
        );
        assert!(e.starts_with(&at), "{e}\nwant {at}");
    }
}

/// A colour that does not fit the f32 a set holds it in is refused where it is read,
/// as one from memory is (`Scene::add_spheres`), not carried into the render.
#[test]
fn a_colour_past_single_precision_names_its_point() {
    let dir = tempfile::tempdir().unwrap();
    let csv = "x,y,z,radius,red,green,blue\n0,0,0,1,0.5,0.5,0.5\n2,0,0,1,1e39,0.5,0.5\n";
    std::fs::write(dir.path().join("c.csv"), csv).unwrap();
    let text = "[camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 40.0\n\
                [[object]]\nshape = \"spheres\"\npath = \"c.csv\"\n";
    let e = texfrac_scene::parse_scene_in(text, "c.toml", dir.path())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("c.toml:7:8: object[0].path: "), "{e}");
    assert!(
        e.ends_with("c.csv: point 1: colour: inf is not a finite number >= 0"),
        "{e}"
    );
}
