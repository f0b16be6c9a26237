"""The solvers' own prints (SNOPT's and IPOPT's native output) kept off the user's terminal.

SNOPT writes some messages (``XXX Singular basis after 40 factorization
attempts``) straight to the process's standard output from its native
code, whatever its print options say. ``native_output_to(lines)`` points
file descriptors 1 and 2 at a temporary file for the duration of a solve
while Python's own ``sys.stdout`` and ``sys.stderr`` keep writing to the
terminal (progress lines stay visible), then appends what the native code
wrote to ``lines``: the run saves them as its solver log. Drake's own log
messages about the solve (``IPOPT terminated after exceeding the maximum
iteration limit``), which reach Python's ``drake`` logger, go there too.
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import sys
import tempfile
from typing import List


def _fileno(stream):
    try:
        return stream.fileno()
    except (AttributeError, OSError, ValueError, io.UnsupportedOperation):
        return None


class _Lines(logging.Handler):
    def __init__(self, lines: List[str]):
        super().__init__()
        self.lines = lines

    def emit(self, record):
        self.lines.append(f"{record.levelname}: {record.getMessage()}")


@contextlib.contextmanager
def drake_log_to(lines: List[str]):
    """Drake's log messages (the ``drake`` logger) into ``lines`` instead of its terminal handler."""
    logger = logging.getLogger("drake")
    handlers, propagate = logger.handlers[:], logger.propagate
    logger.handlers, logger.propagate = [_Lines(lines)], False
    try:
        yield
    finally:
        logger.handlers, logger.propagate = handlers, propagate


@contextlib.contextmanager
def native_output_to(lines: List[str]):
    """Capture what native code writes to fds 1 and 2, and Drake's log, into ``lines``; Python's prints still reach the terminal."""
    with drake_log_to(lines), _native_fds_to(lines):
        yield


@contextlib.contextmanager
def _native_fds_to(lines: List[str]):
    out_fd, err_fd = _fileno(sys.stdout), _fileno(sys.stderr)
    if out_fd != 1 or err_fd != 2:  # already redirected (tests, notebooks): nothing to protect
        yield
        return
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    saved = os.dup(1), os.dup(2)
    py_streams = sys.stdout, sys.stderr
    sink = tempfile.TemporaryFile()
    try:
        # Python keeps the terminal through fresh descriptors of it.
        sys.stdout = os.fdopen(os.dup(saved[0]), "w", buffering=1, encoding=py_streams[0].encoding,
                               errors="backslashreplace")
        sys.stderr = os.fdopen(os.dup(saved[1]), "w", buffering=1, encoding=py_streams[1].encoding,
                               errors="backslashreplace")
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        yield
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(OSError, ValueError):
                stream.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(OSError, ValueError):
                stream.close()
        sys.stdout, sys.stderr = py_streams
        for fd in saved:
            os.close(fd)
        sink.seek(0)
        text = sink.read().decode("utf-8", errors="replace")
        sink.close()
        lines.extend(line for line in text.splitlines() if line.strip())
