"""Stopping long work cleanly: SIGINT/SIGTERM and time limits become a request, not an exception.

While ``stop_on_signals(stop)`` is active (main thread only), Ctrl-C and
SIGTERM only set ``stop``; the optimiser checks it at each evaluation, ends
the solver there and keeps what it has. A second signal does the same
(nothing is lost by pressing Ctrl-C twice); the third restores Python's
default behaviour and raises ``KeyboardInterrupt`` for a hard stop.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from typing import Optional

INTERRUPTED = "interrupted"
TIME_LIMIT = "time limit"
# Signals after which a hard stop (KeyboardInterrupt) is raised.
HARD_STOP_AFTER = 3


class StopRequest:
    """Why work should stop (None: it should not), and which signal asked."""

    def __init__(self):
        self.reason: Optional[str] = None
        self.signal: Optional[int] = None
        self.count = 0

    def __bool__(self) -> bool:
        return self.reason is not None

    def request(self, reason: str, signum: Optional[int] = None) -> None:
        if self.reason is None or reason == INTERRUPTED:
            self.reason, self.signal = reason, signum if signum is not None else self.signal

    def exit_code(self) -> int:
        """The shell's convention: 128 + the signal number."""
        return 128 + (self.signal or signal.SIGINT)


class StopSolve(Exception):
    """Raised inside a solver callback to end the solve at once; the caller checks the StopRequest."""


@contextlib.contextmanager
def stop_on_signals(stop: StopRequest):
    """Route SIGINT and SIGTERM into ``stop`` for the duration (a no-op outside the main thread)."""
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum, _frame):
        stop.count += 1
        stop.request(INTERRUPTED, signum)
        if stop.count >= HARD_STOP_AFTER:
            raise KeyboardInterrupt
        if stop.count == 1:
            print(f"\n{signal.Signals(signum).name}: stopping at the next evaluation and saving the best gait so far",
                  file=sys.stderr, flush=True)

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
