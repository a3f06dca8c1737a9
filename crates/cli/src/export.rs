//! `texfrac export`: a scene for POV-Ray 3.7 and Mitsuba 3.

use std::path::PathBuf;

use crate::scene_file::{self, SizeArgs};
use crate::status::{Failure, bad_input, check_output, failed, note};

/// `texfrac export` arguments.
#[derive(clap::Args)]
pub(crate) struct ExportArgs {
    /// The scene, a TOML file.
    scene: PathBuf,
    /// POV-Ray scene file to write.
    #[arg(long)]
    pov: Option<PathBuf>,
    /// Mitsuba 3 scene file to write (meshes go beside it as PLY).
    #[arg(long)]
    mitsuba: Option<PathBuf>,
    /// Tessellation grid per part for the Mitsuba meshes.
    #[arg(long, default_value_t = 128)]
    grid: usize,
    /// Samples per pixel of the Mitsuba render (box filter).
    #[arg(long, default_value_t = 64)]
    mitsuba_spp: u32,
    /// Write Mitsuba's diffuse-only scene (white Lambertian surfaces, lights falling off
    /// as 1/r^2, bumps as `bumpmap`) instead of the AOV scene.
    #[arg(long)]
    mitsuba_diffuse: bool,
    #[command(flatten)]
    size: SizeArgs,
}

pub(crate) fn run(a: ExportArgs) -> Result<(), Failure> {
    let (pov, mitsuba) = (a.pov.as_deref(), a.mitsuba.as_deref());
    if pov.is_none() && mitsuba.is_none() {
        return Err(bad_input(
            "name an output: --pov FILE.pov and/or --mitsuba FILE.xml",
        ));
    }
    if let Some(p) = pov {
        check_output(p, "pov", "--pov")?;
    }
    if let Some(m) = mitsuba {
        check_output(m, "xml", "--mitsuba")?;
    }
    if !(2..=4096).contains(&a.grid) {
        return Err(bad_input(format!(
            "--grid: must be between 2 and 4096, got {}",
            a.grid
        )));
    }
    let scene = scene_file::load(&a.scene, &a.size, None, None)?;
    // Both exports are made before either is written, so a refusal writes nothing.
    let pov = match pov {
        Some(p) => {
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scene".into());
            let export = texfrac_export::to_povray(&scene, &stem)
                .map_err(|e| bad_input(format!("the scene cannot be exported to POV-Ray:\n{e}")))?;
            Some((p, export))
        }
        None => None,
    };
    let mitsuba = mitsuba
        .map(|m| {
            let opt = texfrac_export::MitsubaOptions {
                grid: a.grid,
                spp: a.mitsuba_spp.max(1),
                mode: if a.mitsuba_diffuse {
                    texfrac_export::MitsubaMode::Diffuse
                } else {
                    texfrac_export::MitsubaMode::Aov
                },
                ..Default::default()
            };
            texfrac_export::to_mitsuba(&scene, &opt)
                .map(|export| (m, export))
                .map_err(|e| bad_input(format!("the scene cannot be exported to Mitsuba:\n{e}")))
        })
        .transpose()?;
    let mut written = Vec::new();
    if let Some((p, export)) = pov {
        written.extend(export.write(p).map_err(|e| failed(e.to_string()))?);
    }
    if let Some((m, export)) = mitsuba {
        written.extend(export.write(m).map_err(|e| failed(e.to_string()))?);
    }
    for path in written {
        note(&format!("wrote {}", path.display()));
    }
    Ok(())
}
