"""What a plan asks of the robot along its schedule: motor torques, joint speeds, joint ranges, self-collision.

A plan's gaits were checked at their own size, not at the plan's period,
with its smoothstep timing (a cycle peaks at 1.5 times its mean rate), nor
with the base tumbling. Here the schedule itself is checked, at sample
times of every piece:

- the torque of each shape variable's motor, against the motor's effort
  limit: for free-floating robots S_v^T tau from the inverse dynamics with
  the floating base free (``mechanics.floating_base_dynamics``), the base
  turning with the predicted body velocity, drift included (xi = -A r_dot +
  I_loc^-1 R^T pi, the centre of mass at rest); for drag robots the
  quasi-static tau = M(r) r_dot of their power metric (the fluid takes what
  the motors give, inertia vanishing); wheeled and planar inertial robots'
  torques are left open;
- every driven joint's speed against its limit;
- the range of every joint the shape moves, coupled ones included
  (``mechanics.joint_ranges``: Cassie's tarsus follows its knee);
- the signed distance of every pair of bodies that may collide
  (``mechanics.collision_geometry``), along each distinct path.

Torques and speeds grow with the rate: a broken one is mended by a longer
period, which the planner tries; ranges and collisions are the paths'.
"""

from __future__ import annotations

from typing import List

import numpy as np

from ..mechanics.actuator_limits import actuator_limits, driven_speed_limits
from ..mechanics.collision_geometry import CollisionModel
from ..mechanics.floating_base_dynamics import FreeBaseInverseDynamics
from ..mechanics.momentum_drift import initial_momentum, locked_inertia
from ..mechanics.system_model import joint_coordinates
from .shape_paths import TWO_PI

# Sample times per cycle (and per transition) for torques and speeds; phases per distinct path for
# ranges and distances.
TORQUE_SAMPLES = 24
PATH_SAMPLES = 256
# A ratio to its limit this far above 1 is still within it (the samples' resolution).
RATIO_SLACK = 1e-3
# Bodies that overlap by more than this [m] collide: Cassie's collision shapes are capsules and boxes
# around its links, coarser than a millimetre (the executable gaits count a pair within 1 mm of its
# margin as at its limit). The smallest distance is reported as it is.
CONTACT_TOLERANCE = 1e-3


def _model_cache(system, key, make):
    value = system.model_cache.get(key)
    if value is None:
        value = system.model_cache[key] = make()
    return value


def _sample_times(plan) -> np.ndarray:
    """Times [s] inside every piece's first and last repeat (the drift makes repeats differ)."""
    out, t0 = [], 0.0
    for p in plan.pieces:
        u = (np.arange(TORQUE_SAMPLES) + 0.5) / TORQUE_SAMPLES
        for k in sorted({0, p.repeats - 1}):
            out.append(t0 + (k + u) * p.period)
        t0 += p.duration
    return np.concatenate(out)


def _rotation_at(plan, t: float) -> np.ndarray:
    times, rotations = plan.predicted_path
    return rotations[min(int(np.searchsorted(times, t)), len(times) - 1)]


def _torques(system, plan, times) -> np.ndarray:
    """S_v^T tau (M, n) at the times, the base turning with the drift."""
    dyn = _model_cache(system, "plan_limits_dynamics", lambda: FreeBaseInverseDynamics(system.plant))
    base, _, joints = joint_coordinates(system.plant)
    sched = plan.schedule
    pi = None if plan.momentum is None else np.asarray(plan.momentum, float)
    out = []
    for t in times:
        r, rd, rdd = sched(t), sched(t, 1), sched(t, 2)
        xi = -system.local_connection(r) @ rd
        if pi is not None and np.any(pi):
            xi = xi + np.linalg.solve(locked_inertia(system, r), _rotation_at(plan, t).T @ pi)
        v = initial_momentum(system, r, rd, xi).v
        motion = dyn(system.joint_positions(r), v[joints], (system.S_v @ rdd)[joints], v_base=v[base])
        out.append(motion.tau @ system.S_v)
    return np.array(out)


def _drag_torques(system, plan, times) -> np.ndarray:
    """The motors' torques (M, n) at the times for a drag robot: quasi-static, tau = M(r) r_dot, the power
    metric (the motors' power r_dot^T M r_dot is what the fluid dissipates)."""
    sched = plan.schedule
    r, rd = sched(times), sched(times, 1)
    metric = system.evaluate(r, derivatives=False, check_limits=False).metric
    return np.einsum("pij,pj->pi", metric, rd)


def _torque_model(system):
    """How the plan's torques are computed, or None where the model does not give them: free fall
    (free-floating inertial robots) or drag (dissipative ones measured by their power metric, whose torques
    grow as the rate); wheels, and planar inertial robots, leave them open."""
    if system.metric_kind == "inertial":
        return _torques if system.config.group == "SO3" else None
    structure = getattr(system, "structure", None)
    if system.metric_kind == "dissipative" and structure is not None and not structure.identity_metric:
        return _drag_torques
    return None


def has_rate_limits(system) -> bool:
    """The model declares a motor torque it can compute or a joint speed limit."""
    effort, _ = actuator_limits(system)
    return bool((np.isfinite(effort).any() and _torque_model(system) is not None)
                or len(driven_speed_limits(system)[0]))


def _paths(plan) -> list:
    seen, out = set(), []
    for p in plan.pieces:
        if id(p.path) not in seen:
            seen.add(id(p.path))
            out.append(p)
    return out


def path_violations(system, paths, collision: bool = True) -> List[str]:
    """The joint ranges and collisions broken along paths (Gaits or Transitions over [0, 2 pi])."""
    phases = np.linspace(0.0, TWO_PI, PATH_SAMPLES)
    shapes = np.concatenate([p(phases) for p in paths])
    return _path_checks(system, shapes, collision)[0]


def _path_checks(system, shapes, collision):
    out: List[str] = []
    ranges = system.joint_ranges
    excess = ranges.excess(shapes)
    margin = float(-excess.max()) if excess.size else None
    if margin is not None and margin < -1e-9:
        j = int(np.argmax(excess.max(axis=0)))
        out.append(f"joint range: {ranges.names[j]} ({ranges.joints[j].kind}) leaves its range by "
                   f"{-margin:.4g} rad")
    min_distance = None
    if collision:
        model = _model_cache(system, "plan_limits_collision", lambda: CollisionModel(system))
        if model.num_pairs:
            d = model.distances(shapes).distance
            min_distance = float(d.min())
            if min_distance < -CONTACT_TOLERANCE:
                i, k = np.unravel_index(int(np.argmin(d)), d.shape)
                a, b = model.pair_names[k]
                out.append(f"self-collision: {a} and {b} penetrate by {-min_distance * 1000:.3g} mm")
    return out, margin, min_distance


def schedule_limits(system, plan, collision: bool = True) -> dict:
    """The plan's margins to the robot's limits along its schedule (see the module's doc).

    Returns ``{"holds": bool, "violations": [str] (``path_violations`` of ranges and collisions first, then
    ``rate_violations`` of torques and speeds), "torque_ratio", "speed_ratio", "joint_range_margin_rad",
    "min_distance_m", "period_s"}`` (a ratio is None where the model declares no limit).
    """
    violations: List[str] = []  # torques and speeds: a longer period mends them
    effort, _ = actuator_limits(system)
    times = _sample_times(plan)
    sched = plan.schedule
    torque_ratio = None
    torques = _torque_model(system)
    if np.isfinite(effort).any() and torques is not None:
        tau = np.abs(torques(system, plan, times))
        limited = np.isfinite(effort)
        ratios = tau[:, limited] / effort[limited]
        torque_ratio = float(ratios.max())
        if torque_ratio > 1 + RATIO_SLACK:
            i, k = np.unravel_index(int(np.argmax(ratios)), ratios.shape)
            name = np.array(system.shape_names)[limited][k]
            violations.append(f"torque: {name} needs {tau[i, limited][k]:.4g} N m at t = {times[i]:.3f} s, "
                              f"{torque_ratio:.3g} times its motor's limit of {effort[limited][k]:.4g} N m")
    speed_ratio = None
    index, limit = driven_speed_limits(system)
    if len(index):
        qd = np.abs(sched(times, 1) @ system.S_v.T)[:, index]
        ratios = qd / limit
        speed_ratio = float(ratios.max())
        if speed_ratio > 1 + RATIO_SLACK:
            i, k = np.unravel_index(int(np.argmax(ratios)), ratios.shape)
            violations.append(f"speed: a joint the shape drives moves at {qd[i, k]:.4g} rad/s at t = {times[i]:.3f} s, "
                              f"{speed_ratio:.3g} times its limit of {limit[k]:.4g} rad/s")
    phases = np.linspace(0.0, TWO_PI, PATH_SAMPLES)
    shapes = np.concatenate([p.path(phases) for p in _paths(plan)])
    broken, margin, min_distance = _path_checks(system, shapes, collision)  # ranges and collisions: the paths'
    return {"holds": not (violations or broken), "violations": broken + violations,
            "rate_violations": violations, "path_violations": broken, "torque_ratio": torque_ratio,
            "speed_ratio": speed_ratio, "joint_range_margin_rad": margin, "min_distance_m": min_distance,
            "period_s": plan.period, "checked_times": int(len(times))}
