"""A gait family as a unit of work: the max-efficiency gait, the members by continuation, the files.

``run_family`` writes into its output folder, each file atomically and as
soon as it is known, so a family stopped by Ctrl-C keeps every member it
solved:

- ``optimum.json``: the max-efficiency gait the family starts from;
- ``members/step_NN.json``: each member's gait (NN in the order solved);
- ``family.csv`` / ``family.md``: step, cost, efficiency, cost per step,
  outcome, evaluations and time of every member, rewritten after each;
- ``family.json``: the summary (the max-efficiency gait's step and
  efficiency, the least cost per step, the small-step exponent and the
  local slopes), and ``family.png`` / ``.pdf``, written at the end;
- ``config.yaml`` and ``provenance.json``.

A folder that holds another family is refused unless ``overwrite``; a
folder holding anything else is refused.
"""

import dataclasses as dc
from pathlib import Path
from typing import List, Optional, Sequence

from pydrake.common.yaml import yaml_dump_typed

from ..errors import UserError
from ..files.atomic_files import write_json_atomic
from ..files.output_paths import path_in, shorten
from ..files.results_io import write_provenance, write_table
from ..geometry.gait import Gait
from ..mechanics.system_config import COMPONENT_LABELS, direction_index
from ..optimization.gait_family import (
    GRID_STEPS,
    FamilyMember,
    follow_family,
    follow_grid,
    local_slopes,
    small_step_exponent,
)
from ..optimization.gait_optimization import SOLVED, GaitOptimizationOptions, optimize_gait, verify_gait
from ..optimization.interruption import StopRequest, stop_on_signals
from ..visualization.family_figures import plot_family, plot_grid

FAMILY_FILES = ("optimum.json", "family.csv", "family.md", "family.json", "family.png", "family.pdf",
                "config.yaml", "provenance.json", "members")
COLUMNS = ("step", "component", "steer_component", "steer", "outcome", "cost", "efficiency", "cost_per_step", "cbvi_error", "magnus3_error",
           "evaluations", "time_s", "seed", "coordinates_update", "ways_tried", "broken")


@dc.dataclass
class FamilyRunConfig:
    system: str = ""
    direction: str = ""
    optimum: str = ""
    steps: List[float] = dc.field(default_factory=list)
    steer: str = ""
    steer_steps: List[float] = dc.field(default_factory=list)
    options: GaitOptimizationOptions = dc.field(default_factory=GaitOptimizationOptions)


def check_family_folder(out_dir: Path, overwrite: bool) -> None:
    """Refuse, before any work, a folder that holds another family (unless ``overwrite``) or anything else."""
    if not out_dir.is_dir():
        return
    entries = sorted(p.name for p in out_dir.iterdir())
    others = [n for n in entries if n not in FAMILY_FILES and not n.startswith(".")]
    if others:
        raise UserError(f"--out {shorten(out_dir)} holds other files ({', '.join(others[:3])}); a family folder holds "
                        "one family only: give a new or empty folder")
    if entries and not overwrite:
        raise UserError(f"{shorten(out_dir)} already holds a family; pass --overwrite to replace it or give another "
                        "--out")


def max_efficiency_gait(system, k: int, seed: Gait, options: GaitOptimizationOptions, progress) -> Gait:
    """``optimize`` from ``seed`` in direction k; the gait if solved, else a clear error."""
    from ..mechanics.system_config import DIRECTIONS

    label = DIRECTIONS[system.config.group][k]  # the direction (pitch), not the component's name (rot_y)
    progress(f"the max-efficiency gait in {label} first (the family starts there)")
    result = optimize_gait(system, seed, label, dc.replace(options, step={}), progress=progress)
    if result.outcome != SOLVED:
        why = "; ".join(v.message for v in result.violations) or result.status
        raise UserError(f"{system.name}: the max-efficiency gait in {label} was not found ({result.outcome}: {why}); "
                        "start the family from a gait file instead (--from GAIT)")
    return result.gait


def run_family(system, direction: str, out_dir, options: GaitOptimizationOptions, optimum: Optional[Gait] = None,
               seed: Optional[Gait] = None, steps: Optional[Sequence[float]] = None, progress=print,
               overwrite: bool = False, optimum_label: str = "", steer: str = "",
               steer_steps: Sequence[float] = ()) -> dict:
    """Follow the family of ``direction`` from ``optimum`` (or from the max-efficiency gait optimised from
    ``seed``) and write its files into ``out_dir``; returns the summary written to family.json. With
    ``steer`` (a second component) and its ``steer_steps``: the steering grid over both."""
    out_dir = Path(out_dir)
    check_family_folder(out_dir, overwrite)
    k = direction_index(system.config, direction)
    component = COMPONENT_LABELS[system.config.group][k]  # the step's name for it (x, theta, rot_y, ...)
    stop = StopRequest()
    with stop_on_signals(stop):
        if optimum is None:
            optimum, optimum_label = max_efficiency_gait(system, k, seed, options, progress), "optimised here"
        _, exact, _, violations = verify_gait(system, optimum, k, dc.replace(options, step={}))
        if violations:
            raise UserError(f"the starting gait ({optimum_label}) breaks its constraints: "
                            + "; ".join(v.message for v in violations) + "; start from a solved max-efficiency gait")
        s_opt, efficiency_opt = float(exact.vector[k]), float(exact.efficiency)
        if not (s_opt > 0 and efficiency_opt > 0):
            raise UserError(f"the starting gait ({optimum_label}) does not move forward in {direction} "
                            f"(step {s_opt:.3g}); start from a max-efficiency gait in {direction}")
        (out_dir / "members").mkdir(parents=True, exist_ok=True)
        optimum.save(out_dir / "optimum.json")
        write_provenance(out_dir, yaml_dump_typed(FamilyRunConfig(
            system=system.name, direction=direction, optimum=optimum_label, steps=list(steps or []),
            steer=steer, steer_steps=list(steer_steps), options=options)))
        progress(f"{system.name} family in {direction}: the max-efficiency gait steps {s_opt:.6g} per cycle at "
                 f"efficiency {efficiency_opt:.6g} (exact, in its own optimal coordinates)")
        rows = []

        def save(member: FamilyMember) -> None:
            index = len(rows)
            row = {**member.row(component), "gait": f"members/step_{index:02d}.json"}
            if member.result.gait is not None:
                member.result.gait.save(path_in(out_dir / "members", f"step_{index:02d}", ".json"))
                row.update(prediction_errors(system, member.result))
            rows.append(row)
            columns = [c for c in COLUMNS + ("gait",) if steer or c not in ("steer_component", "steer")]
            write_table(out_dir, "family", sorted(rows, key=lambda r: (abs(r["step"]), r.get("steer", 0.0))),
                        columns)

        if steer:
            grid = list(steps) if steps else [f * s_opt for f in GRID_STEPS]
            members = follow_grid(system, optimum, component, s_opt, steer, grid, steer_steps, options, progress,
                                  stop, save)
        else:
            members = follow_family(system, optimum, component, s_opt, options, steps, progress, stop, save)
    summary = family_summary(system, direction, s_opt, efficiency_opt, members, stop)
    summary["optimum"] = optimum_label
    write_json_atomic(out_dir / "family.json", summary)
    if rows and steer:
        plot_grid(rows, component, steer, f"{system.name}: the cheapest gait for each step in {direction} and "
                  f"{steer}", out_dir)
    elif rows:
        plot_family(rows, s_opt, efficiency_opt, component, f"{system.name}: the cheapest gait for each step in "
                    f"{direction}", out_dir, exponent=summary["small_step_exponent"])
    return summary


def prediction_errors(system, result) -> dict:
    """How far the cBVI and the third-order Magnus prediction are from the exact displacement of the
    member's gait, each as |prediction - exact| / |exact|, in the gait's own optimal coordinates."""
    import numpy as np

    from ..analysis.displacement_reports import optimal_displacement_report

    report = optimal_displacement_report(system, result.gait, exact="fast", coords=result.coordinates)
    exact = np.asarray(report["exact"])
    size = max(float(np.linalg.norm(exact)), 1e-300)
    return {f"{name}_error": float(np.linalg.norm(np.asarray(report[name]) - exact) / size)
            for name in ("cbvi", "magnus3")}


def family_summary(system, direction, s_opt, efficiency_opt, members, stop) -> dict:
    """family.json: the starting gait's step and efficiency, the members' figures and slopes."""
    solved = [m for m in members if m.solved and not m.steer]
    at_opt = next((m for m in members if m.step == s_opt and not m.steer), None)
    least = min(solved, key=lambda m: m.result.cost_exact / abs(m.step), default=None)
    return {
        "system": system.name, "direction": direction, "step_max_efficiency": s_opt,
        "efficiency_max": efficiency_opt,
        # The member at the max-efficiency gait's step: its cost per step times that efficiency is 1.
        "consistency": (at_opt.result.cost_exact / abs(s_opt) * efficiency_opt
                        if at_opt is not None and at_opt.solved else None),
        "least_cost_per_step": (least.result.cost_exact / abs(least.step) if least else None),
        "least_cost_per_step_at": least.step if least else None,
        "small_step_exponent": small_step_exponent(members),
        "local_slopes": [{"from": a, "to": b, "slope": s} for a, b, s in local_slopes(members)],
        "members": len(members), "solved": sum(1 for m in members if m.solved),
        "largest_solved_step": max((abs(m.step) for m in solved), default=None),
        "smallest_solved_step": min((abs(m.step) for m in solved), default=None),
        "stopped": stop.reason if stop else None,
        "evaluations": sum(m.result.evaluations for m in members),
        "wall_time_s": sum(m.wall_time_s for m in members),
        "frame": "optimal coordinates of each gait",
    }
