"""The GPU path against the CPU reference, rotations, orientation and recompilation."""

import numpy as np
import pytest
import pyvista as pv
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_OBJECT

from shvis.bake import bake
from shvis.lighting import synthetic as S
from shvis.lighting.tonemap import CameraResponse, to_uint8, tonemap
from shvis.mesh import generate as G
from shvis.mesh import prepare_mesh
from shvis.render.gl import GLLimits, ShaderError, render_checked
from shvis.render.gpu_budget import check_gpu_fit, max_gpu_lmax
from shvis.render.scene import set_view
from shvis.render.sh_actor import SHWarning, add_sh_mesh
from shvis.render.shaders import render_shader
from shvis.render.skybox import Skybox
from shvis.sh.euler import axis_rotation
from shvis.shading.display import DisplayState
from shvis.shading.shade import display_colors
from tests.render.conftest import MEAN_GREY_LEVELS, WORST_GREY_LEVELS, image_diff, shot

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
    assert mean <= MEAN_GREY_LEVELS and worst <= WORST_GREY_LEVELS, (mean, worst)


def gamma_camera(gamma, k=256):
    """A response curve g(z) = ln((z / (K-1))^gamma): a camera that encodes x^(1/gamma)."""
    z = np.arange(1, k + 1) / k
    return CameraResponse(np.repeat(gamma * np.log(z)[:, None], 3, axis=1), name="test")


def cpu_shot(plotter, ctrl, state):
    """The CPU reference of ``state`` drawn by plain VTK as vertex colours, GPU mesh hidden."""
    mesh = pv.PolyData(ctrl.baked.points, ctrl.baked.faces)
    mesh["rgb"] = display_colors(ctrl.baked, ctrl.local_light(), state)
    actor = plotter.add_mesh(mesh, scalars="rgb", rgb=True, lighting=False, reset_camera=False)
    actor.SetUserMatrix(ctrl.actor.GetUserMatrix())
    ctrl.actor.SetVisibility(False)
    img = shot(plotter)
    plotter.remove_actor(actor)
    ctrl.actor.SetVisibility(True)
    return img


@pytest.fixture(scope="module")
def blob_bakes(blob_mesh):
    return {
        mode: bake(blob_mesh, 4, mode, 64, scheme="fibonacci")
        for mode in ("unshadowed+ao", "shadowed")
    }


@pytest.mark.parametrize("bake_mode", ["unshadowed+ao", "shadowed"])
@pytest.mark.parametrize("mode", ["sh", "sh_ao", "bent", "ao", "band:1", "coeff:2"])
def test_every_gpu_mode_equals_its_cpu_formula(plotter, blob_bakes, bake_mode, mode):
    """Each shader mode against numpy's evaluation of the same formula, after turning
    the object and with a scale, an albedo and an AO exponent that are not 1."""
    baked = blob_bakes[bake_mode]
    light = SKY.to_environment(256).project(4)
    ctrl = add_sh_mesh(plotter, baked, light, mode=mode, exposure=-3.0, sh_scale=1.7)
    ctrl.set_display(albedo=(0.9, 0.6, 0.3), ao_exponent=1.6)
    ctrl.set_rotation(axis_rotation("y", 0.7) @ axis_rotation("x", -0.4))
    set_view(plotter, baked, "iso")
    gpu = shot(plotter)
    cpu = cpu_shot(plotter, ctrl, ctrl.state)
    mean, worst = image_diff(gpu, cpu)
    assert gpu.mean() > 5  # something is drawn
    assert mean <= 0.05 and worst <= 1  # float32 on the GPU: one grey level at most


@pytest.mark.parametrize(
    "changes",
    [
        {"gamma": 2.2, "operator": "linear"},
        {"gamma": 1.8, "operator": "filmic"},
        {"operator": "linear"},
        {"ao_exponent": 1.0},
        {"ao_exponent": 2.5},
        {"ao_exponent": 0.0},
        {"mode": "bent", "ao_exponent": 3.0, "gamma": 2.2},
    ],
)
def test_every_program_variant_equals_the_cpu_formula(plotter, blob_bakes, changes):
    """Each compiled-in branch (tone operator, encoding, AO power) against numpy, reached
    from another variant: the program follows the state, not the first one it had."""
    baked = blob_bakes["unshadowed+ao"]
    ctrl = add_sh_mesh(plotter, baked, SKY.to_environment(256).project(4), exposure=-2.0)
    set_view(plotter, baked, "iso")
    shot(plotter)  # the default variant first
    ctrl.set_display(**changes)
    gpu = shot(plotter)
    mean, worst = image_diff(gpu, cpu_shot(plotter, ctrl, ctrl.state))
    assert mean <= 0.05 and worst <= 1, (mean, worst)


def test_sh_and_sh_ao_differ_by_exactly_ao_for_unshadowed_plus_ao(blob_bakes):
    baked = blob_bakes["unshadowed+ao"]
    light = SKY.to_environment(256).project(4)
    from shvis.shading.shade import shade_display

    sh = shade_display(baked, light, DisplayState(mode="sh"))
    sh_ao = shade_display(baked, light, DisplayState(mode="sh_ao"))
    ao = np.asarray(baked["ao"], float)
    assert ao.min() < 0.7  # the cavities are occluded: the two must differ there
    np.testing.assert_allclose(sh_ao, sh * ao[:, None], rtol=1e-12, atol=1e-15)
    squared = shade_display(baked, light, DisplayState(mode="sh_ao", ao_exponent=2.0))
    np.testing.assert_allclose(squared, sh * ao[:, None] ** 2, rtol=1e-12, atol=1e-15)
    shadowed = shade_display(blob_bakes["shadowed"], light, DisplayState(mode="sh_ao"))
    plain = shade_display(blob_bakes["shadowed"], light, DisplayState(mode="sh"))
    np.testing.assert_array_equal(shadowed, plain)  # auto: AO^0 on shadowed transfer


def test_gpu_sh_and_sh_ao_pictures_differ_on_an_unshadowed_plus_ao_bake(plotter, blob_bakes):
    baked = blob_bakes["unshadowed+ao"]
    ctrl = add_sh_mesh(plotter, baked, SKY.to_environment(128).project(4), exposure=-3.0)
    set_view(plotter, baked, "iso")
    sh_ao = shot(plotter)
    ctrl.set_display(mode="sh")
    sh = shot(plotter)
    differ = np.abs(sh.astype(int) - sh_ao.astype(int)).max(axis=2) > 8
    assert differ.sum() > 200  # the cavities, where AO < 1
    assert (sh.astype(int) >= sh_ao.astype(int) - 1).all()  # AO only darkens


def test_cpu_reference_follows_light_rotation_and_scale(plotter, baked_blobs):
    baked = baked_blobs[4]
    env = SKY.to_environment(256)
    ctrl = add_sh_mesh(plotter, baked, env.project(4), exposure=-4.0)
    set_view(plotter, baked, "iso")
    ctrl.set_display(mode="cpu_reference")
    stale = shot(plotter)
    # rotate the environment and the object, and scale: the reference must follow
    ctrl.set_light(env.rotated(axis_rotation("y", 2.0)).project(4))
    ctrl.set_rotation(axis_rotation("x", 0.6))
    ctrl.set_display(sh_scale=1.6)
    cpu = shot(plotter)
    assert image_diff(cpu, stale)[0] > 1.0
    ctrl.set_display(mode="sh_ao")
    gpu = shot(plotter)
    mean, worst = image_diff(gpu, cpu)
    assert mean <= 0.05 and worst <= 1


def test_response_curve_on_gpu_equals_python(plotter, baked_blobs, tmp_path):
    # written in HDR Shop's format: one ln(E dt) per line for pixel values 0..255
    curve = tmp_path / "camera.m"
    k = 256
    g = 2.2 * np.log(np.arange(1, k + 1) / k)
    curve.write_text("% HDR Shop response\n" + "\n".join(f"{v:.8f}" for v in g) + "\n")
    response = CameraResponse.load(curve)
    baked = baked_blobs[4]
    env = SKY.to_environment(256)
    ctrl = add_sh_mesh(plotter, baked, env.project(4), exposure=-3.0, response=response)
    set_view(plotter, baked, "iso")
    gpu = shot(plotter)
    cpu = cpu_shot(plotter, ctrl, ctrl.state)
    assert image_diff(gpu, cpu)[1] <= 1 + 1  # one grey level, plus one for interpolation
    # closed form: that camera is the power law x^(1/2.2) below 1
    ctrl.set_display(response=None, gamma=2.2, operator="linear")
    assert image_diff(gpu, shot(plotter))[1] <= 2
    ctrl.set_display(gamma="srgb", operator="reinhard")
    assert image_diff(gpu, shot(plotter))[0] > 1.0  # and it was applied: not the default
    sky = Skybox(plotter, env, ctrl.state.replace(response=response))
    ctrl.actor.SetVisibility(False)
    plotter.camera_position = [(0, 0, 0), (0, 0.2, 1), (0, 1, 0)]
    img = shot(plotter)
    centre = np.array([[0.0, 0.2, 1.0]]) / np.hypot(1.0, 0.2)
    expected = to_uint8(response.apply(env.radiance(centre) * 2.0**-3.0))[0]
    got = img[img.shape[0] // 2, img.shape[1] // 2].astype(int)
    assert np.abs(got - expected).max() <= 2
    sky.set_display(ctrl.state)  # no curve: the sky's own tonemap again
    assert np.abs(shot(plotter)[img.shape[0] // 2, img.shape[1] // 2].astype(int) - got).max() > 5


def test_lmax_above_the_context_limit_is_refused_with_the_estimate(plotter):
    limits = GLLimits(16384, 16384, 16, measured=True)
    top = max_gpu_lmax(limits)
    assert check_gpu_fit(top, 1000, limits, "auto") == "texture"
    with pytest.raises(ValueError, match=r"lmax 100 needs 10201 coefficients.*lmax <= "):
        check_gpu_fit(100, 1000, limits, "auto")
    with pytest.raises(ValueError, match="texels"):
        check_gpu_fit(10, 20_000_000, limits, "texture")


def test_the_highest_lmax_the_limit_allows_does_compile(plotter):
    from shvis.render.gl import gl_limits

    top = max_gpu_lmax(gl_limits(plotter))
    top = min(top, 40)  # above 40 the bake itself is the slow part; the formula is linear
    mesh = prepare_mesh(pv.Sphere(theta_resolution=8, phi_resolution=8))
    baked = bake(mesh, top, "unshadowed")
    light = np.zeros(((top + 1) ** 2, 3))
    light[0] = 3.0
    add_sh_mesh(plotter, baked, light)
    set_view(plotter, baked, "iso")
    render_checked(plotter)
    assert plotter.screenshot().mean() > 5


def test_a_broken_shader_raises_instead_of_rendering_blank(plotter, baked_blobs):
    ctrl = add_sh_mesh(plotter, baked_blobs[2], SKY.to_environment(64).project(2))
    ctrl.actor.GetShaderProperty().AddVertexShaderReplacement(
        "//VTK::Color::Impl", False, "  this is not GLSL;\n", False
    )
    with pytest.raises(ShaderError, match="error"):
        render_checked(plotter)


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


def test_numbers_are_uniforms_and_branches_are_cached_program_variants(plotter, baked_blobs):
    baked = baked_blobs[4]
    ctrl = add_sh_mesh(plotter, baked, SKY.to_environment(128).project(4), ao_exponent=1.5)
    set_view(plotter, baked, "iso")
    seen = []

    @calldata_type(VTK_OBJECT)
    def on_update(caller, event, program):
        seen.append((program.GetHandle(), program.GetVertexShader().GetSource()))

    ctrl.actor.GetMapper().AddObserver("UpdateShaderEvent", on_update)

    def program():
        before = len(seen)
        shot(plotter)
        assert len(seen) > before, "the mapper did not report its shader program"
        return seen[-1]

    first = program()
    for kwargs in (  # numbers: the same program
        {"exposure": 2.0},
        {"sh_scale": 0.5},
        {"ao_exponent": 2.5},
        {"albedo": (0.2, 0.5, 0.9)},
    ):
        ctrl.set_display(**kwargs)
        assert program() == first, kwargs
    ctrl.set_rotation(axis_rotation("z", 0.4))
    assert program() == first
    # branches: a program each, with the branch's constant compiled in
    for kwargs, constant in (
        ({"mode": "ao"}, "const int shvisKind = 1;"),
        ({"mode": "bent"}, "const int shvisKind = 2;"),
        ({"mode": "band:1"}, "const bool shvisSigned = true;"),
        ({"mode": "sh_ao", "operator": "filmic"}, "const int shvisOperator = 2;"),
        ({"gamma": 2.2}, "const bool shvisPowerGamma = true;"),
        ({"response": gamma_camera(2.2)}, "const bool shvisResponse = true;"),
        ({"response": None, "ao_exponent": 1.0}, "const int shvisAoPower = 1;"),
    ):
        ctrl.set_display(**kwargs)
        shown = program()
        assert shown[0] != first[0] and constant in shown[1], kwargs
    ctrl.set_display(mode="band:1")
    band = program()
    ctrl.set_display(mode="band:2")  # another band: the coefficient mask, a uniform
    assert program() == band
    ctrl.set_display(gamma=1.8)  # another power: a number
    assert program()[0] == band[0]
    # back to the first state: VTK's cache hands back the program compiled first
    ctrl.set_display(mode="sh_ao", operator="reinhard", gamma="srgb", ao_exponent=1.5)
    assert program() == first
    for name in ("shvisKind", "shvisSigned", "shvisOperator", "shvisResponse"):
        assert f"uniform int {name};" not in first[1]  # no branch left on a uniform
    # the check can fail: a new replacement does rebuild the program
    ctrl.actor.GetShaderProperty().AddFragmentShaderReplacement(
        "//VTK::Light::Dec", True, "//VTK::Light::Dec\n// changed\n", False
    )
    assert program()[0] != first[0]


def test_display_modes_change_the_picture(plotter, baked_blobs):
    baked = baked_blobs[4]
    ctrl = add_sh_mesh(plotter, baked, SKY.to_environment(128).project(4), exposure=-4.0)
    set_view(plotter, baked, "iso")
    shots = {}
    for mode in ("sh_ao", "sh", "ao", "band:0", "band:1", "coeff:2", "cpu_reference"):
        # signed views map +-2^-EV to the diverging map's ends: -4 EV would be all grey
        ctrl.set_display(mode=mode, exposure=0.0 if ":" in mode else -4.0)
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
    with pytest.raises(ValueError, match="gamma must be 'srgb' or a number"):
        ctrl.set_display(gamma=None)
    with pytest.raises(ValueError, match="ao_exponent must be 'auto' or a number"):
        ctrl.set_display(ao_exponent=None)
    with pytest.raises(ValueError, match="unknown display setting"):
        ctrl.set_display(brightness=2)
    with pytest.raises(ValueError, match="lmax 3 exceeds"):
        ctrl.set_display(lmax=3)
    assert ctrl.lmax == 2 and ctrl.state.mode == "sh_ao"  # refusals changed nothing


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
    Skybox(plotter, env, DisplayState(exposure=-2.0))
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
    sky = Skybox(plotter, env.rotated(axis_rotation("y", np.pi / 2)), DisplayState(exposure=-2.0))
    # Ry(90) takes +X to -Z: look along -Z
    plotter.camera_position = [(0, 0, 0), (0, 0, -1), (0, 1, 0)]
    img = shot(plotter).astype(float).sum(axis=2)
    row, col = bright_centroid(img)
    assert abs(row - img.shape[0] / 2) < 3 and abs(col - img.shape[1] / 2) < 3
    sky.set_orientation(np.eye(3))
    assert shot(plotter).astype(float).sum(axis=2).max() < img.max() * 0.8


def test_signed_views_use_the_diverging_map_at_their_own_scale(plotter):
    """Light = Y_{1,0} only (L = c Y_{1,0}, Y_{1,0} = 0.4886 z: the basis' polar axis is
    +Z), unshadowed sphere, mode coeff:2: the view shows the basis function itself.

    Exitant radiance along normal n: rho (2 pi / 3) c Y_{1,0}(n) / pi -- positive for
    n_z > 0, negative below, zero on the z = 0 circle. Its scale is its own: the map's
    ends stand for +-p99 of |value| over the vertices, whatever the exposure (c = 240
    would saturate every vertex but a thin equator at a scale of +-2^-EV, EV 0). The map
    must show red (R > B) above, blue (B > R) below, its grey midpoint (0.865 in sRGB) at
    the equator, colour strength |value| / p99, and no more than a few per cent of the
    picture at its ends -- values from numpy's closed form, not from shvis' shading code.
    """
    sphere = prepare_mesh(pv.Sphere(theta_resolution=48, phi_resolution=48), "sphere")
    baked = bake(sphere, 2, "unshadowed")
    light = np.zeros((9, 3))
    light[2] = 240.0  # Y_{1,0} (index l(l+1)+m = 2), grey
    ctrl = add_sh_mesh(plotter, baked, light, mode="coeff:2", exposure=0.0)
    n_z = np.asarray(baked.point_data["Normals"])[:, 2]
    y10 = np.sqrt(3 / (4 * np.pi))  # Y_{1,0}(n) = y10 n_z; clamped cosine band 1: 2 pi / 3
    value = (2 * np.pi / 3) * 240.0 * y10 * n_z / np.pi  # albedo 1 (the default)
    top_expected = np.percentile(np.abs(value), 99)
    assert ctrl.signed_top == pytest.approx(top_expected, rel=1e-3)
    colours = display_colors(baked, ctrl.local_light(), ctrl.state).astype(float)
    top, bottom, equator = n_z > 0.5, n_z < -0.5, np.abs(n_z) < 0.02
    assert (colours[top, 0] > colours[top, 2] + 20).all()
    assert (colours[bottom, 2] > colours[bottom, 0] + 20).all()
    np.testing.assert_allclose(colours[equator], 0.865 * 255, atol=4)
    t = np.minimum(np.abs(value[top]) / top_expected, 1.0)  # linear, ends at +-top
    np.testing.assert_allclose(colours[top, 0], 255 * (0.865 + (0.706 - 0.865) * t), atol=1.5)
    set_view(plotter, baked, "+x")
    gpu = shot(plotter)
    cpu = cpu_shot(plotter, ctrl, ctrl.state)
    assert image_diff(gpu, cpu)[1] <= 1
    ends = np.array([[0.706, 0.016, 0.150], [0.230, 0.299, 0.754]]) * 255
    pixels = gpu.reshape(-1, 3).astype(float)
    on_mesh = np.abs(pixels - pixels[0]).sum(axis=1) > 6  # the corner is background
    at_ends = (np.abs(pixels[on_mesh, None, :] - ends[None]).max(axis=2) <= 3).any(axis=1)
    assert on_mesh.mean() > 0.2 and at_ends.mean() < 0.03
    ctrl.set_display(exposure=-6.0)  # the exposure is the picture's, not the band's
    assert image_diff(shot(plotter), gpu)[1] <= 1
