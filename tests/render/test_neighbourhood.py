"""Meshes lighting each other in the view: closed forms, GPU = CPU, moving them."""

import numpy as np
import pytest
import pyvista as pv

from shvis.bake import bake
from shvis.mesh import prepare_mesh
from shvis.render.neighbourhood import Neighbourhood
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_sh_mesh
from shvis.sh import n_coeffs
from shvis.sh.euler import axis_rotation
from tests.render.conftest import gpu_matches_cpu, shot

LMAX = 6
R = 0.5  # the occluder's radius


def sphere(radius, res=60):
    mesh = pv.Sphere(radius=radius, theta_resolution=res, phi_resolution=res)
    return bake(prepare_mesh(mesh), lmax=LMAX, mode="unshadowed")


def uniform_sky():
    light = np.zeros((n_coeffs(LMAX), 3))
    light[0] = np.sqrt(4 * np.pi)  # radiance 1 from everywhere
    return light


@pytest.fixture(scope="module")
def spheres():
    return sphere(0.3), sphere(R)


def facing_irradiance(ctrl, direction):
    """Model irradiance (channel 0) at the target's vertex whose normal is ``direction``."""
    normals = np.asarray(ctrl.baked.point_data["Normals"])
    return ctrl.model_irradiance()[np.argmax(normals @ direction), 0]


def test_a_black_neighbour_shades_the_side_facing_it_as_the_closed_form(plotter, spheres):
    target_mesh, occluder_mesh = spheres
    target = add_sh_mesh(plotter, target_mesh, uniform_sky())
    occluder = add_sh_mesh(plotter, occluder_mesh, uniform_sky(), albedo=(0.0, 0.0, 0.0))
    occluder.set_translation([2 * R, 0, 0], render=False)  # d / r = 2 from the target's centre
    alone = facing_irradiance(target, np.array([1.0, 0, 0]))
    hood = Neighbourhood([target, occluder], face_size=32)
    hood.update(render=False)
    facing = facing_irradiance(target, np.array([1.0, 0, 0]))
    away = facing_irradiance(target, np.array([-1.0, 0, 0]))
    # a plane facing a sphere of angular radius a loses pi L sin^2 a; lmax 6 and 32^2 texels
    assert facing / alone == pytest.approx(1 - 0.25, abs=0.02)
    assert away / alone == pytest.approx(1.0, abs=0.01)
    set_view(plotter, target_mesh, "+z")
    gpu_matches_cpu(plotter, target)  # the GPU shades with the same changed light
    hood.close()


def test_moving_a_neighbour_closer_darkens_and_far_away_changes_nothing(plotter, spheres):
    target_mesh, occluder_mesh = spheres
    target = add_sh_mesh(plotter, target_mesh, uniform_sky())
    occluder = add_sh_mesh(plotter, occluder_mesh, uniform_sky(), albedo=(0.0, 0.0, 0.0))
    set_view(plotter, target_mesh, "+z")
    occluder.set_visible(False, render=False)  # the picture holds the target alone; rays hit
    hood = Neighbourhood([target, occluder])
    occluder.set_translation([50 * R, 0, 0], render=False)
    hood.update(render=False)
    far = facing_irradiance(target, np.array([1.0, 0, 0]))
    target.set_neighbour_light(None, render=False)
    assert far == pytest.approx(facing_irradiance(target, np.array([1.0, 0, 0])), rel=1e-3)
    seen, pictures = [], []
    for d in (6 * R, 3 * R, 1.8 * R):
        occluder.set_translation([d, 0, 0], render=False)
        hood.update(render=False)
        seen.append(facing_irradiance(target, np.array([1.0, 0, 0])))
        pictures.append(shot(plotter).astype(float).mean())
    assert seen[0] > seen[1] > seen[2] and seen[0] < far
    assert pictures[0] > pictures[1] > pictures[2]  # the picture darkens with it
    hood.clear(render=False)
    assert facing_irradiance(target, np.array([1.0, 0, 0])) == pytest.approx(far, rel=1e-3)


def test_a_mirror_shows_its_neighbour_where_its_reflection_looks(plotter, spheres):
    from shvis.lighting.environment import Environment
    from shvis.lighting.reflection import Material
    from shvis.shading.shade import shade_display

    target_mesh, occluder_mesh = spheres
    sky = Environment.from_array(np.ones((32, 64, 3)), "latlong")
    target = add_sh_mesh(plotter, target_mesh, uniform_sky())
    target.set_reflections(sky, {0: Material(f0=1.0)}, render=False)  # a perfect mirror
    grey = add_sh_mesh(plotter, occluder_mesh, uniform_sky(), albedo=(0.3, 0.3, 0.3))
    grey.set_translation([1.5, 0, 0], render=False)
    grey.set_visible(False, render=False)  # the picture holds the mirror alone
    set_view(plotter, target_mesh, "+z")
    eye = np.asarray(plotter.camera.position) / np.linalg.norm(plotter.camera.position)
    normals = np.asarray(target_mesh.point_data["Normals"])

    def mirrored(towards):
        """The mirror's radiance where it reflects the eye's ray into ``towards``."""
        half = eye + np.asarray(towards, float)
        shown = shade_display(target.baked, target.object_light(), target.shown)
        return shown[np.argmax(normals @ (half / np.linalg.norm(half))), 0]

    assert mirrored([1, 0, 0]) == pytest.approx(1.0, abs=0.02)  # the sky, before
    hood = Neighbourhood([target, grey])
    hood.update(render=False)
    # a grey (albedo 0.3) sphere under a uniform unit sky sends 0.3 -- the mirror shows it
    assert mirrored([1, 0, 0]) == pytest.approx(0.3, abs=0.03)
    assert mirrored([-1, 0, 0]) == pytest.approx(1.0, abs=0.02)  # the other side: sky
    gpu_matches_cpu(plotter, target)  # the shader lays the same map over the sky
    target.set_rotation(axis_rotation("y", 0.9) @ axis_rotation("x", 0.4), render=False)
    hood.update(render=False)
    gpu_matches_cpu(plotter, target)  # turned: the world map stays put in the world
    target.set_rotation(np.eye(3), render=False)
    hood.clear(render=False)
    assert mirrored([1, 0, 0]) == pytest.approx(1.0, abs=0.02)


def test_a_glass_neighbour_is_seen_through(plotter, spheres):
    from shvis.lighting.environment import Environment
    from shvis.lighting.reflection import Material

    target_mesh, occluder_mesh = spheres
    target = add_sh_mesh(plotter, target_mesh, uniform_sky())
    pane = add_sh_mesh(plotter, occluder_mesh, uniform_sky(), albedo=(0.0, 0.0, 0.0))
    pane.set_translation([2 * R, 0, 0], render=False)
    hood = Neighbourhood([target, pane])
    hood.update(render=False)
    shaded = facing_irradiance(target, np.array([1.0, 0, 0]))
    sky = Environment.from_array(np.ones((32, 64, 3)), "latlong")
    pane.set_reflections(sky, {0: Material(f0=0.04, transmission=0.9)}, render=False)
    hood.update(render=False)  # its glass changed: the others see through it now
    target.set_neighbour_light(None, render=False)
    alone = facing_irradiance(target, np.array([1.0, 0, 0]))
    hood.update(render=False)
    assert shaded < 0.9 * alone
    assert facing_irradiance(target, np.array([1.0, 0, 0])) == pytest.approx(alone, rel=1e-6)
    hood.close()


def test_a_posed_part_is_seen_in_its_new_shape(plotter, spheres):
    """A box whose lid opens: a small sphere above it sees a different box below."""
    from shvis.bake.keyframes import bake_keyframes, hinged_box

    box, hinge = hinged_box(resolution=8)
    lid = bake_keyframes(box, 1, hinge, [0, 90], lmax=LMAX, mode="unshadowed")
    boxed = add_sh_mesh(plotter, lid.at(0), uniform_sky(), keyframes=lid, albedo=(0, 0, 0))
    top = np.asarray(box.points)[:, 1].max()
    probe = add_sh_mesh(plotter, sphere(0.05), uniform_sky())
    probe.set_translation([*np.asarray(box.center)[[0]], top + 0.3, box.center[2]])
    hood = Neighbourhood([probe, boxed])
    hood.update(render=False)
    closed = facing_irradiance(probe, np.array([0.0, -1.0, 0.0]))
    boxed.set_pose(90.0, render=False)
    hood.update(render=False)
    opened = facing_irradiance(probe, np.array([0.0, -1.0, 0.0]))
    assert opened != pytest.approx(closed, rel=0.01)  # the lid's new place is in its view
    hood.close()
