"""``shvis bench turn``: what turning the lights costs a hybrid mesh, and how soon it is exact.

A blob of 200k vertices (``--quick``: 20k), baked shadowed at lmax 2, under the built-in
sun sky with its sun taken out as one light (the residual as SH). Timed on the calling
thread, as the workbench's UI thread runs them, render excluded (the frame costs the same
in every case; ``shvis bench render`` times it):

* **pure SH**: the object turned (``set_rotation``) and the map turned (the SH rotated,
  ``update(light=...)``) -- a rotation of the light coefficients only;
* **hybrid, traced at once** (``progressive=False``): every turn retraces the light's
  shadows before it returns (what the workbench did before);
* **hybrid, progressive** (the workbench's): the object and the map turned in a drag of
  :data:`DRAG_STEPS` steps of :data:`STEP_DEG` degrees, one frame period apart, the
  background trace refining (:meth:`~shvis.render.mesh_controller.SHMeshController.refine`
  rendering as the window's timer does) between the steps.

Then, after the drag's last step, what is shown against the full trace of the final
orientation as time goes on: the largest and the mean difference of the ``sh_ao`` picture
per vertex (8-bit, the exposure putting the brightest percent of the exact picture at 80 %
of white) and the mean relative error of the direct irradiance, sampled at every refine.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from shvis.bake import bake
from shvis.bake.light_visibility import light_visibility
from shvis.bench.common import min_median_max, new_figure, save_figure, write_json
from shvis.lighting import synthetic as S
from shvis.lighting.lights import extract_lights, shadow_ray_count
from shvis.mesh import generate as G
from shvis.render.mesh_controller import SHMeshController
from shvis.render.offscreen import offscreen_plotter
from shvis.render.scene import set_view
from shvis.sh import rotate
from shvis.sh.euler import axis_rotation, euler_yaw_pitch_roll
from shvis.shading.shade import ObjectLight, display_colors, model_irradiance

LMAX = 2
BAKE_RAYS = 16
#: Degrees per step of a drag, and the steps.
STEP_DEG = 2.0
DRAG_STEPS = 10
#: Seconds between two steps of a drag (a frame at 30 fps) and between two refines.
FRAME_SECONDS = 1 / 30
#: Turns timed per pure-SH case, and per hybrid case traced at once.
SH_TURNS = 15
TRACED_TURNS = 3
#: The picture of the convergence: this size (pixels).
SIZE = (480, 360)


def scene(vertices: int):
    """The baked blob and the sun sky split into one light and the residual."""
    baked = bake(G.blob(vertices, seed=2), LMAX, "shadowed", BAKE_RAYS)
    env = S.sun_sky().to_environment(512).rotated(axis_rotation("y", np.radians(160.0)))
    return baked, env, extract_lights(env, max_lights=1)


def _timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def _object_turn(step: int) -> np.ndarray:
    return axis_rotation("y", np.radians(STEP_DEG * step))


def _env_turn(step: int) -> np.ndarray:
    return euler_yaw_pitch_roll(STEP_DEG * step, -0.5 * STEP_DEG * step, 0.0)


def pure_sh(plotter, baked, env) -> dict:
    """Turn costs of pure SH: the object, then the map (the SH rotated)."""
    light = env.project(LMAX)
    ctrl = SHMeshController(plotter, baked, light)
    try:
        ctrl.set_rotation(_object_turn(1), render=False)  # warm-up
        obj = [_timed(lambda i=i: ctrl.set_rotation(_object_turn(i), render=False))
               for i in range(2, SH_TURNS + 2)]  # fmt: skip
        env_turns = [
            _timed(lambda i=i: ctrl.update(light=rotate(light, _env_turn(i)), render=False))
            for i in range(1, SH_TURNS + 1)
        ]
    finally:
        ctrl.remove()
    return {"object": min_median_max(obj), "environment": min_median_max(env_turns)}


def traced_at_once(plotter, baked, split) -> dict:
    """Turn costs of the hybrid retracing the shadows before each turn returns."""
    ctrl = SHMeshController(plotter, baked, split.residual_sh(LMAX), lights=split.lights)
    try:
        obj = [_timed(lambda i=i: ctrl.set_rotation(_object_turn(i), render=False))
               for i in range(1, TRACED_TURNS + 1)]  # fmt: skip
    finally:
        ctrl.remove()
    return {"object": min_median_max(obj)}


def _env_update(ctrl, split, residual: np.ndarray, R) -> None:
    """What the workbench's yaw and pitch do to a mesh, turning by ``R``.

    The residual SH (projected once, as the model caches it) and the lights turned.
    """
    ctrl.update(
        light=rotate(residual, R),
        lights=tuple(light.rotated(R) for light in split.lights),
        render=False,
    )


def progressive(plotter, baked, split, which: str) -> dict:
    """A progressive drag (``which``: ``object`` or ``environment``), then its convergence."""
    residual = split.residual_sh(LMAX)
    ctrl = SHMeshController(plotter, baked, residual, lights=split.lights, progressive=True)
    set_view(plotter, baked, "iso")
    plotter.render()
    try:
        turns = []
        for i in range(1, DRAG_STEPS + 1):
            if which == "object":
                turns.append(_timed(lambda i=i: ctrl.set_rotation(_object_turn(i), render=False)))
            else:
                turns.append(_timed(lambda i=i: _env_update(ctrl, split, residual, _env_turn(i))))
            plotter.render()
            deadline = time.perf_counter() + FRAME_SECONDS
            while time.perf_counter() < deadline:
                ctrl.refine()
                time.sleep(0.002)
        last = time.perf_counter()
        shown = [(0.0, ctrl.visibility().copy(), ctrl.shadows.exact_fraction)]
        while ctrl.refining:
            time.sleep(FRAME_SECONDS)
            if ctrl.refine():
                shown.append(
                    (time.perf_counter() - last, ctrl.visibility().copy(),
                     ctrl.shadows.exact_fraction)
                )  # fmt: skip
        converged = time.perf_counter() - last
        curve = _errors(ctrl, baked, shown)
    finally:
        ctrl.remove()
    return {"turn": min_median_max(turns), "converged_seconds": converged, "after_turn": curve}


def _errors(ctrl, baked, shown) -> list[dict]:
    """Each shown state against the full trace: grey levels and direct irradiance error."""
    lights = ctrl.local_lights()
    full = light_visibility(baked, lights)
    state = ctrl.shown.replace(mode="sh_ao")
    sh = ctrl.local_light()

    def lit(visibility):
        return ObjectLight(sh, lights, visibility)

    exact_linear = model_irradiance(baked, lit(full), state)
    exposure = float(np.log2(0.8 / max(np.percentile(exact_linear, 99), 1e-300)))
    state = state.replace(exposure=exposure)
    exact = display_colors(baked, lit(full), state).astype(int)
    direct = np.einsum("nkc,kc->nc", full, [light.irradiance for light in lights])
    out = []
    for t, visibility, fraction in shown:
        grey = np.abs(display_colors(baked, lit(visibility), state).astype(int) - exact)
        est = np.einsum("nkc,kc->nc", visibility, [light.irradiance for light in lights])
        out.append({
            "seconds": t,
            "exact_fraction": fraction,
            "max_grey": int(grey.max()),
            "mean_grey": float(grey.mean()),
            "direct_error": float(np.abs(est - direct).mean() / max(direct.mean(), 1e-300)),
        })  # fmt: skip
    return out


def measure(quick: bool) -> dict:
    """Every case on one blob."""
    baked, env, split = scene(20_000 if quick else 200_000)
    plotter = offscreen_plotter(SIZE)
    try:
        results = {
            "vertices": baked.n_points,
            "lights": len(split.lights),
            "shadow_rays": sum(shadow_ray_count(light) for light in split.lights),
            "step_deg": STEP_DEG,
            "drag_steps": DRAG_STEPS,
            "pure_sh": pure_sh(plotter, baked, env),
            "traced_at_once": traced_at_once(plotter, baked, split),
            "progressive": {
                which: progressive(plotter, baked, split, which)
                for which in ("object", "environment")
            },
        }
    finally:
        plotter.close()
    return results


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = measure(quick)
    results["quick"] = quick
    fig, (ax, bx) = new_figure(ncols=2, width=5.0)
    for which, style in (("object", "o-"), ("environment", "s--")):
        curve = results["progressive"][which]["after_turn"]
        t = [1e3 * p["seconds"] for p in curve]
        ax.plot(t, [p["max_grey"] for p in curve], style, label=f"{which}: largest")
        ax.plot(t, [p["mean_grey"] for p in curve], style, alpha=0.5, label=f"{which}: mean")
    ax.axhline(1, color="grey", ls=":", lw=1, label="one grey level")
    ax.axvline(500, color="k", ls=":", lw=1)
    ax.set(xlabel="ms after the last turn", ylabel="grey levels off the full trace",
           title=f"{results['vertices']:,} vertices: what is shown")  # fmt: skip
    ax.legend(fontsize=7)
    cases = {
        "pure SH (object)": results["pure_sh"]["object"],
        "pure SH (map)": results["pure_sh"]["environment"],
        "traced at once": results["traced_at_once"]["object"],
        "progressive (object)": results["progressive"]["object"]["turn"],
        "progressive (map)": results["progressive"]["environment"]["turn"],
    }
    bx.barh(list(cases), [1e3 * c["median"] for c in cases.values()], log=True)
    bx.axvline(30, color="grey", ls=":", lw=1)
    bx.set(xlabel="ms per turn (median, render excluded)", title="cost of a turn")
    return [write_json(out_dir / "turn.json", results), save_figure(fig, out_dir / "turn.png")]
