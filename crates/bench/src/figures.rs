//! The rows of the paper's figures and of the renderers: each figure's whole process and
//! engine against POV-Ray, visible priority against ray tracing, the object BVH against
//! the linear scan, render time against pixels, and 2 threads against 1.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use texfrac_export::to_povray;
use texfrac_render::{Control, Renderer, render};
use texfrac_scene::{FIGURES, Scene};

use crate::limits;
use crate::row::{Row, best_of, linear, slope, timed};

pub fn fig_scene(name: &str, size: u32, spp: u32) -> Scene {
    texfrac_crossval::figure_scene(name, size, spp).expect("built-in figures build")
}

/// POV-Ray's whole run and the trace time it reports, seconds (the command line of the
/// cross-validation, antialiased 4 x 4 for more than one sample a pixel).
pub fn povray(pov: &Path, out: &Path, spp: u32) -> (f64, f64) {
    let mut c = texfrac_crossval::povray_command(pov, out, (512, 512), spp > 1);
    let t = Instant::now();
    let o = c.output().expect("povray runs (tools/setup-povray)");
    let whole = t.elapsed().as_secs_f64();
    assert!(
        o.status.success(),
        "povray failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    let trace = err
        .lines()
        .find(|l| l.contains("Trace Time:"))
        .and_then(|l| l.split('(').nth(1))
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or(f64::NAN);
    (whole, trace)
}

/// `texfrac render` of `toml` at 512 x 512 and `spp`, seconds, best of three.
fn whole_process(texfrac: &Path, toml: &Path, out: &Path, spp: u32) -> f64 {
    best_of(3, || {
        timed(|| {
            let o = Command::new(texfrac)
                .arg("render")
                .arg(toml)
                .args(["--out", out.to_str().unwrap()])
                .args(["--width", "512", "--height", "512"])
                .args(["--spp", &spp.to_string()])
                .output()
                .expect("texfrac runs");
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        })
    })
}

/// Every figure at 512 x 512 against POV-Ray: the whole process at 1 and 16 samples a
/// pixel, and at 16 the render in process against POV-Ray's trace time.
pub fn pov_rows(texfrac: &Path, dir: &Path) -> Vec<Row> {
    let mut rows = Vec::new();
    let figures_dir = Path::new("crates/scene/figures");
    for f in FIGURES {
        let toml = figures_dir.join(format!("{}.toml", f.name));
        for spp in [1u32, 16] {
            let scene = fig_scene(f.name, 512, spp);
            let pov = dir.join(format!("{}.pov", f.name));
            to_povray(&scene, f.name)
                .expect("every figure exports")
                .write(&pov)
                .expect("writable");
            let ours = whole_process(texfrac, &toml, &dir.join("out.png"), spp);
            let mut trace = f64::INFINITY;
            let theirs = best_of(3, || {
                let (w, t) = povray(&pov, &dir.join("pov.png"), spp);
                trace = trace.min(t);
                w
            });
            let note = if spp > 1 && scene.settings.renderer == Renderer::Priority {
                " (visible priority: no supersampling)"
            } else {
                ""
            };
            let what = format!("{} at {spp} spp{note}", f.name);
            rows.push(
                Row::new("figure, whole process", what, ours, theirs, "s")
                    .target("<= 0.5 x POV-Ray", ours / theirs <= 0.5)
                    .limits(limits::WHOLE_PROCESS),
            );
            if spp == 16 {
                let engine = best_of(3, || {
                    timed(|| drop(render(&scene, &Control::new()).unwrap()))
                });
                let what = format!("{} at 16 spp: render vs POV-Ray's trace time", f.name);
                rows.push(
                    Row::new("figure, engine", what, engine, trace, "s")
                        .target("<= 0.5 x POV-Ray", engine / trace <= 0.5)
                        .limits(limits::ENGINE),
                );
            }
        }
        eprintln!("bench: {} done", f.name);
    }
    rows
}

/// The visible-priority renderer against the ray tracer on the Bezier figure.
pub fn renderer_row() -> Row {
    let mut s = fig_scene("bezier", 512, 1);
    s.settings.renderer = Renderer::Priority;
    let pri = best_of(3, || timed(|| drop(render(&s, &Control::new()).unwrap())));
    s.settings.renderer = Renderer::Raytrace;
    let ray = best_of(3, || timed(|| drop(render(&s, &Control::new()).unwrap())));
    Row::new(
        "renderers",
        "bezier: visible priority vs ray tracing",
        pri,
        ray,
        "s",
    )
    .target("< 1.0 x ray tracing", pri < ray)
    .limits(limits::RENDERERS)
}

/// A scene of `n` random spheres (see [`crate::scale::spheres_toml`]) at 512 x 512.
fn spheres_scene(n: usize) -> Scene {
    let text = crate::scale::spheres_toml(n, 512);
    texfrac_scene::parse_scene(&text, "spheres.toml").expect("a valid scene")
}

/// The object BVH against the linear scan on 10,000 spheres; panics if their images
/// differ in any bit.
pub fn object_bvh_row() -> Row {
    let scene = spheres_scene(10_000);
    let bvh_control = Control::new();
    let linear_control = Control::new().linear_scan(true);
    let (a, _) = render(&scene, &bvh_control).unwrap();
    let (b, _) = render(&scene, &linear_control).unwrap();
    assert!(
        a == b,
        "the BVH and the linear scan must give the same image"
    );
    let bvh = best_of(3, || timed(|| drop(render(&scene, &bvh_control).unwrap())));
    let linear = timed(|| drop(render(&scene, &linear_control).unwrap()));
    eprintln!("bench: 10,000 spheres done");
    let what = "10,000 spheres, 512x512 at 1 spp: BVH vs linear scan";
    Row::new("objects", what, linear / bvh, 1.0, "x faster")
        .target(">= 20 x", linear / bvh >= 20.0)
        .limits(limits::OBJECTS)
}

/// The quadrics figure's render time against its pixel count, 128^2 to 1024^2.
pub fn scaling_row() -> Row {
    let mut pts = Vec::new();
    for size in [128u32, 256, 512, 1024] {
        let s = fig_scene("quadrics", size, 1);
        // Small images take milliseconds: time enough renders to fill 0.2 s.
        let once = timed(|| drop(render(&s, &Control::new()).unwrap()));
        let k = ((0.2 / once.max(1e-6)).ceil() as usize).clamp(1, 1000);
        let t = best_of(3, || {
            timed(|| {
                for _ in 0..k {
                    drop(render(&s, &Control::new()).unwrap());
                }
            }) / k as f64
        });
        pts.push((f64::from(size * size), t));
    }
    let times: Vec<String> = pts.iter().map(|p| format!("{:.3} s", p.1)).collect();
    let what = format!(
        "quadrics render time against pixels, 128^2 to 1024^2 ({})",
        times.join(", ")
    );
    linear("scaling", what, slope(&pts)).limits(limits::GROWTH)
}

/// 2 threads against 1 on every figure at 512 x 512 and 4 samples a pixel.
pub fn thread_rows() -> Vec<Row> {
    let pool = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let pools = [pool(1), pool(2)];
    let mut rows = Vec::new();
    for f in FIGURES {
        let s = fig_scene(f.name, 512, 4);
        let run = |p: &rayon::ThreadPool| {
            timed(|| p.install(|| drop(render(&s, &Control::new()).unwrap())))
        };
        // One thread and two in turn, best of five each: a slow spell of this shared
        // machine then slows both sides instead of one.
        let (mut one, mut two) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..5 {
            one = one.min(run(&pools[0]));
            two = two.min(run(&pools[1]));
        }
        let what = format!("{} at 4 spp: 1 thread vs 2", f.name);
        rows.push(
            Row::new("threads", what, one / two, 2.0, "x speed-up")
                .ratio(one / two)
                .target(">= 1.8 x", one / two >= 1.8)
                .limits(limits::THREADS),
        );
    }
    rows
}
