"""``shvis.show``: the SH-lit scene as a picture in a Jupyter notebook.

The picture is rendered on the kernel's side by the real SH shaders, in an offscreen EGL
plotter built by :func:`shvis.render.scene.build_scene` -- the engine of ``shvis render``,
so the same baked mesh, environment, size, view and display fields give the same pixels.
By default the result is a still image: :class:`NotebookView` carries the PNG and answers
IPython's ``_repr_png_`` / ``_repr_mimebundle_``, so a notebook shows it (and keeps it in
the saved file) without a running server. ``interactive=True`` gives a :class:`LiveView`
instead: the page of ``shvis serve`` (:class:`shvis.web.app.WebApp`, the workbench's model
and view) served from the kernel's own event loop on a free local port and embedded as an
iframe -- drag to orbit, the sliders drive the model -- with the still PNG beside it in
the bundle for viewers that show no HTML. The iframe points at ``127.0.0.1``: the browser
must run on the kernel's machine (a remote kernel needs that port forwarded).
"""

from __future__ import annotations

import asyncio
import io
import itertools
import socket
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyvista as pv
from PIL import Image

from shvis.bake.baked import BakedMesh
from shvis.bake.settings import BakeSettings
from shvis.io_utils import atomic_path
from shvis.lighting.environment import Environment
from shvis.lighting.report import load_environment
from shvis.render.gl import render_checked
from shvis.render.offscreen import offscreen_plotter
from shvis.render.scene import DEFAULT_LMAX, REFERENCE_RAYS, baked_mesh, build_scene

#: The picture's size in pixels (width, height) unless told otherwise.
DEFAULT_SIZE = (480, 360)
#: Pixels the live page needs around the view (its drawer of controls, title and status).
PAGE_MARGIN = (360, 140)
_SERVER_NUMBERS = itertools.count()


@dataclass(frozen=True)
class NotebookView:
    """One rendered picture of a shown scene, as a notebook displays it.

    ``png``: the encoded picture (8-bit sRGB RGB); ``caption``: one line saying what it
    shows (the notebook's ``text/plain`` form).
    """

    png: bytes
    caption: str

    @property
    def image(self) -> np.ndarray:
        """The picture as an ``(height, width, 3)`` uint8 array."""
        return np.asarray(Image.open(io.BytesIO(self.png)).convert("RGB"))

    def save(self, path: Path | str) -> Path:
        """Write the PNG atomically; returns the path."""
        path = Path(path)
        with atomic_path(path) as tmp:
            Path(tmp).write_bytes(self.png)
        return path

    def _repr_png_(self) -> bytes:
        return self.png

    def _repr_mimebundle_(self, include=None, exclude=None) -> dict[str, object]:
        return {"image/png": self.png, "text/plain": self.caption}

    def __repr__(self) -> str:
        return f"<NotebookView {self.caption}>"


def show(
    mesh: pv.PolyData | BakedMesh | str,
    env: Environment | str = "sky",
    *,
    lmax: int | None = None,
    size: tuple[int, int] = DEFAULT_SIZE,
    view: str = "iso",
    skybox: bool = True,
    max_lights: int = 0,
    reference_rays: int = REFERENCE_RAYS,
    interactive: bool = False,
    **display,
) -> NotebookView | LiveView:
    """The SH-lit picture of ``mesh`` under ``env``, for a notebook cell to display.

    ``mesh``: a baked mesh (:func:`shvis.bake.bake`'s ``PolyData`` or a
    :class:`~shvis.bake.baked.BakedMesh`), or what ``shvis render`` takes -- a mesh file,
    a baked ``.vtp`` or ``"demo"`` (baked into the cache at :data:`DEFAULT_LMAX`).
    ``env``: an :class:`~shvis.lighting.environment.Environment`, a map file or
    ``"sky"``. ``lmax``: the bands shown (default: all the bake holds); ``size`` in pixels
    (width, height); ``view``: a side of :data:`shvis.render.scene.VIEWS`; ``max_lights``
    and ``reference_rays`` (the ``error`` mode's ray-traced reference, rays per vertex):
    see :func:`shvis.render.scene.build_scene`. ``display``:
    :class:`~shvis.shading.display.DisplayState` fields -- ``mode`` (default ``sh_ao``),
    ``exposure`` (stops, default 0, as ``shvis render``), ``operator``, ``gamma``, ...

    A still picture rendered now, offscreen (Mesa EGL where there is no GPU);
    ``interactive=True``: a :class:`LiveView` (module docstring), which starts from the
    ``iso`` side without a skybox choice or an ``error`` mode (its reference is a workbench
    job) and needs a running event loop (a Jupyter kernel). Bad input -- a mesh without a
    bake, an lmax above the bake's, an unknown mode or view -- raises ``ValueError``
    before anything is drawn.
    """
    baked = _baked(mesh, lmax)
    environment = env if isinstance(env, Environment) else load_environment(env)
    held = BakedMesh.from_polydata(baked).lmax
    if lmax is not None and lmax > held:
        raise ValueError(f"the bake holds lmax {held}, not {lmax}")
    display = {"mode": "sh_ao", "exposure": 0.0, **display}
    if interactive:
        return _live(baked, environment, lmax, size, view, skybox, max_lights, display)
    plotter = offscreen_plotter(size)
    try:
        scene = build_scene(
            baked,
            environment,
            lmax=held if lmax is None else lmax,
            size=size,
            view=view,
            skybox=skybox,
            plotter=plotter,
            max_lights=max_lights,
            reference_rays=reference_rays,
            **display,
        )
        render_checked(plotter)  # a shader that did not compile raises here
        pixels = plotter.screenshot(return_img=True)
        shown = scene.mesh.shown
    finally:
        plotter.close()
    caption = (
        f"{baked.n_points} vertices · lmax {scene.mesh.lmax} · {shown.mode} · "
        f"{shown.exposure:+.2f} EV · {view} · {size[0]}x{size[1]}"
    )
    return NotebookView(_png(pixels), caption)


def _baked(mesh: pv.PolyData | BakedMesh | str, lmax: int | None) -> pv.PolyData:
    """``mesh`` as a baked ``PolyData``: kept as it is, or baked as ``shvis render`` does.

    A ``PolyData`` without a bake is refused by :meth:`BakedMesh.from_polydata` (``bake
    it first``).
    """
    if isinstance(mesh, BakedMesh):
        return mesh.to_polydata()
    if isinstance(mesh, pv.PolyData):
        return mesh
    return baked_mesh(str(mesh), BakeSettings(lmax=DEFAULT_LMAX if lmax is None else lmax))


@dataclass
class LiveView:
    """``shvis serve``'s page of one scene, served from the kernel and shown as an iframe.

    ``url``: the page (``127.0.0.1``, a free port); ``still``: the scene's first picture;
    ``app``: the running :class:`~shvis.web.app.WebApp`.
    """

    url: str
    still: NotebookView
    app: object = field(repr=False)

    def _repr_mimebundle_(self, include=None, exclude=None) -> dict[str, object]:
        width, height = self.app.scene.plotter.window_size
        frame = (
            f'<iframe src="{self.url}" width="{width + PAGE_MARGIN[0]}" '
            f'height="{height + PAGE_MARGIN[1]}" style="border: 0"></iframe>'
        )
        return {"text/html": frame, **self.still._repr_mimebundle_(include, exclude)}

    def close(self) -> None:
        """Stop serving the page and release the render window."""
        asyncio.ensure_future(self.app.server.stop())  # trame's stop is a coroutine
        self.app.scene.close()


def _live(baked, environment, lmax, size, view, skybox, max_lights, display) -> LiveView:
    """The :class:`LiveView` of :func:`show` (its arguments, checked for what a page has)."""
    from shvis.web.app import WebApp, scene_of

    if view != "iso" or not skybox or display["mode"] == "error":
        raise ValueError(
            "an interactive view starts from the iso side with its skybox and has no error "
            "mode; leave view, skybox and mode='error' out, or show a still picture"
        )
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        raise RuntimeError(
            "show(interactive=True) serves its page from a running event loop: call it in a "
            "Jupyter kernel, or run shvis serve"
        ) from None
    exposure = display.pop("exposure")
    scene = scene_of(baked, environment, lmax=lmax, exposure=exposure, size=size)
    try:
        scene.model.set_display(**display)
        if max_lights:
            scene.model.set_max_lights(max_lights)
        app = WebApp(scene, name=f"shvis-notebook-{next(_SERVER_NUMBERS)}")
        render_checked(scene.plotter)
        still = _encoded(scene.plotter.screenshot(return_img=True), scene.model, size)
        port = _free_port()
        app.server.start(
            exec_mode="task",
            host="127.0.0.1",
            port=port,
            open_browser=False,
            show_connection_info=False,
            disable_logging=True,
            timeout=0,
        )
    except Exception:
        scene.close()
        raise
    return LiveView(f"http://127.0.0.1:{port}/", still, app)


def _encoded(pixels, model, size) -> NotebookView:
    """The live scene's first picture as a :class:`NotebookView`."""
    caption = f"live view · lmax {model.lmax} · {model.display.mode} · {size[0]}x{size[1]}"
    return NotebookView(_png(pixels), caption)


def _png(pixels) -> bytes:
    """A screenshot's RGB(A) array as PNG bytes (RGB)."""
    buffer = io.BytesIO()
    Image.fromarray(np.asarray(pixels)[..., :3]).save(buffer, format="PNG")
    return buffer.getvalue()


def _free_port() -> int:
    """A TCP port free on 127.0.0.1 now (the OS's pick)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]
