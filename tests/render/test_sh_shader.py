"""The GPU path against the CPU reference, rotations, orientation and recompilation."""

import numpy as np
import pytest
import pyvista as pv
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_OBJECT

from shvis.bake import bake, prepare_mesh
from shvis.bake import generate as G
from shvis.lighting import synthetic as S
from shvis.lighting.tonemap import to_uint8, tonemap
from shvis.render.scene import set_view
from shvis.render.sh_actor import SHWarning, add_sh_mesh
from shvis.render.shaders import render_shader
from shvis.render.skybox import Skybox
from shvis.sh.euler import axis_rotation
from tests.render.conftest import image_diff, shot

SKY = S.sun_sky()


@pytest.mark.parametrize(
    "lmax, path",
    [(2, "attributes"), (4, "attributes"), (6, "attributes"), (10, "texture"), (4, "texture")],
)
def test_gpu_equals_cpu_reference(plotter, baked_blobs, lmax, path):
    """Shader dot product + GLSL tonemap vs shade() + Python tonemap as vertex colours."""
    light = SKY.to_environment(256).project(lmax)
    ctrl = add_sh_mesh(plotter, baked_blobs[lmax], light, exposure=-4.0, path=path)
    set_view(plotter, baked_blobs[lmax], "iso")
    gpu = shot(plotter)
    ctrl.set_display(mode="cpu_reference")
    cpu = shot(plotter)
    mean, worst = image_diff(gpu, cpu)
    assert gpu.mean() > 10  # something is drawn
    assert mean <= 1.0 and worst <= 4


def test_rotating_object_and_environment_together_changes_nothing(plotter, baked_blobs):
    env = SKY.to_environment(256)
    baked = baked_blobs[4]
    R = axis_rotation("y", 0.8) @ axis_rotation("x", 0.3)
    ctrl = add_sh_mesh(plotter, baked, env.project(4), exposure=-4.0)
    set_view(plotter, baked, "+z")
    before = shot(plotter)
    # turn the object by R and the environment by R: the camera sees a turned object,
    # so turn the camera as well -- every pixel must then match
    ctrl.set_light(env.rotated(R).project(4))
    ctrl.set_rotation(R)
    cam = plotter.camera
    pos, focal, up = (np.asarray(v) for v in (cam.position, cam.focal_point, cam.up))
    plotter.camera_position = [tuple(R @ pos), tuple(R @ focal), tuple(R @ up)]
    after = shot(plotter)
    mean, _ = image_diff(before, after)
    assert mean < 0.5


def test_half_turn_of_the_environment_swaps_the_lit_sides(plotter):
    sphere = bake(G.blob(3000, seed=0, cavities=0), 4, "unshadowed")
    env = (S.constant(0.05) + S.cap((1, 0, 0), 20, 30.0)).to_environment(256)
    ctrl = add_sh_mesh(plotter, sphere, env.project(4), exposure=-2.0)
    set_view(plotter, sphere, "+z")  # +X is to the right of the image
    img = shot(plotter).astype(float).sum(axis=2)
    w = img.shape[1]
    assert img[:, w // 2 :].sum() > 2 * img[:, : w // 2].sum()
    ctrl.set_light(env.rotated(axis_rotation("y", np.pi)).project(4))
    img = shot(plotter).astype(float).sum(axis=2)
    assert img[:, : w // 2].sum() > 2 * img[:, w // 2 :].sum()


def test_uniform_changes_do_not_recompile(plotter, baked_blobs):
    baked = baked_blobs[4]
    ctrl = add_sh_mesh(plotter, baked, SKY.to_environment(128).project(4))
    set_view(plotter, baked, "iso")
    seen = []

    @calldata_type(VTK_OBJECT)
    def on_update(caller, event, program):
        seen.append((program.GetHandle(), program.GetVertexShader().GetSource()))

    ctrl.mapper.AddObserver("UpdateShaderEvent", on_update)
    shot(plotter)

    def program():
        assert seen, "the mapper did not report its shader program"
        return seen[-1]

    first = program()
    for kwargs in (
        {"exposure": 2.0},
        {"mode": "band:2"},
        {"mode": "coeff:5"},
        {"mode": "ao"},
        {"operator": "filmic"},
        {"gamma": 2.2},
        {"sh_scale": 0.5},
        {"ao_exponent": 1.0},
        {"albedo": (0.2, 0.5, 0.9)},
    ):
        n_before = len(seen)
        ctrl.set_display(**kwargs)
        assert len(seen) > n_before  # it did render
        assert program() == first, kwargs
    ctrl.set_rotation(axis_rotation("z", 0.4))
    assert program() == first
    # the check can fail: a new replacement does rebuild the program
    ctrl.actor.GetShaderProperty().AddFragmentShaderReplacement(
        "//VTK::Light::Dec", True, "//VTK::Light::Dec\n// changed\n", False
    )
    plotter.render()
    assert program() != first


def test_display_modes_change_the_picture(plotter, baked_blobs):
    baked = baked_blobs[4]
    ctrl = add_sh_mesh(plotter, baked, SKY.to_environment(128).project(4), exposure=-4.0)
    set_view(plotter, baked, "iso")
    shots = {}
    for mode in ("sh_ao", "sh", "ao", "band:0", "band:1", "coeff:2", "cpu_reference"):
        ctrl.set_display(mode=mode)
        shots[mode] = shot(plotter)
    assert image_diff(shots["band:0"], shots["band:1"])[0] > 2
    assert image_diff(shots["ao"], shots["sh_ao"])[0] > 2
    ao = shots["ao"].astype(int)
    assert np.abs(ao[..., 0] - ao[..., 2]).max() <= 1  # AO is grey


def test_bad_input(plotter, blob_mesh, baked_blobs):
    with pytest.raises(ValueError, match="bake it first"):
        add_sh_mesh(plotter, blob_mesh, np.zeros((9, 3)))
    with pytest.warns(SHWarning, match="clamped to 2"):
        add_sh_mesh(plotter, baked_blobs[2], np.zeros((25, 3)), lmax=4)
    with pytest.warns(SHWarning, match="bake has lmax 4, light lmax 2"):
        ctrl = add_sh_mesh(plotter, baked_blobs[4], np.zeros((9, 3)))
    assert ctrl.lmax == 2
    with pytest.raises(ValueError, match="unknown display mode"):
        ctrl.set_display(mode="wireframe")
    with pytest.raises(ValueError, match="band must be <= 2"):
        ctrl.set_display(mode="band:3")
    with pytest.raises(ValueError, match="use path='texture'"):
        add_sh_mesh(plotter, baked_blobs[10], np.zeros((121, 3)), path="attributes")


def test_shader_templates_fail_on_missing_and_unused_keys():
    with pytest.raises(KeyError, match="missing"):
        render_shader("sh_vertex_dec.glsl", inputs="")
    with pytest.raises(KeyError, match="unused"):
        render_shader("sh_fragment_dec.glsl", extra="1")


def test_orientation_sun_at_plus_x_lights_the_plus_x_side(plotter):
    sphere = bake(prepare_mesh(pv.Sphere(theta_resolution=40, phi_resolution=40)), 4, "unshadowed")
    env = (S.constant(0.02) + S.cap((1, 0, 0), 10, 200.0)).to_environment(256)
    add_sh_mesh(plotter, sphere, env.project(4), exposure=-3.0)
    set_view(plotter, sphere, "+y")  # looking down -Y with up -Z: +X is to the right
    img = shot(plotter).astype(float).sum(axis=2)
    w = img.shape[1]
    assert img[:, 3 * w // 4 :].sum() > 3 * img[:, : w // 4].sum()


def bright_centroid(img):
    rows, cols = np.nonzero(img > 0.9 * img.max())
    return rows.mean(), cols.mean()


def test_skybox_shows_the_sun_where_a_camera_looking_along_plus_x_sees_it(plotter):
    env = (S.gradient() + S.cap((1, 0, 0), 6, 60.0)).to_environment(512)
    Skybox(plotter, env, exposure=-2.0)
    plotter.camera_position = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    img = shot(plotter).astype(float).sum(axis=2)
    row, col = bright_centroid(img)
    assert abs(row - img.shape[0] / 2) < 3 and abs(col - img.shape[1] / 2) < 3
    # and its colour is the Python tonemap of the map's radiance there
    expected = to_uint8(tonemap(env.radiance(np.array([[1.0, 0.0, 0.0]])), -2.0))[0]
    got = shot(plotter)[img.shape[0] // 2, img.shape[1] // 2]
    assert np.abs(got.astype(int) - expected).max() <= 2


def test_skybox_follows_the_environment_rotation(plotter):
    env = (S.gradient() + S.cap((1, 0, 0), 6, 60.0)).to_environment(512)
    sky = Skybox(plotter, env.rotated(axis_rotation("y", np.pi / 2)), exposure=-2.0)
    # Ry(90) takes +X to -Z: look along -Z
    plotter.camera_position = [(0, 0, 0), (0, 0, -1), (0, 1, 0)]
    img = shot(plotter).astype(float).sum(axis=2)
    row, col = bright_centroid(img)
    assert abs(row - img.shape[0] / 2) < 3 and abs(col - img.shape[1] / 2) < 3
    sky.set_orientation(np.eye(3))
    assert shot(plotter).astype(float).sum(axis=2).max() < img.max() * 0.8
