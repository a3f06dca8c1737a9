//! Writes a scene file or a built-in figure for POV-Ray 3.7 and Mitsuba 3, or lists what
//! each refuses.
//!
//! `cargo run -p texfrac-export --example to_povray -- SCENE.toml|FIGURE OUT_DIR`

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use texfrac_export::scene::Scene;
use texfrac_export::{MitsubaMode, MitsubaOptions, to_mitsuba, to_povray};

fn load(what: &str) -> Result<(Scene, String), String> {
    if let Some(f) = texfrac_export::scene::figure(what) {
        return f
            .scene()
            .map(|s| (s, f.name.to_owned()))
            .map_err(|e| e.to_string());
    }
    let path = Path::new(what);
    let stem = path
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    texfrac_export::scene::load_scene(path)
        .map(|s| (s, stem))
        .map_err(|e| e.to_string())
}

fn export(what: &str, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let (scene, stem) = load(what)?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = to_povray(&scene, &stem)
        .and_then(|pov| pov.write(&dir.join(format!("{stem}.pov"))))
        .map_err(|e| format!("POV-Ray: {e}"))?;
    for (mode, name) in [(MitsubaMode::Aov, "aov"), (MitsubaMode::Diffuse, "diffuse")] {
        let opt = MitsubaOptions {
            mode,
            ..MitsubaOptions::default()
        };
        let xml = to_mitsuba(&scene, &opt).map_err(|e| e.to_string())?;
        // One folder a scene: the two name their side files alike.
        let sub = dir.join(format!("mitsuba-{name}"));
        std::fs::create_dir_all(&sub).map_err(|e| format!("{}: {e}", sub.display()))?;
        let files = xml
            .write(&sub.join(format!("{stem}.xml")))
            .map_err(|e| format!("Mitsuba: {e}"))?;
        written.extend(files);
    }
    Ok(written)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [what, dir] = args.as_slice() else {
        eprintln!("usage: to_povray SCENE.toml|FIGURE OUT_DIR");
        return ExitCode::from(2);
    };
    match export(what, Path::new(dir)) {
        Ok(files) => {
            for f in files {
                println!("{}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("to_povray: {e}");
            ExitCode::FAILURE
        }
    }
}
