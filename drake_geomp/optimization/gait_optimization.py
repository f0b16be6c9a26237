"""Geometric gait optimisation: rounds of (solve the optimal coordinates, optimise the gait).

Variables: the gait's free Fourier coefficients (``gait_parametrization``;
symmetry pairs declared in the system file tie followers to leaders).
Objective (``gait_objectives``): the efficiency in a chosen direction, the
displacement measured in the optimal coordinates of the gait, by default
the exact displacement (6th-order Magnus), or the paper's cBVI estimate
with ``objective="cbvi"``; both with exact analytic gradients.

Each round (``gait_program.GaitRound``) holds the optimal coordinates
fixed, or re-solves them at every evaluation. The exact displacement
depends on them only through the frame at the gait's start, beta(r0), and
the exact derivative of that frame for re-solved coordinates
(``geometry.coordinate_sensitivity``) enters the gradient: a round that
re-solves them is an ordinary smooth problem in the gait's own
coordinates, which SNOPT solves to its optimality tolerance. By default
("hybrid") one round with the coordinates of the starting gait fixed
(cheaper evaluations) brings the gait near the optimum; rounds in its own
coordinates follow until the efficiency changes by less than
``round_tolerance``, and only such a round settles the run. The cBVI
objective has no such derivative: up to ``fixed_rounds`` fixed rounds come
first, and a round that re-solves its coordinates keeps its best point
that meets the constraints there.

The result is then checked as it is reported (``verify_gait``): in the
final gait's own optimal coordinates, the band on the other directions, the
joint limits over the whole cycle and, for the cBVI objective, the
agreement of the estimate with the exact displacement. A result that breaks
one is never "solved": ``outcome`` says "constraint violated" and
``violations`` says which constraint and by how much.

Ctrl-C and SIGTERM (``interruption``), and the time limit, stop the solver
at its next evaluation; the best feasible gait evaluated so far is kept.
"""


import dataclasses as dc
from typing import Callable, Dict, List, Optional

import numpy as np

from ..blas_threads import single_threaded_blas
from ..errors import GaitError, SingularConnectionError, UserError
from ..geometry.coordinate_optimization import CoordinateChange, IdentityCoordinates, optimize_coordinates
from ..geometry.displacement import check_usable_gait
from ..geometry.gait import Gait, symmetric, uniform_phases
from ..geometry.gait_parametrization import FourierParametrization
from ..mechanics.actuator_limits import with_joint_limit
from ..mechanics.joint_ranges import excursion_text
from ..mechanics.system_config import direction_index
from .direction_reach import check_direction_open
from .executable_constraints import constraint_period, executable_blocks, executable_violations
from .gait_objectives import OBJECTIVES, CbviEfficiency, ExactEfficiency
from .gait_program import HALF_TURN, HARD_BLOCKS, SOLVERS, EvaluationLog, GaitRound, band_ratios
from .interruption import INTERRUPTED, StopRequest, active_stop, stop_on_signals
from .singular_shapes import singular_block, singular_violation
from .step_goal import StepGoal, scaled_to_step, step_goal

COORDINATE_UPDATES = ("round", "evaluation", "hybrid")
SNOPT_QP_SOLVERS = ("QN", "Cholesky", "CG")
LIMIT_ROWS = ("active", "all")
# A round whose result, measured in its own coordinates, loses more than
# this fraction of the previous round's efficiency is discarded.
ROUND_LOSS_TOLERANCE = 1e-3
# Outcomes of a run.
SOLVED = "solved"
VIOLATED = "constraint violated"
NOT_CONVERGED = "not converged"
# A gait whose efficiency is below this does not move forward: it returns the body where it
# started (for instance, a loop folded onto a line), a stationary point of the efficiency with
# every displacement zero, where the band's ratios say nothing. Efficiencies of moving gaits
# are many orders above it in every unit the systems use.
STANDING_STILL = 1e-9


@dc.dataclass
class GaitOptimizationOptions:
    # snopt or ipopt.
    solver: str = "snopt"
    # Iteration cap of each solver round (SNOPT major / IPOPT iterations).
    max_iterations: int = 300
    # Displacement in the objective: "exact" (6th-order Magnus, measured in
    # the gait's optimal coordinates) or "cbvi" (the paper's geometric
    # estimate in those coordinates). Both with exact analytic gradients.
    objective: str = "exact"
    # When the optimal coordinates are re-solved: "hybrid" (first rounds with
    # them fixed, each from the last one's gait: one with the exact
    # objective, up to fixed_rounds with the cBVI; later rounds re-solve them
    # at every evaluation, so that the objective and the band are those of
    # each gait's own coordinates), "evaluation" (every round, the paper's
    # scheme), or "round" (once per round, fixed within it). Re-solved, the
    # exact objective's gradient carries how they turn the start frame; the
    # cBVI's holds them fixed, so such a round runs at most live_iterations
    # major iterations and keeps its best feasible point.
    coordinates_update: str = "hybrid"
    # Later rounds may move each decision variable by at most this fraction
    # of the largest one (0: no bound).
    trust_region: float = 0.0
    # Major iterations of a round that re-solves the coordinates at every
    # evaluation without their derivative (the cBVI objective).
    live_iterations: int = 60
    # "hybrid" with the cBVI objective: rounds with the coordinates fixed
    # before they are re-solved at every evaluation (cheap rounds first);
    # fewer when one stops at its iteration cap. The exact objective has one.
    fixed_rounds: int = 3
    # Rounds at most; they stop early when the efficiency changes by less
    # than round_tolerance (relative) and the constraints hold in the gait's
    # own optimal coordinates.
    rounds: int = 6
    round_tolerance: float = 1e-4
    # Solver optimality tolerance.
    tolerance: float = 1e-5
    # SNOPT's QP subproblem solver: "QN" (quasi-Newton) or "Cholesky" (its
    # default; a factor of the reduced Hessian, whose cost grows fastest
    # with the number of variables; benchmarks/snopt_qp.py).
    snopt_qp_solver: str = "QN"
    # Steps per period along the gait: the exact objective takes 3 Gauss
    # points a step (6th-order Magnus: ~1e-9 relative at 24 steps on the
    # shipped systems), the cBVI objective this many uniform phases.
    line_samples: int = 24
    # Cone quadrature for the bracket term: phases x radial Gauss points.
    cone_phases: int = 48
    cone_radial: int = 6
    # Phases at which the joint limits are imposed.
    limit_samples: int = 128
    # Which of those rows the solver holds: "active" (the rows near a bound
    # at the round's start; a row the solution breaks joins and the round
    # re-solves from there, so the result meets every row) or "all".
    limit_rows: str = "active"
    # Keep the symmetry the system file declares (None or True; True fails
    # for a system that declares none) or optimise every variable freely (False).
    symmetry: Optional[bool] = None
    # Hold the other directions' displacement within a band: no net turning
    # or sideways drift, so the efficiency measures straight-line progress.
    zero_other_directions: bool = True
    # Half-width of that band, relative to the forward displacement (an
    # equality would be degenerate where symmetry already nearly cancels
    # these directions, as with Cassie's legs half a period apart).
    other_directions_band: float = 1e-2
    # The reported result may exceed the band by this fraction of it (the
    # rounds' fixed coordinates and the final gait's own differ slightly).
    band_tolerance: float = 2e-2
    # With the cBVI objective: the largest relative difference between the
    # cBVI and the exact efficiency of the result for it to count as solved.
    estimate_tolerance: float = 5e-2
    # Stop after this wall time [s] (0: no limit); the best gait is kept.
    time_limit: float = 0.0
    # Seconds between progress lines (0: silent).
    progress_every: float = 2.0
    # False: the rounds measure the objective in the original body frame
    # (identity coordinates, never re-solved); a baseline that isolates what
    # the optimal coordinates bring. The result is still reported in its own.
    optimal_coordinates: bool = True
    # Gaits a real robot can run (``executable_constraints``), each on request:
    # no self-collision, the signed distance between bodies that may collide
    # at least collision_margin [m] at collision_samples phases;
    collision_free: bool = False
    collision_margin: float = 0.0
    collision_samples: int = 64
    # motor torques and joint speeds within the model's limits at this
    # period [s] (torque_samples phases); torque_limits without a period
    # takes the initial gait's shortest feasible period;
    period: Optional[float] = None
    torque_limits: bool = False
    torque_samples: int = 32
    # every shape variable within [-joint_limit, joint_limit] [rad] as well
    # as its own limits (a real robot's joint range).
    joint_limit: Optional[float] = None
    # A fixed step (component name -> value, e.g. {"x": 0.05, "theta": 0.2}):
    # minimise the cost with the net displacement of one cycle at the step
    # (``step_goal``) instead of maximising the efficiency; the components
    # left out are held at 0 within other_directions_band of the step's size.
    step: Dict[str, float] = dc.field(default_factory=dict)


@dc.dataclass
class Violation:
    constraint: str  # "other directions band", "joint limits", "objective estimate", "self-collision", "torque limits", "speed limits"
    value: float
    limit: float
    message: str

    def to_dict(self) -> dict:
        return dc.asdict(self)


@dc.dataclass
class GaitOptimizationResult:
    gait: Gait
    efficiency_cbvi: float  # both in the gait's own optimal coordinates
    efficiency_exact: float
    displacement_exact: np.ndarray  # (3,) in those coordinates
    solver: str
    status: str  # the last round's solver status, or why it stopped
    outcome: str  # SOLVED, VIOLATED, NOT_CONVERGED, or interruption.INTERRUPTED / TIME_LIMIT
    violations: List[Violation]
    evaluations: int
    rounds: int
    wall_time_s: float
    history: List[dict]
    coordinates: Optional[CoordinateChange] = None
    # The efficiency's denominator at the gait (path length, or E1^(1/4)): what a fixed step minimises.
    cost_exact: float = float("nan")
    # The solvers' native output (SNOPT's messages), kept off the terminal.
    solver_output: List[str] = dc.field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.outcome == SOLVED


def _check_options(options: GaitOptimizationOptions) -> None:
    if options.solver not in SOLVERS:
        raise UserError(f"solver {options.solver!r} is not available; use one of {sorted(SOLVERS)}")
    solver = SOLVERS[options.solver]()
    if not (solver.available() and solver.enabled()):
        raise UserError(f"the {options.solver} solver is not available in this Drake build; use --solver ipopt")
    if options.objective not in OBJECTIVES:
        raise UserError(f"objective {options.objective!r} is unknown; use one of {list(OBJECTIVES)}")
    if options.snopt_qp_solver not in SNOPT_QP_SOLVERS:
        raise UserError(f"SNOPT QP solver {options.snopt_qp_solver!r} is unknown; use one of {list(SNOPT_QP_SOLVERS)}")
    if options.limit_rows not in LIMIT_ROWS:
        raise UserError(f"limit_rows {options.limit_rows!r} is unknown; use one of {list(LIMIT_ROWS)}")
    if options.coordinates_update not in COORDINATE_UPDATES:
        raise UserError(f"coordinates update {options.coordinates_update!r} is unknown; use one of {list(COORDINATE_UPDATES)}")


def symmetry_parametrization(system, order: int, symmetry: Optional[bool]) -> FourierParametrization:
    """The parametrization with the system's declared symmetry pairs, or none."""
    pairs = system.symmetry_pairs
    if symmetry is True and not pairs:
        raise GaitError(f"{system.name} declares no symmetry (key 'symmetry' of its system file); "
                        "optimise without it or declare the pairs")
    return FourierParametrization(system.n, order, pairs if symmetry in (None, True) else ())


def verify_gait(system, gait: Gait, k: int, options: GaitOptimizationOptions, coords: CoordinateChange | None = None):
    """The gait as it would be reported: (coords, exact Evaluation, cBVI Evaluation, violations).

    Both evaluations are in the gait's own optimal coordinates (solved here
    unless given); the violations list every constraint the run promised
    that the gait breaks there (with a fixed step: the step, not the band
    and the forward motion).
    """
    goal = step_goal(system, options.step, options.other_directions_band) if options.step else None
    param = FourierParametrization(gait.n, gait.order)
    coords = coords or optimize_coordinates(system, gait)
    c = param.to_coefficients(gait)
    exact = ExactEfficiency(system, param, coords, k, options)(c)
    cbvi = CbviEfficiency(system, param, coords, k, options).value(c)
    violations = [Violation(*v) for v in executable_violations(system, gait, options, options.period,
                                                                _executable_cache(system))]
    if not system.planar:
        angle = float(np.linalg.norm(exact.vector))
        if angle > HALF_TURN * (1 + 1e-3):
            violations.append(Violation(
                "half turn", angle, HALF_TURN,
                f"one cycle turns {angle:.4g} rad, past the half-turn boundary {HALF_TURN:.4g} rad of the efficiency"))
    if goal is None and exact.efficiency <= STANDING_STILL:
        violations.append(Violation(
            "forward motion", float(exact.efficiency), STANDING_STILL,
            f"the gait does not move forward (efficiency {exact.efficiency:.3g}): it ends where every "
            f"displacement is zero, a stationary point of the efficiency; start from another gait "
            f"(--init FILE, --starts N) or change the Fourier order (--order)"))
    singular = singular_violation(system, gait)
    if singular is not None:
        violations.append(Violation(*singular))
    if goal is not None:
        excess = goal.excess(exact.vector, 1 + options.band_tolerance)
        if excess > 0:
            residual = goal.residuals(exact.vector)
            i = int(np.argmax(np.abs(residual) / goal.bounds()[1]))
            violations.append(Violation(
                "fixed step", float(abs(residual[i])), float(goal.bounds()[1][i] * (1 + options.band_tolerance)),
                f"the cycle's {goal.labels[i]} is {exact.vector[i]:.6g} in the gait's own optimal coordinates, the step "
                f"{goal.text()} asks {goal.target[i]:.6g} (off by {abs(residual[i]):.3g} of the step's size)"))
    elif options.zero_other_directions:
        worst = float(np.abs(band_ratios(exact.vector, k)).max())
        limit = options.other_directions_band * (1 + options.band_tolerance)
        if worst > limit:
            violations.append(Violation(
                "other directions band", worst, limit,
                f"the other directions move {worst:.4g} times the forward displacement in the gait's own optimal "
                f"coordinates, {worst / options.other_directions_band:.3g} times the band of {options.other_directions_band:g}"))
    phases = uniform_phases(1024)
    r = gait(phases)
    excess = np.maximum(system.shape_lower - r, r - system.shape_upper)
    if excess.max() > 1e-9:
        phase, var = np.unravel_index(np.argmax(excess), excess.shape)
        violations.append(Violation(
            "joint limits", float(excess.max()), 0.0,
            f"{system.shape_names[var]} leaves its limits by {excess.max():.3g} at phase {phases[phase]:.3f} rad"))
    else:  # every joint of the plant the shape moves (coupled ones too) within its range
        joint_excess = system.joint_ranges.excess(r)
        if joint_excess.max(initial=-np.inf) > 1e-9:
            phase, col = np.unravel_index(np.argmax(joint_excess), joint_excess.shape)
            record = system.joint_ranges.margins(r[phase:phase + 1], phases[phase:phase + 1])[col]
            violations.append(Violation(
                "joint limits", float(joint_excess.max()), 0.0,
                f"{excursion_text(record)} at phase {phases[phase]:.3f} rad ({record['kind']} joint)"))
    if options.objective == "cbvi":
        gap = abs(cbvi.efficiency - exact.efficiency) / max(abs(exact.efficiency), 1e-12)
        if gap > options.estimate_tolerance:
            violations.append(Violation(
                "objective estimate", gap, options.estimate_tolerance,
                f"the cBVI efficiency {cbvi.efficiency:.4g} differs from the exact {exact.efficiency:.4g} by "
                f"{100 * gap:.3g} % (tolerance {100 * options.estimate_tolerance:g} %)"))
    return coords, exact, cbvi, violations


def _executable_cache(system) -> dict:
    """Collision and torque models of the system, built once for a run's rounds and checks."""
    return system.__dict__.setdefault("_executable_models", {})


def _executable_setup(system, gait, options):
    """The system with the option's joint limit, and the options with the period the limits apply at."""
    if options.joint_limit:
        system = with_joint_limit(system, options.joint_limit)
        worst = float(np.abs(gait(uniform_phases(1024))).max())
        if worst > options.joint_limit:
            raise GaitError(f"initial gait: a shape variable reaches {worst:.4g} rad, outside the joint limit "
                            f"+-{options.joint_limit:g} rad; start from a gait inside it (scale it down)")
    if options.torque_limits or options.period:
        options = dc.replace(options, period=constraint_period(system, gait, options))
    return system, options


def _orient_forward(system, gait: Gait, k: int, options, goal: Optional[StepGoal] = None) -> Gait:
    """Reverse the gait's direction of travel if it moves backwards (against the step's main component);
    with a step, scale its loop to the step's size."""
    param = FourierParametrization(gait.n, gait.order)
    coords = optimize_coordinates(system, gait)
    moved = CbviEfficiency(system, param, coords, k, options).value(param.to_coefficients(gait)).displacement
    if moved * (np.sign(goal.target[k]) if goal is not None else 1.0) < 0:
        gait, moved = Gait(gait.system, gait.a0, gait.a, -gait.b), -moved
    return scaled_to_step(system, gait, goal, moved) if goal is not None else gait


@dc.dataclass
class _Accepted:
    """The last accepted round: its variables, efficiency in its own coordinates, and what it broke."""

    z: np.ndarray
    efficiency: float  # what the run maximises: the efficiency, or minus the cost for a fixed step
    status: str
    success: bool
    violations: list
    live: bool = False  # the round re-solved the coordinates at every evaluation


def optimize_gait(system, initial_gait: Gait, direction: Optional[str] = None,
                  options: Optional[GaitOptimizationOptions] = None,
                  progress: Optional[Callable[[str], None]] = print,
                  stop: Optional[StopRequest] = None) -> GaitOptimizationResult:
    """Maximise the efficiency of ``initial_gait`` in ``direction`` (default: the system's).

    ``stop``: a request shared with the caller (who then routes the signals
    into it). Without one, the request the signals are routed into now
    (work of many runs, such as a study: if it was already stopped, this run
    does not start and KeyboardInterrupt is raised), or else SIGINT and
    SIGTERM are caught here for the run.
    """
    options = options or GaitOptimizationOptions()
    _check_options(options)
    check_usable_gait(system, initial_gait, "initial gait")
    if stop is None:
        work = active_stop()
        if work is not None:
            if work.reason == INTERRUPTED:
                raise KeyboardInterrupt  # the work this run belongs to was stopped before it began
            with single_threaded_blas():  # this run's own request (its time limit), stopped by the work's signals
                return optimize_gait(system, initial_gait, direction, options, progress, StopRequest(parent=work))
        stop = StopRequest()
        with stop_on_signals(stop), single_threaded_blas():
            return optimize_gait(system, initial_gait, direction, options, progress, stop)
    with stop.listen():
        return _optimize_gait(system, initial_gait, direction, options, progress, stop)


def _optimize_gait(system, initial_gait: Gait, direction, options, progress, stop) -> GaitOptimizationResult:
    goal = step_goal(system, options.step, options.other_directions_band) if options.step else None
    if goal is not None:  # a fixed step moves mostly along its largest component
        direction = goal.labels[goal.main]
    k = direction_index(system.config, direction or system.direction)
    system, options = _executable_setup(system, initial_gait, options)
    param = symmetry_parametrization(system, initial_gait.order, options.symmetry)
    # A direction the system's structure closes is refused before any work, saying why.
    check_direction_open(system, k, param.pairs, direction or system.direction, options.other_directions_band)
    log = EvaluationLog(progress or (lambda _msg: None), options.progress_every, options.objective,
                        minimise_cost=goal is not None)
    gait = _orient_forward(system, symmetric(initial_gait, param.pairs), k, options, goal)
    accepted = _Accepted(param.decision_variables(gait), -np.inf, "not run", False, [])
    rounds = 0
    fixed_capped = False
    for round_index in range(options.rounds):
        if stop:
            break
        rounds = round_index + 1
        # "hybrid": a fixed round that stopped at its iteration cap (long
        # chains) gains little from another; re-solve the coordinates next.
        fixed_capped = fixed_capped or (rounds > 1 and not accepted.live and not accepted.success)
        candidate = _run_round(system, param, k, options, log, stop, accepted.z, round_index, fixed_capped)
        if candidate is None:  # stopped
            break
        if accepted.success and not accepted.violations and (
                candidate.violations
                or candidate.efficiency < accepted.efficiency - ROUND_LOSS_TOLERANCE * abs(accepted.efficiency)):
            what = "cost" if goal is not None else "efficiency"
            log.say(f"round {rounds} did not improve on round {rounds - 1} ({what} {abs(accepted.efficiency):.6f} -> "
                    f"{abs(candidate.efficiency):.6f}, {len(candidate.violations)} constraint(s) broken): kept the "
                    "previous gait")
            break
        # Where the exact start-frame derivative exists, only a round in the
        # gait's own coordinates can settle the run.
        settled = bool(np.isfinite(accepted.efficiency) and abs(candidate.efficiency - accepted.efficiency)
                       <= options.round_tolerance * abs(accepted.efficiency)
                       and (candidate.live or not exact_live_rounds(system, options)))
        # Converged: the solver says so, or the rounds have settled.
        candidate.success = candidate.success or (settled and not candidate.violations)
        accepted = candidate
        if settled and not candidate.violations:
            break
    if stop:
        c_final = log.best_coefficients
        return final_result(system, param, c_final, k, options, stop.reason, stop.reason, rounds, log,
                             fallback=param.P @ accepted.z)
    outcome = None if accepted.success else NOT_CONVERGED
    return final_result(system, param, param.P @ accepted.z, k, options, accepted.status, outcome, rounds, log)


def exact_live_rounds(system, options) -> bool:
    """The run has rounds that re-solve the coordinates, with the exact gradient (the exact objective's)."""
    return options.objective == "exact" and options.optimal_coordinates and options.coordinates_update != "round"


def _run_round(system, param, k, options, log, stop, z, round_index, fixed_capped=False):
    """Solve one round from z; returns an _Accepted candidate, or None if stopped."""
    fixed_rounds = 1 if exact_live_rounds(system, options) else options.fixed_rounds
    live = options.coordinates_update == "evaluation" or (
        options.coordinates_update == "hybrid" and (round_index >= fixed_rounds or fixed_capped))
    coords = optimize_coordinates(system, param.to_gait(system.name, param.P @ z))
    if not options.optimal_coordinates:  # baseline: the original frame throughout
        live, coords = False, IdentityCoordinates(system.config.group)
    objective = OBJECTIVES[options.objective](system, param, coords, k, options)
    # Re-solved coordinates and the exact objective: the gradient carries how
    # re-solving them turns the start frame beta(r0), the one place they
    # enter (``coordinate_sensitivity``), at every evaluation.
    exact_start_frame = live and exact_live_rounds(system, options)
    deadline = log.start + options.time_limit if options.time_limit > 0 else None
    blocks = executable_blocks(system, param, options, options.period, _executable_cache(system))
    singular = singular_block(system, param)
    if singular is not None:
        blocks.append(singular)
    goal = step_goal(system, options.step, options.other_directions_band) if options.step else None
    rnd = GaitRound(system, param, objective, k, options, live, log, stop, round_index + 1, deadline,
                    z_center=z if round_index > 0 else None, exact_start_frame=exact_start_frame,
                    constraint_blocks=blocks, step=goal)
    result = rnd.solve(z)
    if result.stopped:
        return None
    try:
        _, exact_own, cbvi_own, violations = verify_gait(system, param.to_gait(system.name, param.P @ result.z), k,
                                                         options)
    except (GaitError, SingularConnectionError) as e:  # the solver ended on a gait with no efficiency
        log.say(f"round {round_index + 1}: {result.status}, ended on an unusable gait ({e}); kept the previous point")
        return _Accepted(z, -np.inf, result.status + ", ended on an unusable gait", False,
                         [Violation("usable gait", 1.0, 0.0, str(e))], live)
    hard = [v for v in violations if v.constraint in HARD_BLOCKS]
    if hard and singular_violation(system, param.to_gait(system.name, param.P @ z)) is None:
        # The solver ended past a hard constraint its start met (SNOPT's last
        # point when it declares the constraints infeasible may lie anywhere):
        # never a result; the next round starts again from the start.
        log.say(f"round {round_index + 1}: {result.status}, ended past a hard constraint ({hard[0].message}); "
                "kept the previous point")
        return _Accepted(z, -np.inf, result.status + ", ended past a hard constraint", False,
                         [Violation("usable gait", 1.0, 0.0, hard[0].message)], live)
    own = exact_own if options.objective == "exact" else cbvi_own
    if goal is not None:
        measured = (f"cost {own.cost:.6f}, step ({options.objective}, own coordinates) "
                    f"{np.array2string(own.vector, precision=5)} for {goal.text()}")
    else:
        measured = (f"efficiency ({options.objective}, own coordinates) {own.efficiency:.6f}, "
                    f"other directions / forward {np.array2string(band_ratios(own.vector, k), precision=4)}")
    log.say(f"round {round_index + 1} ({'coordinates re-solved per evaluation' if live else 'coordinates fixed'}): "
            f"{result.status}, {measured}, {len(violations)} constraint(s) broken, {log.evaluations} evaluations, "
            f"{log.elapsed():.1f} s")
    return _Accepted(result.z, log.score(own), result.status, result.success, violations, live)


def final_result(system, param, c_final, k, options, status, outcome, rounds, log,
                  fallback=None) -> GaitOptimizationResult:
    """The result at c_final, measured as reported; ``fallback`` (a point already measured, e.g. the last
    accepted round's) if c_final cannot be measured (its coordinates or connection singular)."""
    if c_final is None:  # stopped before the first evaluation: nothing to report
        return GaitOptimizationResult(None, float("nan"), float("nan"), np.full(3, np.nan), options.solver, status,
                                      outcome, [], log.evaluations, rounds, log.elapsed(), log.history,
                                      solver_output=log.solver_output)
    gait = param.to_gait(system.name, c_final)
    try:
        coords, exact, cbvi, violations = verify_gait(system, gait, k, options)
    except (GaitError, SingularConnectionError) as e:
        if fallback is None:
            raise
        log.say(f"the best gait evaluated cannot be measured as reported ({e}); keeping the last round's instead")
        return final_result(system, param, fallback, k, options, status, outcome, rounds, log)
    if outcome is None:
        outcome = VIOLATED if violations else SOLVED
    if violations:
        log.say("the result breaks its constraints in its own optimal coordinates: "
                + "; ".join(v.message for v in violations))
    return GaitOptimizationResult(
        gait=gait, efficiency_cbvi=cbvi.efficiency, efficiency_exact=exact.efficiency,
        displacement_exact=exact.vector, solver=options.solver, status=status, outcome=outcome,
        violations=violations, evaluations=log.evaluations, rounds=rounds, wall_time_s=log.elapsed(),
        history=log.history, coordinates=coords, cost_exact=exact.cost, solver_output=log.solver_output)
