//! Prints a mesh file's vertex and triangle counts and its bounds, and the same count of
//! vertices read as a stream: `cargo run -p texfrac-meshio --example mesh_info -- FILE.ply`.

use texfrac_meshio::geometry::Shape;
use texfrac_meshio::{ObjFaces, read_mesh, stream_vertices};

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: mesh_info FILE.obj|FILE.ply");
        std::process::exit(2);
    };
    let ext = path.rsplit('.').next().unwrap_or("").to_ascii_lowercase();
    let bytes = std::fs::read(&path).unwrap_or_else(|e| fail(&path, &e));
    let mesh = read_mesh(&bytes, &ext).unwrap_or_else(|e| fail(&path, &e));
    let streamed = stream_vertices(&bytes[..], &ext, ObjFaces::Check, &mut |_| Ok(()))
        .unwrap_or_else(|e| fail(&path, &e));
    let bounds = mesh.bounds();
    println!(
        "{path}: {} vertices ({streamed} streamed), {} triangles, normals: {}",
        mesh.positions().len(),
        mesh.triangles().len(),
        if mesh.normals().is_some() {
            "yes"
        } else {
            "no"
        }
    );
    println!("bounds: {} to {}", bounds.min, bounds.max);
}

fn fail(path: &str, e: &dyn std::fmt::Display) -> ! {
    eprintln!("{path}: {e}");
    std::process::exit(1);
}
