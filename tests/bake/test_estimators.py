"""The complement estimator against the plain one: exact where unblocked, unbiased, quieter.

Oracles, none taken from the bake's code:

* the clamped cosine's Funk-Hecke factors ``A_l = pi, 2 pi / 3, pi / 4, 0, -pi / 24``
  (Ramamoorthi & Hanrahan 2001): an unoccluded vertex has ``T_lm = (A_l / pi) Y_lm(n)``,
  AO 1 and bent normal ``n`` -- every vertex of a convex mesh;
* a plain bake at 16384 rays: both estimators' seed averages must close in on it as
  ``1 / sqrt(seeds)`` (unbiased), which a wrong sign or a lost term does not;
* the plain estimator's own seed-to-seed spread, measured on the same rays.
"""

import numpy as np
import pytest
import pyvista as pv

from shvis.bake import BakedMesh, bake
from shvis.mesh import generate as G
from shvis.mesh import prepare_mesh
from shvis.sh import eval_basis

#: Funk-Hecke factors of max(0, cos) for bands 0..4 (closed form, Ramamoorthi & Hanrahan).
CLAMPED_COSINE_A = np.array([np.pi, 2 * np.pi / 3, np.pi / 4, 0.0, -np.pi / 24])
LMAX = 4
SCHEMES = ("stratified", "fibonacci")


def arrays(mesh, **settings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Transfer, AO and bent normals of a bake, float64."""
    b = BakedMesh.from_polydata(bake(mesh, **settings))
    return tuple(np.asarray(a, np.float64) for a in (b.transfer, b.ao, b.bent_normal))


def unoccluded_transfer(normals: np.ndarray) -> np.ndarray:
    """``(A_l / pi) Y_lm(n)`` for bands 0..4, (N, 25)."""
    l = np.repeat(np.arange(LMAX + 1), 2 * np.arange(LMAX + 1) + 1)
    return eval_basis(normals, LMAX) * CLAMPED_COSINE_A[l] / np.pi


@pytest.fixture(scope="module")
def sphere():
    return prepare_mesh(pv.Sphere(theta_resolution=24, phi_resolution=24))


@pytest.fixture(scope="module")
def blob():
    """Cavities: most vertices see a few blocked rays, some many."""
    return G.blob(400, seed=2)


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("rays", [16, 64, 256])
def test_a_convex_mesh_bakes_to_its_closed_form(sphere, rays, scheme):
    normals = np.asarray(sphere.point_data["Normals"], np.float64)
    expected = unoccluded_transfer(normals)
    transfer, ao, bent = arrays(
        sphere, lmax=LMAX, mode="shadowed", rays=rays, scheme=scheme, estimator="complement"
    )
    assert np.abs(transfer - expected).max() <= 1e-6  # float32 storage: ~3e-8
    assert np.all(ao == 1.0)
    assert np.abs(bent - normals).max() <= 1e-6
    # the plain estimator on the same rays carries the pattern's error (> 1e-3 here)
    plain, _, plain_bent = arrays(
        sphere, lmax=LMAX, mode="shadowed", rays=rays, scheme=scheme, estimator="plain"
    )
    assert np.abs(plain - expected).max() > 1e-3 and np.abs(plain_bent - normals).max() > 1e-3


@pytest.mark.parametrize("mode", ["interreflected", "unshadowed+ao"])
def test_the_other_traced_modes_are_exact_on_a_convex_mesh(sphere, mode):
    """No ray hits anything: no bounce light, AO 1, bent normal = normal."""
    normals = np.asarray(sphere.point_data["Normals"], np.float64)
    transfer, ao, bent = arrays(sphere, lmax=LMAX, mode=mode, rays=16, estimator="complement")
    assert np.abs(transfer - unoccluded_transfer(normals)).max() <= 1e-6
    assert np.all(ao == 1.0) and np.abs(bent - normals).max() <= 1e-6


def test_a_dead_vertex_gets_zeros(sphere):
    """A zero normal (a vertex of degenerate faces only) has no closed form to start from."""
    mesh = sphere.copy()
    mesh.point_data["Normals"][7] = 0.0
    transfer, ao, bent = arrays(mesh, lmax=LMAX, mode="shadowed", rays=16)
    assert not transfer[7].any() and ao[7] == 0.0 and not bent[7].any()
    assert np.all(ao[np.arange(len(ao)) != 7] == 1.0)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_complement_ao_is_the_plain_ao(blob, scheme):
    """``1 - (1/N) sum (1 - V_k) = (1/N) sum V_k``: the pattern integrates 1 exactly."""
    _, ao, _ = arrays(blob, lmax=2, rays=32, scheme=scheme, estimator="complement")
    _, plain, _ = arrays(blob, lmax=2, rays=32, scheme=scheme, estimator="plain")
    assert ao.min() < 0.5  # there is occlusion
    np.testing.assert_allclose(ao, plain, rtol=0, atol=1e-6)


@pytest.mark.parametrize(
    ("mode", "scheme"),
    [
        ("shadowed", "stratified"),
        ("shadowed", "fibonacci"),
        ("interreflected", "stratified"),
        ("unshadowed+ao", "fibonacci"),
    ],
)
def test_both_estimators_average_to_a_high_ray_bake(blob, mode, scheme):
    """Unbiased: the mean of ``S`` seeds is ``sqrt(S)`` times closer than one seed.

    16 seeds at 16 rays against a 16384-ray plain bake. Each seed's pattern (jittered
    cells, or a Cranley-Patterson shift of the Fibonacci lattice) and twists are random, so
    for an unbiased estimator the RMS error of the seed mean is 1/4 of a single seed's plus
    the reference's own noise (16384 rays: at most 1/32 of the plain 16-ray spread) --
    measured 0.22 to 0.29 here for every quantity of both estimators. 0.4 refuses a bias of
    0.31 single-seed RMS errors or more; the complement's are 4 to 7 times smaller than the
    plain one's, so a bias of 1 % of its rays' worth shows.
    """
    seeds, rays = 16, 16
    ref = arrays(blob, lmax=LMAX, mode=mode, rays=16384, seed=99, estimator="plain")
    # the transfer of unshadowed+ao is the closed form, no rays: nothing to average
    quantities = {"transfer": 0, "AO": 1, "bent": 2}
    if mode == "unshadowed+ao":
        del quantities["transfer"]
    means, single = {}, {}
    for estimator in ("complement", "plain"):
        runs = [
            arrays(
                blob, lmax=LMAX, mode=mode, rays=rays, seed=s, scheme=scheme, estimator=estimator
            )
            for s in range(seeds)
        ]
        for name, k in quantities.items():
            x = np.array([r[k] for r in runs])
            one = np.sqrt(np.mean((x - ref[k]) ** 2))
            averaged = np.sqrt(np.mean((x.mean(axis=0) - ref[k]) ** 2))
            assert averaged <= 0.4 * one, (estimator, name, averaged / one)
            means[estimator, name], single[estimator, name] = x.mean(axis=0), one
    # and the two seed means agree with each other: each is ~1/4 of a single seed off
    for name in quantities:
        apart = np.sqrt(np.mean((means["complement", name] - means["plain", name]) ** 2))
        assert apart <= 0.4 * single["plain", name], (name, apart / single["plain", name])


def spreads(mesh, rays: int, scheme: str, seeds: int = 8) -> dict[str, np.ndarray]:
    """RMS over vertices of the seed-to-seed standard deviation: (transfer, bent) per estimator."""
    out = {}
    for estimator in ("complement", "plain"):
        runs = [
            arrays(mesh, lmax=LMAX, rays=rays, seed=s, scheme=scheme, estimator=estimator)
            for s in range(seeds)
        ]
        out[estimator] = np.array(
            [np.sqrt(np.array([r[k] for r in runs]).var(axis=0, ddof=1).mean()) for k in (0, 2)]
        )
    return out


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("rays", [16, 64, 256])
def test_complement_noise_is_under_half_the_plain_on_a_self_shadowing_blob(blob, rays, scheme):
    """Transfer spread ratio measured 0.14 / 0.17 / 0.22 (stratified, 16 / 64 / 256 rays)
    and 0.24 / 0.29 / 0.35 (Fibonacci); bent normals 0.29 / 0.31 / 0.46 and 0.44 / 0.39 /
    0.57 -- bound at 0.5 for the transfer, 0.6 for the bent normals at up to 64 rays.
    The advantage shrinks with rays: the pattern's error on the smooth unoccluded part, the
    part the complement removes, falls faster than the error at the shadows' edges."""
    s = spreads(blob, rays, scheme)
    ratio = s["complement"] / s["plain"]
    assert ratio[0] <= 0.5, ratio
    if rays <= 64:
        assert ratio[1] <= 0.6, ratio


@pytest.mark.parametrize("scheme", SCHEMES)
def test_complement_noise_on_the_demo_scene(scheme):
    """The blob on its ground: transfer spread ratio measured 0.61 (stratified) and 0.70
    (Fibonacci) at 64 rays -- not half: where the blob nearly touches the ground most rays
    are blocked, and there the complement (which subtracts the many) is noisier than the
    plain sum over the few free rays (AO < 0.5: ratio 1.0 to 1.3). Bound 0.8."""
    s = spreads(G.demo_scene(1500), 64, scheme)
    ratio = s["complement"] / s["plain"]
    assert ratio[0] <= 0.8, ratio
