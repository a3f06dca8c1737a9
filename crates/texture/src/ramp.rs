//! Colour ramps: colour as a piecewise-linear function of one number (such as height).

use glam::DVec3;

use crate::TextureError;
use crate::error::check;

/// A colour ramp: stops `(x_k, colour_k)` with strictly increasing `x_k`; between stops
/// the colour is interpolated linearly, below the first and above the last it is held.
/// Terrain uses it to colour by height (sea, beach, grass, rock, snow).
///
/// ```
/// use texfrac_texture::glam::DVec3;
/// use texfrac_texture::ColorRamp;
/// let r = ColorRamp::new(vec![(0.0, DVec3::ZERO), (2.0, DVec3::ONE)]).unwrap();
/// assert_eq!(r.at(1.0), DVec3::splat(0.5));
/// assert_eq!(r.at(-5.0), DVec3::ZERO);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ColorRamp {
    stops: Vec<(f64, DVec3)>,
}

impl ColorRamp {
    /// A ramp through `stops`: at least two, positions finite and strictly increasing,
    /// colours finite and not negative.
    pub fn new(stops: Vec<(f64, DVec3)>) -> Result<Self, TextureError> {
        check(
            "ramp stops",
            stops.len() as f64,
            stops.len() >= 2,
            "must be at least 2",
        )?;
        for (k, &(x, c)) in stops.iter().enumerate() {
            check("ramp stop position", x, true, "must be finite")?;
            if k > 0 {
                check(
                    "ramp stop position",
                    x,
                    x > stops[k - 1].0,
                    "must be greater than the one before",
                )?;
            }
            for v in c.to_array() {
                check(
                    "ramp colour component",
                    v,
                    v >= 0.0,
                    "must be finite and >= 0",
                )?;
            }
        }
        Ok(ColorRamp { stops })
    }

    /// The stops.
    pub fn stops(&self) -> &[(f64, DVec3)] {
        &self.stops
    }

    /// The colour at `x`.
    pub fn at(&self, x: f64) -> DVec3 {
        let s = &self.stops;
        let k = s.partition_point(|p| p.0 <= x);
        if k == 0 {
            return s[0].1;
        }
        if k == s.len() {
            return s[k - 1].1;
        }
        let (a, b) = (s[k - 1], s[k]);
        a.1.lerp(b.1, (x - a.0) / (b.0 - a.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_holds_and_checks() {
        let r = ColorRamp::new(vec![(0.0, DVec3::X), (1.0, DVec3::Y), (3.0, DVec3::Z)]).unwrap();
        assert_eq!(r.at(0.0), DVec3::X);
        assert_eq!(r.at(1.0), DVec3::Y);
        assert_eq!(r.at(2.0), DVec3::new(0.0, 0.5, 0.5));
        assert_eq!(r.at(9.0), DVec3::Z);
        assert_eq!(r.at(f64::NAN), DVec3::X);
        assert!(ColorRamp::new(vec![(0.0, DVec3::X)]).is_err());
        assert!(ColorRamp::new(vec![(1.0, DVec3::X), (1.0, DVec3::Y)]).is_err());
        assert!(ColorRamp::new(vec![(0.0, DVec3::X), (1.0, -DVec3::Y)]).is_err());
        assert!(ColorRamp::new(vec![(f64::NAN, DVec3::X), (1.0, DVec3::Y)]).is_err());
    }
}
