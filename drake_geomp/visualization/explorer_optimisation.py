"""The explorer's ``Optimise`` button: the gait optimiser in a background thread, its evaluations as they
come (for the live convergence plot), its result, and ``Stop``, which keeps the best gait so far."""

from __future__ import annotations

import threading
from typing import Optional

from ..geometry.gait import Gait
from ..optimization.interruption import INTERRUPTED, StopRequest


class Optimisation:
    """optimize_gait in a background thread on its own copy of the system; ``stop()`` keeps the best gait."""

    def __init__(self, system_source, gait: Gait, options):
        from ..mechanics.systems import load_system
        from ..optimization.gait_optimization import optimize_gait

        self.stop_request = StopRequest()
        self.message = "starting"
        self.result = None
        self.error = ""
        self.evaluations = []  # one dict per evaluation: evaluation, round, efficiency, feasible, violation
        self._lock = threading.Lock()

        def work():
            try:
                system = load_system(system_source)
                self.result = optimize_gait(system, gait, options=options, progress=self._progress,
                                            stop=self.stop_request, on_evaluation=self._evaluated)
            except Exception as e:  # shown on the page; the session goes on
                self.error = f"{type(e).__name__}: {' '.join(str(e).split())}"

        self._thread = threading.Thread(target=work, name="gait-optimisation", daemon=True)
        self._thread.start()

    def _progress(self, message: str) -> None:
        self.message = " ".join(message.split())

    def _evaluated(self, record: dict) -> None:
        with self._lock:
            self.evaluations.append(record)

    def evaluations_since(self, start: int) -> list:
        """The evaluations counted from index ``start`` on."""
        with self._lock:
            return list(self.evaluations[start:])

    def stop(self) -> None:
        self.stop_request.request(INTERRUPTED)

    @property
    def done(self) -> bool:
        return not self._thread.is_alive()

    def join(self, timeout: Optional[float] = None) -> None:
        self._thread.join(timeout)
