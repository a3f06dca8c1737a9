//! `[[instance]]` tables: a named object placed again, its shape shared, and every way
//! of getting one wrong named with its place in the file.

use std::path::Path;
use std::sync::Arc;

use texfrac_scene::glam::DVec3;
use texfrac_scene::{ShapeSpec, parse_scene, parse_scene_in};

const HEAD: &str = "[camera]\neye = [0.0, 2.0, 8.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 40.0\n";

/// A template mesh (the repository's octahedron) and `instances` after it.
fn forest(instances: &str) -> String {
    format!(
        "{HEAD}[[object]]\nshape = \"mesh\"\npath = \"octahedron.obj\"\nname = \"tree\"\n\
         template = true\ntransform = {{ scale = [1.0, 2.0, 1.0] }}\n{instances}"
    )
}

fn assets() -> &'static Path {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/scenes/assets"
    ))
}

#[test]
fn instances_share_their_prototype_and_a_template_is_not_drawn() {
    let mut text = String::new();
    for k in 0..50 {
        text += &format!(
            "[[instance]]\nobject = \"tree\"\ntransform = {{ translate = [{}.0, 0.0, 0.0] }}\n",
            3 * k
        );
    }
    let scene = parse_scene_in(&forest(&text), "forest.toml", assets()).unwrap();
    assert_eq!(scene.objects.len(), 50, "the template is not drawn");
    let first = scene.objects[0].instance.as_ref().expect("an instance");
    let ShapeSpec::Mesh { mesh, .. } = &first.of.spec else {
        panic!("a mesh prototype");
    };
    for (k, o) in scene.objects.iter().enumerate() {
        let i = o.instance.as_ref().unwrap();
        assert!(Arc::ptr_eq(&i.of, &first.of), "one prototype for all");
        let ShapeSpec::Mesh { mesh: m, .. } = &o.spec else {
            panic!("{}", o.name);
        };
        assert!(Arc::ptr_eq(m, mesh), "{} shares the triangles", o.name);
        assert_eq!(o.name, format!("instance[{k}]"));
        // Placed after the prototype's own stretch along y.
        let b = o.bounds();
        let shift = DVec3::new(3.0 * k as f64, 0.0, 0.0);
        let want = i.of.bounds();
        assert!(((b.min - shift) - want.min).abs().max_element() < 1e-12);
        assert!(((b.max - shift) - want.max).abs().max_element() < 1e-12);
        assert_eq!(
            o.transform.point(DVec3::Y),
            DVec3::new(3.0 * k as f64, 2.0, 0.0)
        );
    }
    assert_eq!(
        scene.objects[0].origin.as_ref().unwrap().to_string(),
        "forest.toml:11:1"
    );
}

#[test]
fn a_drawn_object_can_be_placed_again() {
    let text = format!(
        "{HEAD}[[object]]\nshape = \"sphere\"\nradius = 1.0\nname = \"ball\"\n\
         [[instance]]\nobject = \"ball\"\nname = \"ball, again\"\n\
         transform = {{ translate = [3.0, 0.0, 0.0] }}\n"
    );
    let scene = parse_scene(&text, "balls.toml").unwrap();
    let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["ball", "ball, again"]);
    assert!(scene.objects[0].instance.is_none());
}

#[test]
fn a_matrix_places_as_the_same_rotation_and_translation_do() {
    let by_keys = "transform = { rotate_deg = [0.0, 90.0, 0.0], translate = [2.0, 1.0, 0.0] }";
    let by_matrix = "[instance.transform]\nmatrix = [[0.0, 0.0, 1.0, 2.0], [0.0, 1.0, 0.0, 1.0], \
                     [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]";
    let place = |t: &str| {
        let text = forest(&format!("[[instance]]\nobject = \"tree\"\n{t}\n"));
        let scene = parse_scene_in(&text, "s.toml", assets()).unwrap();
        scene.objects[0].instance.as_ref().unwrap().placement
    };
    let (a, b) = (place(by_keys), place(by_matrix));
    for p in [DVec3::ZERO, DVec3::X, DVec3::new(0.3, -2.0, 5.0)] {
        assert!((a.point(p) - b.point(p)).length() < 1e-12, "{p}");
    }
}

/// The error `text` gives, as the CLI prints it.
fn error(text: &str) -> String {
    parse_scene_in(text, "s.toml", assets())
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_instances_are_named_with_their_place() {
    let one = |t: &str| forest(&format!("[[instance]]\nobject = \"tree\"\n{t}\n"));
    let cases = [
        (
            forest("[[instance]]\nobject = \"bush\"\n"),
            "s.toml:12:10: instance[0].object: no `[[object]]` is named `bush`",
        ),
        (
            one(
                "transform = { matrix = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], \
                 [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0]] }",
            ),
            "instance[0].transform.matrix[3]: must be [0.0, 0.0, 0.0, 1.0]",
        ),
        (
            one(
                "transform = { matrix = [[1.0, 0.0, 0.0, 0.0], [2.0, 0.0, 0.0, 0.0], \
                 [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]] }",
            ),
            "instance[0].transform.matrix: transform is singular",
        ),
        (
            one(
                "transform = { translate = [1.0, 0.0, 0.0], matrix = [[1.0, 0.0, 0.0, 0.0], \
                 [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]] }",
            ),
            "instance[0].transform.matrix: give `matrix` or `translate`",
        ),
        (
            one("transform = { matrix = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] }"),
            "instance[0].transform.matrix: invalid length 3",
        ),
        (
            one("colour = \"red\""),
            "s.toml:13:1: instance[0].colour: unknown field `colour`",
        ),
        (
            forest(""),
            "s.toml:9:12: object[0].template: template `tree` is placed by no `[[instance]]`",
        ),
        (
            format!("{HEAD}[[object]]\nshape = \"sphere\"\nradius = 1.0\ntemplate = true\n"),
            "object[0].template: a template needs a `name`",
        ),
        (
            format!(
                "{HEAD}[[object]]\nshape = \"sphere\"\nradius = 1.0\nname = \"b\"\n\
                 [[object]]\nshape = \"sphere\"\nradius = 2.0\nname = \"b\"\n\
                 [[instance]]\nobject = \"b\"\n"
            ),
            "instance[0].object: object[0] and object[1] are both named `b`",
        ),
    ];
    for (text, want) in cases {
        let got = error(&text);
        assert!(got.contains(want), "want `{want}` in\n{got}\nfrom\n{text}");
    }
}
