"""Offscreen screenshots of SH-lit meshes: the engine behind ``shvis render``.

Cameras look at the mesh centre from a named side: ``+x`` puts the camera on the +X side
looking along -X (towards the centre); ``iso`` looks from (+1, +1, +1). Y is up, except
for the +y/-y views (up = -Z / +Z). Environment rotations given as ``yaw,pitch,roll``
(degrees) are ``R = Ry(yaw) Rx(pitch) Rz(roll)``.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyvista as pv

from shvis.bake import bake_cached, load_mesh
from shvis.bake.cache import load_baked
from shvis.bake.generate import demo_scene
from shvis.io_utils import atomic_path
from shvis.lighting import Environment
from shvis.lighting.report import load_environment
from shvis.render.offscreen import ensure_opengl, offscreen_plotter
from shvis.render.sh_actor import SHMeshController, add_sh_mesh, parse_mode
from shvis.render.skybox import Skybox
from shvis.sh.conventions import lmax_of
from shvis.sh.euler import axis_rotation

VIEWS = {
    "+x": ((1, 0, 0), (0, 1, 0)),
    "-x": ((-1, 0, 0), (0, 1, 0)),
    "+y": ((0, 1, 0), (0, 0, -1)),
    "-y": ((0, -1, 0), (0, 0, 1)),
    "+z": ((0, 0, 1), (0, 1, 0)),
    "-z": ((0, 0, -1), (0, 1, 0)),
    "iso": ((1, 1, 1), (0, 1, 0)),
}

DEMO = "demo"


def euler_yaw_pitch_roll(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """``Ry(yaw) Rx(pitch) Rz(roll)`` from degrees (Y-up yaw)."""
    return (
        axis_rotation("y", np.radians(yaw))
        @ axis_rotation("x", np.radians(pitch))
        @ axis_rotation("z", np.radians(roll))
    )


def cache_dir() -> Path:
    """Where automatic bakes go: ``$XDG_CACHE_HOME/shvis/bakes`` (never beside the input)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "shvis" / "bakes"


def baked_mesh(spec: str, lmax: int, mode: str, rays: int, progress=None) -> pv.PolyData:
    """A baked mesh from ``spec``.

    ``spec`` is a baked ``.vtp``, any mesh file (baked into :func:`cache_dir`, reused when
    it matches), or ``"demo"`` for the built-in scene.
    """
    if spec == DEMO and not Path(spec).exists():
        mesh, name = demo_scene(), "demo"
    else:
        path = Path(spec)
        if path.suffix.lower() == ".vtp" and path.exists():
            try:
                return load_baked(path)
            except ValueError:
                pass  # a plain .vtp mesh: bake it like any other
        mesh, name = load_mesh(path), path.stem
    key = hashlib.sha256(f"{Path(spec).resolve() if spec != DEMO else DEMO}".encode()).hexdigest()
    out = cache_dir() / f"{name}-{key[:12]}-l{lmax}-{mode}-{rays}.vtp"
    return bake_cached(mesh, out, lmax=lmax, mode=mode, rays=rays, progress=progress)[0]


@dataclass
class Scene:
    """What a screenshot shows: one SH mesh, optionally the sky behind it."""

    plotter: pv.Plotter
    mesh: SHMeshController
    skybox: Skybox | None


def build_scene(
    baked: pv.PolyData,
    env: Environment,
    lmax: int | None = None,
    mode: str = "sh_ao",
    exposure: float = 0.0,
    operator: str = "reinhard",
    gamma: float | None = None,
    size: tuple[int, int] = (800, 600),
    view: str = "iso",
    skybox: bool = True,
    background=(0.1, 0.1, 0.12),
    plotter: pv.Plotter | None = None,
) -> Scene:
    """An offscreen plotter with the SH mesh lit by ``env`` (and its skybox)."""
    if view not in VIEWS:
        raise ValueError(f"unknown view {view!r}; choose one of {', '.join(VIEWS)}")
    plotter = plotter or offscreen_plotter(size)
    plotter.set_background(background)
    light_lmax = lmax if lmax is not None else lmax_of(baked.point_data["sh_transfer"].shape[1])
    light = env.project(light_lmax)
    sky = Skybox(plotter, env, exposure, operator, gamma) if skybox else None
    controller = add_sh_mesh(
        plotter,
        baked,
        light,
        lmax=lmax,
        mode=mode,
        exposure=exposure,
        operator=operator,
        gamma=gamma,
    )
    set_view(plotter, baked, view)
    return Scene(plotter, controller, sky)


def set_view(plotter: pv.Plotter, mesh: pv.PolyData, view: str) -> None:
    """Camera on the ``view`` side of the mesh, looking at its centre, whole mesh in frame."""
    direction, up = (np.asarray(v, float) for v in VIEWS[view])
    direction /= np.linalg.norm(direction)
    centre = np.asarray(mesh.center)
    radius = 0.5 * float(np.linalg.norm(np.ptp(np.asarray(mesh.points), axis=0))) or 1.0
    distance = radius / np.tan(np.radians(plotter.camera.view_angle / 2)) * 1.1
    plotter.camera_position = [tuple(centre + distance * direction), tuple(centre), tuple(up)]
    plotter.reset_camera_clipping_range()


def save_screenshot(plotter: pv.Plotter, path: Path | str) -> Path:
    """Render and write a PNG atomically; returns the path."""
    path = Path(path)
    plotter.render()  # pyvista renders on its own only before the first screenshot
    with atomic_path(path) as tmp:
        plotter.screenshot(str(tmp))
    return path


def render_file(
    mesh: str,
    output: Path,
    env: str = "sky",
    lmax: int = 4,
    mode: str = "sh_ao",
    rays: int = 256,
    bake_mode: str = "shadowed",
    rotate_env=(0.0, 0.0, 0.0),
    exposure: float = 0.0,
    view: str = "iso",
    size=(800, 600),
    skybox: bool = True,
    progress=None,
) -> Path:
    """The whole ``shvis render`` job; returns the PNG written."""
    parse_mode(mode, lmax)  # fail on a bad mode, or on a machine without GL, before baking
    ensure_opengl()
    if view not in VIEWS:
        raise ValueError(f"unknown view {view!r}; choose one of {', '.join(VIEWS)}")
    environment = load_environment(env).rotated(euler_yaw_pitch_roll(*rotate_env))
    baked = baked_mesh(mesh, lmax, bake_mode, rays, progress=progress)
    scene = build_scene(
        baked,
        environment,
        lmax=lmax,
        mode=mode,
        exposure=exposure,
        size=size,
        view=view,
        skybox=skybox,
    )
    try:
        return save_screenshot(scene.plotter, output)
    finally:
        scene.plotter.close()
