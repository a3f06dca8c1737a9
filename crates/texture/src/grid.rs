//! A grid of texels over the texture square, shared by colour images and height tables,
//! and the file reading both need.

use std::path::Path;

use glam::DVec2;

use crate::{TextureError, Wrap};

/// `width x height` values over the texture square, texel `(i, j)` centred on
/// `((i + 0.5) / width, (j + 0.5) / height)`, row 0 at the top (`y_i = 0`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Texels<T> {
    pub(crate) width: usize,
    pub(crate) height: usize,
    values: Vec<T>,
}

impl<T: Copy> Texels<T> {
    /// Wraps row-major values; `what` names the texture in errors.
    pub(crate) fn new(
        width: usize,
        height: usize,
        values: Vec<T>,
        what: &'static str,
    ) -> Result<Self, TextureError> {
        let n = width.checked_mul(height).unwrap_or(0);
        if n == 0 || values.len() != n {
            return Err(TextureError::Parameter {
                name: what,
                reason: "needs width * height values, at least one",
                value: values.len() as f64,
            });
        }
        Ok(Self {
            width,
            height,
            values,
        })
    }

    /// The values, row-major.
    pub(crate) fn values(&self) -> &[T] {
        &self.values
    }

    /// Texel `(i, j)`, indices wrapped by `wrap`.
    #[inline]
    pub(crate) fn at(&self, i: i64, j: i64, wrap: Wrap) -> T {
        self.values[wrap.texel(j, self.height) * self.width + wrap.texel(i, self.width)]
    }

    /// The texel containing texture point `st` (after wrapping it).
    pub(crate) fn nearest(&self, st: DVec2, wrap: Wrap) -> T {
        let (s, t) = (wrap.apply(st.x), wrap.apply(st.y));
        let i = ((s * self.width as f64) as i64).min(self.width as i64 - 1);
        let j = ((t * self.height as f64) as i64).min(self.height as i64 - 1);
        self.at(i, j, Wrap::Clamp)
    }

    /// Bilinear interpolation of the four texels around `st`, with `lerp(a, b, f)`.
    pub(crate) fn bilinear(&self, st: DVec2, wrap: Wrap, lerp: impl Fn(T, T, f64) -> T) -> T {
        let x = st.x * self.width as f64 - 0.5;
        let y = st.y * self.height as f64 - 0.5;
        let (i, j) = (x.floor(), y.floor());
        let (fx, fy) = (x - i, y - j);
        let (i, j) = (i as i64, j as i64);
        let top = lerp(self.at(i, j, wrap), self.at(i + 1, j, wrap), fx);
        let bottom = lerp(self.at(i, j + 1, wrap), self.at(i + 1, j + 1, wrap), fx);
        lerp(top, bottom, fy)
    }
}

/// Decodes PNG or JPEG bytes; `name` labels errors.
pub(crate) fn decode_image(bytes: &[u8], name: &Path) -> Result<image::DynamicImage, TextureError> {
    image::load_from_memory(bytes).map_err(|e| TextureError::Image {
        path: name.to_path_buf(),
        reason: e.to_string(),
    })
}

/// Reads a whole file, errors naming it.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, TextureError> {
    std::fs::read(path).map_err(|e| TextureError::Image {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })
}
