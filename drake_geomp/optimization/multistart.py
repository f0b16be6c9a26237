"""Several starts of one gait optimisation, and how far their optima agree.

A gait optimisation is local: the seed decides which optimum it reaches.
``optimize_from_starts`` runs ``optimize_gait`` from each seed in turn (one
time limit and one stop request for all of them), keeps the best result
(solved before not, then the higher exact efficiency in its own
coordinates), and records every start's outcome and efficiency, how many
reached the best within ``AGREEMENT`` and the spread of the solved optima,
so a user sees whether the optimum is the seed's or the problem's.
"""

from __future__ import annotations

import dataclasses as dc
import time
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from ..errors import GaitError, SingularConnectionError
from .gait_optimization import GaitOptimizationOptions, GaitOptimizationResult, optimize_gait
from .interruption import StopRequest, active_stop, stop_on_signals

# Starts whose solved efficiencies are within this fraction of the best agree.
AGREEMENT = 1e-3


@dc.dataclass
class StartRecord:
    label: str
    outcome: str
    efficiency: float
    evaluations: int
    wall_time_s: float

    def to_dict(self) -> dict:
        return dc.asdict(self)


def starts_summary(records: Sequence[StartRecord], best: float) -> dict:
    """count, agreed (solved within AGREEMENT of the best), spread of the solved optima, and each start."""
    solved = [r.efficiency for r in records if r.outcome == "solved" and np.isfinite(r.efficiency)]
    agreed = sum(1 for e in solved if abs(e - best) <= AGREEMENT * max(abs(best), 1e-12))
    return {"count": len(records), "solved": len(solved), "agreed": agreed,
            "spread": float(max(solved) - min(solved)) if solved else None,
            "starts": [r.to_dict() for r in records]}


def optimize_from_starts(system, seeds: Sequence[Tuple[str, object]], direction: Optional[str],
                         options: GaitOptimizationOptions, progress: Optional[Callable[[str], None]] = print,
                         stop: Optional[StopRequest] = None) -> Tuple[GaitOptimizationResult, dict]:
    """The best of ``optimize_gait`` from each (label, gait) seed, and the starts' summary.

    The time limit is the whole run's: each start gets what the earlier ones
    left. A start that stops (signal, time limit) ends the run there, with
    the best result so far.
    """
    if stop is None:  # the signals of the work it belongs to, or its own
        work = active_stop()
        stop = StopRequest(parent=work)
        if work is None:
            with stop_on_signals(stop):
                return optimize_from_starts(system, seeds, direction, options, progress, stop)
    say = progress or (lambda _m: None)
    t0 = time.perf_counter()
    records: List[StartRecord] = []
    best: Optional[GaitOptimizationResult] = None
    for i, (label, gait) in enumerate(seeds):
        run_options = options
        if options.solver.time_limit > 0:
            left = options.solver.time_limit - (time.perf_counter() - t0)
            if i > 0 and left <= 0:
                break
            run_options = options.with_(solver={"time_limit": max(left, 1e-3)})
        if len(seeds) > 1:
            say(f"start {i + 1} of {len(seeds)}: {label}")
        try:
            result = optimize_gait(system, gait, direction, run_options, progress=progress, stop=stop)
        except (GaitError, SingularConnectionError) as e:
            if len(seeds) == 1:
                raise
            say(f"start {i + 1} could not be used: {e}")
            continue
        if result.gait is None:  # stopped before its first evaluation
            best = best or result
            break
        records.append(StartRecord(label, result.outcome, float(result.efficiency_exact), result.evaluations,
                                   result.wall_time_s))
        if best is None or best.gait is None or _rank(result) > _rank(best):
            best = result
        if stop:
            break
    if best is None:
        raise GaitError(f"{system.name}: none of the {len(seeds)} starting gaits could be used")
    best.wall_time_s = time.perf_counter() - t0
    best.evaluations = sum(r.evaluations for r in records) or best.evaluations
    summary = starts_summary(records, float(best.efficiency_exact)) if best.gait is not None else {}
    if len(records) > 1:
        say(f"{summary['agreed']} of {summary['count']} starts reached the best optimum within {AGREEMENT:g} "
            f"(solved: {summary['solved']}; spread {summary['spread'] if summary['spread'] is not None else float('nan'):.3g})")
    return best, summary


def _rank(result: GaitOptimizationResult) -> tuple:
    eff = result.efficiency_exact if np.isfinite(result.efficiency_exact) else -np.inf
    return (result.success, not result.violations, eff)
