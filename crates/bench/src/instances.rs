//! The rows of instances: a forest of 10,000 instances of one 100,352-triangle mesh,
//! rendered by the whole process: its peak memory against the same process on the mesh
//! drawn once (under 1% of what 10,000 copies would add), the memory an instance adds
//! against POV-Ray's on the exported forests (one `#declare`d mesh, an `object { }` a
//! tree), and the time against POV-Ray's.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use crate::limits;
use crate::row::Row;
use crate::scale::wavy_sheet;

/// Vertices on a side of the tree mesh: 2 x 224^2 = 100,352 triangles.
const TREE_SIDE: u32 = 225;
/// Trees on a side of the forest.
const FOREST_SIDE: usize = 100;

/// Wall seconds and peak resident bytes of `command`'s process, which must succeed. The
/// peak is the child's `VmHWM`, read until it exits (its `ru_maxrss` would not do: Linux
/// carries the forking process's resident size into it across `exec`).
fn measured(command: &mut Command) -> (f64, f64) {
    let start = std::time::Instant::now();
    let mut child = command
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the command runs");
    let status = format!("/proc/{}/status", child.id());
    let mut peak = 0.0f64;
    let code = loop {
        if let Some(kib) = std::fs::read_to_string(&status)
            .ok()
            .as_deref()
            .and_then(vm_hwm_kib)
        {
            peak = peak.max(kib * 1024.0);
        }
        if let Some(code) = child.try_wait().expect("the child is ours") {
            break code;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    };
    let secs = start.elapsed().as_secs_f64();
    assert!(code.success(), "{command:?} failed: {code}");
    (secs, peak)
}

/// `VmHWM` of a `/proc/PID/status` text, KiB.
fn vm_hwm_kib(status: &str) -> Option<f64> {
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The scene: a camera over the forest (or over the one tree), the tree mesh scaled to
/// about two units, and `trees` instances of it turned and spaced three units apart.
fn forest_toml(trees: usize) -> String {
    let mut s = String::from(
        "[camera]\neye = [0.0, 60.0, 190.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 50.0\n\
         [render]\nwidth = 256\nheight = 256\n\
         [[light]]\ntype = \"point\"\nposition = [50.0, 200.0, 100.0]\n\
         [[object]]\nshape = \"mesh\"\npath = \"tree.ply\"\nname = \"tree\"\n\
         transform = { scale = [0.01, 0.3, 0.01], translate = [-1.12, 0.0, -1.12] }\n",
    );
    if trees == 0 {
        return s;
    }
    s.push_str("template = true\n");
    let half = 1.5 * (FOREST_SIDE - 1) as f64;
    for k in 0..trees {
        let (i, j) = (k % FOREST_SIDE, k / FOREST_SIDE);
        let (x, z) = (3.0 * i as f64 - half, 3.0 * j as f64 - half);
        let turn = (k * 37 % 360) as f64;
        let _ = write!(
            s,
            "[[instance]]\nobject = \"tree\"\n\
             transform = {{ rotate_deg = [0.0, {turn}, 0.0], translate = [{x}, 0.0, {z}] }}\n"
        );
    }
    s
}

/// The forest's rows (see the module notes).
pub fn rows(texfrac: &Path, dir: &Path) -> Vec<Row> {
    use texfrac_meshio::{MeshFormat, write_mesh};
    let dir = dir.join("forest");
    std::fs::create_dir_all(&dir).expect("target/bench/forest");
    let tree = wavy_sheet(TREE_SIDE);
    let triangles = tree.triangles.len();
    let ply = dir.join("tree.ply");
    write_mesh(
        &ply,
        MeshFormat::Ply,
        "bench",
        &tree.positions,
        &tree.normals,
        &tree.triangles,
    )
    .expect("writable");
    let trees = FOREST_SIDE * FOREST_SIDE;
    let render = |n: usize| {
        let toml = dir.join(format!("forest-{n}.toml"));
        std::fs::write(&toml, forest_toml(n)).expect("writable");
        let mut c = Command::new(texfrac);
        c.arg("render")
            .arg(&toml)
            .arg("--out")
            .arg(dir.join("out.png"))
            .arg("--quiet");
        measured(&mut c)
    };
    let (_, one) = render(0);
    let (ours, forest) = render(trees);
    let povray = |n: usize| {
        let scene = texfrac_scene::load_scene(&dir.join(format!("forest-{n}.toml")))
            .expect("the forest loads");
        let pov = dir.join(format!("forest-{n}.pov"));
        texfrac_export::to_povray(&scene, "forest")
            .expect("the forest exports")
            .write(&pov)
            .expect("writable");
        drop(scene);
        let mut c = texfrac_crossval::povray_command(&pov, &dir.join("pov.png"), (256, 256), false);
        measured(&mut c)
    };
    let mesh_bytes = {
        let scene = texfrac_scene::load_scene(&dir.join("forest-0.toml")).expect("the tree loads");
        match &scene.objects[0].spec {
            texfrac_scene::ShapeSpec::Mesh { mesh, .. } => mesh.bytes() as f64,
            _ => unreachable!("the tree is a mesh"),
        }
    };
    let (_, pov_one) = povray(0);
    let (theirs, pov_forest) = povray(trees);
    let _ = std::fs::remove_dir_all(&dir);
    let mib = |b: f64| b / (1024.0 * 1024.0);
    let each = (forest - one) / trees as f64;
    let pov_each = (pov_forest - pov_one) / trees as f64;
    eprintln!(
        "bench: forest of {trees} x {triangles} triangles: {ours:.2} s, {:.0} MiB (one tree \
         {:.0} MiB, {each:.0} B an instance); POV-Ray {theirs:.2} s, {:.0} MiB (one tree {:.0} \
         MiB, {pov_each:.0} B an instance)",
        mib(forest),
        mib(one),
        mib(pov_forest),
        mib(pov_one)
    );
    let what = format!("forest of {trees} instances of a {triangles}-triangle mesh, 256 x 256");
    // Copies would hold the mesh once a tree: the instances may add a hundredth of that.
    let allowed = one + 0.01 * trees as f64 * mesh_bytes;
    vec![
        Row::new(
            "scenes at scale",
            format!("{what}: peak memory vs the mesh drawn once"),
            mib(forest),
            mib(one),
            "MiB",
        )
        .target("< once + 1% of copies", forest < allowed)
        .limits(limits::FOREST),
        Row::new(
            "scenes at scale",
            format!("{what}: memory an instance adds vs POV-Ray's"),
            each,
            pov_each,
            "B",
        )
        .reported("reported")
        .limits(limits::FOREST),
        Row::new(
            "scenes at scale",
            format!("{what}: whole process vs POV-Ray on the export"),
            ours,
            theirs,
            "s",
        )
        .reported("reported")
        .limits(limits::FOREST),
    ]
}
