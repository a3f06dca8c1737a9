#!/usr/bin/env python3
"""Writes crates/scene/figures/textures/wavy-sheet.patches, the built-in Bezier surface of
the `bezier` figure: 3 x 2 bicubic patches over [-3, 3] x [-2, 2] from a 10 x 7 control
grid sampled from a smooth height function, with the grid lines on patch boundaries moved
to the midpoints of their neighbours so the surface is tangent-continuous (C1) across
patches. Format: the Utah-teapot text format read by texfrac (see crates/meshio/src/lib.rs).
"""
import math
import pathlib

NX, NZ = 3, 2  # patches along x and z
X, Z = 3 * NX + 1, 3 * NZ + 1
pts = [[None] * Z for _ in range(X)]
for i in range(X):
    for j in range(Z):
        x = -3.0 + 6.0 * i / (X - 1)
        z = -2.0 + 4.0 * j / (Z - 1)
        y = 0.55 * math.sin(1.3 * x) * math.cos(1.1 * z) + 0.25 * math.cos(0.7 * x + 0.9 * z) + 1.2
        pts[i][j] = [x, y, z]
for i in range(3, X - 1, 3):
    for j in range(Z):
        pts[i][j] = [(a + b) / 2 for a, b in zip(pts[i - 1][j], pts[i + 1][j])]
for j in range(3, Z - 1, 3):
    for i in range(X):
        pts[i][j] = [(a + b) / 2 for a, b in zip(pts[i][j - 1], pts[i][j + 1])]
verts, index = [], {}


def vid(i, j):
    if (i, j) not in index:
        index[(i, j)] = len(verts) + 1
        verts.append(pts[i][j])
    return index[(i, j)]


# Control point [u][v] with u along z and v along x, so P_u x P_v points up (+y).
patches = [
    [vid(3 * a + jv, 3 * b + iu) for iu in range(4) for jv in range(4)]
    for a in range(NX)
    for b in range(NZ)
]
out = pathlib.Path(__file__).resolve().parent.parent / "crates/scene/figures/textures/wavy-sheet.patches"
with open(out, "w") as f:
    f.write(f"{len(patches)}\n")
    for p in patches:
        f.write(",".join(map(str, p)) + "\n")
    f.write(f"{len(verts)}\n")
    for v in verts:
        f.write(", ".join(f"{c:.6f}" for c in v) + "\n")
print(f"wrote {out}: {len(patches)} patches, {len(verts)} vertices")
