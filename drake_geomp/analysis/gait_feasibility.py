"""Can a robot run this gait? Self-collision, joint limits, actuator torque and speed at a period.

A gait is a closed curve r(phase) with phase in [0, 2 pi); run at period T
the shape moves with rate w = 2 pi / T, so ``r_dot = w r'`` and
``r_ddot = w^2 r''``. The check (``check_gait``) measures over the cycle

- ``min_distance``: the smallest signed distance between bodies that may
  collide (``mechanics.collision_geometry``), on a fine phase sampling,
  then refined around the closest samples;
- ``joint_limit_margin``: how far the shape and every joint of the plant
  stay inside their limits: the joints' ranges are the plant's, for driven,
  coupled (Cassie's tarsus through the knee) and locked joints alike
  (``mechanics.joint_ranges``), and the shape variables' the narrower ones
  of the system file (or ``--joint-limit``);
- ``max_torque_ratio``: the largest |tau| / effort limit of the motors,
  tau from Drake's inverse dynamics with the floating base in free fall
  (``mechanics.floating_base_dynamics``): the base velocity is the one the
  library's reconstruction gives (zero momentum), its acceleration the one
  the base rows of the dynamics give, no gravity (the free-falling frame).
  As a consistency check, the base rows of Drake's ``CalcInverseDynamics``
  at the reconstruction's own base acceleration (the time derivative of
  its velocity) must vanish; their size is reported. A motor drives a shape variable, so its
  torque is the variable's generalized force ``S_v^T tau`` (Cassie's knee
  motor also carries the tarsus it drives through the four-bar);
- ``max_velocity_ratio``: the largest |joint speed| / speed limit;
- ``rolling_slip`` (overconstrained wheeled robots, more nonslip wheels
  than the body has velocities: kinematic_snake_5): the largest share of
  the shape velocity outside the directions that keep every wheel rolling
  (the feasible distribution, ker E of ``mechanics.connection``). The
  connection projects that part away, so a gait with slip > 0 is predicted
  as if its shape moved less than it does; no robot on such wheels can run
  it (its Drake world, the wheels as stiff dampers, slips instead and goes
  elsewhere: kinematic_snake_5's reference gait is up to 95 % across and its
  world ends 0.3 body lengths from the prediction).

Limits are read from the plant: each shape variable's motor is the
JointActuator on its first joint (its ``effort_limit``), speed limits are
the joints' velocity limits. With no gravity and no external force the
inverse dynamics is quadratic in the velocities, so the torques scale
exactly as 1/T^2 and the speeds as 1/T: both are computed once at unit
rate, and the shortest feasible period is
``T* = 2 pi max(sqrt(torque ratio at unit rate), speed ratio at unit rate)``.
Collision and joint limits do not depend on T.

``margins`` gives the margin of every limit, not only the worst: per shape
variable and per joint (range), per motor (torque), per joint with a speed
limit (speed) and per pair of bodies that may collide (distance).

Torques are computed for inertial systems only: a swimmer's motors work
against the fluid's drag, which this free-fall inverse dynamics leaves out.
The torques and speeds, and their margins, come from ``actuator_loads``.
"""

from __future__ import annotations

import dataclasses as dc
from typing import List, Optional, Tuple

import numpy as np
from scipy.optimize import minimize_scalar

from ..errors import UserError
from ..geometry.gait import uniform_phases
from ..mechanics.actuator_limits import actuator_limits
from ..mechanics.collision_geometry import CollisionModel
from ..mechanics.joint_ranges import excursion_text
from ..mechanics.system_model import LIMIT_SLACK
from ..optimization.singular_shapes import VERIFY_SLACK, singular_distance
from ..simulation.reconstruction import SimulationStopped, simulate_gait
from .actuator_loads import FreeFallDynamics, speed_margins, torque_margins, velocity_joint_names
from .heading_of_travel import START_BODY_FRAME, travel_heading

# Phases sampled over the cycle for distances and torques; limits on a finer grid.
DISTANCE_SAMPLES = 256
TORQUE_SAMPLES = 256
LIMIT_SAMPLES = 2048
# A distance this small [m] counts as touching, not penetrating (Drake's
# penetration depth of curved shapes is accurate to ~1e-6 m).
CONTACT_TOLERANCE = 1e-6
# Ratios may exceed 1 by this much (rounding in saved gaits).
RATIO_TOLERANCE = 1e-9
# A shape velocity this share outside the rolling directions still counts as rolling (rounding).
ROLLING_TOLERANCE = 1e-6
# Phases at which the rolling slip is measured.
ROLLING_SAMPLES = 256
# Wall time [s] the displacement's simulation may take (a gait near a
# singular shape can make the error control crawl).
SIMULATION_BUDGET = 120.0


def has_actuator_limits(system) -> bool:
    effort, _ = actuator_limits(system)
    return bool(np.isfinite(effort).any())


@dc.dataclass
class FeasibilityReport:
    """What the check found; ratios at ``period`` (the shortest feasible one if none was given)."""

    system: str
    feasible: bool
    violations: List[str]
    min_distance: Optional[float]  # [m]; None: the model has no pair that may collide
    closest_pair: Optional[Tuple[str, str]]
    closest_phase: Optional[float]  # [rad]
    joint_limit_margin: float  # [rad] (negative: outside)
    max_torque_ratio: Optional[float]  # None: no torque limits (or not an inertial system)
    max_velocity_ratio: Optional[float]  # None: no speed limits
    period: Optional[float]  # [s]
    period_given: bool
    shortest_period: Optional[float]  # [s]; None: any period (no torque or speed limit), or none (kinematically infeasible)
    displacement_per_period: Optional[float]  # in the system's direction (rad for SO3, body lengths for SE2); None outside the limits
    direction: str
    rate: Optional[float]  # displacement per second at ``period``
    rate_unit: str
    torque_ratio_unit_rate: Optional[float]
    velocity_ratio_unit_rate: Optional[float]
    peak_torques: Optional[List[float]]  # [N m] per shape variable at ``period``
    base_force_residual: Optional[float]  # largest |base row| of tau over the largest |tau| (should be ~0)
    distance_pairs: int
    # The least distance from the shapes where the constraints lose rank (relative conditioning of
    # J_g^T W J_g; ``optimization.singular_shapes``), and its limit; None for systems without such shapes.
    singular_distance: Optional[float] = None
    singular_limit: Optional[float] = None
    # Where the joint-limit margin is least (a line naming the shape variable or joint and its limit).
    joint_limit_where: str = ""
    # The margin of every limit, not only the worst: "shape_ranges" (per shape variable), "joint_ranges"
    # (per joint of the plant: driven, coupled, locked), "torques" (per motor), "speeds" (per joint with a
    # speed limit), "distances" (per pair of bodies that may collide); each a list of records.
    margins: dict = dc.field(default_factory=dict)
    # Overconstrained wheels: the largest share of the shape velocity that the wheels cannot roll, and its
    # phase (``rolling_slip``); None for every other system.
    rolling_slip: Optional[float] = None
    rolling_slip_phase: Optional[float] = None
    # The displacement's frame, and the heading of travel in it (``travel_heading``); None outside the limits.
    frame: str = START_BODY_FRAME
    heading: Optional[dict] = None

    def to_dict(self) -> dict:
        d = dc.asdict(self)
        if d["closest_pair"] is not None:
            d["closest_pair"] = list(d["closest_pair"])
        return d


def body_length(system) -> float:
    """Total length of a chain of drag links (1 for the shipped swimmers); 1 if the frames declare none."""
    lengths = [fc.length for fc in system.config.constraint_frames if getattr(fc, "length", None)]
    return float(sum(lengths)) if lengths else 1.0


def min_distance_over_cycle(collision: CollisionModel, gait, samples: int = DISTANCE_SAMPLES):
    """(distance, pair, phase): the smallest signed distance over the cycle, refined between samples."""
    return distances_over_cycle(collision, gait, samples)[0]


def distances_over_cycle(collision: CollisionModel, gait, samples: int = DISTANCE_SAMPLES):
    """((distance, pair, phase) of the closest pair, refined between samples; per pair, its least sampled
    distance [m] and where, as records ``{"pair", "min_distance", "phase"}``, the closest pair's refined)."""
    phases = uniform_phases(samples)
    d = collision.distances(gait(phases)).distance  # (M, pairs)
    closest = d.argmin(axis=0)
    per_pair = [{"pair": list(name), "min_distance": float(d[i, j]), "phase": float(phases[i])}
                for j, (name, i) in enumerate(zip(collision.pair_names, closest))]
    result = _closest_refined(collision, gait, phases, d)
    for record in per_pair:
        if tuple(record["pair"]) == tuple(result[1]) and result[0] < record["min_distance"]:
            record["min_distance"], record["phase"] = result[0], result[2]
    return result, per_pair


def _closest_refined(collision, gait, phases, d):
    samples = len(phases)
    per_phase = d.min(axis=1)
    best = (float(per_phase.min()), int(np.argmin(per_phase)))
    step = 2 * np.pi / samples
    result = (best[0], collision.pair_names[int(np.argmin(d[best[1]]))], float(phases[best[1]]))
    # Refine around the few closest samples (a minimum may sit between samples).
    for i in np.argsort(per_phase)[:3]:
        t0 = phases[i]
        res = minimize_scalar(lambda t: float(collision.distances(gait(t)).distance.min()),
                              bounds=(t0 - step, t0 + step), method="bounded", options={"xatol": 1e-6})
        if res.fun < result[0]:
            dd = collision.distances(gait(res.x)).distance[0]
            result = (float(res.fun), collision.pair_names[int(np.argmin(dd))], float(res.x % (2 * np.pi)))
    return result


def range_margins(system, gait, samples: int = LIMIT_SAMPLES) -> Tuple[List[dict], List[dict]]:
    """(per shape variable, per joint) over the cycle: the range, the least and largest value, the margin.

    The shape variables' box is the system file's (or ``--joint-limit``'s)
    limits, else the first joint's; the joints are every 1-DOF joint of the
    plant, driven, coupled or locked (``mechanics.joint_ranges``), their
    ranges read from the plant. ``margin`` < 0: outside; ``side``: the limit
    it comes nearest; ``phase``: where.
    """
    phases = uniform_phases(samples)
    r = gait(phases)
    shape = []
    for k, name in enumerate(system.shape_names):
        lo_gap, hi_gap = r[:, k] - system.shape_lower[k], system.shape_upper[k] - r[:, k]
        i_lo, i_hi = int(np.argmin(lo_gap)), int(np.argmin(hi_gap))
        side, at = ("lower", i_lo) if lo_gap[i_lo] <= hi_gap[i_hi] else ("upper", i_hi)
        margin = float(min(lo_gap[i_lo], hi_gap[i_hi]))
        limits = [float(v) if np.isfinite(v) else None for v in (system.shape_lower[k], system.shape_upper[k])]
        shape.append({"variable": name, "lower": limits[0], "upper": limits[1],
                      "min": float(r[:, k].min()), "max": float(r[:, k].max()),
                      "margin": margin if np.isfinite(margin) else None, "side": side if np.isfinite(margin) else None,
                      "phase": float(phases[at])})
    joints = system.joint_ranges.margins(r, phases)
    for record, joint in zip(joints, system.joint_ranges.joints):
        record["moved_by"] = [system.shape_names[k] for k in np.flatnonzero(joint.gains)]
    return shape, joints


def joint_limit_margin(system, gait, samples: int = LIMIT_SAMPLES) -> Tuple[float, str]:
    """Smallest distance [rad] of the shape and every joint of the plant to their limits over the cycle,
    and a line saying where (negative: outside; the line names the variable or joint and the limit)."""
    shape, joints = range_margins(system, gait, samples)
    return _worst_margin(shape, joints)


def _worst_margin(shape, joints) -> Tuple[float, str]:
    # Joints first: where a shape variable's box is its joint's range, the tie names the joint.
    candidates = [(rec["margin"], "joint", rec) for rec in joints if rec["margin"] is not None]
    candidates += [(rec["margin"], "shape", rec) for rec in shape if rec["margin"] is not None]
    if not candidates:
        return float("inf"), "no limits"
    margin, kind, rec = min(candidates, key=lambda c: c[0])
    if kind == "joint":
        text = excursion_text(rec) if margin < 0 else f"{rec['joint']} comes within {margin:.4g} {rec['unit']} of its {rec['side']} limit"
        moved = f", moved by {', '.join(rec['moved_by'])}" if rec["kind"] == "coupled" else ""
        return margin, f"{text} at phase {rec['phase']:.3f} rad ({rec['kind']} joint{moved})"
    value = rec["max"] if rec["side"] == "upper" else rec["min"]
    limit = rec[rec["side"]]
    if margin < 0:
        text = f"shape variable {rec['variable']} reaches {value:.4g} rad, {'above' if rec['side'] == 'upper' else 'below'} its {rec['side']} limit {limit:.4g} rad"
    else:
        text = f"shape variable {rec['variable']} comes within {margin:.4g} rad of its {rec['side']} limit"
    return margin, f"{text} at phase {rec['phase']:.3f} rad"


def overconstrained(system, samples: int = 8) -> bool:
    """The wheels leave some shape velocities unrollable (more independent nonslip constraints than the body
    has velocities, kinematic_snake_5), at shapes along the system's reference gait."""
    structure = getattr(system, "structure", None)
    if structure is None or not structure.kinematic:
        return False
    from ..optimization.gait_library import reference_gait

    data = system.evaluate(reference_gait(system)(uniform_phases(samples)), derivatives=False, check_limits=False)
    if data.feasible_projector is None:
        return False
    return bool(np.abs(data.feasible_projector - np.eye(system.n)[None]).max() > 1e-9)


def rolling_slip(system, gait, samples: int = ROLLING_SAMPLES) -> Optional[Tuple[float, float]]:
    """(largest share of |r_dot| outside the rolling directions, its phase), or None if the system has no
    such directions (all but overconstrained wheeled robots)."""
    structure = getattr(system, "structure", None)
    if structure is None or not structure.kinematic:
        return None
    phases = uniform_phases(samples)
    data = system.evaluate(gait(phases), derivatives=False, check_limits=False)
    if data.feasible_projector is None:
        return None
    r_dot = gait(phases, 1)
    across = r_dot - np.einsum("pij,pj->pi", data.feasible_projector, r_dot)
    share = np.linalg.norm(across, axis=1) / np.maximum(np.linalg.norm(r_dot, axis=1), 1e-300)
    k = int(np.argmax(share))
    return float(share[k]), float(phases[k])


def slip_text(system, slip: Tuple[float, float]) -> str:
    wheels = len(system.W)
    return (f"wheels slip: {system.name} has {wheels} nonslip wheels for {len(system.structure.solved)} body velocities, so its shape may move "
            f"only in the directions that keep every wheel rolling; this gait moves {slip[0]:.1%} of its shape "
            f"velocity across them at phase {slip[1]:.3f} rad (the prediction projects that part away; a robot on "
            f"these wheels would slip or stall)")


def check_gait(system, gait, period: Optional[float] = None, collision: Optional[CollisionModel] = None,
               distance_samples: int = DISTANCE_SAMPLES, torque_samples: int = TORQUE_SAMPLES) -> FeasibilityReport:
    """Feasibility of ``gait`` on ``system`` at ``period`` [s] (default: at the shortest feasible period)."""
    if period is not None and not period > 0:
        raise UserError(f"--period {period}: give a positive period in seconds")
    violations = []
    shape_margins, joint_margins = range_margins(system, gait)
    margin, margin_where = _worst_margin(shape_margins, joint_margins)
    if margin < -LIMIT_SLACK:
        violations.append(f"joint limits: {margin_where}")
    singular = singular_distance(system, gait)
    near_singular = singular is not None and singular["distance"] < singular["limit"] * (1 - VERIFY_SLACK)
    if near_singular:
        violations.append(f"singular shapes: the gait comes within {singular['distance']:.3g} of the shapes where its "
                          f"constraints lose rank (limit {singular['limit']:g}) at phase {singular['phase']:.3f} rad, "
                          f"shape {np.round(singular['shape'], 4).tolist()}")
    slip = rolling_slip(system, gait)
    if slip is not None and slip[0] > ROLLING_TOLERANCE:
        violations.append(slip_text(system, slip))
    collision = collision or CollisionModel(system)
    pair_margins = []
    if collision.num_pairs:
        (dist, pair, phase), pair_margins = distances_over_cycle(collision, gait, distance_samples)
        if dist < -CONTACT_TOLERANCE:
            violations.append(f"self-collision: {pair[0]} and {pair[1]} penetrate by {-dist * 1000:.3g} mm "
                              f"(min_distance {dist:.4g} m at phase {phase:.3f} rad)")
    else:
        dist, pair, phase = None, None, None
    effort, speed = actuator_limits(system)
    torque1, residual, peak1 = None, None, None
    if np.isfinite(effort).any() and system.metric_kind == "inertial":
        dyn = FreeFallDynamics(system)
        tau, tau_r = dyn.generalized_forces(gait, uniform_phases(torque_samples))
        limited = np.isfinite(effort)
        torque1 = float((np.abs(tau_r[:, limited]) / effort[limited]).max())
        peak1 = np.abs(tau_r).max(axis=0)
        residual = float(np.abs(dyn.base_residual).max() / max(np.abs(tau).max(), 1e-300))
    velocity1, speed_peak1 = None, None
    driven = np.flatnonzero(np.abs(system.S_v).sum(axis=1) > 0)
    limited_v = driven[np.isfinite(speed[driven])]
    if len(limited_v):
        qd = gait(uniform_phases(LIMIT_SAMPLES), 1) @ system.S_v.T  # (M, nv) at unit rate
        speed_peak1 = np.abs(qd[:, limited_v]).max(axis=0)
        velocity1 = float((speed_peak1 / speed[limited_v]).max())
    kinematic_ok = not violations
    # Shortest period: torque ~ (2 pi / T)^2, speed ~ 2 pi / T.
    needs = [np.sqrt(torque1) if torque1 is not None else 0.0, velocity1 if velocity1 is not None else 0.0]
    shortest = 2 * np.pi * max(needs) if (torque1 is not None or velocity1 is not None) else None
    if not kinematic_ok:
        shortest_report = None
    else:
        shortest_report = shortest
    T = period if period is not None else shortest
    torque_ratio = torque1 * (2 * np.pi / T) ** 2 if (torque1 is not None and T) else None
    velocity_ratio = velocity1 * (2 * np.pi / T) if (velocity1 is not None and T) else None
    if torque_ratio is not None and torque_ratio > 1 + RATIO_TOLERANCE:
        k = int(np.argmax(np.where(np.isfinite(effort), peak1 / np.where(np.isfinite(effort), effort, 1), -1)))
        violations.append(f"torque: {system.shape_names[k]} needs {peak1[k] * (2 * np.pi / T) ** 2:.4g} N m, "
                          f"{torque_ratio:.3g} times its limit of {effort[k]:.4g} N m at period {T:.4g} s "
                          f"(shortest feasible period {shortest:.4g} s)")
    if velocity_ratio is not None and velocity_ratio > 1 + RATIO_TOLERANCE:
        fastest = velocity_joint_names(system, limited_v)[int(np.argmax(speed_peak1 / speed[limited_v]))]
        violations.append(f"speed: {fastest} moves {velocity_ratio:.3g} times its speed limit at period {T:.4g} s "
                          f"(shortest feasible period {shortest:.4g} s)")
    margins = {
        "shape_ranges": shape_margins, "joint_ranges": joint_margins,
        "torques": torque_margins(system, effort, peak1, T) if peak1 is not None else [],
        "speeds": speed_margins(system, limited_v, speed, speed_peak1, T) if speed_peak1 is not None else [],
        "distances": pair_margins}
    unit = "body lengths per second" if system.planar else "rad per second"
    heading = None
    if margin < -LIMIT_SLACK or near_singular:  # outside the limits, or at a singular shape: no displacement
        disp, rate = None, None
    else:
        try:
            net = simulate_gait(system, gait, budget=SIMULATION_BUDGET).coords  # the net turn without wrap
            disp = float(net[system.direction_index]) / (body_length(system) if system.planar else 1.0)
            rate = disp / T if T else None
            heading = travel_heading(system, net)
        except SimulationStopped as e:  # e.g. a gait that runs through a singular shape
            disp, rate = None, None
            violations.append(f"displacement: {e}")
    return FeasibilityReport(
        system=system.name, feasible=not violations, violations=violations, min_distance=dist, closest_pair=pair,
        closest_phase=phase, joint_limit_margin=margin, max_torque_ratio=torque_ratio, max_velocity_ratio=velocity_ratio,
        period=T, period_given=period is not None, shortest_period=shortest_report, displacement_per_period=disp,
        direction=system.direction, rate=rate, rate_unit=unit, torque_ratio_unit_rate=torque1,
        velocity_ratio_unit_rate=velocity1,
        peak_torques=None if peak1 is None else (peak1 * (2 * np.pi / T) ** 2 if T else peak1).tolist(),
        base_force_residual=residual, distance_pairs=collision.num_pairs,
        singular_distance=None if singular is None else singular["distance"],
        singular_limit=None if singular is None else singular["limit"], joint_limit_where=margin_where,
        margins=margins, heading=heading, rolling_slip=None if slip is None else slip[0],
        rolling_slip_phase=None if slip is None else slip[1])
