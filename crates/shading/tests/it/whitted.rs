//! The recursive tracer against exact answers: an index-matched transparent sphere is
//! invisible, a perfect mirror shows what it faces, facing mirrors stop at the depth
//! limit, and a shadowed point gets only ambient light.

use super::common;

use glam::DVec3;
use texfrac_geometry::{Hit, Plane, Ray, Shape, Sphere, Transform, Transformed};
use texfrac_shading::{Light, Material, Whitted, World};

struct Objects {
    shapes: Vec<Box<dyn Shape>>,
    materials: Vec<Material>,
    lights: Vec<Light>,
    background: DVec3,
}

impl World for Objects {
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        common::nearest_hit(&self.shapes, ray, t_max)
    }
    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        self.shapes.iter().any(|s| s.occluded(ray, t_max))
    }
    fn material(&self, id: u32) -> &Material {
        &self.materials[id as usize]
    }
    fn lights(&self) -> &[Light] {
        &self.lights
    }
    fn ambient(&self) -> DVec3 {
        DVec3::ONE
    }
    fn background(&self, dir: DVec3) -> DVec3 {
        // Direction-dependent, so a wrong bounce shows.
        self.background + 0.25 * dir.normalize()
    }
}

fn ball(center: DVec3, r: f64) -> Box<dyn Shape> {
    Box::new(Transformed::new(
        Sphere::new(r).unwrap(),
        Transform::translate(center).unwrap(),
    ))
}

fn floor() -> Box<dyn Shape> {
    Box::new(Plane::infinite())
}

const LIGHT: Light = Light::Point {
    position: DVec3::new(2.0, 10.0, 3.0),
    intensity: DVec3::ONE,
};

#[test]
fn index_matched_glass_is_invisible() {
    let red = Material {
        color: DVec3::new(0.9, 0.2, 0.1),
        ..Material::default()
    };
    let with = Objects {
        shapes: vec![floor(), ball(DVec3::new(0.0, 1.5, 0.0), 1.0)],
        materials: vec![red, common::glass(1.0)],
        lights: vec![],
        background: DVec3::splat(0.3),
    };
    let without = Objects {
        shapes: vec![floor()],
        materials: vec![red],
        lights: vec![],
        background: with.background,
    };
    let tracer = Whitted {
        max_depth: 8,
        shadows: false,
        ..Whitted::default()
    };
    for (o, d) in [
        (DVec3::new(0.0, 3.0, 5.0), DVec3::new(0.0, -0.5, -1.0)),
        (DVec3::new(0.3, 4.0, 4.0), DVec3::new(-0.05, -0.8, -1.0)),
        (DVec3::new(0.0, 1.5, 5.0), DVec3::new(0.0, 0.0, -1.0)),
    ] {
        let r = Ray::new(o, d);
        let a = tracer.radiance(&with, &r);
        let b = tracer.radiance(&without, &r);
        assert!((a - b).length() < 1e-9, "through glass {a} vs without {b}");
    }
}

#[test]
fn glass_bends_light_by_snell() {
    // A ray through the centre of a glass ball goes straight through; one off-centre does
    // not, and (ior > 1) is bent toward the axis behind it.
    let world = Objects {
        shapes: vec![ball(DVec3::ZERO, 1.0)],
        materials: vec![common::glass(1.5)],
        lights: vec![],
        background: DVec3::splat(0.5),
    };
    let tracer = Whitted {
        max_depth: 8,
        shadows: false,
        ..Whitted::default()
    };
    let straight = tracer.radiance(&world, &Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z));
    assert!((straight - world.background(DVec3::NEG_Z)).length() < 1e-9);
    let off = tracer.radiance(&world, &Ray::new(DVec3::new(0.0, 0.5, 5.0), DVec3::NEG_Z));
    // Exit direction from the background's colour: background + 0.25 dir.
    let dir = (off - DVec3::splat(0.5)) / 0.25;
    assert!((dir.length() - 1.0).abs() < 1e-9);
    assert!(dir.y < -0.1, "bent toward the axis: {dir}");
    // Snell at entry: sin(i) = 0.5, sin(t) = 1/3; the chord then exits symmetric, total
    // deviation 2 (i - t).
    let (i, t) = (0.5f64.asin(), (0.5f64 / 1.5).asin());
    let deviation = 2.0 * (i - t);
    assert!((dir.angle_between(DVec3::NEG_Z) - deviation).abs() < 1e-9);
}

#[test]
fn a_mirror_shows_the_mirrored_direction() {
    let mirror = common::mirror();
    let world = Objects {
        shapes: vec![floor()],
        materials: vec![mirror],
        lights: vec![],
        background: DVec3::splat(0.4),
    };
    let d = DVec3::new(0.3, -1.0, -0.5);
    let c = Whitted::default().radiance(&world, &Ray::new(DVec3::new(0.0, 2.0, 0.0), d));
    let want = world.background(DVec3::new(d.x, -d.y, d.z));
    assert!((c - want).length() < 1e-12, "{c} vs {want}");
}

#[test]
fn facing_mirrors_stop_at_the_depth_limit() {
    let half = Material {
        ka: 0.0,
        kd: 0.0,
        ks: 0.0,
        reflect: 0.5,
        ..Material::default()
    };
    let top = Box::new(Transformed::new(
        Plane::infinite(),
        Transform::translate(DVec3::Y).unwrap(),
    ));
    let world = Objects {
        shapes: vec![floor(), top],
        materials: vec![half, half],
        lights: vec![],
        background: DVec3::ONE,
    };
    let ray = Ray::new(DVec3::new(0.0, 0.5, 0.0), DVec3::new(0.0, -1.0, 0.0));
    for depth in [0u32, 1, 3, 10] {
        let c = Whitted {
            max_depth: depth,
            shadows: true,
            ..Whitted::default()
        }
        .radiance(&world, &ray);
        // Vertical ray between the mirrors never escapes: each bounce halves, the last
        // one returns no light, so the result is exactly zero at every depth.
        assert_eq!(c, DVec3::ZERO, "depth {depth}");
    }
}

#[test]
fn shadowed_point_gets_only_ambient() {
    let m = Material::default();
    let world = Objects {
        shapes: vec![floor(), ball(DVec3::new(0.2, 5.0, 0.3), 1.0)],
        materials: vec![m, m],
        lights: vec![LIGHT],
        background: DVec3::ZERO,
    };
    // The floor point straight below the ball on the line from the light.
    let light = DVec3::new(2.0, 10.0, 3.0);
    let centre = DVec3::new(0.2, 5.0, 0.3);
    let q = light + (centre - light) * (10.0 / 5.0);
    let eye = q + DVec3::new(0.0, 1.0, 2.0);
    let ray = Ray::new(eye, q - eye);
    let c = Whitted::default().radiance(&world, &ray);
    assert!((c - m.ka * m.color).length() < 1e-12, "{c}");
    let lit = Whitted {
        shadows: false,
        ..Whitted::default()
    }
    .radiance(&world, &ray);
    assert!(lit.x > c.x + 0.3, "without shadows the point is lit: {lit}");
}
