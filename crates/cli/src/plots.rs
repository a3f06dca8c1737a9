//! Figures that are plots rather than scenes: fBm traces and an escape-time fractal.

use texfrac_fractal::{EscapeSet, escape_image, exact_fbm_1d};
use texfrac_framebuffer::{Framebuffer, Pixel, srgb_decode};

/// A built-in plot figure.
#[derive(Clone, Copy, Debug)]
pub struct Plot {
    /// Name, also the output file's stem.
    pub name: &'static str,
    /// Draws it at `size x size` pixels.
    pub draw: fn(u32) -> Framebuffer,
}

/// Every built-in plot, drawn by `texfrac figures` beside the scenes.
pub const PLOTS: &[Plot] = &[
    // 1-D fBm (exact generator, one seed) for h = 0.2 ... 0.8: roughness grows as h falls
    // (section 4.2).
    Plot {
        name: "fbm",
        draw: fbm_traces,
    },
    // The Mandelbrot set of z -> z^2 + c by smooth escape time: fractals of iterated
    // algebraic functions (section 4.1).
    Plot {
        name: "mandelbrot",
        draw: mandelbrot,
    },
];

/// An sRGB-encoded colour (what a viewer shows) as the framebuffer's linear colour.
fn from_srgb(c: [f32; 3]) -> Pixel {
    Pixel {
        color: c.map(srgb_decode),
        ..Pixel::BACKGROUND
    }
}

/// Draws `text` with the 8 x 8 public-domain bitmap font, each font pixel `scale` pixels.
fn text(fb: &mut Framebuffer, x0: u32, y0: u32, scale: u32, text: &str, ink: Pixel) {
    use font8x8::UnicodeFonts;
    for (k, ch) in text.chars().enumerate() {
        let Some(glyph) = font8x8::BASIC_FONTS.get(ch) else {
            continue;
        };
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8u32 {
                if bits & (1 << col) == 0 {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        let x = x0 + (k as u32 * 8 + col) * scale + dx;
                        let y = y0 + row as u32 * scale + dy;
                        if x < fb.width() && y < fb.height() {
                            fb.set(x, y, ink);
                        }
                    }
                }
            }
        }
    }
}

/// Traces of exact fBm (2049 samples, seed 1) for h = 0.2, 0.35, 0.5, 0.65 and 0.8, one
/// band each, top to bottom, every trace scaled to fill its band. The same seed drives all
/// five, so they differ only in h: the top one is the roughest (graph dimension 1.8), the
/// bottom one the smoothest (1.2).
pub fn fbm_traces(size: u32) -> Framebuffer {
    let mut fb = Framebuffer::new(size, size);
    let white = from_srgb([1.0; 3]);
    let ink = from_srgb([0.08, 0.16, 0.45]);
    let rule = from_srgb([0.8; 3]);
    for y in 0..size {
        for x in 0..size {
            fb.set(x, y, white);
        }
    }
    let hs = [0.2, 0.35, 0.5, 0.65, 0.8];
    let scale = (size / 256).max(1);
    let label_w = 6 * 8 * scale;
    let (x0, x1) = (label_w + 4 * scale, size - 4 * scale);
    let band = size / hs.len() as u32;
    for (b, &h) in hs.iter().enumerate() {
        let top = b as u32 * band + 3 * scale;
        let bottom = (b as u32 + 1) * band - 3 * scale;
        let x = exact_fbm_1d(11, h, 1.0, 1).expect("valid parameters");
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &v| {
                (a.min(v), c.max(v))
            });
        let row = |v: f64| {
            let t = (v - lo) / (hi - lo).max(1e-300);
            (f64::from(bottom) - t * f64::from(bottom - top)).round() as u32
        };
        let cols = (x1 - x0) as usize;
        let per = (x.len() - 1) as f64 / cols as f64;
        for c in 0..cols {
            // The column covers samples [a, b]; starting at the previous column's last
            // sample keeps the trace connected.
            let a = (c as f64 * per).floor() as usize;
            let e = (((c + 1) as f64 * per).ceil() as usize).min(x.len() - 1);
            let (mut r0, mut r1) = (u32::MAX, 0);
            for &v in &x[a..=e] {
                r0 = r0.min(row(v));
                r1 = r1.max(row(v));
            }
            for r in r0..=r1 {
                fb.set(x0 + c as u32, r, ink);
            }
        }
        if b > 0 {
            for xx in 0..size {
                fb.set(xx, b as u32 * band, rule);
            }
        }
        let label = format!("h={h}");
        text(
            &mut fb,
            2 * scale,
            top + (band - 8 * scale) / 2 - 3 * scale,
            scale,
            &label,
            ink,
        );
    }
    fb
}

/// The Mandelbrot set over `[-2.1, 0.9] x [-1.5, 1.5]`, coloured by the smooth escape
/// count through a cosine palette (points in the set black), 1000 iterations at most.
pub fn mandelbrot(size: u32) -> Framebuffer {
    let n = size as usize;
    let counts = escape_image(EscapeSet::Mandelbrot, n, n, (-0.6, 0.0), 3.0, 1000);
    let pixels = counts
        .iter()
        .map(|c| match c {
            None => from_srgb([0.0; 3]),
            Some(v) => {
                // A slow log-scaled walk round the palette keeps the outer bands wide.
                let t = (v.max(0.0) + 1.0).ln() * 0.9;
                let tau = std::f64::consts::TAU;
                let ch = |phase: f64| (0.5 + 0.5 * (tau * (t + phase)).cos()) as f32;
                from_srgb([ch(0.0), ch(0.15), ch(0.35)])
            }
        })
        .collect();
    Framebuffer::from_pixels(size, size, pixels)
}
