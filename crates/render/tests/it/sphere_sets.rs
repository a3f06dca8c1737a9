//! A set of spheres from a point file renders as the same spheres given one `sphere`
//! object each: every pixel's colour, depth, normal and `(u, v)` the same bits (the ids
//! differ: one object against many), from PLY, CSV and `.npy`, plain and textured.

use texfrac_framebuffer::Framebuffer;
use texfrac_render::{Control, render};
use texfrac_scene::load_scene;

const HEAD: &str = "[camera]\neye = [0.0, 5.0, 9.0]\nlook_at = [0.0, 0.5, 0.0]\nfov_deg = 45.0\n\
     [render]\nwidth = 96\nheight = 80\n\
     [[light]]\ntype = \"point\"\nposition = [4.0, 8.0, 6.0]\n\
     [material.m]\ncolor = [0.8, 0.2, 0.2]\n";

const CHECKER: &str = "[material.m.texture]\ntype = \"checker\"\ncells = [8.0, 4.0]\n\
     colors = [[0.9, 0.9, 0.9], [0.1, 0.1, 0.1]]\n";

/// Crowded spheres (radii 0.05 to 0.35 in a 6 x 2 x 6 box), deterministic.
fn points(n: usize) -> Vec<[f64; 4]> {
    let mut state = 0x853c_49e6_748f_ea9bu64;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            [
                6.0 * next() - 3.0,
                2.0 * next(),
                6.0 * next() - 3.0,
                0.05 + 0.3 * next(),
            ]
        })
        .collect()
}

fn tables(points: &[[f64; 4]]) -> String {
    let one = |p: &[f64; 4]| {
        format!(
            "[[object]]\nshape = \"sphere\"\ncenter = [{:?}, {:?}, {:?}]\nradius = {:?}\nmaterial = \"m\"\n",
            p[0], p[1], p[2], p[3]
        )
    };
    points.iter().map(one).collect()
}

/// The files of `points` in each format the set reads, written into `dir`.
fn write_point_files(dir: &std::path::Path, points: &[[f64; 4]]) -> [&'static str; 3] {
    let csv: String = points
        .iter()
        .map(|p| format!("{:?},{:?},{:?},{:?}\n", p[0], p[1], p[2], p[3]))
        .collect();
    std::fs::write(dir.join("p.csv"), format!("x,y,z,radius\n{csv}")).unwrap();
    let header = format!(
        "ply\nformat binary_big_endian 1.0\nelement vertex {}\nproperty double radius\n\
         property double x\nproperty double y\nproperty double z\nend_header\n",
        points.len()
    );
    let mut ply = header.into_bytes();
    let mut npy_data = Vec::new();
    for p in points {
        for v in [p[3], p[0], p[1], p[2]] {
            ply.extend(v.to_be_bytes());
        }
        for v in p {
            npy_data.extend(v.to_le_bytes());
        }
    }
    std::fs::write(dir.join("p.ply"), ply).unwrap();
    let dict = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, 4), }}",
        points.len()
    );
    let dict = format!("{dict:<117}\n");
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    npy.extend((dict.len() as u16).to_le_bytes());
    npy.extend(dict.as_bytes());
    npy.extend(npy_data);
    std::fs::write(dir.join("p.npy"), npy).unwrap();
    ["p.csv", "p.ply", "p.npy"]
}

fn rendered(dir: &std::path::Path, text: &str) -> Framebuffer {
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let scene = load_scene(&dir.join("s.toml")).unwrap();
    render(&scene, &Control::new()).unwrap().0
}

/// Every AOV but the object id, bit for bit.
fn assert_same_but_ids(a: &Framebuffer, b: &Framebuffer, what: &str) {
    let bits = |f: &[f32]| f.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    for (k, (p, q)) in a.pixels().iter().zip(b.pixels()).enumerate() {
        let same = bits(&p.color) == bits(&q.color)
            && p.depth.to_bits() == q.depth.to_bits()
            && bits(&p.normal) == bits(&q.normal)
            && bits(&p.uv) == bits(&q.uv)
            && (p.id == 0) == (q.id == 0);
        assert!(same, "{what}: pixel {k}: {p:?} against {q:?}");
    }
}

#[test]
fn a_point_set_renders_as_its_spheres_one_object_each() {
    let dir = tempfile::tempdir().unwrap();
    let points = points(400);
    let files = write_point_files(dir.path(), &points);
    for look in ["", CHECKER] {
        let one_each = rendered(dir.path(), &format!("{HEAD}{look}{}", tables(&points)));
        assert!(
            one_each.pixels().iter().any(|p| p.id > 1),
            "the spheres are seen"
        );
        for file in files {
            let set = format!(
                "{HEAD}{look}[[object]]\nshape = \"spheres\"\npath = \"{file}\"\nmaterial = \"m\"\n"
            );
            assert_same_but_ids(&one_each, &rendered(dir.path(), &set), file);
        }
    }
}

#[test]
fn a_set_with_colours_renders_as_its_spheres_each_in_its_colour() {
    let dir = tempfile::tempdir().unwrap();
    let points = points(60);
    // Colours exact in f32, as the set stores them.
    let colour = |k: usize| [k % 3, k % 5, k % 7].map(|v| f64::from((0.1 + 0.2 * v as f64) as f32));
    let mut csv = String::from("x,y,z,radius,red,green,blue\n");
    let mut one_each = String::from(HEAD);
    for (k, p) in points.iter().enumerate() {
        let [r, g, b] = colour(k);
        csv += &format!(
            "{:?},{:?},{:?},{:?},{r:?},{g:?},{b:?}\n",
            p[0], p[1], p[2], p[3]
        );
        one_each += &format!(
            "[material.c{k}]\ncolor = [{r:?}, {g:?}, {b:?}]\nks = 0.3\n\
             [[object]]\nshape = \"sphere\"\ncenter = [{:?}, {:?}, {:?}]\nradius = {:?}\n\
             material = \"c{k}\"\n",
            p[0], p[1], p[2], p[3]
        );
    }
    std::fs::write(dir.path().join("c.csv"), csv).unwrap();
    let set = format!(
        "{HEAD}[material.s]\nks = 0.3\n[[object]]\nshape = \"spheres\"\npath = \"c.csv\"\nmaterial = \"s\"\n"
    );
    let one_each = rendered(dir.path(), &one_each);
    let ids: std::collections::BTreeSet<u32> = one_each.pixels().iter().map(|p| p.id).collect();
    assert!(ids.len() > 30, "{} spheres seen", ids.len() - 1);
    assert_same_but_ids(&one_each, &rendered(dir.path(), &set), "coloured set");
}
