"""What a gait optimisation is asked for: its options, its outcomes, and a broken constraint's record.

``GaitOptimizationOptions`` holds what the optimum is (the objective, the
band on the other directions, the symmetry, a fixed step) and four groups
of how it is found::

    GaitOptimizationOptions(objective="cbvi",
                            solver=SolverOptions(max_iterations=50, time_limit=60),
                            executable=ExecutableOptions(collision_free=True))
    options.with_(solver={"time_limit": 10})   # a copy with some fields of a group changed

- ``solver`` (``SolverOptions``): the solver, its caps and tolerances, the
  rounds, the wall-time limit and the progress lines;
- ``coordinates`` (``CoordinateOptions``): whether and when the optimal
  coordinates are re-solved;
- ``quadrature`` (``QuadratureOptions``): the samples along the gait of the
  objective and of the joint limits;
- ``executable`` (``ExecutableOptions``): the constraints of a gait a real
  robot can run, each on request.

Options files (YAML, the ``options`` of a study's config or of a result's
config.yaml) are written grouped. Files written before the groups hold
every field at the top (``max_iterations: 300``); ``grouped_options_data``
moves each such key into its group, and the config readers apply it.
"""

import dataclasses as dc
from typing import Dict, Mapping, Optional

COORDINATE_UPDATES = ("round", "evaluation", "hybrid")
SNOPT_QP_SOLVERS = ("QN", "Cholesky", "CG")
LIMIT_ROWS = ("active", "all")
# Outcomes of a run.
SOLVED = "solved"
VIOLATED = "constraint violated"
NOT_CONVERGED = "not converged"


@dc.dataclass
class SolverOptions:
    """How the solver runs the rounds (not pydrake's SolverOptions, which a round fills in from these)."""

    # snopt or ipopt.
    name: str = "snopt"
    # Iteration cap of each solver round (SNOPT major / IPOPT iterations).
    max_iterations: int = 300
    # Solver optimality tolerance.
    tolerance: float = 1e-5
    # SNOPT's QP subproblem solver: "QN" (quasi-Newton) or "Cholesky" (its
    # default; a factor of the reduced Hessian, whose cost grows fastest
    # with the number of variables; benchmarks/snopt_qp.py).
    snopt_qp_solver: str = "QN"
    # Rounds at most; they stop early when the efficiency changes by less
    # than round_tolerance (relative) and the constraints hold in the gait's
    # own optimal coordinates.
    rounds: int = 6
    round_tolerance: float = 1e-4
    # Later rounds may move each decision variable by at most this fraction
    # of the largest one (0: no bound).
    trust_region: float = 0.0
    # Which of the sampled joint-limit rows (quadrature.limit_samples) the
    # solver holds: "active" (the rows near a bound at the round's start; a
    # row the solution breaks joins and the round re-solves from there, so
    # the result meets every row) or "all".
    limit_rows: str = "active"
    # Stop after this wall time [s] (0: no limit); the best gait is kept.
    time_limit: float = 0.0
    # Seconds between progress lines (0: silent).
    progress_every: float = 2.0


@dc.dataclass
class CoordinateOptions:
    """The optimal coordinates the rounds measure the displacement in: whether, and when they are re-solved."""

    # False: the rounds measure the objective in the original body frame
    # (identity coordinates, never re-solved); a baseline that isolates what
    # the optimal coordinates bring. The result is still reported in its own.
    optimal: bool = True
    # When they are re-solved: "hybrid" (first rounds with them fixed, each
    # from the last one's gait: one with the exact objective, up to
    # fixed_rounds with the cBVI; later rounds re-solve them at every
    # evaluation, so that the objective and the band are those of each
    # gait's own coordinates), "evaluation" (every round, the paper's
    # scheme), or "round" (once per round, fixed within it). Re-solved, the
    # exact objective's gradient carries how they turn the start frame; the
    # cBVI's holds them fixed, so such a round runs at most live_iterations
    # major iterations and keeps its best feasible point.
    update: str = "hybrid"
    # "hybrid" with the cBVI objective: rounds with the coordinates fixed
    # before they are re-solved at every evaluation (cheap rounds first);
    # fewer when one stops at its iteration cap. The exact objective has one.
    fixed_rounds: int = 3
    # Major iterations of a round that re-solves the coordinates at every
    # evaluation without their derivative (the cBVI objective).
    live_iterations: int = 60


@dc.dataclass
class QuadratureOptions:
    """The samples along the gait: of the objective's integrals and of the joint limits."""

    # Steps per period along the gait: the exact objective takes 3 Gauss
    # points a step (6th-order Magnus: ~1e-9 relative at 24 steps on the
    # shipped systems), the cBVI objective this many uniform phases.
    line_samples: int = 24
    # Cone quadrature for the cBVI's bracket term: phases x radial Gauss points.
    cone_phases: int = 48
    cone_radial: int = 6
    # Phases at which the joint limits are imposed.
    limit_samples: int = 128


@dc.dataclass
class ExecutableOptions:
    """Constraints of a gait a real robot can run (``executable_constraints``), each on request."""

    # No self-collision: the signed distance between bodies that may collide
    # at least collision_margin [m] at collision_samples phases.
    collision_free: bool = False
    collision_margin: float = 0.0
    collision_samples: int = 64
    # Motor torques and joint speeds within the model's limits at this
    # period [s] (torque_samples phases); torque_limits without a period
    # takes the initial gait's shortest feasible period.
    period: Optional[float] = None
    torque_limits: bool = False
    torque_samples: int = 32
    # Every shape variable within [-joint_limit, joint_limit] [rad] as well
    # as its own limits (a real robot's joint range).
    joint_limit: Optional[float] = None


# The groups: field of GaitOptimizationOptions -> its class.
GROUPS = {"solver": SolverOptions, "coordinates": CoordinateOptions, "quadrature": QuadratureOptions,
          "executable": ExecutableOptions}


@dc.dataclass
class GaitOptimizationOptions:
    """What a gait optimisation is asked for: the optimum it seeks (here) and how it is found (the groups)."""

    # Displacement in the objective: "exact" (6th-order Magnus, measured in
    # the gait's optimal coordinates) or "cbvi" (the paper's geometric
    # estimate in those coordinates). Both with exact analytic gradients.
    objective: str = "exact"
    # With the cBVI objective: the largest relative difference between the
    # cBVI and the exact efficiency of the result for it to count as solved.
    estimate_tolerance: float = 5e-2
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
    # A fixed step (component name -> value, e.g. {"x": 0.05, "theta": 0.2}):
    # minimise the cost with the net displacement of one cycle at the step
    # (``step_goal``) instead of maximising the efficiency; the components
    # left out are held at 0 within other_directions_band of the step's size.
    step: Dict[str, float] = dc.field(default_factory=dict)
    solver: SolverOptions = dc.field(default_factory=SolverOptions)
    coordinates: CoordinateOptions = dc.field(default_factory=CoordinateOptions)
    quadrature: QuadratureOptions = dc.field(default_factory=QuadratureOptions)
    executable: ExecutableOptions = dc.field(default_factory=ExecutableOptions)

    def __post_init__(self):
        for name, cls in GROUPS.items():  # e.g. solver="ipopt", the flat form of before the groups
            value = getattr(self, name)
            if not isinstance(value, cls):
                raise TypeError(f"GaitOptimizationOptions {name}= takes a {cls.__name__} (e.g. "
                                f"{name}={cls.__name__}(...)), not {value!r}")

    def with_(self, **changes) -> "GaitOptimizationOptions":
        """A copy with ``changes``: top-level fields by name; a group by a new one or by a mapping of the
        fields of it to change, the rest kept (``options.with_(solver={"time_limit": 5}, step={})``).
        An unknown name raises TypeError, as ``dataclasses.replace`` does."""
        return dc.replace(self, **{name: dc.replace(getattr(self, name), **value)
                                   if name in GROUPS and isinstance(value, Mapping) else value
                                   for name, value in changes.items()})


# Where each key of the options files written before the groups (every
# field at the top) lives now: its group and its name there.
FLAT_NAMES = {
    **{name: ("solver", name) for name in ("max_iterations", "tolerance", "snopt_qp_solver", "rounds",
                                           "round_tolerance", "trust_region", "limit_rows", "time_limit",
                                           "progress_every")},
    "solver": ("solver", "name"),
    "optimal_coordinates": ("coordinates", "optimal"),
    "coordinates_update": ("coordinates", "update"),
    "fixed_rounds": ("coordinates", "fixed_rounds"),
    "live_iterations": ("coordinates", "live_iterations"),
    **{name: ("quadrature", name) for name in ("line_samples", "cone_phases", "cone_radial", "limit_samples")},
    **{name: ("executable", name) for name in ("collision_free", "collision_margin", "collision_samples", "period",
                                               "torque_limits", "torque_samples", "joint_limit")},
}


def grouped_options_data(data: Mapping) -> dict:
    """Options data read from a file (a YAML mapping) in the grouped form.

    A key of the flat form (``max_iterations: 300``, ``solver: snopt``, see
    FLAT_NAMES) moves into its group (``solver: {max_iterations: 300, name:
    snopt}``); a grouped key stays, so grouped data comes back unchanged, and
    so does any other key (the typed load refuses an unknown one by name). A
    field given both flat and in its group raises ValueError.
    """
    out, moved = {}, {}
    for key, value in data.items():
        if key in FLAT_NAMES and not (key in GROUPS and (value is None or isinstance(value, Mapping))):
            group, name = FLAT_NAMES[key]
            moved.setdefault(group, {})[name] = (key, value)
        else:
            out[key] = value
    for group, fields in moved.items():
        given = dict(out.get(group) or {})
        for name, (key, value) in fields.items():
            if name in given:
                raise ValueError(f"options: {key} is given twice, flat (the form of files written before the "
                                 f"groups) and as {group}.{name}; keep one")
            given[name] = value
        out[group] = given
    return out


@dc.dataclass
class Violation:
    constraint: str  # "other directions band", "joint limits", "objective estimate", "self-collision", "torque limits", "speed limits"
    value: float
    limit: float
    message: str

    def to_dict(self) -> dict:
        return dc.asdict(self)
