"""The paper's gait optimization scheme beside the default one, on the six paper systems.

The paper's scheme (Yang, Bass and Hatton, 2024) maximises the cBVI
efficiency with the optimal coordinates re-solved at every evaluation, in
one solve (``objective: cbvi``, ``coordinates: {update: evaluation}``); the
default maximises the exact efficiency (6th-order Magnus) in rounds with the
coordinates fixed and then re-solved at every evaluation
(``GaitOptimizationOptions()``). Both start from
the seeds of the swimmer and Cassie studies: the 3-link swimmer from the
circle, each longer swimmer from the committed optimum of the one before
(``gaits_folder``), the reduced Cassie from its reference gait, the full
one from the reduced optimum. Every gait reached is then measured the same
way, apart from the optimiser: the exact displacement (Drake's Simulator)
in optimal coordinates solved anew for that gait, as in the swimmer and
Cassie tables. Writes ``paper_scheme.csv/.md`` (one row per system and
scheme: efficiencies, solver status, evaluations, wall time) and each
reached gait as ``SYSTEM.SCHEME.gait.json``.

    python studies/paper_scheme.py --out out/paper_scheme [--systems swimmer_3] [--max-iterations 5] [--publish results]
"""

import dataclasses as dc
import sys
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.analysis import optimal_displacement_report
from drake_geomp.app import gait_files, initial_gait, study_main
from drake_geomp.files import path_in, write_provenance, write_table
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system
from drake_geomp.optimization import (
    CoordinateOptions,
    GaitOptimizationOptions,
    SolverOptions,
    embed_reduced_gait,
    optimize_gait,
    refine_chain_gait,
)

REPO = Path(__file__).resolve().parents[1]

# The system whose optimum seeds each one, as in the swimmer and Cassie studies.
SEEDED_BY = {"swimmer_6": "swimmer_3", "swimmer_9": "swimmer_6", "swimmer_12": "swimmer_9",
             "cassie_full": "cassie_reduced"}


@dc.dataclass
class Config:
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_3", "swimmer_6", "swimmer_9", "swimmer_12",
                                                           "cassie_reduced", "cassie_full"])
    # Optimal gaits SYSTEM.json (relative to the repository) that seed the next system.
    gaits_folder: str = "results/gaits"
    # Iteration cap of each solver round for both schemes (0: the options' default).
    max_iterations: int = 0
    # Seconds between progress lines of the optimiser (0: silent).
    progress_every: float = 10.0
    random_seed: int = 0


def schemes(config: Config):
    """{name: options}: the paper's scheme and the default, with the config's caps."""
    caps = {"progress_every": config.progress_every}
    if config.max_iterations:
        caps["max_iterations"] = config.max_iterations
    # The paper's scheme is one solve: the cBVI objective in coordinates
    # re-solved at every evaluation, for as many iterations as the default.
    solver = SolverOptions(**caps)
    paper = GaitOptimizationOptions(objective="cbvi", solver=dc.replace(solver, rounds=1), coordinates=CoordinateOptions(
        update="evaluation", live_iterations=solver.max_iterations))
    return {"paper": paper, "default": GaitOptimizationOptions(solver=solver)}


def seed_for(system, config: Config):
    """(gait, label): the seed the swimmer and Cassie studies give ``system``."""
    previous = SEEDED_BY.get(system.name)
    path = REPO / config.gaits_folder / f"{previous}.json" if previous and config.gaits_folder else None
    if path is None or not path.is_file():
        gait = initial_gait(system, "circle", system.direction_index)
        return gait, "circle" if system.n == 2 and system.planar else "reference gait"
    gait = Gait.load(path)
    if system.planar:
        return refine_chain_gait(gait, system.n, system.name), f"{previous} optimum"
    return embed_reduced_gait(gait, cached_system(previous), system), f"{previous} optimum"


def compare(system, config: Config, output_dir: Path) -> List[dict]:
    """Both schemes on one system from the same seed: one row each."""
    seed, label = seed_for(system, config)
    rows = []
    for scheme, options in schemes(config).items():
        print(f"== {system.name}, {scheme} scheme, seeded by {label}", flush=True)
        result = optimize_gait(system, seed, options=options)
        result.gait.save(path_in(output_dir, system.name, f".{scheme}.gait.json"))
        measured = optimal_displacement_report(system, result.gait, exact="simulator")
        rows.append({"system": system.name, "n": system.n, "scheme": scheme, "objective": options.objective,
                     "coordinates_update": options.coordinates.update, "seed": label,
                     "efficiency_exact": measured["efficiency"], "efficiency_cbvi": measured["efficiency_cbvi"],
                     "optimiser_efficiency_exact": result.efficiency_exact, "status": result.status,
                     "outcome": result.outcome, "success": result.success, "evaluations": result.evaluations, "wall_time_s": result.wall_time_s})
        print(f"   efficiency (exact, measured) {rows[-1]['efficiency_exact']:.6f}, {result.status}, "
              f"{result.wall_time_s:.1f} s", flush=True)
    return rows


def run(config: Config, output_dir: Path) -> List[dict]:
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    rows = []
    try:
        for name in config.systems:
            rows += compare(cached_system(name), config, output_dir)
    except KeyboardInterrupt:
        print("interrupted: writing the rows computed so far", file=sys.stderr)
        if rows:
            write_table(output_dir, "paper_scheme", rows)
        raise
    write_table(output_dir, "paper_scheme", rows)
    return rows


def inputs(config: Config) -> list:
    """The files the study reads."""
    return gait_files(REPO / config.gaits_folder)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/paper_scheme", options={
        "--systems": dict(nargs="*", help="systems (default: the six paper systems)"),
        "--max-iterations": dict(type=int, help="iteration cap of each solver round, both schemes")}, inputs=inputs)


if __name__ == "__main__":
    main()
