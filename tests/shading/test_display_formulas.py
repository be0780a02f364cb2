"""The display modes' formulas against the closed-form irradiance of the wall and bowl scenes.

Light ``L(w) = 1 + a w_x + b w_y`` (band-limited at l = 1, so shadowed PRT at any lmax >= 1
is exact up to ray noise). Irradiance over the visible directions, divided by pi, is what
each vertex should show (albedo 1):

* wall (floor vertex, normal +Y, the wall hides w_x > 0): ``1/2 - 2a/(3 pi) + b/3``;
* bowl bottom (normal +Y, open cone of 45 degrees): ``1/2 + (2/3)(1 - 2^-3/2) b``.

SH x AO and bent-normal SH are approximations with closed forms of their own: with AO = 1/2
and the unshadowed irradiance ``pi + (2 pi / 3)(a n_x + b n_y)`` of a linear light, SH x AO
shows ``(1/2)(1 + (2/3) b)`` and bent-normal SH ``(1/2)(1 + (2/3)(a b_x + b b_y))`` along the
bent normal b (tilted atan(2/pi) away from the wall). Each mode must equal its own closed
form, and the ordering the thesis' argument rests on must hold: on the wall, shadowed PRT
is exact, the bent normal recovers most of the directional error and SH x AO none of it.
"""

import numpy as np
import pytest

from shvis.bake import bake
from shvis.mesh import generate as G
from shvis.sh import eval_basis, gauss_legendre
from shvis.shading.display import DisplayState
from shvis.shading.shade import shade_display

RAYS = 4096
TOL = 4 * 0.5 / np.sqrt(RAYS) + 2e-3  # Bernoulli bound on the visibility, finite wall


def linear_light(a, b, lmax=2):
    """Coefficients (n, 3) of 1 + a x + b y, projected by exact quadrature (grey)."""
    dirs, w = gauss_legendre(lmax + 1)
    values = 1 + a * dirs[:, 0] + b * dirs[:, 1]
    c = eval_basis(dirs, lmax).T @ (w * values)
    return np.repeat(c[:, None], 3, axis=1)


def shown(baked, vertex, light, mode):
    return shade_display(baked, light, DisplayState(lmax=2, mode=mode))[vertex, 0]


@pytest.fixture(scope="module")
def wall():
    mesh, v = G.wall_scene()
    return v, {m: bake(mesh, 2, m, RAYS, offset=1e-6) for m in ("unshadowed+ao", "shadowed")}


@pytest.fixture(scope="module")
def bowl():
    mesh, v = G.bowl_scene()
    return v, {m: bake(mesh, 2, m, RAYS, offset=1e-6) for m in ("unshadowed+ao", "shadowed")}


@pytest.mark.parametrize("a, b", [(1.0, 0.0), (-0.8, 0.5), (0.0, 0.9)])
def test_wall_scene_each_mode_against_its_closed_form(wall, a, b):
    v, bakes = wall
    light = linear_light(a, b)
    exact = 0.5 - 2 * a / (3 * np.pi) + b / 3
    t = np.arctan(2 / np.pi)
    bent = 0.5 * (1 + (2 / 3) * (-a * np.sin(t) + b * np.cos(t)))
    sh_ao = 0.5 * (1 + (2 / 3) * b)
    assert shown(bakes["shadowed"], v, light, "sh_ao") == pytest.approx(exact, abs=TOL)
    assert shown(bakes["unshadowed+ao"], v, light, "sh_ao") == pytest.approx(sh_ao, abs=TOL)
    assert shown(bakes["unshadowed+ao"], v, light, "bent") == pytest.approx(bent, abs=TOL)
    assert shown(bakes["unshadowed+ao"], v, light, "sh") == pytest.approx(1 + b * 2 / 3, abs=1e-6)


def test_on_the_wall_bent_normals_recover_what_sh_x_ao_misses(wall):
    v, bakes = wall
    light = linear_light(1.0, 0.0)  # brighter towards the wall: a purely directional error
    exact = 0.5 - 2 / (3 * np.pi)
    err = {
        "shadowed PRT": abs(shown(bakes["shadowed"], v, light, "sh_ao") - exact),
        "bent": abs(shown(bakes["unshadowed+ao"], v, light, "bent") - exact),
        "SH x AO": abs(shown(bakes["unshadowed+ao"], v, light, "sh_ao") - exact),
    }
    assert err["shadowed PRT"] < err["bent"] < err["SH x AO"]
    assert err["SH x AO"] == pytest.approx(2 / (3 * np.pi), abs=TOL)


@pytest.mark.parametrize("b", [0.0, 0.7, -0.6])
def test_bowl_bottom_each_mode_against_its_closed_form(bowl, b):
    v, bakes = bowl
    light = linear_light(0.3, b)  # the x term cancels by symmetry
    exact = 0.5 + (2 / 3) * (1 - 2**-1.5) * b
    approx = 0.5 * (1 + (2 / 3) * b)  # SH x AO, and bent too: the bent normal is n here
    tol = TOL + 5e-3  # the faceted bowl
    assert shown(bakes["shadowed"], v, light, "sh_ao") == pytest.approx(exact, abs=tol)
    assert shown(bakes["unshadowed+ao"], v, light, "sh_ao") == pytest.approx(approx, abs=tol)
    assert shown(bakes["unshadowed+ao"], v, light, "bent") == pytest.approx(approx, abs=tol)
