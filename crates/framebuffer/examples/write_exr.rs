//! Writes an OpenEXR image with every AOV filled (a colour gradient, a tilted plane's
//! depth, normal and `(u, v)`, two object ids), then reads its channels back.
//!
//! `cargo run -p texfrac-framebuffer --example write_exr -- OUT.exr`

use std::path::PathBuf;
use std::process::ExitCode;

use texfrac_framebuffer::{Framebuffer, Pixel, read_exr_channels};

const W: u32 = 64;
const H: u32 = 32;

fn image() -> Framebuffer {
    let mut fb = Framebuffer::new(W, H);
    let n = [0.0, 0.6, 0.8];
    for y in 0..H {
        for x in 0..W {
            let (u, v) = ((x as f32 + 0.5) / W as f32, (y as f32 + 0.5) / H as f32);
            fb.set(
                x,
                y,
                Pixel {
                    color: [u, v, 0.25],
                    depth: 2.0 + v,
                    normal: n,
                    uv: [u, v],
                    id: if u < 0.5 { 1 } else { 2 },
                },
            );
        }
    }
    fb
}

fn main() -> ExitCode {
    let Some(out) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: write_exr OUT.exr");
        return ExitCode::from(2);
    };
    if let Err(e) = image().write_exr(&out) {
        eprintln!("write_exr: {e}");
        return ExitCode::FAILURE;
    }
    match read_exr_channels(&out) {
        Ok((w, h, channels)) => {
            println!("{}: {w} x {h}", out.display());
            for (name, plane) in &channels {
                let (lo, hi) = plane
                    .iter()
                    .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
                println!("  {name:5} min {lo:.4}  max {hi:.4}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("write_exr: reading back: {e}");
            ExitCode::FAILURE
        }
    }
}
