//! README's example scene is a scene: its first ```toml block parses, and rendered small it
//! shows what the text around it says (a red sphere on a checkered floor).

use texfrac_render::{Control, render};
use texfrac_scene::{ShapeSpec, parse_scene};
use texfrac_tests::workspace_root;

/// The first ```toml block of `text`.
fn first_toml_block(text: &str) -> Option<&str> {
    let start = text.find("```toml\n")? + "```toml\n".len();
    let len = text[start..].find("```")?;
    Some(&text[start..start + len])
}

#[test]
fn the_first_toml_block_is_found() {
    let text = "# t\n```sh\nls\n```\n```toml\na = 1\n```\n```toml\nb = 2\n```\n";
    assert_eq!(first_toml_block(text), Some("a = 1\n"));
    assert_eq!(first_toml_block("```toml\nunclosed"), None);
}

#[test]
fn readmes_example_scene_renders_a_red_sphere_on_a_checkered_floor() {
    let readme = std::fs::read_to_string(workspace_root().join("README.md")).unwrap();
    let toml = first_toml_block(&readme).expect("README.md has no ```toml block");
    let mut scene = parse_scene(toml, "README.md").unwrap_or_else(|e| panic!("{e}"));
    let kinds: Vec<bool> = scene
        .objects
        .iter()
        .map(|o| matches!(o.spec, ShapeSpec::Sphere { .. }))
        .collect();
    assert_eq!(kinds, [true, false], "a sphere, then the floor");
    // Small, so the test costs milliseconds; the text's claims hold at any size.
    (scene.settings.width, scene.settings.height) = (64, 48);
    let (fb, _) = render(&scene, &Control::new()).unwrap();

    let centre = fb.get(32, 24);
    assert_eq!(centre.id, 1, "the sphere fills the middle of the image");
    let [r, g, b] = centre.color;
    assert!(
        r > 2.0 * g && r > 2.0 * b,
        "the sphere is red: {:?}",
        centre.color
    );

    let ids = |id| fb.pixels().iter().filter(move |p| p.id == id);
    let background = ids(0).count();
    assert!(
        background > 0 && background < fb.pixels().len() / 2,
        "{background} background pixels"
    );
    // A checker: along the bottom row (lit floor, the shadow falls behind the sphere) the
    // brightness jumps between light and dark squares; a plain floor would change smoothly.
    let row: Vec<f32> = (0..fb.width())
        .map(|x| fb.get(x, fb.height() - 1))
        .inspect(|p| assert_eq!(p.id, 2, "the bottom row is floor"))
        .map(|p| p.color.iter().sum())
        .collect();
    let jumps = row
        .windows(2)
        .filter(|w| w[0].max(w[1]) > 3.0 * w[0].min(w[1]))
        .count();
    assert!(
        jumps >= 2,
        "{jumps} light-dark edges along the floor: {row:?}"
    );
}
