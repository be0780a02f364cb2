"""What C and C++ libraries print during a call, kept instead of shown.

OpenEXR's bindings write their diagnostics (``EXR_ERR_...`` lines, "Warning: Exception
raised reading pixel data ...") straight to file descriptors 1 and 2, past Python's
``sys.stdout``/``sys.stderr``. :func:`captured_native_output` points both descriptors at
a temporary file for the duration of a ``with`` block and hands the text back, so the
caller can put the one useful line into its own error message and print nothing else.

The redirection is process-wide: keep the block to the library call itself.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import tempfile
from collections.abc import Iterator

_LIBC = ctypes.CDLL(None)


@contextlib.contextmanager
def captured_native_output() -> Iterator[list[str]]:
    """Yield a list that holds, after the block, the lines printed to fds 1 and 2 in it."""
    lines: list[str] = []
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile(mode="w+b") as sink:
        try:
            os.dup2(sink.fileno(), 1)
            os.dup2(sink.fileno(), 2)
            yield lines
        finally:
            _LIBC.fflush(None)  # C stdio buffers belong to the block
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            sink.seek(0)
            text = sink.read().decode("utf-8", errors="replace")
            lines.extend(line.strip() for line in text.splitlines() if line.strip())
