"""Shadows after a turn: an estimate at once, never garbage, converging to the full trace."""

import time

import numpy as np
import pytest

from shvis.bake import bake
from shvis.bake.baked import BakedMesh
from shvis.bake.light_visibility import light_visibility
from shvis.bake.progressive_shadows import ProgressiveShadows
from shvis.lighting.lights import DirectionalLight
from shvis.mesh import generate as G
from shvis.sh.euler import axis_rotation

SUN = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
#: Seconds a refinement may take before the test calls it stuck (a guard, not a timing).
STUCK = 30.0


@pytest.fixture(scope="module")
def scene():
    baked = bake(G.blob(3000, seed=1), 2, "shadowed", 64)
    light = DirectionalLight(SUN, np.radians(2.0), np.array([3.0, 2.0, 1.0]))
    return baked, light


def drive(shadows):
    """Poll until converged; every state shown on the way (copies)."""
    states, start = [], time.monotonic()
    while not shadows.converged:
        assert time.monotonic() - start < STUCK, "the refinement never converged"
        if shadows.poll():
            states.append(shadows.shown.copy())
        time.sleep(0.002)
    return states


def test_after_turns_the_refinement_ends_on_the_full_trace_bit_for_bit(scene):
    baked, light = scene
    shadows = ProgressiveShadows(baked, BakedMesh.from_polydata(baked).ao, chunks=6)
    shadows.show([light])
    assert shadows.converged and shadows.full_traces == 1
    for degrees in (3.0, 10.0, 40.0):  # a drag: each turn moves the target at once
        turned = light.rotated(axis_rotation("y", np.radians(degrees)))
        shadows.show([turned])
    assert not shadows.converged
    drive(shadows)
    np.testing.assert_array_equal(shadows.shown, light_visibility(baked, [turned]))
    assert shadows.full_traces == 1  # the turns were refined, not traced at once
    shadows.close()


def test_the_picture_shown_during_the_refinement_is_bounded_and_exact_where_traced(scene):
    baked, light = scene
    normals = np.asarray(baked.point_data["Normals"])
    shadows = ProgressiveShadows(baked, BakedMesh.from_polydata(baked).ao, chunks=8)
    shadows.show([light])
    turned = light.rotated(axis_rotation("x", np.radians(5.0)))
    first = shadows.show([turned]).copy()
    states = [first, *drive(shadows)]
    full = light_visibility(baked, [turned])
    unshadowed = turned.cosine_factor(normals)[:, None]
    # a shadow's error: what leaving the shadows out would cost
    scale = np.abs(unshadowed - full).mean()
    assert scale > 1e-3  # the blob shadows itself
    errors, exact = [], []
    for shown in states:
        assert shown.min() >= 0.0 and (shown <= unshadowed + 1e-12).all()
        exact.append(np.all(shown == full, axis=(1, 2)).sum())
        errors.append(np.abs(shown - full).mean())
        assert errors[-1] <= 0.5 * scale  # the estimate is far closer than no shadows
    assert len(states) >= 3  # chunk by chunk
    assert exact == sorted(exact) and exact[-1] == baked.n_points and errors[-1] == 0.0
    shadows.close()


def test_a_change_that_is_no_turn_is_traced_at_once(scene):
    baked, light = scene
    shadows = ProgressiveShadows(baked)
    shadows.show([light])
    brighter = DirectionalLight(light.direction, light.radius, 2 * light.irradiance)
    both = [brighter, light]
    np.testing.assert_array_equal(shadows.show(both), light_visibility(baked, both))
    assert shadows.converged and shadows.full_traces == 2
    assert shadows.show([]).shape == (baked.n_points, 0, 3)
    shadows.close()


def test_without_background_every_turn_is_traced_at_once(scene):
    baked, light = scene
    shadows = ProgressiveShadows(baked, background=False)
    turned = light.rotated(axis_rotation("z", 0.3))
    shadows.show([light])
    np.testing.assert_array_equal(shadows.show([turned]), light_visibility(baked, [turned]))
    assert shadows.converged
    shadows.close()
