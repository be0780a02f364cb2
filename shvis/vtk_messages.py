"""VTK's error and warning messages, kept for shvis' own error instead of printed.

VTK objects report trouble through ``vtkErrorMacro``/``vtkWarningMacro``, which end in
the process-wide ``vtkLogger`` (stderr) and ``vtkOutputWindow`` (PyVista's sends them to
Python logging). :func:`captured_vtk_messages` silences the logger's stderr and puts a
``vtkStringOutputWindow`` in the window's place for a ``with`` block -- readers' internal
helpers (the XML parser, say) included -- and hands back the messages;
:func:`useful_lines` drops the pipeline's "Algorithm ... returned failure" echo and
strips VTK's ``ERROR: In file.cxx, line N`` / ``vtkClass (0x...):`` prefixes. The swap
is process-wide: keep the block to the VTK call itself.
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Iterator

from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow

_PREFIX = re.compile(
    r"^(ERROR|Warning|Generic Warning): In .*?, line \d+\s*\n(\S+ \(0x[0-9a-fA-F]+\):\s*)?"
)
_START = re.compile(r"(?m)^(?=(?:ERROR|Warning|Generic Warning): In )")
_PIPELINE_ECHO = "returned failure for request"
#: vtkOBJReader puts the line number after a "." ("... 3 vertices.6963", "... at L.40")
_OBJ_AT_LINE = re.compile(r" at L\.(\d+)$")
_TRAILING_LINE = re.compile(r"\.(\d+)$")


@contextlib.contextmanager
def captured_vtk_messages() -> Iterator[list[str]]:
    """Yield a list that holds, after the block, the raw VTK messages issued in it."""
    messages: list[str] = []
    previous = vtkOutputWindow.GetInstance()
    previous.Register(None)  # keep it alive while it is not the instance
    window = vtkStringOutputWindow()
    vtkOutputWindow.SetInstance(window)
    verbosity = vtkLogger.GetCurrentVerbosityCutoff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)  # errors are logged, then shown
    try:
        yield messages
    finally:
        vtkLogger.SetStderrVerbosity(verbosity)
        vtkOutputWindow.SetInstance(previous)
        previous.UnRegister(None)
        text = window.GetOutput()
        messages.extend(part for part in _START.split(text) if part.strip())


def clean_message(text: str) -> str:
    """One VTK message without its source-file and object prefixes, on one line."""
    text = _PREFIX.sub("", text.strip())
    text = " ".join(text.split())
    text = _OBJ_AT_LINE.sub(r" at line \1", text)
    return _TRAILING_LINE.sub(r" (line \1)", text)


def useful_lines(messages: list[str]) -> list[str]:
    """The cleaned messages, less the executive's echo of a failure already reported."""
    return [clean_message(m) for m in messages if _PIPELINE_ECHO not in m]
