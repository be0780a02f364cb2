"""Offscreen plotters through Mesa EGL, with a clear error when no OpenGL context exists."""

from __future__ import annotations

import os

#: VTK picks its render window class from this variable; EGL needs no X display.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import pyvista as pv  # noqa: E402 - the variable above must be set first

GL_HELP = (
    "shvis renders offscreen through EGL (Mesa llvmpipe works without a GPU). "
    "On Debian/Ubuntu: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri"
)


def offscreen_plotter(size: tuple[int, int] = (800, 600), multisamples: int = 0) -> pv.Plotter:
    """A ``pyvista.Plotter`` rendering offscreen at ``size`` (width, height) pixels.

    Raises ``RuntimeError`` naming the missing piece when no OpenGL context can be made.
    """
    try:
        plotter = pv.Plotter(off_screen=True, window_size=list(size))
        plotter.ren_win.SetMultiSamples(multisamples)
        plotter.ren_win.Render()
    except Exception as exc:  # VTK raises a bare RuntimeError or worse; say what to do
        raise RuntimeError(f"cannot create an OpenGL context: {exc}. {GL_HELP}") from exc
    if not plotter.ren_win.SupportsOpenGL():
        plotter.close()
        raise RuntimeError(f"the render window has no working OpenGL context. {GL_HELP}")
    return plotter
