"""What the coupled joints' physical range costs the Cassie optima: the optimum before and after it entered the model.

Until the model carried the tarsus range (0.8727 to 2.9671 rad; the URDF
had +-100 rad placeholders), every Cassie optimum drove the knee to about
-2.85 rad, where the tarsus, coupled to it through the four-bar, reaches
3.05 rad. The tables published then are kept in ``before`` (the
``cassie_gaits`` and ``executable_gaits`` tables as they were); this study
sets each optimum's efficiency beside the one re-optimised with every
joint in its range (the tables in ``tables``) and writes
``joint_range_cost.csv/.md``: both efficiencies (each measured as its
table says: the exact displacement in the gait's own optimal coordinates)
and the share given up.

    python studies/joint_range_cost.py --out out/joint_range_cost [--publish results]
"""

import csv
import dataclasses as dc
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import study_main
from drake_geomp.files import write_provenance, write_table

REPO = Path(__file__).resolve().parents[1]
TABLES = ("cassie_gaits", "executable_gaits")


@dc.dataclass
class Config:
    # Folder of the tables with every joint in its range (the results folder).
    tables: str = "results"
    # Folder of the same tables as published before the range was in the model.
    before: str = "studies/data/before_tarsus_range"


def _efficiencies(folder: Path) -> dict:
    """{gait: efficiency_exact} of the Cassie rows of both tables in ``folder``."""
    out = {}
    for stem in TABLES:
        with (folder / f"{stem}.csv").open() as f:
            for row in csv.DictReader(f):
                name = row.get("system") or row.get("gait")
                if name.startswith("cassie"):
                    out[name] = float(row["efficiency_exact"])
    return out


def inputs(config: Config) -> list:
    return [REPO / folder / f"{stem}.csv" for folder in (config.tables, config.before) for stem in TABLES]


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    before, now = _efficiencies(REPO / config.before), _efficiencies(REPO / config.tables)
    rows = [{"gait": name, "efficiency_before_range": before[name], "efficiency_in_range": now[name],
             "range_cost_percent": 100 * (1 - now[name] / before[name])} for name in before if name in now]
    write_table(output_dir, "joint_range_cost", rows)
    return rows


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/joint_range_cost", inputs=inputs)


if __name__ == "__main__":
    main()
