//! Surface materials.

use glam::DVec3;

/// A Phong material with optional mirror reflection and refraction.
///
/// Defaults: white, `ka = 0.1`, `kd = 0.7`, `ks = 0.3`, `n = 40`, no reflection or
/// transmission, index of refraction 1.5.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// `Od`, the object's diffuse colour, linear RGB in `[0, 1]`.
    pub color: DVec3,
    /// Ambient coefficient.
    pub ka: f64,
    /// Diffuse coefficient.
    pub kd: f64,
    /// Specular coefficient (highlights are white: the light's colour).
    pub ks: f64,
    /// Phong exponent `n` (highlight sharpness).
    pub shininess: f64,
    /// Weight of the mirror-reflected ray.
    pub reflect: f64,
    /// Weight of the refracted ray.
    pub transmit: f64,
    /// Index of refraction of the material's inside (the outside is 1).
    pub ior: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            color: DVec3::ONE,
            ka: 0.1,
            kd: 0.7,
            ks: 0.3,
            shininess: 40.0,
            reflect: 0.0,
            transmit: 0.0,
            ior: 1.5,
        }
    }
}

/// A material parameter out of range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} {reason}, got {value}")]
pub struct MaterialError {
    /// Which field.
    pub field: &'static str,
    /// What is required.
    pub reason: &'static str,
    /// The value given (first bad component for colours).
    pub value: f64,
}

impl Material {
    /// Checks every field: coefficients and colour finite and non-negative, shininess
    /// non-negative, `reflect` and `transmit` in `[0, 1]` with a sum of at most 1, index
    /// of refraction positive.
    pub fn validate(&self) -> Result<(), MaterialError> {
        let non_neg = |field, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(MaterialError {
                    field,
                    reason: "must be finite and non-negative",
                    value,
                })
            }
        };
        for c in self.color.to_array() {
            non_neg("color", c)?;
        }
        non_neg("ka", self.ka)?;
        non_neg("kd", self.kd)?;
        non_neg("ks", self.ks)?;
        non_neg("shininess", self.shininess)?;
        // Mirror and transmitted weights are fractions of the light that arrives: each in
        // [0, 1], and together at most 1, or a surface would give back more than it gets.
        for (field, value) in [("reflect", self.reflect), ("transmit", self.transmit)] {
            if !(0.0..=1.0).contains(&value) {
                return Err(MaterialError {
                    field,
                    reason: "must lie in [0, 1]",
                    value,
                });
            }
        }
        if self.reflect + self.transmit > 1.0 {
            return Err(MaterialError {
                field: "transmit",
                reason: "reflect + transmit must be at most 1",
                value: self.reflect + self.transmit,
            });
        }
        if !(self.ior.is_finite() && self.ior > 0.0) {
            return Err(MaterialError {
                field: "ior",
                reason: "must be finite and positive",
                value: self.ior,
            });
        }
        Ok(())
    }
}
