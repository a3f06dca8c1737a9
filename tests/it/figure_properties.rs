//! Whole-scene properties of the figures (quadrics, texture, terrain), each checked against
//! an oracle that does not go through the renderer's own intersection code where that matters.

use glam::DVec3;
use texfrac_framebuffer::Framebuffer;
use texfrac_render::{Control, Renderer, SceneWorld, render};
use texfrac_scene::{Scene, ShapeSpec, figure};
use texfrac_shading::{Light, World, reflect};

fn quadrics() -> Scene {
    figure("quadrics").unwrap().scene().unwrap()
}

fn light_position(scene: &Scene) -> DVec3 {
    match scene.lights[0] {
        Light::Point { position, .. } => position,
        Light::Directional { .. } => panic!("the figure uses a point light"),
    }
}

fn object_named(scene: &Scene, name: &str) -> usize {
    scene.objects.iter().position(|o| o.name == name).unwrap()
}

fn render_fb(scene: &Scene) -> Framebuffer {
    let (fb, stats) = render(scene, &Control::new().renderer(Renderer::Raytrace)).unwrap();
    assert_eq!(
        stats.non_finite, 0,
        "NaN or infinity reached the framebuffer"
    );
    fb
}

/// The ambient term `ka Ia Od` of an object: the least any of its pixels can show.
fn ambient_of(scene: &Scene, object: usize) -> DVec3 {
    let m = &scene.materials[scene.objects[object].material].phong;
    m.ka * scene.ambient * m.color
}

/// The sphere's highlight sits where the light's mirror direction points at the eye.
#[test]
fn sphere_highlight_is_where_light_reflects_toward_the_eye() {
    let scene = quadrics();
    let fb = render_fb(&scene);
    let cam = scene.build_camera().unwrap();
    let sphere = object_named(&scene, "sphere") as u32 + 1;
    let (mut best, mut at) = (-1.0f32, (0, 0));
    for y in 0..fb.height() {
        for x in 0..fb.width() {
            let p = fb.get(x, y);
            let lum = p.color.iter().sum::<f32>();
            if p.id == sphere && lum > best {
                (best, at) = (lum, (x, y));
            }
        }
    }
    let ray = cam.primary_ray(at.0, at.1);
    let hit = SceneWorld::new(&scene)
        .shading_hit(&ray, f64::INFINITY)
        .unwrap();
    let l = (light_position(&scene) - hit.p).normalize();
    let v = -ray.dir.normalize();
    let r = reflect(-l, hit.ns);
    let angle = r.angle_between(v).to_degrees();
    // The sphere spans about 110 pixels, so its normal turns about 1 degree a pixel and
    // the mirror direction 2 degrees: the brightest pixel is within 2 degrees of exact.
    assert!(
        angle < 2.0,
        "brightest sphere pixel {at:?} has R.V angle {angle:.2} degrees"
    );
}

/// Point-to-segment distance: the oracle for the sphere's shadow.
fn segment_distance(c: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = ((c - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
    (a + t * ab - c).length()
}

/// Ground pixels whose line to the light passes through the sphere show exactly the
/// ambient term; they lie on the far side of the sphere from the light.
#[test]
fn sphere_shadow_falls_on_the_ground_away_from_the_light() {
    let scene = quadrics();
    let fb = render_fb(&scene);
    let cam = scene.build_camera().unwrap();
    let ground = object_named(&scene, "ground");
    let sphere = object_named(&scene, "sphere");
    let ShapeSpec::Sphere { center, radius, .. } = scene.objects[sphere].spec else {
        panic!()
    };
    let light = light_position(&scene);
    let ambient = ambient_of(&scene, ground).as_vec3();
    let (mut shadowed, mut centroid) = (0usize, DVec3::ZERO);
    for y in 0..fb.height() {
        for x in 0..fb.width() {
            let p = fb.get(x, y);
            if p.id != ground as u32 + 1 {
                continue;
            }
            let ray = cam.primary_ray(x, y);
            let q = ray.at(f64::from(p.depth));
            if segment_distance(center, q, light) < 0.99 * radius {
                shadowed += 1;
                centroid += q;
                for c in 0..3 {
                    let err = (p.color[c] - ambient[c]).abs();
                    assert!(
                        err <= 1e-6,
                        "pixel ({x}, {y}) in the sphere's shadow is lit: {:?}",
                        p.color
                    );
                }
            }
        }
    }
    assert!(shadowed > 1000, "only {shadowed} shadow pixels visible");
    let centroid = centroid / shadowed as f64;
    let foot = DVec3::new(center.x, 0.0, center.z);
    let to_light = DVec3::new(light.x, 0.0, light.z) - foot;
    assert!(
        (centroid - foot).dot(to_light) < 0.0,
        "shadow centroid {centroid} is on the light's side"
    );
}

/// No shadow acne: every object is convex, so a shadow ray leaving a surface toward a light
/// on its outward side can never hit that same object. Also no pixel is darker than its
/// ambient term (no black speckles).
#[test]
fn no_acne_and_no_speckles() {
    let scene = quadrics();
    let fb = render_fb(&scene);
    let cam = scene.build_camera().unwrap();
    let world = SceneWorld::new(&scene);
    let light = light_position(&scene);
    let (mut tested, mut self_hits) = (0u64, 0u64);
    for y in 0..fb.height() {
        for x in 0..fb.width() {
            let p = fb.get(x, y);
            if p.id == 0 {
                continue;
            }
            let floor = ambient_of(&scene, p.id as usize - 1).as_vec3();
            for c in 0..3 {
                assert!(
                    p.color[c] >= floor[c] - 1e-6,
                    "pixel ({x}, {y}) darker than ambient"
                );
            }
            let hit = world
                .shading_hit(&cam.primary_ray(x, y), f64::INFINITY)
                .unwrap();
            if hit.ng.dot(light - hit.p) > 0.0 {
                tested += 1;
                let shadow = hit.spawn_ray_to(light);
                if world
                    .intersect(&shadow, 1.0)
                    .is_some_and(|h| h.object_id == hit.object_id)
                {
                    self_hits += 1;
                }
            }
        }
    }
    assert!(tested > 100_000, "{tested}");
    assert_eq!(
        self_hits, 0,
        "{self_hits} of {tested} shadow rays re-hit their own surface"
    );
}

/// `f`'s result, run in a pool of `threads` threads.
fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// The same scene and seed give bit-identical images on one thread and on two.
#[test]
fn render_is_deterministic_across_thread_counts() {
    let mut scene = quadrics();
    scene
        .override_settings(Some(96), Some(80), Some(4))
        .unwrap();
    let run = |scene: &Scene, threads| on_threads(threads, || render_fb(scene));
    let (a, b, c) = (run(&scene, 1), run(&scene, 2), run(&scene, 2));
    assert!(
        a == b && b == c,
        "renders differ between runs or thread counts"
    );
    // And the seed matters: another seed moves the jitter.
    scene.settings.seed = 1;
    assert!(
        run(&scene, 2) != a,
        "a different seed gave the same jittered image"
    );
}

/// The visible-priority renderer too gives the same bits on one, two and three threads,
/// however its jobs were shared out, on both its figures.
#[test]
fn priority_render_is_deterministic_across_thread_counts() {
    for name in ["bezier", "terrain"] {
        let mut scene = figure(name).unwrap().scene().unwrap();
        scene
            .override_settings(Some(96), Some(80), Some(1))
            .unwrap();
        let control = Control::new().renderer(Renderer::Priority);
        let run = |threads| on_threads(threads, || render(&scene, &control).unwrap().0);
        let one = run(1);
        for threads in [2, 3, 2] {
            assert!(
                run(threads) == one,
                "{name}: the render on {threads} threads differs from one thread's"
            );
        }
    }
}

/// Supersampling converges to the pixel average: 16 spp and 64 spp agree closely, and
/// both smooth the silhouettes that 1 spp leaves hard.
#[test]
fn supersampling_converges() {
    let mut scene = quadrics();
    let mean_abs = |a: &Framebuffer, b: &Framebuffer| {
        let s: f64 = a
            .pixels()
            .iter()
            .zip(b.pixels())
            .map(|(p, q)| {
                (0..3)
                    .map(|c| f64::from((p.color[c] - q.color[c]).abs()))
                    .sum::<f64>()
            })
            .sum();
        s / (3 * a.pixels().len()) as f64
    };
    let mut at = |spp| {
        scene
            .override_settings(Some(64), Some(64), Some(spp))
            .unwrap();
        render_fb(&scene)
    };
    let (one, sixteen, many) = (at(1), at(16), at(64));
    let coarse = mean_abs(&one, &many);
    let fine = mean_abs(&sixteen, &many);
    assert!(
        fine < 0.5 * coarse,
        "16 spp error {fine} vs 1 spp error {coarse}"
    );
}

/// The texture-cylinder figure's grid lies where the paper's map puts it, judged from
/// world geometry alone: a cylinder pixel is red exactly when its hit point's angle
/// `atan2(x, z)` is within half a line width of one of the 9 column lines
/// (-90 + 22.5 k degrees) or its height within half a line width of one of the 6 row lines
/// (2.4 k / 5). Pixels whose footprint straddles a line edge (within 0.6 pixel of it, in
/// texture terms) may go either way and are not counted.
#[test]
fn texture_grid_lines_lie_where_the_paper_map_puts_them() {
    use std::f64::consts::PI;
    let scene = figure("texture-cylinder").unwrap().scene().unwrap();
    let fb = render_fb(&scene);
    let cam = scene.build_camera().unwrap();
    let world = SceneWorld::new(&scene);
    let cyl = object_named(&scene, "cylinder");
    let (cells_x, cells_y, lw, h_max) = (8.0, 5.0, 0.16, 2.4);
    let (mut agree, mut disagree, mut skipped) = (0u32, 0u32, 0u32);
    for y in 0..fb.height() {
        for x in 0..fb.width() {
            let p = fb.get(x, y);
            if p.id != cyl as u32 + 1 {
                continue;
            }
            let ray = cam.primary_ray(x, y);
            let hit = world.shading_hit(&ray, f64::INFINITY).unwrap();
            // Texture coordinates from the hit point by the paper's formulas, mirrored
            // into our world: x_i = (theta + pi/2) / pi, y_i = (h_max - h) / h_max.
            let theta = hit.p.x.atan2(hit.p.z);
            let (xi, yi) = ((theta + 0.5 * PI) / PI, (h_max - hit.p.y) / h_max);
            // Distance, in cells, from the nearest line; and a pixel's size in cells.
            let dist = |t: f64, n: f64| ((t * n) - (t * n).round()).abs();
            let (dx, dy) = (dist(xi, cells_x), dist(yi, cells_y));
            let next = world.shading_hit(&cam.primary_ray(x + 1, y), f64::INFINITY);
            let below = world.shading_hit(&cam.primary_ray(x, y + 1), f64::INFINITY);
            let (Some(nx), Some(ny)) = (next, below) else {
                continue;
            };
            let px = (nx.p.x.atan2(nx.p.z) - theta).abs() / PI * cells_x;
            let py = (ny.p.y - hit.p.y).abs() / h_max * cells_y;
            let foot = 0.6 * px.max(py) + 1e-9;
            let near_edge = (dx - 0.5 * lw).abs() < foot || (dy - 0.5 * lw).abs() < foot;
            if near_edge {
                skipped += 1;
                continue;
            }
            let on_line = dx < 0.5 * lw || dy < 0.5 * lw;
            let red = p.color[0] > 1.5 * p.color[1];
            if on_line == red {
                agree += 1
            } else {
                disagree += 1
            }
        }
    }
    assert!(agree > 20_000, "{agree} pixels checked ({skipped} skipped)");
    assert_eq!(
        disagree, 0,
        "{disagree} pixels disagree with the map ({agree} agree)"
    );
}

/// The terrain figure shows a coastline: the flooded sea (flat at sea level, so its
/// shading normal is exactly +y) covers a good part of the terrain, the land the rest, the
/// two meet along a long shore, and the sea is drawn in the ramp's blue. The oracle for
/// "sea" is the terrain's own heights: the fraction of flooded vertices bounds the
/// fraction of sea pixels loosely (perspective weights near ground more).
#[test]
fn terrain_figure_has_sea_land_and_a_coastline() {
    let scene = figure("terrain-raytrace").unwrap().scene().unwrap();
    let ShapeSpec::Terrain {
        mesh, sea_level, ..
    } = &scene.objects[0].spec
    else {
        panic!("the terrain figure's first object is the terrain")
    };
    let sea = sea_level.unwrap();
    let flooded = mesh.positions().iter().filter(|p| p.y == sea).count() as f64
        / mesh.positions().len() as f64;
    let fb = render_fb(&scene);
    let (w, h) = (fb.width(), fb.height());
    let is_sea = |x: u32, y: u32| {
        let p = fb.get(x, y);
        p.id == 1 && p.normal == [0.0, 1.0, 0.0]
    };
    let (mut sea_px, mut land_px, mut shore) = (0u32, 0u32, 0u32);
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let p = fb.get(x, y);
            if p.id != 1 {
                continue;
            }
            if is_sea(x, y) {
                sea_px += 1;
                assert!(
                    p.color[2] > p.color[0] && p.color[2] > p.color[1],
                    "sea not blue at ({x}, {y})"
                );
                if [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)]
                    .iter()
                    .any(|&(dx, dy)| {
                        let (nx, ny) = ((x as i32 + dx) as u32, (y as i32 + dy) as u32);
                        fb.get(nx, ny).id == 1 && !is_sea(nx, ny)
                    })
                {
                    shore += 1;
                }
            } else {
                land_px += 1;
            }
        }
    }
    let frac = f64::from(sea_px) / f64::from(sea_px + land_px);
    println!("flooded vertices {flooded:.3}, sea pixels {frac:.3}, shore pixels {shore}");
    assert!(flooded > 0.2 && flooded < 0.6, "flooded fraction {flooded}");
    assert!(
        (frac - flooded).abs() < 0.2,
        "sea pixels {frac} vs flooded vertices {flooded}"
    );
    assert!(shore > 300, "coastline too short: {shore} pixels");
}
