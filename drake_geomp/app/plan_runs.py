"""A plan as a unit of work: its gaits (read, or computed on demand), the plan, its runs in Drake, the files.

``plan_primitives`` gathers the gaits a plan is made of: the files the user
gives (``--gaits x=FILE``), else the system's published families and
max-efficiency gait under ``results/``, else a gait computed here (the
max-efficiency gait for x; for theta the fixed-step optimum of a 0.3 rad
turn, ``primitives.primitive_step_default``), saved with the plan so a
second run can reuse it. ``write_plan_unit`` writes the result folder:

- ``plan.json``: the plan (one entry per piece: its gait, cycles, period),
  its predicted final pose and its cost;
- ``predicted_path.csv``: the body frame over time;
- ``plan.png``: the path in the world, the goal, the runs;
- ``runs.json``: each run in Drake (open or closed loop): the final pose
  error, the cost, the replans, the model error it ran under;
- ``recording.html``: the Meshcat recording of the last run;
- ``gaits/KIND.json``: the gaits computed on demand.

Free-floating (SO(3)) robots plan with gaits about each body axis
(``rotation_primitives_for``: given, published, else the fixed-step optimum
of a 0.3 rad turn computed here, ``computed_rotation_gait``) and write the
same unit (``write_rotation_unit``): the predicted path as the rotation
vector over time, the figure of the orientation over time.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from ..analysis.gait_feasibility import ROLLING_TOLERANCE, overconstrained, rolling_slip, slip_text
from ..errors import UserError
from ..files.atomic_files import write_json_atomic
from ..geometry.gait import Gait
from ..geometry.lie_groups import SO3
from ..mechanics.system_config import direction_index
from ..optimization.direction_reach import check_direction_open
from ..optimization.gait_optimization import SOLVED, GaitOptimizationOptions, optimize_gait
from ..optimization.gait_options import SolverOptions
from ..optimization.interruption import TIME_LIMIT
from ..planning.primitives import (
    KINDS,
    PrimitiveSet,
    load_primitives,
    measure,
    merged,
    primitive_step_default,
    published_sources,
)
from .optimization_runs import initial_seeds

# A gait computed on demand is given this long [s]; past it the best feasible gait found is used.
COMPUTE_TIME_LIMIT = 240.0


def computed_gait(system, kind: str, progress, time_limit: float = COMPUTE_TIME_LIMIT) -> Gait:
    """A gait of ``kind`` optimised here (see the module's doc); a clear error if none is found."""
    k = direction_index(system.config, kind)  # a closed direction is refused by plan_primitives, before any work
    seed = initial_seeds(system, "curvature", k, 1)[0][1]
    step = primitive_step_default(kind)
    options = GaitOptimizationOptions(solver=SolverOptions(time_limit=time_limit, progress_every=10.0),
                                      step={kind: step} if step else {})
    what = f"the fixed-step gait for a {kind} step of {step:g}" if step else f"the max-efficiency {kind} gait"
    progress(f"{system.name}: no {kind} gait given or published; optimising {what}")
    result = optimize_gait(system, seed, None if step else kind, options, progress=progress)
    if result.outcome not in (SOLVED, TIME_LIMIT) or result.violations:
        why = "; ".join(v.message for v in result.violations) or result.status
        raise UserError(f"{system.name}: {what} was not found ({result.outcome}: {why}); give one with "
                        f"--gaits {kind}=GAIT.json")
    return result.gait


def plan_primitives(system, given: Dict[str, List[Path]], results: Optional[Path], progress,
                    computed: Dict[str, Gait]) -> PrimitiveSet:
    """The gaits to plan with (see the module's doc); gaits computed here are put in ``computed``.

    ``results``: the folder of published gaits to read; None, the ones shipped with the package.
    """
    sources = {k: list(given.get(k, [])) for k in KINDS}
    published = published_sources(system, results)
    for k in KINDS:
        if not sources[k]:
            sources[k] = published[k]
    prims = load_primitives(system, sources)
    missing = [k for k in KINDS if not prims.of(k)]
    for k in missing:  # a kind the robot cannot make at all is refused before any gait is optimised
        check_direction_open(system, direction_index(system.config, k), direction=k)
    if missing and overconstrained(system):
        raise UserError(f"cannot plan: {system.name} has no published {', '.join(missing)} gait, and the optimiser "
                        f"does not hold its wheels to rolling yet ({len(system.W)} nonslip wheels overconstrain its "
                        f"{len(system.structure.solved)} body velocities: an optimised gait would slip them); give "
                        f"gaits that keep every wheel rolling with --gaits KIND=GAIT.json")
    for k in missing:
        computed[k] = computed_gait(system, k, progress)
    if missing:
        prims = merged(prims, PrimitiveSet({k: [measure(system, k, computed[k], f"gaits/{k}.json")] if k in missing
                                            else [] for k in KINDS}))
    for k in KINDS:  # overconstrained wheels: a gait they cannot roll would make a plan no robot can run
        for p in prims.of(k):
            slip = rolling_slip(system, p.gait)
            if slip is not None and slip[0] > ROLLING_TOLERANCE:
                raise UserError(f"cannot plan: the {k} gait ({p.source}): {slip_text(system, slip)}. Give {k} "
                                f"gaits that keep the wheels rolling (--gaits {k}=GAIT.json); the optimiser does "
                                "not hold the wheels to rolling yet")
    return prims


def path_rows(plan) -> list:
    times, poses = plan.predicted_path
    th = np.unwrap(np.arctan2(poses[:, 1, 0], poses[:, 0, 0]))
    return [{"t_s": float(t), "x": float(g[0, 2]), "y": float(g[1, 2]), "theta": float(a)}
            for t, g, a in zip(times, poses, th)]


def _write_rows(path: Path, rows) -> None:
    """Rows (dicts with the same keys) as a CSV file inside a unit's temporary folder."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def write_plan_unit(folder: Path, system, plan, runs, run_errors, computed: Dict[str, Gait], figure_writer) -> None:
    """Every file of the unit into ``folder`` (a temporary folder, published whole by the caller)."""
    write_json_atomic(folder / "plan.json", plan.to_dict(system.group))
    _write_rows(folder / "predicted_path.csv", path_rows(plan))
    if runs:
        entries = []
        for run, err in zip(runs, run_errors):
            entry = {**run.row(), "final_pose": system.group.to_coords(run.final_pose).tolist(),
                     "max_tracking_error": run.max_tracking_error, "model_error": err.to_dict()}
            entries.append(entry)
        write_json_atomic(folder / "runs.json", entries)
    for kind, gait in computed.items():
        (folder / "gaits").mkdir(exist_ok=True)
        gait.save(folder / "gaits" / f"{kind}.json")
    figure_writer(folder / "plan.png")


def summary_of(system, plan, runs) -> dict:
    d = plan.to_dict(system.group)
    out = {k: d[k] for k in ("system", "goal", "predicted_final", "predicted_error", "cost", "duration_s", "cycles")}
    out["runs"] = [r.row() for r in runs]
    return out



# Free-floating (SO(3)) plans: gaits about each body axis, the unit of files.

def computed_rotation_gait(system, axis: str, progress, time_limit: float = COMPUTE_TIME_LIMIT) -> Gait:
    """The fixed-step optimum of a turn of ``PRIMITIVE_STEP`` about ``axis``, optimised here: with the
    system's symmetry unless it closes the axis (Cassie's mirror symmetry cancels roll and yaw), and kept
    clear of self-collision where the model has collision shapes. A result that misses its step a little
    is still a primitive (the planner measures each gait itself) if it keeps the joint ranges and is
    collision-free."""
    from ..mechanics.system_config import DIRECTIONS
    from ..optimization.gait_options import VIOLATED, ExecutableOptions
    from ..planning.plan_limits import path_violations
    from ..planning.rotation_primitives import AXES, PRIMITIVE_STEP, measure_rotation

    k = AXES.index(axis)
    direction = DIRECTIONS["SO3"][k]
    symmetry = None
    if system.symmetry_pairs:
        try:
            check_direction_open(system, k, system.symmetry_pairs, direction)
        except UserError:
            symmetry = False
    check_direction_open(system, k, () if symmetry is False else system.symmetry_pairs, direction)
    collision_free = _has_collision_pairs(system)
    seed = initial_seeds(system, "curvature", k, 1)[0][1]
    options = GaitOptimizationOptions(solver=SolverOptions(time_limit=time_limit, progress_every=10.0),
                                      step={axis: PRIMITIVE_STEP}, symmetry=symmetry,
                                      executable=ExecutableOptions(collision_free=collision_free))
    what = (f"the fixed-step gait for a turn of {PRIMITIVE_STEP:g} rad about {axis}"
            f"{' without the symmetry' if symmetry is False else ''}{', collision-free' if collision_free else ''}")
    progress(f"{system.name}: no {axis} gait given or published; optimising {what} (up to {time_limit:g} s)")
    result = optimize_gait(system, seed, None, options, progress=progress)
    broken = path_violations(system, [result.gait]) if result.gait is not None else ["no gait"]
    if result.outcome not in (SOLVED, TIME_LIMIT, VIOLATED) or broken or measure_rotation(
            system, axis, result.gait, "").step <= 0:
        why = "; ".join(broken) or result.status
        raise UserError(f"{system.name}: {what} was not found ({result.outcome}: {why}); give one with "
                        f"--gaits {axis}=GAIT.json")
    return result.gait


def _has_collision_pairs(system) -> bool:
    from ..mechanics.collision_geometry import CollisionModel

    return CollisionModel(system).num_pairs > 0


def rotation_primitives_for(system, given: Dict[str, List[Path]], results: Optional[Path], progress,
                            computed: Dict[str, Gait]):
    """The gaits about each axis to plan with: given files, else published ones, else computed here; started
    at one shape where they can be (``rotation_primitives.anchored_rotations``)."""
    from ..planning.rotation_primitives import (
        AXES,
        anchored_rotations,
        load_rotation_primitives,
        measure_rotation,
        published_rotation_sources,
    )

    sources = {a: list(given.get(a, [])) for a in AXES}
    if results is not None:
        published = published_rotation_sources(system, results)
        for a in AXES:
            if not sources[a]:
                sources[a] = published[a]
    prims = load_rotation_primitives(system, sources)
    for a in AXES:
        if not [p for p in prims.of(a) if p.step > 1e-6]:
            computed[a] = computed_rotation_gait(system, a, progress)
            prims.by_axis[a] = [measure_rotation(system, a, computed[a], f"gaits/{a}.json")]
    return anchored_rotations(system, prims)


def rotation_path_rows(plan) -> list:
    from ..visualization.rotation_figures import orientation_coords

    times, rotations = plan.predicted_path
    v = orientation_coords(rotations)
    return [{"t_s": float(t), "rot_x": float(a), "rot_y": float(b), "rot_z": float(c)}
            for t, (a, b, c) in zip(times, v)]


def write_rotation_unit(folder: Path, system, plan, runs, run_errors, computed: Dict[str, Gait],
                        figure_writer) -> None:
    """Every file of a rotation plan's unit into ``folder`` (published whole by the caller)."""
    write_json_atomic(folder / "plan.json", plan.to_dict())
    _write_rows(folder / "predicted_path.csv", rotation_path_rows(plan))
    if runs:
        entries = [{**run.row(), "final_rotation": SO3.log(run.final_rotation).tolist(), **err}
                   for run, err in zip(runs, run_errors)]
        write_json_atomic(folder / "runs.json", entries)
    for axis, gait in computed.items():
        (folder / "gaits").mkdir(exist_ok=True)
        gait.save(folder / "gaits" / f"{axis}.json")
    figure_writer(folder / "plan.png")


def rotation_summary(plan, runs) -> dict:
    d = plan.to_dict()
    out = {k: d[k] for k in ("system", "goal_rotation", "predicted_final_rotation", "predicted_error_rad", "cost",
                             "time_s", "period_s", "cycles")}
    out["limits_hold"] = None if plan.limits is None else plan.limits["holds"]
    out["runs"] = [r.row() for r in runs]
    return out
