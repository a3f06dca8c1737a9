"""texfrac.dask: terrains as dask arrays of tiles, computed by worker processes into a
Zarr store, bit for bit the single-process terrain."""

from __future__ import annotations

import numpy as np
import pytest
import zarr

import texfrac
import texfrac.dask as tdask

distributed = pytest.importorskip("distributed")


def same_bits(a, b) -> bool:
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def test_worker_processes_write_the_single_process_terrain(tmp_path):
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster):
        stored = tdask.write_terrain(tmp_path / "t.zarr", h=0.8, levels=12, seed=3, chunk=1024)
        assert stored.shape == (4097, 4097) and stored.chunks == (1024, 1024)
        assert same_bits(stored[:], texfrac.terrain(h=0.8, levels=12, seed=3))
    assert stored.attrs["levels"] == 12 and stored.attrs["seed"] == 3
    assert stored.attrs["window"] == [0, 0, 4096, 4096]
    reopened = zarr.open_array(tmp_path / "t.zarr", mode="r")
    assert same_bits(reopened[4000:, :100], stored[4000:, :100])


@pytest.mark.parametrize("chunk", [100, 128, 513])
def test_any_chunk_size_gives_the_same_array(chunk):
    # 513 vertices a side: chunks of 128 leave a last one a vertex wide.
    whole = texfrac.terrain(h=0.6, levels=9, seed=4, schedule="exact")
    a = tdask.terrain_array(h=0.6, levels=9, seed=4, schedule="exact", chunk=chunk)
    assert a.chunks[0][-1] == 513 - chunk * (513 // chunk) or a.chunks[0][-1] == chunk
    assert same_bits(a.compute(scheduler="threads"), whole)


def test_a_window_far_out_at_a_deep_level_is_the_tile_of_that_window():
    window = (-(5 << 20) + 77, (3 << 20) - 123, 300, 200)
    a = tdask.terrain_array(h=0.7, levels=20, window=window, chunk=64, seed=2)
    assert a.shape == (201, 301)
    tile = texfrac.terrain_tile(20, window[0], window[1], 300, nz=200, h=0.7, seed=2)
    assert same_bits(a.compute(scheduler="threads"), tile)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(h=1.5, levels=8), "h"),
        (dict(h=0.8, levels=33), "levels"),
        (dict(h=0.8, levels=8, chunk=1), "chunk"),
        (dict(h=0.8, levels=8, schedule="steep"), "schedule"),
        (dict(h=0.8, levels=8, window=(0, 0, 0, 10)), "window"),
    ],
)
def test_bad_parameters_raise_before_any_task_is_built(kwargs, field):
    with pytest.raises(texfrac.ParameterError) as caught:
        tdask.terrain_array(**kwargs)
    assert caught.value.field == field


def test_a_store_is_not_overwritten_unless_asked(tmp_path):
    store = tmp_path / "t.zarr"
    tdask.write_terrain(store, h=0.8, levels=5, chunk=16)
    with pytest.raises(Exception, match="exist|contain"):
        tdask.write_terrain(store, h=0.8, levels=5, chunk=16, seed=1)
    again = tdask.write_terrain(store, h=0.8, levels=5, chunk=16, seed=1, overwrite=True)
    assert same_bits(again[:], texfrac.terrain(h=0.8, levels=5, seed=1))
