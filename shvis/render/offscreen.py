"""Offscreen plotters through Mesa EGL, with a clear error when no OpenGL context exists."""

from __future__ import annotations

import functools
import os
import subprocess
import sys

import pyvista as pv

#: VTK picks its render window class from this variable when a window is made; EGL needs
#: no X display. Set by :func:`offscreen_plotter` only, never on import.
WINDOW_VARIABLE = "VTK_DEFAULT_OPENGL_WINDOW"

GL_HELP = (
    "shvis renders offscreen through EGL (Mesa llvmpipe works without a GPU). "
    "On Debian/Ubuntu: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri"
)


_PROBE = (
    "import os; os.environ.setdefault('VTK_DEFAULT_OPENGL_WINDOW', 'vtkEGLRenderWindow'); "
    "import pyvista as pv; p = pv.Plotter(off_screen=True, window_size=[8, 8]); "
    "p.ren_win.Render(); print('OPENGL', int(p.ren_win.SupportsOpenGL()))"
)


@functools.lru_cache(maxsize=1)
def ensure_opengl() -> None:
    """Check once per process, in a child process, that VTK can open an OpenGL context.

    Without one VTK crashes the process (segfault) instead of raising; the probe turns
    that into a ``RuntimeError`` naming what is missing and how to install it.
    """
    try:
        res = subprocess.run(
            [sys.executable, "-c", _PROBE],
            capture_output=True,
            text=True,
            timeout=120,
            env=os.environ.copy(),
        )
    except subprocess.TimeoutExpired as exc:
        raise RuntimeError(f"probing OpenGL timed out. {GL_HELP}") from exc
    if res.returncode != 0 or "OPENGL 1" not in res.stdout:
        why = (
            "VTK crashed creating a render window"
            if res.returncode < 0
            else ("no OpenGL context could be created")
        )
        raise RuntimeError(f"no working OpenGL: {why} (EGL/Mesa missing or broken). {GL_HELP}")


def offscreen_plotter(size: tuple[int, int] = (800, 600), multisamples: int = 0) -> pv.Plotter:
    """A ``pyvista.Plotter`` rendering offscreen at ``size`` (width, height) pixels.

    Raises ``RuntimeError`` naming the missing piece when no OpenGL context can be made.
    """
    ensure_opengl()
    os.environ.setdefault(WINDOW_VARIABLE, "vtkEGLRenderWindow")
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
