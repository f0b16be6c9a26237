"""Optimal gaits in their principal 2-D subspace on an isometric surface (paper fig. 5).

For each system: PCA of its optimal gait (fraction kept), the CCF of the
forward direction projected onto the subspace (flux per metric area, in the
gait's optimal coordinates) and its capture rate (that flux over the largest
attainable through any plane at the point), drawn on the Isomap embedding of
the subspace in the cost metric, with the gait on it, thicker where slower.
Writes ``subspace_SYSTEM.png/.pdf`` and ``subspace_analysis.csv/.md``.

    python studies/subspace_figures.py --out out/subspace_figures
"""

import dataclasses as dc
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.coordinate_optimization import optimize_coordinates
from drake_geomp.gait import Gait
from drake_geomp.gait_library import reference_gait
from drake_geomp.plotting import plot_subspace
from drake_geomp.results_io import study_config, study_parser, write_provenance, write_table
from drake_geomp.subspace_analysis import principal_subspace, subspace_maps, summary
from drake_geomp.systems import cached_system

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_12", "cassie_full"])
    gaits_folder: str = "results/gaits"
    grid: int = 25
    random_seed: int = 0


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    rows = []
    for name in config.systems:
        system = cached_system(name)
        path = REPO / config.gaits_folder / f"{name}.json"
        gait = Gait.load(path) if config.gaits_folder and path.is_file() else reference_gait(system, 0.8)
        sub = principal_subspace(gait)
        maps = subspace_maps(system, gait, sub, system.direction_index, config.grid, coords=optimize_coordinates(system, gait))
        rows.append({"system": name, **summary(maps, sub)})
        print(rows[-1], flush=True)
        plot_subspace(system, gait, maps, output_dir)
    write_table(output_dir, "subspace_analysis", rows)
    return rows


def main(argv=None):
    parser = study_parser(__doc__, "out/subspace_figures")
    args = parser.parse_args(argv)
    config = study_config(Config, args)
    run(config, Path(args.out))


if __name__ == "__main__":
    main()
