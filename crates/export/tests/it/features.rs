//! Every feature of the scene format reaches both exporters without a refusal: each shape
//! kind the schema lists (with each of its cap and azimuth options), under a plain and a
//! mirroring, non-uniformly scaling transform, in each material variant (every texture
//! kind, every bump kind, every wrap mode, height ramps, mirror and glass). The kinds come
//! from the schema itself, so a new shape, texture or bump kind joins the walk, and an
//! exporter that cannot express it fails here.

use texfrac_export::{MitsubaMode, MitsubaOptions, to_mitsuba, to_povray};
use texfrac_scene::format::{TABLES, Table};
use texfrac_scene::parse_scene;
use texfrac_scene::parse_scene_in;

const CAMERA: &str = "[camera]\neye = [0.0, 1.0, 6.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 40.0\n\
    [render]\nwidth = 32\nheight = 32\n[[light]]\ntype = \"point\"\nposition = [2.0, 5.0, 4.0]\n";

fn kinds(path: &str) -> Vec<&'static Table> {
    TABLES
        .iter()
        .filter(|t| t.path == path && t.kind.is_some())
        .collect()
}

/// A kind's table body: its tag and the example of every key it requires (for a surface
/// given by inline patches or a file, the file), then `extra`.
fn body(t: &Table, extra: &str) -> String {
    let (tag, name) = t.kind.expect("a kind");
    let mut s = format!("{tag} = \"{name}\"\n");
    for k in t.keys {
        let file_choice = k.default.starts_with("one of") && k.name == "path";
        if k.default == "required" || file_choice {
            s += &format!("{} = {}\n", k.name, k.example);
        }
    }
    s + extra
}

/// The material variants: plain, each texture kind under each wrap mode, each bump kind,
/// a height ramp, a mirror, a glass (plain and textured).
fn materials() -> Vec<String> {
    let mut v = vec![
        String::new(),
        "ramp = [[0.0, 0.1, 0.2, 0.3], [1.0, 0.9, 0.8, 0.7]]\n".into(),
    ];
    for t in kinds("material.NAME.texture") {
        for wrap in ["repeat", "clamp", "mirror"] {
            let extra = format!("wrap = \"{wrap}\"\n");
            v.push(format!("[material.m.texture]\n{}", body(t, &extra)));
        }
    }
    for t in kinds("material.NAME.bump") {
        v.push(format!("[material.m.bump]\n{}", body(t, "")));
    }
    v.push("reflect = 0.8\n".into());
    v.push("transmit = 0.7\nior = 1.4\n".into());
    let checker = kinds("material.NAME.texture")[0];
    v.push(format!(
        "transmit = 0.5\n[material.m.texture]\n{}",
        body(checker, "")
    ));
    v
}

/// Each shape kind with each of its cap and azimuth options.
fn objects() -> Vec<String> {
    let mut v = Vec::new();
    for t in kinds("object") {
        let has = |key: &str| t.keys.iter().any(|k| k.name == key);
        let mut extras = vec![String::new()];
        if has("caps") {
            extras = ["both", "none", "bottom", "top"]
                .iter()
                .map(|c| format!("caps = \"{c}\"\n"))
                .collect();
        }
        if has("theta_deg") {
            let thetas = ["[0.0, 120.0]", "[-30.0, 210.0]"];
            let more: Vec<String> = extras
                .iter()
                .flat_map(|e| {
                    thetas
                        .iter()
                        .map(move |th| format!("{e}theta_deg = {th}\n"))
                })
                .collect();
            extras.extend(more);
        }
        if t.kind == Some(("shape", "plane")) {
            extras.push("size = [2.0, 3.0]\n".into());
        }
        v.extend(extras.iter().map(|e| body(t, e)));
    }
    v
}

#[test]
fn every_feature_of_the_format_is_exported_without_refusal() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("mesh.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n",
    )
    .unwrap();
    let points = "x,y,z,radius\n0,0,0,0.5\n1,0.5,0,0.25\n";
    std::fs::write(dir.path().join("points.csv"), points).unwrap();
    let mirror = "transform = { scale = [-1.2, 0.8, 1.0], rotate_deg = [10.0, 30.0, 0.0], translate = [0.1, 0.0, 0.0] }\n";
    // Unmoved, moved by its own transform, and a template placed by an instance.
    let instance =
        format!("name = \"it\"\ntemplate = true\n[[instance]]\nobject = \"it\"\n{mirror}");
    let transforms = ["", mirror, &instance];
    let mut exported = 0;
    let mut refused = Vec::new();
    for object in objects() {
        for material in materials() {
            for transform in transforms {
                let text = format!(
                    "{CAMERA}[material.m]\n{material}[[object]]\n{object}material = \"m\"\n{transform}"
                );
                let scene = parse_scene_in(&text, "walk.toml", dir.path())
                    .unwrap_or_else(|e| panic!("{e}\n{text}"));
                if let Err(e) = to_povray(&scene, "walk") {
                    refused.push(format!("{e}\n{text}"));
                }
                for mode in [MitsubaMode::Aov, MitsubaMode::Diffuse] {
                    let opt = MitsubaOptions {
                        grid: 4,
                        bitmap: 8,
                        mode,
                        ..MitsubaOptions::default()
                    };
                    assert!(
                        to_mitsuba(&scene, &opt).unwrap().xml.contains("<shape"),
                        "{text}"
                    );
                }
                exported += 1;
            }
        }
    }
    assert!(
        refused.is_empty(),
        "{} refusals, the first:\n{}",
        refused.len(),
        refused[0]
    );
    assert!(exported > 500, "{exported} scenes walked");
}

/// A refusal names the place, the object and what it has, one line each, all at once.
#[test]
fn refusals_read_as_scene_errors() {
    use texfrac_export::{ExportError, Refusal};
    let refusal = |object: &str, line, what: &str| Refusal {
        renderer: "POV-Ray",
        object: object.into(),
        origin: Some(texfrac_scene::Origin {
            file: "s.toml".into(),
            line,
            column: 1,
        }),
        what: what.into(),
    };
    let e = ExportError::Unsupported(vec![refusal("a", 3, "x"), refusal("b", 9, "y")]);
    assert_eq!(
        e.to_string(),
        "s.toml:3:1: a: x cannot be exported to POV-Ray\n\
         s.toml:9:1: b: y cannot be exported to POV-Ray"
    );
}

/// The diffuse scene lit by one light at a time: each light's emitter alone, the rest of
/// the text unchanged; AOV scenes have none.
#[test]
fn a_diffuse_scene_can_be_lit_by_each_light_alone() {
    let text = format!(
        "{CAMERA}[[light]]\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n\
         [[object]]\nshape = \"sphere\"\nradius = 1.0\n"
    );
    let scene = texfrac_scene::parse_scene(&text, "two.toml").unwrap();
    let diffuse = MitsubaOptions {
        mode: MitsubaMode::Diffuse,
        ..MitsubaOptions::default()
    };
    let all = to_mitsuba(&scene, &diffuse).unwrap();
    assert_eq!(all.xml.matches("<emitter").count(), 2);
    for (i, kind) in ["point", "directional"].iter().enumerate() {
        let one = all.lit_by(i).unwrap();
        assert_eq!(one.matches("<emitter").count(), 1, "{one}");
        assert!(one.contains(&format!("<emitter type=\"{kind}\"")));
        assert!(one.starts_with(&all.xml[..all.xml.find("  <emitter").unwrap()]));
        assert!(one.ends_with(&all.xml[all.xml.rfind("</emitter>\n").unwrap() + 11..]));
    }
    assert!(all.lit_by(2).is_none());
    assert!(
        to_mitsuba(&scene, &MitsubaOptions::default())
            .unwrap()
            .lit_by(0)
            .is_none()
    );
}

/// A set's spheres carry a bump as one `sphere` object does: the diffuse scene's bump
/// bitmap of a set of one sphere is the single sphere's, value for value.
#[test]
fn a_set_of_spheres_gets_the_bump_bitmap_of_a_sphere() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("one.csv"), "x,y,z,radius\n0,0,0,1.4\n").unwrap();
    let bumpy = "[material.m]\n[material.m.bump]\ntype = \"sine\"\nk1 = 0.06\nk2 = 16.0\n";
    let sphere = "shape = \"sphere\"\nradius = 1.4\n";
    let set = "shape = \"spheres\"\npath = \"one.csv\"\n";
    let diffuse = MitsubaOptions {
        mode: MitsubaMode::Diffuse,
        bitmap: 16,
        ..MitsubaOptions::default()
    };
    let bitmap = |object: &str| {
        let text = format!("{CAMERA}{bumpy}[[object]]\n{object}material = \"m\"\n");
        let scene = parse_scene_in(&text, "b.toml", dir.path()).unwrap();
        let out = to_mitsuba(&scene, &diffuse).unwrap();
        assert_eq!(out.bitmaps.len(), 1, "{object}");
        out.bitmaps[0].data.clone()
    };
    assert_eq!(bitmap(set), bitmap(sphere));
}

/// Instances are exported as instances: the prototype's geometry once, then one small
/// statement a placement, however many there are.
#[test]
fn instances_are_written_once_and_placed_many_times() {
    let mut text = format!(
        "{CAMERA}[[object]]\nshape = \"bezier\"\nname = \"patch\"\ntemplate = true\n\
         transform = {{ scale = [2.0, 1.0, 1.0] }}\npatches = [[{}]]\n",
        (0..16)
            .map(|i| format!("[{}.0, {}.0, {}.0]", i % 4, (i * 7) % 3, i / 4))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let n = 100;
    for k in 0..n {
        text += &format!(
            "[[instance]]\nobject = \"patch\"\ntransform = {{ translate = [{k}.0, 0.0, 0.0] }}\n"
        );
    }
    let scene = parse_scene(&text, "patches.toml").unwrap();
    let pov = to_povray(&scene, "p").unwrap().text;
    assert_eq!(pov.matches("#declare TEXFRAC_P0 = ").count(), 1);
    assert_eq!(
        pov.matches("bicubic_patch").count(),
        1,
        "the patch is written once"
    );
    assert_eq!(pov.matches("object { TEXFRAC_P0 matrix").count(), n);
    let opt = MitsubaOptions {
        grid: 4,
        ..MitsubaOptions::default()
    };
    let mitsuba = to_mitsuba(&scene, &opt).unwrap();
    assert_eq!(mitsuba.meshes.len(), 1, "one tessellation for all");
    assert_eq!(mitsuba.xml.matches("type=\"shapegroup\"").count(), 1);
    assert_eq!(mitsuba.xml.matches("<ref id=\"p0-group\"/>").count(), n);
}

/// A set with a colour a sphere: each sphere its pigment over one declared texture, in one
/// union that a transmitting set's flags cover.
#[test]
fn a_set_with_colours_gives_each_sphere_its_pigment() {
    let dir = tempfile::tempdir().unwrap();
    let csv =
        "x,y,z,radius,red,green,blue\n0,0,0,0.5,1,0,0\n1,0,0,0.5,0,0.5,0\n2,0,0,0.5,0,0,0.25\n";
    std::fs::write(dir.path().join("c.csv"), csv).unwrap();
    for (material, bumped) in [
        ("", false),
        (
            "transmit = 0.5\n[material.m.bump]\ntype = \"sine\"\nk1 = 0.1\nk2 = 4.0\n",
            true,
        ),
    ] {
        let text = format!(
            "{CAMERA}[material.m]\n{material}[[object]]\nshape = \"spheres\"\npath = \"c.csv\"\nmaterial = \"m\"\n"
        );
        let scene = parse_scene_in(&text, "c.toml", dir.path()).unwrap();
        let pov = to_povray(&scene, "c").unwrap().text;
        assert_eq!(
            pov.matches("#declare TEXFRAC_L0 = texture {").count(),
            1,
            "{pov}"
        );
        for c in ["<1, 0, 0>", "<0, 0.5, 0>", "<0, 0, 0.25>"] {
            let want = if bumped {
                format!("rgbt {}, 0.5>", &c[..c.len() - 1])
            } else {
                format!("rgb {c}")
            };
            assert_eq!(
                pov.matches(&format!("pigment {{ {want} }}")).count(),
                1,
                "{want} in {pov}"
            );
        }
        if bumped {
            // The visible set casts no shadow; its opaque copy casts it, unseen.
            let visible = pov.find("no_shadow").expect("flagged");
            assert!(pov[..visible].trim_end().ends_with('}'), "{pov}");
            assert!(pov.contains("no_image no_reflection"), "{pov}");
        }
    }
}
