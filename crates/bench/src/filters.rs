//! The texture filters' rows: for each figure with textures or bumps, at 1 sample a pixel,
//! how far texfrac's filtered and point-sampled renders and POV-Ray's (1 and 16 samples;
//! it does not filter textures) stand from a 1024-sample render of the point-sampled
//! scene, and what the filters cost.

use std::path::Path;

use texfrac_crossval::compare::{silhouettes, to_srgb};
use texfrac_export::to_povray;
use texfrac_render::framebuffer::{PngEncoding, Rgb8Image};
use texfrac_render::{Control, render};
use texfrac_scene::{FIGURES, Scene};

use crate::figures::povray;
use crate::limits;
use crate::row::{Row, best_of, timed};

/// Samples a pixel of the reference render.
const REFERENCE_SPP: u32 = 1024;

/// RMS difference in 8-bit sRGB codes and the share of pixels over 8 codes in any
/// channel, over the pixels `keep` marks.
fn distance(a: &Rgb8Image, b: &Rgb8Image, keep: &[bool]) -> (f64, f64) {
    let (mut se, mut over, mut n) = (0.0, 0u64, 0u64);
    for (k, (pa, pb)) in a.data().chunks(3).zip(b.data().chunks(3)).enumerate() {
        if !keep[k] {
            continue;
        }
        let d: Vec<f64> = (0..3)
            .map(|c| f64::from(pa[c]) - f64::from(pb[c]))
            .collect();
        se += d.iter().map(|v| v * v).sum::<f64>() / 3.0;
        over += u64::from(d.iter().any(|v| v.abs() > 8.0));
        n += 1;
    }
    ((se / n.max(1) as f64).sqrt(), over as f64 / n.max(1) as f64)
}

/// The rows for every figure whose materials have a texture or a bump.
pub(crate) fn rows(dir: &Path) -> Vec<Row> {
    let mut rows = Vec::new();
    for f in FIGURES {
        let filtered = f.scene().expect("figures parse");
        if !filtered
            .materials
            .iter()
            .any(|m| m.texture.is_some() || m.bump.is_some())
        {
            continue;
        }
        let point = f.scene().expect("figures parse").point_sampled();
        let srgb = |s: &Scene| {
            let (fb, _) = render(s, &Control::new()).expect("figures render");
            (fb.to_rgb8(PngEncoding::Srgb), fb)
        };
        let (ours, fb) = srgb(&filtered);
        let keep: Vec<bool> = silhouettes(&fb).iter().map(|s| !s).collect();
        let (ours_point, _) = srgb(&point);
        let mut reference = f.scene().expect("figures parse").point_sampled();
        reference.settings.spp = REFERENCE_SPP;
        let (reference, _) = srgb(&reference);
        let pov_file = dir.join(format!("{}-filters.pov", f.name));
        to_povray(&point, f.name)
            .expect("every figure exports")
            .write(&pov_file)
            .expect("writable");
        let pov_png = dir.join("filters-pov.png");
        let mut versus = vec![("texfrac filtered", distance(&ours, &reference, &keep))];
        versus.push(("texfrac point", distance(&ours_point, &reference, &keep)));
        for spp in [1, 16] {
            povray(&pov_file, &pov_png, spp);
            let pov = to_srgb(&Rgb8Image::load_png(&pov_png).expect("POV-Ray wrote it"));
            versus.push((
                if spp == 1 {
                    "POV-Ray 1 spp"
                } else {
                    "POV-Ray 16 spp"
                },
                distance(&pov, &reference, &keep),
            ));
        }
        for (who, (rms, over)) in versus {
            let filters = who == "texfrac filtered";
            let what = format!(
                "{}: {who} vs {REFERENCE_SPP} spp, RMS codes (over 8: {:.2}%)",
                f.name,
                100.0 * over
            );
            let row = Row::new("texture filters, accuracy", what, rms, 1.0, "codes");
            rows.push(if filters {
                row.target("<= 1.0 code, <= 0.5% over 8", rms <= 1.0 && over <= 0.005)
                    .limits(limits::FILTER_ACCURACY)
            } else {
                row.reported("-")
            });
        }
        let time = |s: &Scene| best_of(3, || timed(|| drop(render(s, &Control::new()).unwrap())));
        let (t_filtered, t_point) = (time(&filtered), time(&point));
        let what = format!("{}: filtered vs point lookups, 1 spp", f.name);
        rows.push(
            Row::new("texture filters, cost", what, t_filtered, t_point, "s")
                .target("<= 2.0 x point lookups", t_filtered / t_point <= 2.0)
                .limits(limits::FILTER_COST),
        );
        eprintln!("bench: {} filters done", f.name);
    }
    rows
}
