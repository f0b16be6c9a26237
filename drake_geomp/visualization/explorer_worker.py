"""The explorer's measurements off the page's thread: one worker thread with its own copy of the system
(a system's Drake Contexts are never shared between threads), its results handed back to the page.

A request names the gait's generation; each stage starts only while that generation is still the
explorer's (a slider dragged on drops the stages of the gaits it passed). The stages, each handed
back as soon as it is done:

1. the readout in the original body frame (and the original-frame fields if the view changed);
2. the gait's optimal coordinates, the readout in them, the constraint checks (and the fields in them);
3. the executable checks (self-collision, torques, speeds), the slowest.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses as dc
import threading
from typing import Callable, Optional

from ..errors import UserError
from .explorer_fields import field_grid
from .explorer_readouts import OPTIMAL, ORIGINAL, constraint_checks, executable_check, frame_readout


@dc.dataclass
class Request:
    generation: int
    gait: object
    view: Optional[tuple] = None  # (plane, lo, hi) when the fields must be (re)computed
    frames: tuple = (ORIGINAL, OPTIMAL)  # the frames whose fields the view needs


class Worker:
    """Runs requests one at a time; ``post(stage, generation, value)`` gets each stage's result."""

    def __init__(self, system_source: str, current: Callable[[], int], post: Callable[[str, int, object], None]):
        self._source, self._current, self._post = system_source, current, post
        self._executor = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="explorer-worker")
        self._system = None
        self._lock = threading.Lock()
        self._pending: Optional[Request] = None

    def system(self):
        if self._system is None:
            from ..mechanics.systems import load_system

            self._system = load_system(self._source)
        return self._system

    def submit(self, request: Request) -> None:
        """Queue ``request``; one not yet started is replaced (only the newest gait matters)."""
        with self._lock:
            queued = self._pending is not None
            if queued and self._pending.view is not None and request.view is None:
                request = dc.replace(request, view=self._pending.view)
            self._pending = request
        if not queued:
            self._executor.submit(self._run)

    def _run(self) -> None:
        with self._lock:
            request, self._pending = self._pending, None
        if request is None:
            return
        try:
            self._stages(request)
        except Exception as e:  # shown on the page; the session goes on
            self._post("error", request.generation, f"{type(e).__name__}: {' '.join(str(e).split())}")

    def _stale(self, request: Request) -> bool:
        return request.generation != self._current() or self._pending is not None

    def _stages(self, request: Request) -> None:
        system, gait, g = self.system(), request.gait, request.generation
        try:
            original = frame_readout(system, gait)
        except UserError as e:
            self._post("error", g, " ".join(str(e).split()))
            return
        self._post(ORIGINAL, g, original)
        if request.view is not None and ORIGINAL in request.frames:
            plane, lo, hi = request.view
            self._post("fields original", g, (plane, field_grid(system, plane, lo, hi)))
        if self._stale(request):
            return
        from ..geometry.coordinate_optimization import optimize_coordinates

        coords = optimize_coordinates(system, gait)
        self._post(OPTIMAL, g, (coords, frame_readout(system, gait, coords)))
        self._post("checks", g, constraint_checks(system, gait, coords))
        if request.view is not None and OPTIMAL in request.frames and not self._stale(request):
            plane, lo, hi = request.view
            self._post("fields optimal", g, (plane, field_grid(system, plane, lo, hi, coords)))
        if self._stale(request):
            return
        self._post("executable", g, executable_check(system, gait))

    def close(self) -> None:
        self._executor.shutdown(wait=False, cancel_futures=True)
