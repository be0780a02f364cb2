"""Ringing is shown, not hidden: `shvis render` says how much of the sphere of directions
rings negative, and the ``ringing`` mode marks exactly the vertices the closed form says.

Oracle: a point-like sun on a black sky at lmax 2 has irradiance
``F (1/4 + c/2 + (5/16) P2(c))``, negative for ``c = n . d`` between the roots of
``15 c^2 + 16 c + 3`` (-0.8239 and -0.2427): 29.06 % of directions.
"""

import os
import subprocess
import sys

import numpy as np
import pyvista as pv
from PIL import Image

from shvis.bake import bake
from shvis.lighting import synthetic as S
from shvis.mesh import prepare_mesh
from shvis.shading.display import RINGING_COLOR, DisplayState
from shvis.shading.shade import ObjectLight, negative_vertices, ringing_colors

SUN = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
ROOTS = ((-16 - np.sqrt(76)) / 30, (-16 + np.sqrt(76)) / 30)


def sun_map():
    return (S.constant(0.0) + S.cap(SUN, 0.5, 1.0e5)).to_environment(512)


def test_render_prints_the_negative_share_and_marks_it(tmp_path):
    sphere = tmp_path / "sphere.ply"
    pv.Sphere(theta_resolution=48, phi_resolution=48).save(sphere)
    env_file = tmp_path / "sun.exr"
    sun_map().save(env_file)
    out = tmp_path / "ring.png"
    args = [str(sphere), "-o", str(out), "--env", str(env_file), "--lmax", "2"]
    args += ["--bake-mode", "unshadowed", "--view", "-x", "--mode", "ringing", "--size", "200x200"]
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    res = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "render", *args],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert res.returncode == 0, res.stderr
    assert "29." in res.stdout and "of directions ring negative at lmax 2" in res.stdout
    assert "try --lights 1 or lmax 4" in res.stdout
    pixels = np.asarray(Image.open(out).convert("RGB")).reshape(-1, 3)
    near = np.abs(pixels.astype(int) - RINGING_COLOR).max(axis=1) <= 4  # rasterised, blended
    assert near.sum() > 0.05 * len(pixels)  # the marked band shows
    quiet = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "render", *args[:-6], "--lights", "1"],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert quiet.returncode == 0 and "ring negative" not in quiet.stdout


def test_the_marked_vertices_are_the_closed_form_band():
    mesh = prepare_mesh(pv.Sphere(theta_resolution=64, phi_resolution=64))
    baked = bake(mesh, 2, "unshadowed")
    lit = ObjectLight(sun_map().project(2))
    state = DisplayState(lmax=2, mode="ringing")
    marked = negative_vertices(baked, lit, state)
    c = np.asarray(baked.point_data["Normals"]) @ SUN
    inside = (c > ROOTS[0] + 0.01) & (c < ROOTS[1] - 0.01)
    outside = (c < ROOTS[0] - 0.01) | (c > ROOTS[1] + 0.01)
    assert marked[inside].all() and not marked[outside].any()
    colours = ringing_colors(baked, lit, state)
    assert (colours[marked] == RINGING_COLOR).all()
    assert not (colours[outside] == RINGING_COLOR).all(axis=1).any()
