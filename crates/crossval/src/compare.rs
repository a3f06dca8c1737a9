//! Per-pixel comparisons: images (PSNR, FLIP, pixels over a code difference) with
//! silhouette pixels apart, AOVs (depth, position, normals, uv) and diffuse renders.

use serde::Serialize;
use texfrac_framebuffer::{Framebuffer, Rgb8Image, srgb_encode};
use texfrac_report::Percentiles;

/// Pixels whose 3 x 3 neighbourhood holds more than one object id (texfrac's id AOV):
/// there the two renderers' antialiasing and edge rules decide, not their shading.
pub fn silhouettes(fb: &Framebuffer) -> Vec<bool> {
    let (w, h) = (fb.width(), fb.height());
    let id = |x: u32, y: u32| fb.get(x, y).id;
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            out.push((y.saturating_sub(1)..=(y + 1).min(h - 1)).any(|yy| {
                (x.saturating_sub(1)..=(x + 1).min(w - 1)).any(|xx| id(xx, yy) != id(x, y))
            }));
        }
    }
    out
}

/// Image comparison figures. PSNR is over 8-bit codes of the linear images; `None` when
/// the images are identical (infinite).
#[derive(Clone, Debug, Serialize)]
pub struct ImageStats {
    /// Pixels compared (silhouettes excluded).
    pub pixels: u64,
    /// Silhouette pixels, counted apart.
    pub silhouette_pixels: u64,
    /// PSNR away from silhouettes, dB.
    pub psnr_db: Option<f64>,
    /// PSNR over all pixels, dB.
    pub psnr_all_db: Option<f64>,
    /// Fraction of compared pixels whose largest channel differs by more than
    /// [`OVER_CODES`] codes.
    pub over_fraction: f64,
    /// The same among silhouette pixels.
    pub silhouette_over_fraction: f64,
    /// Largest channel difference away from silhouettes, codes.
    pub max_codes: u8,
    /// Mean FLIP error over all pixels (NVIDIA's perceptual metric on the sRGB images).
    pub flip_mean: f64,
}

/// The code difference `over_fraction` counts: 8 of 255 is about 3%, well above the
/// rounding of two linear encodings of the same value (1 code).
pub const OVER_CODES: u8 = 8;

fn psnr(se: f64, n: u64) -> Option<f64> {
    (se > 0.0).then(|| 10.0 * (255.0f64 * 255.0 / (se / n.max(1) as f64)).log10())
}

/// sRGB-encoded 8-bit copy of a linear 8-bit image (for display and for FLIP).
pub fn to_srgb(img: &Rgb8Image) -> Rgb8Image {
    let data = img
        .data()
        .iter()
        .map(|&c| (srgb_encode(f32::from(c) / 255.0) * 255.0).round() as u8)
        .collect();
    Rgb8Image::new(img.width(), img.height(), data)
}

/// Compares linear 8-bit images `ours` and `theirs` (same size) with silhouette pixels
/// `mask` apart; returns the figures and the FLIP error map (magma colours).
pub fn compare_images(
    ours: &Rgb8Image,
    theirs: &Rgb8Image,
    mask: &[bool],
) -> (ImageStats, Rgb8Image) {
    let (w, h) = (ours.width(), ours.height());
    let (mut se, mut se_all, mut n, mut over, mut sil, mut sil_over, mut max) =
        (0.0f64, 0.0f64, 0u64, 0u64, 0u64, 0u64, 0u8);
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (ours.pixel(x, y), theirs.pixel(x, y));
            let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
            let e = (0..3)
                .map(|c| (f64::from(a[c]) - f64::from(b[c])).powi(2))
                .sum::<f64>()
                / 3.0;
            se_all += e;
            if mask[(y * w + x) as usize] {
                sil += 1;
                sil_over += u64::from(d > OVER_CODES);
            } else {
                se += e;
                n += 1;
                over += u64::from(d > OVER_CODES);
                max = max.max(d);
            }
        }
    }
    let (sa, sb) = (to_srgb(ours), to_srgb(theirs));
    let map = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, sb.data()),
        nv_flip::FlipImageRgb8::with_data(w, h, sa.data()),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let errs = map.to_vec();
    let flip_mean = errs.iter().map(|&e| f64::from(e)).sum::<f64>() / errs.len().max(1) as f64;
    let lut = map.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    (
        ImageStats {
            pixels: n,
            silhouette_pixels: sil,
            psnr_db: psnr(se, n),
            psnr_all_db: psnr(se_all, u64::from(w * h)),
            over_fraction: over as f64 / n.max(1) as f64,
            silhouette_over_fraction: sil_over as f64 / sil.max(1) as f64,
            max_codes: max,
            flip_mean,
        },
        Rgb8Image::new(w, h, lut),
    )
}

/// Linear float RGB images compared away from silhouettes, in units of `peak` (the 99.5th
/// percentile of the reference's brightest channel).
#[derive(Clone, Debug, Serialize)]
pub struct DiffuseStats {
    /// Pixels compared.
    pub pixels: u64,
    /// Reference value that PSNR and the over-fraction are relative to.
    pub peak: f64,
    /// PSNR relative to `peak`, dB.
    pub psnr_db: Option<f64>,
    /// Fraction of compared pixels differing by more than [`DIFFUSE_OVER`] of `peak`.
    pub over_fraction: f64,
    /// Absolute differences over `peak`.
    pub error: Percentiles,
    /// Pixels counted apart where the two bump models are known to part (see
    /// `crate::run::bump_model_mask`).
    pub model_pixels: u64,
    /// Fraction of those over [`DIFFUSE_OVER`].
    pub model_over_fraction: f64,
}

/// The relative difference [`DiffuseStats::over_fraction`] counts: 3% of the peak, the
/// same scale as [`OVER_CODES`].
pub const DIFFUSE_OVER: f64 = 0.03;

/// Compares linear RGB `ours` with `reference` (same size, row-major) away from `mask`
/// (silhouettes), with the pixels of `model` (also row-major) counted apart.
pub fn compare_diffuse(
    ours: &[[f32; 3]],
    reference: &[[f32; 3]],
    mask: &[bool],
    model: &[bool],
) -> DiffuseStats {
    let mut bright: Vec<f64> = reference
        .iter()
        .zip(mask)
        .filter(|(_, m)| !**m)
        .map(|(c, _)| f64::from(c[0].max(c[1]).max(c[2])))
        .collect();
    bright.sort_by(f64::total_cmp);
    let peak = bright
        .get(((bright.len().max(1) - 1) as f64 * 0.995) as usize)
        .copied()
        .unwrap_or(1.0)
        .max(1e-6);
    let (mut se, mut n, mut over, mut mn, mut mover) = (0.0, 0u64, 0u64, 0u64, 0u64);
    let mut errs = Vec::new();
    for (k, (a, b)) in ours.iter().zip(reference).enumerate() {
        if mask[k] {
            continue;
        }
        let d = (0..3)
            .map(|c| (f64::from(a[c]) - f64::from(b[c])).abs() / peak)
            .fold(0.0, f64::max);
        if model[k] {
            mn += 1;
            mover += u64::from(d > DIFFUSE_OVER);
            continue;
        }
        se += (0..3)
            .map(|c| ((f64::from(a[c]) - f64::from(b[c])) / peak).powi(2))
            .sum::<f64>()
            / 3.0;
        n += 1;
        over += u64::from(d > DIFFUSE_OVER);
        errs.push(d);
    }
    DiffuseStats {
        pixels: n,
        peak,
        psnr_db: (se > 0.0).then(|| 10.0 * (1.0 / (se / n.max(1) as f64)).log10()),
        over_fraction: over as f64 / n.max(1) as f64,
        error: Percentiles::of(&mut errs),
        model_pixels: mn,
        model_over_fraction: mover as f64 / mn.max(1) as f64,
    }
}

/// An 8-bit sRGB view of linear float RGB scaled by `1 / peak` (clamped).
pub fn view(img: &[[f32; 3]], w: u32, h: u32, peak: f64) -> Rgb8Image {
    let data = img
        .iter()
        .flat_map(|c| {
            c.map(|v| {
                (srgb_encode((f64::from(v) / peak).clamp(0.0, 1.0) as f32) * 255.0).round() as u8
            })
        })
        .collect();
    Rgb8Image::new(w, h, data)
}

/// |a - b| / peak x `gain`, as a grey 8-bit image.
pub fn diff_view(
    a: &[[f32; 3]],
    b: &[[f32; 3]],
    w: u32,
    h: u32,
    peak: f64,
    gain: f64,
) -> Rgb8Image {
    let data = a
        .iter()
        .zip(b)
        .flat_map(|(x, y)| {
            let d = (0..3)
                .map(|c| (f64::from(x[c]) - f64::from(y[c])).abs())
                .fold(0.0, f64::max);
            let v = ((d / peak * gain).min(1.0) * 255.0).round() as u8;
            [v, v, v]
        })
        .collect();
    Rgb8Image::new(w, h, data)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> Rgb8Image {
        let mut d = Vec::new();
        for y in 0..h {
            for x in 0..w {
                d.extend(f(x, y));
            }
        }
        Rgb8Image::new(w, h, d)
    }

    #[test]
    fn identical_images_have_no_psnr_and_no_pixels_over() {
        let a = img(16, 16, |x, y| [(x * 16) as u8, (y * 16) as u8, 7]);
        let (s, _) = compare_images(&a, &a, &vec![false; 256]);
        assert_eq!(s.psnr_db, None);
        assert_eq!((s.over_fraction, s.max_codes, s.pixels), (0.0, 0, 256));
        assert!(s.flip_mean < 1e-6);
    }

    #[test]
    fn silhouette_pixels_are_counted_apart() {
        let a = img(8, 8, |_, _| [100, 100, 100]);
        let b = img(8, 8, |x, _| {
            if x == 3 {
                [200, 100, 100]
            } else {
                [100, 100, 100]
            }
        });
        let mut mask = vec![false; 64];
        for y in 0..8 {
            mask[y * 8 + 3] = true;
        }
        let (s, _) = compare_images(&a, &b, &mask);
        assert_eq!((s.pixels, s.silhouette_pixels, s.max_codes), (56, 8, 0));
        assert_eq!(s.psnr_db, None);
        assert_eq!(s.silhouette_over_fraction, 1.0);
        // 8 pixels of 64 off by 100 codes in one channel: MSE 100^2 / 3 / 8.
        let want = 10.0 * (255.0f64.powi(2) / (1e4 / 3.0 / 8.0)).log10();
        assert!((s.psnr_all_db.unwrap() - want).abs() < 1e-9);
    }

    #[test]
    fn percentiles_and_diffuse_over_fraction() {
        let mut v: Vec<f64> = (0..=100).map(f64::from).collect();
        let p = Percentiles::of(&mut v);
        assert_eq!((p.p50, p.p99, p.max, p.n), (50.0, 99.0, 100.0, 101));
        let ours = vec![[1.0f32; 3]; 100];
        let mut theirs = ours.clone();
        theirs[0] = [0.5; 3];
        theirs[1] = [0.9; 3];
        let model = (0..100).map(|k| k == 1).collect::<Vec<_>>();
        let s = compare_diffuse(&ours, &theirs, &[false; 100], &model);
        assert_eq!((s.pixels, s.model_pixels), (99, 1));
        assert!((s.over_fraction - 1.0 / 99.0).abs() < 1e-12);
        assert_eq!(s.model_over_fraction, 1.0);
    }
}
