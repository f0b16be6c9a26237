"""Gait families: the cheapest gait for each step, and how well each prediction tracks the exact step.

For each family SYSTEM:DIRECTION in ``Config.families`` (``drake-geomp
family``): the max-efficiency gait (the published optimum in
``results/gaits/SYSTEM.json`` for the system's own direction, otherwise
optimised from the default seed), then the fixed-step optimum from about
0.05 to 8 times that gait's own step, each member started from its
neighbour, up to the first step out of reach. Writes

- ``gait_families.csv/.md``: one row per family: the max-efficiency step
  and efficiency, the consistency (the member at that step: its cost per
  step times that efficiency, 1 in theory), the least cost per step, the
  exponent of cost against step between the two smallest steps (1/2 in
  theory for a path-length cost), the smallest and largest step solved,
  the largest error of the cBVI and of the third-order Magnus prediction
  over the family (relative to the exact step, in each gait's own optimal
  coordinates), evaluations and time;
- ``gait_family_members.csv/.md``: every member;
- each family's folder (``SYSTEM_DIRECTION/``, see ``app/family_runs``)
  with its figure, published as ``figures/family_SYSTEM_DIRECTION.png``
  and its gaits under ``gaits/families/SYSTEM_DIRECTION/``.

    python studies/gait_families.py --out out/gait_families [--families swimmer_3:x ...] [--publish results]
"""

import csv
import dataclasses as dc
import sys
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp import UserError
from drake_geomp.app import initial_seeds, run_family, study_main
from drake_geomp.files import path_in, write_provenance, write_table
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system, direction_index
from drake_geomp.optimization import GaitOptimizationOptions, SolverOptions

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    # SYSTEM:DIRECTION, smallest first (a study cut short has the most families).
    families: List[str] = dc.field(default_factory=lambda: [
        "swimmer_3:x", "swimmer_3:theta", "swimmer_6:x", "swimmer_6:theta", "kinematic_snake_3:x",
        "kinematic_snake_3:theta", "swimmer_12:x", "swimmer_12:theta"])
    # Where the max-efficiency gaits of the systems' own directions are read from.
    gaits: str = "results/gaits"
    # Each member's wall-time limit [s] (0: none).
    time_limit: float = 300.0


def parse_family(text: str) -> tuple:
    system, sep, direction = text.partition(":")
    if not sep or not system or not direction:
        raise UserError(f"family {text!r}: write SYSTEM:DIRECTION, e.g. swimmer_3:x")
    return system, direction


def starting_point(system, direction: str, config: Config):
    """(optimum gait or None, seed gait or None, label): the published optimum of the system's own direction,
    else the default seed to optimise from."""
    published = path_in(REPO / config.gaits, system.name, ".json")
    if direction == system.direction and published.is_file():
        return Gait.load(published), None, f"{config.gaits}/{published.name}"
    k = direction_index(system.config, direction)
    return None, initial_seeds(system, "curvature", k)[0][1], ""


def summary_row(name: str, summary: dict, rows: list) -> dict:
    solved = [r for r in rows if r["outcome"] == "solved"]
    worst = {key: max((float(r[key]) for r in solved if r.get(key) not in (None, "")), default=float("nan"))
             for key in ("cbvi_error", "magnus3_error")}
    return {"family": name, "step_max_efficiency": summary["step_max_efficiency"],
            "efficiency_max": summary["efficiency_max"], "consistency": summary["consistency"],
            "least_cost_per_step": summary["least_cost_per_step"],
            "small_step_exponent": summary["small_step_exponent"],
            "smallest_step": summary["smallest_solved_step"], "largest_step": summary["largest_solved_step"],
            "members": summary["members"], "solved": summary["solved"],
            "cbvi_error_max": worst["cbvi_error"], "magnus3_error_max": worst["magnus3_error"],
            "evaluations": summary["evaluations"], "time_s": round(summary["wall_time_s"], 1),
            "optimum": summary["optimum"] or "optimised here"}


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    table, members = [], []
    try:
        for text in config.families:
            name, direction = parse_family(text)
            system = cached_system(name)
            optimum, seed, label = starting_point(system, direction, config)
            print(f"== {name} in {direction}", flush=True)
            options = GaitOptimizationOptions(solver=SolverOptions(time_limit=config.time_limit))
            folder = path_in(output_dir, f"{name}_{direction}")
            summary = run_family(system, direction, folder, options, optimum=optimum, seed=seed, overwrite=True,
                                 optimum_label=label, progress=lambda m: print(m, flush=True))
            with (folder / "family.csv").open() as f:
                rows = list(csv.DictReader(f))
            members += [{"family": f"{name}:{direction}", **row} for row in rows]
            table.append(summary_row(f"{name}:{direction}", summary, rows))
            if summary["stopped"]:
                raise KeyboardInterrupt
    except KeyboardInterrupt:
        print("interrupted: writing the families finished", file=sys.stderr)
        raise
    finally:
        if table:
            write_table(output_dir, "gait_families", table)
            write_table(output_dir, "gait_family_members", members)
    return table


def inputs(config: Config) -> list:
    """The published optima the families started from."""
    out = []
    for text in config.families:
        name, direction = parse_family(text)
        path = path_in(REPO / config.gaits, name, ".json")
        if path.is_file() and direction == cached_system(name).direction:
            out.append(path)
    return out


def check(config: Config) -> None:
    """Every family names a system and a direction (UserError otherwise)."""
    for text in config.families:
        parse_family(text)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/gait_families", check=check, options={"--families": dict(nargs="+", help="SYSTEM:DIRECTION families to run (default: the Config's)")}, inputs=inputs)


if __name__ == "__main__":
    main()
