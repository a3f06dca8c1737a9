//! 8-bit images and the statistics used to compare them.

use std::path::Path;

use crate::{FramebufferError, write_atomically};

/// An 8-bit RGB image, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb8Image {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Rgb8Image {
    /// Wraps `data` (3 bytes a pixel).
    ///
    /// # Panics
    /// When `data.len() != 3 * width * height`.
    pub fn new(width: u32, height: u32, data: Vec<u8>) -> Self {
        assert_eq!(
            data.len(),
            3 * width as usize * height as usize,
            "rgb8 data length"
        );
        Self {
            width,
            height,
            data,
        }
    }

    /// Reads a PNG (any bit depth or colour type, converted to 8-bit RGB).
    pub fn load_png(path: &Path) -> Result<Self, FramebufferError> {
        let img = image::open(path)
            .map_err(|e| FramebufferError::Png {
                path: path.to_path_buf(),
                reason: e.to_string(),
            })?
            .to_rgb8();
        let (w, h) = img.dimensions();
        Ok(Self::new(w, h, img.into_raw()))
    }

    /// Writes a 24-bit PNG, atomically.
    pub fn write_png(&self, path: &Path) -> Result<(), FramebufferError> {
        use image::ImageEncoder;
        write_atomically(path, |file| {
            image::codecs::png::PngEncoder::new(std::io::BufWriter::new(file))
                .write_image(
                    &self.data,
                    self.width,
                    self.height,
                    image::ExtendedColorType::Rgb8,
                )
                .map_err(|e| FramebufferError::Png {
                    path: path.to_path_buf(),
                    reason: e.to_string(),
                })
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Raw bytes, RGB interleaved.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// The pixel at column `x`, row `y`.
    ///
    /// # Panics
    /// When out of bounds.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) out of bounds"
        );
        let i = 3 * (y as usize * self.width as usize + x as usize);
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// Per-pixel comparison with `other`.
    pub fn diff(&self, other: &Rgb8Image) -> Result<ImageDiff, FramebufferError> {
        self.same_size(other)?;
        let mut histogram = [0u64; 256];
        let mut sq = 0.0f64;
        for (a, b) in self.data.chunks_exact(3).zip(other.data.chunks_exact(3)) {
            let mut worst = 0u8;
            for c in 0..3 {
                let d = a[c].abs_diff(b[c]);
                worst = worst.max(d);
                sq += f64::from(d) * f64::from(d);
            }
            histogram[worst as usize] += 1;
        }
        let n = (self.data.len() / 3) as u64;
        Ok(ImageDiff {
            histogram,
            pixels: n,
            mse: sq / (3 * n).max(1) as f64,
        })
    }

    /// A heat map of `|self - other|` (largest channel difference, times `gain`, shown
    /// black through red to yellow and white) for people to look at.
    pub fn diff_image(&self, other: &Rgb8Image, gain: f32) -> Result<Rgb8Image, FramebufferError> {
        self.same_size(other)?;
        let data = self
            .data
            .chunks_exact(3)
            .zip(other.data.chunks_exact(3))
            .flat_map(|(a, b)| {
                let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
                let x = (f32::from(d) / 255.0 * gain).clamp(0.0, 1.0);
                let ramp = |lo: f32| ((x - lo) * 3.0).clamp(0.0, 1.0);
                [ramp(0.0), ramp(1.0 / 3.0), ramp(2.0 / 3.0)].map(|v| (v * 255.0 + 0.5) as u8)
            })
            .collect();
        Ok(Rgb8Image::new(self.width, self.height, data))
    }

    fn same_size(&self, other: &Rgb8Image) -> Result<(), FramebufferError> {
        if (self.width, self.height) == (other.width, other.height) {
            Ok(())
        } else {
            Err(FramebufferError::SizeMismatch {
                a: (self.width, self.height),
                b: (other.width, other.height),
            })
        }
    }
}

/// Statistics of a per-pixel comparison of two 8-bit images.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageDiff {
    /// Pixels whose largest channel difference is `i`, for `i` in 0..=255.
    pub histogram: [u64; 256],
    /// Number of pixels.
    pub pixels: u64,
    /// Mean squared channel difference, in 8-bit code units squared.
    pub mse: f64,
}

impl ImageDiff {
    /// Largest channel difference over all pixels.
    pub fn max_abs(&self) -> u8 {
        self.histogram.iter().rposition(|&c| c > 0).unwrap_or(0) as u8
    }

    /// Fraction of pixels whose largest channel difference exceeds `threshold`.
    pub fn fraction_over(&self, threshold: u8) -> f64 {
        let over: u64 = self.histogram[threshold as usize + 1..].iter().sum();
        over as f64 / self.pixels.max(1) as f64
    }

    /// Peak signal-to-noise ratio in dB (infinite for identical images).
    pub fn psnr(&self) -> f64 {
        if self.mse == 0.0 {
            f64::INFINITY
        } else {
            10.0 * (255.0 * 255.0 / self.mse).log10()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diff_statistics() {
        let a = Rgb8Image::new(2, 1, vec![10, 10, 10, 0, 0, 0]);
        let b = Rgb8Image::new(2, 1, vec![10, 10, 10, 0, 4, 1]);
        let d = a.diff(&b).unwrap();
        assert_eq!(d.max_abs(), 4);
        assert_eq!(d.fraction_over(3), 0.5);
        assert_eq!(d.fraction_over(4), 0.0);
        assert!((d.mse - 17.0 / 6.0).abs() < 1e-12);
        assert!(a.diff(&a).unwrap().psnr().is_infinite());
        let heat = a.diff_image(&b, 1.0).unwrap();
        assert_eq!(heat.pixel(0, 0), [0, 0, 0]);
        assert!(heat.pixel(1, 0)[0] > 0);
        assert!(a.diff(&Rgb8Image::new(1, 1, vec![0; 3])).is_err());
    }

    #[test]
    fn png_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.png");
        let a = Rgb8Image::new(2, 2, (0..12).map(|i| i * 20).collect());
        a.write_png(&p).unwrap();
        assert_eq!(Rgb8Image::load_png(&p).unwrap(), a);
        let e = Rgb8Image::load_png(&dir.path().join("nope.png")).unwrap_err();
        assert!(e.to_string().contains("nope.png"));
    }
}
