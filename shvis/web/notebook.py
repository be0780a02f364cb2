"""``shvis.show``: the SH-lit scene as a picture in a Jupyter notebook.

The picture is rendered on the kernel's side by the real SH shaders, in an offscreen EGL
plotter built by :func:`shvis.render.scene.build_scene` -- the engine of ``shvis render``,
so the same baked mesh, environment, size, view and display fields give the same pixels.
The result is a still image, not an interactive widget: :class:`NotebookView` carries the
PNG and answers IPython's ``_repr_png_`` / ``_repr_mimebundle_``, so a notebook shows it
(and keeps it in the saved file) without a running server; for a view to orbit and drive,
run ``shvis serve`` (:mod:`shvis.web.app`).
"""

from __future__ import annotations

import io
from dataclasses import dataclass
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
    **display,
) -> NotebookView:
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

    A still picture rendered now, offscreen (Mesa EGL where there is no GPU), not an
    interactive widget. Bad input -- a mesh without a bake, an lmax above the bake's, an
    unknown mode or view -- raises ``ValueError`` before anything is drawn.
    """
    baked = _baked(mesh, lmax)
    environment = env if isinstance(env, Environment) else load_environment(env)
    held = BakedMesh.from_polydata(baked).lmax
    if lmax is not None and lmax > held:
        raise ValueError(f"the bake holds lmax {held}, not {lmax}")
    display = {"mode": "sh_ao", "exposure": 0.0, **display}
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
    buffer = io.BytesIO()
    Image.fromarray(np.asarray(pixels)[..., :3]).save(buffer, format="PNG")
    caption = (
        f"{baked.n_points} vertices · lmax {scene.mesh.lmax} · {shown.mode} · "
        f"{shown.exposure:+.2f} EV · {view} · {size[0]}x{size[1]}"
    )
    return NotebookView(buffer.getvalue(), caption)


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
