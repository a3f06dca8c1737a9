//! The paper's red-and-white grid through its linear map of a half cylinder, drawn in
//! the terminal, and Blinn's sine bump on a unit sphere: the perturbed normals along
//! the equator.
//!
//! `cargo run -p texfrac-texture --example paper_grid`

use std::f64::consts::PI;

use texfrac_texture::glam::{DVec2, DVec3};
use texfrac_texture::{
    Bump, LinearMap, SineFilter, SurfaceMap, SurfaceParams, Texture, TextureError, Wrap,
};

fn main() -> Result<(), TextureError> {
    // The paper's map: -pi <= theta <= 0 across, 0 <= h <= 2 down (h = 2 at the top row).
    let map = LinearMap::paper_cylinder(2.0)?;
    let grid = Texture::grid(DVec2::new(8.0, 4.0), 0.12, DVec3::X, DVec3::ONE)?;
    println!("the grid on theta in [-pi, 0] (across) by h in [2, 0] (down); # is a red line:");
    // Samples on a lattice that includes the texture's edges and every grid line.
    for row in 0..=16 {
        let h = 2.0 - f64::from(row) / 8.0;
        let line: String = (0..=64)
            .map(|col| {
                let theta = -PI + PI * f64::from(col) / 64.0;
                let c = grid.sample(map.to_texture(DVec2::new(theta, h)), Wrap::Clamp);
                if c.y < 0.5 { '#' } else { '.' }
            })
            .collect();
        println!("  {line}");
    }

    // The unit sphere: theta = -pi + 2 pi u, latitude phi = -pi/2 + pi v.
    let sphere = SurfaceMap {
        params: SurfaceParams {
            origin: DVec2::new(-PI, -PI / 2.0),
            scale: DVec2::new(2.0 * PI, PI),
        },
        map,
    };
    let bump = Bump::Sine {
        k1: 0.05,
        k2: 8.0,
        filter: SineFilter::None,
    };
    println!("\nF = 0.05 sin(8 theta) sin(8 phi) on a unit sphere, near the equator (phi = 0.1):");
    for k in 0..8 {
        let uv = DVec2::new(0.5 + f64::from(k) / 64.0, 0.5 + 0.1 / PI);
        let (theta, phi) = (-PI + 2.0 * PI * uv.x, -PI / 2.0 + PI * uv.y);
        let p = DVec3::new(phi.cos() * theta.sin(), phi.sin(), phi.cos() * theta.cos());
        let dpdu = 2.0 * PI * DVec3::new(phi.cos() * theta.cos(), 0.0, -phi.cos() * theta.sin());
        let dpdv = PI
            * DVec3::new(
                -phi.sin() * theta.sin(),
                phi.cos(),
                -phi.sin() * theta.cos(),
            );
        let n = bump.normal_at(&sphere, uv, (dpdu, dpdv, p));
        let tilt = n.dot(p).clamp(-1.0, 1.0).acos().to_degrees();
        println!("  theta = {theta:+.4}: normal {n:.5}, {tilt:.3} deg from the smooth one");
    }
    Ok(())
}
