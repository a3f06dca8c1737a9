//! The paper's linear maps between texture space and a surface's parameters, and wrap
//! modes.

use glam::DVec2;

use crate::TextureError;
use crate::error::check;

/// The paper's linear map between texture space `(x_i, y_i)` in `[0, 1]^2` and a
/// surface's parameters `(theta, phi)` (or `(theta, h)`):
///
/// `theta = A x_i + B`, `phi = C y_i + D`, and inversely `x_i = (theta - B) / A`,
/// `y_i = (phi - D) / C`.
///
/// The four constants are fixed by the corner correspondence
/// ([`LinearMap::from_corners`]): which parameter values the texture's left and right
/// edges (`x_i = 0, 1`) and top and bottom edges (`y_i = 0, 1`) land on. A linear map keeps
/// the picture undistorted in parameter space, which is why the paper takes it.
///
/// ```
/// use std::f64::consts::PI;
/// use texfrac_texture::glam::DVec2;
/// use texfrac_texture::LinearMap;
///
/// // The paper's cylinder: (0,0) -> (-pi, h_max), (1,1) -> (0, 0).
/// let m = LinearMap::paper_cylinder(2.0).unwrap();
/// assert_eq!(m.to_params(DVec2::new(0.0, 0.0)), DVec2::new(-PI, 2.0));
/// assert_eq!(m.to_params(DVec2::new(1.0, 1.0)), DVec2::new(0.0, 0.0));
/// // x_i = (theta + pi) / pi, y_i = (h_max - h) / h_max.
/// let xy = m.to_texture(DVec2::new(-PI / 2.0, 0.5));
/// assert!((xy - DVec2::new(0.5, 0.75)).length() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearMap {
    /// `A`.
    pub a: f64,
    /// `B`.
    pub b: f64,
    /// `C`.
    pub c: f64,
    /// `D`.
    pub d: f64,
}

impl LinearMap {
    /// The map whose texture edges land on the given parameter values: `x_i = 0` on
    /// `theta_at_x0`, `x_i = 1` on `theta_at_x1`, `y_i = 0` on `phi_at_y0`, `y_i = 1` on
    /// `phi_at_y1`. The two values of a pair must differ (either order: a reversed pair
    /// mirrors the texture).
    pub fn from_corners(
        theta_at_x0: f64,
        theta_at_x1: f64,
        phi_at_y0: f64,
        phi_at_y1: f64,
    ) -> Result<Self, TextureError> {
        let a = theta_at_x1 - theta_at_x0;
        let c = phi_at_y1 - phi_at_y0;
        check("first parameter range", a, a != 0.0, "must not be empty")?;
        check("second parameter range", c, c != 0.0, "must not be empty")?;
        check("first parameter start", theta_at_x0, true, "must be finite")?;
        check("second parameter start", phi_at_y0, true, "must be finite")?;
        Ok(Self {
            a,
            b: theta_at_x0,
            c,
            d: phi_at_y0,
        })
    }

    /// The paper's map for the part `-pi <= theta <= 0`, `0 <= h <= h_max` of a cylinder,
    /// in the paper's own angle: corners `(0,0) -> (-pi, h_max)`, `(0,1) -> (-pi, 0)`,
    /// `(1,0) -> (0, h_max)`, `(1,1) -> (0, 0)`, so `theta = pi x_i - pi` and
    /// `h = h_max - h_max y_i`.
    pub fn paper_cylinder(h_max: f64) -> Result<Self, TextureError> {
        check("h_max", h_max, h_max > 0.0, "must be positive")?;
        Self::from_corners(-std::f64::consts::PI, 0.0, h_max, 0.0)
    }

    /// Surface parameters of texture point `xy`.
    #[inline]
    pub fn to_params(&self, xy: DVec2) -> DVec2 {
        DVec2::new(self.a * xy.x + self.b, self.c * xy.y + self.d)
    }

    /// Texture point of surface parameters `params`.
    #[inline]
    pub fn to_texture(&self, params: DVec2) -> DVec2 {
        DVec2::new((params.x - self.b) / self.a, (params.y - self.d) / self.c)
    }

    /// `(d x_i / d theta, d y_i / d phi)`, for carrying gradients from texture space to
    /// parameter space.
    #[inline]
    pub fn texture_per_param(&self) -> DVec2 {
        DVec2::new(1.0 / self.a, 1.0 / self.c)
    }
}

/// What happens to texture coordinates outside `[0, 1]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// Tile the texture.
    #[default]
    Repeat,
    /// Hold the edge value.
    Clamp,
    /// Tile with every other copy mirrored, so edges always match.
    Mirror,
}

impl Wrap {
    /// `x` brought into `[0, 1]`.
    #[inline]
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Wrap::Repeat => x - x.floor(),
            Wrap::Clamp => x.clamp(0.0, 1.0),
            Wrap::Mirror => {
                let m = x.rem_euclid(2.0);
                if m > 1.0 { 2.0 - m } else { m }
            }
        }
    }

    /// Texel index `i` of a row of `n` brought into `0..n`.
    #[inline]
    pub fn texel(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        // Inside the row every mode is the identity (and needs no division).
        if (0..n).contains(&i) {
            return i as usize;
        }
        let j = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m >= n { 2 * n - 1 - m } else { m }
            }
        };
        j as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    #[test]
    fn paper_corners_map_as_the_paper_says() {
        let h = 3.0;
        let m = LinearMap::paper_cylinder(h).unwrap();
        let corners = [
            ((0.0, 0.0), (-PI, h)),
            ((0.0, 1.0), (-PI, 0.0)),
            ((1.0, 0.0), (0.0, h)),
            ((1.0, 1.0), (0.0, 0.0)),
        ];
        for ((x, y), (theta, hh)) in corners {
            let p = m.to_params(DVec2::new(x, y));
            assert!(
                (p - DVec2::new(theta, hh)).length() < 1e-15,
                "{x},{y} -> {p}"
            );
            let back = m.to_texture(DVec2::new(theta, hh));
            assert!((back - DVec2::new(x, y)).length() < 1e-15);
        }
        // The printed inverse: x_i = (theta + pi)/pi, y_i = (h_max - h)/h_max.
        let (theta, hh) = (-0.3, 1.7);
        let xy = m.to_texture(DVec2::new(theta, hh));
        assert!((xy.x - (theta + PI) / PI).abs() < 1e-15);
        assert!((xy.y - (h - hh) / h).abs() < 1e-15);
    }

    #[test]
    fn empty_ranges_are_errors() {
        assert!(LinearMap::from_corners(1.0, 1.0, 0.0, 1.0).is_err());
        assert!(LinearMap::from_corners(0.0, 1.0, f64::NAN, 1.0).is_err());
        assert!(LinearMap::paper_cylinder(-1.0).is_err());
    }

    #[test]
    fn wrap_modes() {
        assert_eq!(Wrap::Repeat.apply(1.25), 0.25);
        assert_eq!(Wrap::Repeat.apply(-0.25), 0.75);
        assert_eq!(Wrap::Clamp.apply(1.25), 1.0);
        assert_eq!(Wrap::Mirror.apply(1.25), 0.75);
        assert_eq!(Wrap::Mirror.apply(-0.25), 0.25);
        assert_eq!(Wrap::Repeat.texel(-1, 4), 3);
        assert_eq!(Wrap::Clamp.texel(-1, 4), 0);
        assert_eq!(Wrap::Mirror.texel(-1, 4), 0);
        assert_eq!(Wrap::Mirror.texel(4, 4), 3);
        assert_eq!(Wrap::Mirror.texel(9, 4), 1);
    }

    proptest! {
        /// (x_i, y_i) -> (theta, h) -> (x_i, y_i) is the identity to 1e-12, for random
        /// corner values (partial and reversed ranges included).
        #[test]
        fn round_trips(
            t0 in -10.0f64..10.0, dt in prop_oneof![-7.0f64..-0.01, 0.01f64..7.0],
            p0 in -10.0f64..10.0, dp in prop_oneof![-7.0f64..-0.01, 0.01f64..7.0],
            x in -1.0f64..2.0, y in -1.0f64..2.0,
        ) {
            let m = LinearMap::from_corners(t0, t0 + dt, p0, p0 + dp).unwrap();
            let xy = DVec2::new(x, y);
            let back = m.to_texture(m.to_params(xy));
            prop_assert!((back - xy).abs().max_element() < 1e-12, "{xy} -> {back}");
            let params = m.to_params(xy);
            let again = m.to_params(m.to_texture(params));
            prop_assert!((again - params).abs().max_element() < 1e-12 * (1.0 + params.abs().max_element()));
        }

        #[test]
        fn wrap_lands_in_unit_interval(x in -1e6f64..1e6) {
            for w in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
                let v = w.apply(x);
                prop_assert!((0.0..=1.0).contains(&v), "{w:?}({x}) = {v}");
            }
        }
    }
}
