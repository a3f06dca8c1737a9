"""texfrac.spheres: a set of spheres from numpy arrays, added to a scene by
texfrac.render(scene, objects=[...]), renders as the same set read from a point file does,
bit for bit (colour, depth, normal, uv; the object ids follow the objects' order)."""

from __future__ import annotations

import numpy as np
import pytest

import texfrac
from conftest import REPO

SCENE = REPO / "tests" / "scenes" / "point-set.toml"
PLY = REPO / "tests" / "scenes" / "assets" / "points.ply"


def ply_points() -> np.ndarray:
    """The (N, 4) float32 x, y, z, radius of tests/scenes/assets/points.ply."""
    data = PLY.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    return np.frombuffer(data[end:], dtype="<f4").reshape(-1, 4)


def without_the_beads(text: str) -> str:
    """The scene's text with its point-set object taken out (the floor stays)."""
    head, rest = text.split('[[object]]\nname = "beads"', 1)
    return head + rest[rest.index("[[object]]"):]


def test_arrays_render_as_the_point_file_does():
    points = ply_points().astype(np.float64)
    from_file, aovs_file = texfrac.render(SCENE)
    text = without_the_beads(SCENE.read_text()).replace("assets/", str(PLY.parent) + "/")
    beads = texfrac.spheres(points[:, :3], points[:, 3], material="beads", name="beads")
    assert len(beads) == len(points) == 200
    from_arrays, aovs_arrays = texfrac.render(text, objects=[beads])
    assert np.array_equal(from_file, from_arrays)
    for k in ("depth", "normal", "uv"):
        assert np.array_equal(aovs_file[k], aovs_arrays[k]), k
    # In the file the beads are object 0 and the floor 1; added, the beads come last.
    ids = {0: 0, 1: 2, 2: 1}
    assert np.array_equal(np.vectorize(ids.get)(aovs_file["id"]), aovs_arrays["id"])


def test_one_radius_for_all_and_a_float32_array():
    centres = np.array([[0.0, 0.5, 0.0], [1.0, 0.5, 0.0]], dtype=np.float32)
    one = texfrac.spheres(centres, 0.25)
    each = texfrac.spheres(centres.astype(np.float64), np.array([0.25, 0.25]))
    text = without_the_beads(SCENE.read_text())
    a, _ = texfrac.render(text, width=32, height=24, objects=[one])
    b, _ = texfrac.render(text, width=32, height=24, objects=[each])
    assert np.array_equal(a, b)
    assert one.material is None and one.name == "spheres"


def test_an_unknown_material_is_named():
    s = texfrac.spheres([[0.0, 0.0, 0.0]], 1.0, material="glass", name="bubbles")
    with pytest.raises(texfrac.ParameterError) as caught:
        texfrac.render(SCENE, width=8, height=8, objects=[s])
    assert caught.value.field == "objects"
    assert "bubbles: no material named `glass`" in str(caught.value)


def test_colours_from_arrays_render_as_from_a_point_file(tmp_path):
    rng = np.random.default_rng(7)
    points = np.column_stack([rng.uniform(-1.5, 1.5, (80, 3)), rng.uniform(0.1, 0.3, 80)])
    points[:, 1] += 0.5
    colours = rng.uniform(0.0, 1.0, (80, 3))
    np.save(tmp_path / "points.npy", np.column_stack([points, colours]))
    head = without_the_beads(SCENE.read_text()).replace("assets/", str(PLY.parent) + "/")
    head = head.replace("[material.beads.texture]", "[material.unused.texture]")
    from_file, _ = texfrac.render(
        head + '[[object]]\nshape = "spheres"\npath = "' + str(tmp_path / "points.npy")
        + '"\nmaterial = "beads"\n')
    s = texfrac.spheres(points[:, :3], points[:, 3], colors=colours, material="beads")
    assert s.nbytes > 12 * len(s)
    from_arrays, _ = texfrac.render(head, objects=[s])
    assert np.array_equal(from_file, from_arrays)
    plain, _ = texfrac.render(head, objects=[texfrac.spheres(points[:, :3], points[:, 3],
                                                             material="beads")])
    assert not np.array_equal(plain, from_arrays), "the colours are worn"



def test_a_scene_of_instances_renders_as_the_command_line_draws_it(tmp_path):
    import OpenEXR

    from conftest import run_cli

    scene, exr = REPO / "tests" / "scenes" / "instances.toml", tmp_path / "i.exr"
    color, aovs = texfrac.render(scene)
    # Two objects and eight instances, each seen, and the background.
    assert set(np.unique(aovs["id"])) == set(range(11))
    run_cli("render", str(scene), "--exr", str(exr), "--quiet")
    channels = OpenEXR.File(str(exr), separate_channels=True).channels()
    expected = np.stack([channels[c].pixels for c in "RGB"], axis=-1)
    assert np.array_equal(color, expected)
