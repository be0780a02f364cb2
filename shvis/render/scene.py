"""Offscreen screenshots of SH-lit meshes: the engine behind ``shvis render``.

Cameras look at the mesh centre from a named side: ``+x`` puts the camera on the +X side
looking along -X (towards the centre); ``iso`` looks from (+1, +1, +1). Y is up, except
for the +y/-y views (up = -Z / +Z). Environment rotations given as ``yaw,pitch,roll``
(degrees) are ``R = Ry(yaw) Rx(pitch) Rz(roll)``.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pyvista as pv

from shvis.accuracy.reference import reference_irradiance
from shvis.accuracy.refine import refine_reference
from shvis.bake import bake_cached
from shvis.bake.baked import BakedMesh
from shvis.bake.cache import cache_path, load_baked
from shvis.bake.settings import BakeSettings
from shvis.io_utils import atomic_path
from shvis.lighting import Environment
from shvis.lighting.dominant import default_lights
from shvis.lighting.lights import extract_lights
from shvis.lighting.local import SphereLight
from shvis.lighting.reflection import Material
from shvis.lighting.report import load_environment
from shvis.lighting.ringing import Ringing, ringing
from shvis.lighting.tonemap import CameraResponse
from shvis.mesh import load_mesh
from shvis.mesh.generate import demo_scene
from shvis.render.gl import gl_limits, render_checked
from shvis.render.gpu_budget import check_gpu_fit
from shvis.render.legend import Legend
from shvis.render.mesh_controller import SHMeshController
from shvis.render.offscreen import ensure_opengl, offscreen_plotter
from shvis.render.sh_actor import add_lamp_actor, add_sh_mesh
from shvis.render.skybox import Skybox
from shvis.sh.euler import euler_yaw_pitch_roll
from shvis.shading.display import DisplayState, parse_mode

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
#: Bands a mesh that is not yet baked is baked and shown at when no lmax is given.
DEFAULT_LMAX = BakeSettings().lmax
#: Rays per vertex of the ``error`` mode's reference (MIS: half cosine, half map).
REFERENCE_RAYS = 256
#: ``max_lights`` of :func:`render_file` asking for the workbench's choice of lights.
AUTO_LIGHTS = "auto"
#: Lights that choice takes at most (the workbench's lights box goes as far).
MAX_AUTO_LIGHTS = 8


def baked_mesh(
    spec: str,
    settings: BakeSettings,
    progress=None,
    check=None,
    orient: str = "auto",
    up: str = "y",
) -> pv.PolyData:
    """A baked mesh from ``spec``.

    ``spec`` is a baked ``.vtp`` (used as it is), any mesh file (baked into the cache
    folder, reused when it matches), or ``"demo"`` for the built-in scene. ``check`` is
    called with the mesh's vertex count before any bake starts (to refuse early);
    ``orient`` and ``up`` go to :func:`shvis.mesh.load_mesh`.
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
        mesh, name = load_mesh(path, orient=orient, up=up), path.stem
    if check is not None:
        check(mesh.n_points)
    settings.validate(mesh.n_points)
    source = Path(spec).resolve() if spec != DEMO else DEMO
    key = hashlib.sha256(f"{source}|{orient}|{up}".encode()).hexdigest()
    out = cache_path(name, key, settings)
    return bake_cached(mesh, out, **asdict(settings), progress=progress)[0]


@dataclass
class Scene:
    """What a screenshot shows: one SH mesh, optionally the sky behind it."""

    plotter: pv.Plotter
    mesh: SHMeshController
    skybox: Skybox | None
    #: Where the shown light (SH + extracted lights) rings negative before clamping.
    ringing: Ringing


def build_scene(
    baked: pv.PolyData,
    env: Environment,
    lmax: int | None = None,
    size: tuple[int, int] = (800, 600),
    view: str = "iso",
    skybox: bool = True,
    background=(0.1, 0.1, 0.12),
    plotter: pv.Plotter | None = None,
    max_lights: int = 0,
    reference_rays: int = REFERENCE_RAYS,
    reference_max_rays: int | None = None,
    lamps: Sequence[SphereLight] = (),
    lamp_strength: float = 1.0,
    mirror: float | None = None,
    **display,
) -> Scene:
    """An offscreen plotter with the SH mesh lit by ``env`` (and its skybox).

    ``max_lights`` > 0 takes that many lights out of the map
    (:func:`~shvis.lighting.lights.extract_lights`: shadowed direct light plus the
    residual's SH); the ``error`` mode compares with a ``reference_rays`` ray-traced
    reference, refined up to ``reference_max_rays`` per vertex where its noise is not
    below half the shown model's error (:func:`~shvis.accuracy.refine.refine_reference`;
    None or no more than ``reference_rays``: not refined). ``lamps``: near sphere lights
    (world units), distance-weighted at ``lamp_strength`` and drawn as glowing spheres;
    ``mirror``: a Fresnel mirror layer of that F0 on every part
    (:mod:`shvis.lighting.reflection`). ``display``:
    :class:`~shvis.shading.display.DisplayState` fields (mode, exposure, ...).
    """
    if view not in VIEWS:
        raise ValueError(f"unknown view {view!r}; choose one of {', '.join(VIEWS)}")
    plotter = plotter or offscreen_plotter(size)
    plotter.set_background(background)
    light_lmax = lmax if lmax is not None else BakedMesh.from_polydata(baked).lmax
    lights, light = (), None
    if max_lights:
        split = extract_lights(env, max_lights=max_lights)
        lights, light = split.lights, split.residual_sh(light_lmax)
    light = env.project(light_lmax) if light is None else light
    reference = None
    if parse_mode(display.get("mode", "sh_ao"), light_lmax).kind == "error":
        reference = reference_irradiance(baked, env, rays=reference_rays, lights=list(lamps))
    controller = add_sh_mesh(
        plotter,
        baked,
        light,
        lmax=lmax,
        lights=lights,
        reference=reference,
        lamps=lamps,
        lamp_strength=lamp_strength,
        **display,
    )
    if mirror is not None:
        parts = np.unique(BakedMesh.from_polydata(baked).part_ids)
        controller.set_reflections(env, {int(p): Material(mirror) for p in parts}, render=False)
    if reference is not None and (reference_max_rays or 0) > reference_rays:
        refined = refine_reference(
            baked, env, reference, controller.model_irradiance(), reference_max_rays, lights=lamps
        )
        controller.set_reference(refined, render=False)
    for lamp in lamps:
        add_lamp_actor(plotter, lamp, controller.shown.exposure)
    sky = Skybox(plotter, env, controller.state) if skybox else None
    if controller.shown.parsed.kind == "error" or controller.shown.parsed.signed:
        Legend(plotter).show(controller.shown, controller.error_top, controller.signed_top)
    set_view(plotter, baked, view)
    shown_sh = light[: (controller.lmax + 1) ** 2]
    return Scene(plotter, controller, sky, ringing(shown_sh, lights))


def set_view(plotter: pv.Plotter, mesh: pv.PolyData, view: str) -> None:
    """Camera on the ``view`` side of the mesh, looking at its centre, whole mesh in frame."""
    direction, up = (np.asarray(v, float) for v in VIEWS[view])
    direction /= np.linalg.norm(direction)
    centre = np.asarray(mesh.center)
    radius = 0.5 * float(np.linalg.norm(np.ptp(np.asarray(mesh.points), axis=0))) or 1.0
    camera = plotter.renderer.GetActiveCamera()  # VTK's own: PyVista's would render first
    distance = radius / np.tan(np.radians(camera.GetViewAngle() / 2)) * 1.1
    camera.SetPosition(*(centre + distance * direction))
    camera.SetFocalPoint(*centre)
    camera.SetViewUp(*up)
    plotter.renderer.ResetCameraClippingRange()
    plotter.camera_set = True


def save_screenshot(plotter: pv.Plotter, path: Path | str) -> Path:
    """Render and write a PNG atomically; returns the path."""
    path = Path(path)
    render_checked(plotter)  # a shader that did not compile raises here, before any file
    with atomic_path(path) as tmp:
        plotter.screenshot(str(tmp))
    return path


def render_file(
    mesh: str,
    output: Path,
    env: str = "sky",
    lmax: int | None = None,
    mode: str = "sh_ao",
    rays: int = 256,
    bake_mode: str = "shadowed",
    scheme: str = "fibonacci",
    estimator: str = "complement",
    rotate_env=(0.0, 0.0, 0.0),
    exposure: float = 0.0,
    operator: str = "reinhard",
    gamma: float | str = "srgb",
    response: str | None = None,
    view: str = "iso",
    size=(800, 600),
    skybox: bool = True,
    progress=None,
    orient: str = "auto",
    up: str = "y",
    max_lights: int | str = 0,
    reference_rays: int = REFERENCE_RAYS,
    reference_max_rays: int | None = None,
    report=None,
    lamps: Sequence[SphereLight] = (),
    lamp_strength: float = 1.0,
    mirror: float | None = None,
) -> Path:
    """The whole ``shvis render`` job; returns the PNG written.

    ``lmax``: the bands shown; ``None`` shows a baked ``.vtp`` at the lmax it holds and bakes
    any other mesh at :data:`DEFAULT_LMAX`. A given lmax above what a bake holds is refused.

    ``rays``, ``bake_mode``, ``scheme``, ``estimator``: the bake's
    (:class:`~shvis.bake.settings.BakeSettings`, ``mode`` there) when ``mesh`` is not baked.
    ``max_lights``, ``reference_rays``, ``reference_max_rays``, ``lamps``,
    ``lamp_strength``, ``mirror``: see
    :func:`build_scene`, except that ``max_lights="auto"`` chooses as the workbench does
    when it opens a map (:func:`~shvis.lighting.dominant.default_lights`: the hybrid
    under a dominant light, pure SH otherwise); ``report`` (a callable taking one line)
    hears that choice and the ``error`` mode's mean and p99 error.

    Everything that can be refused is refused before baking or rendering: the mode, the
    view, the bake's size, and lmax against what this machine's OpenGL context can hold.
    """
    curve = CameraResponse.load(response) if response is not None else None
    wanted = DEFAULT_LMAX if lmax is None else lmax
    state = DisplayState(
        lmax=wanted, mode=mode, exposure=exposure, operator=operator, gamma=gamma, response=curve
    )
    if view not in VIEWS:
        raise ValueError(f"unknown view {view!r}; choose one of {', '.join(VIEWS)}")
    ensure_opengl()
    environment = load_environment(env).rotated(euler_yaw_pitch_roll(*rotate_env))
    if max_lights == AUTO_LIGHTS:
        choice = default_lights(environment, MAX_AUTO_LIGHTS)
        max_lights = choice.count
        if report is not None:
            report(choice.message())
    plotter = offscreen_plotter(size)
    try:
        limits = gl_limits(plotter)
        settings = BakeSettings(
            lmax=wanted, mode=bake_mode, rays=rays, scheme=scheme, estimator=estimator
        )
        baked = baked_mesh(
            mesh,
            settings,
            progress=progress,
            check=lambda n_points: check_gpu_fit(wanted, n_points, limits, "auto"),
            orient=orient,
            up=up,
        )
        held = BakedMesh.from_polydata(baked)
        use = held.lmax if lmax is None else min(lmax, held.lmax)
        check_gpu_fit(use, baked.n_points, limits, "auto")
        if held.settings is not None and use < wanted and lmax is not None:
            raise ValueError(
                f"{mesh}: the bake holds lmax {held.lmax}, not {lmax}; leave --lmax out to "
                f"show it at its own lmax, or bake again at lmax {lmax}"
            )
        parse_mode(mode, use)
        scene = build_scene(
            baked,
            environment,
            lmax=use,
            view=view,
            skybox=skybox,
            plotter=plotter,
            max_lights=max_lights,
            reference_rays=reference_rays,
            reference_max_rays=reference_max_rays,
            lamps=lamps,
            lamp_strength=lamp_strength,
            mirror=mirror,
            **{k: getattr(state, k) for k in ("mode", "exposure", "operator", "gamma", "response")},
        )
        if report is not None and scene.mesh.shown.parsed.kind == "error":
            report(error_summary(scene.mesh))
        if report is not None and scene.ringing.message():
            report(scene.ringing.message())
        return save_screenshot(scene.plotter, output)
    finally:
        plotter.close()


def error_summary(controller: SHMeshController) -> str:
    """One line: the shown model's mean / p99 error, the reference's noise, the share below it."""
    errors = controller.errors()
    ref = controller.reference
    noise = float(ref.stderr.mean() / max(ref.irradiance.mean(), 1e-300))
    lights = len(controller.lights)
    model = f"{lights} light(s) + SH" if lights else "pure SH"
    return (
        f"error of {model} lmax {controller.lmax} ({controller.bake_mode} bake): mean "
        f"{errors.mean():.2%}, p99 {np.percentile(errors, 99):.2%} of the mean irradiance, "
        f"against a {ref.describe()} reference (its noise {noise:.2%}, taken out); "
        f"{controller.below_noise().mean():.1%} of vertices below the reference's noise"
    )
