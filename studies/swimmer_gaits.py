"""Optimal forward gaits of the 3-, 6-, 9- and 12-link swimmers, each seeded by the one before.

Efficiency at unit power (displacement per unit path length in the power
metric), displacement measured in each gait's optimal coordinates, no net
turning or sideways drift. Writes ``SYSTEM/gait.json`` and ``result.json``
per swimmer and the table ``swimmer_gaits.csv/.md`` into the output folder;
``--publish results`` also copies the table and the gaits (as
``results/gaits/SYSTEM.json``) into the results folder, with their
provenance in ``results/provenance/swimmer_gaits.json``.

    python studies/swimmer_gaits.py --out out/swimmer_gaits [--publish results]
"""

import dataclasses as dc
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import initial_gait, optimize_in_sequence, study_main
from drake_geomp.files import write_provenance
from drake_geomp.optimization import GaitOptimizationOptions, refine_chain_gait


@dc.dataclass
class Config:
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_3", "swimmer_6", "swimmer_9", "swimmer_12"])
    options: GaitOptimizationOptions = dc.field(default_factory=GaitOptimizationOptions)
    random_seed: int = 0


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))

    def seed_for(system, previous):
        if previous is None:
            return initial_gait(system, "circle", system.direction_index), "circle"
        return refine_chain_gait(previous, system.n, system.name), f"{previous.system} optimum"

    def columns(summary):
        return {"displacement_x": summary["displacement_exact"][0], "path_length": summary["path_length"]}

    return optimize_in_sequence(config.systems, seed_for, output_dir, config.options, "swimmer_gaits", columns)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/swimmer_gaits", options={"--systems": dict(nargs="*", help="swimmers in seeding order (default: 3, 6, 9, 12 links)")})


if __name__ == "__main__":
    main()
