"""Mirror parts: Fresnel by Schlick, the environment along the reflected ray, GPU = CPU."""

import numpy as np
import pytest
import pyvista as pv

from shvis.bake import bake
from shvis.lighting import synthetic as S
from shvis.lighting.reflection import Material, reflect, schlick
from shvis.mesh import prepare_mesh
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_sh_mesh
from shvis.sh.euler import axis_rotation
from shvis.shading.display import DisplayState
from shvis.shading.shade import Mirror, ObjectLight, shade_display
from tests.render.conftest import gpu_matches_cpu, shot


def test_schlick_is_f0_facing_and_one_at_grazing_incidence():
    assert schlick(0.04, 1.0) == pytest.approx(0.04)
    assert schlick(0.04, 0.0) == pytest.approx(1.0)
    assert schlick(0.9, np.cos(np.radians(60))) == pytest.approx(0.9 + 0.1 * 0.5**5)
    n = np.array([[0.0, 1.0, 0.0]])
    v = np.array([[np.sin(0.3), np.cos(0.3), 0.0]])
    np.testing.assert_allclose(reflect(v, n), [[-np.sin(0.3), np.cos(0.3), 0.0]], atol=1e-15)


@pytest.fixture(scope="module")
def mirror_sphere():
    sphere = prepare_mesh(pv.Sphere(radius=1.0, theta_resolution=60, phi_resolution=60))
    return bake(sphere, 2, "unshadowed")


def mirrored_by(mesh, env, eye, f0, transmission=0.0):
    """No SH light, every vertex one material (specular weight 1), the eye at ``eye``."""
    materials = np.tile([f0, 1.0, transmission], (mesh.n_points, 1))
    return ObjectLight(np.zeros((9, 3)), mirror=Mirror(env, eye, materials))


def test_a_perfect_mirror_shows_the_environment_along_the_reflected_ray(mirror_sphere):
    """F0 = 1: every vertex shows L_env(2 (n . v) n - v), the oracle computed here."""
    env = S.checker().to_environment(256)
    eye = np.array([0.5, 0.8, 4.0])
    lit = mirrored_by(mirror_sphere, env, eye, f0=1.0)
    shown = shade_display(mirror_sphere, lit, DisplayState(lmax=2, mode="sh"))
    p = np.asarray(mirror_sphere.points)
    n = p / np.linalg.norm(p, axis=1, keepdims=True)
    v = (eye - p) / np.linalg.norm(eye - p, axis=1, keepdims=True)
    r = 2 * np.einsum("ij,ij->i", n, v)[:, None] * n - v
    np.testing.assert_allclose(shown, env.radiance(r), rtol=1e-3, atol=1e-3)


@pytest.mark.parametrize("f0", [1.0, 0.04])
def test_gpu_reflection_equals_the_cpu_reference_after_turns(plotter, mirror_sphere, f0):
    # a smooth map: texture and CPU bilinear lookups agree to a grey level, edges aside
    env = (S.gradient() + S.glow((0.4, 0.8, 0.45), 8.0, 20.0)).to_environment(256)
    ctrl = add_sh_mesh(plotter, mirror_sphere, env.project(2), exposure=-2.0)
    set_view(plotter, mirror_sphere, "iso")
    diffuse = shot(plotter)
    ctrl.set_reflections(env, {0: Material(f0)})
    for turn in (np.eye(3), axis_rotation("y", 0.8)):
        ctrl.set_rotation(turn)
        gpu = gpu_matches_cpu(plotter, ctrl)
    # the reflection shows: a mirror replaces the picture, a clear coat tints its rim
    assert np.abs(gpu.astype(int) - diffuse).mean() > (10 if f0 == 1.0 else 0.2)
    ctrl.set_reflections(None, {})
    ctrl.set_rotation(np.eye(3))
    assert np.abs(shot(plotter).astype(int) - diffuse).max() <= 1
    with pytest.raises(ValueError, match="Material"):
        ctrl.set_reflections(env, {0: 0.9})


def test_glass_lets_through_what_it_does_not_reflect(mirror_sphere):
    """Opacity ``1 - (1 - F) t``: ``1 - (1 - F0) t`` facing the eye, 1 at grazing."""
    from shvis.shading.shade import display_opacity

    env = S.gradient().to_environment(64)
    eye = np.array([0.0, 0.0, 50.0])
    lit = mirrored_by(mirror_sphere, env, eye, f0=0.04, transmission=0.9)
    alpha = display_opacity(lit, mirror_sphere, DisplayState(lmax=2, mode="sh"))
    n = np.asarray(mirror_sphere.point_data["Normals"])
    facing, grazing = np.argmax(n[:, 2]), np.argmin(np.abs(n[:, 2]))
    assert alpha[facing] == pytest.approx(1 - 0.96 * 0.9, abs=1e-3)
    assert alpha[grazing] > 0.95
    signed = display_opacity(lit, mirror_sphere, DisplayState(lmax=2, mode="band:1"))
    assert np.all(signed == 1.0)  # the views of numbers show no glass


def test_a_clear_pane_shows_what_is_behind_it_and_gpu_equals_cpu(plotter, mirror_sphere):
    env = (S.gradient() + S.glow((0.4, 0.8, 0.45), 8.0, 20.0)).to_environment(256)
    behind = bake(prepare_mesh(pv.Plane(center=(0, 0, -3), i_size=8, j_size=8)), 2, "unshadowed")
    back = add_sh_mesh(plotter, behind, env.project(2), exposure=-2.0, albedo=(0.9, 0.2, 0.1))
    plotter.camera_position = [(0, 0, 6), (0, 0, 0), (0, 1, 0)]
    plotter.camera.view_angle = 30.0
    backdrop = shot(plotter).astype(int)
    glass = add_sh_mesh(plotter, mirror_sphere, env.project(2), exposure=-2.0)
    plotter.camera_position = [(0, 0, 6), (0, 0, 0), (0, 1, 0)]
    opaque = shot(plotter).astype(int)
    centre = tuple(s // 2 for s in opaque.shape[:2])
    assert np.abs(opaque[centre] - backdrop[centre]).max() > 30  # the sphere hides it
    glass.set_reflections(env, {0: Material(f0=0.0, transmission=1.0)})
    clear = shot(plotter).astype(int)
    # F0 = 0, t = 1: facing the eye nothing is reflected and everything passes
    assert np.abs(clear[centre] - backdrop[centre]).max() <= 3
    glass.set_reflections(env, {0: Material(f0=0.04, transmission=0.6)})
    # both blend the same, to two grey levels: the CPU rounds the colour and the opacity to
    # 8 bits before VTK blends, half a level each (llvmpipe measured 2, on 18 pixels)
    gpu_matches_cpu(plotter, glass, worst_max=2)
    back.remove()
