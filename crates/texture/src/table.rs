//! Lookup tables of heights for bump mapping.

use std::path::Path;

use glam::DVec2;

use crate::grid::{Texels, decode_image, read_file};
use crate::{TextureError, Wrap};

/// A table of heights over the texture square, texel `(i, j)` centred on
/// `((i + 0.5) / width, (j + 0.5) / height)`, row 0 at the top; read bilinearly.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightTable {
    texels: Texels<f64>,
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
        self.texels.bilinear(st, wrap, |a, b, f| a + f * (b - a))
    }

    /// Height and its gradient `(dF/dx_i, dF/dy_i)` at `st`, the gradient by central
    /// differences one texel wide: the table holds no detail finer than a texel, and a
    /// narrower step would only see the kinks of the bilinear interpolation.
    pub fn sample_with_gradient(&self, st: DVec2, wrap: Wrap) -> (f64, DVec2) {
        let (hx, hy) = (1.0 / self.width() as f64, 1.0 / self.height() as f64);
        let f = |s: f64, t: f64| self.sample(DVec2::new(s, t), wrap);
        let gx = (f(st.x + hx, st.y) - f(st.x - hx, st.y)) / (2.0 * hx);
        let gy = (f(st.x, st.y + hy) - f(st.x, st.y - hy)) / (2.0 * hy);
        (f(st.x, st.y), DVec2::new(gx, gy))
    }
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
