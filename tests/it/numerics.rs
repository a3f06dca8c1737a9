//! No NaN or infinity ever reaches the framebuffer: random scenes through both renderers,
//! and rays aimed at the awkward points (a sphere's pole, a cone's apex, a mesh's vertices
//! and edges), starting on surfaces, and grazing silhouettes, through the full shading
//! pipeline (shadows, mirror and refraction rays).

use std::fmt::Write as _;

use glam::{DVec2, DVec3};
use proptest::prelude::*;
use texfrac_geometry::{Part, Ray};
use texfrac_render::{Control, Renderer, SceneWorld, render};
use texfrac_scene::{Scene, ShapeSpec, parse_scene};
use texfrac_shading::{Whitted, World};

/// One random object, written as scene-file TOML.
#[derive(Clone, Debug)]
enum Obj {
    Sphere(f64, [f64; 3], [f64; 2]),
    Cylinder(f64, [f64; 3], &'static str),
    Cone(f64, f64, [f64; 3], &'static str),
    Rect([f64; 2], [f64; 3]),
    Terrain(u32, f64, u64),
}

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

fn vec3(r: f64) -> impl Strategy<Value = [f64; 3]> {
    [-r..r, -r..r, -r..r]
}

fn caps() -> impl Strategy<Value = &'static str> {
    prop_oneof![Just("both"), Just("none"), Just("bottom"), Just("top")]
}

fn obj() -> impl Strategy<Value = Obj> {
    prop_oneof![
        (
            log_uniform(1e-3, 1e3),
            vec3(5.0),
            (-180.0f64..180.0, 0.0f64..360.0)
        )
            .prop_map(|(r, c, (a, span))| Obj::Sphere(r, c, [a, a + span.max(1.0)])),
        (log_uniform(1e-3, 1e2), vec3(2.0), caps()).prop_map(|(r, a, c)| Obj::Cylinder(r, a, c)),
        (log_uniform(1e-3, 1e2), 0.0f64..2.0, vec3(2.0), caps())
            .prop_map(|(r, k, a, c)| Obj::Cone(r, r * k, a, c)),
        ([log_uniform(1e-2, 1e2), log_uniform(1e-2, 1e2)], vec3(1.0))
            .prop_map(|(s, n)| Obj::Rect(s, n)),
        (1u32..5, 0.05f64..0.95, any::<u64>()).prop_map(|(l, h, s)| Obj::Terrain(l, h, s)),
    ]
}

fn scene_text(objs: &[Obj], eye: [f64; 3], materials: &[(f64, f64)]) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "[camera]\neye = {eye:?}\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 60.0\n\
         [render]\nwidth = 12\nheight = 12\nmax_depth = 4\n\
         [[light]]\ntype = \"point\"\nposition = [3.0, 7.0, 5.0]\n\
         [[light]]\ntype = \"directional\"\ndirection = [-1.0, -1.0, 0.3]"
    );
    for (k, (reflect, transmit)) in materials.iter().enumerate() {
        let _ = writeln!(
            t,
            "[material.m{k}]\nreflect = {reflect}\ntransmit = {}\nior = 1.5",
            transmit * (1.0 - reflect)
        );
    }
    for (i, o) in objs.iter().enumerate() {
        let m = i % materials.len();
        let _ = writeln!(t, "[[object]]\nmaterial = \"m{m}\"");
        match o {
            Obj::Sphere(r, c, th) => {
                let _ = writeln!(
                    t,
                    "shape = \"sphere\"\nradius = {r}\ncenter = {c:?}\ntheta_deg = {th:?}"
                );
            }
            Obj::Cylinder(r, a, caps) => {
                let _ = writeln!(
                    t,
                    "shape = \"cylinder\"\nradius = {r}\naxis = {a:?}\ncaps = \"{caps}\""
                );
            }
            Obj::Cone(r0, r1, a, caps) => {
                let _ = writeln!(
                    t,
                    "shape = \"cone\"\nradius_base = {r0}\nradius_top = {r1}\naxis = {a:?}\ncaps = \"{caps}\""
                );
            }
            Obj::Rect(s, n) => {
                let _ = writeln!(t, "shape = \"plane\"\nsize = {s:?}\nnormal = {n:?}");
            }
            Obj::Terrain(l, h, seed) => {
                let _ = writeln!(
                    t,
                    "shape = \"terrain\"\nlevels = {l}\nh = {h}\nseed = {seed}\nsize = [3.0, 3.0]"
                );
            }
        }
    }
    t
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Random scenes (radii 1e-3..1e3, partial spheres, open and capped quadrics,
    /// rectangles, terrains; mirrors and glass) through both renderers: every pixel finite.
    #[test]
    fn random_scenes_render_finite(
        objs in prop::collection::vec(obj(), 1..6),
        eye in vec3(20.0),
        materials in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0), 1..3),
    ) {
        prop_assume!(DVec3::from(eye).length() > 0.5);
        let text = scene_text(&objs, eye, &materials);
        let scene = match parse_scene(&text, "random.toml") {
            Ok(s) => s,
            // Some random parameters are invalid (a zero-length axis); those are the
            // scene-error tests' business.
            Err(_) => return Ok(()),
        };
        for (name, result) in [("raytrace", render(&scene, &Control::new().renderer(Renderer::Raytrace))), ("priority", render(&scene, &Control::new().renderer(Renderer::Priority)))] {
            let (fb, stats) = result.unwrap();
            prop_assert_eq!(stats.non_finite, 0, "{}: {}", name, text);
            prop_assert!(fb.pixels().iter().all(|p| p.color.iter().all(|c| c.is_finite())
                && p.depth.is_finite() && p.normal.iter().all(|c| c.is_finite())));
        }
    }
}

fn awkward_scene() -> Scene {
    parse_scene(
        r#"
[camera]
eye = [0.0, 2.0, 9.0]
look_at = [0.0, 0.0, 0.0]
fov_deg = 45.0
[render]
max_depth = 6
[[light]]
type = "point"
position = [2.0, 8.0, 4.0]
[material.glass]
transmit = 0.8
reflect = 0.2
ior = 1.5
[material.mirror]
reflect = 0.9
[[object]]
shape = "sphere"
radius = 1.0
center = [-2.5, 0.0, 0.0]
material = "glass"
[[object]]
shape = "cone"
radius_base = 1.0
radius_top = 0.0
axis = [0.0, 2.0, 0.0]
caps = "bottom"
material = "mirror"
[[object]]
shape = "terrain"
levels = 3
h = 0.7
seed = 4
size = [2.0, 2.0]
center = [2.5, 0.0, 0.0]
material = "mirror"
"#,
        "awkward.toml",
    )
    .unwrap()
}

/// Rays at the sphere's poles, the cone's apex and rim, and every vertex and edge
/// midpoint of the terrain mesh, from outside, from the point itself (along and against
/// the normal), and grazing (along a tangent): the radiance is finite every time.
#[test]
fn awkward_points_shade_finite() {
    let scene = awkward_scene();
    let world = SceneWorld::new(&scene);
    let tracer = Whitted {
        max_depth: 6,
        shadows: true,
        ..Whitted::default()
    };
    let mut targets: Vec<(DVec3, DVec3)> = Vec::new();
    let sphere = scene.objects[0].shape();
    for v in [0.0, 1.0] {
        for u in [0.0, 0.25, 0.5] {
            let s = sphere.surface(Part::Body, DVec2::new(u, v)).unwrap();
            targets.push((s.p, s.n));
        }
    }
    let cone = scene.objects[1].shape();
    for (part, uv) in [
        (Part::Body, DVec2::new(0.3, 1.0)),
        (Part::Body, DVec2::new(0.7, 0.0)),
        (Part::BottomCap, DVec2::new(0.2, 1.0)),
        (Part::BottomCap, DVec2::new(0.5, 0.0)),
    ] {
        let s = cone.surface(part, uv).unwrap();
        targets.push((s.p, s.n));
    }
    let ShapeSpec::Terrain { mesh, .. } = &scene.objects[2].spec else {
        panic!("the third object is the terrain")
    };
    let p = mesh.positions();
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|k| p[k as usize]);
        let n = (b - a).cross(c - a).normalize();
        for q in [a, b, c, 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)] {
            targets.push((q, n));
        }
    }
    let mut rays = 0;
    for (q, n) in targets {
        let t = n.any_orthonormal_vector();
        let from_eye = Ray::new(DVec3::new(0.3, 4.0, 9.0), q - DVec3::new(0.3, 4.0, 9.0));
        for ray in [
            from_eye,
            Ray::new(q, n),
            Ray::new(q, -n),
            Ray::new(q, t),
            Ray::new(q - 3.0 * t, t),
            Ray::new(q + n * 1e-12 - 3.0 * t, t),
        ] {
            let c = tracer.radiance(&world, &ray);
            assert!(c.is_finite(), "radiance {c} for {ray:?}");
            if let Some(h) = world.shading_hit(&ray, f64::INFINITY) {
                assert!(h.t.is_finite() && h.ns.is_finite() && h.ng.is_finite());
            }
            rays += 1;
        }
    }
    assert!(rays > 2000, "{rays}");
}
