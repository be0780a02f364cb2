"""Keyframed transfer of a hinged lid: exact at keyframes, linear between, shadows that
follow the lid (closing it darkens the box inside), PCA exact at K - 1 components."""

import numpy as np
import pytest

from shvis.bake import bake
from shvis.bake.keyframes import Hinge, KeyframeBake, bake_keyframes, compress, hinged_box

SETTINGS = {"lmax": 2, "mode": "shadowed", "rays": 64, "seed": 2}


@pytest.fixture(scope="module")
def box():
    return hinged_box(resolution=8)


@pytest.fixture(scope="module")
def keyframes(box):
    mesh, hinge = box
    return bake_keyframes(mesh, 1, hinge, [0, 30, 60, 90, 120], **SETTINGS)


def floor_centre(mesh):
    floor = np.flatnonzero(np.asarray(mesh.point_data["part_id"]) == 0)
    p = np.asarray(mesh.points)[floor]
    return int(floor[np.argmin(np.linalg.norm(p - [0, 0, 0], axis=1))])


def test_the_hinge_turns_the_lid_about_its_edge(box):
    mesh, hinge = box
    opened = hinge.pose(mesh, 1, 90.0)
    lid = np.asarray(mesh.point_data["part_id"]) == 1
    p = np.asarray(opened.points)[lid]
    # at 90 degrees the lid stands upright in the plane z = -1/2 above the box
    np.testing.assert_allclose(p[:, 2], -0.5, atol=2e-3)
    assert p[:, 1].min() == pytest.approx(1.0, abs=2e-3) and p[:, 1].max() > 1.9
    np.testing.assert_allclose(np.asarray(opened.points)[~lid], np.asarray(mesh.points)[~lid])
    normals = np.asarray(opened.point_data["Normals"])[lid]
    np.testing.assert_allclose(np.abs(normals[:, 2]), 1.0, atol=1e-9)  # still unit, turned


def test_a_keyframe_is_the_bake_at_that_pose_exactly(box, keyframes):
    mesh, hinge = box
    direct = bake(hinge.pose(mesh, 1, 60.0), **SETTINGS)
    at = keyframes.at(60.0)
    np.testing.assert_array_equal(np.asarray(at["sh_transfer"]), np.asarray(direct["sh_transfer"]))
    np.testing.assert_array_equal(np.asarray(at["ao"]), np.asarray(direct["ao"]))
    np.testing.assert_allclose(np.asarray(at.points), np.asarray(direct.points))


def test_between_keyframes_the_bake_is_linear():
    """A synthetic set: keyframe k holds transfer k everywhere; at 25 % of the way, k + 1/4."""
    mesh, hinge = hinged_box(resolution=4)
    n, count = mesh.n_points, 3
    transfer = np.stack([np.full((n, 4), k, np.float32) for k in range(count)])
    kb = KeyframeBake(
        mesh,
        1,
        hinge,
        np.array([0.0, 40.0, 80.0]),
        transfer,
        np.stack([np.full(n, 1.0 - 0.2 * k) for k in range(count)]),
        np.tile([0.0, 1.0, 0.0], (count, n, 1)),
        {},
    )
    at = kb.at(50.0)
    np.testing.assert_allclose(np.asarray(at["sh_transfer"]), 1.25)
    np.testing.assert_allclose(np.asarray(at["ao"]), 0.75)
    assert kb.bracket(-10.0) == (0, 1, 0.0) and kb.bracket(200.0) == (1, 2, 1.0)


def test_closing_the_lid_darkens_the_inside_monotonically(box, keyframes):
    mesh, _ = box
    centre = floor_centre(mesh)
    ao = [float(keyframes.at(a)["ao"][centre]) for a in (120, 90, 60, 30, 0)]
    assert all(b < a for a, b in zip(ao, ao[1:], strict=False)), ao
    assert ao[-1] < 0.05  # closed: nearly no sky reaches the floor (the lid's 1e-3 gap)


def test_pca_is_exact_with_k_minus_one_components_and_improves_with_k(keyframes):
    exact = keyframes.transfer.astype(np.float64)
    errors = [np.abs(compress(keyframes, k).transfer() - exact).max() for k in range(5)]
    assert errors[-1] < 1e-5
    assert all(b <= a + 1e-12 for a, b in zip(errors, errors[1:], strict=False))
    with pytest.raises(ValueError, match="k must be"):
        compress(keyframes, 5)


def test_bad_input(box):
    mesh, hinge = box
    with pytest.raises(ValueError, match="no part 7"):
        bake_keyframes(mesh, 7, hinge, [0.0], **SETTINGS)
    with pytest.raises(ValueError, match="at least one"):
        bake_keyframes(mesh, 1, hinge, [], **SETTINGS)
    assert isinstance(hinge, Hinge)


def test_cancel_stops_the_keyframes_with_bake_cancelled(box):
    from shvis.bake import BakeCancelled

    mesh, hinge = box
    calls = []
    with pytest.raises(BakeCancelled):
        bake_keyframes(mesh, 1, hinge, [0, 60], progress=lambda *a: calls.append(a),
                       cancel=lambda: True, **SETTINGS)  # fmt: skip
    assert calls == []  # stopped before the first keyframe was reported
