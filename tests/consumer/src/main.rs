//! A terrain from `texfrac-fractal` and a bumped sphere, ray-traced with
//! `texfrac-geometry`, the sphere's normals perturbed by `texfrac-texture`, written as an
//! OpenEXR image with AOVs by `texfrac-framebuffer` and read back; then a scene file
//! through the other six crates (`pipeline.rs`). Each step checks what it can; any
//! failure exits non-zero with what was wrong.
//!
//! `cargo run --manifest-path tests/consumer/Cargo.toml -- [OUT_DIR]`

mod pipeline;

use std::f64::consts::PI;
use std::path::PathBuf;
use std::process::ExitCode;

use texfrac_fractal::{Schedule, Terrain, TerrainParams};
use texfrac_framebuffer::{Framebuffer, Pixel, PngEncoding, read_exr_channels};
use texfrac_geometry::glam::{DVec2, DVec3};
use texfrac_geometry::{Camera, Hit, Ray, Shape, Sphere, Transform, Transformed, TriangleMesh};
use texfrac_texture::{Bump, LinearMap, SineFilter, SurfaceMap, SurfaceParams};

const W: u32 = 96;
const H: u32 = 64;

struct World {
    terrain: TriangleMesh,
    ball: Transformed<Sphere>,
    bump: Bump,
    place: SurfaceMap,
}

impl World {
    fn build() -> Result<Self, String> {
        let p = TerrainParams {
            levels: 6,
            h: 0.8,
            sigma: 0.3,
            schedule: Schedule::Paper,
            seed: 1,
        };
        let terrain = Terrain::generate(&p).map_err(|e| e.to_string())?;
        let terrain = TriangleMesh::try_from(&terrain.mesh(4.0)).map_err(|e| e.to_string())?;
        let centre = Transform::translate(DVec3::new(0.4, 0.9, -0.2)).map_err(|e| e.to_string())?;
        let ball = Transformed::new(Sphere::new(0.5).map_err(|e| e.to_string())?, centre);
        // The sphere's (u, v) cover theta in [-pi, pi] and the latitude in [-pi/2, pi/2].
        let params = SurfaceParams {
            origin: DVec2::new(-PI, -PI / 2.0),
            scale: DVec2::new(2.0 * PI, PI),
        };
        let map =
            LinearMap::from_corners(-PI, PI, -PI / 2.0, PI / 2.0).map_err(|e| e.to_string())?;
        Ok(World {
            terrain,
            ball,
            bump: Bump::Sine {
                k1: 0.02,
                k2: 12.0,
                filter: SineFilter::None,
            },
            place: SurfaceMap { params, map },
        })
    }

    /// The nearest hit with its object id (1 terrain, 2 ball) and shading normal.
    fn shade(&self, ray: &Ray) -> Option<(Hit, u32, DVec3)> {
        let t = self.terrain.intersect(ray, f64::INFINITY);
        let b = self.ball.intersect(ray, t.map_or(f64::INFINITY, |h| h.t));
        match (t, b) {
            (_, Some(h)) => {
                let n = self
                    .bump
                    .normal_at(&self.place, h.uv, (h.dpdu, h.dpdv, h.ng));
                Some((h, 2, n))
            }
            (Some(h), None) => Some((h, 1, h.ns)),
            (None, None) => None,
        }
    }
}

fn render(world: &World, camera: &Camera) -> Framebuffer {
    let light = DVec3::new(-0.4, 0.8, 0.45).normalize();
    let mut fb = Framebuffer::new(W, H);
    for y in 0..H {
        for x in 0..W {
            let ray = camera.primary_ray(x, y);
            let Some((hit, id, n)) = world.shade(&ray) else {
                continue;
            };
            let c = 0.1 + 0.9 * n.dot(light).max(0.0);
            let albedo = if id == 2 {
                DVec3::new(0.9, 0.6, 0.3)
            } else {
                DVec3::new(0.5, 0.6, 0.45)
            };
            let px = Pixel {
                color: (albedo * c).as_vec3().to_array(),
                depth: (hit.t * ray.dir.length()) as f32,
                normal: n.as_vec3().to_array(),
                uv: hit.uv.as_vec2().to_array(),
                id,
            };
            fb.set(x, y, px);
        }
    }
    fb
}

fn check(what: &str, ok: bool, failures: &mut Vec<String>) {
    println!("{} {what}", if ok { "ok  " } else { "FAIL" });
    if !ok {
        failures.push(what.to_owned());
    }
}

fn run(out: PathBuf) -> Result<Vec<String>, String> {
    let world = World::build()?;
    let mut failures = Vec::new();
    check(
        "the terrain converted into a height-field TriangleMesh of 8192 triangles",
        world.terrain.is_height_field() && world.terrain.triangles().len() == 8192,
        &mut failures,
    );
    let eye = DVec3::new(0.0, 2.2, 3.6);
    let camera = Camera::look_at(eye, DVec3::new(0.0, 0.3, 0.0), DVec3::Y, 0.8, W, H)
        .map_err(|e| e.to_string())?;
    let fb = render(&world, &camera);
    let count = |id| fb.pixels().iter().filter(|p| p.id == id).count();
    let (terrain, ball) = (count(1), count(2));
    println!(
        "pixels: {terrain} terrain, {ball} ball, {} background",
        fb.pixels().len() - terrain - ball
    );
    check(
        "both objects are seen",
        terrain > 1000 && ball > 100,
        &mut failures,
    );

    // The bump tilts the ball's normals off the smooth sphere's by about
    // atan(|grad F| / |P_theta, P_phi|): within 30 degrees of the equator, where
    // |P_theta| >= r cos 30, at most atan(k1 k2 sqrt(1 / (r cos 30)^2 + 1 / r^2)) = 36.2
    // degrees; nearer the poles P_theta shrinks and the tilt grows. Never inward.
    let centre = DVec3::new(0.4, 0.9, -0.2);
    let (mut band_max, mut min_dot) = (0.0f64, 1.0f64);
    for (k, p) in fb.pixels().iter().enumerate().filter(|(_, p)| p.id == 2) {
        let ray = camera.primary_ray(k as u32 % W, k as u32 / W);
        let point = ray.origin + ray.dir.normalize() * f64::from(p.depth);
        let smooth = (point - centre).normalize();
        let n = DVec3::from(p.normal.map(f64::from));
        if smooth.y.abs() < 0.5 {
            band_max = band_max.max(n.dot(smooth).clamp(-1.0, 1.0).acos().to_degrees());
        }
        min_dot = min_dot.min(n.dot(smooth));
    }
    println!(
        "bumped normals within 30 deg of the equator: up to {band_max:.2} deg from the smooth sphere's"
    );
    check(
        "the bump tilts the ball's normals (1 to 36.2 degrees near the equator), outward",
        band_max > 1.0 && band_max < 36.2 && min_dot > 0.0,
        &mut failures,
    );

    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let exr = out.join("consumer.exr");
    fb.write_exr(&exr).map_err(|e| e.to_string())?;
    fb.write_png(&out.join("consumer.png"), PngEncoding::Srgb)
        .map_err(|e| e.to_string())?;
    let (w, h, channels) = read_exr_channels(&exr).map_err(|e| e.to_string())?;
    let same = |name: &str, f: &dyn Fn(&Pixel) -> f32| {
        channels
            .get(name)
            .is_some_and(|c| c.iter().zip(fb.pixels()).all(|(a, p)| *a == f(p)))
    };
    check(
        "the EXR reads back with every AOV bit for bit",
        (w, h) == (W, H)
            && same("R", &|p| p.color[0])
            && same("Z", &|p| p.depth)
            && same("N.y", &|p| p.normal[1])
            && same("uv.u", &|p| p.uv[0])
            && same("id", &|p| p.id as f32),
        &mut failures,
    );
    println!("wrote {} and consumer.png", exr.display());
    pipeline::run(&out, &mut failures)?;
    Ok(failures)
}

fn main() -> ExitCode {
    let out = std::env::args_os().nth(1).map_or_else(
        || std::env::temp_dir().join("texfrac-consumer"),
        PathBuf::from,
    );
    match run(out) {
        Ok(f) if f.is_empty() => ExitCode::SUCCESS,
        Ok(f) => {
            eprintln!(
                "texfrac-consumer: {} check(s) failed: {}",
                f.len(),
                f.join("; ")
            );
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("texfrac-consumer: {e}");
            ExitCode::FAILURE
        }
    }
}
