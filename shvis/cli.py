"""The ``shvis`` command: one entry point, one sub-command per job.

Every sub-command prints where it wrote its outputs; bad input ends with a one-line
message naming the file and the problem, and exit status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

from shvis.accuracy.metric import METRICS, P99_SAMPLE, SAMPLE, VERTEX_FLOOR, Metric
from shvis.bake.settings import ESTIMATORS, SCHEMES, BakeMode, Estimator, Scheme
from shvis.bake.settings import MODES as BAKE_MODES
from shvis.bench import SUITES
from shvis.lighting.environment import KINDS as ENVIRONMENT_KINDS
from shvis.lighting.environment import EnvironmentKind
from shvis.lighting.frames import UP_AXES as ENVIRONMENT_UP_AXES
from shvis.lighting.frames import UpAxis
from shvis.lighting.layouts import CUBE_LAYOUTS, LAYOUTS
from shvis.lighting.tonemap import OPERATORS, SRGB, ToneOperator
from shvis.mesh.orient import ORIENT_MODES
from shvis.mesh.orient import UP_AXES as MESH_UP_AXES
from shvis.shading.display import DISPLAY_MODES, DisplayKind

if TYPE_CHECKING:  # annotations only: these load Dask, tqdm and the lights at run time
    from distributed import Client
    from tqdm import tqdm

    from shvis.lighting.local import RectLight, SphereLight

#: Options whose values may start with "-" (``--view -x``, ``--rotate-env -30,0,0``);
#: argparse would take those values for options of their own.
DASH_VALUE_OPTIONS = ("--view", "--rotate-env", "--exposure", "--gamma", "--lamp", "--rect-lamp")


class UserError(Exception):
    """A problem with the user's input: printed as one line, exit status 2."""


# ------------------------------------------------------------------ shared by several commands
def _progress_bar(desc: str, total: int | None = None) -> tuple[tqdm, Callable[[int, int], None]]:
    """A tqdm bar (with ETA; silent when not a terminal) and a bake progress callback."""
    # Heavy modules are imported inside the functions that use them, here and in every
    # handler below, so that `shvis --help` and argument errors do not load them.
    from tqdm import tqdm

    bar = tqdm(total=total, unit="vtx", unit_scale=True, desc=desc, disable=None)

    def progress(done: int, all_vertices: int) -> None:
        bar.total = all_vertices
        bar.update(done - bar.n)

    return bar, progress


def _triple(text: str) -> tuple[float, float, float]:
    """``yaw,pitch,roll`` -> three floats (degrees)."""
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected yaw,pitch,roll in degrees, got {text!r}")
    return tuple(float(p) for p in parts)  # type: ignore[return-value]


def _add_screenshot_option(parser: argparse.ArgumentParser) -> None:
    """``--screenshot PATH`` of the workbench commands."""
    parser.add_argument(
        "--screenshot",
        type=Path,
        default=None,
        help="save the whole window once baked and rendered, then exit",
    )


def _add_mesh_options(parser: argparse.ArgumentParser) -> None:
    """``--orient`` and ``--up``: how a mesh file is read."""
    parser.add_argument(
        "--orient",
        choices=ORIENT_MODES,
        default="auto",
        help="auto (default): turn closed shells wound inward right side out; keep; flip",
    )
    parser.add_argument(
        "--up", choices=MESH_UP_AXES, default="y", help="the mesh file's up axis (default: y)"
    )


def _add_rotate_env_option(parser: argparse.ArgumentParser) -> None:
    """``--rotate-env YAW,PITCH,ROLL``."""
    parser.add_argument(
        "--rotate-env",
        type=_triple,
        default=(0.0, 0.0, 0.0),
        metavar="YAW,PITCH,ROLL",
        help="degrees: Ry(yaw) Rx(pitch) Rz(roll)",
    )


# ------------------------------------------------------------------ shvis demo
def _add_demo(subparsers: argparse._SubParsersAction) -> None:
    """``shvis demo``: the workbench on the demo scene, or the SH lobes picture."""
    demo = subparsers.add_parser("demo", help="the workbench on the built-in demo scene")
    _add_screenshot_option(demo)
    demo.add_argument(
        "--lobes",
        type=Path,
        default=None,
        help="instead: write the SH basis lobes picture to this PNG",
    )
    demo.add_argument("--lmax", type=int, default=4, help="bands of --lobes (default: 4)")
    demo.add_argument(
        "--lid",
        action="store_true",
        help="the keyframe demo: a box whose hinged lid the pose slider swings",
    )
    demo.add_argument(
        "--dynamic",
        action="store_true",
        help="the demo scene with a chrome ball and a near lamp lighting each other "
        "(drag them in Move object mode)",
    )
    demo.set_defaults(func=_demo)


def _demo(args: argparse.Namespace) -> int:
    """Run ``shvis demo``; returns the exit status."""
    from shvis.app.main import DEMO_SCREENSHOT, needs_virtual_display, rerun_under_xvfb

    if args.lobes is not None:
        from shvis.render.lobes import save_basis_picture

        path = save_basis_picture(args.lobes, lmax=args.lmax)
        print(f"wrote the SH basis lobes (l = 0..{args.lmax}) to {path.resolve()}")
        return 0
    if needs_virtual_display():
        shot = args.screenshot or DEMO_SCREENSHOT
        print(f"no display: running the workbench under Xvfb, saving {shot}")
        extra = (["--lid"] if args.lid else []) + (["--dynamic"] if args.dynamic else [])
        return rerun_under_xvfb(["demo", "--screenshot", str(shot), *extra])
    from shvis.app.main import run_workbench

    if args.lid and args.dynamic:
        raise UserError("--lid and --dynamic are two demos: give one")
    return run_workbench(
        [], None, args.screenshot, demo=not args.lid, lid=args.lid, dynamic=args.dynamic
    )


# ------------------------------------------------------------------ shvis view
def _add_view(subparsers: argparse._SubParsersAction) -> None:
    """``shvis view``: the workbench with the user's meshes and environment."""
    view = subparsers.add_parser("view", help="the workbench with your meshes and environment")
    view.add_argument("meshes", nargs="*", help="mesh files to open (baked on opening)")
    view.add_argument("--env", default=None, help="EXR/.hdr environment (default: sky)")
    view.add_argument(
        "--session",
        default=None,
        metavar="FILE.shvis.json",
        help="open a saved session (File > Save session...); meshes given join it",
    )
    view.add_argument(
        "--response", default=None, metavar="FILE.m", help="HDR Shop camera response curve"
    )
    _add_mesh_options(view)
    _add_screenshot_option(view)
    view.set_defaults(func=_view)


def _view(args: argparse.Namespace) -> int:
    """Run ``shvis view`` (under Xvfb when there is no display); returns the exit status."""
    from shvis.app.main import needs_virtual_display, rerun_under_xvfb, run_workbench

    if args.session is not None and args.env is not None:
        raise UserError("--session holds the environment: pass --env or --session, not both")
    if needs_virtual_display():
        if args.screenshot is None:
            raise UserError("no display: pass --screenshot PATH to run headless")
        argv = ["view", *args.meshes, "--screenshot", str(args.screenshot)]
        argv += ["--env", args.env] if args.env else []
        argv += ["--session", args.session] if args.session else []
        argv += ["--response", args.response] if args.response else []
        argv += ["--orient", args.orient, "--up", args.up]
        return rerun_under_xvfb(argv)
    return run_workbench(
        args.meshes,
        args.env,
        args.screenshot,
        response=args.response,
        import_options={"orient": args.orient, "up": args.up},
        session=args.session,
    )


# ------------------------------------------------------------------ shvis env
def _add_env(subparsers: argparse._SubParsersAction) -> None:
    """``shvis env`` and its sub-commands ``info``, ``lights`` and ``convert``."""
    env = subparsers.add_parser("env", help="inspect and convert HDR environments")
    env_sub = env.add_subparsers(dest="env_command", required=True)
    _add_env_info(env_sub)
    _add_env_lights(env_sub)
    _add_env_convert(env_sub)


def _add_layout_option(parser: argparse.ArgumentParser) -> None:
    """``--layout``: override the detected image layout."""
    parser.add_argument(
        "--layout",
        choices=LAYOUTS,
        default=None,
        help="override the layout detected from the image's shape",
    )


def _add_env_info(subparsers: argparse._SubParsersAction) -> None:
    """``shvis env info``: a report on one environment."""
    info = subparsers.add_parser("info", help="resolution, range, bad pixels, SH, recommended lmax")
    info.add_argument("file", help="EXR or .hdr file, or 'sky' for the built-in sun and sky")
    info.add_argument("--lmax", type=int, default=4, help="bands to report (default: 4)")
    info.add_argument(
        "--up", choices=ENVIRONMENT_UP_AXES, default=UpAxis.Y.value, help="the file's up axis"
    )
    _add_layout_option(info)
    info.add_argument("--json", action="store_true", help="print JSON instead of text")
    info.set_defaults(func=_env_info)


def _env_info(args: argparse.Namespace) -> None:
    """Run ``shvis env info``."""
    import json

    from shvis.lighting.report import describe, format_report, load_environment

    info = describe(load_environment(args.file, up=args.up, layout=args.layout), lmax=args.lmax)
    print(json.dumps(info, indent=2) if args.json else format_report(info))


def _add_env_lights(subparsers: argparse._SubParsersAction) -> None:
    """``shvis env lights``: the lights found in a map."""
    lights = subparsers.add_parser(
        "lights", help="suns and lamps found in the map (directional lights + residual)"
    )
    lights.add_argument("file", help="EXR or .hdr file, or 'sky' for the built-in sun and sky")
    lights.add_argument("--max", type=int, default=8, help="lights at most (default: 8)")
    lights.add_argument(
        "--factor",
        type=float,
        default=20.0,
        help="threshold: this many times the median luminance (default: 20)",
    )
    lights.add_argument(
        "--up", choices=ENVIRONMENT_UP_AXES, default=UpAxis.Y.value, help="the file's up axis"
    )
    _add_layout_option(lights)
    lights.add_argument("--json", action="store_true", help="print JSON instead of text")
    lights.set_defaults(func=_env_lights)


def _env_lights(args: argparse.Namespace) -> None:
    """Run ``shvis env lights``."""
    import json

    import numpy as np

    from shvis.lighting.lights import extract_lights
    from shvis.lighting.report import load_environment

    env = load_environment(args.file, up=args.up, layout=args.layout)
    split = extract_lights(env, max_lights=args.max, factor=args.factor)
    total = float(np.sum(env.project(0)[0]) * np.sqrt(4 * np.pi) / 3)  # mean RGB flux, W/m^2
    rows = [
        {
            "direction": [round(float(x), 5) for x in light.direction],
            "radius_deg": round(float(np.degrees(light.radius)), 3),
            "irradiance": [round(float(x), 6) for x in light.irradiance],
            "flux_fraction": round(float(light.irradiance.mean()) / total, 4) if total else 0.0,
        }
        for light in split.lights
    ]
    if args.json:
        print(json.dumps({"threshold": split.threshold, "lights": rows}, indent=2))
        return
    print(f"{env.source}: {len(rows)} lights above {split.threshold:.4g} (luminance)")
    for i, row in enumerate(rows):
        d = ", ".join(f"{x:+.3f}" for x in row["direction"])
        print(
            f"  {i}: direction ({d}), radius {row['radius_deg']:.2f} deg, "
            f"{row['flux_fraction']:.1%} of the map's flux"
        )


def _add_env_convert(subparsers: argparse._SubParsersAction) -> None:
    """``shvis env convert``: lat-long <-> cube map."""
    convert = subparsers.add_parser("convert", help="lat-long <-> cube map, written as EXR")
    convert.add_argument("input")
    convert.add_argument("output", type=Path)
    convert.add_argument("--to", choices=ENVIRONMENT_KINDS, required=True)
    convert.add_argument(
        "--size",
        type=int,
        default=None,
        help="lat-long width or cube face size (default: thesis eq. 6.1)",
    )
    convert.add_argument(
        "--cube-layout",
        choices=CUBE_LAYOUTS,
        default="vcross",
        help="layout of the written cube map (default: %(default)s)",
    )
    _add_layout_option(convert)
    convert.set_defaults(func=_env_convert)


def _env_convert(args: argparse.Namespace) -> None:
    """Run ``shvis env convert``."""
    from shvis.lighting.report import load_environment

    env = load_environment(args.input, up=UpAxis.Y.value, layout=args.layout)
    if args.to == EnvironmentKind.LATLONG:
        out = env.to_latlong(args.size)
        path = out.save(args.output, layout="latlong")
    else:
        out = env.to_cubemap(args.size)
        path = out.save(args.output, layout=args.cube_layout)
    print(
        f"wrote {path} ({args.to}, {out.resolution[0]} x {out.resolution[1]}"
        f"{' per face' if out.kind == EnvironmentKind.CUBE else ''})"
    )


def _add_estimator_option(parser: argparse.ArgumentParser) -> None:
    """``--estimator``: how a traced bake's rays become transfer, AO and bent normals."""
    parser.add_argument(
        "--estimator",
        choices=ESTIMATORS,
        default=Estimator.COMPLEMENT.value,
        help="complement: the closed form less what the blocked rays remove (an unblocked "
        "vertex exact, less noise); plain: the sums over the free rays (default: %(default)s)",
    )


# ------------------------------------------------------------------ shvis bake
def _add_bake(subparsers: argparse._SubParsersAction) -> None:
    """``shvis bake``: bake one mesh to a ``.vtp``."""
    bake = subparsers.add_parser(
        "bake", help="per-vertex SH transfer, AO and bent normals (Embree)"
    )
    bake.add_argument("mesh", help="VRML, PLY, OBJ, STL, VTK or VTP mesh, or 'demo'")
    bake.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        help="baked .vtp (default: MESH.baked.vtp in the current folder)",
    )
    bake.add_argument("--lmax", type=int, default=4, help="highest band (default: 4)")
    bake.add_argument("--mode", choices=BAKE_MODES, default=BakeMode.SHADOWED.value)
    bake.add_argument("--rays", type=int, default=256, help="rays per vertex (default: 256)")
    bake.add_argument(
        "--scheme",
        choices=SCHEMES,
        default=Scheme.FIBONACCI.value,
        help="ray pattern (default: fibonacci)",
    )
    _add_estimator_option(bake)
    bake.add_argument("--seed", type=int, default=0)
    bake.add_argument("--threads", type=int, default=None, help="default: all cores")
    bake.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="bake on a local Dask cluster of N worker processes (same result)",
    )
    bake.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="bake on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786)",
    )
    _add_mesh_options(bake)
    bake.set_defaults(func=_bake)


def _bake(args: argparse.Namespace) -> None:
    """Run ``shvis bake`` (or reuse its cache)."""
    import time

    from shvis.bake import BakedMesh, bake_cached
    from shvis.mesh import load_mesh
    from shvis.mesh.io import report_of

    if args.mesh == "demo":
        from shvis.mesh.generate import demo_scene

        mesh = demo_scene()
    else:
        mesh = load_mesh(args.mesh, orient=args.orient, up=args.up)
    report = report_of(mesh)
    print(
        f"{args.mesh}: {report.points} vertices, {report.triangles} triangles"
        + ("" if report.is_closed else f", open ({report.boundary_edges} boundary edges)")
    )
    output = args.output or Path(args.mesh).with_suffix(".baked.vtp").name
    if args.workers is not None and args.scheduler is not None:
        raise UserError("give --workers N (a local cluster) or --scheduler ADDRESS, not both")
    with _dask_client(args) as client, _results_scratch(mesh.n_points, output) as scratch:
        bar, progress = _progress_bar(f"bake {args.mode}", mesh.n_points)
        start = time.perf_counter()
        try:
            baked, reused = bake_cached(
                mesh,
                output,
                lmax=args.lmax,
                mode=args.mode,
                rays=args.rays,
                seed=args.seed,
                scheme=args.scheme,
                estimator=args.estimator,
                threads=args.threads,
                progress=progress,
                client=client,
                scratch=scratch,
            )
        finally:
            bar.close()
        seconds = time.perf_counter() - start
        what = "reused the cache" if reused else f"baked in {seconds:.2f} s"
        print(
            f"{what}: {output} (lmax {args.lmax}, {args.mode}, {args.rays} rays); "
            f"AO mean {float(BakedMesh.from_polydata(baked).ao.mean()):.3f}"
            + ("" if scratch is None or reused else "; results were memory-mapped")
        )


#: Meshes from this many vertices bake into memory-mapped results (``shvis bake``).
MEMORY_MAPPED_VERTICES = 1_000_000


@contextlib.contextmanager
def _results_scratch(n_vertices: int, output: Path | str) -> Iterator[Path | None]:
    """A scratch directory beside ``output`` for a large bake's mapped results, or None."""
    if n_vertices < MEMORY_MAPPED_VERTICES:
        yield None
        return
    import tempfile

    parent = Path(output).resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=parent, prefix=".shvis-bake-") as scratch:
        yield Path(scratch)


@contextlib.contextmanager
def _dask_client(args: argparse.Namespace) -> Iterator[Client | None]:
    """The Dask client of ``shvis bake``, or None (bake in this process).

    A LocalCluster of ``--workers`` processes (one thread each), or the cluster at
    ``--scheduler``.
    """
    if args.workers is None and args.scheduler is None:
        yield None
        return
    from distributed import Client

    if args.scheduler is not None:
        try:
            client = Client(args.scheduler, timeout="10s")
        except OSError as exc:
            raise UserError(f"cannot reach the Dask scheduler at {args.scheduler}: {exc}") from exc
        with client:
            yield client
        return
    if args.workers < 1:
        raise UserError(f"--workers must be >= 1, got {args.workers}")
    from shvis.bake.distributed import local_client

    with local_client(args.workers) as client:
        yield client


# ------------------------------------------------------------------ shvis plan
def _fraction(text: str) -> float:
    """``1%`` -> 0.01, ``0.01`` -> 0.01."""
    try:
        value = float(text[:-1]) / 100 if text.endswith("%") else float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a fraction like 1% or 0.01, got {text!r}"
        ) from None
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"expected a fraction in (0, 1), got {text!r}")
    return value


def _add_plan(subparsers: argparse._SubParsersAction) -> None:
    """``shvis plan``: the cheapest light model for a target error."""
    plan = subparsers.add_parser(
        "plan", help="the cheapest light model (lights + SH lmax + rays) for a target error"
    )
    plan.add_argument("mesh", help="mesh file or 'demo'")
    plan.add_argument("--env", default="sky", help="EXR/.hdr file or 'sky' (default)")
    plan.add_argument(
        "--tol", type=_fraction, default=0.01, help="mean relative error, e.g. 1%% (default)"
    )
    plan.add_argument(
        "--metric",
        choices=METRICS,
        default=Metric.MEAN.value,
        help="what --tol bounds: mean (|dE| / mean E, default) or vertex (|dE| / the "
        f"vertex's own E, floored at {VERTEX_FLOOR * 100:.0f}%% of the mean: shadows as seen)",
    )
    plan.add_argument(
        "--p99",
        type=_fraction,
        default=None,
        metavar="FRACTION",
        help="also bound the metric's 99th percentile (its 95%% interval's top), e.g. 5%%; "
        f"judges {P99_SAMPLE} vertices unless --sample says otherwise",
    )
    _add_rotate_env_option(plan)
    plan.add_argument(
        "--sample",
        type=int,
        default=None,
        help=f"vertices judged (default: {SAMPLE}; {P99_SAMPLE} with --p99)",
    )
    plan.add_argument("--seed", type=int, default=0)
    plan.add_argument("--json", action="store_true", help="every candidate as JSON")
    plan.add_argument(
        "-o", "--output", type=Path, default=None, help="bake the chosen model to this .vtp"
    )
    _add_mesh_options(plan)
    plan.set_defaults(func=_plan)


def _finite_or_none(interval: tuple[float, float]) -> list[float | None]:
    """A p99 interval for JSON: an unbounded end (``inf``) as null."""
    return [x if math.isfinite(x) else None for x in interval]


def _plan(args: argparse.Namespace) -> int:
    """Run ``shvis plan``; returns 0 when a candidate meets ``--tol``, else 1."""
    import json

    from shvis.accuracy.plan import plan
    from shvis.bake import save_baked
    from shvis.lighting.report import load_environment
    from shvis.mesh import load_mesh
    from shvis.mesh.generate import demo_scene
    from shvis.sh.euler import euler_yaw_pitch_roll

    mesh = (
        demo_scene()
        if args.mesh == "demo"
        else load_mesh(args.mesh, orient=args.orient, up=args.up)
    )
    env = load_environment(args.env).rotated(euler_yaw_pitch_roll(*args.rotate_env))
    result = plan(
        mesh, env, args.tol, metric=args.metric, p99=args.p99, sample=args.sample, seed=args.seed
    )
    if args.json:
        rows = [
            {
                **e.candidate.__dict__,
                "mean_error": e.mean_error,
                "p99_error": e.p99_error,
                "p99_interval": _finite_or_none(e.p99_interval),
                "vertex_error": e.vertex_error,
                "vertex_p99": e.vertex_p99,
                "vertex_p99_interval": _finite_or_none(e.vertex_p99_interval),
                "bake_seconds": e.bake_seconds,
                "frame_seconds": e.frame_seconds,
                "turn_seconds": e.turn_seconds,
                "cost": e.cost,
            }
            for e in result.evaluations
        ]
        print(
            json.dumps(
                {
                    "chosen": rows[result.evaluations.index(result.chosen)],
                    "met": result.met,
                    "tol": args.tol,
                    "metric": str(result.metric),
                    "p99": args.p99,
                    "vertex_floor": VERTEX_FLOOR,
                    "sample": len(result.reference.vertices),
                    "candidates": rows,
                },
                indent=2,
            )
        )
    else:
        print(f"{args.mesh}: {mesh.n_points} vertices; {env.source}: {result.found} light(s) found")
        print(("chosen: " if result.met else "no candidate meets tol; best: ") + result.summary())
        best = {}
        for e in result.evaluations:
            key = e.candidate.lights
            if e.meets(args.tol, args.metric, args.p99) and (
                key not in best or e.cost < best[key].cost
            ):
                best[key] = e
        for lights, e in sorted(best.items()):
            print(
                f"  cheapest with {lights} light(s): {e.candidate.describe()} -- mean "
                f"{e.mean_error:.2%}, vertex {e.vertex_error:.2%}, {args.metric} p99 "
                f"{e.p99(args.metric):.2%}, cost {e.cost:.2f} s"
            )
    if args.output is not None:
        bar, progress = _progress_bar("bake", mesh.n_points)
        try:
            baked = result.bake(progress=progress)
        finally:
            bar.close()
        print(f"wrote {save_baked(baked, args.output)}")
    return 0 if result.met else 1


# ------------------------------------------------------------------ shvis render
#: The camera views of ``shvis render``: the names of :data:`shvis.render.scene.VIEWS`,
#: spelled out because importing :mod:`shvis.render` loads VTK's OpenGL modules
#: (tests/test_cli.py checks that the two lists agree).
VIEW_CHOICES = ("+x", "-x", "+y", "-y", "+z", "-z", "iso")


def _lamp(text: str) -> SphereLight:
    """``x,y,z,radius,radiance`` -> a SphereLight (grey radiance)."""
    from shvis.lighting.local import SphereLight

    parts = text.split(",")
    try:
        x, y, z, radius, radiance = (float(p) for p in parts)
        return SphereLight([x, y, z], radius, [radiance] * 3)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f"--lamp wants X,Y,Z,RADIUS,RADIANCE (radius > 0), got {text!r}"
        ) from exc


def _rect_lamp(text: str) -> RectLight:
    """``cx,cy,cz,ux,uy,uz,vx,vy,vz,radiance`` -> a RectLight (grey radiance)."""
    from shvis.lighting.local import RectLight

    try:
        values = [float(p) for p in text.split(",")]
        if len(values) != 10:
            raise ValueError(f"{len(values)} numbers")
        return RectLight(values[0:3], values[3:6], values[6:9], [values[9]] * 3)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            "--rect-lamp wants CX,CY,CZ,UX,UY,UZ,VX,VY,VZ,RADIANCE (centre, orthogonal "
            f"half-edges; it shines towards u x v), got {text!r}: {exc}"
        ) from exc


def _light_count(text: str) -> int | str:
    """``auto`` or a count of lights >= 0."""
    if text == "auto":
        return text
    if not text.isdigit():
        raise argparse.ArgumentTypeError(f"expected a count >= 0 or 'auto', got {text!r}")
    return int(text)


def _gamma(text: str) -> float | str:
    """``srgb`` or a power law's exponent > 0."""
    if text.lower() == SRGB:
        return SRGB
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected 'srgb' or a number > 0, got {text!r}")
    return value


def _size(text: str) -> tuple[int, int]:
    """``WxH`` -> (width, height), each at least 16."""
    w, _, h = text.lower().partition("x")
    if not (w.isdigit() and h.isdigit()) or int(w) < 16 or int(h) < 16:
        raise argparse.ArgumentTypeError(f"expected WxH of at least 16x16, got {text!r}")
    return int(w), int(h)


def _add_render(subparsers: argparse._SubParsersAction) -> None:
    """``shvis render``: an offscreen picture of an SH-lit mesh."""
    render = subparsers.add_parser("render", help="offscreen screenshot of an SH-lit mesh (EGL)")
    render.add_argument("mesh", help="mesh file, a baked .vtp, or 'demo'")
    render.add_argument("-o", "--output", type=Path, required=True, help="PNG to write")
    render.add_argument("--env", default="sky", help="EXR/.hdr file or 'sky' (default)")
    render.add_argument(
        "--lmax",
        type=int,
        default=None,
        help="highest band shown (default: a baked .vtp's own lmax; 4 for a mesh baked here)",
    )
    render.add_argument(
        "--mode",
        default=DisplayKind.SH_AO.value,
        help=f"display mode: {', '.join(DISPLAY_MODES)} (default: %(default)s)",
    )
    render.add_argument("--rays", type=int, default=256, help="rays per vertex when baking")
    render.add_argument("--bake-mode", choices=BAKE_MODES, default=BakeMode.SHADOWED.value)
    render.add_argument(
        "--scheme",
        choices=SCHEMES,
        default=Scheme.FIBONACCI.value,
        help="ray pattern (default: fibonacci)",
    )
    _add_estimator_option(render)
    _add_rotate_env_option(render)
    render.add_argument("--exposure", type=float, default=0.0, help="stops (EV)")
    render.add_argument(
        "--operator", choices=OPERATORS, default=ToneOperator.REINHARD.value, help="tone curve"
    )
    render.add_argument(
        "--gamma",
        type=_gamma,
        default=SRGB,
        help="display encoding: srgb (default) or a power, e.g. 2.2",
    )
    render.add_argument(
        "--response",
        default=None,
        metavar="FILE.m",
        help="HDR Shop camera response curve; replaces --operator and --gamma",
    )
    render.add_argument("--view", choices=VIEW_CHOICES, default="iso")
    render.add_argument("--size", type=_size, default=(800, 600), metavar="WxH")
    render.add_argument("--no-skybox", action="store_true", help="plain background")
    render.add_argument(
        "--lights",
        type=_light_count,
        default=0,
        metavar="N|auto",
        help="take up to N suns/lamps out of the map as shadowed lights; auto: the "
        "workbench's choice (every light found when the brightest holds a fifth of the "
        "map's light, else none) (default: 0, pure SH)",
    )
    render.add_argument(
        "--lamp",
        type=_lamp,
        action="append",
        default=None,
        metavar="X,Y,Z,RADIUS,RADIANCE",
        help="a near sphere light (world units; distance-weighted SH, drawn as a sphere); "
        "repeat it for more lamps",
    )
    render.add_argument(
        "--rect-lamp",
        type=_rect_lamp,
        action="append",
        default=None,
        metavar="CX,CY,CZ,UX,UY,UZ,VX,VY,VZ,RADIANCE",
        help="a rectangular emitter (a window, a soft box): centre and half-edge vectors, "
        "shining towards u x v; repeat it for more",
    )
    render.add_argument(
        "--lamp-strength",
        type=float,
        default=1.0,
        help="the lamps' distance-weighting exponent (0: seen from the mesh centre only)",
    )
    render.add_argument(
        "--mirror",
        type=float,
        default=None,
        metavar="F0",
        help="a Fresnel mirror layer on the mesh (F0 in [0, 1]: 0.04 clear coat, 0.9 chrome)",
    )
    render.add_argument(
        "--reference-rays",
        type=int,
        default=256,
        metavar="N",
        help="rays per vertex of the ray-traced reference of --mode error (default: 256)",
    )
    render.add_argument(
        "--reference-max-rays",
        type=int,
        default=None,
        metavar="M",
        help="refine the reference up to M rays per vertex where its noise is not below half "
        "the model's error (default: not refined)",
    )
    _add_mesh_options(render)
    render.set_defaults(func=_render)


def _render(args: argparse.Namespace) -> None:
    """Run ``shvis render`` (baking first unless the cache holds the bake)."""
    from shvis.render.scene import render_file

    bar, progress = _progress_bar("bake")
    try:
        path = render_file(
            args.mesh,
            args.output,
            env=args.env,
            lmax=args.lmax,
            mode=args.mode,
            rays=args.rays,
            bake_mode=args.bake_mode,
            scheme=args.scheme,
            estimator=args.estimator,
            rotate_env=args.rotate_env,
            exposure=args.exposure,
            operator=args.operator,
            gamma=args.gamma,
            response=args.response,
            view=args.view,
            size=args.size,
            skybox=not args.no_skybox,
            progress=progress,
            orient=args.orient,
            up=args.up,
            max_lights=args.lights,
            reference_rays=args.reference_rays,
            reference_max_rays=args.reference_max_rays,
            report=print,
            lamps=(*(args.lamp or ()), *(args.rect_lamp or ())),
            lamp_strength=args.lamp_strength,
            mirror=args.mirror,
        )
    finally:
        bar.close()
    print(f"wrote {path}")


# ------------------------------------------------------------------ shvis serve
def _add_serve(subparsers: argparse._SubParsersAction) -> None:
    """``shvis serve``: the SH-lit scene in a browser (trame, rendered on this machine)."""
    serve = subparsers.add_parser("serve", help="the SH-lit scene in a browser (trame)")
    serve.add_argument("mesh", nargs="?", default="demo", help="mesh file, baked .vtp or 'demo'")
    serve.add_argument("--env", default="sky", help="EXR/.hdr file or 'sky' (default)")
    serve.add_argument(
        "--lmax",
        type=int,
        default=None,
        help="bands shown at start (default: a baked .vtp's own lmax; 4 for a mesh baked here)",
    )
    serve.add_argument(
        "--exposure", type=float, default=None, help="stops (EV; default: metered from the map)"
    )
    serve.add_argument("--size", type=_size, default=(800, 600), metavar="WxH")
    serve.add_argument("--port", type=int, default=8080, help="0 takes a free port (default: 8080)")
    serve.add_argument(
        "--host",
        default="127.0.0.1",
        help="interface to listen on (default: 127.0.0.1, this machine only)",
    )
    _add_mesh_options(serve)
    serve.set_defaults(func=_serve)


def _serve(args: argparse.Namespace) -> None:
    """Run ``shvis serve`` until interrupted (baking first unless the cache holds the bake)."""
    from shvis.web.app import LOCALHOST, WebApp, build_scene

    bar, progress = _progress_bar("bake")
    try:
        scene = build_scene(
            args.mesh,
            args.env,
            lmax=args.lmax,
            exposure=args.exposure,
            size=args.size,
            progress=progress,
            orient=args.orient,
            up=args.up,
        )
    finally:
        bar.close()
    if args.host != LOCALHOST:
        print(
            f"shvis serve: listening on {args.host}, not only this machine: anyone who can "
            "reach it can see and drive the view",
            flush=True,
        )
    try:
        WebApp(scene).start(args.host, args.port, lambda url: print(f"serving {url}", flush=True))
    finally:
        scene.close()


# ------------------------------------------------------------------ shvis export
def _albedo(text: str) -> tuple[float, float, float]:
    """``R,G,B`` (linear, each in [0, 1]) -> three floats."""
    parts = text.split(",")
    try:
        rgb = tuple(float(p) for p in parts)
    except ValueError:
        rgb = ()
    if len(rgb) != 3 or not all(0.0 <= c <= 1.0 for c in rgb):
        raise argparse.ArgumentTypeError(f"expected R,G,B linear in [0, 1], got {text!r}")
    return rgb  # type: ignore[return-value]


def _add_export(subparsers: argparse._SubParsersAction) -> None:
    """``shvis export``: a baked mesh's lighting as glTF (vertex colours + SH transfer)."""
    export = subparsers.add_parser(
        "export",
        help="a baked .vtp as glTF: lit vertex colours, the SH transfer, the light in extras",
    )
    export.add_argument("baked", type=Path, help="a baked .vtp (`shvis bake MESH -o OUT.vtp`)")
    export.add_argument("-o", "--output", type=Path, required=True, help=".glb to write")
    export.add_argument("--env", default="sky", help="EXR/.hdr file or 'sky' (default)")
    export.add_argument(
        "--lights",
        type=int,
        default=0,
        metavar="N",
        help="take up to N suns/lamps out of the map as shadowed lights (default: 0, pure SH)",
    )
    export.add_argument(
        "--albedo",
        type=_albedo,
        default=(1.0, 1.0, 1.0),
        metavar="R,G,B",
        help="linear albedo the irradiance is multiplied by (default: 1,1,1)",
    )
    export.set_defaults(func=_export)


def _export(args: argparse.Namespace) -> None:
    """Run ``shvis export``."""
    from shvis.bake.cache import load_baked
    from shvis.export.baked_light import baked_light
    from shvis.export.gltf import write_glb
    from shvis.lighting.report import load_environment

    if args.output.suffix.lower() != ".glb":
        raise UserError(f"{args.output}: the glTF is written as binary .glb")
    if args.lights < 0:
        raise UserError(f"--lights must be >= 0, got {args.lights}")
    mesh = load_baked(args.baked)  # errors name the file
    env = load_environment(args.env)
    light = baked_light(mesh, env, args.lights, args.albedo, name=args.baked.stem)
    path = write_glb(light, args.output)
    lights = len(light.extras["light"].get("lights", ()))
    print(
        f"wrote {path} ({len(light.positions)} vertices, lmax {light.extras['lmax']} in "
        f"{light.transfer_vectors} transfer attributes, {lights} light{'s' * (lights != 1)})"
    )


# ------------------------------------------------------------------ shvis bench
def _add_bench(subparsers: argparse._SubParsersAction) -> None:
    """``shvis bench``: a benchmark suite, all of them, or the report."""
    bench = subparsers.add_parser(
        "bench", help="speed/accuracy benchmarks writing JSON + PNG charts"
    )
    bench.add_argument(
        "suite",
        choices=(*SUITES, "all", "report"),
        help="a suite, all of them, or `report`: the Markdown report from the JSON in --out-dir",
    )
    bench.add_argument(
        "--out-dir",
        type=Path,
        default=Path("bench") / "results",
        help="where JSON and charts go, and where `report` reads them (default: %(default)s)",
    )
    bench.add_argument(
        "--report",
        type=Path,
        default=Path("docs") / "benchmarks.md",
        help="report only: the Markdown file written (default: %(default)s)",
    )
    bench.add_argument(
        "--quick",
        action="store_true",
        help="fewer sizes and repeats: a smoke run, not for the README numbers",
    )
    bench.add_argument(
        "--allow-dirty",
        action="store_true",
        help="measure a checkout with uncommitted changes (its JSON says +dirty: not for the "
        "committed report)",
    )
    bench.add_argument(
        "--mesh",
        default=None,
        help="accuracy only: your mesh file (or 'demo') instead of the generated scenes",
    )
    bench.add_argument(
        "--env", default=None, help="accuracy only: your EXR/.hdr map (or 'sky') for --mesh"
    )
    bench.add_argument(
        "--versus",
        choices=("mitsuba",),
        default=None,
        help="accuracy only: an independent path tracer on the same chart (Mitsuba 3: "
        "pip install 'shvis[versus]', Debian's libllvm19)",
    )
    bench.add_argument(
        "--fuzz",
        type=int,
        default=0,
        metavar="N",
        help="app only: N seeded random actions on the real window instead (exceptions, "
        "memory per action type, frame times)",
    )
    bench.set_defaults(func=_bench)


def _refuse_a_dirty_checkout(args: argparse.Namespace) -> None:
    """A full run's numbers must name a commit: none from uncommitted code, unless told."""
    from shvis.bench.common import CHECKOUT, git_commit

    if args.quick or args.allow_dirty or not git_commit().endswith("+dirty"):
        return
    raise UserError(
        f"{CHECKOUT} has uncommitted changes (git status): numbers measured on them name no "
        "commit; commit first, or pass --allow-dirty for a run that is not for the report"
    )


def _bench(args: argparse.Namespace) -> None:
    """Run ``shvis bench``: one suite, all of them, the fuzz run or the report."""
    import importlib

    if args.suite != "report":
        _refuse_a_dirty_checkout(args)
    if args.fuzz:
        if args.suite != "app":
            raise UserError("--fuzz N belongs to `shvis bench app`")
        from shvis.bench.app import run_fuzz_suite

        for path in run_fuzz_suite(args.out_dir, args.fuzz):
            print(f"wrote {path}")
        return
    if (args.mesh or args.env) and args.suite != "accuracy":
        raise UserError("--mesh and --env belong to `shvis bench accuracy`")
    if args.versus and args.suite not in ("accuracy", "all"):
        raise UserError("--versus belongs to `shvis bench accuracy` (or all)")
    if args.versus:
        from shvis.bench.mitsuba_irradiance import MitsubaMissing, require_mitsuba

        try:
            require_mitsuba()  # before minutes of planning, not after
        except MitsubaMissing as exc:
            raise UserError(str(exc)) from exc
    if args.suite == "accuracy" and (args.mesh or args.env):
        from shvis.bench.accuracy import run_on

        mesh, env = args.mesh or "demo", args.env or "sky"
        for path in run_on(args.out_dir, mesh, env, args.quick, args.versus):
            print(f"wrote {path}")
        return
    if args.suite == "report":
        from shvis.bench.report import ReportWouldLoseSuites, write_report

        try:
            print(f"wrote {write_report(args.out_dir, args.report)}")
        except ReportWouldLoseSuites as exc:
            raise UserError(str(exc)) from exc
        return
    suites = SUITES if args.suite == "all" else (args.suite,)
    for suite in suites:
        run_suite = importlib.import_module(f"shvis.bench.{suite}").run
        versus = {"versus": args.versus} if suite == "accuracy" else {}
        written = run_suite(args.out_dir, quick=args.quick, **versus)
        for path in written:
            print(f"wrote {path}")


# ------------------------------------------------------------------ the command
def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``shvis`` with all sub-commands."""
    parser = argparse.ArgumentParser(prog="shvis", description=__doc__.splitlines()[0])
    subparsers = parser.add_subparsers(dest="command", required=True)
    _add_demo(subparsers)
    _add_view(subparsers)
    _add_env(subparsers)
    _add_bake(subparsers)
    _add_plan(subparsers)
    _add_render(subparsers)
    _add_export(subparsers)
    _add_serve(subparsers)
    _add_bench(subparsers)
    return parser


def join_dash_values(argv: Sequence[str]) -> list[str]:
    """``--view -x`` -> ``--view=-x`` for :data:`DASH_VALUE_OPTIONS`.

    argparse refuses the first spelling: a value starting with "-" looks like an option.
    """
    out: list[str] = []
    items = list(argv)
    i = 0
    while i < len(items):
        if items[i] in DASH_VALUE_OPTIONS and i + 1 < len(items):
            out.append(f"{items[i]}={items[i + 1]}")
            i += 2
        else:
            out.append(items[i])
            i += 1
    return out


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """Warnings as one line each (``shvis: warning: ...``), without Python's source lines."""
    print(f"shvis: warning: {message}", file=file or sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``shvis``; returns the exit status."""
    import warnings

    warnings.showwarning = _show_warning
    args = build_parser().parse_args(join_dash_values(sys.argv[1:] if argv is None else argv))
    try:
        status = args.func(args)
    except (UserError, ValueError, FileNotFoundError, OSError, RuntimeError) as exc:
        print(f"shvis {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return int(status or 0)


if __name__ == "__main__":
    sys.exit(main())
