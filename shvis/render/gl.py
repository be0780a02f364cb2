"""What the OpenGL context can hold, and renders that fail loudly.

:func:`gl_limits` reads the limits that bound the SH paths (uniform components, texture
size, vertex attributes) from the plotter's context; :func:`render_checked` renders and
raises :class:`ShaderError` with VTK's own log line when a shader does not compile or
link -- VTK only logs that and draws nothing, so a screenshot would come out blank.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import pyvista as pv

# OpenGL enums (glGetIntegerv)
_GL_MAX_VERTEX_UNIFORM_COMPONENTS = 0x8B4A
_GL_MAX_TEXTURE_SIZE = 0x0D33
_GL_MAX_VERTEX_ATTRIBS = 0x8869


_COMPILER_LINE = re.compile(r"^\s*\d+:\d+\(\d+\): error")


class ShaderError(RuntimeError):
    """A shader failed to compile or link; the message carries VTK's log line."""


@dataclass(frozen=True)
class GLLimits:
    """Limits of one OpenGL context (``measured`` False: the GL 3.3 minima were assumed)."""

    vertex_uniform_components: int
    texture_size: int
    vertex_attribs: int
    measured: bool


#: The minima every OpenGL 3.3 context guarantees.
GL33_MINIMA = GLLimits(1024, 1024, 16, measured=False)


def gl_limits(plotter: pv.Plotter) -> GLLimits:
    """The limits of ``plotter``'s context (rendering once if it has none yet)."""
    cached = getattr(plotter, "_shvis_gl_limits", None)
    if cached is not None:
        return cached
    ren_win = plotter.ren_win
    try:
        values = _query(ren_win)
        if min(values) <= 0:  # no context yet: make one
            ren_win.Render()
            values = _query(ren_win)
        limits = GLLimits(*values, measured=True) if min(values) > 0 else GL33_MINIMA
    except (AttributeError, TypeError, RuntimeError):
        limits = GL33_MINIMA
    plotter._shvis_gl_limits = limits
    return limits


def _query(ren_win) -> list[int]:
    state = ren_win.GetState()
    values = []
    for enum in (_GL_MAX_VERTEX_UNIFORM_COMPONENTS, _GL_MAX_TEXTURE_SIZE, _GL_MAX_VERTEX_ATTRIBS):
        out = [0]
        state.vtkglGetIntegerv(enum, out)
        values.append(int(out[0]))
    return values


def _errors(events) -> list[str]:
    """The compiler's own lines (``0:66(2): error: ...``), else every message's first line."""
    texts = [str(getattr(event, "alert", "") or event) for event in events]
    compiler = [
        line.strip() for text in texts for line in text.splitlines() if _COMPILER_LINE.match(line)
    ]
    return compiler or [text.strip().splitlines()[0] for text in texts if text.strip()]


def render_checked(plotter: pv.Plotter) -> None:
    """Render ``plotter`` now; raise :class:`ShaderError` if VTK logged a shader error."""
    with pv.VtkErrorCatcher(raise_errors=False, send_to_logging=False) as catcher:
        plotter.ren_win.Render()
    if catcher.error_events:
        lines = _errors(catcher.error_events)
        raise ShaderError("a shader failed to compile or link: " + " | ".join(lines[:4]))
