//! Golden-image regression test of every built-in figure at its full 512 x 512 size, with
//! point lookups, drawn by the renderer its scene names (ray tracing or visible priority).
//!
//! The renderer is deterministic `f64` code, so on the same kind of machine the image is
//! expected to be bit-identical. The comparison still leaves room for what can
//! legitimately differ between machines and compilers: the last bits of `sin`, `atan2`,
//! `powf` from the platform's libm, which move an 8-bit code by at most 1 except on
//! silhouette and shadow-edge pixels, where a 1-ulp change can flip which surface a ray
//! hits. So the test requires
//! * at most 0.1% of pixels (262 of 262,144) to differ by more than 1 code value in any
//!   channel (about a third of the figure's silhouette pixels), and
//! * PSNR of at least 50 dB over the whole image.
//!
//! A real change (moved light, different shading, a broken intersection) changes tens of
//! thousands of pixels and fails both. On failure the render, the reference and a diff
//! heat map (x8) are written to `target/test-failures/golden/`. Regenerate the
//! references after an intended change with `TEXFRAC_BLESS=1 cargo test -p texfrac-tests
//! --test it golden::`, look at them, and commit them.

use texfrac_framebuffer::{PngEncoding, Rgb8Image};
use texfrac_render::{Control, render};
use texfrac_scene::{FIGURES, Scene};
use texfrac_tests::{blessing, failure_dir, reference_dir};

#[test]
fn figures_match_their_golden_images() {
    // Point lookups: the golden images are the reference for point sampling, what the
    // peers are compared with.
    let scenes = FIGURES
        .iter()
        .map(|f| (f.name, f.scene().unwrap().point_sampled()));
    check_golden(scenes, "golden");
}

/// The figures with textures or bumps as `texfrac figures` draws them, filters on, held
/// to their own golden images in `reference/golden/filtered/` (the filters' exactness is
/// tested against oracles in texfrac-texture; this catches a change in the pictures).
#[test]
fn filtered_figures_match_their_golden_images() {
    let scenes = FIGURES.iter().filter_map(|f| {
        let scene = f.scene().unwrap();
        let filtered = scene
            .materials
            .iter()
            .any(|m| m.texture.is_some() || m.bump.is_some());
        filtered.then_some((f.name, scene))
    });
    check_golden(scenes, "golden/filtered");
}

/// Renders each `(name, scene)` with the renderer its scene names and holds it to
/// `reference/FOLDER/NAME.png` (or writes it there when blessing).
fn check_golden<'a>(scenes: impl Iterator<Item = (&'a str, Scene)>, folder: &str) {
    let mut failures = Vec::new();
    for (name, scene) in scenes {
        let (fb, stats) = render(&scene, &Control::new()).unwrap();
        assert_eq!(stats.non_finite, 0);
        let actual = fb.to_rgb8(PngEncoding::Srgb);
        let path = reference_dir().join(folder).join(format!("{name}.png"));
        if blessing() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            actual.write_png(&path).unwrap();
            continue;
        }
        let reference = Rgb8Image::load_png(&path)
            .unwrap_or_else(|e| panic!("{e} (run with TEXFRAC_BLESS=1 to create it)"));
        let diff = actual.diff(&reference).unwrap();
        let over = diff.fraction_over(1);
        println!(
            "{folder}/{name}: max diff {}, {:.4}% of pixels over 1, PSNR {:.1} dB",
            diff.max_abs(),
            100.0 * over,
            diff.psnr()
        );
        if over > 0.001 || diff.psnr() < 50.0 {
            let dir = failure_dir(folder);
            actual
                .write_png(&dir.join(format!("{name}-actual.png")))
                .unwrap();
            reference
                .write_png(&dir.join(format!("{name}-reference.png")))
                .unwrap();
            actual
                .diff_image(&reference, 8.0)
                .unwrap()
                .write_png(&dir.join(format!("{name}-diff.png")))
                .unwrap();
            failures.push(format!(
                "{folder}/{name}: {:.4}% of pixels differ by more than 1, PSNR {:.1} dB; images in {}",
                100.0 * over,
                diff.psnr(),
                dir.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
