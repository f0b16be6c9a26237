"""A rotation plan: gait cycles about the body axes, their transitions, and the orientation they predict over time.

The plan of a free-floating robot is a shape schedule (``shape_paths``:
cycles of scaled gaits and the transitions between them, each with the
smoothstep timing) and a time ``until`` it is for (its own end, or a given
T past it, the last shape held). Its prediction is the body frame's
orientation over real time with the momentum's drift
(``drift_prediction``), from ``start_rotation`` (the identity: the frame
the plan starts in, in which the goal and the momentum are given). Its
cost is the length of its shape path in the cost metric.
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
from typing import List, Optional

import numpy as np

from ..files.atomic_files import write_text_atomic
from ..geometry.gait import Gait
from ..geometry.lie_groups import SO3
from .drift_prediction import DriftPath, DriftPredictor
from .shape_paths import Piece, ShapeSchedule


def rotation_error(R, goal) -> float:
    """The angle [rad] of the rotation between R and the goal."""
    return float(np.linalg.norm(SO3.log(np.asarray(goal, float).T @ np.asarray(R, float))))


@dc.dataclass
class RotationPlan:
    system_name: str
    goal: np.ndarray  # (3, 3) in the frame the plan starts in
    pieces: List[Piece]
    start_shape: np.ndarray
    until: float  # [s] the time the goal is for, from the plan's start (>= the pieces' duration)
    period: float  # [s] of every gait cycle
    momentum: Optional[np.ndarray] = None  # (3,) pi about the centre of mass in the start frame
    start_rotation: np.ndarray = dc.field(default_factory=lambda: np.eye(3))
    structure: list = dc.field(default_factory=list)  # (primitive, factor, cycles) per segment
    notes: List[str] = dc.field(default_factory=list)
    limits: Optional[dict] = None  # the motors' and joints' limits along the schedule (``plan_limits``)
    timed: bool = False  # the goal is for a given time (``until``), not for the cycles' end
    drift: Optional[DriftPath] = None
    cost: float = float("nan")

    def predict(self, predictor: DriftPredictor) -> "RotationPlan":
        self.drift = predictor.path(self.pieces, self.start_rotation, self.until)
        self.cost = predictor.cost(self.pieces)
        return self

    @property
    def schedule(self) -> ShapeSchedule:
        return ShapeSchedule(self.pieces)

    def schedule_from(self, t0: float) -> ShapeSchedule:
        return ShapeSchedule(self.pieces, t0)

    @property
    def cycles_duration(self) -> float:
        return float(sum(p.duration for p in self.pieces))

    @property
    def duration(self) -> float:
        return float(self.until)

    @property
    def hold(self) -> float:
        """Seconds the last shape is held after the cycles, until the plan's time."""
        return max(0.0, self.until - self.cycles_duration)

    @property
    def cycles(self) -> int:
        return int(sum(p.repeats for p in self.pieces if p.kind == "cycle"))

    @property
    def final_rotation(self) -> np.ndarray:
        return self.drift.final

    @property
    def predicted_error(self) -> float:
        return rotation_error(self.final_rotation, self.goal)

    @property
    def predicted_path(self):
        """(times (k,) [s], rotations (k, 3, 3)): the body frame's orientation over the plan's time."""
        return self.drift.times, self.drift.rotations

    def to_dict(self) -> dict:
        pieces = []
        for p in self.pieces:
            entry = {"kind": p.kind, "label": p.label, "period_s": p.period, "repeats": p.repeats}
            if isinstance(p.path, Gait):
                entry["gait"] = p.path.to_dict()
            else:
                entry["from_shape"] = np.asarray(p.path.start).tolist()
                entry["to_shape"] = np.asarray(p.path.end).tolist()
            pieces.append(entry)
        segments = [{"axis": b.axis, "source": b.source, "factor": f, "cycles": n,
                     "rotation_per_cycle_at_factor_1": b.rotation.tolist()} for b, f, n in self.structure]
        pi = None if self.momentum is None else np.asarray(self.momentum, float).tolist()
        return {"system": self.system_name, "group": "SO3",
                "goal_rotation": SO3.log(self.goal).tolist(),
                "predicted_final_rotation": SO3.log(self.final_rotation).tolist(),
                "predicted_error_rad": self.predicted_error,
                "predicted_error_deg": math.degrees(self.predicted_error),
                "momentum_start_frame": pi, "time_s": self.until, "time_given": self.timed, "cycles_end_s": self.cycles_duration,
                "hold_s": self.hold, "period_s": self.period, "cost": self.cost, "cycles": self.cycles,
                "start_shape": np.asarray(self.start_shape).tolist(), "segments": segments,
                "limits": self.limits, "pieces": pieces, "notes": list(self.notes)}

    def save(self, path) -> None:
        write_text_atomic(path, json.dumps(self.to_dict(), indent=2) + "\n")
