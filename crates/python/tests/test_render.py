"""Rendering from Python: the command line's image and AOVs bit for bit, scene errors
with their place, and long renders that release the GIL and stop on Ctrl-C."""

from __future__ import annotations

import _thread
import signal
import threading
import time

import numpy as np
import OpenEXR
import pytest

import texfrac
from conftest import REPO, run_cli

BUMPS = REPO / "tests" / "scenes" / "bumps.toml"


def test_render_equals_the_command_lines_exr(tmp_path):
    exr = tmp_path / "bumps.exr"
    run_cli("render", str(BUMPS), "--width", "96", "--height", "64", "--spp", "2", "--exr", str(exr))
    color, aovs = texfrac.render(BUMPS, width=96, height=64, spp=2)
    assert color.shape == (64, 96, 3) and color.dtype == np.float32
    channels = OpenEXR.File(str(exr), separate_channels=True).channels()
    plane = lambda name: channels[name].pixels
    expected = {
        "color": np.stack([plane("R"), plane("G"), plane("B")], axis=-1),
        "depth": plane("Z"),
        "normal": np.stack([plane("N.x"), plane("N.y"), plane("N.z")], axis=-1),
        "uv": np.stack([plane("uv.u"), plane("uv.v")], axis=-1),
        "id": plane("id"),
    }
    got = dict(aovs, color=color)
    assert set(got) == set(expected)
    for name, want in expected.items():
        assert got[name].shape == want.shape, name
        assert np.array_equal(got[name].view(np.uint32), want.view(np.uint32)), name
    assert set(np.unique(aovs["id"])) == {0, 1, 2, 3}


def test_scene_text_renders_as_its_file_does():
    text = BUMPS.read_text()
    from_text, _ = texfrac.render(text, width=32, height=32, spp=1)
    from_file, _ = texfrac.render(str(BUMPS), width=32, height=32, spp=1)
    assert np.array_equal(from_text, from_file)


def test_a_bad_scene_raises_with_its_file_line_column_and_field(tmp_path):
    lines = BUMPS.read_text().splitlines()
    at = next(i for i, l in enumerate(lines) if l.startswith("radius"))
    lines[at] = "radius = -0.9"
    bad = tmp_path / "bad.toml"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(texfrac.SceneError) as caught:
        texfrac.render(bad)
    err = caught.value
    assert (err.file, err.line, err.field) == (str(bad), at + 1, "object[0].radius")
    assert err.column == 10 and "positive" in err.reason
    assert str(err) == f"{bad}:{at + 1}:10: object[0].radius: {err.reason}"
    done = run_cli("render", str(bad), "--out", str(tmp_path / "bad.png"), check=False)
    assert done.returncode == 2 and str(err) in done.stderr
    assert not (tmp_path / "bad.png").exists()


def test_scene_text_errors_name_the_string():
    with pytest.raises(texfrac.SceneError) as caught:
        texfrac.render("[camera\neye = [0, 0, 1]\n")
    err = caught.value
    assert err.file == "<string>" and err.line == 1 and err.field == ""
    assert str(err).startswith("<string>:1:")


def test_a_missing_scene_file_is_a_scene_error(tmp_path):
    with pytest.raises(texfrac.SceneError) as caught:
        texfrac.render(tmp_path / "none.toml")
    assert caught.value.file == str(tmp_path / "none.toml") and caught.value.line is None


@pytest.mark.parametrize(
    "kwargs, field",
    [(dict(width=0), "width"), (dict(spp=0), "spp"), (dict(renderer="fast"), "renderer"), (dict(threads=0), "threads")],
)
def test_bad_overrides_name_their_field(kwargs, field):
    with pytest.raises(texfrac.ParameterError) as caught:
        texfrac.render(BUMPS, **kwargs)
    assert caught.value.field == field


def long_render(**kwargs):
    return texfrac.render(BUMPS, width=1024, height=1024, spp=64, **kwargs)


@pytest.fixture
def ctrl_c_raises():
    """Python's Ctrl-C handler for the test: a process a shell starts in the background
    inherits SIGINT ignored, and then Python installs none and interrupt_main does
    nothing."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def test_ctrl_c_stops_a_long_render_promptly(ctrl_c_raises):
    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        long_render()
    elapsed = time.monotonic() - start
    timer.cancel()
    # Unstopped, the render takes about 6 s here; it stops within a few 50 ms polls.
    assert elapsed < 1.5, elapsed


def test_a_render_releases_the_gil_and_reports_progress():
    counted = 0
    stop = threading.Event()

    def count():
        nonlocal counted
        while not stop.is_set():
            counted += 1

    steps = []

    def progress(done, total):
        steps.append((done, total))
        if len(steps) >= 5:
            raise StopIteration("enough")

    worker = threading.Thread(target=count)
    worker.start()
    try:
        with pytest.raises(StopIteration):
            long_render(progress=progress)
    finally:
        stop.set()
        worker.join()
    # The other thread ran while Rust rendered (with the GIL held it could not have).
    assert counted > 10_000, counted
    assert all(0 <= d <= t for d, t in steps) and [d for d, _ in steps] == sorted(d for d, _ in steps)
