//! Reading the scene a command names (a file, or `-` for standard input) and applying the
//! command line's overrides of its `[render]` settings: the one path by which `render` and
//! `export` get their scene, and by which `figures` overrides the built-in ones.

use std::path::Path;

use texfrac_render::Renderer;
use texfrac_scene::Scene;

use crate::status::{Failure, Phase, bad_input};

/// `--width` and `--height`, as `render` and `export` take them.
#[derive(clap::Args)]
pub(crate) struct SizeArgs {
    /// Image width in pixels (overrides the scene's render.width).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels (overrides the scene's render.height).
    #[arg(long)]
    pub height: Option<u32>,
}

/// The scene file at `path`, or from standard input for `-` (relative paths in it then
/// resolve against the working directory), with the overrides applied.
pub(crate) fn load(
    path: &Path,
    size: &SizeArgs,
    spp: Option<u32>,
    renderer: Option<Renderer>,
) -> Result<Scene, Failure> {
    let loading = Phase::start(format!("{}: reading the scene", label(path)));
    let scene = if path == Path::new("-") {
        texfrac_scene::read_scene(std::io::stdin().lock(), "<stdin>", Path::new("."))
    } else {
        texfrac_scene::load_scene(path)
    };
    drop(loading);
    let mut scene = scene.map_err(|e| bad_input(e.to_string()))?;
    apply(&mut scene, size, spp, renderer)?;
    Ok(scene)
}

/// Overrides `scene`'s size, samples a pixel and renderer where given; a bad value fails
/// as bad input named by its flag.
pub(crate) fn apply(
    scene: &mut Scene,
    size: &SizeArgs,
    spp: Option<u32>,
    renderer: Option<Renderer>,
) -> Result<(), Failure> {
    scene
        .override_settings(size.width, size.height, spp)
        .map_err(|e| bad_input(format!("--{}: {}", e.field, e.reason)))?;
    if let Some(r) = renderer {
        scene.settings.renderer = r;
    }
    Ok(())
}

/// The name of the scene at `path` in messages: `<stdin>` for `-`.
pub(crate) fn label(path: &Path) -> String {
    if path == Path::new("-") {
        "<stdin>".to_owned()
    } else {
        path.display().to_string()
    }
}
