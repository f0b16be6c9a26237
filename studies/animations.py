"""Meshcat recordings of every optimal gait, as self-contained HTML files that play offline.

For each ``results/gaits/SYSTEM.json`` (or the systems given), the robot runs
the gait for a few cycles, its body moving as the reconstruction equation
says. Writes ``SYSTEM.html`` per gait into the output folder.

    python studies/animations.py --out out/animations
"""

import dataclasses as dc
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import gait_files, study_main
from drake_geomp.files import path_in, write_provenance
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system
from drake_geomp.visualization import record_gait_html

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    # Systems to animate; empty means every gait in gaits_folder.
    systems: List[str] = dc.field(default_factory=list)
    gaits_folder: str = "results/gaits"
    cycles: int = 3
    random_seed: int = 0


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    folder = REPO / config.gaits_folder
    names = config.systems or sorted(p.stem for p in folder.glob("*.json"))
    written = []
    for name in names:
        path = record_gait_html(cached_system(name), Gait.load(path_in(folder, name, ".json")), path_in(output_dir, name, ".html"),
                                cycles=config.cycles)
        print(f"wrote {path}", flush=True)
        written.append(path)
    return written


def inputs(config: Config) -> list:
    """The files the study reads."""
    return gait_files(REPO / config.gaits_folder)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/animations", publishes=False, options={"--systems": dict(nargs="*")}, inputs=inputs)


if __name__ == "__main__":
    main()
