"""Baking on a real Dask LocalCluster (worker processes): the local bake, bit for bit."""

import os
import signal

import numpy as np
import pytest
from distributed import Client, LocalCluster

from shvis.bake import BakeCancelled, bake, bake_cached
from shvis.bake import distributed as D
from shvis.bake.cache import load_baked
from shvis.bake.distributed import task_ranges
from shvis.bake.ray_plan import chunk_size
from shvis.mesh import generate as G

FIELDS = ("sh_transfer", "ao", "bent_normal")


@pytest.fixture(scope="module")
def client():
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as c,
    ):
        yield c


@pytest.fixture(scope="module")
def mesh():
    return G.blob(12_000, seed=2)


@pytest.fixture(autouse=True)
def small_tasks(monkeypatch):
    """One bake chunk per task: several tasks per bake, finishing in any order."""
    monkeypatch.setattr(D, "CHUNKS_PER_TASK", 1)


def assert_same_bake(a, b):
    for name in FIELDS:
        np.testing.assert_array_equal(np.asarray(a[name]), np.asarray(b[name]), err_msg=name)


def test_tasks_are_whole_local_chunks():
    ranges = task_ranges(100_000, 256, chunks_per_task=3)
    step = 3 * chunk_size(256)
    assert all(start % chunk_size(256) == 0 for start, _ in ranges)
    assert ranges[0] == (0, step) and ranges[-1][1] == 100_000
    assert sum(stop - start for start, stop in ranges) == 100_000


@pytest.mark.parametrize("mode", ["shadowed", "unshadowed+ao"])
def test_the_dask_bake_equals_the_local_bake_bit_for_bit(client, mesh, mode):
    local = bake(mesh, 4, mode, 64, seed=5)
    assert_same_bake(bake(mesh, 4, mode, 64, seed=5, client=client), local)


def test_the_same_bake_again_and_again_on_one_client(client, mesh):
    """Each bake has keys of its own: the last one's release cannot take this one's data."""
    local = bake(mesh, 4, "shadowed", 32, seed=7)
    for _ in range(4):
        assert_same_bake(bake(mesh, 4, "shadowed", 32, seed=7, client=client), local)


def test_a_worker_killed_mid_bake_changes_nothing(client, mesh):
    local = bake(mesh, 4, "shadowed", 128, seed=1)
    pids = list(client.run(os.getpid).values())
    killed = []

    def progress(done, total):
        if not killed and done < total:
            os.kill(pids[0], signal.SIGKILL)  # the nanny restarts it; its tasks run again
            killed.append(done)

    distributed = bake(mesh, 4, "shadowed", 128, seed=1, client=client, progress=progress)
    assert killed
    assert_same_bake(distributed, local)
    client.wait_for_workers(2, timeout=60)


def test_a_cancelled_distributed_bake_writes_no_file(client, mesh, tmp_path):
    out = tmp_path / "blob.vtp"
    with pytest.raises(BakeCancelled):
        bake_cached(mesh, out, lmax=4, rays=64, client=client, cancel=lambda: True)
    assert not list(tmp_path.iterdir())


def test_interreflection_is_refused_on_dask(client, mesh):
    with pytest.raises(ValueError, match="locally"):
        bake(mesh, 2, "interreflected", 16, client=client)


@pytest.mark.slow
def test_the_cli_with_two_workers_writes_the_same_transfer(tmp_path):
    from shvis.cli import main

    path = tmp_path / "blob.ply"
    G.blob(4000, seed=3).save(path)
    assert main(["bake", str(path), "-o", str(tmp_path / "dask.vtp"), "--workers", "2"]) == 0
    assert main(["bake", str(path), "-o", str(tmp_path / "local.vtp")]) == 0
    assert_same_bake(load_baked(tmp_path / "dask.vtp"), load_baked(tmp_path / "local.vtp"))
    assert main(["bake", str(path), "--workers", "2", "--scheduler", "tcp://x:1"]) == 2


@pytest.mark.parametrize("mode", ["shadowed", "unshadowed+ao"])
def test_memory_mapped_results_are_the_bake_bit_for_bit(client, mesh, mode, tmp_path):
    local = bake(mesh, 4, mode, 64, seed=5)
    for where, c in (("local", None), ("dask", client)):
        scratch = tmp_path / where
        mapped = bake(mesh, 4, mode, 64, seed=5, client=c, scratch=scratch)
        assert_same_bake(mapped, local)
        files = ("transfer", "ao", "bent")  # BakeArrays' scratch files, in FIELDS' order
        for k, (name, file) in enumerate(zip(FIELDS, files, strict=True)):
            # the mesh's arrays are the files, not copies
            on_disk = np.load(scratch / f"{file}.npy", mmap_mode="r+")
            on_disk[0] = 100.0 + k
            on_disk.flush()
            assert np.all(np.asarray(mapped[name])[0] == 100.0 + k), name


@pytest.mark.slow
def test_the_cli_maps_a_large_bake_and_leaves_no_scratch(tmp_path, monkeypatch, capsys):
    import shvis.cli
    from shvis.cli import main

    path = tmp_path / "blob.ply"
    G.blob(4000, seed=3).save(path)
    assert main(["bake", str(path), "-o", str(tmp_path / "plain.vtp")]) == 0
    monkeypatch.setattr(shvis.cli, "MEMORY_MAPPED_VERTICES", 1000)
    assert main(["bake", str(path), "-o", str(tmp_path / "mapped.vtp"), "--workers", "2"]) == 0
    assert "memory-mapped" in capsys.readouterr().out
    assert_same_bake(load_baked(tmp_path / "mapped.vtp"), load_baked(tmp_path / "plain.vtp"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blob.ply", "mapped.vtp", "plain.vtp"]
