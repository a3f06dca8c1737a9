//! Loads a scene file (or, with no argument, each built-in figure) and prints its camera,
//! lights and objects.
//!
//! `cargo run -p texfrac-scene --example list_objects -- SCENE.toml`

use std::path::Path;
use std::process::ExitCode;

use texfrac_scene::Scene;

fn describe(label: &str, scene: &Scene) {
    let c = &scene.camera;
    println!(
        "{label}: {} x {} pixels, camera at {:.3} looking at {:.3}, {} deg",
        scene.settings.width, scene.settings.height, c.eye, c.look_at, c.fov_deg
    );
    println!(
        "  {} light(s), {} material(s)",
        scene.lights.len(),
        scene.materials.len()
    );
    for (id, o) in scene.objects.iter().enumerate() {
        let b = o.bounds();
        let place = o
            .origin
            .as_ref()
            .map(|p| format!(" ({p})"))
            .unwrap_or_default();
        println!(
            "  object {id} {:?}: {} of material {:?}, bounds {:.3} to {:.3}{place}",
            o.name,
            o.spec.kind(),
            scene.materials[o.material].name,
            b.min,
            b.max
        );
    }
}

fn main() -> ExitCode {
    match std::env::args_os().nth(1) {
        Some(path) => match texfrac_scene::load_scene(Path::new(&path)) {
            Ok(scene) => {
                describe(&Path::new(&path).display().to_string(), &scene);
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("list_objects: {e}");
                ExitCode::FAILURE
            }
        },
        None => {
            for f in texfrac_scene::FIGURES {
                match f.scene() {
                    Ok(scene) => describe(f.name, &scene),
                    Err(e) => {
                        eprintln!("list_objects: figure {}: {e}", f.name);
                        return ExitCode::FAILURE;
                    }
                }
            }
            ExitCode::SUCCESS
        }
    }
}
