"""cBVI accuracy and body-frame oscillation: original frame against optimal coordinates.

For each swimmer and both Cassie models, a set of gaits: reference gaits
of two amplitudes, plus the system's optimal gait where ``results/gaits/``
has one. For each: the relative error of the forward cBVI against the exact
displacement in the original frame and in the gait's optimal coordinates,
and the oscillation (half peak-to-peak about steady progress) of every
direction over the cycle in both frames (SE(2): x, y, theta; SO(3): the
rotation vector's components about x, y, z, ``rot_x``, ``rot_y``, ``rot_z``,
which are not roll-pitch-yaw angles). Writes ``optimal_coordinates.csv/.md``
and the displacement-over-the-cycle figure ``displacement_over_cycle.png/.pdf``
(paper fig. 3) for the systems in ``figure_systems``.

    python studies/optimal_coordinates.py --out out/optimal_coordinates [--publish results]
"""

import dataclasses as dc
import sys
import time
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.analysis import displacement_in, oscillation, trajectory
from drake_geomp.app import gait_files, study_main
from drake_geomp.files import path_in, save_figure, write_provenance, write_table
from drake_geomp.geometry import Gait, bvi, cone_bracket_integral, net_coords, optimize_coordinates, sample_gait
from drake_geomp.mechanics import COMPONENT_LABELS, cached_system
from drake_geomp.optimization import reference_gait

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_3", "swimmer_6", "swimmer_9", "swimmer_12",
                                                           "cassie_reduced", "cassie_full"])
    # Reference-gait amplitudes (fractions of each system's reference).
    amplitudes: List[float] = dc.field(default_factory=lambda: [0.5, 1.0])
    # Folder of optimal gaits named SYSTEM.json (relative to the repository); empty to skip.
    optimal_gaits: str = "results/gaits"
    # Systems whose displacement over the cycle is drawn (paper fig. 3).
    figure_systems: List[str] = dc.field(default_factory=lambda: ["swimmer_12", "cassie_full"])
    random_seed: int = 0


def gaits_for(system, config):
    out = [(f"reference x{a:g}", reference_gait(system, a)) for a in config.amplitudes]
    if config.optimal_gaits:
        path = path_in(REPO / config.optimal_gaits, system.name, ".json")
        if path.is_file():
            out.append(("optimal", Gait.load(path)))
    return out


def analyse(system, gait):
    k = system.direction_index
    coords = optimize_coordinates(system, gait)
    samples = sample_gait(system, gait)
    G, exact = net_coords(system.group, samples)  # the net turn without wrap
    exact_new = displacement_in(system, coords, gait, G, exact)
    cb = bvi(samples) + cone_bracket_integral(system, gait)
    fn = coords.connection_fn()
    cb_new = bvi(sample_gait(system, gait, A_fn=fn)) + cone_bracket_integral(system, gait, A_fn=fn)
    phases, orig = trajectory(system, gait)
    _, new = trajectory(system, gait, coords)
    return {
        "k": k, "coords": coords, "exact": exact, "exact_new": exact_new, "cbvi": cb, "cbvi_new": cb_new,
        "phases": phases, "traj": orig, "traj_new": new,
        "osc": oscillation(phases, orig), "osc_new": oscillation(phases, new),
    }


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    rows, figure_data = [], {}
    start = time.perf_counter()
    try:
        for name in config.systems:
            system = cached_system(name)
            names = list(COMPONENT_LABELS[system.config.group])
            for label, gait in gaits_for(system, config):
                res = analyse(system, gait)
                k = res["k"]
                row = {"system": name, "gait": label, "direction": names[k],
                       "exact_original": float(res["exact"][k]), "cbvi_original": float(res["cbvi"][k]),
                       "rel_error_original": float(abs(res["cbvi"][k] - res["exact"][k]) / abs(res["exact"][k])),
                       "exact_optimal": float(res["exact_new"][k]), "cbvi_optimal": float(res["cbvi_new"][k]),
                       "rel_error_optimal": float(abs(res["cbvi_new"][k] - res["exact_new"][k]) / abs(res["exact_new"][k])),
                       "rbf_count": res["coords"].rbf_count, "condition_number": res["coords"].condition_number}
                for i, d in enumerate(names):
                    row[f"osc_{d}_original"] = float(res["osc"][i])
                    row[f"osc_{d}_optimal"] = float(res["osc_new"][i])
                rows.append(row)
                # Draw the optimal gait where there is one, else the largest reference gait.
                if name in config.figure_systems and figure_data.get(name, ("",))[0] != "optimal":
                    figure_data[name] = (label, res, names)
                print(f"[{time.perf_counter() - start:6.1f}s] {name:15s} {label:14s} cBVI error {row['rel_error_original']:.3%} -> "
                      f"{row['rel_error_optimal']:.3%}", flush=True)
    except KeyboardInterrupt:
        print("interrupted: writing the rows computed so far", file=sys.stderr)
        if rows:
            write_table(output_dir, "optimal_coordinates", rows)
        raise
    write_table(output_dir, "optimal_coordinates", rows)
    if figure_data:
        plot_displacement(figure_data, output_dir)
    return rows


def plot_displacement(figure_data, output_dir):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(figure_data), figsize=(5.2 * len(figure_data), 3.6), squeeze=False)
    colors = ["tab:blue", "tab:orange", "tab:green"]
    for ax, (name, (label, res, names)) in zip(axes[0], figure_data.items()):
        phase = res["phases"] / (2 * np.pi)
        for i, d in enumerate(names):
            ax.plot(phase, res["traj"][:, i], "--", color=colors[i], lw=1.4, label=f"{d}, original")
            ax.plot(phase, res["traj_new"][:, i], "-", color=colors[i], lw=2.0, label=f"{d}, optimal")
        unit = "(body lengths, rad)" if names[0] == "x" else "(rotation vector, rad)"
        ax.set_title(f"{name}, {label} gait", fontsize=10)
        ax.set_xlabel("gait phase (cycles)")
        ax.set_ylabel(f"displacement {unit}", fontsize=9)
        ax.axhline(0, color="0.8", lw=0.8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    save_figure(fig, output_dir, "displacement_over_cycle")
    plt.close(fig)


def inputs(config: Config) -> list:
    """The files the study reads."""
    return gait_files(REPO / config.optimal_gaits)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/optimal_coordinates", options={"--systems": dict(nargs="*")}, inputs=inputs)


if __name__ == "__main__":
    main()
