//! POV-Ray: its command line, its pixel convention, rendering an export and comparing
//! its image with texfrac's.

use std::path::Path;
use std::process::Command;

use serde::Serialize;
use texfrac_export::{Refusal, to_povray};
use texfrac_framebuffer::{PngEncoding, Rgb8Image};
use texfrac_render::Control;
use texfrac_scene::Scene;

use crate::compare::{compare_images, to_srgb};
use crate::run::{io, refusals_apart, write_png};
use crate::{Error, PovResult};

/// What a symmetric scene says about POV-Ray's primary rays.
#[derive(Clone, Debug, Serialize)]
pub struct PixelConvention {
    /// Whether its image of a scene symmetric about the view axis, at an even size, is
    /// mirror-symmetric in every pixel (rays through pixel centres, as texfrac's) rather
    /// than one pixel off (rays through corners).
    pub centres: bool,
    /// Pixels (of all) differing from their left-right mirror image.
    pub asymmetric_x: u32,
    /// Pixels differing from their top-bottom mirror image.
    pub asymmetric_y: u32,
    /// Pixels differing from texfrac's render of the same scene by more than one code.
    pub differ_from_texfrac: u32,
}

/// A sphere on the view axis lit from the eye, 64 x 64: symmetric about both image axes.
const SYMMETRIC: &str = "[camera]\neye = [0.0, 0.0, 6.0]\nlook_at = [0.0, 0.0, 0.0]\n\
    fov_deg = 30.0\n[render]\nwidth = 64\nheight = 64\n[[light]]\ntype = \"point\"\n\
    position = [0.0, 0.0, 10.0]\nintensity = 1.0\n[material.m]\ncolor = [1.0, 1.0, 1.0]\n\
    ka = 0.1\nkd = 0.8\nks = 0.3\nshininess = 20.0\n[[object]]\nname = \"ball\"\n\
    shape = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"m\"\n";

/// Renders a sphere on the view axis, lit from the eye, at 64 x 64 with POV-Ray through the exporter into `dir` and reports its
/// pixel convention: with rays through pixel centres an even-sized image of it is
/// mirror-symmetric in every pixel; through corners it is one pixel off.
pub fn povray_pixel_centres(dir: &Path) -> Result<PixelConvention, Error> {
    let scene = texfrac_scene::parse_scene(SYMMETRIC, "symmetric.toml")
        .map_err(|e| Error::Figure(e.to_string()))?;
    std::fs::create_dir_all(dir).map_err(io)?;
    let pov = dir.join("symmetric.pov");
    to_povray(&scene, "symmetric")
        .map_err(|e| Error::Figure(e.to_string()))?
        .write(&pov)
        .map_err(io)?;
    let png = dir.join("symmetric-povray.png");
    let out = povray_command(&pov, &png, (64, 64), false)
        .output()
        .map_err(io)?;
    if !out.status.success() || !png.exists() {
        return Err(Error::Renderer {
            renderer: "POV-Ray",
            figure: "symmetric".into(),
            reason: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    let img = Rgb8Image::load_png(&png).map_err(io)?;
    let (w, h) = (img.width(), img.height());
    let (fb, _) = texfrac_render::render(&scene, &Control::new())
        .map_err(|e| Error::Figure(e.to_string()))?;
    let ours = fb.to_rgb8(PngEncoding::Linear);
    let (mut ax, mut ay, mut dt) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let p = img.pixel(x, y);
            ax += u32::from(p != img.pixel(w - 1 - x, y));
            ay += u32::from(p != img.pixel(x, h - 1 - y));
            let q = ours.pixel(x, y);
            dt += u32::from((0..3).any(|c| p[c].abs_diff(q[c]) > 1));
        }
    }
    Ok(PixelConvention {
        centres: ax == 0 && ay == 0,
        asymmetric_x: ax,
        asymmetric_y: ay,
        differ_from_texfrac: dt,
    })
}

/// The POV-Ray command line: linear 8-bit PNG, no display, images read from the scene's
/// folder, two threads; without antialiasing, or with `antialias` every pixel
/// supersampled 4 x 4 (`+A0.0 +AM1 +R4`: 16 samples, as texfrac's `--spp 16`). Its
/// statistics (render and trace times) go to stderr.
pub fn povray_command(
    pov: &Path,
    png: &Path,
    (width, height): (u32, u32),
    antialias: bool,
) -> Command {
    let mut c = Command::new("povray");
    c.arg(format!("+I{}", pov.display()))
        .arg(format!("+O{}", png.display()))
        .arg(format!(
            "+L{}",
            pov.parent().unwrap_or(Path::new(".")).display()
        ))
        .args([
            &format!("+W{width}"),
            &format!("+H{height}"),
            "-D",
            "+FN8",
            "File_Gamma=1.0",
            "+WT2",
        ]);
    if antialias {
        c.args(["+A0.0", "+AM1", "+R4"]);
    } else {
        c.arg("-A");
    }
    c
}

/// Exports `scene` for POV-Ray into `dir` (as `name.pov` and its images), renders it
/// there as `povray-linear.png` and returns the image and POV-Ray's run time, or, when
/// the exporter refuses some of the scene, every refusal.
pub(crate) fn render_povray(
    scene: &Scene,
    name: &str,
    dir: &Path,
) -> Result<Result<(Rgb8Image, f64), Vec<Refusal>>, Error> {
    let export = match refusals_apart(to_povray(scene, name), name)? {
        Ok(e) => e,
        Err(refusals) => return Ok(Err(refusals)),
    };
    let pov = dir.join(format!("{name}.pov"));
    export.write(&pov).map_err(io)?;
    let png = dir.join("povray-linear.png");
    let size = (scene.settings.width, scene.settings.height);
    let start = std::time::Instant::now();
    let out = povray_command(&pov, &png, size, false)
        .output()
        .map_err(io)?;
    let seconds = start.elapsed().as_secs_f64();
    if !out.status.success() || !png.exists() {
        return Err(Error::Renderer {
            renderer: "POV-Ray",
            figure: name.into(),
            reason: String::from_utf8_lossy(&out.stderr)
                .lines()
                .rev()
                .take(8)
                .collect::<Vec<_>>()
                .join("\n"),
        });
    }
    let theirs = Rgb8Image::load_png(&png).map_err(io)?;
    Ok(Ok((theirs, seconds)))
}

/// texfrac's linear render `ours` against POV-Ray's `theirs` (silhouettes `mask` apart);
/// with `dir`, writes the sRGB view, the difference and the FLIP maps there.
pub fn compare_povray(
    ours: &Rgb8Image,
    theirs: &Rgb8Image,
    mask: &[bool],
    dir: Option<&Path>,
) -> Result<PovResult, Error> {
    if (theirs.width(), theirs.height()) != (ours.width(), ours.height()) {
        return Err(Error::Figure(format!(
            "POV-Ray image is {}x{}, texfrac's {}x{}",
            theirs.width(),
            theirs.height(),
            ours.width(),
            ours.height()
        )));
    }
    let (stats, flip) = compare_images(ours, theirs, mask);
    if let Some(dir) = dir {
        write_png(&to_srgb(theirs), &dir.join("povray.png"))?;
        write_png(&flip, &dir.join("povray-flip.png"))?;
        write_png(
            &ours.diff_image(theirs, 8.0).map_err(io)?,
            &dir.join("povray-diff.png"),
        )?;
    }
    Ok(PovResult {
        stats,
        seconds: 0.0,
    })
}
