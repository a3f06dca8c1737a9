//! Resource limits checked before any allocation.
//!
//! Each cap protects the machine from a typo (an extra zero in a width) rather than
//! limiting real use. An over-cap message states the cap and how to stay within it (a
//! smaller image, fewer samples): the people who read it installed texfrac and cannot
//! change a constant here.

/// What an over-cap message says after the cap: why it is there and how to stay within
/// it, for `advice` such as "ask for a smaller image".
pub fn within(advice: &str) -> String {
    format!("(a cap against typos: {advice})")
}

/// Largest image width or height, pixels.
pub const MAX_DIMENSION: u32 = 16_384;
/// Largest number of pixels in one image (an 8192 x 8192 image).
pub const MAX_PIXELS: u64 = 8192 * 8192;
/// Largest number of samples per pixel.
pub const MAX_SPP: u32 = 4096;
/// Largest number of reflection/refraction bounces.
pub const MAX_DEPTH: u32 = 64;
/// Largest number of objects in a scene.
pub const MAX_OBJECTS: usize = 1_000_000;
/// Largest number of lights in a scene.
pub const MAX_LIGHTS: usize = 1_000;
/// Largest scene file, bytes: room for a million objects of a few lines each.
pub const MAX_FILE_BYTES: u64 = 256 << 20;
/// Largest image file (texture or height map), bytes.
pub const MAX_IMAGE_BYTES: u64 = 64 << 20;
/// Largest mesh or patch file, bytes.
pub const MAX_MESH_BYTES: u64 = 1 << 30;

/// Largest `levels` of a terrain in a scene (2 x 4^10 = 2.1 million triangles, about 250
/// MiB with its BVH); `texfrac terrain` writes files up to the fractal crate's own cap.
pub const MAX_TERRAIN_LEVELS: u32 = 10;

/// Largest magnitude of a coordinate or length in a scene file. The intersection tests
/// square lengths and multiply squares together (a cone's quadric, a discriminant), which
/// past 1e77 overflows f64 to infinity and renders nothing; 1e50 leaves room for that.
pub const MAX_MAGNITUDE: f64 = 1e50;
/// Smallest positive length (a radius, an extent) in a scene file: below it the same
/// products underflow to zero.
pub const MIN_LENGTH: f64 = 1e-50;
