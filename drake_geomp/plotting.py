"""Pictures of the geometry: connection fields, CCF maps, gaits with their pace, robots along a gait.

Functions draw into matplotlib axes and return them; studies save the
figures. Signed quantities use a diverging colour map centred at zero.
"""

from __future__ import annotations

import numpy as np

from .coordinate_optimization import CoordinateChange
from .locomotion_system import curvature_from

DIRECTION_NAMES = {"SE2": ("x", "y", "theta"), "SO3": ("roll", "pitch", "yaw")}


def shape_grid(system, gait, grid: int = 41, margin: float = 0.35):
    """A square grid over the gait's bounding box (2-D shape spaces), inside the limits."""
    t = 2 * np.pi * np.arange(256) / 256
    r = gait(t)
    lo, hi = r.min(axis=0), r.max(axis=0)
    pad = margin * (hi - lo).max()
    lo = np.maximum(lo - pad, system.shape_lower)
    hi = np.minimum(hi + pad, system.shape_upper)
    axes = [np.linspace(a, b, grid) for a, b in zip(lo, hi)]
    X, Y = np.meshgrid(*axes, indexing="xy")
    return X, Y, np.column_stack([X.ravel(), Y.ravel()])


def connection_and_ccf(system, points, coords: CoordinateChange | None = None):
    """A and D(-A) at points (P, 2), in the new frame if ``coords`` is given."""
    data = system.evaluate(points)
    D = curvature_from(system.group, data.A, data.dA)
    if coords is None:
        return data.A, D
    A_new = coords.transform_connection(points, data.A)
    Ad = system.group.Ad(system.group.inverse(coords.beta(points)))
    return A_new, np.einsum("pab,pbij->paij", Ad, D)  # the CCF is covariant


def pace_widths(system, gait, samples: int = 200, thin: float = 1.0, thick: float = 5.0):
    """Line widths along the gait, thicker where the shape moves slower (in the cost metric)."""
    t = 2 * np.pi * np.arange(samples + 1) / samples
    r, v = gait(t), gait(t, 1)
    M = system.evaluate(r, derivatives=False).metric
    speed = np.sqrt(np.einsum("ti,tij,tj->t", v, M, v))
    slow = 1.0 / np.maximum(speed, 1e-12)
    scaled = (slow - slow.min()) / max(np.ptp(slow), 1e-12)
    return t, r, thin + (thick - thin) * scaled


def draw_gait(ax, system, gait, color="k"):
    """The gait as a closed curve whose thickness shows its pace, with a direction arrow."""
    _, r, widths = pace_widths(system, gait)
    for k in range(len(r) - 1):
        ax.plot(r[k:k + 2, 0], r[k:k + 2, 1], color=color, lw=widths[k], solid_capstyle="round")
    k = len(r) // 8
    ax.annotate("", xy=r[k + 1], xytext=r[k], arrowprops=dict(arrowstyle="->", color=color, lw=1.5))
    return ax


def chain_outline(system, r, g=None):
    """Link segments of a planar chain at shape r, its body frame at pose g (SE(2) matrix): list of (2, 2)."""
    plant, ctx = system.plant, system.context
    plant.SetPositions(ctx, system.joint_positions(r))
    F = system._F0
    phi = np.asarray(r) @ system._rotation_coeff
    X_WF = plant.CalcRelativeTransform(ctx, plant.world_frame(), F).GetAsMatrix4()
    Rphi = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    R_WF, p_WF = X_WF[:2, :2] @ Rphi, X_WF[:2, 3]
    g = np.eye(3) if g is None else g
    segments = []
    for fc, moving, carrier, frame in system._frames:
        X = plant.CalcRelativeTransform(ctx, plant.world_frame(), frame).GetAsMatrix4()
        half = 0.5 * (fc.length or 2 * fc.semi_major or 0.1)
        ends = np.array([X[:2, 3] - half * X[:2, 0], X[:2, 3] + half * X[:2, 0]])
        local = (ends - p_WF) @ R_WF  # in the body frame
        segments.append(local @ g[:2, :2].T + g[:2, 2])
    return segments
