"""Geometric predictions (BVI, cBVI) against the exact displacement.

For every system, a family of reference gaits of growing amplitude: the exact
net displacement over one period (Drake Simulator on the reconstruction
equation, in the original body frame) beside the BVI and the cBVI, with
their relative errors. Writes ``predicted_vs_simulated.csv/.md`` and figures
``predicted_vs_simulated.png/.pdf`` into the output folder.

The forward direction is named as in the tables (SO(3): ``rot_y`` is the
rotation vector's component about y, not a roll-pitch-yaw angle).

    python studies/predicted_vs_simulated.py --out out/predicted_vs_simulated [--publish results]
"""

import dataclasses as dc
import sys
import time
from pathlib import Path
from typing import List

import numpy as np

from drake_geomp.app import study_main
from drake_geomp.files import save_figure, write_provenance, write_table
from drake_geomp.geometry import bvi, cone_bracket_integral, net_coords, sample_gait
from drake_geomp.mechanics import COMPONENT_LABELS, cached_system, shipped_system_names
from drake_geomp.optimization import reference_gait
from drake_geomp.simulation import simulate_gait


@dc.dataclass
class Config:
    # Systems to study (shipped names or paths); empty means all shipped.
    systems: List[str] = dc.field(default_factory=list)
    # Gait amplitudes as fractions of each system's reference amplitude.
    amplitudes: List[float] = dc.field(default_factory=lambda: [0.1, 0.2, 0.35, 0.5, 0.7, 1.0])
    # Exact displacement from "simulator" (Drake, error-controlled) or "fast".
    integrator: str = "simulator"
    random_seed: int = 0


def relative_error(pred, exact):
    return float(np.linalg.norm(pred - exact) / max(np.linalg.norm(exact), 1e-300))


def run(config: Config, output_dir: Path) -> List[dict]:
    output_dir = Path(output_dir)
    names = config.systems or shipped_system_names()
    from pydrake.common.yaml import yaml_dump_typed

    write_provenance(output_dir, yaml_dump_typed(config))
    rows = []
    start = time.perf_counter()
    try:
        for name in names:
            system = cached_system(name)
            k = system.direction_index
            for amp in config.amplitudes:
                gait = reference_gait(system, amp)
                samples = sample_gait(system, gait)
                if config.integrator == "simulator":
                    exact = simulate_gait(system, gait).coords  # the net turn without wrap
                else:
                    exact = net_coords(system.group, samples)[1]
                b = bvi(samples)
                cb = b + cone_bracket_integral(system, gait)
                rows.append({
                    "system": name, "amplitude": amp, "direction": COMPONENT_LABELS[system.config.group][k],
                    "exact": float(exact[k]), "bvi": float(b[k]), "cbvi": float(cb[k]),
                    "rel_error_bvi": relative_error(b, exact), "rel_error_cbvi": relative_error(cb, exact),
                    "exact_vector": " ".join(f"{v:.6g}" for v in exact),
                })
                print(f"[{time.perf_counter() - start:7.1f}s] {name:20s} amplitude {amp:4.2f}: exact {exact[k]: .5g} "
                      f"bvi {b[k]: .5g} cbvi {cb[k]: .5g} (rel. error {rows[-1]['rel_error_cbvi']:.2e})", flush=True)
    except KeyboardInterrupt:
        print("interrupted: writing the rows computed so far", file=sys.stderr)
        write_outputs(rows, output_dir)
        raise
    write_outputs(rows, output_dir)
    return rows


def write_outputs(rows, output_dir):
    if not rows:
        return
    write_table(output_dir, "predicted_vs_simulated", rows)
    plot(rows, output_dir)


# The figure's rows of systems: the drag swimmers, the other planar systems, then the free-floating ones.
FIGURE_GROUPS = (("planar, drag (low Reynolds number swimmers)", lambda s: s.planar and s.metric_kind == "dissipative"),
                 ("planar, other local metrics (added mass, wheels)", lambda s: s.planar and s.metric_kind != "dissipative"),
                 ("free-floating (SO(3); rot_y: the rotation vector's component about the body y axis)",
                  lambda s: not s.planar))


def natural_key(name: str):
    """swimmer_3 before swimmer_12."""
    import re

    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def figure_layout(names):
    """[(group title, [system names])] in FIGURE_GROUPS' order, each sorted by name, numbers by value."""
    systems = {name: cached_system(name) for name in names}
    out = []
    for title, member in FIGURE_GROUPS:
        group = sorted((n for n in names if member(systems[n])), key=natural_key)
        if group:
            out.append((title, group))
    return out


def displacement_unit(direction: str) -> str:
    """The unit of a net displacement component: rad for rotations, else the model's length unit (m)."""
    return "rad" if direction.startswith("rot_") or direction == "theta" else "m"


def plot(rows, output_dir):
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullFormatter

    names = list(dict.fromkeys(r["system"] for r in rows))
    layout = figure_layout(names)
    cols = max(len(group) for _, group in layout)
    fig = plt.figure(figsize=(3.4 * cols, 5.6 * len(layout) + 0.6))
    outer = fig.add_gridspec(len(layout), 1, hspace=0.42)
    for g, (title, group) in enumerate(layout):
        block = outer[g].subgridspec(2, cols, hspace=0.12, wspace=0.42)
        for j, name in enumerate(group):
            sub = [r for r in rows if r["system"] == name]
            amp = np.array([r["amplitude"] for r in sub])
            top = fig.add_subplot(block[0, j])
            bottom = fig.add_subplot(block[1, j], sharex=top)
            top.plot(amp, [r["exact"] for r in sub], "k-", lw=2, label="exact (Drake simulation)")
            top.plot(amp, [r["bvi"] for r in sub], "s--", color="tab:orange", ms=4, label="BVI (first-order estimate)")
            top.plot(amp, [r["cbvi"] for r in sub], "o--", color="tab:blue", ms=4, label="cBVI (corrected estimate)")
            direction = sub[0]["direction"]
            top.set_title(name, fontsize=10)
            top.set_ylabel(f"net {direction} per cycle [{displacement_unit(direction)}]", fontsize=8)
            top.axhline(0, color="0.8", lw=0.8)
            top.tick_params(labelbottom=False)
            bottom.semilogy(amp, [max(r["rel_error_bvi"], 1e-16) for r in sub], "s--", color="tab:orange", ms=4)
            bottom.semilogy(amp, [max(r["rel_error_cbvi"], 1e-16) for r in sub], "o--", color="tab:blue", ms=4)
            bottom.set_xlabel("gait size [x the reference gait]", fontsize=8)
            bottom.set_ylabel("relative error\n|estimate - exact| / |exact|", fontsize=7)
            bottom.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            bottom.yaxis.set_major_formatter(LogFormatterSciNotation(labelOnlyBase=False))
            bottom.yaxis.set_minor_formatter(NullFormatter())
            for ax in (top, bottom):
                ax.tick_params(labelsize=7)
                ax.grid(alpha=0.3)
            if j == 0:
                top.annotate(title, xy=(0, 1), xycoords="axes fraction", xytext=(0, 22), textcoords="offset points",
                             fontsize=11, fontweight="bold", va="bottom")
            if g == 0 and j == 0:
                handles, labels = top.get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper right", ncol=3, fontsize=9, frameon=False, bbox_to_anchor=(0.99, 1.0))
    fig.suptitle("Net displacement over one cycle of reference gaits of growing size, in the original body frame: "
                 "the geometric estimates against the exact value", fontsize=11, x=0.01, y=1.0, ha="left",
                 va="bottom")
    save_figure(fig, output_dir, "predicted_vs_simulated")
    plt.close(fig)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/predicted_vs_simulated", options={
        "--systems": dict(nargs="*", help="systems to study (default: all shipped)"),
        "--amplitudes": dict(nargs="*", type=float, help="amplitude fractions"),
        "--integrator": dict(choices=["simulator", "fast"])})


if __name__ == "__main__":
    main()
