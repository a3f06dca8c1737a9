//! Lookup tables of heights for bump mapping.

use std::path::Path;
use std::sync::OnceLock;

use glam::{DVec2, DVec3};

use crate::grid::{Texels, decode_image, read_file};
use crate::mip::Pyramid;
use crate::{Footprint, TableFilter, TextureError, Wrap};

/// A table of heights over the texture square, texel `(i, j)` centred on
/// `((i + 0.5) / width, (j + 0.5) / height)`, row 0 at the top; read bilinearly, or over a
/// footprint from its MIP pyramid (built, once, by the first such read).
#[derive(Clone, Debug)]
pub struct HeightTable {
    texels: Texels<f64>,
    pyramid: OnceLock<Pyramid<f64>>,
}

/// Tables are equal when their heights are, whether or not a pyramid was built yet.
impl PartialEq for HeightTable {
    fn eq(&self, other: &Self) -> bool {
        self.texels == other.texels
    }
}

impl HeightTable {
    /// Wraps finite values, row-major.
    pub fn new(width: usize, height: usize, values: Vec<f64>) -> Result<Self, TextureError> {
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(TextureError::Parameter {
                name: "height table",
                reason: "values must be finite",
                value: *v,
            });
        }
        Ok(Self {
            texels: Texels::new(width, height, values, "height table")?,
            pyramid: OnceLock::new(),
        })
    }

    /// Heights from a grey (or colour, by its luma) image's raw values scaled to `[0, 1]`
    /// (no sRGB decoding: a height map is data, not colour). `name` labels errors.
    pub fn decode(bytes: &[u8], name: &Path) -> Result<Self, TextureError> {
        let img = decode_image(bytes, name)?.to_luma16();
        let (w, h) = (img.width() as usize, img.height() as usize);
        Self::new(
            w,
            h,
            img.pixels().map(|p| f64::from(p.0[0]) / 65535.0).collect(),
        )
    }

    /// Loads a height-map image file.
    pub fn load(path: &Path) -> Result<Self, TextureError> {
        Self::decode(&read_file(path)?, path)
    }

    /// Width in texels.
    pub fn width(&self) -> usize {
        self.texels.width
    }

    /// Texel `(i, j)` (column, row from the top); indices wrap as `Repeat`.
    pub fn texel(&self, i: usize, j: usize) -> f64 {
        self.texels.at(i as i64, j as i64, Wrap::Repeat)
    }

    /// Height in texels.
    pub fn height(&self) -> usize {
        self.texels.height
    }

    /// Bilinearly interpolated height at texture point `st`.
    pub fn sample(&self, st: DVec2, wrap: Wrap) -> f64 {
        self.texels.bilinear(st, wrap, lerp)
    }

    /// Height and its gradient `(dF/dx_i, dF/dy_i)` at `st`, the gradient by central
    /// differences one texel wide: the table holds no detail finer than a texel, and a
    /// narrower step would only see the kinks of the bilinear interpolation.
    pub fn sample_with_gradient(&self, st: DVec2, wrap: Wrap) -> (f64, DVec2) {
        let g = with_gradient(&self.texels, st, wrap);
        (g.x, DVec2::new(g.y, g.z))
    }

    /// Height and gradient over the footprint `fp` around `st`, by `filter`:
    /// [`TableFilter::Trilinear`] reads the two MIP levels whose texels are about as wide
    /// as the footprint's longer step, each as [`HeightTable::sample_with_gradient`] reads
    /// the table (central differences one of that level's texels wide), and blends them;
    /// [`TableFilter::Box`] takes the exact mean of the bilinear table over the
    /// footprint's parallelogram and central differences of that mean one level-0 texel
    /// wide (the mean, over the footprint, of the point lookup's gradient). A footprint of
    /// no extent, or [`TableFilter::Bilinear`], reads the table itself.
    pub fn filtered_with_gradient(
        &self,
        st: DVec2,
        fp: &Footprint,
        filter: TableFilter,
        wrap: Wrap,
    ) -> (f64, DVec2) {
        if fp.is_point() || filter == TableFilter::Bilinear {
            return self.sample_with_gradient(st, wrap);
        }
        let pyramid = self.pyramid.get_or_init(|| Pyramid::build(&self.texels));
        if filter == TableFilter::Trilinear {
            let g = pyramid.trilinear(fp, |level| with_gradient(level, st, wrap));
            return (g.x, DVec2::new(g.y, g.z));
        }
        let mean = |at: DVec2| pyramid.box_filter(at, fp, wrap);
        let (hx, hy) = (1.0 / self.width() as f64, 1.0 / self.height() as f64);
        let gx = (mean(st + DVec2::new(hx, 0.0)) - mean(st - DVec2::new(hx, 0.0))) / (2.0 * hx);
        let gy = (mean(st + DVec2::new(0.0, hy)) - mean(st - DVec2::new(0.0, hy))) / (2.0 * hy);
        (mean(st), DVec2::new(gx, gy))
    }

    /// The MIP level (0 = the table, fractional between levels) a filtered read over `fp`
    /// takes.
    pub fn mip_level(&self, fp: &Footprint) -> f64 {
        self.pyramid
            .get_or_init(|| Pyramid::build(&self.texels))
            .level_for(fp)
    }
}

/// The height between `a` and `b` at fraction `f`.
fn lerp(a: f64, b: f64, f: f64) -> f64 {
    a + f * (b - a)
}

/// `(F, dF/dx_i, dF/dy_i)` of the bilinear interpolation of `texels` at `st`, the gradient
/// by central differences one texel wide.
fn with_gradient(texels: &Texels<f64>, st: DVec2, wrap: Wrap) -> DVec3 {
    let (hx, hy) = (1.0 / texels.width as f64, 1.0 / texels.height as f64);
    let f = |s: f64, t: f64| texels.bilinear(DVec2::new(s, t), wrap, lerp);
    let gx = (f(st.x + hx, st.y) - f(st.x - hx, st.y)) / (2.0 * hx);
    let gy = (f(st.x, st.y + hy) - f(st.x, st.y - hy)) / (2.0 * hy);
    DVec3::new(f(st.x, st.y), gx, gy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_ramp_has_its_exact_gradient() {
        // Values i / 7 across 8 texels: F(x) = (8 x - 0.5) / 7 between texel centres.
        let t = HeightTable::new(8, 2, (0..16).map(|k| f64::from(k % 8) / 7.0).collect()).unwrap();
        let (f, g) = t.sample_with_gradient(DVec2::new(0.5, 0.5), Wrap::Clamp);
        assert!((f - (8.0 * 0.5 - 0.5) / 7.0).abs() < 1e-12);
        assert!((g.x - 8.0 / 7.0).abs() < 1e-12 && g.y.abs() < 1e-12, "{g}");
        assert!(HeightTable::new(2, 2, vec![0.0, 1.0, f64::NAN, 0.0]).is_err());
    }
}
