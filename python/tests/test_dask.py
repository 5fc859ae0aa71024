"""Past one machine: metamer.dask on a local dask.distributed cluster gives what one in-memory
call gives, block by block, with the status counts summed over the blocks."""

from __future__ import annotations

import numpy as np
import pytest

import metamer

da = pytest.importorskip("dask.array")
distributed = pytest.importorskip("distributed")
import metamer.dask  # noqa: E402  (after the skip: the helper needs dask)

PHOTO = dict(rgb_space="srgb", mode="reflectance:d65", constraints="box:0,1")


@pytest.fixture(scope="module")
def client():
    """Two worker processes of one thread each, as a cluster of two machines would be."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as c:
            yield c


def test_a_batch_on_a_cluster_is_the_in_memory_batch(client):
    rgb = np.random.default_rng(11).uniform(0.0, 1.2, (4000, 3))
    rgb[7] = np.nan
    x = da.from_array(rgb, chunks=(700, 3))
    r = metamer.dask.reconstruct(x, mode="reflectance:d65", constraints="box:0,1",
                                 keep=("values", "status", "residual"), dtype=np.float32)
    assert sorted(r) == ["residual", "status", "values"]
    assert r["values"].chunks[0] == x.chunks[0] and r["values"].shape == (4000, 81)
    values, status, residual = client.compute([r["values"], r["status"], r["residual"]], sync=True)
    whole = metamer.reconstruct(rgb, mode="reflectance:d65", constraints="box:0,1",
                                dtype=np.float32)
    assert np.array_equal(values, whole.values, equal_nan=True)
    assert np.array_equal(residual, whole.residual, equal_nan=True)
    assert status.tolist() == whole.status.tolist()
    counts = metamer.dask.counts(r["status"])
    assert counts == whole.counts
    assert counts["invalid"] == 1 and counts["infeasible"] > 0 and sum(counts.values()) == 4000


def test_an_image_in_tiles_on_a_cluster_is_the_in_memory_image(client):
    image = (np.random.default_rng(12).integers(0, 8, (90, 70, 3)) * 36).astype(np.uint8)
    tiles = da.from_array(image, chunks=(40, 30, 3))
    r = metamer.dask.reconstruct(tiles, keep=None, **PHOTO)
    computed = dict(zip(r, client.compute(list(r.values()), sync=True)))
    whole = metamer.reconstruct(image, **PHOTO)
    for name, value in computed.items():
        expected = getattr(whole, name)
        assert value.shape == expected.shape, name
        if name == "elapsed_s":
            continue  # (each block's own clock)
        if value.dtype.kind == "U":
            assert value.tolist() == expected.tolist(), name
        else:
            assert np.array_equal(value, expected, equal_nan=True), name
    assert metamer.dask.counts(r["status"]) == whole.counts


def test_bad_arguments_fail_before_any_worker_runs():
    x = da.from_array(np.zeros((10, 3)), chunks=(5, 3))
    with pytest.raises(ValueError, match="unknown column"):
        metamer.dask.reconstruct(x, keep=("nope",))
    with pytest.raises(TypeError, match="takes a dask.array"):
        metamer.dask.reconstruct(np.zeros((10, 3)))
    with pytest.raises(ValueError, match="unknown solver|solver"):
        metamer.dask.reconstruct(x, solver="nope")
