"""Small baked meshes shared by the export tests (seconds to bake)."""

import pytest

from shvis.bake import bake
from shvis.bake.cache import save_baked
from shvis.lighting.report import load_environment
from shvis.mesh.generate import ball, blob


@pytest.fixture(scope="session")
def sky():
    return load_environment("sky")


@pytest.fixture(scope="session")
def shadowed_vtp(tmp_path_factory):
    """A cavity blob (about 1500 vertices) baked shadowed at lmax 2 (9 coefficients: 3 vec4s,
    the last one padded), 32 rays."""
    path = tmp_path_factory.mktemp("bakes") / "blob-shadowed.vtp"
    return save_baked(bake(blob(1500, seed=7), lmax=2, mode="shadowed", rays=32), path)


@pytest.fixture(scope="session")
def ao_vtp(tmp_path_factory):
    """The same blob baked unshadowed+ao at lmax 3 (16 coefficients: 4 full vec4s)."""
    path = tmp_path_factory.mktemp("bakes") / "blob-ao.vtp"
    return save_baked(bake(blob(1500, seed=7), lmax=3, mode="unshadowed+ao", rays=32), path)


@pytest.fixture(scope="session")
def ball_vtp(tmp_path_factory):
    """A convex ball: no ray of it is ever blocked, so its lights' shadows are exact."""
    path = tmp_path_factory.mktemp("bakes") / "ball.vtp"
    return save_baked(bake(ball(1.0, resolution=24), lmax=2, mode="shadowed", rays=16), path)
