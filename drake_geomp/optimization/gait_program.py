"""One round of gait optimisation: a MathematicalProgram over the free Fourier coefficients.

The round holds one objective (``gait_objectives``) whose optimal
coordinates are fixed for the round or, with ``live``, re-solved for each
evaluated gait (the paper's scheme; the exact objective's gradient then
adds the start frame's exact derivative, ``geometry.coordinate_sensitivity``).
Its variables are the free coefficients z divided by their harmonic number,
and its program has

- the cost ``-efficiency`` (analytic gradient),
- optionally the other directions' displacement within a band relative to
  the forward one (no net turning or drift): ``|x_i / x_k| <= band``,
- the joint limits as linear constraints on the gait sampled at
  ``quadrature.limit_samples`` phases, with a small margin so the gait stays inside
  between the samples: each shape variable within its box, and every joint
  of the plant the shape moves beyond what the box implies (a coupled joint)
  within its range (``mechanics.joint_ranges``).

The limit rows and the extra blocks are built in ``round_constraints``.
The state that evaluations share lives in the round (the last evaluation,
reused by the constraint) and in an ``EvaluationLog`` shared by all rounds
(``evaluation_log``: the counter, the best feasible point, the history and
progress lines).
The round ends when the solver does, or at the first evaluation after a
stop request (a signal, or the time limit), with the solver's status or the
reason for the stop.
"""

from __future__ import annotations

import dataclasses as dc
import time
from typing import Optional

import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue
from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions

from ..errors import GaitError, ShapeError, SingularConnectionError
from ..geometry.coordinate_optimization import optimize_coordinates
from ..geometry.coordinate_sensitivity import optimal_coordinates_and_start_frame_jacobian
from ..geometry.gait import degenerate_reason
from ..geometry.gait_parametrization import FourierParametrization
from .evaluation_log import EvaluationLog
from .gait_objectives import Evaluation
from .interruption import TIME_LIMIT, StopRequest, StopSolve
from .round_constraints import HALF_TURN, ConstraintBlocks, SampledJointLimits, band_ratios
from .solver_output import native_output_to

SOLVERS = {"snopt": SnoptSolver, "ipopt": IpoptSolver}
# The efficiency the solver sees at a trial gait that has none (degenerate,
# or through a singular shape): far below any real gait's (the shipped
# systems' optima are below 20 in every direction), so the line search backs
# away from it.
UNUSABLE_COST = 1e3
# The cost a fixed-step run sees there: far above any gait's path length or effort.
UNUSABLE_STEP_COST = 1e6
# An evaluation counts as feasible for the best-so-far gait when its other
# directions are within the band widened by this factor: above the solver's
# own feasibility tolerance, and below the reported result's
# (1 + band_tolerance), so a point kept as feasible here passes verify_gait.
BAND_SLACK = 1.01
# The band a round that re-solves the coordinates without their derivative (the cBVI objective)
# imposes, as a fraction of the requested one.
LIVE_BAND_FRACTION = 0.97


@dc.dataclass
class RoundResult:
    z: np.ndarray
    status: str  # the solver's, e.g. "kSolutionFound (snopt info 1)"
    success: bool
    stopped: Optional[str] = None  # interruption.INTERRUPTED or TIME_LIMIT when the round was cut short


# SNOPT's Major step limit in the rounds that re-solve the coordinates with their exact derivative
# (benchmarks/step_limit.py).
LIVE_STEP_LIMIT = 0.5


class GaitRound:
    """The program of one round; ``solve(z0)`` runs it."""

    def __init__(self, system, param: FourierParametrization, objective, k: int, options, live: bool,
                 log: EvaluationLog, stop: StopRequest, round_number: int, deadline: Optional[float], z_center=None,
                 exact_start_frame=False, constraint_blocks=(), step=None):
        self.system, self.param, self.objective, self.k = system, param, objective, k
        # A fixed step (``step_goal.StepGoal``): minimise the cost with the displacement held at it.
        self.step = step
        self.options, self.live, self.log, self.stop = options, live, log, stop
        self.round_number, self.deadline = round_number, deadline
        # Re-solved coordinates with the exact objective: the gradient carries
        # the exact turn of the start frame (``coordinate_sensitivity``), so the
        # round is an ordinary smooth problem.
        self.exact_start_frame = live and exact_start_frame
        # Re-solved coordinates: the best evaluated point that meets the band
        # in its own coordinates, (efficiency, z).
        self.best_live: Optional[tuple] = None
        self._last_z: Optional[np.ndarray] = None
        self._last: Optional[Evaluation] = None
        self.blocks = ConstraintBlocks(constraint_blocks)
        self.prog = MathematicalProgram()
        # The solver's variables y = z / scale, scale = 1 / k for harmonic k:
        # the path length's curvature grows with k, and the quasi-Newton
        # Hessian starts from the identity (this halves the iterations on the
        # swimmers).
        self.scale = 1.0 / param.harmonics()
        self._dz = None  # diag(scale), once the solver's seeding is checked (``_unpack``)
        self.y = self.prog.NewContinuousVariables(param.size, "y")
        self.prog.AddCost(self._cost, self.y)
        if step is not None:
            lo, hi = step.bounds()
            self.prog.AddConstraint(self._step_residuals, lo, hi, self.y, description="fixed_step")
        elif options.zero_other_directions:
            # Re-solved coordinates without their derivative (the cBVI
            # objective): the solver's feasible points may overshoot the band a
            # little in their own coordinates; aim inside it.
            inexact = live and not self.exact_start_frame
            band = np.full(2, options.other_directions_band * (LIVE_BAND_FRACTION if inexact else 1.0))
            self.prog.AddConstraint(self._other_directions, -band, band, self.y, description="other_directions_band")
        if not system.planar:
            # A rotation vector near pi is the boundary of the efficiency
            # objective: past half a turn the same rotation reads as its
            # complement about the opposite axis.
            self.prog.AddConstraint(self._turn, [0.0], [HALF_TURN], self.y, description="half_turn")
        # Each shape variable within its box, every joint the box does not cover (a coupled joint: Cassie's
        # tarsus through the knee) within its range, at the sampled phases; held near a bound, or all.
        self.limits = SampledJointLimits(system, param, options.quadrature.limit_samples, self.scale)
        if options.solver.limit_rows == "all":
            self.limits.hold(self.prog, self.y, self.limits.all_rows())
        self.blocks.add_to(self.prog, self.y, self.scale, self._unpack)
        if z_center is not None and options.solver.trust_region > 0:
            radius = options.solver.trust_region * np.abs(z_center).max()
            self.prog.AddBoundingBoxConstraint((z_center - radius) / self.scale, (z_center + radius) / self.scale, self.y)

    def evaluate(self, z: np.ndarray) -> Evaluation:
        """The objective at z (cached for the constraint); raises StopSolve if work should stop."""
        if self._last_z is not None and np.array_equal(z, self._last_z):
            return self._last
        if self.deadline is not None and time.perf_counter() > self.deadline:
            self.stop.request(TIME_LIMIT)
        if self.stop:
            raise StopSolve(self.stop.reason)
        c = self.param.P @ z
        try:
            self.blocks.check_walls(z)
            evaluation = self._objective_at(c)
        except (GaitError, SingularConnectionError, ShapeError) as e:
            # A trial step onto a gait that encloses no area, runs through a
            # singular shape or leaves the shape box (a joint-limit row the
            # active set does not hold yet): no efficiency exists there. It is an
            # infeasible step, never the run's end: a cost far above any
            # gait's makes the solver's line search back away from it.
            evaluation = self._unusable(e)
            self.log.record_unusable(self.round_number, str(e))
            self._last_z, self._last = z.copy(), evaluation
            return evaluation
        ratios = band_ratios(evaluation.vector, self.k)
        # Feasible for the best-so-far gait (what a stopped run saves): the
        # band, the joint limits and every extra block (singular shapes,
        # collision, motors) hold.
        violation = self._violation(z, c, ratios, evaluation)
        feasible = bool(self._displacement_holds(evaluation, ratios) and self.limits.inside(c) and self.blocks.hold(z))
        self.log.record(self.round_number, evaluation, c, feasible, violation)
        score = self.log.score(evaluation)
        if self.live and feasible and (self.best_live is None or score > self.best_live[0]):
            self.best_live = (score, z.copy())
        self._last_z, self._last = z.copy(), evaluation
        return evaluation

    def _displacement_holds(self, evaluation, ratios) -> bool:
        """The fixed step (or the band) holds at this evaluation, to a little above the solver's tolerance."""
        if self.step is not None:
            return self.step.excess(evaluation.vector, BAND_SLACK) <= 0.0
        return (not self.options.zero_other_directions
                or np.abs(ratios).max() <= BAND_SLACK * self.options.other_directions_band)

    def _objective_at(self, c) -> Evaluation:
        gait = self.param.to_gait(self.system.name, c)
        reason = degenerate_reason(gait)
        if reason:  # no area, no optimal coordinates: never a result, whatever the objective reads there
            raise GaitError(f"a degenerate trial gait: {reason}")
        if self.live:
            if self.exact_start_frame:
                # The start frame's exact derivative for the re-solved coordinates.
                coords, J = optimal_coordinates_and_start_frame_jacobian(self.system, gait)
                self.objective.coords, self.objective.start_frame_drift = coords, (c, J)
            else:
                self.objective.coords = optimize_coordinates(self.system, gait)
        evaluation = self.objective(c)
        if not (np.isfinite(evaluation.efficiency) and np.all(np.isfinite(evaluation.vector))):
            raise GaitError("the efficiency is not finite at this gait")
        return evaluation

    def _unusable(self, error) -> Evaluation:
        """What the solver sees at a gait with no efficiency: a cost far above any gait's, no gradient."""
        C = self.param.P.shape[0]
        vector = np.zeros(3)
        vector[self.k] = 1.0  # the band's ratios are 0 there: only the cost turns the solver back
        if self.step is not None:  # the step's residuals are 0 there, the cost far above any gait's
            return Evaluation(0.0, np.zeros(C), 0.0, UNUSABLE_STEP_COST, self.step.target.copy(), np.zeros((3, C)),
                              cost_gradient=np.zeros(C))
        return Evaluation(-UNUSABLE_COST, np.zeros(C), 0.0, 1.0, vector, np.zeros((3, C)), cost_gradient=np.zeros(C))

    def _violation(self, z, c, ratios, evaluation) -> tuple:
        """The constraints' relative excess at z, (hard, soft): the joint limits (per unit range) and the
        singular shapes, then the band (or the fixed step) and the other blocks."""
        hard = soft = 0.0
        if self.step is not None:
            soft += max(self.step.excess(evaluation.vector), 0.0)
        elif self.options.zero_other_directions:
            soft += max(float(np.abs(ratios).max()) / self.options.other_directions_band - 1.0, 0.0)
        hard += self.limits.excess(c)
        for is_hard, excess in self.blocks.excesses(z):
            if is_hard:
                hard += excess
            else:
                soft += excess
        return hard, soft

    def _unpack(self, y_ad):
        """z = scale y and dz/d(whatever the solver differentiates in).

        Every binding is on all of y in order, so Drake seeds y's derivatives as the identity: dz is
        diag(scale), checked at the first call (extracting the (m, m) gradient at every call cost 2 ms of
        a 33 ms evaluation at 50 links)."""
        if y_ad.dtype == object:
            if self._dz is None:
                seed = ExtractGradient(y_ad)
                if not np.array_equal(seed, np.eye(len(self.scale))):
                    raise AssertionError("the solver's variables are not seeded as the identity")
                self._dz = np.diag(self.scale)
            return self.scale * ExtractValue(y_ad).reshape(-1), self._dz
        return self.scale * np.asarray(y_ad, float), None

    def _cost(self, z_ad):
        z, dz = self._unpack(z_ad)
        e = self.evaluate(z)
        if self.step is not None:  # the cheapest gait that makes the step
            if dz is None:
                return e.cost
            return AutoDiffXd(e.cost, (e.cost_gradient @ self.param.P) @ dz)
        if dz is None:
            return -e.efficiency
        return AutoDiffXd(-e.efficiency, -(e.gradient @ self.param.P) @ dz)

    def _step_residuals(self, z_ad):
        """(displacement - step) / |step|, every component (held ones: their value / |step|)."""
        z, dz = self._unpack(z_ad)
        e = self.evaluate(z)
        values = self.step.residuals(e.vector)
        if dz is None:
            return values
        grads = (e.vector_gradient / self.step.size) @ self.param.P @ dz
        return np.array([AutoDiffXd(v, g) for v, g in zip(values, grads)])

    def _other_directions(self, z_ad):
        z, dz = self._unpack(z_ad)
        e = self.evaluate(z)
        forward, g_forward = e.vector[self.k], e.vector_gradient[self.k]
        scale = forward if abs(forward) > 1e-12 else 1e-12
        rows = [i for i in range(len(e.vector)) if i != self.k]
        values = e.vector[rows] / scale
        if dz is None:
            return values
        grads = (e.vector_gradient[rows] / scale - np.outer(values, g_forward) / scale) @ self.param.P @ dz
        return np.array([AutoDiffXd(v, g) for v, g in zip(values, grads)])

    def _turn(self, z_ad):
        """|net rotation vector| of one cycle (SO(3))."""
        z, dz = self._unpack(z_ad)
        e = self.evaluate(z)
        angle = float(np.linalg.norm(e.vector))
        if dz is None:
            return np.array([angle])
        grad = (e.vector / max(angle, 1e-12)) @ e.vector_gradient @ self.param.P @ dz
        return np.array([AutoDiffXd(angle, grad)])

    def _iterations(self) -> int:
        inexact = self.live and not self.exact_start_frame
        cap = self.options.solver.max_iterations
        return min(cap, self.options.coordinates.live_iterations) if inexact else cap

    def _solver_options(self, solver_id) -> SolverOptions:
        o, opts = SolverOptions(), self.options.solver
        if opts.name == "snopt":
            # This SNOPT has no wall-clock limit of its own: the time limit is
            # checked at each evaluation instead (see ``evaluate``).
            o.SetOption(solver_id, "Major iterations limit", self._iterations())
            o.SetOption(solver_id, "Major optimality tolerance", opts.tolerance)
            o.SetOption(solver_id, "Iterations limit", 100000)
            # A dense quasi-Newton Hessian whatever the number of variables
            # (SNOPT's default switches to 10 limited-memory updates above 75,
            # which makes the 12-link swimmer and longer chains crawl).
            o.SetOption(solver_id, "Hessian", "full memory")
            # The QP subproblems: by default SNOPT's quasi-Newton solver rather
            # than a Cholesky factor of the reduced Hessian (every variable is
            # superbasic; benchmarks/snopt_qp.py).
            o.SetOption(solver_id, "QPSolver", opts.snopt_qp_solver)
            if self.live and self.exact_start_frame:
                # A round that re-solves the coordinates with their exact derivative starts from the previous
                # round's optimum with a fresh quasi-Newton Hessian: SNOPT's first line search (default limit
                # 2 (1 + |y|)) would throw the gait far away (the 50-link swimmer's efficiency fell from 0.283
                # to 0.007 and took 900 evaluations to climb back to 0.23). A limit of 0.5 (1 + |y|) keeps the
                # start's progress; 0.2 also did at 50 links, but stopped the 3-link swimmer near its joint
                # limits 2e-4 below its optimum. The paper's scheme (cBVI, no derivative of the coordinates)
                # keeps SNOPT's default: limited, it crawls on its inexact gradient (12 links: 300 s).
                o.SetOption(solver_id, "Major step limit", LIVE_STEP_LIMIT)
        else:
            o.SetOption(solver_id, "max_iter", self._iterations())
            o.SetOption(solver_id, "tol", opts.tolerance)
            o.SetOption(solver_id, "print_level", 0)
            if self.deadline is not None:
                o.SetOption(solver_id, "max_wall_time", max(self.deadline - time.perf_counter(), 1e-3))
        return o

    def _solution(self, result) -> np.ndarray:
        return result.GetSolution(self.y) * self.scale

    def solve(self, z0: np.ndarray) -> RoundResult:
        solver_class = SOLVERS[self.options.solver.name]
        y0 = z0 / self.scale
        self.limits.hold(self.prog, self.y, self.limits.near_bounds(y0))
        try:
            with native_output_to(self.log.solver_output):
                result = solver_class().Solve(self.prog, y0, self._solver_options(solver_class.id()))
                # A solution that breaks a row left out: every row joins, and one more solve from there (a
                # row at a time could re-solve as often as there are rows: the paper scheme's cassie_full
                # round ran over 1000 evaluations so).
                y0 = result.GetSolution(self.y)
                if not self.stop and self.limits.breaks_unheld(y0).any():
                    self.limits.hold(self.prog, self.y, self.limits.all_rows())
                    result = solver_class().Solve(self.prog, y0, self._solver_options(solver_class.id()))
        except Exception:  # StopSolve, or the solver's wrapper around it
            if not self.stop:
                raise
            return RoundResult(z0, self.stop.reason, False, stopped=self.stop.reason)
        if self.stop:  # a stop raised where the solver swallowed the exception
            return RoundResult(self._solution(result), self.stop.reason, False, stopped=self.stop.reason)
        status = str(result.get_solution_result()).split(".")[-1]
        success = result.is_success()
        details = result.get_solver_details()
        if self.options.solver.name == "snopt":
            status += f" (snopt info {details.info})"
        else:
            status += f" (ipopt status {details.status})"
            if details.status == IPOPT_WALL_TIME_EXCEEDED:
                self.stop.request(TIME_LIMIT)
                return RoundResult(self._solution(result), status, False, stopped=TIME_LIMIT)
        if self.live:
            # The round's result is its best point that meets the constraints
            # in its own coordinates (with the exact start-frame derivative,
            # normally the solver's last point).
            if self.best_live is None:
                return RoundResult(self._solution(result), status + ", no feasible point", False)
            # Without it the solver cannot certify optimality: converged where
            # it could improve no further (SNOPT info 41) or says it solved; at
            # the iteration cap only if the rounds settle.
            cannot_improve = (not self.exact_start_frame and self.options.solver.name == "snopt"
                              and details.info == SNOPT_CANNOT_IMPROVE)
            return RoundResult(self.best_live[1], status + ", best feasible point kept", bool(success or cannot_improve))
        return RoundResult(self._solution(result), status, bool(success))


# SNOPT's "current point cannot be improved": where it stops when the
# gradient holds re-solved coordinates fixed (the cBVI objective).
SNOPT_CANNOT_IMPROVE = 41
# Ipopt's SolverReturn code for "maximum wall time exceeded".
IPOPT_WALL_TIME_EXCEEDED = 3
