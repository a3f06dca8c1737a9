//! Shoots a fan of rays at a transformed cone and prints every hit record.
//!
//! `cargo run -p texfrac-geometry --example cone_hits`

use std::f64::consts::FRAC_PI_2;

use texfrac_geometry::glam::DVec3;
use texfrac_geometry::{Cone, Ray, Shape, Transform, Transformed};

fn main() -> Result<(), texfrac_geometry::GeometryError> {
    // Base radius 1 at y = 0, apex at y = 2, turned so its axis runs along +x, raised to
    // y = 1, with caps (the base cap faces -x).
    let place = Transform::translate(DVec3::Y)? * Transform::rotate(DVec3::Z, -FRAC_PI_2)?;
    let cone = Transformed::new(Cone::new(1.0, 0.0, 2.0)?, place);
    println!("rays from (-3, 1.5, 4) toward points along the cone's axis");
    for k in 0..=8 {
        let target = DVec3::new(-0.5 + 0.3125 * f64::from(k), 1.0, 0.0);
        let origin = DVec3::new(-3.0, 1.5, 4.0);
        let ray = Ray::new(origin, target - origin);
        match cone.intersect(&ray, f64::INFINITY) {
            Some(h) => println!(
                "ray {k}: t = {:.9}  part = {:?}  p = {:.6}  ng = {:.6}  uv = {:.6}  p_error = {:.2e}",
                h.t, h.part, h.p, h.ng, h.uv, h.p_error
            ),
            None => println!("ray {k}: miss"),
        }
    }
    Ok(())
}
