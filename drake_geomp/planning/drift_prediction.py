"""The body frame's orientation over real time along a shape schedule, with momentum drift (SO(3)).

A free-floating robot with total angular momentum pi about its centre of
mass (constant in the world frame: the frame the plan starts in) turns as

    R_dot = R hat(xi),   xi = -A(r) r_dot + I_loc(r)^-1 R^T pi

(``mechanics.momentum_drift``). With the drift the motion depends on the
timing of the shape path and on R, not only on the path: a plan's
orientation is integrated over its real time, piece after piece, by a
fixed-step Runge-Kutta-Munthe-Kaas method of order 4 on SO(3):

    R(t + h) = R(t) exp(h (k1 + 2 k2 + 2 k3 + k4) / 6),
    k_i = dexp^-1_{-u_i}(xi(t + c_i h, R exp(u_i))),  u_1 = 0, u_2 = h k1 / 2, u_3 = h k2 / 2, u_4 = h k3,

dexp^-1_{-u}(v) = v + [u, v] / 2 + [u, [u, v]] / 12 (the series to the
order the method needs; [a, b] = a x b). Everything the shape gives (r,
-A(r) dr/du per unit time share u of a piece's cycle, I_loc(r)^-1) is
sampled once per distinct path at the method's stage points and cached:
a scaled gait has its own path, a gait run at another period the same one
(each cycle runs its path with the smoothstep timing of
``shape_paths.warp`` over its period, so dr/dt = (dr/du) / period). Only
the integration over R is repeated when the momentum or the start
changes. With pi = 0 the drift is gone and the cycles of one piece all move
alike: one cycle is integrated and raised to the number of repeats, the
composition of cycle displacements of ``plan_model``.

The steps are aligned with the cycles (the schedule's shape acceleration
jumps where pieces meet), so the error falls as (steps per cycle)^-4.
"""

from __future__ import annotations

import dataclasses as dc
import math
from typing import Dict, List, Optional, Sequence

import numpy as np

from ..mechanics.momentum_drift import locked_inertia
from .shape_paths import TWO_PI, Piece, Transition, warp

# RKMK4 steps per cycle (and per second held). cassie_full's max-efficiency gait (1.7 rad of pitch a
# cycle) run twice at 0.8 s, a transition and a scaled cycle, drifting at 0.5 rad/s, against Drake's
# reconstruction: 5.6e-3 rad at 12 steps, 2.3e-5 at 24, 1.7e-6 at 48, 1.1e-7 at 96. Where the locked
# inertia is small about an axis the drift turns fast: the space snake (2e-4 kg m^2 about its long axis)
# needs hundreds of steps for the same accuracy (8.8e-3 rad at 48, 5.4e-4 at 96).
DRIFT_STEPS = 48


@dc.dataclass(frozen=True)
class PathSamples:
    """One cycle of a path at the stage points u = k / (2 steps), k = 0 .. 2 steps, of its time share.

    ``r`` (2 s + 1, n) shapes; ``w`` (2 s + 1, 3) -A(r) dr/du [rad per unit time share] (the body
    velocity the shape makes, times the period); ``J`` (2 s + 1, 3, 3) I_loc(r)^-1 [1/(kg m^2)] (None
    when no momentum needs it); ``speed`` (2 s + 1,) sqrt(dr/du^T M(r) dr/du) in the cost metric.
    """

    steps: int
    r: np.ndarray
    w: np.ndarray
    J: Optional[np.ndarray]
    speed: np.ndarray

    @property
    def w_list(self) -> list:
        return _as_list(self, "_w_list", lambda: [tuple(v) for v in self.w.tolist()])

    @property
    def J_list(self) -> Optional[list]:
        return None if self.J is None else _as_list(self, "_J_list", lambda: [tuple(v) for v in
                                                                              self.J.reshape(-1, 9).tolist()])

    @property
    def cost(self) -> float:
        """The path's length in the cost metric (Simpson's rule over the stage points; timing-free)."""
        s = self.speed
        return float((s[0:-1:2] + 4 * s[1::2] + s[2::2]).sum() / (6 * self.steps))


def _as_list(samples, name, make):
    """The samples' arrays as lists of tuples for the integrator's loop, made once."""
    value = samples.__dict__.get(name)
    if value is None:
        value = make()
        object.__setattr__(samples, name, value)
    return value


def path_samples(system, path, steps: int = DRIFT_STEPS, inertia: bool = True) -> PathSamples:
    """Sample one cycle of ``path`` (a Gait or a Transition over phases [0, 2 pi]) with the smoothstep timing."""
    u = np.linspace(0.0, 1.0, 2 * steps + 1)
    phase = TWO_PI * warp(u)
    r = path(phase)
    dr = path(phase, 1) * (TWO_PI * warp(u, 1))[:, None]
    data = system.evaluate(r, derivatives=False)
    w = -np.einsum("pij,pj->pi", data.A, dr)
    speed = np.sqrt(np.maximum(np.einsum("pi,pij,pj->p", dr, data.metric, dr), 0.0))
    J = np.linalg.inv(np.array([locked_inertia(system, ri) for ri in r])) if inertia else None
    return PathSamples(steps, r, w, J, speed)


def _key(path) -> bytes:
    if isinstance(path, Transition):
        return b"t" + np.asarray(path.start, float).tobytes() + np.asarray(path.end, float).tobytes()
    return b"g" + path.a0.tobytes() + path.a.tobytes() + path.b.tobytes()


# The integrator's inner loop runs on Python floats (a rotation as 9 numbers, row by row): at one
# rotation per stage, numpy's per-call overhead would cost ten times the arithmetic.

def _exp(x: float, y: float, z: float) -> tuple:
    """exp(hat(w)) by Rodrigues' formula, I + a K + b K^2 with K^2 = w w^T - |w|^2 I."""
    t2 = x * x + y * y + z * z
    if t2 < 1e-8:
        a, b = 1.0 - t2 / 6.0 + t2 * t2 / 120.0, 0.5 - t2 / 24.0 + t2 * t2 / 720.0
    else:
        t = math.sqrt(t2)
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    return (1.0 + b * (x * x - t2), b * x * y - a * z, b * x * z + a * y,
            b * x * y + a * z, 1.0 + b * (y * y - t2), b * y * z - a * x,
            b * x * z - a * y, b * y * z + a * x, 1.0 + b * (z * z - t2))


def _mul(A: tuple, B: tuple) -> tuple:
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = A
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = B
    return (a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8,
            a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
            a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8)


def _xi(w: tuple, J, R: tuple, pi) -> tuple:
    """The body velocity w + J R^T pi (w alone without momentum)."""
    if pi is None:
        return w
    p0, p1, p2 = pi
    b0 = R[0] * p0 + R[3] * p1 + R[6] * p2
    b1 = R[1] * p0 + R[4] * p1 + R[7] * p2
    b2 = R[2] * p0 + R[5] * p1 + R[8] * p2
    return (w[0] + J[0] * b0 + J[1] * b1 + J[2] * b2, w[1] + J[3] * b0 + J[4] * b1 + J[5] * b2,
            w[2] + J[6] * b0 + J[7] * b1 + J[8] * b2)


def _dexpinv(h: float, k: tuple, v: tuple) -> tuple:
    """dexp^-1_{-u}(v) for u = h k: v + u x v / 2 + u x (u x v) / 12."""
    u0, u1, u2 = h * k[0], h * k[1], h * k[2]
    c0, c1, c2 = u1 * v[2] - u2 * v[1], u2 * v[0] - u0 * v[2], u0 * v[1] - u1 * v[0]
    return (v[0] + 0.5 * c0 + (u1 * c2 - u2 * c1) / 12.0, v[1] + 0.5 * c1 + (u2 * c0 - u0 * c2) / 12.0,
            v[2] + 0.5 * c2 + (u0 * c1 - u1 * c0) / 12.0)


def _rkmk4(R0, w: list, J: Optional[list], period: float, pi: Optional[np.ndarray],
           poses: Optional[list] = None) -> np.ndarray:
    """R (3, 3) after one cycle of the samples run in ``period`` seconds from R0: ``w`` the body velocities
    the shape makes per unit time share at the stage points (2 steps + 1 triples), ``J`` I_loc^-1 there
    (9-tuples; None without momentum)."""
    steps = (len(w) - 1) // 2
    dt, rate = period / steps, 1.0 / period
    pi = None if pi is None else tuple(float(v) for v in pi)
    R = tuple(float(v) for v in np.asarray(R0, float).reshape(9))
    wt = [(a * rate, b * rate, c * rate) for a, b, c in w]
    Jn = J if pi is not None else [None] * len(w)
    for k in range(steps):
        i = 2 * k
        k1 = _xi(wt[i], Jn[i], R, pi)
        k2 = _dexpinv(0.5 * dt, k1, _xi(wt[i + 1], Jn[i + 1], _mul(R, _exp(*(0.5 * dt * c for c in k1))), pi))
        k3 = _dexpinv(0.5 * dt, k2, _xi(wt[i + 1], Jn[i + 1], _mul(R, _exp(*(0.5 * dt * c for c in k2))), pi))
        k4 = _dexpinv(dt, k3, _xi(wt[i + 2], Jn[i + 2], _mul(R, _exp(*(dt * c for c in k3))), pi))
        s = dt / 6.0
        R = _mul(R, _exp(s * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]), s * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
                         s * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])))
        if poses is not None:
            poses.append(np.array(R).reshape(3, 3))
    return np.array(R).reshape(3, 3)


@dc.dataclass
class DriftPath:
    """The orientation along a schedule: ``times`` (k,) [s] from its start, ``rotations`` (k, 3, 3) in the
    frame it started in, ``final`` (3, 3) at its end, and each piece's (start time, end rotation)."""

    times: np.ndarray
    rotations: np.ndarray
    final: np.ndarray
    piece_ends: List[np.ndarray]


class DriftPredictor:
    """Integrates schedules of one system with a momentum (see the module's doc).

    ``momentum`` (3,) [kg m^2/s]: pi about the centre of mass in the frame
    the orientations are measured in (None or zeros: no drift). Paths are
    sampled once and kept (``cache_size`` of them; a solve meets a few per
    evaluation).
    """

    def __init__(self, system, momentum=None, steps: int = DRIFT_STEPS, cache_size: int = 512):
        self.system, self.steps, self.cache_size = system, int(steps), cache_size
        pi = None if momentum is None else np.asarray(momentum, float).reshape(3)
        self.momentum = None if pi is None or not np.any(pi) else pi
        self._memo: Dict[bytes, PathSamples] = {}

    def with_momentum(self, momentum) -> "DriftPredictor":
        """The same samples (shared cache) with another momentum."""
        other = DriftPredictor(self.system, momentum, self.steps, self.cache_size)
        other._memo = self._memo
        if "_coarse" in self.__dict__:
            other._coarse = self._coarse.with_momentum(momentum)
        return other

    def coarse(self) -> "DriftPredictor":
        """The same momentum at half the steps (its own cache): what a solve evaluates first."""
        other = self.__dict__.get("_coarse")
        if other is None:
            other = self._coarse = DriftPredictor(self.system, self.momentum, max(8, self.steps // 2),
                                                  self.cache_size)
        return other

    def samples(self, path) -> PathSamples:
        key = _key(path)
        s = self._memo.get(key)
        if s is None or (s.J is None and self.momentum is not None):
            if len(self._memo) >= self.cache_size:
                self._memo.clear()
            s = self._memo[key] = path_samples(self.system, path, self.steps, inertia=self.momentum is not None)
        return s

    def piece(self, piece: Piece, R0, poses: Optional[list] = None) -> np.ndarray:
        """R at the end of ``piece`` (all its repeats) from R0; ``poses`` collects R after every step."""
        s = self.samples(piece.path)
        R = np.asarray(R0, float)
        if self.momentum is None and poses is None:
            return R @ np.linalg.matrix_power(_rkmk4(np.eye(3), s.w_list, None, piece.period, None), piece.repeats)
        for _ in range(piece.repeats):
            R = _rkmk4(R, s.w_list, s.J_list, piece.period, self.momentum, poses)
        return R

    def hold(self, shape, duration: float, R0, poses: Optional[list] = None) -> np.ndarray:
        """R after ``duration`` seconds at rest at ``shape`` (the drift alone, a torque-free rigid body)."""
        R = np.asarray(R0, float)
        if duration <= 0 or self.momentum is None:
            if poses is not None:
                poses.append(R)
            return R
        steps = max(4, math.ceil(duration * self.steps))
        J = tuple(np.linalg.inv(locked_inertia(self.system, shape)).reshape(9).tolist())
        return _rkmk4(R, [(0.0, 0.0, 0.0)] * (2 * steps + 1), [J] * (2 * steps + 1), duration, self.momentum, poses)

    def final(self, pieces: Sequence[Piece], R0=None, until: Optional[float] = None) -> np.ndarray:
        """R at the end of the pieces (or at ``until`` [s] from their start, holding the last shape after them)."""
        R = np.eye(3) if R0 is None else np.asarray(R0, float)
        for p in pieces:
            R = self.piece(p, R)
        if until is not None:
            R = self.hold(pieces[-1].path(TWO_PI), until - sum(p.duration for p in pieces), R)
        return R

    def path(self, pieces: Sequence[Piece], R0=None, until: Optional[float] = None) -> DriftPath:
        """The orientation after every step of every piece (and of the hold up to ``until``)."""
        R = np.eye(3) if R0 is None else np.asarray(R0, float)
        times, rotations, ends, t0 = [0.0], [R], [], 0.0
        for p in pieces:
            poses: list = []
            R = self.piece(p, R, poses)
            times += list(t0 + p.period / self.steps * np.arange(1, len(poses) + 1))
            rotations += poses
            ends.append(R)
            t0 += p.duration
        if until is not None and until > t0 + 1e-12:
            poses = []
            R = self.hold(pieces[-1].path(TWO_PI), until - t0, R, poses)
            times += list(np.linspace(t0, until, len(poses) + 1)[1:])
            rotations += poses
        return DriftPath(np.array(times), np.array(rotations), R, ends)

    def cost(self, pieces: Sequence[Piece]) -> float:
        """The pieces' shape path length in the cost metric (every repeat counted)."""
        return float(sum(self.samples(p.path).cost * p.repeats for p in pieces))
