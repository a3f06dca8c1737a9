//! Texture samples: procedural grid and checker, and image textures.

use std::path::Path;
use std::sync::{Arc, OnceLock};

use glam::{DVec2, DVec3};

use crate::error::check;
use crate::grid::{Texels, decode_image, read_file};
use crate::mip::Pyramid;
use crate::pattern::{AxisPattern, CheckerSign, GridLines, product_mean, trapezoid_mean};
use crate::{Footprint, TextureError, Wrap};

/// How an image texture is read: two point lookups, and two filters over a pixel's
/// footprint that read the image's MIP pyramid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// The nearest texel (a point lookup).
    Nearest,
    /// Bilinear interpolation of the four nearest texels (a point lookup).
    Bilinear,
    /// Bilinear lookups at the two MIP levels whose texels are about as wide as the
    /// footprint's longer step, blended between them.
    Trilinear,
    /// An elliptically weighted (Gaussian) average over the footprint's ellipse, on the
    /// MIP levels where its minor axis is a texel or two across (Heckbert 1989): sharp
    /// along the footprint's short side where trilinear blurs.
    Ewa,
    /// The exact mean of the image's bilinear interpolant over the footprint's
    /// parallelogram, on the finest MIP level where that covers at most 64 texels: what a
    /// pixel sampled many times over bilinear point lookups converges to (the default).
    #[default]
    Box,
}

impl Filter {
    /// `true` for the point lookups, which ignore the footprint.
    pub fn is_point(self) -> bool {
        matches!(self, Filter::Nearest | Filter::Bilinear)
    }
}

/// How a procedural pattern (grid, checker) is read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PatternFilter {
    /// The pattern at the lookup point.
    None,
    /// The exact mean of the pattern over the pixel's footprint, per axis (the default).
    #[default]
    Box,
}

/// A colour image in linear RGB, texel `(i, j)` covering `[i, i+1) x [j, j+1)` of a
/// `width x height` grid over the texture square, row 0 at the top (`y_i = 0`). Its MIP
/// pyramid is built, once, by the first filtered lookup.
#[derive(Clone, Debug)]
pub struct ImageTexture {
    texels: Texels<DVec3>,
    pyramid: OnceLock<Pyramid<DVec3>>,
}

/// Images are equal when their texels are, whether or not a pyramid was built yet.
impl PartialEq for ImageTexture {
    fn eq(&self, other: &Self) -> bool {
        self.texels == other.texels
    }
}

impl ImageTexture {
    /// Wraps linear RGB texels, row-major.
    pub fn new(width: usize, height: usize, texels: Vec<DVec3>) -> Result<Self, TextureError> {
        Ok(Self {
            texels: Texels::new(width, height, texels, "image texture")?,
            pyramid: OnceLock::new(),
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

    /// Colour at texture point `st` by a point lookup (the filters over a footprint read
    /// `st` bilinearly).
    pub fn sample(&self, st: DVec2, filter: Filter, wrap: Wrap) -> DVec3 {
        match filter {
            Filter::Nearest => self.texels.nearest(st, wrap),
            _ => self.texels.bilinear(st, wrap, DVec3::lerp),
        }
    }

    /// Colour over the footprint `fp` around texture point `st`: a point lookup for the
    /// point filters or a footprint of no extent, else the chosen filter on the pyramid.
    pub fn filtered(&self, st: DVec2, fp: &Footprint, filter: Filter, wrap: Wrap) -> DVec3 {
        if filter.is_point() || fp.is_point() {
            return self.sample(st, filter, wrap);
        }
        let pyramid = self.pyramid();
        match filter {
            // The blend as `a + (b - a) f` (not glam's `lerp`, which the point lookup keeps)
            // gives a constant image back exactly.
            Filter::Trilinear => pyramid.trilinear(fp, |level| {
                level.bilinear(st, wrap, |a, b, f| a + (b - a) * f)
            }),
            Filter::Ewa => pyramid.ewa(st, fp, wrap),
            _ => pyramid.box_filter(st, fp, wrap),
        }
    }

    /// The MIP level (0 = the image, fractional between levels) a trilinear lookup over
    /// `fp` reads.
    pub fn mip_level(&self, fp: &Footprint) -> f64 {
        self.pyramid().level_for(fp)
    }

    /// The number of MIP levels, the image itself included (building the pyramid).
    pub fn mip_levels(&self) -> usize {
        self.pyramid().len()
    }

    fn pyramid(&self) -> &Pyramid<DVec3> {
        self.pyramid.get_or_init(|| Pyramid::build(&self.texels))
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
        /// Point sample or box mean.
        filter: PatternFilter,
    },
    /// A checkerboard of `cells.x x cells.y` squares, `a` in the top-left one.
    Checker {
        /// Cells across and down.
        cells: DVec2,
        /// First colour.
        a: DVec3,
        /// Second colour.
        b: DVec3,
        /// Point sample or box mean.
        filter: PatternFilter,
    },
    /// An image.
    Image {
        /// The texels (shared between materials).
        image: Arc<ImageTexture>,
        /// Point lookup or filter.
        filter: Filter,
    },
}

impl Texture {
    /// A grid texture, box-filtered, checking its parameters.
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
            filter: PatternFilter::Box,
        })
    }

    /// A checker texture, box-filtered, checking its parameters.
    pub fn checker(cells: DVec2, a: DVec3, b: DVec3) -> Result<Self, TextureError> {
        check("cells across", cells.x, cells.x > 0.0, "must be positive")?;
        check("cells down", cells.y, cells.y > 0.0, "must be positive")?;
        Ok(Texture::Checker {
            cells,
            a,
            b,
            filter: PatternFilter::Box,
        })
    }

    /// Whether the texture's filter is a point lookup (`none`, `nearest`, `bilinear`),
    /// which ignores footprints.
    pub fn is_point_filter(&self) -> bool {
        match self {
            Texture::Grid { filter, .. } | Texture::Checker { filter, .. } => {
                *filter == PatternFilter::None
            }
            Texture::Image { filter, .. } => filter.is_point(),
        }
    }

    /// The same texture read by its point lookup (`none`, or `bilinear` for the image
    /// filters `trilinear` and `ewa`; `nearest` stays): what the peers, which do not
    /// filter, are compared against.
    pub fn point_sampled(&self) -> Self {
        let mut t = self.clone();
        match &mut t {
            Texture::Grid { filter, .. } | Texture::Checker { filter, .. } => {
                *filter = PatternFilter::None;
            }
            Texture::Image { filter, .. } => {
                if !filter.is_point() {
                    *filter = Filter::Bilinear;
                }
            }
        }
        t
    }

    /// Colour over the footprint `fp` around texture point `st`, by the texture's filter;
    /// [`Texture::sample`] for a point filter or a footprint of no extent.
    pub fn filtered(&self, st: DVec2, fp: &Footprint, wrap: Wrap) -> DVec3 {
        if fp.is_point() {
            return self.sample(st, wrap);
        }
        match self {
            Texture::Grid {
                cells,
                line_width,
                line,
                fill,
                filter: PatternFilter::Box,
            } => {
                let across = |c: f64| GridLines {
                    cells: c,
                    width: *line_width,
                };
                let (across, down) = (across(cells.x), across(cells.y));
                let a = trapezoid_mean(&across, wrap, st.x, fp.dx.x, fp.dy.x);
                let b = trapezoid_mean(&down, wrap, st.y, fp.dx.y, fp.dy.y);
                let ab = product_mean((&across, &down), wrap, st, fp).unwrap_or(a * b);
                fill.lerp(*line, a + b - ab)
            }
            Texture::Checker {
                cells,
                a,
                b,
                filter: PatternFilter::Box,
            } => {
                let (across, down) = (
                    CheckerSign { cells: cells.x },
                    CheckerSign { cells: cells.y },
                );
                let sx = trapezoid_mean(&across, wrap, st.x, fp.dx.x, fp.dy.x);
                let sy = trapezoid_mean(&down, wrap, st.y, fp.dx.y, fp.dy.y);
                // sigma = 2 on - 1 on each axis: E[sx sy] = 4 E[on on] - 2 E[on_x] - 2 E[on_y] + 1.
                let sxsy = product_mean((&across, &down), wrap, st, fp)
                    .map_or(sx * sy, |both| 4.0 * both - (1.0 + sx) - (1.0 + sy) + 1.0);
                let same = 0.5 * (1.0 + sxsy);
                b.lerp(*a, same)
            }
            Texture::Image { image, filter } => image.filtered(st, fp, *filter, wrap),
            _ => self.sample(st, wrap),
        }
    }

    /// Colour at texture point `st` by a point lookup (coordinates outside `[0, 1]` are
    /// wrapped first).
    pub fn sample(&self, st: DVec2, wrap: Wrap) -> DVec3 {
        match self {
            Texture::Grid {
                cells,
                line_width,
                line,
                fill,
                ..
            } => {
                let (s, t) = (wrap.apply(st.x), wrap.apply(st.y));
                let lines = |n: f64| GridLines {
                    cells: n,
                    width: *line_width,
                };
                if lines(cells.x).value(s) > 0.0 || lines(cells.y).value(t) > 0.0 {
                    *line
                } else {
                    *fill
                }
            }
            Texture::Checker { cells, a, b, .. } => {
                let (s, t) = (wrap.apply(st.x), wrap.apply(st.y));
                let sign = |n: f64, x: f64| CheckerSign { cells: n }.value(x);
                if sign(cells.x, s) * sign(cells.y, t) > 0.0 {
                    *a
                } else {
                    *b
                }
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
