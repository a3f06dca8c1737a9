//! Light sources.

use glam::DVec3;

/// A light source of the Phong model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Light from a point, of the same strength at every distance.
    Point {
        /// Where the light is.
        position: DVec3,
        /// `Il`, linear RGB.
        intensity: DVec3,
    },
    /// Parallel light, as from the sun.
    Directional {
        /// Direction the light travels in (from the light toward the scene).
        direction: DVec3,
        /// `Il`, linear RGB.
        intensity: DVec3,
    },
}

impl Light {
    /// Unit direction from `p` toward the light and the light's intensity (no fall-off);
    /// `None` when `p` is at the light or the direction is zero.
    pub fn toward(&self, p: DVec3) -> Option<(DVec3, DVec3)> {
        match *self {
            Light::Point {
                position,
                intensity,
            } => {
                let d = position - p;
                (d.length_squared() > 0.0).then(|| (d.normalize(), intensity))
            }
            Light::Directional {
                direction,
                intensity,
            } => (direction.length_squared() > 0.0).then(|| (-direction.normalize(), intensity)),
        }
    }
}
