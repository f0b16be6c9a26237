"""The paper's figures from the committed optimal gaits (a system without one gets its reference gait, so named).

- ``connection_ccf_swimmer_3``: the 3-link swimmer's forward connection
  (vector field of -A_x, so moving along the arrows moves the body forward)
  and forward CCF (heat map, centred at zero), both in the optimal
  coordinates of its optimal gait, with the gait drawn thicker where it is
  slower (paper fig. 2).
- ``cassie_gaits``: the reduced and full Cassie at the quarter points of half
  a period (swing and retraction of one leg), sagittal view (paper fig. 6).
- ``overview``: the 12-link swimmer's and the full Cassie's gaits (fig. 1).
- ``swimmer_gaits``: each swimmer's optimal gait, the robot at the four
  quarter points of the period, its position scaled by the period at unit
  power so the spacing shows the efficiency (paper fig. 3).

    python studies/paper_figures.py --out out/paper_figures [--publish results]
"""

import dataclasses as dc
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.analysis.displacement_reports import trajectory
from drake_geomp.files.results_io import gait_files, publish, save_figure, study_config, study_parser, write_provenance
from drake_geomp.geometry.coordinate_optimization import optimize_coordinates
from drake_geomp.geometry.displacement import path_length, sample_gait
from drake_geomp.geometry.gait import Gait
from drake_geomp.geometry.lie_groups import SE2
from drake_geomp.mechanics.systems import cached_system
from drake_geomp.optimization.gait_library import reference_gait
from drake_geomp.visualization.plotting import (
    chain_outline,
    draw_cassie_quarter_points,
    plot_cassie_quarter_points,
    plot_connection_ccf,
)

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    swimmers: List[str] = dc.field(default_factory=lambda: ["swimmer_3", "swimmer_6", "swimmer_9", "swimmer_12"])
    cassie: List[str] = dc.field(default_factory=lambda: ["cassie_reduced", "cassie_full"])
    gaits_folder: str = "results/gaits"
    grid: int = 41
    random_seed: int = 0


def load_gait(system, config):
    """(gait, label): the optimal gait in ``gaits_folder``, else the reference gait."""
    path = REPO / config.gaits_folder / f"{system.name}.json"
    if config.gaits_folder and path.is_file():
        return Gait.load(path), "optimal gait"
    return reference_gait(system, 0.8), "reference gait"


def draw_swimmer_quarter_points(ax, system, gait, label):
    """One swimmer at the quarter points, positions scaled by the period at unit power."""
    import matplotlib.pyplot as plt

    colors = plt.cm.viridis(np.linspace(0, 0.85, 4))
    coords = optimize_coordinates(system, gait)
    period = path_length(sample_gait(system, gait))  # unit power: the period equals S
    phases, traj = trajectory(system, gait, coords, steps=128)
    for q, color in zip(range(4), colors):
        i = q * 32
        pose = traj[i].copy()
        pose[:2] = pose[:2] / period * 4.0  # position scaled by the period (x4 for legibility)
        pose[0] += 1.2 * q  # quarter points side by side
        for seg in chain_outline(system, gait(phases[i]), SE2.from_coords(pose)):
            ax.plot(seg[:, 0], seg[:, 1], "-", color=color, lw=3, solid_capstyle="round")
        ax.plot(*pose[:2], "o", color=color, ms=3)
        ax.text(1.2 * q, -0.45, "t = " + ["0", "T/4", "T/2", "3T/4"][q], ha="center", fontsize=8, color=color)
    eff = traj[-1, 0] / period
    ax.set_title(f"{system.name}, {label}: efficiency {eff:.4f} (net x per unit power-metric length)", fontsize=9)
    ax.set_aspect("equal")
    ax.set_ylim(-0.55, 0.45)
    ax.axis("off")


def figure_quarter_points(systems, gaits, output_dir):
    """Paper fig. 3: ``gaits`` is a list of (gait, label)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(systems), 1, figsize=(8, 1.9 * len(systems)), squeeze=False)
    for ax, system, (gait, label) in zip(axes[:, 0], systems, gaits):
        draw_swimmer_quarter_points(ax, system, gait, label)
    fig.tight_layout()
    save_figure(fig, output_dir, "swimmer_gaits")
    plt.close(fig)


def figure_overview(swimmer, swimmer_gait, cassie, cassie_gait, output_dir):
    """Paper fig. 1: the 12-link swimmer's and the full Cassie's gaits, each (gait, label)."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(10, 5.2))
    top = fig.add_subplot(2, 1, 1)
    draw_swimmer_quarter_points(top, swimmer, *swimmer_gait)
    bottom = [fig.add_subplot(2, 4, 5 + k) for k in range(4)]
    draw_cassie_quarter_points(np.array([bottom]), [cassie], [cassie_gait[0]])
    fig.suptitle(f"Forward swimming of the 12-link swimmer ({swimmer_gait[1]}, top), Cassie in free fall turning "
                 f"about its pitch axis ({cassie_gait[1]}, bottom, half a period)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, output_dir, "overview")
    plt.close(fig)


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    systems = [cached_system(name) for name in config.swimmers]
    gaits = [load_gait(s, config) for s in systems]
    if systems and systems[0].n == 2:
        plot_connection_ccf(systems[0], gaits[0][0], output_dir, config.grid, label=gaits[0][1])
    figure_quarter_points(systems, gaits, output_dir)
    if config.cassie:
        legged = [cached_system(name) for name in config.cassie]
        legged_gaits = [load_gait(s, config) for s in legged]
        labels = sorted({label for _, label in legged_gaits})
        plot_cassie_quarter_points(legged, [g for g, _ in legged_gaits], output_dir, label=" and ".join(labels) + "s")
        if "swimmer_12" in config.swimmers and "cassie_full" in config.cassie:
            figure_overview(systems[config.swimmers.index("swimmer_12")], gaits[config.swimmers.index("swimmer_12")],
                            legged[config.cassie.index("cassie_full")], legged_gaits[config.cassie.index("cassie_full")],
                            output_dir)


def main(argv=None):
    parser = study_parser(__doc__, "out/paper_figures", publishes=True)
    args = parser.parse_args(argv)
    config = study_config(Config, args)
    run(config, Path(args.out))
    if args.publish:
        publish("paper_figures", args.out, args.publish, gait_files(config.gaits_folder))


if __name__ == "__main__":
    main()
