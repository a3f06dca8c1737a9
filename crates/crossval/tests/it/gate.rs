//! The gate bites: texfrac's render of a slightly wrong scene, held through the library
//! API against the peers' stored renders of the right one (reference/FIGURE/, written by
//! tools/update-reference), fails its limits, while the right scene passes. The defects
//! are made in the scene text, as a user's mistake would be; nothing in the shipped code
//! knows of them.

use std::path::PathBuf;

use texfrac_crossval::{Check, THRESHOLDS, compare_mitsuba, compare_povray, figure_limits, judge};
use texfrac_framebuffer::{PngEncoding, Rgb8Image, read_exr_channels};
use texfrac_render::{Control, render};

fn reference(fig: &str, file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../reference")
        .join(fig)
        .join(file)
}

/// Figure `fig`'s scene text with `edit` applied, at `size` x `size`, judged against the
/// stored renders of the unedited figure (POV-Ray's at `pov_file`; Mitsuba's at 128 only).
fn judged(fig: &str, edit: impl Fn(&str) -> String, size: u32, pov_file: &str) -> Vec<Check> {
    let text = edit(texfrac_scene::figure(fig).unwrap().toml);
    // Point lookups, as the cross-validation renders: the peers do not filter textures.
    let mut scene = texfrac_scene::parse_scene(&text, fig)
        .unwrap()
        .point_sampled();
    scene
        .override_settings(Some(size), Some(size), Some(1))
        .unwrap();
    let (fb, _) = render(&scene, &Control::new()).unwrap();
    let mask = texfrac_crossval::compare::silhouettes(&fb);
    let ours = fb.to_rgb8(PngEncoding::Linear);
    let theirs = Rgb8Image::load_png(&reference(fig, pov_file)).unwrap();
    let pov = compare_povray(&ours, &theirs, &mask, None).unwrap();
    let mitsuba = (size == 128).then(|| {
        let (_, _, aov) = read_exr_channels(&reference(fig, "mitsuba-aov-128.exr")).unwrap();
        let (_, _, diffuse) =
            read_exr_channels(&reference(fig, "mitsuba-diffuse-128.exr")).unwrap();
        compare_mitsuba(&scene, fig, &fb, &mask, &aov, &diffuse, None).unwrap()
    });
    let t = THRESHOLDS.iter().find(|t| t.figure == fig).unwrap();
    let checks = judge(&figure_limits(t, size), Some(&pov), mitsuba.as_ref());
    for c in &checks {
        eprintln!(
            "{fig} {size}: {:<24} {:>11.4e} (limit {:.4e}) {}",
            c.name,
            c.value,
            c.limit,
            if c.passed { "pass" } else { "FAIL" }
        );
    }
    checks
}

fn failed(checks: &[Check]) -> Vec<&'static str> {
    checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| c.name)
        .collect()
}

/// The quadrics' sphere 0.5% too large: the depth against Mitsuba's fails.
#[test]
fn a_sphere_half_a_percent_too_large_fails() {
    let right = judged("quadrics", str::to_owned, 128, "povray-128.png");
    assert!(failed(&right).is_empty(), "{right:?}");
    let wrong = judged(
        "quadrics",
        |t| t.replacen("radius = 1.0\n", "radius = 1.005\n", 1),
        128,
        "povray-128.png",
    );
    assert!(
        failed(&wrong).contains(&"mitsuba_depth_p99"),
        "{:?}",
        failed(&wrong)
    );
}

/// The brick texture of the `textured` figure shifted by one texel around the cone (its
/// 256 texels span 120 degrees): the image against POV-Ray's fails.
#[test]
fn a_texture_shifted_by_one_texel_fails() {
    let texel = 120.0 / 256.0;
    let shifted = |t: &str| {
        t.replacen(
            "theta_deg = [-180.0, -60.0]",
            &format!("theta_deg = [{}, {}]", -180.0 + texel, -60.0 + texel),
            1,
        )
    };
    let right = judged("textured", str::to_owned, 128, "povray-128.png");
    assert!(failed(&right).is_empty(), "{right:?}");
    let wrong = judged("textured", shifted, 128, "povray-128.png");
    assert!(
        failed(&wrong).iter().any(|n| n.starts_with("povray_")),
        "{:?}",
        failed(&wrong)
    );
}
