//! Scene files: parse and validate arbitrary text; when it is a valid scene, render it at
//! 8 x 8 so the renderers meet whatever the parser let through. Nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Relative paths resolve against an empty directory: only `builtin:` assets load.
    let base = std::path::Path::new("/nonexistent-texfrac-fuzz");
    if let Ok(mut scene) = texfrac_scene::parse_scene_in(text, "fuzz.toml", base) {
        scene
            .override_settings(Some(8), Some(8), Some(1))
            .expect("8x8 at 1 spp is valid");
        let (fb, stats) = texfrac_render::render(&scene, &texfrac_render::Control::new()).expect("renders");
        assert_eq!(
            stats.non_finite, 0,
            "NaN or infinity reached the framebuffer"
        );
        assert!(
            fb.pixels()
                .iter()
                .all(|p| p.color.iter().all(|c| c.is_finite()))
        );
    }
});
