//! Images and patch files compiled into the library, named `builtin:NAME` in scene files,
//! so the built-in figures (and scenes copied from them with `texfrac scene`) render from
//! any directory.
//! The brick images are drawn by `crates/texture/examples/make_bricks.rs`, the wavy
//! sheet's patches by `tools/make-wavy-sheet.py`.

const ASSETS: &[(&str, &[u8])] = &[
    (
        "bricks.png",
        include_bytes!("../figures/textures/bricks.png"),
    ),
    (
        "bricks-height.png",
        include_bytes!("../figures/textures/bricks-height.png"),
    ),
    (
        "wavy-sheet.patches",
        include_bytes!("../figures/textures/wavy-sheet.patches"),
    ),
];

/// The bytes of built-in image `name`.
pub(crate) fn asset(name: &str) -> Option<&'static [u8]> {
    ASSETS.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

/// Names of every built-in image.
pub(crate) fn names() -> Vec<&'static str> {
    ASSETS.iter().map(|(n, _)| *n).collect()
}
