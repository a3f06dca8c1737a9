//! The fast check against the stored references (reference/FIGURE/, written by
//! tools/update-reference with POV-Ray 3.7.0.10 and Mitsuba 3.9.1): texfrac renders every
//! figure at 128 x 128 now and is judged by the same thresholds as the live run, with no
//! external renderer installed. CI also re-renders live (tools/test).

use std::path::PathBuf;

use texfrac_crossval::{
    THRESHOLDS, compare_mitsuba, compare_povray, figure_limits, figure_scene, judge,
};
use texfrac_framebuffer::{PngEncoding, Rgb8Image, read_exr_channels};
use texfrac_render::{Control, render};
use texfrac_scene::FIGURES;

fn reference(fig: &str, file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../reference")
        .join(fig)
        .join(file)
}

#[test]
fn every_figure_has_stored_references_and_thresholds() {
    for f in FIGURES {
        assert!(
            THRESHOLDS.iter().any(|t| t.figure == f.name),
            "{}: no thresholds",
            f.name
        );
        for file in [
            "povray-128.png",
            "mitsuba-aov-128.exr",
            "mitsuba-diffuse-128.exr",
            "mitsuba-aov.xml",
            "mitsuba-diffuse.xml",
            "povray-512.png",
        ] {
            assert!(
                reference(f.name, file).exists(),
                "{}: reference/{}/{file} is missing (tools/update-reference writes it)",
                f.name,
                f.name
            );
        }
    }
}

#[test]
fn texfrac_stands_within_its_thresholds_of_the_stored_renders() {
    let mut failures = Vec::new();
    for f in FIGURES {
        let t = THRESHOLDS.iter().find(|t| t.figure == f.name).unwrap();
        let scene = figure_scene(f.name, 128, 1).unwrap();
        let (fb, _) = render(&scene, &Control::new()).unwrap();
        let mask = texfrac_crossval::compare::silhouettes(&fb);
        let ours = fb.to_rgb8(PngEncoding::Linear);
        let theirs = Rgb8Image::load_png(&reference(f.name, "povray-128.png")).unwrap();
        let pov = compare_povray(&ours, &theirs, &mask, None).unwrap();
        let (_, _, aov) = read_exr_channels(&reference(f.name, "mitsuba-aov-128.exr")).unwrap();
        let (_, _, diffuse) =
            read_exr_channels(&reference(f.name, "mitsuba-diffuse-128.exr")).unwrap();
        let mit = compare_mitsuba(&scene, f.name, &fb, &mask, &aov, &diffuse, None).unwrap();
        let checks = judge(&figure_limits(t, 128), Some(&pov), Some(&mit));
        assert_eq!(checks.len(), 6, "{}: every comparison judged", f.name);
        for c in &checks {
            eprintln!(
                "{:<17} {:<45} {:>12.4e} (limit {:.4e}) {}",
                f.name,
                c.what,
                c.value,
                c.limit,
                if c.passed { "pass" } else { "FAIL" }
            );
            if !c.passed {
                failures.push(format!("{}: {} = {:e}", f.name, c.what, c.value));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The thresholds catch what they are for: the POV-Ray image of one figure judged as
/// another's, and texfrac's image shifted by one pixel, both fail.
#[test]
fn thresholds_catch_a_wrong_image_and_a_pixel_shift() {
    let scene = figure_scene("quadrics", 128, 1).unwrap();
    let (fb, _) = render(&scene, &Control::new()).unwrap();
    let mask = texfrac_crossval::compare::silhouettes(&fb);
    let ours = fb.to_rgb8(PngEncoding::Linear);
    let t = THRESHOLDS.iter().find(|t| t.figure == "quadrics").unwrap();
    let wrong = Rgb8Image::load_png(&reference("texture-cylinder", "povray-128.png")).unwrap();
    let pov = compare_povray(&ours, &wrong, &mask, None).unwrap();
    assert!(
        judge(&figure_limits(t, 128), Some(&pov), None)
            .iter()
            .any(|c| !c.passed)
    );
    let theirs = Rgb8Image::load_png(&reference("quadrics", "povray-128.png")).unwrap();
    let (w, h) = (theirs.width(), theirs.height());
    let mut shifted = Vec::with_capacity((w * h * 3) as usize);
    for y in 0..h {
        for x in 0..w {
            shifted.extend(theirs.pixel((x + 1).min(w - 1), y));
        }
    }
    let pov = compare_povray(&ours, &Rgb8Image::new(w, h, shifted), &mask, None).unwrap();
    let checks = judge(&figure_limits(t, 128), Some(&pov), None);
    assert!(
        checks.iter().any(|c| !c.passed),
        "a one-pixel shift must fail: {checks:?}"
    );
}
