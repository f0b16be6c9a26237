"""The figure of a gait family: cost against step, and cost per step, with the max-efficiency gait marked."""

from __future__ import annotations

from typing import Sequence

import numpy as np


def plot_family(rows: Sequence[dict], s_opt: float, efficiency_opt: float, component: str, title: str,
                output_dir, stem: str = "family", exponent=None):
    """Two panels from the family's table rows (``FamilyMember.row``): the cost of each member against
    its step (log-log, with the small-step slope), and the cost per step, whose least is the inverse of
    the max-efficiency gait's efficiency (marked). Saved as ``stem.png`` and ``stem.pdf``."""
    import matplotlib.pyplot as plt

    from ..files.results_io import save_figure

    solved = [r for r in rows if r["outcome"] == "solved"]
    broken = [r for r in rows if r["outcome"] != "solved" and np.isfinite(r["cost"])]
    fig, (left, right) = plt.subplots(1, 2, figsize=(10.5, 4.2))
    for ax, value in ((left, lambda r: r["cost"]), (right, lambda r: r["cost_per_step"])):
        xs = [abs(r["step"]) for r in sorted(solved, key=lambda r: abs(r["step"]))]
        ax.plot(xs, [value(r) for r in sorted(solved, key=lambda r: abs(r["step"]))], "o-", color="tab:blue",
                ms=4, label="cheapest gait for the step (solved)")
        if broken:
            ax.plot([abs(r["step"]) for r in broken], [value(r) for r in broken], "x", color="tab:red",
                    label="not solved (the table says why)")
        ax.set_xlabel(f"step |{component}| per cycle")
        ax.grid(True, which="both", alpha=0.3)
    cost_opt = abs(s_opt) / efficiency_opt
    left.plot([abs(s_opt)], [cost_opt], "*", color="tab:orange", ms=13, zorder=5, label="max-efficiency gait")
    right.plot([abs(s_opt)], [1.0 / efficiency_opt], "*", color="tab:orange", ms=13, zorder=5,
               label=f"max-efficiency gait (1 / {efficiency_opt:.4g})")
    left.set_xscale("log")
    left.set_yscale("log")
    right.set_xscale("log")
    left.set_ylabel("cost of one cycle")
    right.set_ylabel("cost per unit step")
    if exponent is not None:
        left.set_title(f"cost against step (slope {exponent:.3g} at the smallest steps)", fontsize=10)
    else:
        left.set_title("cost against step", fontsize=10)
    least = min(solved, key=lambda r: r["cost_per_step"], default=None)
    where = ("least at the max-efficiency gait" if least is not None and abs(least["step"]) == abs(s_opt)
             else f"least at step {abs(least['step']):.3g}" if least is not None else "")
    right.set_title(f"cost per step ({where})" if where else "cost per step", fontsize=10)
    for ax in (left, right):
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    paths = save_figure(fig, output_dir, stem)
    plt.close(fig)
    return paths


def plot_grid(rows: Sequence[dict], component: str, steer: str, title: str, output_dir, stem: str = "family"):
    """A steering family's figure: each member's cost over (step, steer), and its cost over the cost of the
    same step with no steer (what the turn costs). Members not solved are crossed out."""
    import matplotlib.pyplot as plt

    from ..files.results_io import save_figure

    solved = [r for r in rows if r["outcome"] == "solved"]
    broken = [r for r in rows if r["outcome"] != "solved"]
    straight = {r["step"]: r["cost"] for r in solved if not r.get("steer")}
    fig, (left, right) = plt.subplots(1, 2, figsize=(10.5, 4.4))
    x = np.array([r["step"] for r in solved])
    y = np.array([r.get("steer", 0.0) for r in solved])
    cost = np.array([r["cost"] for r in solved])
    extra = np.array([r["cost"] / straight[r["step"]] if r["step"] in straight else np.nan for r in solved])
    for ax, values, label, cmap in ((left, cost, "cost of one cycle", "viridis"),
                                    (right, extra, "cost / cost of the same step with no steer", "magma")):
        points = ax.scatter(x, y, c=values, cmap=cmap, s=260, marker="s", edgecolors="k", linewidths=0.4)
        fig.colorbar(points, ax=ax, label=label)
        for xi, yi, v in zip(x, y, values):
            ax.annotate(f"{v:.3g}", (xi, yi), ha="center", va="center", fontsize=6.5,
                        color="w" if cmap == "magma" else "k")
        if broken:
            ax.plot([r["step"] for r in broken], [r.get("steer", 0.0) for r in broken], "x", color="tab:red", ms=10,
                    mew=2, label="not solved")
            ax.legend(fontsize=8, loc="upper left")
        ax.set_xlabel(f"step {component} per cycle")
        ax.set_ylabel(f"steer {steer} per cycle")
        ax.grid(True, alpha=0.3)
    left.set_title("cheapest gait for each (step, steer)", fontsize=10)
    right.set_title("what the steer costs", fontsize=10)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    paths = save_figure(fig, output_dir, stem)
    plt.close(fig)
    return paths
