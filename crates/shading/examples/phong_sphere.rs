//! A Phong-shaded sphere over a floor, with its shadow, drawn in the terminal.
//!
//! `cargo run -p texfrac-shading --example phong_sphere`

use texfrac_shading::geometry::glam::DVec3;
use texfrac_shading::geometry::{
    Camera, GeometryError, Hit, Plane, Ray, Shape, Sphere, Transform, Transformed,
};
use texfrac_shading::{Light, Material, Whitted, World};

/// A sphere (object 0) resting on the plane y = -1 (object 1).
struct Scene {
    sphere: Sphere,
    floor: Transformed<Plane>,
    materials: [Material; 2],
    lights: Vec<Light>,
}

impl World for Scene {
    fn intersect(&self, r: &Ray, t_max: f64) -> Option<Hit> {
        let ball = self
            .sphere
            .intersect(r, t_max)
            .map(|h| Hit { object_id: 0, ..h });
        let t = ball.map_or(t_max, |h| h.t);
        match self.floor.intersect(r, t) {
            Some(h) => Some(Hit { object_id: 1, ..h }),
            None => ball,
        }
    }
    fn occluded(&self, r: &Ray, t_max: f64) -> bool {
        self.intersect(r, t_max).is_some()
    }
    fn material(&self, id: u32) -> &Material {
        &self.materials[id as usize]
    }
    fn lights(&self) -> &[Light] {
        &self.lights
    }
    fn ambient(&self) -> DVec3 {
        DVec3::splat(0.3)
    }
    fn background(&self, _: DVec3) -> DVec3 {
        DVec3::ZERO
    }
}

fn main() -> Result<(), GeometryError> {
    let scene = Scene {
        sphere: Sphere::new(1.0)?,
        floor: Transformed::new(Plane::infinite(), Transform::translate(DVec3::NEG_Y)?),
        materials: [
            Material {
                color: DVec3::new(0.9, 0.3, 0.2),
                ..Material::default()
            },
            Material {
                color: DVec3::splat(0.7),
                ks: 0.0,
                ..Material::default()
            },
        ],
        lights: vec![Light::Point {
            position: DVec3::new(-4.0, 6.0, 4.0),
            intensity: DVec3::ONE,
        }],
    };
    // Terminal cells are about twice as tall as wide: trace two pixel rows a text row.
    let (w, h) = (72, 64);
    let camera = Camera::look_at(DVec3::new(0.0, 1.0, 6.0), DVec3::ZERO, DVec3::Y, 0.7, w, h)?;
    let tracer = Whitted::default();
    let luminance: Vec<f64> = (0..w * h)
        .map(|k| tracer.radiance(&scene, &camera.primary_ray(k % w, k / w)))
        .map(|c| c.dot(DVec3::new(0.2126, 0.7152, 0.0722)))
        .collect();
    let brightest = luminance.iter().cloned().fold(f64::MIN_POSITIVE, f64::max);
    let shades = b" .:-=+*#%@";
    for row in luminance.chunks(w as usize).step_by(2) {
        let line: String = row
            .iter()
            .map(|l| shades[((l / brightest) * (shades.len() - 1) as f64).round() as usize] as char)
            .collect();
        println!("{line}");
    }
    Ok(())
}
