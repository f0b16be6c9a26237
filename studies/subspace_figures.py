"""Optimal gaits in their principal 2-D subspace on an isometric surface (paper fig. 5).

For each system: PCA of its optimal gait (fraction kept), the CCF of the
forward direction projected onto the subspace (flux per metric area, in the
gait's optimal coordinates) and its capture rate (that flux over the largest
attainable through any plane at the point), drawn on the Isomap embedding of
the subspace in the cost metric, with the gait on it, thicker where slower.
Writes ``subspace_SYSTEM.png/.pdf`` and ``subspace_analysis.csv/.md``.

    python studies/subspace_figures.py --out out/subspace_figures
"""

import argparse
import dataclasses as dc
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from drake_geomp.coordinate_optimization import optimize_coordinates
from drake_geomp.gait import Gait
from drake_geomp.gait_library import reference_gait
from drake_geomp.plotting import pace_widths
from drake_geomp.results_io import save_figure, write_provenance, write_table
from drake_geomp.subspace_analysis import principal_subspace, subspace_maps, summary
from drake_geomp.systems import cached_system

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_12", "cassie_full"])
    gaits_folder: str = "results/gaits"
    grid: int = 25
    random_seed: int = 0


def draw(system, gait, maps, output_dir):
    import matplotlib.pyplot as plt
    from matplotlib import cm, colors

    E = maps.embedding
    fig = plt.figure(figsize=(11, 4.8))
    _, _, widths = pace_widths(system, gait, samples=len(maps.gait_embedded))
    lim = np.abs(maps.projected_ccf).max()
    panels = [(maps.projected_ccf, colors.Normalize(-lim, lim), "RdGy_r", "projected CCF (flux per metric area)"),
              (maps.capture_rate, colors.Normalize(0, 1), "RdGy_r", "CCF capture rate")]
    for col, (values, norm, cmap, label) in enumerate(panels):
        ax = fig.add_subplot(1, 2, col + 1, projection="3d")
        ax.plot_surface(E[..., 0], E[..., 1], E[..., 2], facecolors=plt.get_cmap(cmap)(norm(values)),
                        rstride=1, cstride=1, linewidth=0, antialiased=False, shade=False, alpha=0.9)
        g = maps.gait_embedded
        for i in range(len(g) - 1):
            ax.plot(g[i:i + 2, 0], g[i:i + 2, 1], g[i:i + 2, 2], color="tab:blue", lw=widths[i], zorder=10)
        fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.6, label=label)
        ax.set_title(label, fontsize=10)
        ax.set_box_aspect((np.ptp(E[..., 0]), np.ptp(E[..., 1]), max(np.ptp(E[..., 2]), 0.05 * np.ptp(E[..., 0]))))
        ax.view_init(elev=55, azim=-60)
        ax.set_axis_off()
    fig.suptitle(f"{system.name}: optimal gait in its principal subspace, isometric embedding "
                 "(thicker = slower)", fontsize=11)
    save_figure(fig, output_dir, f"subspace_{system.name}")
    plt.close(fig)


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
        draw(system, gait, maps, output_dir)
    write_table(output_dir, "subspace_analysis", rows)
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/subspace_figures")
    parser.add_argument("--config", help="YAML file overriding the Config fields")
    args = parser.parse_args(argv)
    config = yaml_load_typed(schema=Config, filename=args.config, defaults=Config()) if args.config else Config()
    run(config, Path(args.out))


if __name__ == "__main__":
    main()
