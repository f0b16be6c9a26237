"""A gait optimization run as a unit of work: initial guess, solve, check, save.

``run_optimization`` writes into an output folder, atomically:
``gait.json`` (the gait format), ``result.json`` (efficiencies, exact
displacement in the optimal coordinates, solver, status, iterations, wall
time) and ``config.yaml`` (the resolved options) with ``provenance.json``.
A failed solve writes nothing and raises; an interrupted one saves the best
gait so far, marked as interrupted.
"""


import dataclasses as dc
from pathlib import Path
from typing import Optional

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from .atomic_files import write_json_atomic
from .errors import UserError
from .gait import Gait
from .gait_library import is_chain, reference_gait
from .gait_optimization import GaitOptimizationOptions, optimize_gait
from .optimal_frame import optimal_displacement_report
from .results_io import write_provenance


def circle_over_ccf_peak(system, direction_index: int, grid: int = 21) -> Gait:
    """n = 2: a circle centred where |D(-A)| in the direction peaks, inside the limits."""
    from .locomotion_system import curvature_from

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


def run_optimization(system, init_gait: Gait, out_dir, direction: Optional[str] = None,
                     options: Optional[GaitOptimizationOptions] = None, init_label: str = "", progress=print) -> dict:
    options = options or GaitOptimizationOptions()
    out_dir = Path(out_dir)
    direction = direction or system.direction
    result = optimize_gait(system, init_gait, direction, options, progress=progress)
    if not result.success and not result.interrupted:
        raise UserError(
            f"{system.name}: the {result.solver} solver did not converge ({result.status}) after "
            f"{result.iterations} evaluations; nothing was written to {out_dir}. Try --solver ipopt, another --init, "
            "or more iterations")
    gait = result.gait
    system.check_shape(gait(2 * np.pi * np.arange(1024) / 1024))
    report = optimal_displacement_report(system, gait, exact="simulator", coords=result.coordinates)
    summary = {
        "system": system.name, "direction": direction,
        "efficiency_exact": report["efficiency"], "efficiency_cbvi": report["efficiency_cbvi"],
        "displacement_exact": report["exact"], "displacement_cbvi": report["cbvi"],
        "path_length": report["path_length"], **({"effort": report["effort"]} if "effort" in report else {}),
        "solver": result.solver, "status": result.status, "success": result.success,
        "interrupted": result.interrupted, "iterations": result.iterations, "rounds": result.rounds,
        "wall_time_s": result.wall_time_s, "coordinates": result.coordinates.settings(),
        "frame": "optimal coordinates of the gait",
    }
    run_config = OptimizationRunConfig(system=system.name, direction=direction, init=init_label, options=options)
    write_provenance(out_dir, yaml_dump_typed(run_config))
    gait.save(out_dir / "gait.json")
    write_json_atomic(out_dir / "result.json", summary)
    return summary


def optimize_in_sequence(names, seed_for, output_dir, options, stem, columns, publish_to=None, progress=print):
    """Optimise systems one after another, each seeded by ``seed_for(system, previous_gait)``.

    ``seed_for`` returns (gait, label); the first call gets ``previous_gait``
    None. Each run goes to ``output_dir/NAME``; the table ``stem.csv/.md``
    has the common columns plus ``columns(summary)``. It is written also when
    interrupted, with the runs that finished. ``publish_to``: a results folder
    that receives ``gaits/NAME.json`` and ``stem.md``.
    """
    import shutil
    import sys

    from .results_io import write_table
    from .systems import cached_system

    output_dir = Path(output_dir)
    rows, previous = [], None
    try:
        for name in names:
            system = cached_system(name)
            gait, label = seed_for(system, previous)
            progress(f"== {name}: seeded by {label}")
            summary = run_optimization(system, gait, output_dir / name, options=options, init_label=label,
                                       progress=progress)
            previous = Gait.load(output_dir / name / "gait.json")
            rows.append({"system": name, "n": system.n, "seed": label, "efficiency_exact": summary["efficiency_exact"],
                         "efficiency_cbvi": summary["efficiency_cbvi"], **columns(summary),
                         "status": summary["status"], "evaluations": summary["iterations"],
                         "wall_time_s": summary["wall_time_s"]})
            if summary["interrupted"]:
                raise KeyboardInterrupt
    except KeyboardInterrupt:
        print("interrupted: writing what was finished", file=sys.stderr)
        if rows:
            write_table(output_dir, stem, rows)
        raise
    write_table(output_dir, stem, rows)
    if publish_to is not None:
        publish_to = Path(publish_to)
        for row in rows:
            shutil.copyfile(output_dir / row["system"] / "gait.json", publish_to / "gaits" / f"{row['system']}.json")
        shutil.copyfile(output_dir / f"{stem}.md", publish_to / f"{stem}.md")
    return rows
