//! The rows of scenes at scale: the whole process on 1,000 to 1,000,000 spheres given as
//! `[[object]]` tables (each step's growth, and POV-Ray on the same exported scenes), the
//! same million spheres as one point set (time and bytes a sphere), and with Embree the
//! BVH builds against `rtcCommitScene` (`builds.rs`).

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use crate::limits;
use crate::row::{Row, best_of, timed};

/// `n` random spheres `(x, y, z, r)` (radii 0.05 to 0.25) in a 20 x 4 x 20 box;
/// deterministic (a fixed linear congruential sequence).
fn random_spheres(n: usize) -> Vec<[f64; 4]> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let c = [20.0 * next() - 10.0, 4.0 * next(), 20.0 * next() - 10.0];
            [c[0], c[1], c[2], 0.05 + 0.2 * next()]
        })
        .collect()
}

/// The camera, render size and light of the sphere scenes: the box seen from above at
/// an angle, `size` pixels square.
fn scene_head(size: u32) -> String {
    format!(
        "[camera]\neye = [0.0, 14.0, 22.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 50.0\n\
         [render]\nwidth = {size}\nheight = {size}\n\
         [[light]]\ntype = \"point\"\nposition = [5.0, 20.0, 10.0]\n"
    )
}

/// A scene file of `n` random spheres ([`random_spheres`]), one `[[object]]` each.
pub fn spheres_toml(n: usize, size: u32) -> String {
    let mut text = scene_head(size);
    for [x, y, z, r] in random_spheres(n) {
        let _ = write!(
            text,
            "[[object]]\nshape = \"sphere\"\ncenter = [{x}, {y}, {z}]\nradius = {r}\n"
        );
    }
    text
}

/// `texfrac render` of `toml` at its own size, seconds, best of `runs`.
fn whole_process(texfrac: &Path, toml: &Path, out: &Path, runs: usize) -> f64 {
    best_of(runs, || {
        timed(|| {
            let o = Command::new(texfrac)
                .arg("render")
                .arg(toml)
                .args(["--out", out.to_str().unwrap(), "--quiet"])
                .output()
                .expect("texfrac runs");
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        })
    })
}

/// Sizes of the object rows: each ten times the one before.
const OBJECT_COUNTS: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];
/// At most this growth of the whole process's time from each size to the next (ten
/// times the objects): linear loading with room for the `n log n` of the BVH build.
const MAX_STEP: f64 = 12.0;

/// The whole process on 1,000 to 1,000,000 spheres as `[[object]]` tables at 256 x 256:
/// each step's growth against [`MAX_STEP`], and at 10,000 and 100,000 against POV-Ray on
/// the exported scene.
pub fn object_rows(texfrac: &Path, dir: &Path) -> Vec<Row> {
    let dir = dir.join("scale");
    std::fs::create_dir_all(&dir).expect("target/bench/scale");
    let mut rows = Vec::new();
    let mut times = Vec::new();
    for n in OBJECT_COUNTS {
        let toml = dir.join(format!("spheres-{n}.toml"));
        let text = spheres_toml(n, 256);
        std::fs::write(&toml, &text).expect("writable");
        let ours = whole_process(texfrac, &toml, &dir.join("out.png"), 3);
        eprintln!("bench: {n} spheres as tables: {ours:.3} s");
        if let Some(&(m, before)) = times.last() {
            let what = format!(
                "whole process, {m} to {n} spheres as tables ({before:.3} s to {ours:.3} s)"
            );
            let growth = ours / before;
            rows.push(
                Row::new("scenes at scale", what, ours, before, "s")
                    .target(format!("<= {MAX_STEP} x"), growth <= MAX_STEP)
                    .limits(limits::OBJECT_GROWTH),
            );
        }
        if n == 10_000 || n == 100_000 {
            rows.push(povray_row(&text, n, ours, &dir));
        }
        times.push((n, ours));
        let _ = std::fs::remove_file(&toml);
    }
    rows
}

/// The same million spheres as the largest object row's, as one point set from a binary
/// PLY: the whole process (load, build, render at 256 x 256) against 2 s, and the set's
/// bytes a sphere against 48.
pub fn point_set_rows(texfrac: &Path, dir: &Path) -> Vec<Row> {
    let n = OBJECT_COUNTS[OBJECT_COUNTS.len() - 1];
    let dir = dir.join("scale");
    std::fs::create_dir_all(&dir).expect("target/bench/scale");
    let spheres = random_spheres(n);
    let mut ply = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty double x\n\
         property double y\nproperty double z\nproperty double radius\nend_header\n"
    )
    .into_bytes();
    ply.extend(spheres.iter().flatten().flat_map(|v| v.to_le_bytes()));
    std::fs::write(dir.join("points.ply"), ply).expect("writable");
    let toml = dir.join("point-set.toml");
    let object = "[[object]]\nshape = \"spheres\"\npath = \"points.ply\"\n";
    std::fs::write(&toml, scene_head(256) + object).expect("writable");
    let ours = whole_process(texfrac, &toml, &dir.join("out.png"), 3);
    let (set, _) = texfrac_geometry::SphereSet::new(&spheres).expect("valid spheres");
    let each = set.bytes() as f64 / n as f64;
    eprintln!("bench: {n} spheres as a point set: {ours:.3} s, {each:.1} B a sphere");
    let _ = std::fs::remove_file(dir.join("points.ply"));
    vec![
        Row::new(
            "scenes at scale",
            format!("whole process, {n} spheres as one point set (binary PLY)"),
            ours,
            2.0,
            "s",
        )
        .target("< 2 s", ours < 2.0)
        .limits(limits::POINT_SET),
        Row::new(
            "scenes at scale",
            format!("memory of the {n} spheres of the point set, its BVH included"),
            each,
            48.0,
            "B/sphere",
        )
        .target("<= 48 B", each <= 48.0)
        .limits(limits::POINT_SET),
    ]
}

/// Vertices on a side of the large meshes: 2 x 2236^2 = 10.0 M triangles.
const MESH_SIDE: u32 = 2237;

/// Vertex positions and normals, and triangles.
pub(crate) struct MeshArrays {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// A wavy sheet of `2 (n - 1)^2` triangles, `n - 1` units square, whose vertices are
/// jittered off any grid (so it is a mesh with a BVH, not a height field).
pub(crate) fn wavy_sheet(n: u32) -> MeshArrays {
    let jitter = |i: u32, j: u32| {
        let h = (u64::from(i) << 32 | u64::from(j)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        (h >> 40) as f32 / (1u64 << 24) as f32 - 0.5
    };
    let mut positions = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (i as f32 + 0.3 * jitter(i, j), j as f32 + 0.3 * jitter(j, i));
            positions.push([x, 3.0 * (0.05 * x).sin() * (0.04 * z).cos(), z]);
        }
    }
    let normals = vec![[0.0, 1.0, 0.0]; positions.len()];
    let mut triangles = Vec::with_capacity(2 * ((n - 1) * (n - 1)) as usize);
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let v = j * n + i;
            triangles.push([v, v + n, v + 1]);
            triangles.push([v + 1, v + n, v + n + 1]);
        }
    }
    MeshArrays {
        positions,
        normals,
        triangles,
    }
}

/// The 10 M-triangle mesh written as binary PLY and as OBJ, each loaded as a scene loads
/// a mesh (streamed from the file, then its BVH built): seconds, and the bytes a triangle
/// the loaded mesh holds.
pub fn large_mesh_rows(dir: &Path) -> Vec<Row> {
    use texfrac_meshio::{MeshFormat, read_mesh_from, write_mesh};
    let MeshArrays {
        positions,
        normals,
        triangles,
    } = wavy_sheet(MESH_SIDE);
    let count = triangles.len();
    let mut rows = Vec::new();
    for (format, ext) in [(MeshFormat::Ply, "ply"), (MeshFormat::Obj, "obj")] {
        let path = dir.join(format!("large.{ext}"));
        write_mesh(&path, format, "bench", &positions, &normals, &triangles).expect("writable");
        let size = std::fs::metadata(&path).map_or(0, |m| m.len());
        let mut bytes = 0;
        let secs = best_of(2, || {
            timed(|| {
                let file = std::fs::File::open(&path).expect("just written");
                let mesh = read_mesh_from(file, ext).expect("a valid mesh");
                bytes = mesh.bytes();
            })
        });
        let _ = std::fs::remove_file(&path);
        let each = bytes as f64 / count as f64;
        eprintln!("bench: {count} triangles from {ext}: {secs:.2} s, {each:.1} B a triangle");
        let what = format!(
            "load {count} triangles from {} ({} MB): time, then bytes a triangle",
            ext.to_uppercase(),
            size / 1_000_000
        );
        rows.push(
            Row::new("scenes at scale", what.clone(), secs, f64::NAN, "s")
                .reported("reported")
                .limits(limits::LARGE_MESHES),
        );
        rows.push(
            Row::new("scenes at scale", what, each, f64::NAN, "B/triangle")
                .reported("reported")
                .limits(limits::LARGE_MESHES),
        );
    }
    rows
}

/// POV-Ray's whole process on the export of `text` (`n` spheres) against `ours`.
fn povray_row(text: &str, n: usize, ours: f64, dir: &Path) -> Row {
    let scene = texfrac_scene::parse_scene(text, "spheres.toml").expect("a valid scene");
    let pov = dir.join(format!("spheres-{n}.pov"));
    texfrac_export::to_povray(&scene, "spheres")
        .expect("spheres export")
        .write(&pov)
        .expect("writable");
    let size = (scene.settings.width, scene.settings.height);
    let theirs = best_of(3, || {
        let mut c = texfrac_crossval::povray_command(&pov, &dir.join("pov.png"), size, false);
        timed(|| {
            let o = c.output().expect("povray runs (tools/setup-povray)");
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        })
    });
    let _ = std::fs::remove_file(&pov);
    let what = format!("whole process, {n} spheres as tables vs POV-Ray on the export");
    Row::new("scenes at scale", what, ours, theirs, "s")
        .target("<= 0.5 x POV-Ray", ours / theirs <= 0.5)
        .limits(limits::OBJECTS_VS_POVRAY)
}
