"""The paper's figures from the committed optimal gaits (a system without one gets its reference gait, so named).

- ``connection_ccf_swimmer_3``: the 3-link swimmer's forward connection
  (vector field of -A_x, so moving along the arrows moves the body forward)
  and forward CCF (heat map, centred at zero), both in the optimal
  coordinates of its optimal gait, with the gait drawn thicker where it is
  slower (paper fig. 2).
- ``cassie_gaits``: the reduced and full Cassie at the quarter points of half
  a period (swing and retraction of one leg), side and front views with the
  pelvis and the world horizontal, the pitch so far at each point and the net
  pitch per period and per unit of the period at unit force metric (paper fig. 6).
- ``cassie_renders``: the same quarter points rendered from the model's own
  geometry (Meshcat in headless Chromium, orthographic, one scale in every
  view), side and front views, so hip abduction and rotation show; skipped
  with a message when no chromium is available.
- ``overview``: the 12-link swimmer's and the full Cassie's gaits (fig. 1).
- ``swimmer_gaits``: each swimmer's optimal gait, the robot at true scale at
  the quarter points and the end of the period, beside fixed reference lines,
  its position scaled by the period at unit power, so the arrow at t = T is
  the efficiency (paper fig. 4); a scale bar of 0.1 body length.

    python studies/paper_figures.py --out out/paper_figures [--publish results]
"""

import dataclasses as dc
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.analysis import trajectory
from drake_geomp.app import gait_files, module_from_file, study_main
from drake_geomp.files import path_in, save_figure, write_provenance
from drake_geomp.geometry import SE2, Gait, optimize_coordinates, path_length, sample_gait
from drake_geomp.mechanics import cached_system
from drake_geomp.optimization import reference_gait
from drake_geomp.visualization import chain_outline, plot_connection_ccf

REPO = Path(__file__).resolve().parents[1]


# Cassie's figures: the stick figures (fig. 6) and the renders from its geometry.
cassie_figures = module_from_file(Path(__file__).with_name("cassie_figures.py"))
cassie_renders = module_from_file(Path(__file__).with_name("cassie_renders.py"))


@dc.dataclass
class Config:
    swimmers: List[str] = dc.field(default_factory=lambda: ["swimmer_3", "swimmer_6", "swimmer_9", "swimmer_12"])
    cassie: List[str] = dc.field(default_factory=lambda: ["cassie_reduced", "cassie_full"])
    gaits_folder: str = "results/gaits"
    grid: int = 41
    random_seed: int = 0


def load_gait(system, config):
    """(gait, label): the optimal gait in ``gaits_folder``, else the reference gait."""
    path = path_in(REPO / config.gaits_folder, system.name, ".json")
    if config.gaits_folder and path.is_file():
        return Gait.load(path), "optimal gait"
    return reference_gait(system, 0.8), "reference gait"


QUARTERS = ["0", "T/4", "T/2", "3T/4", "T"]
SLOT = 1.4  # body lengths between the quarter points' reference lines


def draw_swimmer_quarter_points(ax, system, gait, label):
    """One swimmer at the quarter points and at the end of the period, side by side ``SLOT`` apart.

    Each is drawn at true scale with its body frame at the slot's vertical reference line plus the position
    so far scaled by the period (the period equals the gait's metric length at unit power), so the red
    arrow at t = T is the efficiency. Returns the (x, y) limits of everything drawn.
    """
    import matplotlib.pyplot as plt

    colors = plt.cm.viridis(np.linspace(0, 0.85, 5))
    coords = optimize_coordinates(system, gait)
    period = path_length(sample_gait(system, gait))  # unit power: the period equals S
    steps = 128
    phases, traj = trajectory(system, gait, coords, steps=steps)
    points = []
    for q, color in enumerate(colors):
        i = q * steps // 4
        pose = traj[i].copy()
        pose[:2] = pose[:2] / period  # position scaled by the period, true scale
        pose[0] += SLOT * q
        ax.axvline(SLOT * q, color="0.6", lw=0.8, ls="--", zorder=0)
        for seg in chain_outline(system, gait(phases[i]), SE2.from_coords(pose)):
            ax.plot(seg[:, 0], seg[:, 1], "-", color=color, lw=3, solid_capstyle="round", zorder=2)
            points.append(seg)
        ax.plot(*pose[:2], "o", color="k", ms=3.5, zorder=3)
        if abs(pose[0] - SLOT * q) > 1e-3:
            ax.annotate("", xy=(pose[0], pose[1]), xytext=(SLOT * q, pose[1]), zorder=4,
                        arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=1.4, mutation_scale=9,
                                        shrinkA=0, shrinkB=0))
        ax.text(SLOT * q, -0.56, f"t = {QUARTERS[q]}: x/T = {round(pose[0] - SLOT * q, 3) + 0.0:+.3f}", ha="center", fontsize=7.5,
                color="0.15")
    eff = traj[-1, 0] / period
    ax.set_title(f"{system.name}, {label}: efficiency {eff:.4f} body lengths per unit power-metric length "
                 "(red arrow at t = T)", fontsize=9)
    ax.set_aspect("equal")
    ax.axis("off")
    points = np.vstack(points)
    return (min(points[:, 0].min(), -0.05), points[:, 0].max()), (min(points[:, 1].min(), -0.62), points[:, 1].max())


def _scale_bar(ax, x, y, length=0.1):
    ax.plot([x, x + length], [y, y], "k-", lw=2.5, solid_capstyle="butt")
    ax.text(x - 0.02, y, f"{length:g} body length", ha="right", va="center", fontsize=7.5)


def _set_limits(axes, extents, margin=0.06, bar_room=0.1):
    """The same x range (so the arrows compare) and each its own y range, all from the drawn points; the
    scale bar in a strip of its own below everything drawn (at the top right it crossed the robots)."""
    xlo = min(e[0][0] for e in extents) - margin
    xhi = max(e[0][1] for e in extents) + margin
    for ax, (_, (ylo, yhi)) in zip(axes, extents):
        ax.set_xlim(xlo, xhi)
        ax.set_ylim(ylo - margin - bar_room, yhi + margin)
        _scale_bar(ax, xhi - 0.15, ylo - margin - 0.5 * bar_room)


def figure_quarter_points(systems, gaits, output_dir):
    """Paper fig. 4: ``gaits`` is a list of (gait, label)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(systems), 1, figsize=(10, 2.0 * len(systems) + 0.6), squeeze=False)
    extents = [draw_swimmer_quarter_points(ax, system, gait, label)
               for ax, system, (gait, label) in zip(axes[:, 0], systems, gaits)]
    _set_limits(axes[:, 0], extents)
    fig.suptitle("Each swimmer at the quarter points of its period, true scale; dashed lines 1.4 body lengths apart "
                 "hold the start, the body frame (dot)\nis at its line plus its position so far divided by the period "
                 "(red arrow, the period is the gait's length at unit power)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, output_dir, "swimmer_gaits")
    plt.close(fig)


def figure_overview(swimmer, swimmer_gait, cassie, cassie_gait, output_dir):
    """Paper fig. 1: the 12-link swimmer's and the full Cassie's gaits, each (gait, label)."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12, 6.0))
    grid = fig.add_gridspec(2, 1, height_ratios=[0.8, 1.25], hspace=0.2)
    top = fig.add_subplot(grid[0])
    _set_limits([top], [draw_swimmer_quarter_points(top, swimmer, *swimmer_gait)])
    cassie_figures.draw_cassie_quarter_points(fig, [cassie], [cassie_gait[0]], grid[1])
    fig.suptitle(f"Forward swimming of the 12-link swimmer ({swimmer_gait[1]}, top: quarter points, body frame "
                 f"at its dashed line plus its position so far / period), Cassie in free fall\nturning about its pitch "
                 f"axis ({cassie_gait[1]}, bottom: half a period, side and front views, pelvis box with its forward "
                 f"(red) and up (green) axes, dashed: world horizontal)", fontsize=9)
    fig.subplots_adjust(left=0.03, right=0.99, bottom=0.07, top=0.88)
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
        label = " and ".join(sorted({label for _, label in legged_gaits})) + "s"
        cassie_figures.plot_cassie_quarter_points(legged, [g for g, _ in legged_gaits], output_dir, label=label)
        cassie_renders.plot_cassie_renders(legged, [g for g, _ in legged_gaits], output_dir, output_dir / "renders",
                                           label=label)
        if "swimmer_12" in config.swimmers and "cassie_full" in config.cassie:
            figure_overview(systems[config.swimmers.index("swimmer_12")], gaits[config.swimmers.index("swimmer_12")],
                            legged[config.cassie.index("cassie_full")], legged_gaits[config.cassie.index("cassie_full")],
                            output_dir)


def inputs(config: Config) -> list:
    """The files the study reads."""
    return gait_files(REPO / config.gaits_folder)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/paper_figures", inputs=inputs)


if __name__ == "__main__":
    main()
