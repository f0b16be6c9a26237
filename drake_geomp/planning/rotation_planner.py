"""Plan a free-floating robot's re-orientation: cycles about each body axis, their factors solved exactly with the drift.

The plan has three segments, n_x cycles of a ``rot_x`` gait, n_y of a
``rot_y`` gait and n_z of a ``rot_z`` gait, joined by transitions (the
straight path in shape space from one gait's start to the next's; the
robot starts at the first gait's start), in the first order whose
transitions keep the robot's joint ranges and clear of self-collision. Each segment runs its gait
scaled by a signed factor (``shape_paths.signed_scaled``: the turn about
its axis is about the factor times the gait's, a negative factor runs it
backwards). The three factors are solved by scipy's trust-region least
squares so that the predicted orientation at the plan's time, integrated
over real time with the momentum's drift (``drift_prediction``), is the
goal to ``PLAN_TOLERANCE``: three equations, three unknowns, the
segments' other turns, the transitions and the drift all accounted for.

Timing: every cycle lasts ``period`` (default 1 s) and a transition half
of it. With a time T the goal is for T: when the cycles end earlier the
last shape is held (drifting) until T; when they do not fit, the period
shrinks so that they end at T. A factor is kept within 1 (no cycle larger
than its gait, which was checked at its size); a segment that needs more
gets more cycles. The schedule is then checked against the robot's
limits (``plan_limits``); when a torque or a speed breaks its limit, the
period is lengthened (within T) and the plan solved again, and a plan
that breaks them at the longest period T allows is refused.
"""

from __future__ import annotations

import dataclasses as dc
import itertools
import math
from typing import Optional

import numpy as np
from scipy.optimize import least_squares

from ..errors import UserError
from ..geometry.lie_groups import SO3
from ..mechanics.momentum_drift import check_conserved_momentum, initial_momentum
from .drift_prediction import DriftPredictor
from .plan_limits import path_violations, schedule_limits
from .plan_model import cycle_pieces
from .planner import box_factor
from .rotation_plan import RotationPlan
from .rotation_primitives import AXES, RotationPrimitives, measure_rotation
from .shape_paths import Transition, phase_shifted, signed_scaled

PLAN_TOLERANCE = 1e-8  # [rad] the predicted orientation's distance from the goal
MAX_FACTOR = 1.0
# Inside the solve a factor may go this far (a plan that needs more than MAX_FACTOR gets more cycles).
SOLVE_FACTOR = 1.5
SOLVE_EVALUATIONS = 60  # on the coarse prediction
REFINE_EVALUATIONS = 12  # then on the plan's own
TRANSITION_FRACTION = 0.5
DEFAULT_PERIOD = 1.0
MAX_CYCLES = 40  # per segment
# The scaled copies a base gait is checked at (run backwards it passes the same shapes), and the
# starting phases tried for it.
FACTOR_GRID, START_PHASES = tuple(np.linspace(0.05, 1.0, 20)), 4
# A period lengthened for the limits grows by this factor at a time, at most this many times.
PERIOD_GROWTH, PERIOD_TRIES = 1.3, 6


@dc.dataclass
class RotationRequest:
    goal: np.ndarray  # (3, 3) orientation of the body frame in the frame the plan starts in
    momentum: Optional[np.ndarray] = None  # (3,) angular momentum about the centre of mass, start frame
    # Or (3,) [rad/s] the body frame's angular velocity at the start, in the body frame: the momentum is
    # then the plant's at the plan's first shape, at rest (``momentum_drift.initial_momentum``).
    angular_velocity: Optional[np.ndarray] = None
    time: Optional[float] = None  # [s] the time the goal is for; default: the cycles' end
    period: float = DEFAULT_PERIOD
    start_rotation: Optional[np.ndarray] = None  # default identity
    start_shape: Optional[np.ndarray] = None  # default: the first gait's start
    attempts: int = 8
    check_limits: bool = True


def goal_rotation(rx: float, ry: float, rz: float) -> np.ndarray:
    return SO3.exp(np.array([rx, ry, rz], float))


class _Layout:
    """The pieces of given bases, counts and period for any factors; their transitions' count."""

    def __init__(self, bases, counts, period, start_shape):
        self.bases, self.counts, self.period = list(bases), list(counts), float(period)
        self.start_shape = start_shape
        probe = self.pieces(np.zeros(len(self.bases)))
        self.transitions = sum(1 for p in probe if p.kind == "transition")

    def pieces(self, factors):
        gaits = [signed_scaled(b.gait, float(f)) for b, f in zip(self.bases, factors)]
        shape = gaits[0](0.0) if self.start_shape is None else self.start_shape
        return cycle_pieces(gaits, self.counts, [b.axis for b in self.bases], self.period,
                            TRANSITION_FRACTION * self.period, shape)

    @property
    def duration(self) -> float:
        return self.period * (sum(self.counts) + TRANSITION_FRACTION * self.transitions)


def _fit_period(request, counts, transitions, period):
    """The period of the cycles: ``period``, shortened so that they end by the request's time."""
    if request.time is None:
        return period
    return min(period, request.time / (sum(counts) + TRANSITION_FRACTION * transitions))


class _Solver:
    def __init__(self, system, predictor, request):
        self.system, self.predictor, self.request = system, predictor, request
        self.coarse = predictor.coarse()
        self.goal = np.asarray(request.goal, float)
        self.R0 = np.eye(3) if request.start_rotation is None else np.asarray(request.start_rotation, float)
        self.start = None if request.start_shape is None else np.asarray(request.start_shape, float)

    def layout(self, bases, counts, period):
        lay = _Layout(bases, counts, period, self.start)
        lay.period = _fit_period(self.request, counts, lay.transitions, period)
        return lay

    def until(self, lay):
        return lay.duration if self.request.time is None else max(self.request.time, lay.duration)

    def final(self, lay, factors):
        return self.predictor.final(lay.pieces(factors), self.R0, self.until(lay))

    def needed(self, lay):
        """The turn about each axis the gaits must add to what the transitions and the drift do."""
        return SO3.log(self.final(lay, np.zeros(len(lay.bases))).T @ self.goal)

    def fit(self, lay, guess, limits, coarse: bool = True):
        """The factors within ``limits`` nearest to the goal: least squares on the coarse prediction (half the
        steps: each evaluation samples new paths), then on the plan's own from there. A solve stops at the
        first factors whose residual is within a hundredth of ``PLAN_TOLERANCE`` (a finite-difference
        step's evaluation counts too: its factors are a solution as good as any)."""
        f0 = np.clip(guess, -limits * (1 - 1e-9), limits * (1 - 1e-9))
        stages = ((self.coarse, SOLVE_EVALUATIONS),) if coarse else ()
        for predictor, evaluations in stages + ((self.predictor, REFINE_EVALUATIONS),):
            f0, miss = _least_squares(lambda z, p=predictor: SO3.log(self.goal.T @ p.final(
                lay.pieces(z), self.R0, self.until(lay))), f0, limits, evaluations)
        return f0, miss


class _Reached(Exception):
    def __init__(self, z, miss):
        super().__init__()
        self.z, self.miss = z, miss


def _least_squares(residual, f0, limits, evaluations):
    """(factors, |residual|): scipy's trust-region least squares, stopped early once within tolerance."""

    def fun(z):
        r = residual(z)
        miss = float(np.linalg.norm(r))
        if miss < 1e-2 * PLAN_TOLERANCE:
            raise _Reached(np.array(z, float), miss)
        return r

    try:
        fit = least_squares(fun, f0, bounds=(-limits, limits), method="trf", x_scale=np.maximum(np.abs(f0), 1e-2),
                            xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=evaluations)
    except _Reached as done:
        return done.z, done.miss
    return fit.x, float(np.linalg.norm(fit.fun))


def _counts(values, bases):
    return [int(min(MAX_CYCLES, max(1, math.ceil(abs(v) / b.step - 1e-9)))) for v, b in zip(values, bases)]


def _solve_counts(solver, bases, period, progress):
    """(layout, factors, miss) of the fewest cycles whose factors reach the goal within 1, or the closest tried."""
    lay = solver.layout(bases, [1, 1, 1], period)
    counts = _counts(solver.needed(lay), bases)
    lay = solver.layout(bases, counts, period)
    values = solver.needed(lay)  # again at the counts' timing
    counts = _counts(values, bases)
    clean = np.array([clean_factor(solver.system, b.gait, solver.request.check_limits) for b in bases])
    # A factor up to SOLVE_FACTOR where the gait's own size is its only limit.
    limits = np.where(clean >= MAX_FACTOR, [min(SOLVE_FACTOR, box_factor(solver.system, b.gait)) for b in bases],
                      clean)
    best, seen = None, set()
    for _ in range(solver.request.attempts):
        seen.add(tuple(counts))
        lay = solver.layout(bases, counts, period)
        guess = np.array([v / (n * b.step) for v, n, b in zip(values, counts, bases)])
        factors, miss = solver.fit(lay, guess, limits)
        ok = miss < PLAN_TOLERANCE and np.all(np.abs(factors) <= np.minimum(clean, MAX_FACTOR) * (1 + 1e-12))
        if best is None or (ok and not best[3]) or (ok == best[3] and miss < best[2]):
            best = (lay, factors, miss, ok)
        if ok:
            break
        at_limit = np.abs(factors) >= np.minimum(clean, MAX_FACTOR) * (1 - 1e-6)
        values = factors * np.array(counts) * np.array([b.step for b in bases])
        new = [min(MAX_CYCLES, c + max(1, c // 2)) if hit else c for c, hit in zip(counts, at_limit)]
        if tuple(new) in seen:
            new = [min(MAX_CYCLES, c + 1) for c in new]
        if tuple(new) in seen:
            break
        counts = new
        if progress:
            progress(f"  cycles per axis now {dict(zip(AXES, counts))} (closest miss {miss:.3g} rad)")
    return best


def plan_rotation(system, prims: RotationPrimitives, request: RotationRequest, predictor: DriftPredictor = None,
                  progress=None) -> RotationPlan:
    """The plan that reaches ``request.goal`` at its time in the prediction (see the module's doc)."""
    if system.config.group != "SO3":
        raise UserError(f"{system.name}: rotation plans are for free-floating SO(3) robots; its group is "
                        f"{system.config.group}: give --goal x,y,theta")
    prims.check(system.name)
    goal = np.asarray(request.goal, float)
    if goal.shape != (3, 3) or not np.all(np.isfinite(goal)):
        raise UserError(f"{system.name}: the goal rotation is not a finite rotation")
    if request.time is not None and not (request.time > 0 and math.isfinite(request.time)):
        raise UserError(f"--time {request.time}: give a positive number of seconds")
    if not (request.period > 0 and math.isfinite(request.period)):
        raise UserError(f"period {request.period}: give a positive number of seconds")
    bases = _ordered(system, [_base(system, prims, axis, request.check_limits) for axis in AXES],
                     request.start_shape, request.check_limits)
    momentum = request.momentum
    if request.angular_velocity is not None:
        if momentum is not None:
            raise UserError("give the start's angular velocity or its momentum, not both")
        check_conserved_momentum(system, "--initial-angular-velocity")
        shape = bases[0].gait(0.0) if request.start_shape is None else request.start_shape
        momentum = initial_momentum(system, shape, np.zeros(system.n), request.angular_velocity).pi
    predictor = (predictor or DriftPredictor(system, momentum)).with_momentum(momentum)
    solver = _Solver(system, predictor, request)
    period, tried = request.period, []
    for _ in range(PERIOD_TRIES):
        lay, factors, miss, ok = _solve_counts(solver, bases, period, progress)
        if not ok:
            break
        plan = _plan(system, solver, lay, factors)
        if not request.check_limits:
            return plan
        plan.limits = schedule_limits(system, plan)
        if plan.limits["holds"]:
            return plan
        if plan.limits["path_violations"]:
            raise UserError(f"{system.name}: the plan's shape path breaks the robot's limits, whatever its period: "
                            f"{'; '.join(plan.limits['path_violations'])}; give gaits that keep them (--gaits "
                            "AXIS=GAIT.json), or a nearer goal")
        tried.append((lay.period, plan.limits["violations"][0]))
        longest = None if request.time is None else request.time / (
            sum(lay.counts) + TRANSITION_FRACTION * lay.transitions)
        if longest is not None and lay.period >= longest * (1 - 1e-9):
            raise UserError(f"{system.name}: no plan reaches the goal within --time {request.time:g} s inside the "
                            f"robot's limits: it needs {sum(lay.counts)} cycles, a period of {lay.period:.3g} s, at "
                            f"which {plan.limits['violations'][0]}; give a longer --time or a nearer goal")
        period = lay.period * PERIOD_GROWTH if longest is None else min(longest, lay.period * PERIOD_GROWTH)
        if progress:
            progress(f"  at a period of {lay.period:.3g} s {plan.limits['violations'][0]}: trying {period:.3g} s")
    else:
        raise UserError(f"{system.name}: no plan within the robot's limits up to a period of {tried[-1][0]:.3g} s: "
                        f"{tried[-1][1]}")
    rv = np.round(SO3.log(goal), 6).tolist()
    within = f" within --time {request.time:g} s" if request.time is not None else ""
    raise UserError(f"{system.name}: no plan reaches the goal rotation {rv}{within} with these gaits (the closest, "
                    f"{sum(lay.counts)} cycles at a period of {lay.period:.3g} s, misses it by {miss:.3g} rad with "
                    f"the factors at their limit of {MAX_FACTOR:g}); give a longer --time, gaits that turn further "
                    "per cycle, or a nearer goal")


def clean_factor(system, gait, check: bool = True) -> float:
    """The largest factor f <= 1 such that every copy ``signed_scaled(gait, +-g)``, g on a grid up to f, keeps
    the joint ranges and clear of self-collision (a loop shrunk about its start passes shapes the loop
    itself does not: Cassie's legs cross in some); its shape box's limit too (``planner.box_factor``)."""
    limit = min(MAX_FACTOR, box_factor(system, gait))
    if not check:
        return limit
    key = b"clean_factor" + gait.a0.tobytes() + gait.a.tobytes() + gait.b.tobytes()
    cache = system.model_cache.setdefault("rotation_clean_factor", {})
    if key not in cache:
        best = 0.0
        for f in FACTOR_GRID:
            if f > limit or path_violations(system, [signed_scaled(gait, f)]):
                break
            best = f
        cache[key] = best
    return min(limit, cache[key])


def _base(system, prims, axis, check):
    """The axis' gait of least cost per turn whose scaled copies keep the limits up to the largest factor,
    among those at their own start and started at ``START_PHASES`` other phases (``clean_factor``)."""
    options = []
    for p in sorted(prims.of(axis), key=lambda p: p.cost / p.step):
        for k in range(START_PHASES if check else 1):
            phase = 2 * math.pi * k / START_PHASES
            base = p if not k else measure_rotation(system, axis, phase_shifted(p.gait, phase),
                                                    f"{p.source} (from phase {phase:.3f})")
            f = clean_factor(system, base.gait, check)
            if f >= MAX_FACTOR:
                return base
            options.append((f * base.step / base.cost, base))
    return max(options, key=lambda o: o[0])[1]


def _ordered(system, bases, start_shape, check):
    """The segments in the first order (x, y, z, then the other permutations) whose transitions, straight
    paths between the gaits' starts, keep the joint ranges and clear of self-collision; x, y, z if none does."""
    if not check:
        return bases
    for order in itertools.permutations(range(len(bases))):
        ordered = [bases[i] for i in order]
        starts = ([] if start_shape is None else [np.asarray(start_shape, float)]) + [b.gait(0.0) for b in ordered]
        paths = [Transition(a, b) for a, b in zip(starts, starts[1:]) if np.linalg.norm(a - b) > 1e-12]
        if not paths or not path_violations(system, paths):
            return ordered
    return bases


def _plan(system, solver, lay, factors) -> RotationPlan:
    pieces = lay.pieces(factors)
    plan = RotationPlan(system.name, solver.goal, pieces, pieces[0].path(0.0), solver.until(lay), lay.period,
                        None if solver.predictor.momentum is None else solver.predictor.momentum.copy(),
                        solver.R0)
    plan.structure = [(b, float(f), int(n)) for b, f, n in zip(lay.bases, factors, lay.counts)]
    plan.timed = solver.request.time is not None
    plan.notes += [f"{b.axis} segment: {n} cycles of {b.source} scaled by {f:+.6g}"
                   for b, f, n in plan.structure]
    return plan.predict(solver.predictor)


def resolve_rotation_rest(system, plan: RotationPlan, structure, start_shape, start_rotation, momentum, time_left,
                          predictor: DriftPredictor) -> Optional[RotationPlan]:
    """The rest of a plan re-solved from the measured orientation and momentum: the same gaits, the cycles
    left of each (segments already run have none), the factors fitted again within 1 for the goal at the
    plan's time (``time_left`` [s] from now). None when no cycle is left."""
    live = [(b, f, n) for b, f, n in structure if n > 0]
    if not live:
        return None
    bases, counts = [b for b, _, _ in live], [n for _, _, n in live]
    request = RotationRequest(plan.goal, momentum=momentum, time=max(time_left, 1e-6), period=plan.period,
                              start_rotation=start_rotation, start_shape=start_shape)
    solver = _Solver(system, predictor.with_momentum(momentum), request)
    lay = _Layout(bases, counts, plan.period, np.asarray(start_shape, float))
    lay.period = _fit_period(request, counts, lay.transitions, plan.period)
    limits = np.array([clean_factor(system, b.gait) for b in bases])
    factors, _ = solver.fit(lay, np.array([f for _, f, _ in live]), limits, coarse=False)
    return _plan(system, solver, lay, factors)

