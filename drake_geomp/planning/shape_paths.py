"""The shape paths a plan is made of: gait cycles, transitions between them, and their schedule in time.

A plan's shape moves along pieces, each a path over the phase interval
[0, 2 pi] with the interface of a ``Gait`` (``path(t, derivative)``, ``n``):

- a gait, possibly scaled about its centre and run backwards
  (``signed_scaled``: its net displacement is then, to first order, the
  base gait's times the signed factor; run backwards it is exactly the
  inverse);
- a ``Transition``: the straight segment in shape space from one shape to
  another.

``ShapeSchedule`` lays the pieces out in time (each with its duration) and
gives r, r_dot and r_ddot at any time: what a tracking controller follows.
Each piece runs its path with the smoothstep timing ``warp``: it starts
and ends at rest, so pieces join with continuous shape velocity whatever
their paths. For the drag and wheeled systems planned here the motion
depends on the shape path only, not on its timing, so the timing changes
nothing of the displacement or the cost.
"""

from __future__ import annotations

import dataclasses as dc
import math
from typing import List, Sequence

import numpy as np

from ..geometry.gait import Gait

TWO_PI = 2 * math.pi


def signed_scaled(gait: Gait, factor: float) -> Gait:
    """The loop scaled by sqrt(|factor|) about its phase-0 shape, run backwards when factor < 0.

    The displacement of a small loop grows as the area it encloses, so the
    step of ``signed_scaled(g, f)`` is about f times g's, its sign included:
    running a loop backwards (r(-t): the sine coefficients negated) makes
    exactly the inverse displacement. Every scaled copy starts where the
    gait starts, so cycles of one gait at different sizes follow one another
    with no transition, and a loop inside the shape box stays inside.
    """
    s = math.sqrt(abs(factor))
    sign = -1.0 if factor < 0 else 1.0
    start = gait(0.0)
    return Gait(gait.system, start + s * (gait.a0 - start), s * gait.a, sign * s * gait.b)


def phase_shifted(gait: Gait, phase: float) -> Gait:
    """The same loop started at ``phase``: r_new(t) = r(t + phase)."""
    k = np.arange(1, gait.order + 1)
    c, s = np.cos(k * phase), np.sin(k * phase)
    return Gait(gait.system, gait.a0, gait.a * c + gait.b * s, gait.b * c - gait.a * s)


def nearest_phase(gait: Gait, shape, samples: int = 512) -> float:
    """The phase at which the gait passes nearest ``shape``."""
    t = np.linspace(0.0, TWO_PI, samples, endpoint=False)
    return float(t[int(np.argmin(np.linalg.norm(gait(t) - np.asarray(shape, float), axis=1)))])


@dc.dataclass(frozen=True)
class Transition:
    """From shape ``start`` to shape ``end`` along the straight segment (as a path over [0, 2 pi])."""

    start: np.ndarray
    end: np.ndarray

    @property
    def n(self) -> int:
        return len(self.start)

    def __call__(self, t, derivative: int = 0) -> np.ndarray:
        """r at phase t in [0, 2 pi] (scalar -> (n,), (M,) -> (M, n)) or its derivative in t."""
        a, b = np.asarray(self.start, float), np.asarray(self.end, float)
        u = np.asarray(t, float) / TWO_PI
        if derivative == 0:
            return a + np.multiply.outer(u, b - a)
        if derivative == 1:
            return np.multiply.outer(np.ones_like(u), (b - a) / TWO_PI)
        return np.multiply.outer(np.zeros_like(u), b - a)


def warp(u, derivative: int = 0):
    """The phase share w(u) a piece has run at time share u in [0, 1]: the smoothstep 3u^2 - 2u^3, so
    that every piece starts and ends at rest (and pieces join with continuous shape velocity)."""
    u = np.clip(u, 0.0, 1.0)
    if derivative == 0:
        return u * u * (3 - 2 * u)
    if derivative == 1:
        return 6 * u * (1 - u)
    return 6 - 12 * u


@dc.dataclass(frozen=True)
class Piece:
    """One piece of a schedule: a path over phases [0, 2 pi] run ``repeats`` times, each in ``period`` seconds."""

    path: object  # Gait or Transition
    period: float
    repeats: int = 1
    kind: str = "cycle"  # "cycle" or "transition"
    label: str = ""

    @property
    def duration(self) -> float:
        return self.period * self.repeats


class ShapeSchedule:
    """Pieces one after another from ``t0``: r(t), r_dot(t), r_ddot(t) [s] over the whole plan.

    Called as ``schedule(t, derivative)`` it has the interface a tracking
    controller expects of a gait run at one radian of phase per second
    (``period = 2 pi``): t is time. Before ``t0`` it holds the first shape,
    after the end the last one.
    """

    def __init__(self, pieces: Sequence[Piece], t0: float = 0.0):
        if not pieces:
            raise ValueError("a schedule needs at least one piece")
        self.pieces: List[Piece] = list(pieces)
        self.t0 = float(t0)
        self.starts = self.t0 + np.concatenate([[0.0], np.cumsum([p.duration for p in self.pieces])])

    @property
    def n(self) -> int:
        return self.pieces[0].path.n

    @property
    def end_time(self) -> float:
        return float(self.starts[-1])

    def piece_at(self, t: float) -> int:
        return int(np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.pieces) - 1))

    def _one(self, t: float, derivative: int) -> np.ndarray:
        if (t < self.t0 or t > self.end_time) and derivative:
            return np.zeros(self.n)  # held before the start and after the end
        t = min(max(t, self.t0), self.end_time)
        k = self.piece_at(t)
        p = self.pieces[k]
        local = t - self.starts[k]
        local = p.period if t >= self.end_time else local - p.period * min(p.repeats - 1, int(local // p.period))
        u = local / p.period
        phase = TWO_PI * warp(u)
        if derivative == 0:
            return p.path(phase)
        dphase = TWO_PI * warp(u, 1) / p.period
        if derivative == 1:
            return p.path(phase, 1) * dphase
        ddphase = TWO_PI * warp(u, 2) / p.period**2
        return p.path(phase, 2) * dphase**2 + p.path(phase, 1) * ddphase

    def __call__(self, t, derivative: int = 0) -> np.ndarray:
        if np.ndim(t) == 0:
            return self._one(float(t), derivative)
        return np.array([self._one(float(s), derivative) for s in np.asarray(t, float)])
