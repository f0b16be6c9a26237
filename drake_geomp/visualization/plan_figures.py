"""The figure of a plan: the body frame's predicted path in the world, the goal, and where runs ended."""

from __future__ import annotations

import math
from typing import Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .plotting import chain_outline  # noqa: E402


def _arrow(ax, g, length, **kw):
    ax.annotate("", xy=(g[0, 2] + length * g[0, 0], g[1, 2] + length * g[1, 0]), xytext=(g[0, 2], g[1, 2]),
                arrowprops=dict(arrowstyle="->", lw=1.6, **kw))


def plot_plan(system, plan, path_png, runs: Sequence = (), title: Optional[str] = None) -> str:
    """Predicted path (every cycle's start marked, the robot drawn at the start and at the end), the goal,
    and each run's measured poses after every cycle (``runs``: Execution objects)."""
    times, poses = plan.predicted_path
    fig, ax = plt.subplots(figsize=(7.0, 7.0))
    ax.plot(poses[:, 0, 2], poses[:, 1, 2], color="0.35", lw=1.2, label="predicted path (body frame origin)")
    t = 0.0
    for p in plan.pieces:  # the body frame at each cycle's start
        for _ in range(p.repeats):
            g = poses[min(np.searchsorted(times, t), len(poses) - 1)]
            ax.plot(g[0, 2], g[1, 2], ".", color="0.35", ms=3)
            t += p.period
    goal = plan.goal
    d = max(float(np.hypot(goal[0, 2], goal[1, 2])), 0.5)
    for g, color in ((np.eye(3), "tab:blue"), (plan.final_pose, "tab:green")):
        r = plan.start_shape if color == "tab:blue" else plan.pieces[-1].path(0.0)
        for seg in chain_outline(system, r, g):
            ax.plot(seg[:, 0], seg[:, 1], color=color, lw=2.5, solid_capstyle="round")
    _arrow(ax, np.eye(3), 0.12 * d, color="tab:blue")
    ax.plot([], [], color="tab:blue", lw=2.5, label="start")
    ax.plot([], [], color="tab:green", lw=2.5, label="predicted end")
    ax.plot(goal[0, 2], goal[1, 2], "*", color="tab:red", ms=14, label="goal")
    _arrow(ax, goal, 0.12 * d, color="tab:red")
    styles = {"open loop": ("tab:orange", "x"), "closed loop": ("tab:purple", "o")}
    for run in runs:
        color, marker = styles.get(run.mode, ("k", "+"))
        pts = np.array([[0.0, 0.0]] + [[g[0, 2], g[1, 2]] for g in run.poses])
        ax.plot(pts[:, 0], pts[:, 1], marker=marker, ms=4, lw=0.8, color=color, mfc="none",
                label=f"{run.mode} in Drake: error {run.error['position']:.3g} and "
                      f"{math.degrees(run.error['heading']):.2f} deg")
        _arrow(ax, run.final_pose, 0.1 * d, color=color)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [body lengths, start frame]")
    ax.set_ylabel("y [body lengths, start frame]")
    ax.grid(alpha=0.3)
    ax.set_title(title or f"{system.name}: {plan.cycles} cycles to the goal, cost {plan.cost:.4g}")
    # Below the axes: inside, it covered the robot or the path wherever it went.
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, frameon=False)
    fig.tight_layout()
    fig.savefig(path_png, dpi=130)
    plt.close(fig)
    return str(path_png)
