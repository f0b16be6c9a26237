"""What a gait optimisation is asked for: its options, its outcomes, and a broken constraint's record."""

import dataclasses as dc
from typing import Dict, Optional

COORDINATE_UPDATES = ("round", "evaluation", "hybrid")
SNOPT_QP_SOLVERS = ("QN", "Cholesky", "CG")
LIMIT_ROWS = ("active", "all")
# Outcomes of a run.
SOLVED = "solved"
VIOLATED = "constraint violated"
NOT_CONVERGED = "not converged"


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
