"""Every bad argument of every public function raises texfrac.ParameterError (a
ValueError) naming the argument in .field, with a message in the caller's terms: what was
given and what is accepted, and no file of texfrac's sources."""

from __future__ import annotations

import ast
import inspect
import math

import numpy as np
import pytest

import texfrac
import texfrac.dask
from conftest import REPO

BUMPS = REPO / "tests" / "scenes" / "bumps.toml"
NAN, INF = float("nan"), float("inf")

# The kinds of argument, and the values each must refuse (whatever else the argument's
# own range refuses).
COUNT = [-1, 0, 2.5, "3", True, None, 2**70]  # a count of at least 1
SEED = [-1, 2.5, "1", True, 2**64]  # any integer from 0 to 2**64 - 1
INDEX = [1.5, "0", True, None, 2**63]  # any i64
NUMBER = [NAN, INF, -INF, "0.5", True, 1j, None]
OPTIONAL_NUMBER = [NAN, INF, -INF, "0.5", True, 1j]
OPTIONAL_COUNT = [-1, 0, 2.5, "3", True, 2**70]
CHOICE = [3, b"paper", "no such"]
TRACE = [np.ones((4, 4)), 3.0, "abcd", ["a", "b", "c"], [1.0, NAN, 3.0, 4.0],
         np.array([1.0, 2.0, INF, 4.0]), np.ones(10, bool), [[1.0, 2.0], [3.0]]]
MASK = [np.ones(10, bool), np.ones((9, 9, 2), bool), "abc", np.full((9, 9), 0.5),
        np.full((9, 9), NAN), np.array([["a"] * 9] * 9), None]
COUNTS = [[-1, 2], [1, 2.5], [1, "2"], "12", 5, [0, 2], [True, 2]]
RATIOS = [[0.5, NAN], [0.5, "x"], "0.5", 0.5, [0.5, INF]]

# Each public function: arguments that work, and the kind of each argument.
FUNCTIONS = {
    texfrac.fbm: (
        dict(h=0.5, levels=4),
        dict(h=NUMBER + [1.5, 0.0], levels=COUNT + [25], seed=SEED, sigma=OPTIONAL_NUMBER + [-1.0],
             schedule=CHOICE, method=CHOICE, dim=[0, 3, 300, -1, 1.0, "1", True],
             threads=OPTIONAL_COUNT),
    ),
    texfrac.terrain: (
        dict(h=0.8, levels=4),
        dict(h=NUMBER + [1.0], levels=COUNT + [13], seed=SEED, sigma=OPTIONAL_NUMBER,
             schedule=CHOICE, sea_level=OPTIONAL_NUMBER, threads=OPTIONAL_COUNT),
    ),
    texfrac.terrain_tile: (
        dict(level=4, x0=0, z0=0, n=4, h=0.8),
        dict(level=COUNT + [33], x0=INDEX + [2**40], z0=INDEX + [-(2**40)], n=COUNT + [20000],
             h=NUMBER, seed=SEED, sigma=OPTIONAL_NUMBER, schedule=CHOICE,
             nz=OPTIONAL_COUNT + [2**29], threads=OPTIONAL_COUNT),
    ),
    texfrac.terrain_mesh: (
        dict(h=0.8, levels=3),
        dict(h=NUMBER, levels=COUNT + [13], seed=SEED, sigma=OPTIONAL_NUMBER, schedule=CHOICE,
             size=OPTIONAL_NUMBER + [0.0, -2.0], sea_level=OPTIONAL_NUMBER,
             threads=OPTIONAL_COUNT),
    ),
    texfrac.hurst_variogram: (
        dict(x=np.arange(10.0) ** 1.5),
        dict(x=TRACE + [[1.0, 2.0], np.ones(8)]),
    ),
    texfrac.hurst_fit: (
        dict(x=np.arange(10.0) ** 1.5, lags=[1, 2]),
        dict(x=TRACE + [np.ones(8)], lags=COUNTS + [[1, 10], [2, 2]], moment=CHOICE),
    ),
    texfrac.box_counting: (
        dict(mask=np.ones((9, 9), bool), sizes=[1, 3]),
        dict(mask=MASK + [np.ones((9, 0), bool)], sizes=COUNTS + [[3, 3]]),
    ),
    texfrac.similarity_dimension: (
        dict(pieces=2, ratio=0.5),
        dict(pieces=OPTIONAL_COUNT, ratio=OPTIONAL_NUMBER + [1.5, 0.0]),
    ),
    texfrac.render: (
        dict(scene=BUMPS, width=8, height=8, spp=1),
        dict(scene=[123, None, 1.5, ["a.toml"]], width=OPTIONAL_COUNT + [16385],
             height=OPTIONAL_COUNT + [16385], spp=OPTIONAL_COUNT + [4097],
             renderer=CHOICE, progress=[3, "print"], threads=OPTIONAL_COUNT,
             window=[(0, 0, 0, 8), (8, 0, 1, 1), (0, 7, 1, 2), (0, 0, 4), "0008",
                     (0.5, 0, 4, 4), (-1, 0, 4, 4), True],
             objects=[3, "spheres", [3], [texfrac.spheres([[0.0, 0.0, 0.0]], 1.0, material="none")]]),
    ),
    texfrac.spheres: (
        dict(centres=np.zeros((2, 3)), radii=0.5),
        dict(centres=[np.zeros((2, 2)), np.zeros(3), [[0.0, NAN, 0.0]], "abc", None,
                      np.zeros((0, 3)), np.full((2, 3), 1e60)],
             radii=[NAN, -1.0, 0.0, "0.5", None, [1.0], [1.0, -1.0], np.ones((2, 2)), 1e-60],
             colors=[np.zeros((3, 3)), np.zeros((2, 4)), np.full((2, 3), -0.5),
                     [[0.0, NAN, 0.0], [0.0, 0.0, 0.0]], "red", np.full((2, 3), 1e60)],
             material=[3, 1.5], name=[3, True]),
    ),
    texfrac.verify: (
        dict(scene=BUMPS, povray=True, out_dir="never-written-report"),
        dict(scene=[123, 1.5, ["a.toml"], "[camera]\neye = [0, 0, 1]\n"],
             figure=[3, "no such"], povray=[1, "yes", 2.5], mitsuba=[1, "yes"],
             size=[8, 4096, 2.5, "64", True], strict=[1, "no"], python=[3, 1.5],
             mitsuba_spp=[0, -1, 2.5, "1", True], progress=[3, "print"], out_dir=[3, None]),
    ),
    texfrac.dask.render: (
        dict(scene=BUMPS, chunks=8, width=16, height=16),
        dict(scene=[123, None, 1.5], chunks=[0, -1, 2.5, "8", True, None, (8,), (8, 0)],
             width=OPTIONAL_COUNT + [16385], height=OPTIONAL_COUNT + [16385],
             spp=OPTIONAL_COUNT, renderer=CHOICE, aovs=[1, "yes", None],
             threads_per_chunk=[-1, 0, 2.5, "1", True]),
    ),
    texfrac.dask.verify: (
        dict(scenes=[BUMPS], povray=True, out_dir="never-written-report"),
        dict(scenes=["a.toml", [123], 5, []], figures=[[3], "quadrics"], povray=[1, "yes"],
             mitsuba=[1], size=[8, 4096, 2.5, "64", True], strict=[1], python=[3],
             mitsuba_spp=[0, 2.5, "1", True], raise_errors=[1, "no"], out_dir=[3, None]),
    ),
    texfrac.dask.terrain_array: (
        dict(h=0.8, levels=4, chunk=8),
        dict(h=NUMBER, levels=COUNT + [33], chunk=[1, -1, 2.5, "8", True, None],
             window=[(0, 0, -1, 4), (0, 0, 4), "0004", (0.5, 0, 4, 4), (2**40, 0, 4, 4)],
             seed=SEED, sigma=OPTIONAL_NUMBER, schedule=CHOICE,
             threads_per_chunk=[-1, 0, 2.5, "1", True]),
    ),
    texfrac.dask.store_bytes: (dict(levels=4), dict(levels=COUNT + [33])),
    texfrac.dask.chunk_count: (
        dict(levels=4, chunk=8),
        dict(levels=COUNT + [33], chunk=[1, -1, 2.5, "8", True, None]),
    ),
}

# write_terrain takes terrain_array's arguments and a store; it checks them before writing.
FUNCTIONS[texfrac.dask.write_terrain] = (
    dict(store="never-written.zarr", **FUNCTIONS[texfrac.dask.terrain_array][0]),
    dict(levels=COUNT, h=NUMBER[:3], window=[(0, 0, -1, 4)], threads_per_chunk=[0]),
)

def short(value) -> str:
    return " ".join(repr(value).split())[:30]


def spellings(value) -> set[str]:
    """The ways a message may write a given scalar: Python's repr and str, and Rust's
    Display of a float (NaN, inf; 0 for 0.0)."""
    out = {repr(value), str(value)}
    if isinstance(value, float):
        out.add("NaN" if math.isnan(value) else str(int(value)) if value.is_integer() else repr(value))
    return out


CASES = [
    pytest.param(fn, {**good, arg: value}, arg, id=f"{fn.__name__}-{arg}={short(value)}")
    for fn, (good, bad) in FUNCTIONS.items()
    for arg, values in bad.items()
    for value in values
]


def test_the_table_covers_every_argument_of_every_public_function():
    public = [getattr(texfrac, n) for n in texfrac.__all__ if inspect.isroutine(getattr(texfrac, n))]
    public += [texfrac.dask.terrain_array, texfrac.dask.write_terrain,
               texfrac.dask.store_bytes, texfrac.dask.chunk_count,
               texfrac.dask.render, texfrac.dask.verify]
    assert set(public) == set(FUNCTIONS)
    for fn, (good, bad) in FUNCTIONS.items():
        args = set(inspect.signature(fn).parameters) - {"store", "overwrite", "zarr_options"}
        if fn is texfrac.similarity_dimension:
            args -= {"ratios"}  # checked in test_ratios_are_checked_as_numbers
        if fn is texfrac.dask.write_terrain:
            args = {"levels", "h", "window", "threads_per_chunk"}
        assert set(bad) == args, fn.__name__


@pytest.mark.parametrize("fn, kwargs, field", CASES)
def test_a_bad_argument_raises_a_parameter_error_naming_it(fn, kwargs, field, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # write_terrain's store, if a check were missed
    given = kwargs[field]
    with pytest.raises(texfrac.ParameterError) as caught:
        fn(**kwargs)
    err = caught.value
    assert isinstance(err, ValueError)
    assert err.field == field, str(err)
    message = str(err)
    assert message.startswith(f"{field}: "), message
    assert "crates/" not in message and ".rs" not in message, message
    # What was given is in the message, as Python or the command line spells it.
    if isinstance(given, (int, float, str, complex)) or given is None:
        assert any(s in message for s in spellings(given)), message
    assert not (tmp_path / "never-written.zarr").exists()
    assert not (tmp_path / "never-written-report").exists()


@pytest.mark.parametrize("ratios", RATIOS + [[], [1.0], [0.5, -0.5]], ids=repr)
def test_ratios_are_checked_as_numbers(ratios):
    with pytest.raises(texfrac.ParameterError) as caught:
        texfrac.similarity_dimension(ratios=ratios)
    assert caught.value.field == "ratios"


@pytest.mark.parametrize(
    "call",
    [
        lambda: texfrac.fbm(h=0.5, levels=25),
        lambda: texfrac.fbm(h=0.5, levels=13, dim=2),
        lambda: texfrac.terrain(h=0.8, levels=13),
        lambda: texfrac.terrain_tile(33, 0, 0, 4, h=0.8),
        lambda: texfrac.render(BUMPS, width=16385),
        lambda: texfrac.render(BUMPS, width=16384, height=16384),
        lambda: texfrac.render(BUMPS, spp=4097),
    ],
    ids=["fbm-1d", "fbm-2d", "terrain", "tile", "width", "pixels", "spp"],
)
def test_a_limit_says_what_it_is_and_how_to_stay_within_it(call):
    with pytest.raises(texfrac.ParameterError) as caught:
        call()
    message = str(caught.value)
    assert "crates/" not in message and ".rs" not in message, message
    assert any(w in message for w in ("fewer", "smaller")), message


def test_a_scene_over_a_cap_says_how_to_stay_within_it():
    text = (REPO / "tests" / "scenes" / "terrain.toml").read_text()
    assert "levels = 6" in text
    with pytest.raises(texfrac.SceneError) as caught:
        texfrac.render(text.replace("levels = 6", "levels = 11"), width=8, height=8)
    message = str(caught.value)
    assert caught.value.field.endswith(".levels"), message
    assert "crates/" not in message and ".rs" not in message and "fewer" in message, message


def test_good_arguments_of_other_python_types_are_accepted():
    # numpy scalars and integral values for counts and numbers; tuples and arrays for lists.
    a = texfrac.fbm(h=np.float32(0.5), levels=np.int64(4), seed=np.uint64(3), sigma=2)
    assert np.array_equal(a, texfrac.fbm(h=float(np.float32(0.5)), levels=4, seed=3, sigma=2.0))
    x = texfrac.fbm(h=0.7, levels=10, seed=1)
    lags = texfrac.hurst_fit(x, (1, 2, 4))
    assert lags == texfrac.hurst_fit(x, np.array([1, 2, 4])) == texfrac.hurst_fit(list(x), [1, 2, 4])
    assert texfrac.hurst_variogram(np.arange(20, dtype=np.int32) ** 2) > 0
    mask = np.eye(16, dtype=bool)
    assert texfrac.box_counting(mask.astype(np.uint8))[0] == texfrac.box_counting(mask)[0]
    assert texfrac.box_counting(mask.astype(float), sizes=(1, 2))[0] == pytest.approx(1.0)
    assert texfrac.terrain_tile(np.int32(4), -3, 2, 2, h=0.8, nz=np.int8(3)).shape == (4, 3)


def test_the_signatures_shown_by_help_match_the_stubs():
    # The native functions spell their defaults out for help() (their arguments are
    # checked in Rust, so PyO3 sees None for each): they must say what the stubs say.
    stubs = ast.parse((REPO / "crates/python/python/texfrac/_native.pyi").read_text())
    for node in stubs.body:
        if not isinstance(node, ast.FunctionDef):
            continue
        shown = inspect.signature(getattr(texfrac._native, node.name))
        a = node.args
        stub = [(p.arg, inspect.Parameter.POSITIONAL_OR_KEYWORD) for p in a.args]
        stub += [(p.arg, inspect.Parameter.KEYWORD_ONLY) for p in a.kwonlyargs]
        defaults = [None] * (len(a.args) - len(a.defaults)) + a.defaults + a.kw_defaults
        got = [(p.name, p.kind) for p in shown.parameters.values()]
        assert got == stub, node.name
        for p, d in zip(shown.parameters.values(), defaults):
            want = inspect.Parameter.empty if d is None else ast.literal_eval(d)
            assert p.default == want, (node.name, p.name)
