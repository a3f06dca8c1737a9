//! Instances render as the objects they stand for: a prototype placed by an instance
//! looks as the same object given the two transforms as one, and a height ramp moves
//! with its instance.

use texfrac_framebuffer::Framebuffer;
use texfrac_render::{Control, render};
use texfrac_scene::parse_scene_in;

const LOOK: &str = "[render]\nwidth = 96\nheight = 80\n\
     [material.m]\ncolor = [0.8, 0.2, 0.2]\nks = 0.4\n\
     [material.m.texture]\ntype = \"checker\"\ncells = [6.0, 3.0]\n\
     colors = [[0.9, 0.9, 0.9], [0.1, 0.1, 0.1]]\n";

/// The camera and a light, raised by `y`, and the materials.
fn head(y: f64) -> String {
    format!(
        "[camera]\neye = [0.0, {}, 7.0]\nlook_at = [0.0, {}, 0.0]\nfov_deg = 45.0\n\
         [[light]]\ntype = \"point\"\nposition = [4.0, {}, 6.0]\n{LOOK}",
        y + 3.5,
        y + 0.5,
        y + 8.0
    )
}

fn scene(text: &str) -> texfrac_scene::Scene {
    let assets = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/scenes/assets");
    parse_scene_in(text, "s.toml", std::path::Path::new(assets))
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn rendered(text: &str) -> Framebuffer {
    render(&scene(text), &Control::new()).unwrap().0
}

/// The largest colour difference where both images see the same thing, and the number of
/// pixels where one sees a surface and the other does not.
fn compare(a: &Framebuffer, b: &Framebuffer) -> (f32, usize) {
    let (mut worst, mut coverage) = (0.0f32, 0);
    for (p, q) in a.pixels().iter().zip(b.pixels()) {
        if (p.id == 0) != (q.id == 0) {
            coverage += 1;
        } else {
            let d = (0..3).map(|c| (p.color[c] - q.color[c]).abs());
            worst = worst.max(d.fold(0.0, f32::max));
        }
    }
    (worst, coverage)
}

/// Shapes of each kind, with a transform of their own.
const SHAPES: [&str; 4] = [
    "shape = \"sphere\"\nradius = 1.0\ncenter = [0.0, 1.0, 0.0]",
    "shape = \"cylinder\"\naxis = [0.0, 1.5, 0.3]\nradius = 0.7\ntransform = { rotate_deg = [0.0, 20.0, 0.0] }",
    "shape = \"mesh\"\npath = \"octahedron.obj\"\ntransform = { scale = [1.0, 1.5, 0.8] }",
    "shape = \"plane\"\nsize = [2.0, 1.5]\nnormal = [0.0, 0.3, 1.0]",
];

#[test]
fn an_instance_looks_as_the_object_placed_by_both_transforms() {
    let placement = "{ scale = [1.3, -0.7, 1.1], rotate_deg = [15.0, 40.0, 5.0], translate = [0.3, 1.2, -0.5] }";
    for shape in SHAPES {
        let mut scene = scene(&format!(
            "{}[[object]]\n{shape}\nname = \"p\"\ntemplate = true\nmaterial = \"m\"\n\
             [[instance]]\nobject = \"p\"\ntransform = {placement}\n",
            head(0.0)
        ));
        let instanced = render(&scene, &Control::new()).unwrap().0;
        // The same object, its two transforms composed as the loader composes them.
        let o = &scene.objects[0];
        let (spec, surface) = (o.spec.clone(), o.surface);
        let alone = texfrac_scene::Object::new("p".into(), spec, o.transform, o.material, surface);
        scene.objects = vec![alone.unwrap()];
        let once = render(&scene, &Control::new()).unwrap().0;
        let seen = instanced.pixels().iter().filter(|p| p.id > 0).count();
        let (worst, coverage) = compare(&instanced, &once);
        eprintln!("{shape}: {seen} pixels seen, colour {worst}, coverage {coverage}");
        assert!(seen > 100, "{shape}: {seen} pixels seen");
        assert!(
            worst < 1e-5 && coverage <= 2,
            "{shape}: colour {worst}, coverage {coverage}"
        );
    }
}

#[test]
fn a_height_ramp_moves_with_its_instance() {
    let ramp = "[material.r]\nramp = [[0.0, 0.1, 0.2, 0.9], [1.0, 0.9, 0.8, 0.1]]\n";
    let cone = "shape = \"cone\"\naxis = [0.0, 1.0, 0.0]\nradius_base = 1.0\nmaterial = \"r\"\n";
    let here = rendered(&format!("{}{ramp}[[object]]\n{cone}", head(0.0)));
    let lifted = rendered(&format!(
        "{}{ramp}[[object]]\n{cone}name = \"c\"\ntemplate = true\n\
         [[instance]]\nobject = \"c\"\ntransform = {{ translate = [0.0, 5.0, 0.0] }}\n",
        head(5.0)
    ));
    let seen = here.pixels().iter().filter(|p| p.id > 0).count();
    let (worst, coverage) = compare(&here, &lifted);
    assert!(seen > 100, "{seen} pixels seen");
    assert!(
        worst < 1e-5 && coverage <= 2,
        "colour {worst}, coverage {coverage}"
    );
}
