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
``solver.round_tolerance``, and only such a round settles the run. The
cBVI objective has no such derivative: up to ``coordinates.fixed_rounds``
fixed rounds come first, and a round that re-solves its coordinates keeps
its best point that meets the constraints there.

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
from typing import Callable, List, Optional

import numpy as np

from ..blas_threads import single_threaded_blas
from ..errors import GaitError, SingularConnectionError, UserError
from ..geometry.coordinate_change import CoordinateChange, IdentityCoordinates
from ..geometry.coordinate_optimization import optimize_coordinates
from ..geometry.displacement import check_usable_gait
from ..geometry.gait import Gait, symmetric, uniform_phases
from ..geometry.gait_parametrization import FourierParametrization
from ..mechanics.actuator_limits import with_joint_limit
from ..mechanics.system_config import DIRECTIONS, direction_index
from .direction_reach import check_direction_open
from .evaluation_log import EvaluationLog
from .executable_constraints import constraint_period, executable_blocks
from .gait_objectives import OBJECTIVES, CbviEfficiency
from .gait_options import (
    COORDINATE_UPDATES,
    LIMIT_ROWS,
    NOT_CONVERGED,
    SNOPT_QP_SOLVERS,
    SOLVED,
    VIOLATED,
    GaitOptimizationOptions,
    Violation,
)
from .gait_program import SOLVERS, GaitRound
from .gait_verification import STANDING_STILL, executable_cache, verify_gait
from .interruption import INTERRUPTED, StopRequest, active_stop, stop_on_signals
from .round_constraints import HARD_BLOCKS, band_ratios
from .singular_shapes import singular_block, singular_violation
from .step_goal import StepGoal, scaled_to_step, step_goal

# The names a caller of the optimisation uses, whichever module holds them.
__all__ = ["COORDINATE_UPDATES", "LIMIT_ROWS", "NOT_CONVERGED", "SNOPT_QP_SOLVERS", "SOLVED", "STANDING_STILL",
           "VIOLATED", "GaitOptimizationOptions", "GaitOptimizationResult", "Violation", "exact_live_rounds",
           "final_result", "optimize_gait", "symmetry_parametrization", "verify_gait"]

# A round whose result, measured in its own coordinates, loses more than
# this fraction of the previous round's efficiency is discarded.
ROUND_LOSS_TOLERANCE = 1e-3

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
    if options.solver.name not in SOLVERS:
        raise UserError(f"solver {options.solver.name!r} is not available; use one of {sorted(SOLVERS)}")
    solver = SOLVERS[options.solver.name]()
    if not (solver.available() and solver.enabled()):
        raise UserError(f"the {options.solver.name} solver is not available in this Drake build; use --solver ipopt")
    if options.objective not in OBJECTIVES:
        raise UserError(f"objective {options.objective!r} is unknown; use one of {list(OBJECTIVES)}")
    if options.solver.snopt_qp_solver not in SNOPT_QP_SOLVERS:
        raise UserError(f"SNOPT QP solver {options.solver.snopt_qp_solver!r} is unknown; use one of {list(SNOPT_QP_SOLVERS)}")
    if options.solver.limit_rows not in LIMIT_ROWS:
        raise UserError(f"solver.limit_rows {options.solver.limit_rows!r} is unknown; use one of {list(LIMIT_ROWS)}")
    if options.coordinates.update not in COORDINATE_UPDATES:
        raise UserError(f"coordinates update {options.coordinates.update!r} is unknown; use one of {list(COORDINATE_UPDATES)}")


def symmetry_parametrization(system, order: int, symmetry: Optional[bool]) -> FourierParametrization:
    """The parametrization with the system's declared symmetry pairs, or none."""
    pairs = system.symmetry_pairs
    if symmetry is True and not pairs:
        raise GaitError(f"{system.name} declares no symmetry (key 'symmetry' of its system file); "
                        "optimise without it or declare the pairs")
    return FourierParametrization(system.n, order, pairs if symmetry in (None, True) else ())


def _executable_setup(system, gait, options):
    """The system with the option's joint limit, and the options with the period the limits apply at."""
    if options.executable.joint_limit:
        system = with_joint_limit(system, options.executable.joint_limit)
        worst = float(np.abs(gait(uniform_phases(1024))).max())
        if worst > options.executable.joint_limit:
            raise GaitError(f"initial gait: a shape variable reaches {worst:.4g} rad, outside the joint limit "
                            f"+-{options.executable.joint_limit:g} rad; start from a gait inside it (scale it down)")
    if options.executable.torque_limits or options.executable.period:
        options = options.with_(executable={"period": constraint_period(system, gait, options)})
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
        direction = DIRECTIONS[system.config.group][goal.main]  # a rot_y step moves in pitch
    k = direction_index(system.config, direction or system.direction)
    system, options = _executable_setup(system, initial_gait, options)
    param = symmetry_parametrization(system, initial_gait.order, options.symmetry)
    # A direction the system's structure closes is refused before any work, saying why.
    check_direction_open(system, k, param.pairs, direction or system.direction, options.other_directions_band)
    log = EvaluationLog(progress or (lambda _msg: None), options.solver.progress_every, options.objective,
                        minimise_cost=goal is not None)
    gait = _orient_forward(system, symmetric(initial_gait, param.pairs), k, options, goal)
    accepted = _Accepted(param.decision_variables(gait), -np.inf, "not run", False, [])
    rounds = 0
    fixed_capped = False
    for round_index in range(options.solver.rounds):
        if stop:
            break
        rounds = round_index + 1
        # "hybrid": a fixed round that stopped at its iteration cap (long
        # chains) gains little from another; re-solve the coordinates next.
        fixed_capped = fixed_capped or (rounds > 1 and not accepted.live and not accepted.success)
        candidate = run_round(system, param, k, options, log, stop, accepted.z, round_index, fixed_capped)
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
                       <= options.solver.round_tolerance * abs(accepted.efficiency)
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
    return options.objective == "exact" and options.coordinates.optimal and options.coordinates.update != "round"


def run_round(system, param, k, options, log, stop, z, round_index, fixed_capped=False):
    """Solve one round from z; returns an _Accepted candidate, or None if stopped."""
    fixed_rounds = 1 if exact_live_rounds(system, options) else options.coordinates.fixed_rounds
    live = options.coordinates.update == "evaluation" or (
        options.coordinates.update == "hybrid" and (round_index >= fixed_rounds or fixed_capped))
    coords = optimize_coordinates(system, param.to_gait(system.name, param.P @ z))
    if not options.coordinates.optimal:  # baseline: the original frame throughout
        live, coords = False, IdentityCoordinates(system.config.group)
    objective = OBJECTIVES[options.objective](system, param, coords, k, options)
    # Re-solved coordinates and the exact objective: the gradient carries how
    # re-solving them turns the start frame beta(r0), the one place they
    # enter (``coordinate_sensitivity``), at every evaluation.
    exact_start_frame = live and exact_live_rounds(system, options)
    deadline = log.start + options.solver.time_limit if options.solver.time_limit > 0 else None
    blocks = executable_blocks(system, param, options, options.executable.period, executable_cache(system))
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
        return GaitOptimizationResult(None, float("nan"), float("nan"), np.full(3, np.nan), options.solver.name, status,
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
        displacement_exact=exact.vector, solver=options.solver.name, status=status, outcome=outcome,
        violations=violations, evaluations=log.evaluations, rounds=rounds, wall_time_s=log.elapsed(),
        history=log.history, coordinates=coords, cost_exact=exact.cost, solver_output=log.solver_output)
