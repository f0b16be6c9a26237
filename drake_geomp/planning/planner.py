"""Plan a planar robot's motion to a goal pose: turn, go, turn, with every segment's cycle size solved exactly.

The plan has three segments: n1 cycles of a turning gait, n2 of a forward
gait, n3 of a turning gait again. All gaits start at one shape, the anchor
(``primitives.anchored``), so the segments follow one another with no
transition (a transition, the straight path between two shapes, is run
only to bring the robot to the anchor when it starts elsewhere). The
counts are the fewest cycles of each kind's cheapest gait (least cost per
step) that cover the segment. Each segment runs its gait scaled by a
signed factor (``signed_scaled``: the step is about the factor times the
gait's; a negative factor runs it backwards: a right turn, a step back).
The three factors are solved by a trust-region Newton method so that the
plan's predicted final pose, composed exactly from every cycle in the body
frame, is the goal: three equations, three unknowns. The turning and
forward gaits do more than turn and go (a turn also moves the body, a step
also turns it a little); the solve takes all of it into account.

A factor is kept within 1: no cycle is larger than the gait it comes from,
which was checked at its size (joint limits, singular shapes). When a
segment needs more, it gets more cycles and the solve runs again; at the
end each segment may swap to the family member nearest its step per cycle
when that is cheaper.
"""

from __future__ import annotations

import dataclasses as dc
import math
from typing import Optional

import numpy as np
from scipy.optimize import least_squares

from ..errors import UserError
from ..geometry.displacement import integrate_samples, sample_gait
from ..geometry.lie_groups import SE2
from ..optimization.singular_shapes import VERIFY_SLACK, singular_distance
from .plan_limits import RATIO_SLACK, has_rate_limits, schedule_limits
from .plan_model import Plan, cycle_pieces, piece_motion
from .primitives import PrimitiveSet
from .shape_paths import Transition, signed_scaled

# The solve has converged when the final pose is within this of the goal
# (position relative to max(distance, 1 body length), heading in rad).
PLAN_TOLERANCE = 1e-8
SOLVE_EVALUATIONS = 160
# The largest factor a cycle may be scaled by (its gait's own size).
MAX_FACTOR = 1.0
# Inside the solve a factor may go this far (a plan that needs more than
# MAX_FACTOR gets more cycles afterwards).
SOLVE_FACTOR = 6.0
# Magnus steps per piece inside the solve (the final prediction uses PLAN_STEPS).
SOLVE_STEPS = 48
# A transition lasts this share of a cycle's period.
TRANSITION_FRACTION = 0.5
DEFAULT_PERIOD = 1.0
_LABEL = {"theta": "turn", "x": "go"}


def wrap(angle: float) -> float:
    return float((angle + math.pi) % (2 * math.pi) - math.pi)


def goal_pose(x: float, y: float, theta: float) -> np.ndarray:
    return SE2.from_coords([x, y, theta])


@dc.dataclass
class PlanRequest:
    goal: np.ndarray  # (3, 3) in the frame the plan starts in
    start_shape: Optional[np.ndarray] = None  # default: the anchor, where every gait starts
    time: Optional[float] = None  # total duration [s]; default DEFAULT_PERIOD per cycle
    period: float = DEFAULT_PERIOD
    attempts: int = 10  # cycle counts tried before giving up


def _segments(prims: PrimitiveSet, goal: np.ndarray):
    """(turn1, distance, turn2, backwards): the turn-go-turn split of the goal, before the solve."""
    x, y, theta = SE2.to_coords(goal)
    d = math.hypot(x, y)
    psi = prims.best("x").heading
    best = None
    for backwards in (False, True):
        t1 = wrap(math.atan2(y, x) - psi - (math.pi if backwards else 0.0)) if d > 1e-12 else 0.0
        t2 = wrap(theta - t1)
        score = abs(t1) + abs(t2)
        if best is None or score < best[0] - 1e-12:
            best = (score, t1, d, t2, backwards)
    return best[1:]


def _build(bases, factors, counts, start_shape, period):
    """The pieces and the shape they start at (the first gait's start unless ``start_shape``)."""
    gaits = [signed_scaled(b.gait, f) for b, f in zip(bases, factors)]
    shape = gaits[0](0.0) if start_shape is None else start_shape
    labels = [_LABEL[b.kind] for b in bases]
    return cycle_pieces(gaits, counts, labels, period, TRANSITION_FRACTION * period, shape), shape


class _CycleCache:
    """One cycle's displacement for each path a solve has met: a finite-difference column changes one
    segment's gait, and the other segments' cycles are the same as before."""

    def __init__(self, system, steps: int = SOLVE_STEPS, size: int = 256):
        self.system, self.steps, self.size, self._memo = system, steps, size, {}

    @staticmethod
    def _key(path) -> bytes:
        if isinstance(path, Transition):
            return b"t" + np.asarray(path.start, float).tobytes() + np.asarray(path.end, float).tobytes()
        return b"g" + path.a0.tobytes() + path.a.tobytes() + path.b.tobytes()

    def __call__(self, path) -> np.ndarray:
        key = self._key(path)
        h = self._memo.get(key)
        if h is None:
            if len(self._memo) >= self.size:
                self._memo.clear()
            h = self._memo[key] = integrate_samples(self.system.group, sample_gait(self.system, path, self.steps))
        return h


def _final(system, pieces, cache=None):
    """The pose the pieces end at (their displacements composed; no path kept)."""
    cache = cache or _CycleCache(system)
    g = np.eye(3)
    for p in pieces:
        g = g @ np.linalg.matrix_power(cache(p.path), p.repeats)
    return g


def _residual(goal, g, scale):
    d = SE2.to_coords(np.linalg.solve(goal, g))
    return np.array([d[0] / scale, d[1] / scale, d[2]])


def _count(value: float, base) -> int:
    return max(1, math.ceil(abs(value) / abs(base.step) - 1e-9))


def _cost(system, bases, factors, counts, start_shape) -> float:
    pieces, _ = _build(bases, factors, counts, start_shape, 1.0)
    return float(sum(piece_motion(system, p, SOLVE_STEPS).cost for p in pieces))


def box_factor(system, gait) -> float:
    """The largest factor (``signed_scaled``: about the phase-0 shape) that keeps the gait inside the shape box."""
    start = gait(0.0)
    r = gait(np.linspace(0.0, 2 * math.pi, 2048, endpoint=False)) - start
    lo, hi = system.shape_lower - start, system.shape_upper - start
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(r > 0, hi / r, np.where(r < 0, lo / r, np.inf))
    s = float(np.min(room)) * (1 - 1e-3)
    return s * s


def _fit(system, goal, bases, guess, counts, start_shape, scale, limits, evaluations=SOLVE_EVALUATIONS):
    """The factors within ``limits`` nearest to putting the final pose on the goal (least squares)."""
    cache = _CycleCache(system)

    def res(z):
        pieces, _ = _build(bases, z, counts, start_shape, 1.0)
        return _residual(goal, _final(system, pieces, cache), scale)

    f0 = np.clip(guess, -limits * (1 - 1e-9), limits * (1 - 1e-9))
    fit = least_squares(res, f0, bounds=(-limits, limits), method="trf", x_scale=np.maximum(np.abs(f0), 1e-2),
                        xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=evaluations)
    return fit.x, float(np.max(np.abs(fit.fun)))


def _solve(system, goal, bases, values, counts, start_shape, scale):
    """(factors, solved, at_limit, miss) for these counts."""
    guess = np.array([v / (n * b.step) for v, n, b in zip(values, counts, bases)])
    limits = np.array([min(SOLVE_FACTOR, box_factor(system, b.gait)) for b in bases])
    factors, miss = _fit(system, goal, bases, guess, counts, start_shape, scale, limits)
    return factors, miss < PLAN_TOLERANCE, np.abs(factors) >= limits * (1 - 1e-6), miss


def plan_to(system, prims: PrimitiveSet, request: PlanRequest, progress=None) -> Plan:
    """The turn-go-turn plan that reaches ``request.goal`` in the prediction (see the module's doc)."""
    if not system.planar:
        raise UserError(f"{system.name}: plans are made for planar robots (SE(2)) so far; its group is "
                        f"{system.config.group}")
    prims.check(system.name)
    goal = np.asarray(request.goal, float)
    if not np.all(np.isfinite(goal)):
        raise UserError(f"{system.name}: the goal {goal.tolist()} is not a finite pose")
    x, y, theta = SE2.to_coords(goal)
    if math.hypot(x, y) < 1e-9 and abs(theta) < 1e-9:
        raise UserError(f"{system.name}: the goal is the pose the robot starts at; there is nothing to plan")
    start = None if request.start_shape is None else np.asarray(request.start_shape, float)
    t1, d, t2, backwards = _segments(prims, goal)
    scale = max(d, 1.0)
    values = (t1, -d if backwards else d, t2)
    kinds = ("theta", "x", "theta")
    best = [prims.best(k) for k in kinds]
    counts = [_count(v, b) for v, b in zip(values, best)]
    feasible, miss, seen, over = None, float("nan"), set(), math.inf
    for _ in range(request.attempts):
        seen.add(tuple(counts))
        factors, solved, at_limit, miss = _solve(system, goal, best, values, counts, start, scale)
        if solved and np.all(np.abs(factors) <= MAX_FACTOR):
            cost = _cost(system, best, factors, counts, start)
            if feasible is None or cost < feasible[0]:
                feasible = (cost, list(best), factors, list(counts))
        elif solved:  # it reaches the goal only with a cycle larger than its gait
            over = min(over, float(np.max(np.abs(factors))))
        if solved:  # the segments' values as solved: their counts of cycles no larger than the gait
            values = tuple(f * n * b.step for f, n, b in zip(factors, counts, best))
            new = [_count(v, b) for v, b in zip(values, best)]
        elif at_limit.any():
            new = [c + max(1, c // 2) if hit else c for c, hit in zip(counts, at_limit)]
        elif feasible is None:  # a local minimum that misses: one more cycle everywhere
            new = [c + 1 for c in counts]
        else:
            break
        if tuple(new) in seen:
            if feasible is not None:
                break
            new = [c + 1 for c in new]
        counts = new
        if progress:
            progress(f"  cycles per segment now {counts}")
    if feasible is None:
        why = (f"the plans tried that reach it need a cycle scaled by {over:.3g}, larger than its gait, within "
               f"{request.attempts} counts of cycles" if math.isfinite(over) else
               f"the closest plan tried misses it by {miss:.3g}")
        raise UserError(f"{system.name}: no plan reaches the goal {np.round(SE2.to_coords(goal), 6).tolist()} "
                        f"with these gaits ({why}); give gaits that move further per cycle, or a nearer goal")
    cost, bases, factors, counts = feasible
    values = tuple(f * n * b.step for f, n, b in zip(factors, counts, bases))
    # Then each segment's gait from the family member nearest its step per cycle, if that is cheaper.
    nearest = [prims.nearest(k, v / n) for k, v, n in zip(kinds, values, counts)]
    if any(a.source != b.source for a, b in zip(nearest, bases)):
        other, solved, _, _ = _solve(system, goal, nearest, values, counts, start, scale)
        if solved and np.all(np.abs(other) <= MAX_FACTOR) and _cost(system, nearest, other, counts, start) < cost:
            bases, factors = nearest, other
    period = request.period
    if request.time is not None:
        if not (request.time > 0 and math.isfinite(request.time)):
            raise UserError(f"--time {request.time}: give a positive number of seconds")
        transitions = len(_build(bases, factors, counts, start, 1.0)[0]) - sum(1 for n in counts if n)
        period = request.time / (sum(counts) + TRANSITION_FRACTION * transitions)
    plan = _plan(system, goal, bases, factors, counts, start, period)
    _check_transitions(system, plan)
    if not has_rate_limits(system):
        return plan
    # The motors' torques and the joints' speeds grow as the rate (a drag robot's torque M r_dot is linear in
    # it): a plan that breaks one by a ratio q needs a period q times longer, or is refused within --time.
    plan.limits = schedule_limits(system, plan, collision=False)
    ratio = max((q for q in (plan.limits["torque_ratio"], plan.limits["speed_ratio"]) if q is not None), default=0.0)
    if ratio <= 1 + RATIO_SLACK:
        return plan
    broken = plan.limits["rate_violations"][0]
    if request.time is not None:
        raise UserError(f"{system.name}: no plan reaches the goal within --time {request.time:g} s inside the "
                        f"robot's limits: it needs {plan.cycles} cycles, a period of {period:.3g} s, at which "
                        f"{broken}; give --time {request.time * ratio * (1 + RATIO_SLACK):.4g} or more, or a nearer "
                        "goal")
    longer = period * ratio * (1 + RATIO_SLACK)
    plan = _plan(system, goal, bases, factors, counts, start, longer)
    plan.limits = schedule_limits(system, plan, collision=False)
    plan.notes.append(f"period {longer:.4g} s, not {period:g} s: at {period:g} s {broken}")
    return plan


def _check_transitions(system, plan) -> None:
    """Refuse a plan whose transition between two gaits passes the singular shapes (within the optimiser's
    distance from them), where the connection, and so the prediction, fails: kinematic_snake_3's forward
    and turning gaits lie on the two sides of the shapes where its axles meet, and every transition joining
    them crossed them (its plans, predicted through them, missed in Drake by most of their distance)."""
    for piece in plan.pieces:
        if piece.kind != "transition":
            continue
        near = singular_distance(system, piece.path)
        if near is not None and near["distance"] < near["limit"] * (1 - VERIFY_SLACK):
            raise UserError(f"{system.name}: no plan with these gaits: the transition {piece.label} passes within "
                            f"{near['distance']:.3g} of the shapes where the constraints lose rank (the gaits keep "
                            f"{near['limit']:g}), at {np.round(near['shape'], 4).tolist()}, where the prediction "
                            "fails; give forward and turning gaits that a path clear of those shapes joins "
                            "(--gaits KIND=GAIT.json)")


def _plan(system, goal, bases, factors, counts, start_shape, period) -> Plan:
    pieces, shape = _build(bases, factors, counts, start_shape, period)
    plan = Plan(system.name, goal, pieces, shape)
    plan.structure = [(b, float(f), int(n)) for b, f, n in zip(bases, factors, counts)]
    plan.period = period
    plan.notes += [f"{_LABEL[b.kind]} segment: {n} cycles of {b.source} scaled by {f:+.6g}"
                   for n, b, f in zip(counts, bases, factors) if n]
    return plan.predict(system)


def resolve_rest(system, goal, structure, start_shape, period) -> Plan:
    """The rest of a plan re-solved from where the robot is: the same gaits and cycle counts (segments
    already run have none left), their factors the least-squares fit to ``goal`` within 1 (a plan
    reduced to fewer than three segments can only come near the goal)."""
    live = [(b, f, n) for b, f, n in structure if n > 0]
    bases, counts = [b for b, _, _ in live], [n for _, _, n in live]
    scale = max(float(np.hypot(goal[0, 2], goal[1, 2])), 1.0)
    limits = np.array([min(MAX_FACTOR, box_factor(system, b.gait)) for b in bases])
    factors, _ = _fit(system, goal, bases, np.array([f for _, f, _ in live]), counts,
                      np.asarray(start_shape, float), scale, limits, evaluations=30)
    return _plan(system, goal, bases, factors, counts, np.asarray(start_shape, float), period)
