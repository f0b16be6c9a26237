"""Optimal forward gaits of the 3-, 6-, 9- and 12-link swimmers, each seeded by the one before.

Efficiency at unit power (displacement per unit path length in the power
metric), displacement measured in each gait's optimal coordinates, no net
turning or sideways drift. Writes ``SYSTEM/gait.json`` and ``result.json``
per swimmer and the table ``swimmer_gaits.csv/.md`` into the output folder;
``--publish`` also copies the gaits to ``results/gaits/``.

    python studies/swimmer_gaits.py --out out/swimmer_gaits [--publish]
"""

import dataclasses as dc
import shutil
import sys
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.gait import Gait
from drake_geomp.gait_library import refine_chain_gait
from drake_geomp.gait_optimization import GaitOptimizationOptions
from drake_geomp.optimization_runs import initial_gait, run_optimization
from drake_geomp.results_io import study_config, study_parser, write_provenance, write_table
from drake_geomp.systems import cached_system

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_3", "swimmer_6", "swimmer_9", "swimmer_12"])
    options: GaitOptimizationOptions = dc.field(default_factory=GaitOptimizationOptions)
    random_seed: int = 0


def run(config: Config, output_dir: Path, publish: bool = False):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    rows, previous = [], None
    try:
        for name in config.systems:
            system = cached_system(name)
            if previous is None:
                gait, label = initial_gait(system, "circle", system.direction_index), "circle"
            else:
                gait, label = refine_chain_gait(previous, system.n, name), f"{previous.system} optimum"
            print(f"== {name}: seeded by {label}", flush=True)
            summary = run_optimization(system, gait, output_dir / name, options=config.options, init_label=label)
            previous = Gait.load(output_dir / name / "gait.json")
            rows.append({"system": name, "n": system.n, "seed": label, "efficiency_exact": summary["efficiency_exact"],
                         "efficiency_cbvi": summary["efficiency_cbvi"], "displacement_x": summary["displacement_exact"][0],
                         "path_length": summary["path_length"], "status": summary["status"],
                         "evaluations": summary["iterations"], "wall_time_s": summary["wall_time_s"]})
            if summary["interrupted"]:
                raise KeyboardInterrupt
    except KeyboardInterrupt:
        print("interrupted: writing what was finished", file=sys.stderr)
        if rows:
            write_table(output_dir, "swimmer_gaits", rows)
        raise
    write_table(output_dir, "swimmer_gaits", rows)
    if publish:
        for row in rows:
            shutil.copyfile(output_dir / row["system"] / "gait.json", REPO / "results" / "gaits" / f"{row['system']}.json")
        shutil.copyfile(output_dir / "swimmer_gaits.md", REPO / "results" / "swimmer_gaits.md")
    return rows


def main(argv=None):
    parser = study_parser(__doc__, "out/swimmer_gaits")
    parser.add_argument("--publish", action="store_true", help="copy the gaits and table into results/")
    parser.add_argument("--systems", nargs="*", help="swimmers in seeding order (default: 3, 6, 9, 12 links)")
    args = parser.parse_args(argv)
    config = study_config(Config, args, systems=args.systems)
    run(config, Path(args.out), args.publish)


if __name__ == "__main__":
    main()
