//! The renderers on scenes that are not figures: a mesh file by both renderers, the
//! object BVH held to the linear scan's answers bit for bit on random scenes, and the
//! figures' point-sampled images, by both renderers, the same whether footprints are
//! computed or not.

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use texfrac_framebuffer::Framebuffer;
use texfrac_render::{Control, RenderError, Renderer, render};
use texfrac_scene::{FIGURES, Scene, load_scene, parse_scene};

#[test]
fn meshes_load_from_obj_and_render_by_both_renderers() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n\
               f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";
    std::fs::write(dir.path().join("octa.obj"), obj).unwrap();
    let text = texfrac_scene::figure("bezier")
        .unwrap()
        .toml
        .replace(
            "path = \"builtin:wavy-sheet.patches\"",
            "path = \"octa.obj\"",
        )
        .replace("shape = \"bezier\"", "shape = \"mesh\"");
    std::fs::write(dir.path().join("s.toml"), &text).unwrap();
    let mut scene = load_scene(&dir.path().join("s.toml")).unwrap();
    scene.override_settings(Some(96), Some(96), None).unwrap();
    assert!(scene.objects[0].shape().is_closed());
    scene.settings.renderer = Renderer::Raytrace;
    let (a, _) = render(&scene, &Control::new()).unwrap();
    scene.settings.renderer = Renderer::Priority;
    let (b, _) = render(&scene, &Control::new()).unwrap();
    let count = |fb: &Framebuffer| fb.pixels().iter().filter(|p| p.id == 1).count();
    assert!(count(&a) > 100, "the octahedron is visible: {}", count(&a));
    let (ca, cb) = (count(&a) as f64, count(&b) as f64);
    assert!((ca - cb).abs() <= 0.05 * ca, "coverage {ca} vs {cb}");
}

/// A scene whose materials all read point lookups computes no footprints at its hits or
/// pieces (nothing would read them); with an unused filtered material added, it computes
/// them everywhere, and every figure's image, mirrors and glass included, keeps every bit,
/// by ray tracing and, where the figure allows it, by visible priority.
#[test]
fn footprints_change_no_point_sampled_image() {
    let filtered = texfrac_scene::figure("textured").unwrap().scene().unwrap();
    let unused = filtered
        .materials
        .iter()
        .find(|m| {
            m.texture
                .as_ref()
                .is_some_and(|l| !l.texture.is_point_filter())
        })
        .expect("the textured figure filters a texture")
        .clone();
    let mut by_priority = 0;
    for f in FIGURES {
        for renderer in [Renderer::Raytrace, Renderer::Priority] {
            let mut scene: Scene = f.scene().unwrap().point_sampled();
            scene.settings.renderer = renderer;
            scene
                .override_settings(Some(48), Some(40), Some(4))
                .unwrap();
            let without = match render(&scene, &Control::new()) {
                Ok((fb, _)) => fb,
                // Unbounded objects and tile sets have no pieces to draw.
                Err(RenderError::Unsupported { .. }) if renderer == Renderer::Priority => {
                    continue;
                }
                Err(e) => panic!("{}: {e}", f.name),
            };
            by_priority += usize::from(renderer == Renderer::Priority);
            scene.materials.push(unused.clone());
            let (with, _) = render(&scene, &Control::new()).unwrap();
            assert!(
                bits(&without) == bits(&with),
                "{} by {renderer:?}: footprints changed the image",
                f.name
            );
        }
    }
    assert!(
        by_priority >= 2,
        "{by_priority} figures drawn by visible priority"
    );
}

/// Every pixel's bits: colour and every AOV.
fn bits(fb: &Framebuffer) -> Vec<u32> {
    fb.pixels()
        .iter()
        .flat_map(|p| {
            let floats = p
                .color
                .into_iter()
                .chain([p.depth])
                .chain(p.normal)
                .chain(p.uv);
            floats.map(f32::to_bits).chain([p.id]).collect::<Vec<_>>()
        })
        .collect()
}

/// A scene of spheres, boxes of cylinders and an infinite floor, with coincident
/// duplicates (ties between objects) and a mirror, from `seed`.
fn random_scene(seed: u64, n: usize) -> String {
    let mut rng = Pcg32::seed_from_u64(seed);
    let mut next = || rng.random::<f64>();
    let mut text = String::from(
        "[camera]\neye = [0.0, 6.0, 14.0]\nlook_at = [0.0, 0.5, 0.0]\nfov_deg = 45.0\n\
         [render]\nwidth = 48\nheight = 40\n\
         [[light]]\ntype = \"point\"\nposition = [4.0, 9.0, 6.0]\n\
         [material.mirror]\nreflect = 0.5\n\
         [[object]]\nshape = \"plane\"\n",
    );
    for k in 0..n {
        let c = [8.0 * next() - 4.0, 2.0 * next(), 8.0 * next() - 4.0];
        let r = 0.2 + 0.8 * next();
        let material = if k % 5 == 0 {
            "material = \"mirror\"\n"
        } else {
            ""
        };
        let object = if next() < 0.6 {
            format!(
                "shape = \"sphere\"\ncenter = [{}, {}, {}]\nradius = {r}\n",
                c[0], c[1], c[2]
            )
        } else {
            format!(
                "shape = \"cylinder\"\nbase = [{}, {}, {}]\naxis = [0.3, 1.0, 0.2]\nradius = {r}\n",
                c[0], c[1], c[2]
            )
        };
        let copies = if next() < 0.2 { 2 } else { 1 };
        for _ in 0..copies {
            text.push_str(&format!("[[object]]\n{object}{material}"));
        }
    }
    text
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The BVH finds what the linear scan finds: the same nearest object (the first in
    /// file order on a tie), so both renderers' images agree in every bit.
    #[test]
    fn object_bvh_equals_the_linear_scan(seed in any::<u64>(), n in 1usize..60) {
        let mut scene = parse_scene(&random_scene(seed, n), "random.toml").unwrap();
        for renderer in [Renderer::Raytrace, Renderer::Priority] {
            scene.settings.renderer = renderer;
            if renderer == Renderer::Priority {
                // The priority renderer needs finite planes: drop the floor.
                scene.objects.remove(0);
            }
            let (a, _) = render(&scene, &Control::new()).unwrap();
            let (b, _) = render(&scene, &Control::new().linear_scan(true)).unwrap();
            prop_assert!(bits(&a) == bits(&b), "{renderer:?}: BVH and linear scan differ");
        }
    }
}
