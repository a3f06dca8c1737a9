#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! Pixel buffers with arbitrary output variables, image files and image metrics.
//!
//! `texfrac-framebuffer` owns the [`Framebuffer`] a renderer fills (linear `f32` RGB plus
//! the AOV planes depth, normal, uv and object id per pixel), writing it as PNG (8 bits a
//! channel, sRGB-encoded by default) or OpenEXR (linear `f32`, every AOV a named channel),
//! always atomically, and the metrics used to compare images ([`ImageDiff`]). It knows
//! nothing of geometry or shading: a pixel is just numbers.

#![warn(missing_docs)]

mod atomic;
mod error;
mod exrio;
mod metrics;

use std::path::Path;

pub use atomic::{write_atomically, write_bytes_atomically};
pub use error::FramebufferError;
pub use exrio::{
    ExrAttribute, ExrChannels, read_exr_channels, write_exr_channels, write_exr_channels_with,
};
pub use metrics::{ImageDiff, Rgb8Image};

/// One pixel's colour and arbitrary output variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pixel {
    /// Linear RGB radiance, in `[0, inf)`.
    pub color: [f32; 3],
    /// Distance from the eye to the visible surface along the pixel-centre ray (0 on a
    /// miss, as Mitsuba's `depth` AOV).
    pub depth: f32,
    /// Unit shading normal of the visible surface in world space (0 on a miss).
    pub normal: [f32; 3],
    /// Surface parameters `(u, v)` of the visible surface (0 on a miss).
    pub uv: [f32; 2],
    /// Object index in the scene plus one; 0 means no object (background).
    pub id: u32,
}

impl Pixel {
    /// A black background pixel with every AOV zero.
    pub const BACKGROUND: Pixel = Pixel {
        color: [0.0; 3],
        depth: 0.0,
        normal: [0.0; 3],
        uv: [0.0; 2],
        id: 0,
    };
}

/// How PNG output encodes linear colour into 8 bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PngEncoding {
    /// The sRGB transfer curve (what image viewers expect).
    #[default]
    Srgb,
    /// Linear values scaled to 0..255 (for comparison with linear references).
    Linear,
}

/// A width x height grid of [`Pixel`]s, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Framebuffer {
    width: u32,
    height: u32,
    pixels: Vec<Pixel>,
}

impl Framebuffer {
    /// A buffer of background pixels.
    ///
    /// # Panics
    /// When `width * height` overflows `usize`; callers check sizes against their limits
    /// first.
    pub fn new(width: u32, height: u32) -> Self {
        let n = (width as usize)
            .checked_mul(height as usize)
            .expect("framebuffer size");
        Self {
            width,
            height,
            pixels: vec![Pixel::BACKGROUND; n],
        }
    }

    /// Wraps pixels in row-major order.
    ///
    /// # Panics
    /// When `pixels.len() != width * height`.
    pub fn from_pixels(width: u32, height: u32, pixels: Vec<Pixel>) -> Self {
        assert_eq!(
            pixels.len(),
            width as usize * height as usize,
            "pixel count"
        );
        Self {
            width,
            height,
            pixels,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// All pixels, row-major.
    pub fn pixels(&self) -> &[Pixel] {
        &self.pixels
    }

    /// The pixel at column `x`, row `y`.
    ///
    /// # Panics
    /// When out of bounds.
    pub fn get(&self, x: u32, y: u32) -> &Pixel {
        &self.pixels[self.index(x, y)]
    }

    /// Replaces the pixel at column `x`, row `y`.
    ///
    /// # Panics
    /// When out of bounds.
    pub fn set(&mut self, x: u32, y: u32, p: Pixel) {
        let i = self.index(x, y);
        self.pixels[i] = p;
    }

    fn index(&self, x: u32, y: u32) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) out of bounds"
        );
        y as usize * self.width as usize + x as usize
    }

    /// The colour plane quantised to 8 bits a channel.
    pub fn to_rgb8(&self, encoding: PngEncoding) -> Rgb8Image {
        let data = self
            .pixels
            .iter()
            .flat_map(|p| p.color.map(|c| quantize(c, encoding)))
            .collect();
        Rgb8Image::new(self.width, self.height, data)
    }

    /// Writes the colour plane as a 24-bit PNG, atomically.
    pub fn write_png(&self, path: &Path, encoding: PngEncoding) -> Result<(), FramebufferError> {
        self.to_rgb8(encoding).write_png(path)
    }

    /// Writes colour and every AOV as one linear `f32` OpenEXR image, atomically.
    ///
    /// Channels: `R`, `G`, `B`; `Z` (depth); `N.x`, `N.y`, `N.z` (normal); `uv.u`, `uv.v`;
    /// `id` (32-bit unsigned, object index plus one, 0 for background).
    pub fn write_exr(&self, path: &Path) -> Result<(), FramebufferError> {
        use exr::prelude::*;
        let px = &self.pixels;
        let plane = |f: &dyn Fn(&Pixel) -> f32| FlatSamples::F32(px.iter().map(f).collect());
        let channels: Vec<AnyChannel<FlatSamples>> = vec![
            AnyChannel::new("R", plane(&|p| p.color[0])),
            AnyChannel::new("G", plane(&|p| p.color[1])),
            AnyChannel::new("B", plane(&|p| p.color[2])),
            AnyChannel::new("Z", plane(&|p| p.depth)),
            AnyChannel::new("N.x", plane(&|p| p.normal[0])),
            AnyChannel::new("N.y", plane(&|p| p.normal[1])),
            AnyChannel::new("N.z", plane(&|p| p.normal[2])),
            AnyChannel::new("uv.u", plane(&|p| p.uv[0])),
            AnyChannel::new("uv.v", plane(&|p| p.uv[1])),
            AnyChannel::new("id", FlatSamples::U32(px.iter().map(|p| p.id).collect())),
        ];
        exrio::write_layer(path, self.width, self.height, channels)
    }
}

/// Linear value to an 8-bit code with the given encoding (rounding to nearest; NaN and
/// negatives to 0).
pub fn quantize(c: f32, encoding: PngEncoding) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    let e = match encoding {
        PngEncoding::Srgb => srgb_encode(c),
        PngEncoding::Linear => c,
    };
    (e * 255.0 + 0.5) as u8
}

/// The sRGB transfer function (IEC 61966-2-1) for a linear value in `[0, 1]`.
pub fn srgb_encode(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Inverse of [`srgb_encode`].
pub fn srgb_decode(e: f32) -> f32 {
    if e <= 0.040_45 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_and_hits_known_codes() {
        for i in 0..=255u8 {
            let e = f32::from(i) / 255.0;
            assert_eq!(quantize(srgb_decode(e), PngEncoding::Srgb), i);
        }
        assert_eq!(quantize(0.5, PngEncoding::Srgb), 188);
        assert_eq!(quantize(0.5, PngEncoding::Linear), 128);
        assert_eq!(quantize(f32::NAN, PngEncoding::Srgb), 0);
        assert_eq!(quantize(7.0, PngEncoding::Srgb), 255);
        assert_eq!(quantize(-1.0, PngEncoding::Linear), 0);
    }

    #[test]
    fn exr_holds_every_aov_channel() {
        let mut fb = Framebuffer::new(3, 2);
        let p = Pixel {
            color: [1.5, 0.0, 2.0],
            depth: 4.25,
            normal: [0.0, 1.0, 0.0],
            uv: [0.5, 0.75],
            id: 7,
        };
        fb.set(2, 1, p);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.exr");
        fb.write_exr(&path).unwrap();
        let img = exr::prelude::read_all_flat_layers_from_file(&path).unwrap();
        let layer = &img.layer_data[0];
        let names: Vec<String> = layer
            .channel_data
            .list
            .iter()
            .map(|c| c.name.to_string())
            .collect();
        for want in [
            "R", "G", "B", "Z", "N.x", "N.y", "N.z", "uv.u", "uv.v", "id",
        ] {
            assert!(
                names.iter().any(|n| n == want),
                "missing {want} in {names:?}"
            );
        }
        let find = |n: &str| &layer.channel_data.list[names.iter().position(|x| x == n).unwrap()];
        let last = 5;
        assert_eq!(
            find("Z").sample_data.value_by_flat_index(last).to_f32(),
            4.25
        );
        assert_eq!(
            find("R").sample_data.value_by_flat_index(last).to_f32(),
            1.5
        );
        assert_eq!(
            find("uv.v").sample_data.value_by_flat_index(last).to_f32(),
            0.75
        );
        assert_eq!(find("id").sample_data.value_by_flat_index(last).to_u32(), 7);
        assert_eq!(find("id").sample_data.value_by_flat_index(0).to_u32(), 0);
    }

    #[test]
    fn failed_write_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing-dir").join("x.png");
        let err = Framebuffer::new(1, 1)
            .write_png(&path, PngEncoding::Srgb)
            .unwrap_err();
        assert!(err.to_string().contains("missing-dir"), "{err}");
        assert!(!path.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
