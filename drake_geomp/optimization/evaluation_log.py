"""What the rounds of one run share: the evaluation count, the history, progress lines and the best point so far.

The best point is the one a stopped run saves: a feasible point beats an
infeasible one, the higher efficiency (or the lower cost, for a fixed step)
wins among feasible ones, the smaller breach of the constraints among the
others (``EvaluationLog.record``).
"""

from __future__ import annotations

import dataclasses as dc
import time
from typing import Callable, List, Optional

import numpy as np

from .gait_objectives import Evaluation


@dc.dataclass
class EvaluationLog:
    """Counts, history, progress and the best feasible point over all rounds."""

    say: Callable[[str], None]
    progress_every: float
    objective_name: str
    start: float = dc.field(default_factory=time.perf_counter)
    evaluations: int = 0
    best_efficiency: float = -np.inf
    best_feasible: bool = False
    best_coefficients: Optional[np.ndarray] = None
    history: List[dict] = dc.field(default_factory=list)
    _last_print: float = 0.0
    _best_key: tuple = (False, -np.inf, -np.inf)

    # Trial gaits without an efficiency (degenerate, singular), and the last reason.
    unusable: int = 0
    last_unusable: str = ""
    # What the solvers' native code printed (saved as the run's solver log).
    solver_output: List[str] = dc.field(default_factory=list)
    # A fixed-step run: the best point is the cheapest, and progress shows the cost.
    minimise_cost: bool = False
    # The frame the running round measures its displacement in (its progress lines name it).
    frame: str = "optimal coordinates"
    # Called with each evaluation as it is counted (a live view of the run): its number, round,
    # efficiency, whether it is feasible and how far it breaks the constraints (hard + soft).
    listener: Optional[Callable[[dict], None]] = None

    def score(self, evaluation: Evaluation) -> float:
        """What the run maximises: the efficiency, or minus the cost for a fixed step."""
        return -evaluation.cost if self.minimise_cost else evaluation.efficiency

    def record_unusable(self, round_number: int, reason: str) -> None:
        self.unusable += 1
        self.last_unusable = reason
        self.history.append({"evaluation": self.evaluations, "round": round_number, "efficiency": float("nan"),
                             "feasible": False, "elapsed_s": self.elapsed(), "unusable": reason[:200]})
        if self.listener is not None:
            self.listener({**self.history[-1], "violation": float("nan")})

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def record(self, round_number: int, evaluation: Evaluation, c: np.ndarray, feasible: bool,
               violation=0.0) -> None:
        """Count an evaluation; keep it as the best if it is.

        Feasible points beat infeasible ones, and among those the higher
        efficiency wins; among infeasible ones the smaller ``violation`` wins:
        (hard, soft), the relative excess of the constraints that make a gait
        physically meaningless (the joint limits, the singular shapes) first,
        then of the others. A stopped run so never keeps a gait whose
        efficiency comes from breaking them (a kinematic snake skimming its
        singular shapes reads efficiencies of thousands).
        """
        self.evaluations += 1
        eff = self.score(evaluation)
        hard, soft = violation if isinstance(violation, tuple) else (0.0, violation)
        key = (feasible, -hard, eff if feasible else -soft)
        if self.best_coefficients is None or key > self._best_key:
            self.best_efficiency, self.best_feasible, self.best_coefficients = eff, feasible, c.copy()
            self._best_key = key
        now = self.elapsed()
        self.history.append({"evaluation": self.evaluations, "round": round_number,
                             "efficiency": float(evaluation.efficiency), "cost": float(evaluation.cost),
                             "feasible": bool(feasible), "elapsed_s": now})
        if self.listener is not None:
            self.listener({**self.history[-1], "violation": float(hard + soft)})
        if self.progress_every and now - self._last_print >= self.progress_every:
            self._last_print = now
            best = self.best_efficiency if self.best_feasible else float("nan")
            what = f"cost {-eff:.6f}  least feasible {-best:.6f}" if self.minimise_cost else (
                f"efficiency ({self.objective_name}, {self.frame}) {eff:.6f}  best feasible {best:.6f}")
            self.say(f"  round {round_number} evaluation {self.evaluations:4d}: {what}  elapsed {now:6.1f} s")
