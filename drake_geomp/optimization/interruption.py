"""Stopping long work cleanly: SIGINT/SIGTERM and time limits become a request, not an exception.

While ``stop_on_signals(stop)`` is active (main thread only), Ctrl-C and
SIGTERM only set ``stop``; the optimiser checks it at each evaluation, ends
the solver there and keeps what it has. A second signal does the same
(nothing is lost by pressing Ctrl-C twice); the third restores Python's
default behaviour and raises ``KeyboardInterrupt`` for a hard stop.

Work made of many runs (a study) routes the signals once, around all of
it, with ``raise_when_idle=True``: a signal during an optimisation ends
that optimisation with its best gait (the optimiser listens); the next
``optimize_gait`` of the same work, and a signal while no optimiser
listens (a simulation, a table being written), raise ``KeyboardInterrupt``,
so the work stops there and keeps what it has computed.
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
    """Why work should stop (None: it should not), and which signal asked.

    ``parent``: the request of the work this run is part of; its signal
    stops this run too, its own time limit (if any) does not.
    """

    def __init__(self, parent: Optional["StopRequest"] = None):
        self._reason: Optional[str] = None
        self._signal: Optional[int] = None
        self.parent = parent
        self.count = 0
        self.listening = 0  # optimisations checking this request now

    @property
    def reason(self) -> Optional[str]:
        if self.parent is not None and self.parent.reason == INTERRUPTED:
            return INTERRUPTED
        return self._reason

    @property
    def signal(self) -> Optional[int]:
        if self.parent is not None and self.parent.reason == INTERRUPTED:
            return self.parent.signal
        return self._signal

    def __bool__(self) -> bool:
        return self.reason is not None

    @contextlib.contextmanager
    def listen(self):
        """An optimisation checks this request at each evaluation for the duration."""
        chain = []
        request = self
        while request is not None:
            chain.append(request)
            request = request.parent
        for request in chain:
            request.listening += 1
        try:
            yield self
        finally:
            for request in chain:
                request.listening -= 1

    def request(self, reason: str, signum: Optional[int] = None) -> None:
        if self._reason is None or reason == INTERRUPTED:
            self._reason, self._signal = reason, signum if signum is not None else self._signal

    def exit_code(self) -> int:
        """The shell's convention: 128 + the signal number."""
        return 128 + (self.signal or signal.SIGINT)


class StopSolve(Exception):
    """Raised inside a solver callback to end the solve at once; the caller checks the StopRequest."""


# The requests of the stop_on_signals contexts now active, innermost last.
_ACTIVE: list = []


def active_stop() -> Optional[StopRequest]:
    """The request the signals are routed into now (the innermost ``stop_on_signals``), or None."""
    return _ACTIVE[-1] if _ACTIVE else None


@contextlib.contextmanager
def stop_on_signals(stop: StopRequest, raise_when_idle: bool = False):
    """Route SIGINT and SIGTERM into ``stop`` for the duration (a no-op outside the main thread).

    ``raise_when_idle``: a signal while no optimisation listens raises KeyboardInterrupt.
    """
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum, _frame):
        stop.count += 1
        stop.request(INTERRUPTED, signum)
        if stop.count >= HARD_STOP_AFTER or (raise_when_idle and not stop.listening):
            raise KeyboardInterrupt
        if stop.count == 1:
            print(f"\n{signal.Signals(signum).name}: stopping at the next evaluation and saving the best gait so far",
                  file=sys.stderr, flush=True)

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    _ACTIVE.append(stop)
    try:
        yield stop
    finally:
        _ACTIVE.remove(stop)
        for s, h in previous.items():
            signal.signal(s, h)
