"""A gait optimization run as a unit of work: initial guess, solve, check, save.

``run_optimization`` writes an output folder as one unit (written beside it,
renamed into place, under the folder's lock: files/result_folders.py):
``gait.json`` (the gait format), ``result.json`` (outcome, efficiencies,
exact displacement in the gait's own optimal coordinates, violated
constraints, solver status, evaluations, wall time, the SHA-256 of
gait.json) and ``config.yaml`` (the resolved options) with
``provenance.json``. A folder that already holds a result is refused unless
asked to overwrite it; a folder holding anything else is refused. A run
stopped by a signal or the time limit saves the best gait so far, marked
so; so does one that did not converge ("not converged", with the
constraints it breaks).
"""


import dataclasses as dc
import hashlib
import json
import os
from pathlib import Path
from typing import Optional

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from ..analysis.displacement_reports import optimal_displacement_report
from ..errors import SingularConnectionError, UserError
from ..files.atomic_files import temporary_prefix, write_json_atomic
from ..files.output_paths import path_in, refuse_inputs_inside, shorten
from ..files.result_folders import publish_folder, recover, result_folder_lock
from ..files.results_io import write_provenance
from ..geometry.displacement import cost_of
from ..geometry.gait import Gait, uniform_phases
from ..mechanics.system_config import COMPONENT_LABELS
from ..optimization.gait_library import is_chain, reference_gait
from ..optimization.gait_optimization import VIOLATED, GaitOptimizationOptions, Violation
from ..optimization.interruption import INTERRUPTED, TIME_LIMIT, StopRequest, stop_on_signals
from ..optimization.multistart import optimize_from_starts
from ..optimization.round_constraints import HALF_TURN
from ..optimization.singular_shapes import VERIFY_SLACK as SINGULAR_SLACK
from ..optimization.singular_shapes import singular_distance
from ..simulation.reconstruction import SimulationStopped


def circle_over_ccf_peak(system, direction_index: int, grid: int = 21) -> Gait:
    """n = 2: a circle centred where |D(-A)| in the direction peaks, inside the limits."""
    from ..geometry.constraint_curvature import curvature_from

    lo, hi = system.shape_lower, system.shape_upper
    lo = np.where(np.isfinite(lo), lo, -1.0)
    hi = np.where(np.isfinite(hi), hi, 1.0)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    axes = [np.linspace(m - 0.6 * h, m + 0.6 * h, grid) for m, h in zip(mid, half)]
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    data = system.evaluate(mesh)
    D = curvature_from(system.group, data.A, data.dA)[:, direction_index, 0, 1]
    center = mesh[int(np.argmax(np.abs(D)))]
    radius = 0.35 * float(np.min(half))
    radius = min(radius, *(center - lo - 0.02 * half), *(hi - center - 0.02 * half))
    return Gait.circle(system.name, 2, (0, 1), center, max(radius, 0.05 * float(np.min(half))))


def initial_seeds(system, init: str, direction_index: int, starts: int = 1, order: Optional[int] = None,
                  joint_limit: Optional[float] = None) -> list:
    """(label, gait) starts of a run: ``curvature`` (the seeds read off the direction's curvature and the
    reference gait, best first, the first ``starts``; with ``joint_limit``, each scaled into it), ``circle``
    or a gait file (one start)."""
    if init == "curvature":
        from ..optimization.seeds import default_seeds

        fallback = initial_gait(system, "circle", direction_index)
        ranked = [(f"{label} ({eff:.3g} in the original frame)", gait)
                  for eff, label, gait in default_seeds(system, direction_index, fallback)]
        if joint_limit:  # a seed that leaves +-joint_limit is shrunk towards the straight shape to fit
            ranked = [(label, _within(gait, joint_limit)) for label, gait in ranked]
        seeds = ranked[:max(starts, 1)]
    else:
        seeds = [(init, initial_gait(system, init, direction_index))]
    return [(label, gait.with_order(order) if order else gait) for label, gait in seeds]


def _within(gait: Gait, limit: float) -> Gait:
    """The gait scaled (centre and amplitudes) so that every shape variable stays within 0.95 limit."""
    worst = float(np.abs(gait(uniform_phases(1024))).max())
    if worst <= 0.95 * limit:
        return gait
    f = 0.95 * limit / worst
    return Gait(gait.system, f * gait.a0, f * gait.a, f * gait.b)


def initial_gait(system, init: str, direction_index: int) -> Gait:
    """``circle`` (n = 2: over the CCF peak; else the reference gait) or a gait file."""
    if init == "circle":
        if system.n == 2 and system.metric_kind != "kinematic" and not is_chain(system):
            return circle_over_ccf_peak(system, direction_index)
        # Chains: the reference circle about the straight shape, where their
        # forward CCF peaks by symmetry. Kinematic systems' CCF peaks sit on
        # their singular shapes; higher dimensions start from the reference
        # gait (or a smaller model's optimum).
        return reference_gait(system, 0.8)
    return Gait.load(init)


@dc.dataclass
class OptimizationRunConfig:
    system: str = ""
    direction: str = ""
    init: str = "circle"
    options: GaitOptimizationOptions = dc.field(default_factory=GaitOptimizationOptions)


RESULT_FILES = ("gait.json", "result.json")
# The files of one result, published together (files/result_folders.py).
RESULT_UNIT = ("gait.json", "result.json", "config.yaml", "provenance.json")
# A stopped or constraint-breaking run that would replace a solved result
# goes into this subfolder instead (a unit of its own).
UNFINISHED = "unfinished"


def existing_result(out_dir) -> Optional[dict]:
    """The result.json summary in ``out_dir`` (or a stub if only gait.json is there), else None."""
    out_dir = Path(out_dir)
    if not any((out_dir / name).exists() for name in RESULT_FILES):
        return None
    try:
        return json.loads((out_dir / "result.json").read_text())
    except (OSError, ValueError):
        return {}


def _own_leftover(name: str) -> bool:
    """A temporary entry of an earlier, killed publication of DIR/unfinished."""
    return name.startswith(temporary_prefix(UNFINISHED))


def check_result_folder(out_dir, overwrite: bool, inputs=()) -> None:
    """Refuse, before any work, a folder that already holds a result (unless ``overwrite``) or anything else.

    A result folder holds one result and nothing else (RESULT_UNIT and
    ``unfinished/``), since a new result replaces it as a whole; it must not
    hold an input of the run, and its parent must be writable (the new
    folder is written beside it and renamed into place).
    """
    out_dir = Path(out_dir)
    entries = []
    if out_dir.is_dir():
        try:
            entries = [p.name for p in out_dir.iterdir() if not _own_leftover(p.name)]
        except OSError as e:
            raise UserError(f"--out {shorten(out_dir)}: cannot list the folder ({e.strerror}); check its "
                            "permissions") from None
    others = sorted(set(entries) - set(RESULT_UNIT) - {UNFINISHED})
    if others:
        listed = ", ".join(shorten(n, 60) for n in others[:3]) + (", ..." if len(others) > 3 else "")
        raise UserError(f"--out {shorten(out_dir)} holds other files ({listed}); a result folder holds one result "
                        "only and is replaced as a whole: give a new or empty folder")
    previous = existing_result(out_dir)
    if entries and not overwrite:
        what = ", ".join(f"{k} {shorten(previous[k], 60)}" for k in ("system", "direction", "outcome", "efficiency_exact")
                         if previous and k in previous)
        raise UserError(f"{shorten(out_dir)} already holds a result ({what or ', '.join(entries)}); pass --overwrite "
                        "to replace it or give another --out")
    refuse_inputs_inside(out_dir, inputs)
    parent = Path(os.path.abspath(out_dir)).parent
    if out_dir.exists() and not os.access(parent, os.W_OK | os.X_OK):
        raise UserError(f"--out {shorten(out_dir)}: cannot write in its parent folder {shorten(parent)} (permission "
                        "denied), where the new result is written before it replaces the folder; give another --out")


def gait_sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def write_unit(folder: Path, gait: Gait, summary: dict, config_yaml: str) -> None:
    """The four files of a result into ``folder`` (a temporary folder); records the gait's hash in the summary."""
    gait.save(folder / "gait.json")
    summary["gait_sha256"] = gait_sha256(folder / "gait.json")
    write_json_atomic(folder / "result.json", summary)
    write_provenance(folder, config_yaml)


def run_optimization(system, init_gait, out_dir, direction: Optional[str] = None,
                     options: Optional[GaitOptimizationOptions] = None, init_label: str = "", progress=print,
                     overwrite: bool = False, inputs=()) -> dict:
    """Optimise, check, and save into ``out_dir``; returns the summary written to result.json.

    A folder that holds a result is refused unless ``overwrite``; even then a
    run that stopped early or breaks a constraint does not replace a solved
    result: it is written to ``out_dir/unfinished`` instead (the summary's
    ``out_dir`` says where). Each is published as one unit (gait.json,
    result.json with the gait's SHA-256, config.yaml, provenance.json) under
    the folder's lock. Signals are caught for the whole run, so the files are
    written even after a second Ctrl-C.
    """
    options = options or GaitOptimizationOptions()
    out_dir = Path(out_dir)
    with result_folder_lock(out_dir):
        check_result_folder(out_dir, overwrite, inputs)
        return _run_locked(system, init_gait, out_dir, direction, options, init_label, progress)


def _run_locked(system, init_gait, out_dir, direction, options, init_label, progress) -> dict:
    direction = direction or system.direction
    stop = StopRequest()
    with stop_on_signals(stop):
        # One gait, or (label, gait) starts: the best is kept, with how far the starts agreed.
        seeds = [(init_label, init_gait)] if isinstance(init_gait, Gait) else list(init_gait)
        result, starts = optimize_from_starts(system, seeds, direction, options, progress=progress, stop=stop)
        if result.gait is None:
            if stop.reason == TIME_LIMIT:
                raise UserError(f"--time-limit {options.solver.time_limit:g}: the time limit ran out before the first "
                                "evaluation, so there is no gait to save (nothing was written); give a longer limit, "
                                "or 0 for none")
            raise Interrupted(f"{stop.reason} before the first evaluation: nothing to save", stop)
        # A solve that did not converge keeps its gait too (nothing is thrown
        # away), marked "not converged" with the constraints it breaks.
        summary = _summary(system, result, direction, options, stop)
        summary["starts"] = starts
        previous = existing_result(out_dir)
        target = out_dir
        if previous and previous.get("outcome", "solved") == "solved" and not result.success:
            target = out_dir / UNFINISHED
            recover(target)
        summary["out_dir"] = str(target)
        if stop.signal is not None:
            summary["signal"] = int(stop.signal)
        run_config = OptimizationRunConfig(system=system.name, direction=direction, init=init_label, options=options)
        config_yaml = yaml_dump_typed(run_config)
        publish_folder(target, lambda tmp: write_unit(tmp, result.gait, summary, config_yaml), replace=True)
    return summary


class Interrupted(UserError):
    """A run stopped before it had anything to save."""

    def __init__(self, message, stop):
        super().__init__(message)
        self.exit_code = stop.exit_code()


# The simulator's and the optimiser's (Magnus) exact efficiency of the
# result must agree to this (relative): a check against mistakes, not a
# measure of accuracy. The optimiser's 24-step integrator is ~1e-9 accurate
# on the shipped straight-swimming optima, ~4e-5 on a 3-link gait that turns
# 2.6 rad a cycle.
INTEGRATOR_AGREEMENT = 1e-3


class _NewSignal:
    """True once a signal arrives after this was made (the final check of a stopped run)."""

    def __init__(self, stop: StopRequest):
        self.stop, self.count = stop, stop.count

    def __bool__(self) -> bool:
        return self.stop.count > self.count


# Wall time [s] the final check's simulation may take (the time limit and a
# signal stop it sooner): a gait near a singular shape can make Drake's error
# control crawl.
SIMULATION_BUDGET = 120.0
STOPPED_SIMULATION_BUDGET = 15.0


def check_budget(stopped: bool, time_limit: float, elapsed: float) -> float:
    """Wall time [s] the final check's simulation may take: short after a stop; within what the time limit
    leaves (but at least the short budget) when one is set; SIMULATION_BUDGET at most."""
    if stopped:
        return STOPPED_SIMULATION_BUDGET
    if time_limit > 0:
        return min(SIMULATION_BUDGET, max(STOPPED_SIMULATION_BUDGET, time_limit - elapsed))
    return SIMULATION_BUDGET


def _summary(system, result, direction, options, stop=None) -> dict:
    """result.json: every figure measured on the saved gait, in its own optimal coordinates."""
    gait = result.gait
    # A run already stopped (a signal, the time limit) gets a short check, which a further signal ends.
    stopped = bool(stop)
    later = _NewSignal(stop) if stop is not None else None
    try:
        report = optimal_displacement_report(system, gait, exact="simulator", coords=result.coordinates,
                                             direction=direction, stop=later,
                                             budget=check_budget(stopped, options.solver.time_limit, result.wall_time_s))
        gap = abs(report["efficiency"] - result.efficiency_exact) / max(abs(result.efficiency_exact), 1e-12)
    except (SimulationStopped, SingularConnectionError) as e:
        # Reported from the optimiser's integrator (its steps' shapes), and marked: unconfirmed.
        report = optimal_displacement_report(system, gait, exact="fast", coords=result.coordinates,
                                             direction=direction)
        gap = float("inf")
        # The value is unknown: the simulation did not finish (recorded as null).
        result.violations.append(Violation("integrator agreement", None, INTEGRATOR_AGREEMENT,
                                           f"{e}; the figures are the optimiser's integrator's, unconfirmed"))
        if result.success:
            result.outcome = VIOLATED
    if np.isfinite(gap) and gap > INTEGRATOR_AGREEMENT:
        result.violations.append(Violation(
            "integrator agreement", gap, INTEGRATOR_AGREEMENT,
            f"Drake's simulator gives efficiency {report['efficiency']:.6g}, the optimiser's integrator "
            f"{result.efficiency_exact:.6g}"))
        if result.success:
            result.outcome = VIOLATED
    summary = {
        "system": system.name, "direction": direction, "outcome": result.outcome,
        "efficiency_exact": report["efficiency"], "efficiency_cbvi": report["efficiency_cbvi"],
        "displacement_exact": report["exact"], "displacement_cbvi": report["cbvi"],
        "path_length": report["path_length"], **({"effort": report["effort"]} if "effort" in report else {}),
        "violations": [v.to_dict() for v in result.violations],
        "solver": result.solver, "objective": options.objective,
        "coordinates_update": options.coordinates.update, "status": result.status,
        "success": result.success, "interrupted": result.outcome == INTERRUPTED,
        "time_limit_reached": result.outcome == TIME_LIMIT, "evaluations": result.evaluations,
        "rounds": result.rounds, "wall_time_s": result.wall_time_s, "coordinates": result.coordinates.settings(),
        "frame": "optimal coordinates of the gait", "heading": report["heading"],
    }
    # The efficiency's denominator (what a fixed step minimises), measured on the saved gait.
    summary["cost"] = cost_of(system, report)
    if options.step:
        labels = COMPONENT_LABELS[system.config.group]
        summary["step"] = dict(options.step)
        summary["step_made"] = {label: float(v) for label, v in zip(labels, report["exact"])}
    if not system.planar:
        summary["rotation_axis_body_mean"] = report["rotation_axis_body_mean"]
        summary["rotation_axis_angle_deg"] = report["rotation_axis_angle_deg"]
    summary["boundaries"] = _boundaries(system, gait, report)
    singular = singular_distance(system, gait)
    if singular is not None:
        summary["singular_distance"] = singular["distance"]
    summary["solver_log"] = result.solver_output[:SOLVER_LOG_LINES]
    return summary


# Lines of the solvers' native output kept in result.json.
SOLVER_LOG_LINES = 200


def _boundaries(system, gait, report) -> list:
    """The bounds the gait sits on that set its efficiency, not the objective (a boundary optimum), as sentences."""
    out = []
    if not system.planar:
        angle = float(np.linalg.norm(report["exact"]))
        if angle >= 0.995 * HALF_TURN:
            out.append(f"one cycle turns {angle:.4g} rad, at the half-turn boundary: the efficiency rises up to it "
                       "and has no interior optimum here (a fixed-step gait sets the turn instead)")
    singular = singular_distance(system, gait)
    if singular is not None and (1 - SINGULAR_SLACK) * singular["limit"] <= singular["distance"] <= 1.01 * singular["limit"]:
        out.append(f"the gait runs at the stated distance {singular['limit']:g} from the singular shapes (relative "
                   "conditioning of the constraints): the efficiency grows towards them")
    return out


def optimize_in_sequence(names, seed_for, output_dir, options, stem, columns, progress=print):
    """Optimise systems one after another, each seeded by ``seed_for(system, previous_gait)``.

    ``names``: system names, or (label, system name, options) triples for
    variants of one system (e.g. with and without its symmetry). ``seed_for``
    returns (gait, label); the first call gets ``previous_gait`` None. Each
    run goes to ``output_dir/LABEL`` (a study's own work folder: an earlier
    run there is replaced, except that an unfinished run never replaces a
    solved one); the table ``stem.csv/.md`` has the common columns plus
    ``columns(summary)``. It is written also when interrupted, with the runs
    that finished (``results_io.publish`` copies them into a results folder).
    """
    import sys

    from ..files.results_io import write_table
    from ..mechanics.systems import cached_system

    output_dir = Path(output_dir)
    rows, previous = [], None
    try:
        for spec in names:
            name, system_name, run_options = (spec, spec, options) if isinstance(spec, str) else spec
            system = cached_system(system_name)
            gait, label = seed_for(system, previous)
            progress(f"== {name}: seeded by {label}")
            summary = run_optimization(system, gait, path_in(output_dir, name), options=run_options, init_label=label,
                                       progress=progress, overwrite=True)
            previous = Gait.load(Path(summary["out_dir"]) / "gait.json")
            rows.append({"system": name, "n": system.n, "seed": label, "outcome": summary["outcome"],
                         "efficiency_exact": summary["efficiency_exact"],
                         "efficiency_cbvi": summary["efficiency_cbvi"], **columns(summary),
                         "status": summary["status"], "evaluations": summary["evaluations"],
                         "wall_time_s": summary["wall_time_s"]})
            if summary["interrupted"] or summary["time_limit_reached"]:
                raise KeyboardInterrupt
    except KeyboardInterrupt:
        print("interrupted: writing what was finished", file=sys.stderr)
        if rows:
            write_table(output_dir, stem, rows)
        raise
    write_table(output_dir, stem, rows)
    return rows
