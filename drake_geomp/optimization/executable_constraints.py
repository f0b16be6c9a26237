"""Constraints that make an optimised gait runnable: no self-collision, motor torques and joint speeds within limits.

Each constraint is a ``ConstraintBlock``: values and their Jacobian with
respect to the decision variables z of a round (the free Fourier
coefficients, c = P z, r(t) = B(t) c), with bounds, so the round adds it to
its MathematicalProgram as it is (``gait_program.GaitRound``).

- collision: at each of ``executable.collision_samples`` phases, the smallest signed
  distance between bodies that may collide (``mechanics.collision_geometry``)
  at least ``executable.collision_margin``; gradient from the closest pair's witness
  points (the closest pair may change between evaluations: the constraint
  is continuous, its gradient piecewise);
- torque at period T: each motor's torque over its effort limit in
  [-1, 1] at ``executable.torque_samples`` phases. The torque is the shape variable's
  generalized force in free fall, ``S_v^T (M a + C)``, with the base's
  velocity and acceleration solved from zero momentum (the base rows of the
  dynamics; the same physics as the reconstruction, no gravity) by
  ``mechanics.floating_base_dynamics`` on Drake's AutoDiff plant, so the
  gradient with respect to (r, r', r'') is exact; at rate w = 2 pi / T the torque is w^2 times its
  unit-rate value;
- speed at period T: every driven joint's speed ``w S_v r'`` within its
  limit, linear in z.

``executable_violations`` measures the same quantities on the finished gait
on fine grids, for ``verify_gait``; ``analysis.gait_feasibility`` checks a
gait by an independent route (Drake's inverse dynamics).
"""

from __future__ import annotations

import dataclasses as dc
from typing import Callable, List, Optional

import numpy as np
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff

from ..errors import UserError
from ..geometry.gait import uniform_phases
from ..mechanics.actuator_limits import actuator_limits, driven_speed_limits
from ..mechanics.collision_geometry import CollisionModel
from ..mechanics.floating_base_dynamics import FreeBaseInverseDynamics

# Fine grids of the final verification.
VERIFY_DISTANCE_SAMPLES = 256
VERIFY_TORQUE_SAMPLES = 128
VERIFY_SPEED_SAMPLES = 2048
# Slack of the verification over the solver's constraints (its feasibility
# tolerance, and the gait between the sampled phases).
DISTANCE_SLACK = 1e-4  # [m]
RATIO_SLACK = 1e-3
# The solver's torque and speed bounds sit this fraction inside the limits,
# so that the gait between the sampled phases stays within them.
LIMIT_MARGIN = 1e-3
# The collision constraint sees pairs within this distance [m]; further ones
# count as this far, with no gradient (they cannot become active in one step,
# and the witness-point Jacobians of far pairs are most of the cost).
CONSTRAINT_FAR = 0.03


@dc.dataclass
class ConstraintBlock:
    """lower <= values(z) <= upper; ``evaluate(z)`` returns (values (m,), Jacobian (m, size))."""

    name: str
    lower: np.ndarray
    upper: np.ndarray
    evaluate: Callable[[np.ndarray], tuple]
    linear: Optional[np.ndarray] = None  # set for a linear block: values = linear @ z
    # A trial point with a value below this is no gait at all (its efficiency
    # means nothing there): the solver sees it as unusable and backs away.
    unusable_below: Optional[float] = None


class FreeFallTorques:
    """Motor torques at unit rate, S_v^T tau with the base in free fall, and their gradient.

    tau from ``mechanics.floating_base_dynamics`` on the system's plant
    (float, without a gradient) or on its AutoDiff copy (the gradient in
    (r, r', r'')): the base's velocity from zero momentum, its acceleration
    from the base rows of the dynamics.
    """

    def __init__(self, system):
        if system.metric_kind != "inertial":
            raise UserError(f"{system.name}: torque limits need an inertial system (momentum metric); "
                            f"its metric is {system.metric_kind}; optimise it without --period / --torque-limits")
        self.system = system
        self._float = FreeBaseInverseDynamics(system.plant)
        self._autodiff = FreeBaseInverseDynamics(system.plant.ToAutoDiffXd())
        self._j = self._float.joints

    def __call__(self, r, r1, r2, gradient: bool = True):
        """tau_r (n,) at unit rate and its derivatives (n, 3n) with respect to (r, r', r''), or None."""
        s, j = self.system, self._j
        n = s.n
        q, v, a = s.joint_positions(r), (s.S_v @ r1)[j], (s.S_v @ r2)[j]
        if not gradient:
            return s.S_v.T @ self._float(q, v, a).tau, None
        zero_q, zero_v = np.zeros((len(q), n)), np.zeros((len(j), n))
        S_j = s.S_v[j]
        tau = self._autodiff(InitializeAutoDiff(q, np.hstack([s.S_q, zero_q, zero_q])).reshape(-1),
                             InitializeAutoDiff(v, np.hstack([zero_v, S_j, zero_v])).reshape(-1),
                             InitializeAutoDiff(a, np.hstack([zero_v, zero_v, S_j])).reshape(-1)).tau
        return s.S_v.T @ ExtractValue(tau).reshape(-1), s.S_v.T @ ExtractGradient(tau)


def collision_block(system, param, samples: int, margin: float, collision: Optional[CollisionModel] = None):
    """At each sampled phase, the smallest signed distance over the pairs (its closest pair's gradient)."""
    collision = collision or CollisionModel(system)
    if not collision.num_pairs:
        raise UserError(f"{system.name}: its model has no pair of bodies that may collide (no collision geometry); "
                        "optimise it without --collision-free")
    phases = uniform_phases(samples)
    B = param.basis(phases)  # (M, n, nc)
    P = param.P
    far = max(CONSTRAINT_FAR, 2 * margin)

    def evaluate(z):
        r = np.einsum("tic,c->ti", B, P @ z)
        d = collision.distances(r, gradient=True, far=far)
        closest = np.argmin(d.distance, axis=1)
        rows = np.arange(samples)
        jac = np.einsum("ti,tic->tc", d.gradient[rows, closest], B) @ P
        return d.distance[rows, closest], jac

    return ConstraintBlock("self-collision", np.full(samples, margin), np.full(samples, np.inf), evaluate)


def torque_block(system, param, samples: int, period: float, torques: Optional[FreeFallTorques] = None):
    effort, _ = actuator_limits(system)
    limited = np.flatnonzero(np.isfinite(effort))
    if not len(limited):
        raise UserError(f"{system.name}: its model declares no motor effort limits (URDF <limit effort> with a "
                        "<transmission>); optimise it without torque limits")
    torques = torques or FreeFallTorques(system)
    phases = uniform_phases(samples)
    B = [param.basis(phases, d) for d in range(3)]
    P = param.P
    scale = (2 * np.pi / period) ** 2 / effort[limited]
    m = samples * len(limited)

    def evaluate(z):
        c = P @ z
        values, jac = [], []
        for i in range(samples):
            r = [Bd[i] @ c for Bd in B]
            tau, dtau = torques(*r)
            dz = sum(dtau[:, d * system.n:(d + 1) * system.n] @ B[d][i] for d in range(3)) @ P
            values.append(tau[limited] * scale)
            jac.append(dz[limited] * scale[:, None])
        return np.concatenate(values), np.vstack(jac)

    bound = np.full(m, 1 - LIMIT_MARGIN)
    return ConstraintBlock("torque", -bound, bound, evaluate)


def speed_block(system, param, samples: int, period: float):
    rows, limits = driven_speed_limits(system)
    if not len(rows):
        return None
    phases = uniform_phases(samples)
    B1 = param.basis(phases, 1)  # (M, n, nc)
    w = 2 * np.pi / period
    A = (w * np.einsum("vi,tic->tvc", system.S_v[rows], B1) @ param.P).reshape(-1, param.size)
    bound = np.tile(limits, samples) * (1 - LIMIT_MARGIN)
    return ConstraintBlock("speed", -bound, bound, lambda z: (A @ z, A), linear=A)


def constraint_period(system, gait, options) -> Optional[float]:
    """The period the torque and speed limits apply at: the option's, or the initial gait's shortest feasible one."""
    if options.executable.period:
        return float(options.executable.period)
    if not options.executable.torque_limits:
        return None
    report = measure(system, gait, None, torque_samples=VERIFY_TORQUE_SAMPLES)
    return report["shortest_period"]


def executable_blocks(system, param, options, period: Optional[float], cache: dict) -> List[ConstraintBlock]:
    """The constraint blocks the options ask for (models built once, kept in ``cache``)."""
    blocks, asked = [], options.executable
    if asked.collision_free:
        if "collision" not in cache:
            cache["collision"] = CollisionModel(system)
        blocks.append(collision_block(system, param, asked.collision_samples, asked.collision_margin,
                                      cache["collision"]))
    if period is not None:
        if "torques" not in cache:
            cache["torques"] = FreeFallTorques(system)
        blocks.append(torque_block(system, param, asked.torque_samples, period, cache["torques"]))
        speed = speed_block(system, param, max(16 * asked.torque_samples, 512), period)
        if speed is not None:
            blocks.append(speed)
    return blocks


def measure(system, gait, period: Optional[float], collision: Optional[CollisionModel] = None,
            torques: Optional[FreeFallTorques] = None, torque_samples: int = VERIFY_TORQUE_SAMPLES) -> dict:
    """min distance, torque and speed ratios at ``period`` (and at unit rate), shortest feasible period."""
    out = {"min_distance": None, "torque_ratio": None, "speed_ratio": None, "shortest_period": None}
    collision = collision or CollisionModel(system)
    if collision.num_pairs:
        out["min_distance"] = float(collision.distances(gait(uniform_phases(VERIFY_DISTANCE_SAMPLES))).distance.min())
    effort, _ = actuator_limits(system)
    limited = np.isfinite(effort)
    torque1 = speed1 = None
    if limited.any() and system.metric_kind == "inertial":
        torques = torques or FreeFallTorques(system)
        t = uniform_phases(torque_samples)
        tau = np.array([torques(gait(x), gait(x, 1), gait(x, 2), gradient=False)[0] for x in t])
        torque1 = float((np.abs(tau[:, limited]) / effort[limited]).max())
    rows, limits = driven_speed_limits(system)
    if len(rows):
        qd = gait(uniform_phases(VERIFY_SPEED_SAMPLES), 1) @ system.S_v[rows].T
        speed1 = float((np.abs(qd) / limits).max())
    if torque1 is not None or speed1 is not None:
        out["shortest_period"] = 2 * np.pi * max(np.sqrt(torque1 or 0.0), speed1 or 0.0)
    if period is not None:
        w = 2 * np.pi / period
        out["torque_ratio"] = None if torque1 is None else torque1 * w * w
        out["speed_ratio"] = None if speed1 is None else speed1 * w
    out["period"] = period
    return out


def executable_violations(system, gait, options, period: Optional[float], cache: Optional[dict] = None) -> list:
    """(constraint, value, limit, message) of each executable constraint the gait breaks on fine grids."""
    cache, asked = (cache if cache is not None else {}), options.executable
    wanted = asked.collision_free or period is not None
    if not wanted:
        return []
    if asked.collision_free and "collision" not in cache:
        cache["collision"] = CollisionModel(system)
    if period is not None and "torques" not in cache:
        cache["torques"] = FreeFallTorques(system)
    m = measure(system, gait, period, cache.get("collision"), cache.get("torques"))
    out = []
    if asked.collision_free and m["min_distance"] is not None and m["min_distance"] < asked.collision_margin - DISTANCE_SLACK:
        out.append(("self-collision", m["min_distance"], asked.collision_margin,
                    f"the smallest distance between bodies that may collide is {m['min_distance']:.4g} m, below "
                    f"the margin {asked.collision_margin:g} m"))
    if period is not None:
        for key, name in (("torque_ratio", "torque"), ("speed_ratio", "speed")):
            if m[key] is not None and m[key] > 1 + RATIO_SLACK:
                out.append((f"{name} limits", m[key], 1.0,
                            f"the largest {name} is {m[key]:.4g} times its limit at period {period:g} s"))
    return out
