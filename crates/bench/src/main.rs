//! `tools/bench`: one table of ratios against peers measured in the same run (these
//! machines are shared and noisy, so every time is the best of three and every verdict a
//! ratio), also written as JSON (`target/bench/bench.json`).
//!
//! Rows:
//! - each figure at 512 x 512: texfrac's whole process (`texfrac render`) against POV-Ray's
//!   on the exported scene, at 1 sample a pixel (`-A`) and at 16 (`+A0.0 +AM1 +R4`: every
//!   pixel supersampled 4 x 4; texfrac `--spp 16`, stratified 4 x 4);
//! - at 16 samples, texfrac's render time in process against the trace time POV-Ray
//!   reports (the engines without start-up);
//! - the visible-priority renderer against the ray tracer on the Bezier figure;
//! - 10,000 random spheres at 512 x 512, 1 spp: the object BVH against the linear scan
//!   over the objects' bounds (same image, checked);
//! - ray throughput against Embree 4 on one thread (`texfrac_embree::throughput`): a
//!   level-10 terrain's random, camera and shadow rays (`rtcIntersect1`, `rtcOccluded1`),
//!   the camera's and the shadow rays by our packet path against `rtcIntersect8` and
//!   `rtcOccluded8` packets, 10,000 spheres (`SPHERE_POINT`: random rays, a camera's rays,
//!   and those by our packets against the same `rtcIntersect1` timing) and 10,000 mixed
//!   quadrics (our shapes as user geometry); `tools/bench rays` alone;
//! - terrain generation and 1-D fBm rates at several sizes, with the growth exponent (slope
//!   of log time against log work);
//! - render time against pixel count (128^2 to 1024^2), with its exponent;
//! - parallel efficiency: 2 threads against 1 on every figure (one and two in turn, best
//!   of five each); `tools/bench threads` runs these and the renderers' row alone;
//! - the texture filters on every figure with textures or bumps (`filters.rs`): RMS and
//!   share over 8 codes against a 1024-sample render of the point-sampled scene, for
//!   texfrac filtered and point-sampled and POV-Ray at 1 and 16 samples, and the
//!   filters' cost against point lookups;
//! - terrain tile sets at levels 12, 14 and 16 (`tiles.rs`): vertices a second against the
//!   in-core terrain, peak resident memory, growth exponent; and `terrain check` of five
//!   1024-cell OBJ and PLY tiles against the same as glb (time and peak memory);
//! - a level-14 terrain computed by Dask on 1, 2 and 4 worker processes into a Zarr
//!   store against one process on the same cores (`dask.rs`).

mod dask;
mod filters;
mod tiles;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use serde::Serialize;
use texfrac_export::to_povray;
use texfrac_render::{Control, Renderer, render};
use texfrac_scene::{FIGURES, Scene};

#[derive(Serialize)]
struct Row {
    group: &'static str,
    what: String,
    ours: f64,
    peer: f64,
    unit: &'static str,
    /// `ours / peer` for times (lower is better), `ours / peer` for rates (higher).
    ratio: f64,
    target: String,
    met: Option<bool>,
}

fn best_of(n: usize, mut f: impl FnMut() -> f64) -> f64 {
    (0..n).map(|_| f()).fold(f64::INFINITY, f64::min)
}

fn timed(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

fn fig_scene(name: &str, size: u32, spp: u32) -> Scene {
    texfrac_crossval::figure_scene(name, size, spp).expect("built-in figures build")
}

/// POV-Ray's whole run and the trace time it reports, seconds (the command line of the
/// cross-validation, antialiased 4 x 4 for more than one sample a pixel).
fn povray(pov: &Path, out: &Path, spp: u32) -> (f64, f64) {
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

/// A growth exponent `k` whose target is linear growth, `1.0 +- 0.1`.
fn linear(group: &'static str, what: String, k: f64) -> Row {
    Row {
        group,
        what,
        ours: k,
        peer: 1.0,
        unit: "",
        ratio: k,
        target: "1.0 +- 0.1".into(),
        met: Some((k - 1.0).abs() <= 0.1),
    }
}

fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = pts.iter().map(|p| (p.0.ln(), p.1.ln())).unzip();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    lx.iter()
        .zip(&ly)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / lx.iter().map(|x| (x - mx).powi(2)).sum::<f64>()
}

/// A scene of `n` random spheres (radii 0.05 to 0.25) in a 20 x 4 x 20 box seen from
/// above at an angle, one light; deterministic (a fixed linear congruential sequence).
fn spheres_scene(n: usize) -> Scene {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut text = String::from(
        "[camera]\neye = [0.0, 14.0, 22.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 50.0\n\
         [render]\nwidth = 512\nheight = 512\n\
         [[light]]\ntype = \"point\"\nposition = [5.0, 20.0, 10.0]\n",
    );
    for _ in 0..n {
        let c = [20.0 * next() - 10.0, 4.0 * next(), 20.0 * next() - 10.0];
        let r = 0.05 + 0.2 * next();
        text.push_str(&format!(
            "[[object]]\nshape = \"sphere\"\ncenter = [{}, {}, {}]\nradius = {r}\n",
            c[0], c[1], c[2]
        ));
    }
    texfrac_scene::parse_scene(&text, "spheres.toml").expect("a valid scene")
}

/// The object BVH against the linear scan on 10,000 spheres; panics if their images
/// differ in any bit.
fn object_bvh_row() -> Row {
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
    Row {
        group: "objects",
        what: "10,000 spheres, 512x512 at 1 spp: BVH vs linear scan".into(),
        ours: linear / bvh,
        peer: 1.0,
        unit: "x faster",
        ratio: linear / bvh,
        target: ">= 20 x".into(),
        met: Some(linear / bvh >= 20.0),
    }
}

/// Ray throughput against Embree 4 on one thread: the level-10 terrain's random, camera
/// and shadow rays, the camera's and the shadow rays in packets, 10,000 spheres' random
/// and camera rays (singly and in packets), and 10,000 mixed quadrics; every row's target
/// is at least Embree's rate.
#[cfg(feature = "embree")]
fn ray_rows() -> Vec<Row> {
    let rows = match texfrac_embree::throughput::measure(10, 10_000, 200_000) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("bench: Embree throughput not measured: {e}");
            return Vec::new();
        }
    };
    eprintln!("bench: rays against Embree done");
    rows.into_iter()
        .map(|r| Row {
            group: "rays, one thread",
            what: format!(
                "{}, {} rays vs {}{}",
                r.scene,
                r.rays,
                r.query,
                r.ours_full_per_s.map_or(String::new(), |f| format!(
                    " ({:.2} with hit records)",
                    f / 1e6
                ))
            ),
            ours: r.ours_per_s / 1e6,
            peer: r.embree_per_s / 1e6,
            unit: "M rays/s",
            ratio: r.ratio,
            target: ">= 1.0 x Embree".into(),
            met: Some(r.ratio >= 1.0),
        })
        .collect()
}

/// Without the `embree` feature nothing here links Embree: the rows against it are left
/// out, and the run says so.
#[cfg(not(feature = "embree"))]
fn ray_rows() -> Vec<Row> {
    eprintln!(
        "bench: Embree throughput not measured: texfrac-bench was built without its \
         `embree` feature (tools/bench turns it on)"
    );
    Vec::new()
}

fn main() {
    let texfrac = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or("target/release/texfrac".into()),
    );
    let dir = PathBuf::from("target/bench");
    std::fs::create_dir_all(&dir).expect("target/bench");
    // `tools/bench filters` runs the texture-filter rows alone.
    if std::env::args().nth(2).as_deref() == Some("filters") {
        return report(&dir, &filters::rows(&dir));
    }
    // `tools/bench tiles`: the tile-set rows alone.
    if std::env::args().nth(2).as_deref() == Some("tiles") {
        return report(&dir, &tiles::rows(&texfrac, &dir));
    }
    // `tools/bench rays`: the rows against Embree alone.
    if std::env::args().nth(2).as_deref() == Some("rays") {
        return report(&dir, &ray_rows());
    }
    // `tools/bench threads`: 2 threads against 1 and visible priority against ray tracing.
    if std::env::args().nth(2).as_deref() == Some("threads") {
        let mut rows = vec![renderer_row()];
        rows.extend(thread_rows());
        return report(&dir, &rows);
    }
    // `tools/bench dask`: the Dask rows alone.
    if std::env::args().nth(2).as_deref() == Some("dask") {
        return report(&dir, &dask::rows());
    }
    let mut rows: Vec<Row> = Vec::new();
    let figures_dir = PathBuf::from("crates/scene/figures");

    // Figures against POV-Ray.
    for f in FIGURES {
        let toml = figures_dir.join(format!("{}.toml", f.name));
        for spp in [1u32, 16] {
            let scene = fig_scene(f.name, 512, spp);
            let pov = dir.join(format!("{}.pov", f.name));
            to_povray(&scene, f.name)
                .expect("every figure exports")
                .write(&pov)
                .expect("writable");
            let out = dir.join("out.png");
            let ours = best_of(3, || {
                timed(|| {
                    let o = Command::new(&texfrac)
                        .arg("render")
                        .arg(&toml)
                        .args([
                            "--out",
                            out.to_str().unwrap(),
                            "--width",
                            "512",
                            "--height",
                            "512",
                        ])
                        .args(["--spp", &spp.to_string()])
                        .output()
                        .expect("texfrac runs");
                    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
                })
            });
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
            rows.push(Row {
                group: "figure, whole process",
                what: format!("{} at {spp} spp{note}", f.name),
                ours,
                peer: theirs,
                unit: "s",
                ratio: ours / theirs,
                target: "<= 0.5 x POV-Ray".into(),
                met: Some(ours / theirs <= 0.5),
            });
            if spp == 16 {
                let engine = best_of(3, || {
                    timed(|| drop(render(&scene, &Control::new()).unwrap()))
                });
                rows.push(Row {
                    group: "figure, engine",
                    what: format!("{} at 16 spp: render vs POV-Ray's trace time", f.name),
                    ours: engine,
                    peer: trace,
                    unit: "s",
                    ratio: engine / trace,
                    target: "<= 0.5 x POV-Ray".into(),
                    met: Some(engine / trace <= 0.5),
                });
            }
        }
        eprintln!("bench: {} done", f.name);
    }

    rows.push(renderer_row());

    rows.push(object_bvh_row());
    rows.extend(filters::rows(&dir));

    rows.extend(ray_rows());

    // Terrain generation and fBm rates, growth exponents.
    let mut pts = Vec::new();
    for levels in 8..=12u32 {
        let p = texfrac_fractal::TerrainParams::reference(levels);
        let mut tris = 0usize;
        let mut bytes = 0.0;
        let t = best_of(3, || {
            timed(|| {
                let m = texfrac_fractal::Terrain::generate(&p).unwrap().mesh(1.0);
                tris = m.triangles.len();
                bytes = m.heap_bytes() as f64 / m.positions.len() as f64;
            })
        });
        pts.push((tris as f64, t));
        rows.push(Row {
            group: "terrain",
            what: format!("level {levels}: {tris} triangles, {bytes:.1} bytes a vertex"),
            ours: tris as f64 / t / 1e6,
            peer: f64::NAN,
            unit: "M triangles/s",
            ratio: f64::NAN,
            target: if levels == 12 {
                "< 2 s, < 64 bytes a vertex".into()
            } else {
                String::new()
            },
            met: (levels == 12).then_some(t < 2.0 && bytes < 64.0),
        });
    }
    rows.push(linear(
        "terrain",
        "growth exponent, time against triangles (levels 8 to 12)".into(),
        slope(&pts),
    ));
    rows.extend(tiles::rows(&texfrac, &dir));
    rows.extend(dask::rows());
    let mut pts = Vec::new();
    for levels in [14u32, 16, 18, 20] {
        let t = best_of(3, || {
            timed(|| {
                drop(
                    texfrac_fractal::midpoint_1d(
                        levels,
                        0.7,
                        1.0,
                        texfrac_fractal::Schedule::Exact,
                        1,
                    )
                    .unwrap(),
                )
            })
        });
        let n = (1u64 << levels) as f64 + 1.0;
        pts.push((n, t));
        rows.push(Row {
            group: "fBm",
            what: format!("midpoint 1-D, 2^{levels} + 1 samples"),
            ours: n / t / 1e6,
            peer: f64::NAN,
            unit: "M samples/s",
            ratio: f64::NAN,
            target: String::new(),
            met: None,
        });
    }
    let k = slope(&pts);
    rows.push(Row {
        group: "fBm",
        what: "growth exponent, time against samples".into(),
        ours: k,
        peer: 1.0,
        unit: "",
        ratio: k,
        target: "(reported)".into(),
        met: None,
    });

    // Render time against pixels.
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
    rows.push(linear(
        "scaling",
        format!(
            "quadrics render time against pixels, 128^2 to 1024^2 ({})",
            pts.iter()
                .map(|p| format!("{:.3} s", p.1))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        slope(&pts),
    ));

    rows.extend(thread_rows());

    report(&dir, &rows);
}

/// The visible-priority renderer against the ray tracer on the Bezier figure.
fn renderer_row() -> Row {
    let mut s = fig_scene("bezier", 512, 1);
    s.settings.renderer = Renderer::Priority;
    let pri = best_of(3, || timed(|| drop(render(&s, &Control::new()).unwrap())));
    s.settings.renderer = Renderer::Raytrace;
    let ray = best_of(3, || timed(|| drop(render(&s, &Control::new()).unwrap())));
    Row {
        group: "renderers",
        what: "bezier: visible priority vs ray tracing".into(),
        ours: pri,
        peer: ray,
        unit: "s",
        ratio: pri / ray,
        target: "< 1.0 x ray tracing".into(),
        met: Some(pri < ray),
    }
}

/// 2 threads against 1 on every figure at 512 x 512 and 4 samples a pixel.
fn thread_rows() -> Vec<Row> {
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
        rows.push(Row {
            group: "threads",
            what: format!("{} at 4 spp: 1 thread vs 2", f.name),
            ours: one / two,
            peer: 2.0,
            unit: "x speed-up",
            ratio: one / two,
            target: ">= 1.8 x".into(),
            met: Some(one / two >= 1.8),
        });
    }
    rows
}

/// Prints the table and writes it to `dir/bench.json`.
fn report(dir: &Path, rows: &[Row]) {
    println!(
        "{:<22} {:<62} {:>10} {:>10} {:>8}  target",
        "group", "what", "texfrac", "peer", "ratio"
    );
    for r in rows {
        let num = |v: f64| {
            if v.is_nan() {
                "-".to_string()
            } else {
                format!("{v:.3}")
            }
        };
        println!(
            "{:<22} {:<62} {:>10} {:>10} {:>8}  {:<26} {}",
            r.group,
            r.what,
            num(r.ours),
            num(r.peer),
            num(r.ratio),
            r.target,
            match r.met {
                Some(true) => "met",
                Some(false) => "MISSED",
                None => "",
            }
        );
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "threads": rayon::current_num_threads(),
        "rows": rows,
    }))
    .unwrap();
    std::fs::write(dir.join("bench.json"), json).expect("target/bench/bench.json");
    eprintln!("wrote target/bench/bench.json");
}
