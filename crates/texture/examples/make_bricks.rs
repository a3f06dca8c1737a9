//! Writes the built-in brick texture and its height map (the images behind the
//! `textured` figure): `cargo run -p texfrac-texture --example make_bricks -- DIR`.
//!
//! Both are drawn here from a fixed recipe, so the committed PNGs can be regenerated
//! bit for bit: 256 x 256 texels, 8 courses of 4 bricks (64 x 32 texels) in running bond,
//! 4-texel mortar joints, per-brick colour variation from an integer hash.

use std::path::PathBuf;

const SIZE: u32 = 256;
const BRICK_W: u32 = 64;
const BRICK_H: u32 = 32;
const MORTAR: f64 = 4.0;

/// A 32-bit integer hash (a few rounds of multiply-xorshift) mapped to [0, 1).
fn hash01(mut x: u32) -> f64 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    f64::from(x) / 4_294_967_296.0
}

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let mut color = image::RgbImage::new(SIZE, SIZE);
    let mut height = image::GrayImage::new(SIZE, SIZE);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let course = y / BRICK_H;
            let shift = if course.is_multiple_of(2) {
                0
            } else {
                BRICK_W / 2
            };
            let xs = (x + shift) % SIZE;
            let brick = course * 16 + xs / BRICK_W;
            // Distance (texels) to the nearest joint, measured from the joint's centre line.
            let fx = f64::from(xs % BRICK_W) + 0.5;
            let fy = f64::from(y % BRICK_H) + 0.5;
            let d = fx
                .min(f64::from(BRICK_W) - fx)
                .min(fy)
                .min(f64::from(BRICK_H) - fy);
            // Height: 0 in the joint, a 3-texel bevel up to 1 on the brick face.
            let t = ((d - 0.5 * MORTAR) / 3.0).clamp(0.0, 1.0);
            let h = t * t * (3.0 - 2.0 * t);
            let grain = hash01(y * SIZE + x) - 0.5;
            let (r, g, b) = if d < 0.5 * MORTAR {
                let m = 0.72 + 0.06 * grain;
                (m, m * 0.97, m * 0.9)
            } else {
                let v = 0.85 + 0.3 * hash01(brick.wrapping_mul(2_654_435_761)) + 0.08 * grain;
                (0.62 * v, 0.26 * v, 0.16 * v)
            };
            let code = |c: f64| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
            color.put_pixel(x, y, image::Rgb([code(r), code(g), code(b)]));
            height.put_pixel(x, y, image::Luma([code(h * (0.92 + 0.08 * (grain + 0.5)))]));
        }
    }
    color
        .save(dir.join("bricks.png"))
        .expect("write bricks.png");
    height
        .save(dir.join("bricks-height.png"))
        .expect("write bricks-height.png");
    println!(
        "wrote {0}/bricks.png and {0}/bricks-height.png",
        dir.display()
    );
}
