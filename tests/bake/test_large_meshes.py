"""What large bakes stand on: the generated 10M-vertex-capable torus, chunked closed forms,
and the memory probe's sampler."""

import time

import numpy as np

from shvis.bake.closed_form import closed_form_transfer, unshadowed_transfer
from shvis.bench.memory_probe import AnonSampler, status_bytes
from shvis.mesh import generate as G


def test_large_torus_is_closed_and_its_normals_are_vtks():
    torus = G.large_torus(30_000)
    assert abs(torus.n_points - 30_000) < 1000 and torus.n_cells == 2 * torus.n_points
    edges = torus.extract_feature_edges(
        boundary_edges=True, feature_edges=False, manifold_edges=False, non_manifold_edges=True
    )
    assert edges.n_cells == 0
    vtk = torus.compute_normals(point_normals=True, cell_normals=False, split_vertices=False)
    cos = np.einsum("ij,ij->i", torus.point_data["Normals"], vtk.point_data["Normals"])
    assert np.percentile(cos, 1) > 0.999  # same direction: outward, winding counter-clockwise


def test_the_chunked_closed_form_is_the_closed_form(tmp_path):
    normals = np.random.default_rng(0).normal(size=(1000, 3))
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    normals[7] = 0.0  # a dead vertex
    whole = unshadowed_transfer(normals, 4)[0].astype(np.float32)
    for scratch in (None, tmp_path):
        np.testing.assert_array_equal(closed_form_transfer(normals, 4, scratch, rows=37), whole)


def test_the_sampler_sees_an_allocation_come_and_go():
    sampler = AnonSampler(interval=0.005)
    sampler.start()
    before = status_bytes("RssAnon")
    block = np.ones(50_000_000)  # 400 MB, touched
    deadline = time.monotonic() + 30  # no timing asserted: only no hang if it never sees it
    while sampler.peak < before + 350e6 and time.monotonic() < deadline:
        time.sleep(0.01)
    del block
    assert sampler.stop() >= before + 350e6
    assert status_bytes("RssAnon") < before + 100e6
