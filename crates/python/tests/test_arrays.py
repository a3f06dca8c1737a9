"""The arrays equal the command line's output bit for bit; the estimators agree with
numpy; bad arguments raise ParameterError with the command line's messages."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import texfrac
from conftest import run_cli


def bits(a: np.ndarray) -> np.ndarray:
    """The array's bit patterns, so that comparisons tell -0.0 from 0.0 and see NaNs."""
    a = np.ascontiguousarray(a)
    return a.view({8: np.uint64, 4: np.uint32}[a.dtype.itemsize])


def read_csv(path) -> np.ndarray:
    # Python's float() reads Rust's shortest round-trip decimal back to the same bits.
    rows = [[float(v) for v in line.split(",")] for line in path.read_text().splitlines()]
    return np.array(rows)


FBM_CASES = [
    dict(h=0.3, levels=10, seed=4),
    dict(h=0.7, levels=10, seed=5, schedule="paper", sigma=2.5),
    dict(h=0.8, levels=12, seed=6, method="exact"),
    dict(h=0.6, levels=6, seed=7, dim=2),
    dict(h=0.5, levels=6, seed=8, dim=2, method="spectral", sigma=0.5),
]


@pytest.mark.parametrize("case", FBM_CASES, ids=lambda c: "-".join(f"{k}{v}" for k, v in c.items()))
def test_fbm_equals_the_command_lines_csv(case, tmp_path):
    out = tmp_path / "fbm.csv"
    flags = [f"--{k}={v}" for k, v in case.items()]
    run_cli("fbm", *flags, "--out", str(out))
    expected = read_csv(out)
    got = texfrac.fbm(**case)
    if case.get("dim", 1) == 1:
        expected = expected[:, 0]
    assert got.shape == expected.shape
    assert np.array_equal(bits(got), bits(expected))


def test_arrays_are_handed_over_without_a_copy():
    # The array's memory is the Rust Vec itself: numpy does not own it, and its base is
    # the Rust container, not another numpy array it was copied from.
    for a in (
        texfrac.fbm(h=0.5, levels=8),
        texfrac.terrain(h=0.8, levels=5),
        texfrac.terrain_mesh(h=0.8, levels=3)[0],
    ):
        assert not a.flags.owndata
        assert a.base is not None and not isinstance(a.base, np.ndarray)
        assert a.flags.c_contiguous and a.flags.writeable


def read_obj(path):
    v, vn, f = [], [], []
    for line in path.read_text().splitlines():
        kind, *rest = line.split()
        if kind == "v":
            v.append([np.float32(x) for x in rest])
        elif kind == "vn":
            vn.append([np.float32(x) for x in rest])
        elif kind == "f":
            f.append([int(x.split("//")[0]) - 1 for x in rest])
    return np.array(v, np.float32), np.array(vn, np.float32), np.array(f, np.uint32)


def test_terrain_mesh_equals_the_command_lines_obj(tmp_path):
    out = tmp_path / "t.obj"
    args = dict(h=0.75, levels=6, seed=9, sigma=0.4, size=2.0, sea_level=0.05)
    run_cli("terrain", *[f"--{k.replace('_', '-')}={v}" for k, v in args.items()], "--out", str(out))
    v, vn, f = texfrac.terrain_mesh(**args)
    ev, evn, ef = read_obj(out)
    assert (v.dtype, vn.dtype, f.dtype) == (np.float32, np.float32, np.uint32)
    assert v.shape == (65 * 65, 3) and f.shape == (2 * 64 * 64, 3)
    assert np.array_equal(bits(v), bits(ev))
    assert np.array_equal(bits(vn), bits(evn))
    assert np.array_equal(f, ef)


def test_terrain_heights_are_the_meshs_heights():
    z = texfrac.terrain(h=0.8, levels=5, seed=2, sea_level=-0.1)
    v, _, _ = texfrac.terrain_mesh(h=0.8, levels=5, seed=2, sea_level=-0.1)
    assert z.shape == (33, 33) and z.min() == -0.1
    assert np.array_equal(v[:, 1], z.astype(np.float32).ravel())
    # Row j, column i is vertex (i, j): x grows along a row, z down the columns.
    assert np.all(np.diff(v[:33, 0]) > 0) and np.all(v[:33, 2] == v[0, 2])


def test_tiles_equal_the_whole_terrain_and_coarser_levels_subsample():
    rng = np.random.default_rng(11)
    level = 9
    whole = texfrac.terrain(h=0.7, levels=level, seed=5)
    for _ in range(20):
        n, nz = (int(v) for v in rng.integers(1, 80, size=2))
        x0 = int(rng.integers(0, 2**level - n + 1))
        z0 = int(rng.integers(0, 2**level - nz + 1))
        tile = texfrac.terrain_tile(level, x0, z0, n, h=0.7, seed=5, nz=nz)
        assert np.array_equal(bits(tile), bits(whole[z0 : z0 + nz + 1, x0 : x0 + n + 1]))
    fine = texfrac.terrain_tile(14, 1000, -600, 64, h=0.7, seed=5)
    coarse = texfrac.terrain_tile(13, 500, -300, 32, h=0.7, seed=5)
    assert np.array_equal(bits(coarse), bits(fine[::2, ::2]))


def test_neighbouring_root_squares_share_their_edge():
    level, n = 8, 16
    left = texfrac.terrain_tile(level, 2**level - n, 40, n, h=0.6, seed=1)
    right = texfrac.terrain_tile(level, 2**level, 40, n, h=0.6, seed=1)
    assert np.array_equal(bits(left[:, -1]), bits(right[:, 0]))
    assert not np.array_equal(left[:, 0], right[:, -1])


def numpy_variogram(x, lag):
    return np.mean((x[lag:] - x[:-lag]) ** 2)


def test_estimators_agree_with_numpy():
    x = texfrac.fbm(h=0.35, levels=12, seed=3, method="exact")
    h = 0.5 * np.log2(numpy_variogram(x, 2) / numpy_variogram(x, 1))
    assert texfrac.hurst_variogram(x) == pytest.approx(h, rel=1e-12)
    lags = [1, 2, 4, 8, 16]
    for moment, order, m in (
        ("variogram", 2, numpy_variogram),
        ("madogram", 1, lambda x, s: np.mean(np.abs(x[s:] - x[:-s]))),
    ):
        slope = np.polyfit(np.log(lags), np.log([m(x, s) for s in lags]), 1)[0]
        assert texfrac.hurst_fit(x, lags, moment) == pytest.approx(slope / order, rel=1e-10)
    # Lists and other dtypes are converted; strided views are read as they are.
    assert texfrac.hurst_variogram(list(x[::2])) == texfrac.hurst_variogram(x[::2].copy())


def sierpinski_carpet(k: int) -> np.ndarray:
    mask = np.ones((1, 1), bool)
    for _ in range(k):
        hole = np.zeros_like(mask)
        mask = np.block([[mask, mask, mask], [mask, hole, mask], [mask, mask, mask]])
    return mask


def test_box_counting_and_similarity_dimension_of_a_carpet():
    mask = sierpinski_carpet(5)  # 243 x 243
    d, sizes, counts = texfrac.box_counting(mask, sizes=[1, 3, 9, 27])
    assert list(sizes) == [1, 3, 9, 27] and list(counts) == [8**5, 8**4, 8**3, 8**2]
    exact = np.log(8) / np.log(3)
    assert d == pytest.approx(exact, rel=1e-12)
    assert texfrac.similarity_dimension(8, 1 / 3) == pytest.approx(exact, rel=1e-15)
    assert texfrac.similarity_dimension(ratios=[1 / 3] * 8) == pytest.approx(exact, rel=1e-12)
    # Default sides: 1, 2, 4, ... up to a quarter of the side, counted as numpy counts.
    d, sizes, counts = texfrac.box_counting(mask)
    assert list(sizes) == [1, 2, 4, 8, 16, 32]
    for s, c in zip(sizes.tolist(), counts.tolist()):
        padded = np.zeros((-(-243 // s) * s,) * 2, bool)
        padded[:243, :243] = mask
        boxes = padded.reshape(len(padded) // s, s, -1, s).any(axis=(1, 3))
        assert c == boxes.sum()


# (function, arguments, the field named, whether `texfrac` has the same check as a flag)
BAD = [
    (texfrac.fbm, dict(h=1.5, levels=4), "h", ["fbm", "--h=1.5", "--levels=4"]),
    (texfrac.fbm, dict(h=0.5, levels=25), "levels", ["fbm", "--h=0.5", "--levels=25"]),
    (texfrac.fbm, dict(h=0.5, levels=4, sigma=-1.0), "sigma", ["fbm", "--h=0.5", "--levels=4", "--sigma=-1"]),
    (texfrac.fbm, dict(h=0.5, levels=4, method="exact", schedule="paper"), "schedule",
     ["fbm", "--h=0.5", "--levels=4", "--method=exact", "--schedule=paper"]),
    (texfrac.fbm, dict(h=0.5, levels=4, method="spectral"), "method",
     ["fbm", "--h=0.5", "--levels=4", "--method=spectral"]),
    (texfrac.fbm, dict(h=0.5, levels=4, dim=2, method="exact"), "method",
     ["fbm", "--h=0.5", "--levels=4", "--dim=2", "--method=exact"]),
    (texfrac.terrain, dict(h=0.8, levels=13), "levels", ["terrain", "--h=0.8", "--levels=13"]),
    (texfrac.terrain, dict(h=0.8, levels=4, sea_level=float("nan")), "sea_level",
     ["terrain", "--h=0.8", "--levels=4", "--sea-level=NaN"]),
    (texfrac.terrain_mesh, dict(h=0.8, levels=4, size=-2.0), "size", ["terrain", "--h=0.8", "--levels=4", "--size=-2"]),
    (texfrac.fbm, dict(h=0.5, levels=4, method="fast"), "method", None),
    (texfrac.terrain, dict(h=0.8, levels=4, schedule="steep"), "schedule", None),
    (texfrac.terrain_tile, dict(level=33, x0=0, z0=0, n=4, h=0.8), "level", None),
    (texfrac.terrain_tile, dict(level=4, x0=0, z0=0, n=0, h=0.8), "n", None),
    (texfrac.terrain_tile, dict(level=4, x0=2**40, z0=0, n=4, h=0.8), "x0", None),
    (texfrac.terrain, dict(h=0.8, levels=4, threads=0), "threads", None),
    (texfrac.hurst_variogram, dict(x=[1.0, 2.0]), "x", None),
    (texfrac.hurst_fit, dict(x=np.arange(10.0), lags=[2, 2]), "lags", None),
    (texfrac.hurst_fit, dict(x=np.arange(10.0), lags=[1, 10]), "lags", None),
    (texfrac.hurst_fit, dict(x=np.arange(10.0), lags=[1, 2], moment="mean"), "moment", None),
    (texfrac.box_counting, dict(mask=np.ones((4, 4), bool)), "mask", None),
    (texfrac.box_counting, dict(mask=np.ones((9, 9), bool), sizes=[0, 3]), "sizes", None),
    (texfrac.similarity_dimension, dict(pieces=2, ratio=1.5), "ratio", None),
    (texfrac.similarity_dimension, dict(ratios=[0.5, 0.0]), "ratios", None),
    (texfrac.similarity_dimension, dict(pieces=2), "ratios", None),
]


@pytest.mark.parametrize("fn, kwargs, field, cli", BAD, ids=[f"{b[0].__name__}-{b[2]}" for b in BAD])
def test_bad_arguments_raise_with_the_command_lines_message(fn, kwargs, field, cli, tmp_path):
    with pytest.raises(texfrac.ParameterError) as caught:
        fn(**kwargs)
    err = caught.value
    assert err.field == field and isinstance(err, ValueError)
    assert str(err).startswith(f"{field}: ") and err.message == str(err)
    if cli is not None:
        ext = "csv" if cli[0] == "fbm" else "obj"
        done = run_cli(*cli, "--out", str(tmp_path / f"out.{ext}"), check=False)
        assert done.returncode == 2, done.stderr
        assert f"--{field.replace('_', '-')}: {str(err)[len(field) + 2 :]}" in done.stderr


def test_errors_pickle_with_their_attributes():
    with pytest.raises(texfrac.ParameterError) as caught:
        texfrac.fbm(h=0.0, levels=4)
    back = pickle.loads(pickle.dumps(caught.value))
    assert type(back) is texfrac.ParameterError
    assert (back.message, back.field) == (caught.value.message, "h")


def test_the_same_seed_gives_the_same_bits_on_any_thread_count():
    one = texfrac.terrain(h=0.8, levels=9, seed=12, threads=1)
    two = texfrac.terrain(h=0.8, levels=9, seed=12, threads=2)
    assert np.array_equal(bits(one), bits(two))
    spectral = [texfrac.fbm(h=0.4, levels=8, dim=2, method="spectral", threads=t) for t in (1, 2)]
    assert np.array_equal(bits(spectral[0]), bits(spectral[1]))
