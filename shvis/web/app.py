"""``shvis serve``: the SH-lit scene rendered on the server, shown and driven in a browser.

The scene is built as the Qt workbench builds it -- a :class:`~shvis.app.model.SceneModel`
observed by a :class:`~shvis.app.view.SceneView` -- in an offscreen EGL plotter of a fixed
size; trame-vtk's remote view streams that render window to the page as still images
(JPEG at quality 100, one per change) and forwards mouse drags to a trackball interactor
on the server. The controls (:mod:`~shvis.web.controls`) write through the model, the
status line and the controls are then set back from the model, so every client of the one
server sees the same state. The view starts from the ``iso`` side, as ``shvis render``.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

import pyvista as pv
from vtkmodules.vtkInteractionStyle import vtkInteractorStyleTrackballCamera
from vtkmodules.vtkRenderingUI import vtkGenericRenderWindowInteractor

from shvis.app.model import MeshEntry, SceneModel
from shvis.app.view import SceneView
from shvis.bake.baked import BakedMesh
from shvis.bake.settings import BakeSettings
from shvis.lighting.environment import Environment
from shvis.lighting.report import load_environment
from shvis.lighting.tonemap import OPERATORS
from shvis.render.gl import gl_limits
from shvis.render.gpu_budget import check_gpu_fit
from shvis.render.offscreen import offscreen_plotter
from shvis.render.scene import DEFAULT_LMAX, baked_mesh
from shvis.shading.display import DisplayState
from shvis.web import controls

#: The address served unless told otherwise: this machine only.
LOCALHOST = "127.0.0.1"
#: Still-image JPEG quality of the remote view (0-100).
IMAGE_QUALITY = 100


@dataclass
class WebScene:
    """The server's scene: the model, the plotter it is drawn in and the view drawing it."""

    model: SceneModel
    plotter: pv.Plotter
    view: SceneView

    def close(self) -> None:
        """Stop drawing and release the render window."""
        self.view.disconnect()
        self.plotter.close()


def build_scene(
    mesh: str,
    env: str = "sky",
    lmax: int | None = None,
    exposure: float | None = None,
    size: tuple[int, int] = (800, 600),
    progress=None,
    orient: str = "auto",
    up: str = "y",
) -> WebScene:
    """The scene of ``shvis serve``: ``mesh`` (a file, baked ``.vtp`` or ``"demo"``) under ``env``.

    The mesh is baked as ``shvis render`` bakes it (the same cache); ``lmax``: the bands
    shown (default: what a baked ``.vtp`` holds, :data:`DEFAULT_LMAX` for a mesh baked
    here); ``exposure`` in stops, or None to meter it from the environment as the
    workbench does. ``size``: the view in pixels (width, height).
    """
    environment = load_environment(env)  # a bad map fails before any bake
    plotter = offscreen_plotter(size)
    try:
        limits = gl_limits(plotter)
        wanted = DEFAULT_LMAX if lmax is None else lmax
        baked = baked_mesh(
            mesh,
            BakeSettings(lmax=wanted),
            progress=progress,
            check=lambda n_points: check_gpu_fit(wanted, n_points, limits, "auto"),
            orient=orient,
            up=up,
        )
        return _scene(plotter, baked, environment, lmax, exposure, str(mesh))
    except Exception:
        plotter.close()
        raise


def scene_of(
    baked: pv.PolyData,
    environment: Environment,
    lmax: int | None = None,
    exposure: float | None = None,
    size: tuple[int, int] = (800, 600),
    name: str = "mesh",
) -> WebScene:
    """The scene of :func:`build_scene` for a mesh baked already (``name``: its label)."""
    plotter = offscreen_plotter(size)
    try:
        return _scene(plotter, baked, environment, lmax, exposure, name)
    except Exception:
        plotter.close()
        raise


def _scene(
    plotter: pv.Plotter,
    baked: pv.PolyData,
    environment: Environment,
    lmax: int | None,
    exposure: float | None,
    name: str,
) -> WebScene:
    """The model and view of ``baked`` in ``plotter``; an lmax above the bake's is refused."""
    held = BakedMesh.from_polydata(baked).lmax
    if lmax is not None and lmax > held:
        raise ValueError(f"{name}: the bake holds lmax {held}, not {lmax}")
    shown = held if lmax is None else lmax
    check_gpu_fit(shown, baked.n_points, gl_limits(plotter), "auto")
    model = SceneModel(display=DisplayState(lmax=shown))
    model.set_environment(environment)
    if exposure is not None:
        model.set_display(exposure=exposure)
    model.add_mesh(MeshEntry(name=name, baked=baked, source=name))
    model.set_lmax(shown)
    view = SceneView(model, plotter)
    _add_trackball(plotter)
    return WebScene(model, plotter, view)


def _add_trackball(plotter: pv.Plotter) -> None:
    """An interactor on the offscreen window, so the page's mouse drags orbit the camera."""
    interactor = vtkGenericRenderWindowInteractor()
    interactor.SetRenderWindow(plotter.render_window)
    interactor.SetInteractorStyle(vtkInteractorStyleTrackballCamera())
    interactor.EnableRenderOff()  # the remote view renders when it sends a picture


class WebApp:
    """The trame server of one :class:`WebScene`: the page, its controls and the view."""

    def __init__(self, scene: WebScene, name: str = "shvis") -> None:
        from trame.app import get_server

        self.scene = scene
        self.server = get_server(name, client_type="vue3")
        self.state = self.server.state
        self.state.update(controls.values(scene.model))
        self.state.update(
            status=controls.summary(scene.model),
            message="",
            modes=controls.display_modes(scene.model),
            max_lmax=scene.model.max_lmax,
        )
        for key in controls.KEYS:
            self.state.change(key)(self._handler(key))
        self.remote_view = self._layout()

    def _handler(self, key: str) -> Callable[..., None]:
        """The state-change callback of control ``key``: model first, then the page."""

        def changed(**state) -> None:
            value = state[key]
            if _same(controls.values(self.scene.model)[key], value):
                return  # the page now shows what the model holds: nothing to do
            try:
                controls.apply(self.scene.model, key, value)
                self.state.message = ""
            except ValueError as exc:
                self.state.message = str(exc)
            self.refresh()

        return changed

    def refresh(self) -> None:
        """Set the controls and status from the model and send every client a new picture."""
        model = self.scene.model
        self.state.update(controls.values(model))
        self.state.status = controls.summary(model)
        self.state.modes = controls.display_modes(model)
        self.remote_view.update()

    def _layout(self):
        """The page: the controls in a side drawer, the view at the plotter's own size."""
        from trame.ui.vuetify3 import SinglePageWithDrawerLayout
        from trame.widgets import html
        from trame.widgets import vtk as vtk_widgets
        from trame.widgets import vuetify3 as v3

        width, height = self.scene.plotter.window_size
        with SinglePageWithDrawerLayout(self.server) as layout:
            layout.title.set_text("shvis")
            with layout.drawer as drawer:
                drawer.width = 320
                with v3.VContainer(classes="pa-4"):
                    v3.VSlider(
                        v_model=("lmax",),
                        label="lmax",
                        min=0,
                        max=("max_lmax",),
                        step=1,
                        thumb_label=True,
                        classes="shvis-lmax",
                    )
                    v3.VSelect(
                        v_model=("mode",), items=("modes",), label="mode", classes="shvis-mode"
                    )
                    _slider(v3, "exposure", "exposure (EV)")
                    v3.VSelect(
                        v_model=("operator",),
                        items=("operators", list(OPERATORS)),
                        label="tone operator",
                        classes="shvis-operator",
                    )
                    _slider(v3, "yaw", "environment yaw (°)")
                    _slider(v3, "pitch", "environment pitch (°)")
                    _slider(v3, "lights", "lights taken out of the map")
            with layout.content:
                with html.Div(style="padding: 8px"):
                    with html.Div(id="shvis-view", style=f"width: {width}px; height: {height}px"):
                        remote = vtk_widgets.VtkRemoteView(
                            self.scene.plotter.render_window,
                            still_quality=IMAGE_QUALITY,
                            interactive_ratio=1,
                        )
                    html.Div("{{ status }}", id="shvis-status", classes="text-body-2 mt-2")
                    html.Div("{{ message }}", id="shvis-message", classes="text-error")
        return remote

    def start(self, host: str, port: int, on_ready: Callable[[str], None]) -> None:
        """Serve until interrupted; ``on_ready`` gets the page's URL once it listens.

        ``port`` 0 takes a free port. The server never stops by itself when the last
        client leaves.
        """
        os.environ["TRAME_ARGS"] = ""  # shvis' own arguments are not trame's to parse

        def ready(**_) -> None:
            on_ready(f"http://{host}:{self.server.port}/")

        self.server.controller.on_server_ready.add(ready)
        self.server.start(
            host=host,
            port=port,
            open_browser=False,
            show_connection_info=False,
            disable_logging=True,
            timeout=0,
        )


def _slider(v3, key: str, label: str) -> None:
    """A slider over :data:`controls.RANGES` ``[key]``, its value shown on the thumb."""
    low, high, step = controls.RANGES[key]
    v3.VSlider(
        v_model=(key,),
        label=label,
        min=low,
        max=high,
        step=step,
        thumb_label=True,
        classes=f"shvis-{key}",
    )


def _same(held, shown) -> bool:
    """Whether the page's value ``shown`` is the model's ``held`` (floats to 0.01)."""
    if isinstance(held, float):
        try:
            return abs(held - float(shown)) < 0.005
        except (TypeError, ValueError):
            return False
    return held == shown
