"""The figure of a rotation plan: the body frame's predicted orientation over time, the goal, and where runs ended."""

from __future__ import annotations

import math
import textwrap
from typing import Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..geometry.lie_groups import SO3, continuous_coords, nearest_branch  # noqa: E402

COLORS = ("tab:red", "tab:green", "tab:blue")


def orientation_coords(rotations) -> np.ndarray:
    """(k, 3) rotation vectors of (k, 3, 3) rotations from the identity, followed without wrap."""
    return continuous_coords(SO3, rotations)


def plot_rotation_plan(system, plan, path_png, runs: Sequence = (), title: Optional[str] = None) -> str:
    """Top: the rotation vector of the predicted orientation over time (the cycles' segments shaded), the goal
    dashed; each run's measured orientation after every cycle. Bottom: the angle to the goal over time."""
    times, rotations = plan.predicted_path
    coords = orientation_coords(rotations)
    goal = nearest_branch(SO3, SO3.log(plan.goal), coords[-1])
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8.0, 6.4), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    t0 = 0.0
    for p in plan.pieces:
        if p.kind == "cycle":
            ax.axvspan(t0, t0 + p.duration, color={"rot_x": "tab:red", "rot_y": "tab:green", "rot_z": "tab:blue"}.get(
                p.label, "0.8"), alpha=0.06, lw=0)
        t0 += p.duration
    for k, (name, color) in enumerate(zip(("rot_x", "rot_y", "rot_z"), COLORS)):
        ax.plot(times, coords[:, k], color=color, lw=1.6, label=f"{name} predicted")
        ax.axhline(goal[k], color=color, ls="--", lw=1.0)
    ax.plot([], [], color="0.3", ls="--", lw=1.0, label="goal")
    styles = {"open loop": "x", "closed loop": "o"}
    err = [float(np.linalg.norm(SO3.log(plan.goal.T @ R))) for R in rotations]
    ax2.semilogy(times, np.maximum(np.degrees(err), 1e-12), color="0.3", lw=1.4, label="prediction")
    for run in runs:
        marker = styles.get(run.mode, "+")
        pts = np.array([SO3.log(R) for R in run.rotations + [run.final_rotation]])
        ts = np.array(run.times + [run.duration])
        pts = np.array([nearest_branch(SO3, v, coords[min(np.searchsorted(times, t), len(times) - 1)])
                        for v, t in zip(pts, ts)])
        for k, color in enumerate(COLORS):
            ax.plot(ts, pts[:, k], marker, color=color, ms=4, mfc="none")
        ax.plot([], [], marker, color="0.3", mfc="none",
                label=f"{run.mode} in Drake: {run.error_deg:.2f} deg from the goal")
        run_err = [math.degrees(float(np.linalg.norm(SO3.log(plan.goal.T @ R)))) for R in run.rotations]
        run_err.append(run.error_deg)
        ax2.semilogy(ts, np.maximum(run_err, 1e-12), marker + "-", ms=4, lw=0.8, mfc="none", label=run.mode)
    ax.set_ylabel("rotation vector [rad, start frame]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best", ncol=2)
    ax2.axhline(2.0, color="tab:red", ls=":", lw=1.0, label="2 degrees")
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("angle to the goal [deg]")
    ax2.grid(alpha=0.3, which="both")
    ax2.legend(fontsize=8, loc="best")
    hold = f", last shape held {plan.hold:.2g} s" if plan.hold > 1e-9 else ""
    title = title or (f"{system.name}: {plan.cycles} cycles of {plan.period:.3g} s to the goal at {plan.until:.3g} s"
                      f"{hold}, cost {plan.cost:.4g}")
    ax.set_title("\n".join(textwrap.wrap(title, 95)), fontsize=10)
    fig.tight_layout()
    fig.savefig(path_png, dpi=130)
    plt.close(fig)
    return str(path_png)
