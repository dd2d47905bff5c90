"""PyBullet, imported without its banner: the one place the project imports it from.

PyBullet's C module prints "pybullet build time: ..." to standard error when it is first
imported, which would land among every command's own messages (a progress bar, an error
that should be the only line). The import runs with file descriptor 2 pointed at the null
device and C's buffers flushed before it is put back, so the line goes nowhere; a failing
import still raises its Python exception as usual.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from types import ModuleType


def _quiet_import() -> ModuleType:
    sys.stderr.flush()
    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 2)
        import pybullet

        # Flush C's streams before fd 2 is back (without a C library to ask, on Windows,
        # there is nothing to flush).
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None).fflush(None)
        return pybullet
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)


pb = _quiet_import()
