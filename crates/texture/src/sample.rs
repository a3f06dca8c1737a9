//! Texture samples: procedural grid and checker, and image textures.

use std::path::Path;
use std::sync::Arc;

use glam::{DVec2, DVec3};

use crate::error::check;
use crate::grid::{Texels, decode_image, read_file};
use crate::{TextureError, Wrap};

/// How an image texture is read between texel centres.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// The nearest texel.
    Nearest,
    /// Bilinear interpolation of the four nearest texels (the default).
    #[default]
    Bilinear,
}

/// A colour image in linear RGB, texel `(i, j)` covering `[i, i+1) x [j, j+1)` of a
/// `width x height` grid over the texture square, row 0 at the top (`y_i = 0`).
#[derive(Clone, Debug, PartialEq)]
pub struct ImageTexture {
    texels: Texels<DVec3>,
}

impl ImageTexture {
    /// Wraps linear RGB texels, row-major.
    pub fn new(width: usize, height: usize, texels: Vec<DVec3>) -> Result<Self, TextureError> {
        Ok(Self {
            texels: Texels::new(width, height, texels, "image texture")?,
        })
    }

    /// Decodes an sRGB-encoded image (PNG or JPEG bytes) to linear RGB; `name` labels
    /// errors.
    pub fn decode(bytes: &[u8], name: &Path) -> Result<Self, TextureError> {
        let rgb = decode_image(bytes, name)?.to_rgb8();
        let (w, h) = (rgb.width() as usize, rgb.height() as usize);
        let texels = rgb
            .pixels()
            .map(|p| DVec3::from_array(p.0.map(srgb_to_linear)))
            .collect();
        Self::new(w, h, texels)
    }

    /// Loads an sRGB-encoded PNG or JPEG file.
    pub fn load(path: &Path) -> Result<Self, TextureError> {
        Self::decode(&read_file(path)?, path)
    }

    /// Width in texels.
    pub fn width(&self) -> usize {
        self.texels.width
    }

    /// Texel `(i, j)` (column, row from the top), linear RGB; indices wrap as `Repeat`.
    pub fn texel(&self, i: usize, j: usize) -> DVec3 {
        self.texels.at(i as i64, j as i64, Wrap::Repeat)
    }

    /// Height in texels.
    pub fn height(&self) -> usize {
        self.texels.height
    }

    /// Colour at texture point `st`.
    pub fn sample(&self, st: DVec2, filter: Filter, wrap: Wrap) -> DVec3 {
        match filter {
            Filter::Nearest => self.texels.nearest(st, wrap),
            Filter::Bilinear => self.texels.bilinear(st, wrap, DVec3::lerp),
        }
    }
}

/// sRGB decoding of an 8-bit code.
fn srgb_to_linear(c: u8) -> f64 {
    let e = f64::from(c) / 255.0;
    if e <= 0.040_45 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    }
}

/// A texture sample: a colour for every point of the texture square.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// Lines on a `cells.x x cells.y` grid: lines of colour `line`, `line_width` wide (a
    /// fraction of a cell), centred on the cell borders, on a `fill` background.
    Grid {
        /// Cells across (x_i) and down (y_i).
        cells: DVec2,
        /// Line width as a fraction of a cell, in `(0, 1)`.
        line_width: f64,
        /// Line colour, linear RGB.
        line: DVec3,
        /// Background colour, linear RGB.
        fill: DVec3,
    },
    /// A checkerboard of `cells.x x cells.y` squares, `a` in the top-left one.
    Checker {
        /// Cells across and down.
        cells: DVec2,
        /// First colour.
        a: DVec3,
        /// Second colour.
        b: DVec3,
    },
    /// An image.
    Image {
        /// The texels (shared between materials).
        image: Arc<ImageTexture>,
        /// Interpolation.
        filter: Filter,
    },
}

impl Texture {
    /// A grid texture, checking its parameters.
    pub fn grid(
        cells: DVec2,
        line_width: f64,
        line: DVec3,
        fill: DVec3,
    ) -> Result<Self, TextureError> {
        check("cells across", cells.x, cells.x > 0.0, "must be positive")?;
        check("cells down", cells.y, cells.y > 0.0, "must be positive")?;
        check(
            "line_width",
            line_width,
            line_width > 0.0 && line_width < 1.0,
            "must lie in (0, 1)",
        )?;
        Ok(Texture::Grid {
            cells,
            line_width,
            line,
            fill,
        })
    }

    /// A checker texture, checking its parameters.
    pub fn checker(cells: DVec2, a: DVec3, b: DVec3) -> Result<Self, TextureError> {
        check("cells across", cells.x, cells.x > 0.0, "must be positive")?;
        check("cells down", cells.y, cells.y > 0.0, "must be positive")?;
        Ok(Texture::Checker { cells, a, b })
    }

    /// Colour at texture point `st` (coordinates outside `[0, 1]` are wrapped first).
    pub fn sample(&self, st: DVec2, wrap: Wrap) -> DVec3 {
        match self {
            Texture::Grid {
                cells,
                line_width,
                line,
                fill,
            } => {
                let (s, t) = (wrap.apply(st.x), wrap.apply(st.y));
                let near_border = |x: f64, n: f64| {
                    let f = (x * n).fract();
                    f < 0.5 * line_width || f > 1.0 - 0.5 * line_width
                };
                if near_border(s, cells.x) || near_border(t, cells.y) {
                    *line
                } else {
                    *fill
                }
            }
            Texture::Checker { cells, a, b } => {
                let (s, t) = (wrap.apply(st.x), wrap.apply(st.y));
                let i = (s * cells.x).floor() as i64 + (t * cells.y).floor() as i64;
                if i.rem_euclid(2) == 0 { *a } else { *b }
            }
            Texture::Image { image, filter } => image.sample(st, *filter, wrap),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_lines_sit_on_cell_borders() {
        let red = DVec3::new(1.0, 0.0, 0.0);
        let g = Texture::grid(DVec2::new(4.0, 2.0), 0.2, red, DVec3::ONE).unwrap();
        let at = |s, t| g.sample(DVec2::new(s, t), Wrap::Clamp);
        assert_eq!(at(0.0, 0.3), red);
        assert_eq!(at(0.25, 0.3), red);
        assert_eq!(at(0.125, 0.25), DVec3::ONE, "a cell centre");
        assert_eq!(at(0.125, 0.5), red, "a horizontal border");
        assert_eq!(at(1.0, 0.25), red);
        assert!(Texture::grid(DVec2::new(4.0, 2.0), 1.5, red, red).is_err());
    }

    #[test]
    fn checker_alternates() {
        let c = Texture::checker(DVec2::splat(2.0), DVec3::ZERO, DVec3::ONE).unwrap();
        assert_eq!(c.sample(DVec2::new(0.1, 0.1), Wrap::Repeat), DVec3::ZERO);
        assert_eq!(c.sample(DVec2::new(0.6, 0.1), Wrap::Repeat), DVec3::ONE);
        assert_eq!(c.sample(DVec2::new(0.6, 0.6), Wrap::Repeat), DVec3::ZERO);
        assert_eq!(c.sample(DVec2::new(1.1, 0.1), Wrap::Repeat), DVec3::ZERO);
    }

    #[test]
    fn image_sampling_nearest_and_bilinear() {
        let img = ImageTexture::new(2, 1, vec![DVec3::ZERO, DVec3::ONE]).unwrap();
        assert_eq!(
            img.sample(DVec2::new(0.2, 0.5), Filter::Nearest, Wrap::Clamp),
            DVec3::ZERO
        );
        assert_eq!(
            img.sample(DVec2::new(0.8, 0.5), Filter::Nearest, Wrap::Clamp),
            DVec3::ONE
        );
        // Texel centres at 0.25 and 0.75; halfway is the mean.
        let mid = img.sample(DVec2::new(0.5, 0.5), Filter::Bilinear, Wrap::Clamp);
        assert!((mid - DVec3::splat(0.5)).length() < 1e-15);
        let centre = img.sample(DVec2::new(0.25, 0.5), Filter::Bilinear, Wrap::Clamp);
        assert_eq!(centre, DVec3::ZERO);
        // Repeat wraps between the last and first texel.
        let edge = img.sample(DVec2::new(1.0, 0.5), Filter::Bilinear, Wrap::Repeat);
        assert!((edge - DVec3::splat(0.5)).length() < 1e-15);
    }

    #[test]
    fn images_decode_srgb_and_name_bad_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.png");
        image::RgbImage::from_raw(1, 1, vec![188, 0, 255])
            .unwrap()
            .save(&p)
            .unwrap();
        let t = ImageTexture::load(&p).unwrap();
        let c = t.sample(DVec2::splat(0.5), Filter::Nearest, Wrap::Clamp);
        assert!((c.x - 0.5).abs() < 0.003 && c.y == 0.0 && c.z == 1.0, "{c}");
        let e = ImageTexture::load(&dir.path().join("missing.png")).unwrap_err();
        assert!(e.to_string().contains("missing.png"), "{e}");
        std::fs::write(dir.path().join("junk.png"), b"not a png").unwrap();
        let e = ImageTexture::load(&dir.path().join("junk.png")).unwrap_err();
        assert!(e.to_string().contains("junk.png"), "{e}");
    }
}
