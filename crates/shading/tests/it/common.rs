//! What the shading tests' worlds share.

use texfrac_geometry::{Hit, Ray, Shape};
use texfrac_shading::Material;

/// The nearest hit of `ray` before `t_max` among `shapes`, with the shape's index as its
/// object id.
pub fn nearest_hit(shapes: &[Box<dyn Shape>], ray: &Ray, t_max: f64) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (i, s) in shapes.iter().enumerate() {
        let limit = best.map_or(t_max, |b| b.t);
        if let Some(mut h) = s.intersect(ray, limit) {
            h.object_id = i as u32;
            best = Some(h);
        }
    }
    best
}

/// A perfect mirror: all reflection, no local shading.
pub fn mirror() -> Material {
    Material {
        ka: 0.0,
        kd: 0.0,
        ks: 0.0,
        reflect: 1.0,
        ..Material::default()
    }
}

/// Clear glass of refractive index `ior`: all transmission, no local shading.
pub fn glass(ior: f64) -> Material {
    Material {
        ka: 0.0,
        kd: 0.0,
        ks: 0.0,
        transmit: 1.0,
        ior,
        ..Material::default()
    }
}
