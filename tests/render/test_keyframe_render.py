"""A keyframed lid on the GPU: the shader's blend of two keyframes = numpy's at every pose."""

import numpy as np
import pytest

from shvis.bake.keyframes import KeyframeBake, bake_keyframes, hinged_box
from shvis.lighting import synthetic as S
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_sh_mesh
from tests.render.conftest import gpu_matches_cpu, image_diff


@pytest.fixture(scope="module")
def lid():
    mesh, hinge = hinged_box(resolution=10)
    return bake_keyframes(mesh, 1, hinge, [0, 45, 90, 135], lmax=2, rays=64, seed=1)


@pytest.mark.parametrize("path", ["attributes", "texture"])
def test_gpu_blend_equals_the_cpu_interpolation_at_poses_between_keyframes(plotter, lid, path):
    light = S.sun_sky().to_environment(256).project(2)
    ctrl = add_sh_mesh(plotter, lid.at(0), light, keyframes=lid, exposure=-4.0, path=path)
    set_view(plotter, lid.at(60), "iso")
    pictures = []
    for angle in (20.0, 60.0, 60.0, 110.0):  # crossing keyframes re-uploads the two sets
        ctrl.set_pose(angle)
        gpu = gpu_matches_cpu(plotter, ctrl)
        assert gpu.mean() > 5
        pictures.append(gpu)
    assert image_diff(pictures[0], pictures[1])[0] > 1  # the lid moved and its light changed
    assert image_diff(pictures[1], pictures[2])[1] == 0


@pytest.mark.parametrize("path", ["attributes", "texture"])
def test_the_blend_weight_is_the_angle_fraction_on_the_gpu_and_the_cpu(plotter, lid, path):
    """Two keyframes, 0 and 90 degrees, holding one bake's transfer at 0.2 and 1 times: at
    angle a the transfer is ``(0.2 + 0.8 a / 90) T`` (the closed form of linear
    interpolation), so the CPU model's irradiance is that factor times the unblended one,
    and the GPU picture must match the CPU's to one grey level. The light changes fivefold
    between the two: a blend weight 10 % off moves the picture by 3 grey levels at 15
    degrees already (llvmpipe)."""
    transfer = lid.transfer[0]
    scaled = KeyframeBake(
        lid.mesh,
        lid.part,
        lid.hinge,
        np.array([0.0, 90.0]),
        np.stack([0.2 * transfer, transfer]),
        np.stack([lid.ao[0]] * 2),
        np.stack([lid.bent[0]] * 2),
        lid.settings,
    )
    light = S.sun_sky().to_environment(256).project(2)
    plain = add_sh_mesh(plotter, lid.at(0), light)
    unblended = plain.model_irradiance()
    plain.remove()
    ctrl = add_sh_mesh(plotter, scaled.at(0), light, keyframes=scaled, exposure=0.0, path=path)
    set_view(plotter, lid.at(45), "iso")
    for angle in (15.0, 45.0, 75.0):
        ctrl.set_pose(angle)
        factor = 0.2 + 0.8 * angle / 90.0
        np.testing.assert_allclose(
            ctrl.model_irradiance(), factor * unblended, rtol=1e-5, atol=1e-6
        )
        assert gpu_matches_cpu(plotter, ctrl).mean() > 3


def test_posing_a_mesh_without_keyframes_is_refused(plotter, baked_blobs):
    ctrl = add_sh_mesh(plotter, baked_blobs[2], S.sun_sky().to_environment(64).project(2))
    with pytest.raises(ValueError, match="no keyframes"):
        ctrl.set_pose(10.0)
    assert np.isfinite(ctrl.pose)
