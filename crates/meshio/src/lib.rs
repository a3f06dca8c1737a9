#![doc = include_str!("../README.md")]
//!
//! # What it owns
//!
//! Mesh and patch files: OBJ and PLY read whole ([`read_mesh`]) or as a vertex stream
//! ([`stream_vertices`]), written ([`write_mesh`], and [`write_ply`], the one PLY writer
//! of the workspace), Bezier patch files read ([`read_patches`]), point files (sphere
//! centres and radii from PLY, CSV or NumPy `.npy`, [`read_points`]), with the caps that
//! keep an untrusted file from exhausting the machine ([`MAX_TRIANGLES`], [`MAX_POINTS`]). These readers are
//! what the fuzz targets (`fuzz/`) call.
//!
//! It knows files and triangles, not scenes: it must not depend on the scene model
//! (`texfrac-scene`), the tile sets (`texfrac-tiles`), the renderers or the exporters.

#![warn(missing_docs)]

use std::io::{BufWriter, Write};
use std::path::Path;

use glam::DVec3;
use texfrac_framebuffer::{FramebufferError, write_atomically};
use texfrac_geometry::{GeometryError, TriangleMesh};

mod points;
mod stream;

pub use points::{MAX_POINTS, Points, PointsError, read_points};
pub use stream::{ObjFaces, stream_vertices};

/// The vector types of this crate's API, re-exported so that users need not match
/// glam's version themselves.
pub use glam;
/// The crates whose types this API holds: meshes and their errors, write errors.
pub use {texfrac_framebuffer as framebuffer, texfrac_geometry as geometry};

/// Why a mesh or patch file could not be read, or a mesh file name not be written.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// A file name whose extension names no mesh format.
    #[error("{}: unknown mesh format, expected a .obj or .ply file name", path.display())]
    UnknownFileName {
        /// The file name.
        path: std::path::PathBuf,
    },
    /// A mesh file of a format texfrac does not read.
    #[error("unknown mesh format `.{0}`, expected .obj or .ply")]
    UnknownFormat(String),
    /// More triangles than the loader takes (40 million, [`MAX_TRIANGLES`]).
    #[error(
        "{0} triangles is over the cap of {MAX_TRIANGLES} (a cap against runaway files: \
         use a simplified mesh)"
    )]
    TooManyTriangles(usize),
    /// The OBJ reader's complaint.
    #[error("OBJ: {0}")]
    Obj(String),
    /// What is wrong in a PLY file.
    #[error("PLY: {0}")]
    Ply(String),
    /// What is wrong in a Bezier patch file, at a line when one is to blame.
    #[error("{}{reason}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Patches {
        /// 1-based line.
        line: Option<usize>,
        /// What is wrong.
        reason: String,
    },
    /// The triangles do not make a mesh (bad indices, non-finite vertices).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
}

fn patch_error(line: Option<usize>, reason: impl Into<String>) -> MeshError {
    MeshError::Patches {
        line,
        reason: reason.into(),
    }
}

/// A mesh file format to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ, text: `v`, `vn` and `f a//a b//b c//c` lines (1-based indices).
    Obj,
    /// Stanford PLY, binary little-endian: float `x y z nx ny nz` vertices and
    /// `uchar`-counted `uint` index lists.
    Ply,
}

impl MeshFormat {
    /// The format named by `path`'s extension (`.obj` or `.ply`, any case).
    pub fn from_path(path: &Path) -> Result<Self, MeshError> {
        match path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .as_deref()
        {
            Some("obj") => Ok(MeshFormat::Obj),
            Some("ply") => Ok(MeshFormat::Ply),
            _ => Err(MeshError::UnknownFileName {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Writes an indexed triangle mesh with per-vertex normals to `path`, atomically (a
/// temporary file renamed into place, so a failure leaves no partial file). `comment`
/// goes into the file's header.
pub fn write_mesh(
    path: &Path,
    format: MeshFormat,
    comment: &str,
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    triangles: &[[u32; 3]],
) -> Result<(), FramebufferError> {
    assert_eq!(positions.len(), normals.len(), "one normal a vertex");
    let io = |source| FramebufferError::Io {
        path: path.to_path_buf(),
        source,
    };
    write_atomically(path, |file| {
        let mut w = BufWriter::with_capacity(1 << 20, file);
        let comment = comment.replace(['\n', '\r'], " ");
        match format {
            MeshFormat::Obj => {
                writeln!(w, "# {comment}").map_err(io)?;
                for p in positions {
                    writeln!(w, "v {} {} {}", p[0], p[1], p[2]).map_err(io)?;
                }
                for n in normals {
                    writeln!(w, "vn {} {} {}", n[0], n[1], n[2]).map_err(io)?;
                }
                for t in triangles {
                    let [a, b, c] = t.map(|k| u64::from(k) + 1);
                    writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}").map_err(io)?;
                }
            }
            MeshFormat::Ply => {
                let mesh = PlyMesh {
                    comment: &comment,
                    positions,
                    normals: Some(normals),
                    uvs: None,
                    triangles,
                };
                write_ply(&mut w, &mesh).map_err(io)?;
            }
        }
        w.flush().map_err(io)?;
        Ok(())
    })
}

/// An indexed triangle mesh as PLY writes it: `f32` positions with optional normals and
/// `(u, v)` (one a vertex each when given).
#[derive(Clone, Copy, Debug)]
pub struct PlyMesh<'a> {
    /// The header's comment line (no line breaks).
    pub comment: &'a str,
    /// Vertex positions.
    pub positions: &'a [[f32; 3]],
    /// Vertex normals, written as `nx ny nz`.
    pub normals: Option<&'a [[f32; 3]]>,
    /// Vertex texture coordinates, written as `u v`.
    pub uvs: Option<&'a [[f32; 2]]>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: &'a [[u32; 3]],
}

/// Writes `mesh` as binary little-endian PLY: float `x y z` (then `nx ny nz` and `u v`
/// when given) vertices and `uchar`-counted `uint` index lists. The one PLY writer, for
/// terrain meshes and the exporters' tessellations alike.
pub fn write_ply(w: &mut impl Write, mesh: &PlyMesh<'_>) -> std::io::Result<()> {
    let n = mesh.positions.len();
    let normals = mesh.normals.filter(|v| v.len() == n);
    let uvs = mesh.uvs.filter(|v| v.len() == n);
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment {}\nelement vertex {n}\n\
         property float x\nproperty float y\nproperty float z\n",
        mesh.comment
    )?;
    if normals.is_some() {
        w.write_all(b"property float nx\nproperty float ny\nproperty float nz\n")?;
    }
    if uvs.is_some() {
        w.write_all(b"property float u\nproperty float v\n")?;
    }
    write!(
        w,
        "element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.triangles.len()
    )?;
    let mut vertex = Vec::with_capacity(32);
    for (k, p) in mesh.positions.iter().enumerate() {
        vertex.clear();
        let normal = normals.map_or(&[][..], |v| &v[k][..]);
        let uv = uvs.map_or(&[][..], |v| &v[k][..]);
        for x in p.iter().chain(normal).chain(uv) {
            vertex.extend_from_slice(&x.to_le_bytes());
        }
        w.write_all(&vertex)?;
    }
    let mut face = [3u8; 13];
    for t in mesh.triangles {
        for (k, v) in t.iter().enumerate() {
            face[1 + 4 * k..5 + 4 * k].copy_from_slice(&v.to_le_bytes());
        }
        w.write_all(&face)?;
    }
    Ok(())
}

/// Largest number of triangles in one mesh (a level-12 terrain has 33.5 M).
pub const MAX_TRIANGLES: usize = 40_000_000;

/// Reads an OBJ (`v`, `vn`, `f`; polygons fanned into triangles) or PLY (ASCII or binary;
/// `vertex` with `x y z` and optional `nx ny nz`, `face` with `vertex_indices` or
/// `vertex_index`) from `bytes`, chosen by `ext`. Materials and texture coordinates in the
/// files are ignored.
pub fn read_mesh(bytes: &[u8], ext: &str) -> Result<TriangleMesh, MeshError> {
    read_mesh_from(bytes, ext)
}

/// [`read_mesh`] from a stream (a file, say): the file's text is read in blocks, not
/// held, so a mesh takes the memory of its arrays and its BVH alone.
pub fn read_mesh_from(input: impl std::io::Read, ext: &str) -> Result<TriangleMesh, MeshError> {
    let (positions, triangles, normals) = match ext {
        "obj" => read_obj(std::io::BufReader::with_capacity(1 << 20, input))?,
        "ply" => stream::read_ply_mesh(input)?,
        other => return Err(MeshError::UnknownFormat(other.to_owned())),
    };
    if triangles.len() > MAX_TRIANGLES {
        return Err(MeshError::TooManyTriangles(triangles.len()));
    }
    Ok(TriangleMesh::new(positions, triangles, normals)?)
}

/// Positions, triangles and optional vertex normals, as a reader gives them.
pub(crate) type MeshData = (Vec<DVec3>, Vec<[u32; 3]>, Option<Vec<DVec3>>);

fn read_obj(mut input: impl std::io::BufRead) -> Result<MeshData, MeshError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(&mut input, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| MeshError::Obj(e.to_string()))?;
    let (mut positions, mut triangles, mut normals) = (Vec::new(), Vec::new(), Vec::new());
    let mut all_have_normals = true;
    for m in models {
        let mesh = m.mesh;
        let base = positions.len() as u32;
        positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|p| DVec3::new(p[0].into(), p[1].into(), p[2].into())),
        );
        if mesh.normals.len() == mesh.positions.len() {
            normals.extend(
                mesh.normals
                    .chunks_exact(3)
                    .map(|n| DVec3::new(n[0].into(), n[1].into(), n[2].into())),
            );
        } else {
            all_have_normals = false;
        }
        triangles.extend(
            mesh.indices
                .chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
    }
    Ok((
        positions,
        triangles,
        (all_have_normals && !normals.is_empty()).then_some(normals),
    ))
}

/// Reads Bezier patches in the classic text format of the Utah teapot data: the number
/// of patches; one line of 16 comma-separated 1-based vertex indices per patch (index
/// `4 i + j` is control point `[i][j]`, `i` along `u`); the number of vertices; one line
/// `x, y, z` per vertex.
pub fn read_patches(text: &str) -> Result<Vec<[[DVec3; 4]; 4]>, MeshError> {
    let mut lines = text
        .lines()
        .map(str::trim)
        .enumerate()
        .filter(|(_, l)| !l.is_empty());
    let mut next = |what: &str| {
        (lines.next()).ok_or_else(|| patch_error(None, format!("ended before {what}")))
    };
    let count = |(n, l): (usize, &str), what: &str| -> Result<usize, MeshError> {
        l.parse::<usize>().map_err(|_| {
            patch_error(
                Some(n + 1),
                format!("expected the number of {what}, got `{l}`"),
            )
        })
    };
    let n_patches = count(next("the patch count")?, "patches")?;
    if n_patches == 0 || n_patches > 100_000 {
        return Err(patch_error(
            None,
            format!("{n_patches} patches: expected 1 to 100000"),
        ));
    }
    let mut index_lines = Vec::with_capacity(n_patches);
    for _ in 0..n_patches {
        let (n, l) = next("all patches were read")?;
        let idx: Result<Vec<usize>, _> = l.split(',').map(|s| s.trim().parse::<usize>()).collect();
        match idx {
            Ok(v) if v.len() == 16 && v.iter().all(|&i| i >= 1) => index_lines.push((n, v)),
            _ => {
                return Err(patch_error(
                    Some(n + 1),
                    format!("expected 16 comma-separated indices from 1, got `{l}`"),
                ));
            }
        }
    }
    let n_verts = count(next("the vertex count")?, "vertices")?;
    let mut verts = Vec::with_capacity(n_verts.min(1 << 20));
    for _ in 0..n_verts {
        let (n, l) = next("all vertices were read")?;
        let c: Result<Vec<f64>, _> = l.split(',').map(|s| s.trim().parse::<f64>()).collect();
        match c {
            Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
                verts.push(DVec3::new(v[0], v[1], v[2]))
            }
            _ => {
                return Err(patch_error(
                    Some(n + 1),
                    format!("expected `x, y, z`, got `{l}`"),
                ));
            }
        }
    }
    index_lines
        .into_iter()
        .map(|(n, idx)| {
            if let Some(&bad) = idx.iter().find(|&&i| i > verts.len()) {
                return Err(patch_error(
                    Some(n + 1),
                    format!("index {bad} beyond the {} vertices", verts.len()),
                ));
            }
            Ok(std::array::from_fn(|i| {
                std::array::from_fn(|j| verts[idx[4 * i + j] - 1])
            }))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use texfrac_geometry::Shape;

    #[test]
    fn obj_and_ply_give_the_same_mesh() {
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
        let ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
        let a = read_mesh(obj.as_bytes(), "obj").unwrap();
        let b = read_mesh(ply.as_bytes(), "ply").unwrap();
        assert_eq!(a.triangles().len(), 2);
        assert_eq!(a.positions(), b.positions());
        assert_eq!(a.bounds(), b.bounds());
        assert!(read_mesh(b"f 1 2 3\n", "obj").is_err());
        assert!(read_mesh(b"garbage", "ply").is_err());
        assert!(
            read_mesh(b"", "stl")
                .unwrap_err()
                .to_string()
                .contains(".stl")
        );
    }

    #[test]
    fn written_meshes_read_back_the_same() {
        let p = texfrac_fractal::TerrainParams {
            levels: 3,
            h: 0.7,
            sigma: 0.3,
            schedule: texfrac_fractal::Schedule::Paper,
            seed: 4,
        };
        let m = texfrac_fractal::Terrain::generate(&p).unwrap().mesh(2.0);
        let dir = tempfile::tempdir().unwrap();
        for name in ["t.obj", "t.PLY"] {
            let path = dir.path().join(name);
            let format = MeshFormat::from_path(&path).unwrap();
            write_mesh(
                &path,
                format,
                "test\nmesh",
                &m.positions,
                &m.normals,
                &m.triangles,
            )
            .unwrap();
            let bytes = std::fs::read(&path).unwrap();
            let ext = name.rsplit('.').next().unwrap().to_ascii_lowercase();
            let back = read_mesh(&bytes, &ext).unwrap();
            // tobj renumbers vertices in the order faces first use them, so compare each
            // triangle's corners (positions and normals) rather than indices.
            let corners = |pos: &[DVec3], nrm: &[DVec3], tris: &[[u32; 3]]| -> Vec<[DVec3; 6]> {
                tris.iter()
                    .map(|t| {
                        let [a, b, c] = t.map(|k| k as usize);
                        [pos[a], pos[b], pos[c], nrm[a], nrm[b], nrm[c]]
                    })
                    .collect()
            };
            let f64s = |v: &[[f32; 3]]| -> Vec<DVec3> {
                v.iter().map(|p| DVec3::from(p.map(f64::from))).collect()
            };
            assert_eq!(
                corners(back.positions(), back.normals().unwrap(), back.triangles()),
                corners(&f64s(&m.positions), &f64s(&m.normals), &m.triangles),
                "{name}"
            );
            assert_eq!(
                back.positions().len(),
                m.positions.len(),
                "{name}: no duplicates"
            );
        }
        assert!(MeshFormat::from_path(Path::new("t.stl")).is_err());
    }

    #[test]
    fn patch_files_parse_and_errors_name_lines() {
        let mut text = String::from("1\n");
        text.push_str(
            &(1..=16)
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(","),
        );
        text.push_str("\n16\n");
        for i in 0..16 {
            text.push_str(&format!("{}, {}, 0.5\n", i / 4, i % 4));
        }
        let p = read_patches(&text).unwrap();
        assert_eq!(p[0][2][3], DVec3::new(2.0, 3.0, 0.5));
        let bad = text.replace("1,2,3", "1,2,99");
        assert!(
            read_patches(&bad)
                .unwrap_err()
                .to_string()
                .contains("index 99")
        );
        assert!(
            read_patches("2\n1,2\n")
                .unwrap_err()
                .to_string()
                .contains("line 2")
        );
    }
}
