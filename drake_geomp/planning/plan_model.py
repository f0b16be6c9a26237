"""A motion plan: gait cycles and the transitions between them, with its predicted motion and its cost.

The plan's motion is predicted from the local connection alone: each
piece's net displacement is the fixed-step Magnus integral of the
reconstruction equation ``g_dot = g xi, xi = -A(r) r_dot`` along its shape
path (``geometry.displacement``), in the system's body frame as its system
file declares it, and the pieces compose left to right (a piece repeated n
times moves by its cycle's displacement to the n-th power: every cycle
starts at the same shape). Its cost is the length of its shape path in
the system's power metric (the gait cost of the drag and wheeled systems;
for inertial ones the same path length, the plan's time being free).
"""

from __future__ import annotations

import dataclasses as dc
import json
from typing import List, Optional, Sequence

import numpy as np

from ..files.atomic_files import write_text_atomic
from ..geometry.displacement import integrate_samples, path_length, sample_gait
from ..geometry.gait import Gait
from .shape_paths import Piece, ShapeSchedule, Transition, warp

# Magnus steps per piece for the plan's prediction (fixed-step order 6: the
# displacement of a cycle to about 1e-10 of its size).
PLAN_STEPS = 128


@dc.dataclass
class PieceMotion:
    """A piece's net displacement (3, 3) over all its repeats, its cost and its poses over time."""

    displacement: np.ndarray
    cost: float
    times: np.ndarray  # (k,) [s] from the piece's start
    poses: np.ndarray  # (k, 3, 3) relative to the piece's start


def piece_motion(system, piece: Piece, steps: int = PLAN_STEPS) -> PieceMotion:
    samples = sample_gait(system, piece.path, steps)
    h, path = integrate_samples(system.group, samples, return_path=True)
    cost = path_length(samples) * piece.repeats
    times, poses, g = [0.0], [np.eye(3)], np.eye(3)
    # The time at which the smoothstep timing reaches each step's end.
    table = np.linspace(0.0, 1.0, 1025)
    cycle_times = piece.period * np.interp(np.linspace(0.0, 1.0, steps + 1)[1:], warp(table), table)
    for k in range(piece.repeats):
        for t, p in zip(cycle_times, path[1:]):
            times.append(k * piece.period + t)
            poses.append(g @ p)
        g = g @ h
    return PieceMotion(np.linalg.matrix_power(h, piece.repeats), float(cost), np.array(times), np.array(poses))


@dc.dataclass
class Plan:
    """Gait cycles (and transitions) from the identity, the shape at the first piece's start.

    ``goal`` (3, 3) is the body frame's pose the plan is for, in the frame
    it starts in; ``start_shape`` the shape the robot is at when it starts.
    """

    system_name: str
    goal: np.ndarray
    pieces: List[Piece]
    start_shape: np.ndarray
    motions: Optional[List[PieceMotion]] = None
    notes: List[str] = dc.field(default_factory=list)
    # (primitive, factor, cycles) of each segment, as the planner solved them; the cycles' period [s].
    structure: list = dc.field(default_factory=list)
    period: float = 1.0
    # The schedule's margins to the motors' and joints' rate limits (``plan_limits.schedule_limits``), for
    # a robot that declares any; None otherwise.
    limits: Optional[dict] = None

    def predict(self, system) -> "Plan":
        self.motions = [piece_motion(system, p) for p in self.pieces]
        return self

    def _motions(self) -> List[PieceMotion]:
        if self.motions is None:
            raise RuntimeError("call predict(system) first")
        return self.motions

    @property
    def schedule(self) -> ShapeSchedule:
        return ShapeSchedule(self.pieces)

    def schedule_from(self, t0: float) -> ShapeSchedule:
        return ShapeSchedule(self.pieces, t0)

    @property
    def duration(self) -> float:
        return float(sum(p.duration for p in self.pieces))

    @property
    def cycles(self) -> int:
        return int(sum(p.repeats for p in self.pieces if p.kind == "cycle"))

    @property
    def final_pose(self) -> np.ndarray:
        g = np.eye(3)
        for m in self._motions():
            g = g @ m.displacement
        return g

    @property
    def cost(self) -> float:
        return float(sum(m.cost for m in self._motions()))

    @property
    def predicted_path(self):
        """(times (k,) [s], poses (k, 3, 3)): the body frame over the whole plan."""
        times, poses, t0, g = [], [], 0.0, np.eye(3)
        for p, m in zip(self.pieces, self._motions()):
            times.append(t0 + m.times)
            poses.append(np.einsum("ij,kjl->kil", g, m.poses))
            t0, g = t0 + p.duration, g @ m.displacement
        return np.concatenate(times), np.concatenate(poses)

    def to_dict(self, group) -> dict:
        pieces = []
        for p, m in zip(self.pieces, self._motions()):
            entry = {"kind": p.kind, "label": p.label, "period_s": p.period, "repeats": p.repeats,
                     "cost": m.cost, "displacement": group.to_coords(m.displacement).tolist()}
            if isinstance(p.path, Gait):
                entry["gait"] = p.path.to_dict()
            else:
                entry["from_shape"] = np.asarray(p.path.start).tolist()
                entry["to_shape"] = np.asarray(p.path.end).tolist()
            pieces.append(entry)
        final = self.final_pose
        return {"system": self.system_name, "goal": group.to_coords(self.goal).tolist(),
                "predicted_final": group.to_coords(final).tolist(),
                "predicted_error": pose_error(final, self.goal),
                "cost": self.cost, "duration_s": self.duration, "cycles": self.cycles,
                "start_shape": np.asarray(self.start_shape).tolist(), "pieces": pieces, "notes": list(self.notes),
                **({"limits": _plain(self.limits)} if self.limits is not None else {})}

    def save(self, path, group) -> None:
        write_text_atomic(path, json.dumps(self.to_dict(group), indent=2) + "\n")


def _plain(value):
    """JSON-ready: numpy scalars as floats, containers element-wise."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value.item() if isinstance(value, np.generic) else value


def pose_error(g, goal) -> dict:
    """Position error (distance between the origins) and heading error [rad] of a planar pose."""
    d = np.linalg.solve(goal, g)
    return {"position": float(np.hypot(d[0, 2], d[1, 2])), "heading": float(abs(np.arctan2(d[1, 0], d[0, 0])))}


def cycle_pieces(gaits: Sequence[Gait], repeats: Sequence[int], labels: Sequence[str], period: float,
                 transition_period: float, start_shape) -> List[Piece]:
    """Pieces for the gaits in order, each run its repeats, with a transition wherever the shape must move."""
    pieces: List[Piece] = []
    shape = np.asarray(start_shape, float)
    for gait, n, label in zip(gaits, repeats, labels):
        if n <= 0:
            continue
        first = gait(0.0)
        if np.linalg.norm(first - shape) > 1e-12:
            pieces.append(Piece(Transition(shape, first), transition_period, 1, "transition", f"to {label}"))
        pieces.append(Piece(gait, period, int(n), "cycle", label))
        shape = first
    return pieces
