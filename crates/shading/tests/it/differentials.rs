//! Ray differentials through mirrors and glass against finite differences: the footprint
//! the tracer hands on to a mirrored or refracted ray equals how far the neighbouring
//! ray, traced for real, lands from the ray itself.

use std::sync::Mutex;

use super::common;

use glam::DVec3;
use texfrac_geometry::{
    Hit, HitDifferentials, Plane, Ray, RayDifferential, Shape, Sphere, Transform, Transformed,
};
use texfrac_shading::{Light, Material, Whitted, World};

/// A curved object (mirror or glass) under a ceiling that records where rays meet it.
struct Scene {
    shapes: Vec<Box<dyn Shape>>,
    materials: Vec<Material>,
    /// The ceiling hits shaded so far: point and footprint.
    ceiling: Mutex<Vec<(DVec3, Option<HitDifferentials>)>>,
}

const CEILING: u32 = 1;

impl World for Scene {
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        common::nearest_hit(&self.shapes, ray, t_max)
    }
    fn bump(&self, hit: &mut Hit) {
        if hit.object_id == CEILING {
            self.ceiling
                .lock()
                .unwrap()
                .push((hit.p, hit.differentials));
        }
    }
    fn normal_derivatives(&self, hit: &Hit) -> (DVec3, DVec3) {
        self.shapes[hit.object_id as usize].normal_derivatives(hit.part, hit.uv)
    }
    fn occluded(&self, _ray: &Ray, _t_max: f64) -> bool {
        false
    }
    fn material(&self, id: u32) -> &Material {
        &self.materials[id as usize]
    }
    fn lights(&self) -> &[Light] {
        &[]
    }
    fn ambient(&self) -> DVec3 {
        DVec3::ONE
    }
    fn background(&self, _dir: DVec3) -> DVec3 {
        DVec3::ZERO
    }
}

fn scene(object: Material, radius: f64) -> Scene {
    let ball = Transformed::new(
        Sphere::new(radius).unwrap(),
        Transform::translate(DVec3::new(0.0, -radius, 0.0)).unwrap(),
    );
    // The ceiling: a plane facing down at y = 3 (a plane is y = 0 facing +y; turn it over).
    let ceiling = Transformed::new(
        Plane::infinite(),
        Transform::frame_y_to(DVec3::new(0.0, 3.0, 0.0), DVec3::NEG_Y).unwrap(),
    );
    Scene {
        shapes: vec![Box::new(ball), Box::new(ceiling)],
        materials: vec![object, Material::default()],
        ceiling: Mutex::new(Vec::new()),
    }
}

/// Where `ray` (with `diff`) meets the ceiling with its footprint, and where the rays
/// `eps` of a pixel step away along x and along y meet it.
fn landings(
    world: &Scene,
    ray: Ray,
    diff: RayDifferential,
    eps: f64,
) -> (HitDifferentials, DVec3, DVec3, DVec3) {
    let tracer = Whitted {
        max_depth: 4,
        shadows: false,
        ..Whitted::default()
    };
    tracer.radiance_with(world, &ray, &diff);
    let (p, f) = world
        .ceiling
        .lock()
        .unwrap()
        .pop()
        .expect("the ray reaches the ceiling");
    let moved = |o: DVec3, d: DVec3| {
        tracer.radiance(world, &Ray::new(ray.origin + eps * o, ray.dir + eps * d));
        world
            .ceiling
            .lock()
            .unwrap()
            .pop()
            .expect("so does its neighbour")
            .0
    };
    let px = moved(diff.origin_dx, diff.dir_dx);
    let py = moved(diff.origin_dy, diff.dir_dy);
    (f.expect("a footprint"), p, px, py)
}

fn check(world: &Scene, ray: Ray, what: &str) {
    let diff = RayDifferential {
        origin_dx: DVec3::new(0.002, 0.0, 0.0),
        dir_dx: DVec3::new(0.003, 0.0, 0.0),
        origin_dy: DVec3::ZERO,
        dir_dy: DVec3::new(0.0, 0.0, 0.004),
    };
    let eps = 1e-5;
    let (f, p, px, py) = landings(world, ray, diff, eps);
    let (fx, fy) = ((px - p) / eps, (py - p) / eps);
    for (analytic, numeric, axis) in [(f.dpdx, fx, "x"), (f.dpdy, fy, "y")] {
        let err = (analytic - numeric).length();
        assert!(
            err <= 2e-3 * numeric.length(),
            "{what}, along {axis}: differential {analytic} vs neighbour {numeric}"
        );
    }
}

#[test]
fn a_convex_mirror_spreads_the_footprint_as_the_neighbouring_rays_do() {
    let world = scene(common::mirror(), 1.0);
    for (o, d) in [
        (DVec3::new(0.0, 2.0, 0.0), DVec3::new(0.05, -1.0, 0.02)),
        (DVec3::new(0.4, 2.0, 0.3), DVec3::new(0.0, -1.0, 0.0)),
    ] {
        check(&world, Ray::new(o, d.normalize()), "mirror");
    }
    // A flat mirror: the footprint grows with the unfolded path only. Straight down from
    // height 2 onto the sphere's top (flat to first order, but the sphere turns); the
    // curvature must show: at least 2x wider than an unfolded flat-mirror path of 2 + 3.
    let (f, _, _, _) = landings(
        &world,
        Ray::new(DVec3::new(0.0, 2.0, 0.0), DVec3::NEG_Y),
        RayDifferential {
            dir_dx: DVec3::new(0.001, 0.0, 0.0),
            ..Default::default()
        },
        1e-5,
    );
    assert!(
        f.dpdx.length() > 2.0 * 0.005,
        "a convex mirror magnifies: {}",
        f.dpdx
    );
}

#[test]
fn glass_bends_the_footprint_as_the_neighbouring_rays_do() {
    let world = scene(common::glass(1.5), 1.0);
    // Up through the ball from below, off its axis, to the ceiling.
    for (o, d) in [
        (DVec3::new(0.1, -4.0, 0.0), DVec3::new(0.0, 1.0, 0.05)),
        (DVec3::new(-0.3, -4.0, 0.2), DVec3::new(0.02, 1.0, 0.0)),
    ] {
        check(&world, Ray::new(o, d.normalize()), "glass");
    }
}
