"""Rendering and verifying on Dask: an image as a dask array of windows, computed by
worker processes, bit for bit the single-process render and the command line's EXR;
many scenes' verifications as tasks, gathered into one report that holds every scene's
cases and reports the scenes that could not run."""

from __future__ import annotations

import json

import numpy as np
import OpenEXR
import pytest

import texfrac
import texfrac.dask as tdask
from conftest import REPO, run_cli

distributed = pytest.importorskip("distributed")

FIGURES = REPO / "crates" / "scene" / "figures"
SCENES = REPO / "tests" / "scenes"


@pytest.fixture(scope="module")
def client():
    """A client of a LocalCluster of two worker processes, shared by this module's tests
    (starting one takes a few seconds)."""
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as c:
        yield c


def same_bits(a, b) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a.view(np.uint32), b.view(np.uint32))


def assert_same_image(lazy, lazy_aovs, color, aovs):
    assert same_bits(lazy, color), "color"
    assert set(lazy_aovs) == set(aovs)
    for name, plane in aovs.items():
        assert same_bits(lazy_aovs[name], plane), name


@pytest.mark.parametrize(
    "scene, size, chunks",
    [
        # The visible-priority terrain, in windows that do not divide 150 x 110.
        (FIGURES / "terrain.toml", dict(width=150, height=110), (32, 47)),
        # Image, checker and table textures, ray-traced with 3 jittered samples a pixel.
        (FIGURES / "textured.toml", dict(width=133, height=97, spp=3), 40),
        (SCENES / "image-texture.toml", dict(width=101, height=67), (17, 101)),
    ],
    ids=["terrain-priority", "textured-spp3", "image-texture"],
)
def test_worker_processes_render_the_single_process_image(client, scene, size, chunks):
    lazy, lazy_aovs = tdask.render(scene, chunks=chunks, aovs=True, **size)
    rows, cols = (chunks, chunks) if isinstance(chunks, int) else chunks
    assert lazy.chunks[0][0] == rows and lazy.chunks[1][0] == cols
    assert lazy.numblocks[0] > 1 or lazy.numblocks[1] > 1
    computed, computed_aovs = client.compute([lazy, lazy_aovs], sync=True)
    assert_same_image(computed, computed_aovs, *texfrac.render(scene, **size))


def test_the_dask_image_is_the_command_lines_exr(client, tmp_path):
    scene, exr = FIGURES / "quadrics.toml", tmp_path / "q.exr"
    run_cli("render", str(scene), "--width", "90", "--height", "70", "--spp", "2", "--exr", str(exr))
    color = tdask.render(scene, chunks=(23, 31), width=90, height=70, spp=2).compute()
    channels = OpenEXR.File(str(exr), separate_channels=True).channels()
    expected = np.stack([channels[c].pixels for c in "RGB"], axis=-1)
    assert same_bits(color, expected)


def test_one_pixel_windows_and_scene_text_give_the_same_bits():
    text = (SCENES / "bumps.toml").read_text()
    lazy, lazy_aovs = tdask.render(text, chunks=1, width=11, height=7, aovs=True)
    assert lazy.numblocks == (7, 11, 1)
    computed = lazy.compute(scheduler="threads")
    aovs = {k: v.compute(scheduler="threads") for k, v in lazy_aovs.items()}
    assert_same_image(computed, aovs, *texfrac.render(text, width=11, height=7))


def test_names_are_a_token_of_the_scene_and_the_arguments(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text((SCENES / "bumps.toml").read_text())
    name = lambda **kw: tdask.render(scene, **dict(dict(chunks=16, width=32, height=32), **kw)).name
    assert name() == name()
    assert len({name(), name(spp=2), name(chunks=8), name(renderer="priority")}) == 4
    before = name()
    scene.write_text(scene.read_text().replace("radius = 0.9", "radius = 0.8", 1))
    assert name() != before, "the file's bytes are part of the token"


@pytest.mark.parametrize("chunks", [0, -4, 2.5, True, "8", (8,), (8, 0), (8, 8, 8), None])
def test_bad_chunks_raise_before_any_task(chunks):
    with pytest.raises(texfrac.ParameterError) as caught:
        tdask.render(SCENES / "bumps.toml", chunks=chunks, width=16, height=16)
    assert caught.value.field == "chunks"


def test_bad_scenes_and_arguments_raise_before_any_task(tmp_path):
    with pytest.raises(texfrac.SceneError):
        tdask.render(tmp_path / "none.toml")
    with pytest.raises(texfrac.ParameterError) as caught:
        tdask.render(SCENES / "bumps.toml", width=0)
    assert caught.value.field == "width"
    with pytest.raises(texfrac.ParameterError) as caught:
        tdask.render(SCENES / "bumps.toml", aovs="yes")
    assert caught.value.field == "aovs"


@pytest.mark.parametrize(
    "window, said",
    [
        ((60, 0, 5, 1), "columns 60 to 64 reach past the image's width 64"),
        ((0, 40, 1, 9), "rows 40 to 48 reach past the image's height 48"),
        ((0, 0, 0, 1), "must hold at least one pixel"),
        ((1, 2, 3), "must be 4 integers (x, y, width, height), got 3"),
        ((1, 2, 3, -1), "item 3 must be an integer from 0"),
    ],
)
def test_a_bad_window_is_a_parameter_error(window, said):
    with pytest.raises(texfrac.ParameterError, match=f"^window: .*{said.replace('(', '.').replace(')', '.')}") as caught:
        texfrac.render(SCENES / "bumps.toml", width=64, height=48, window=window)
    assert caught.value.field == "window"


def without_times(value):
    """A report with its run times (`seconds`, which differ from run to run) dropped."""
    if isinstance(value, dict):
        return {k: without_times(v) for k, v in value.items() if k != "seconds"}
    if isinstance(value, list):
        return [without_times(v) for v in value]
    return value


def test_verify_returns_the_report_the_command_line_writes(tmp_path):
    scene = SCENES / "two-lights.toml"
    run_cli("verify", str(scene), "--povray", "--size", "48", "--report", str(tmp_path / "cli"))
    cli = json.loads((tmp_path / "cli" / "report.json").read_text())
    ours = texfrac.verify(scene, povray=True, size=48, out_dir=tmp_path / "py")
    assert ours["cases"][0]["width"] == 48 and ours["cases"][0]["checks"]
    assert without_times(ours) == without_times(cli)
    assert json.loads((tmp_path / "py" / "report.json").read_text()) == ours


def test_dask_verify_gathers_every_scenes_cases_and_reports_a_bad_one(client, tmp_path):
    bad = tmp_path / "bad.toml"
    text = (SCENES / "bumps.toml").read_text()
    bad.write_text(text.replace("radius = 0.9", "radius = -0.9", 1))
    scenes = [SCENES / "bumps.toml", bad, SCENES / "two-lights.toml"]
    report = tdask.verify(scenes, figures=["quadrics"], povray=True, size=48, out_dir=tmp_path / "v")
    assert [c["name"] for c in report["cases"]] == ["bumps", "two-lights", "quadrics"]
    assert [s["passed"] for s in report["scenes"]] == [True, False, True, True]
    (error,) = report["errors"]
    assert error["scene"] == str(bad) and error["type"] == "SceneError"
    assert "object[0].radius" in error["message"]
    assert report["failures"] == [error["message"]] and not report["passed"]
    assert report["povray_versions"] and report["povray_versions"][0].startswith("POV-Ray 3.7")
    assert (tmp_path / "v" / "000-bumps" / "report.json").is_file()
    with pytest.raises(texfrac.SceneError):
        tdask.verify([bad], povray=True, size=48, out_dir=tmp_path / "w", raise_errors=True)


def test_dask_verify_against_mitsuba_on_a_worker(client, tmp_path):
    report = tdask.verify([SCENES / "bumps.toml"], mitsuba=True, size=48, out_dir=tmp_path)
    (case,) = report["cases"]
    assert report["passed"], report["failures"]
    assert report["mitsuba_versions"][0].startswith("Mitsuba 3")
    assert case["mitsuba"]["depth_rel"]["p50"] < 1e-3


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda d: texfrac.verify(SCENES / "bumps.toml", out_dir=d), "povray"),
        (lambda d: texfrac.verify("[camera]\neye = [0, 1, 4]\n", povray=True, out_dir=d), "scene"),
        (lambda d: texfrac.verify(figure="nope", povray=True, out_dir=d), "figure"),
        (lambda d: texfrac.verify(SCENES / "bumps.toml", povray=1, out_dir=d), "povray"),
        (lambda d: texfrac.verify(SCENES / "bumps.toml", povray=True, size=8, out_dir=d), "size"),
        (lambda d: tdask.verify(str(SCENES / "bumps.toml"), povray=True, out_dir=d), "scenes"),
        (lambda d: tdask.verify([], povray=True, out_dir=d), "scenes"),
        (lambda d: tdask.verify([SCENES / "bumps.toml"], out_dir=d), "povray"),
        (lambda d: tdask.verify([SCENES / "bumps.toml"], povray=True, size=4096, out_dir=d), "size"),
    ],
)
def test_bad_verify_arguments_raise_parameter_errors(tmp_path, call, field):
    with pytest.raises(texfrac.ParameterError) as caught:
        call(tmp_path)
    assert caught.value.field == field
    assert not any(tmp_path.iterdir()), "nothing is written"


def test_a_worker_keeps_the_scene_until_a_file_it_was_read_from_changes(tmp_path):
    from texfrac import _native

    (tmp_path / "assets").mkdir()
    mesh = SCENES / "assets" / "pyramid.ply"
    (tmp_path / "assets" / "pyramid.ply").write_bytes(mesh.read_bytes())
    scene = tmp_path / "s.toml"
    scene.write_text((SCENES / "mesh-ply.toml").read_text())
    args = (str(scene), 24, 24, 1, None)
    window = dict(window=(0, 0, 24, 24), threads=1)
    first, _ = _native._render_cached(*args, **window)
    again, _ = _native._render_cached(*args, **window)
    assert np.array_equal(first, again)
    whole, _ = texfrac.render(scene, 24, 24, 1)
    assert np.array_equal(first, whole)
    # The scene file changes: it is read again.
    scene.write_text(scene.read_text().replace("[0.75, 0.7, 0.55]", "[0.2, 0.7, 0.9]"))
    recoloured, _ = _native._render_cached(*args, **window)
    assert not np.array_equal(first, recoloured)
    assert np.array_equal(recoloured, texfrac.render(scene, 24, 24, 1)[0])
    # A mesh it names changes: read again too (a taller pyramid).
    text = mesh.read_text().replace("0 1.4 0", "0 2.45 0")
    assert text != mesh.read_text()
    (tmp_path / "assets" / "pyramid.ply").write_text(text)
    taller, _ = _native._render_cached(*args, **window)
    assert not np.array_equal(recoloured, taller)
    assert np.array_equal(taller, texfrac.render(scene, 24, 24, 1)[0])
