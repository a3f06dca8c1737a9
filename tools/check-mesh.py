#!/usr/bin/env python3
"""Checks texfrac terrain meshes with an independent reader (trimesh).

Usage: check-mesh.py LEVELS FILE.obj FILE.ply

For a level-L terrain: (2^L + 1)^2 vertices, 2 * 4^L faces, no two vertices at the same
place, every edge used by one face (the 4 * 2^L border edges) or two (interior), winding
consistent, every face normal pointing up (+y), vertex normals in the file of unit length
and pointing up, Euler characteristic 1 (a disc), and the OBJ and PLY files hold the same
geometry. Exits 1 with a message on the first failure.
"""
import sys

import numpy as np
import trimesh


def fail(msg):
    print(f"check-mesh: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def check(path, levels):
    m = trimesh.load(path, process=False, maintain_order=True)
    if not isinstance(m, trimesh.Trimesh):
        fail(f"{path}: trimesh did not read a single triangle mesh")
    n = 2**levels
    if len(m.vertices) != (n + 1) ** 2:
        fail(f"{path}: {len(m.vertices)} vertices, expected {(n + 1) ** 2}")
    if len(m.faces) != 2 * n * n:
        fail(f"{path}: {len(m.faces)} faces, expected {2 * n * n}")
    if len(np.unique(m.vertices.round(9), axis=0)) != len(m.vertices):
        fail(f"{path}: coincident vertices")
    edges = np.sort(m.edges, axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    if counts.max() > 2:
        fail(f"{path}: an edge is used by {counts.max()} faces")
    border = int((counts == 1).sum())
    if border != 4 * n:
        fail(f"{path}: {border} border edges, expected {4 * n}")
    if not m.is_winding_consistent:
        fail(f"{path}: winding is not consistent")
    if m.euler_number != 1:
        fail(f"{path}: Euler characteristic {m.euler_number}, expected 1")
    if (m.face_normals[:, 1] <= 0).any():
        fail(f"{path}: a face points down")
    vn = np.asarray(m.vertex_normals)
    if (np.abs(np.linalg.norm(vn, axis=1) - 1) > 1e-5).any() or (vn[:, 1] <= 0).any():
        fail(f"{path}: vertex normals not unit or not up")
    # The file's normals must be the area-weighted mean of the faces' normals.
    tri = m.vertices[m.faces]
    area_vec = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    ref = np.zeros_like(m.vertices)
    for k in range(3):
        np.add.at(ref, m.faces[:, k], area_vec)
    ref /= np.linalg.norm(ref, axis=1)[:, None]
    # atan2(|a x b|, a.b): arccos of a dot product near 1 would turn the f32 rounding of
    # the file's normals (|n| = 1 +- 1e-7) into spurious angles of 0.02 degrees.
    worst = np.degrees(
        np.arctan2(np.linalg.norm(np.cross(ref, vn), axis=1), (ref * vn).sum(axis=1))
    ).max()
    if worst > 0.01:
        fail(f"{path}: vertex normals differ from area-weighted face normals by {worst:.4f} degrees")
    return m


def main():
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    levels = int(sys.argv[1])
    a = check(sys.argv[2], levels)
    b = check(sys.argv[3], levels)
    if not np.allclose(a.vertices, b.vertices, atol=1e-6) or not (a.faces == b.faces).all():
        fail("OBJ and PLY differ")
    with open(sys.argv[2]) as f:
        obj_vn = np.array([l.split()[1:] for l in f if l.startswith("vn ")], dtype=float)
    if not np.allclose(obj_vn, b.vertex_normals, atol=1e-6):
        fail("the PLY's normals as trimesh read them differ from the OBJ's vn lines")
    print(
        f"check-mesh: ok: {sys.argv[2]} and {sys.argv[3]}: {len(a.vertices)} vertices, "
        f"{len(a.faces)} faces, a disc with consistent winding and area-weighted normals (trimesh {trimesh.__version__})"
    )


main()
