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
        box_with_gradient(pyramid, st, fp, wrap)
            .unwrap_or_else(|| self.sample_with_gradient(st, wrap))
    }

    /// The MIP level (0 = the table, fractional between levels) a filtered read over `fp`
    /// takes.
    pub fn mip_level(&self, fp: &Footprint) -> f64 {
        self.pyramid
            .get_or_init(|| Pyramid::build(&self.texels))
            .level_for(fp)
    }
}

/// Four columns of four texels.
type TexelBlock = [[f64; 4]; 4];

/// The box-filtered height and gradient ([`HeightTable::filtered_with_gradient`]) in one
/// walk over the cells: the same weights applied to the texels one over in each direction
/// give the means of the shifted tables, and so the central differences of the mean, on
/// level 0. On a coarser level (a footprint of over 64 level-0 texels) a level-0 texel is
/// not a whole number of texels, and the gradient is the mean of that level's bilinear
/// derivative instead, which the central difference one level-0 texel wide equals to
/// first order. `None` for a footprint without area.
fn box_with_gradient(
    pyramid: &Pyramid<f64>,
    st: DVec2,
    fp: &Footprint,
    wrap: Wrap,
) -> Option<(f64, DVec2)> {
    // Sums: the mean, the tables shifted by -x, +x, -y, +y, and the bilinear derivative.
    let mut s = [0.0f64; 7];
    // The texels of columns i - 1 ..= i + 2 and rows j - 1 ..= j + 2 around the cell: cells
    // come row by row, left to right, so three columns carry over to the next cell.
    let mut block: Option<((i64, i64), TexelBlock)> = None;
    let walked = pyramid.box_cells(st, fp, |level, (i, j), w| {
        let column = |c: i64| std::array::from_fn(|r| level.at(c, j - 1 + r as i64, wrap));
        let columns = match block {
            Some((at, mut kept)) if at == (i - 1, j) => {
                kept.rotate_left(1);
                kept[3] = column(i + 2);
                kept
            }
            _ => std::array::from_fn(|c| column(i - 1 + c as i64)),
        };
        block = Some(((i, j), columns));
        let at = |di: i64, dj: i64| columns[(di + 1) as usize][(dj + 1) as usize];
        let weighted = |oi: i64, oj: i64| {
            at(oi, oj) * w[0]
                + at(oi + 1, oj) * w[1]
                + at(oi, oj + 1) * w[2]
                + at(oi + 1, oj + 1) * w[3]
        };
        s[0] += weighted(0, 0);
        s[1] += weighted(-1, 0);
        s[2] += weighted(1, 0);
        s[3] += weighted(0, -1);
        s[4] += weighted(0, 1);
        // d/du of the cell's interpolant is (v10 - v00)(1 - v) + (v11 - v01) v, whose
        // integral is w00 + w10 and w01 + w11 times the edges' differences; likewise d/dv.
        let (lower, upper) = (w[0] + w[1], w[2] + w[3]);
        let (left, right) = (w[0] + w[2], w[1] + w[3]);
        s[5] += (at(1, 0) - at(0, 0)) * lower + (at(1, 1) - at(0, 1)) * upper;
        s[6] += (at(0, 1) - at(0, 0)) * left + (at(1, 1) - at(1, 0)) * right;
    });
    let (k, area) = walked?;
    if area <= 0.0 {
        return None;
    }
    let mean = |v: f64| v / area;
    let level = pyramid.level(k);
    let size = DVec2::new(level.width as f64, level.height as f64);
    let gradient = if k == 0 {
        // One texel either way is 1 / size in texture space: central differences.
        DVec2::new(mean(s[2]) - mean(s[1]), mean(s[4]) - mean(s[3])) * 0.5 * size
    } else {
        DVec2::new(mean(s[5]), mean(s[6])) * size
    };
    Some((mean(s[0]), gradient))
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
