"""Pictures of the geometry: connection fields, CCF maps, gaits with their pace, robots along a gait.

Functions draw into matplotlib axes and return them; studies save the
figures. Signed quantities use a diverging colour map centred at zero.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RotationMatrix

from ..geometry.constraint_curvature import curvature_from
from ..geometry.coordinate_change import CoordinateChange
from ..geometry.gait import uniform_phases


def shape_grid(system, gait, grid: int = 41, margin: float = 0.35):
    """A square grid over the gait's bounding box (2-D shape spaces), inside the limits."""
    t = uniform_phases(256)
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
    t = uniform_phases(samples, endpoint=True)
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
    plant, ctx = system.plant, system.create_context(r)  # a Context of its own, posed at r
    X_WF = plant.CalcRelativeTransform(ctx, plant.world_frame(), system.frame_F0).GetAsMatrix4()
    Rphi = RotationMatrix.MakeZRotation(system.body_frame_angle(r)).matrix()[:2, :2]
    R_WF, p_WF = X_WF[:2, :2] @ Rphi, X_WF[:2, 3]
    g = np.eye(3) if g is None else g
    segments = []
    for fc, moving, carrier, frame in system.constraint_frames:
        X = plant.CalcRelativeTransform(ctx, plant.world_frame(), frame).GetAsMatrix4()
        half = 0.5 * (fc.length or 2 * fc.semi_major or 0.1)
        ends = np.array([X[:2, 3] - half * X[:2, 0], X[:2, 3] + half * X[:2, 0]])
        local = (ends - p_WF) @ R_WF  # in the body frame
        segments.append(local @ g[:2, :2].T + g[:2, 2])
    return segments


def _round_key(value: float) -> float:
    """A round arrow length for a quiver key: 1, 2 or 5 times a power of ten, near the longest arrow."""
    half = 0.8 * value if value > 0 else 1.0
    exponent = np.floor(np.log10(half))
    mantissa = half / 10 ** exponent
    return float(min((1, 2, 5, 10), key=lambda m: abs(np.log(m / mantissa))) * 10 ** exponent)


def plot_connection_ccf(system, gait, output_dir, grid: int = 41, label: str = "gait"):
    """Paper fig. 2: forward connection field and CCF in the gait's optimal coordinates (n = 2).

    ``label`` names the gait in the title (e.g. "optimal gait" for an optimiser's result).
    """
    import matplotlib.pyplot as plt

    from ..files.results_io import save_figure
    from ..geometry.coordinate_optimization import optimize_coordinates

    coords = optimize_coordinates(system, gait)
    X, Y, points = shape_grid(system, gait, grid)
    A_new, D_new = connection_and_ccf(system, points, coords)
    k = system.direction_index
    fig, (left, right) = plt.subplots(1, 2, figsize=(10.5, 4.6))
    step = max(1, grid // 16)
    U = -A_new[:, k, 0].reshape(X.shape)
    V = -A_new[:, k, 1].reshape(X.shape)
    arrows = left.quiver(X[::step, ::step], Y[::step, ::step], U[::step, ::step], V[::step, ::step],
                         color="tab:blue", width=0.004)
    key = _round_key(np.hypot(U, V).max())
    left.quiverkey(arrows, 0.78, -0.125, key, f"{key:g} body lengths / rad", labelpos="E", coordinates="axes",
                   fontproperties={"size": 8})
    draw_gait(left, system, gait)
    left.set_title("forward connection $-A_x$ (optimal coordinates)", fontsize=10)
    ccf = D_new[:, k, 0, 1].reshape(X.shape)
    lim = np.abs(ccf).max()
    im = right.pcolormesh(X, Y, ccf, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="auto")
    draw_gait(right, system, gait)
    fig.colorbar(im, ax=right, label="$D(-A)_x$ (body lengths / rad$^2$)")
    right.set_title("forward CCF (optimal coordinates)", fontsize=10)
    for ax in (left, right):
        ax.set_xlabel(r"$\alpha_1$ (rad)")
        ax.set_ylabel(r"$\alpha_2$ (rad)")
        ax.set_aspect("equal")
    fig.suptitle(f"{system.name}: {label}; line thickness shows pace (thicker = slower)", fontsize=11)
    fig.tight_layout()
    save_figure(fig, output_dir, f"connection_ccf_{system.name}")
    plt.close(fig)


def _subspace_scales(maps, cmap):
    """(norm, cmap, ticks) for the CCF, set by the values inside the limits, and for the capture rate on [0, 1].

    Zero is the middle of the diverging map; a one-signed CCF uses only its
    half of the map, so the colours span the data.
    """
    from matplotlib import colors
    from matplotlib.ticker import MaxNLocator

    ccf = maps.projected_ccf[np.isfinite(maps.projected_ccf)]
    lo, hi = (float(ccf.min()), float(ccf.max())) if ccf.size else (-1.0, 1.0)
    half = np.linspace(0.5, 1.0, 128)
    if lo < 0 < hi:
        norm, ccf_cmap = colors.TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi), cmap
        ticks = np.union1d(MaxNLocator(3).tick_values(lo, 0), MaxNLocator(4).tick_values(0, hi))
        ticks = ticks[(ticks >= lo) & (ticks <= hi)]
    elif hi > 0:
        norm, ccf_cmap, ticks = colors.Normalize(0.0, hi), colors.ListedColormap(cmap(half)), None
    else:
        norm, ccf_cmap, ticks = colors.Normalize(lo, 0.0), colors.ListedColormap(cmap(1.0 - half[::-1])), None
    return (norm, ccf_cmap, ticks), (colors.Normalize(0.0, 1.0), cmap, np.linspace(0, 1, 6))


OUTSIDE_LIMITS_RGBA = (0.6, 0.6, 0.6, 0.25)


def _draw_subspace_surface(ax, maps, values, norm, cmap, widths):
    """The isometric surface coloured by ``values`` (outside-limit faces pale grey), the gait on top."""
    E = maps.embedding
    rgba = cmap(norm(np.nan_to_num(values)))
    rgba[~np.isfinite(values)] = OUTSIDE_LIMITS_RGBA
    ax.computed_zorder = False  # draw the gait over the surface, never hidden behind it
    ax.plot_surface(E[..., 0], E[..., 1], E[..., 2], facecolors=rgba, rstride=1, cstride=1,
                    linewidth=0.15, edgecolor=(1, 1, 1, 0.25), antialiased=True, shade=False, zorder=1)
    g = np.vstack([maps.gait_embedded, maps.gait_embedded[:1]])
    for i in range(len(g) - 1):
        ax.plot(g[i:i + 2, 0], g[i:i + 2, 1], g[i:i + 2, 2], color="tab:blue", lw=widths[i],
                solid_capstyle="round", zorder=5)
    ax.set_box_aspect((np.ptp(E[..., 0]), np.ptp(E[..., 1]), max(np.ptp(E[..., 2]), 0.15 * np.ptp(E[..., 0]))),
                      zoom=1.35)
    ax.view_init(elev=62, azim=-60)
    ax.set_axis_off()


def _draw_subspace_plane(ax, maps, values, norm, cmap, widths):
    """The same map flat in the plane's coordinates: filled contours, hatched outside the limits, the gait."""
    from matplotlib.patches import Patch
    from matplotlib.ticker import MaxNLocator

    Z1, Z2 = np.meshgrid(maps.z1, maps.z2, indexing="ij")
    fill = np.linspace(norm.vmin, norm.vmax, 41)
    ax.contourf(Z1, Z2, np.clip(values, norm.vmin, norm.vmax), levels=fill, cmap=cmap, norm=norm)
    if np.isfinite(values).sum() > 3:
        cs = ax.contour(Z1, Z2, values, levels=MaxNLocator(6).tick_values(norm.vmin, norm.vmax), colors="k",
                        linewidths=0.5, alpha=0.7)
        ax.clabel(cs, fontsize=7, fmt="%.2g", inline_spacing=2)
    if not maps.inside_limits.all():
        ax.contourf(Z1, Z2, (~maps.inside_limits).astype(float), levels=[0.5, 1.5], colors="none", hatches=["///"])
        ax.contour(Z1, Z2, maps.inside_limits.astype(float), levels=[0.5], colors="0.3", linewidths=0.8)
        ax.legend(handles=[Patch(facecolor="white", edgecolor="0.3", hatch="///", label="plane point outside joint limits")],
                  loc="lower right", fontsize=8, framealpha=0.9)
    g = np.vstack([maps.gait_plane, maps.gait_plane[:1]])
    for i in range(len(g) - 1):
        ax.plot(g[i:i + 2, 0], g[i:i + 2, 1], color="tab:blue", lw=widths[i], solid_capstyle="round")
    k = len(g) // 8
    ax.annotate("", xy=g[k + 3], xytext=g[k], arrowprops=dict(arrowstyle="-|>", color="tab:blue", lw=1.2))
    ax.set_xlabel("$z_1$ (first principal direction, rad)")
    ax.set_ylabel("$z_2$ (second, rad)")
    ax.set_aspect("equal")


def plot_subspace(system, gait, maps, output_dir):
    """Paper fig. 5: the gait on the isometric surface of its subspace, by projected CCF and capture rate.

    Top row: the Isomap surface (path lengths match the cost metric); bottom
    row: the same maps flat in the plane's coordinates, with contour values.
    Plane points outside the joint limits are pale grey (top) and hatched
    (bottom), and carry no values. Line thickness shows pace (thicker = slower).
    """
    import matplotlib.pyplot as plt
    from matplotlib import cm

    from ..analysis.subspace_analysis import enclosed_mask
    from ..files.results_io import save_figure

    ccf_scale, capture_scale = _subspace_scales(maps, plt.get_cmap("RdGy_r"))
    _, _, widths = pace_widths(system, gait, samples=len(maps.gait_plane), thin=0.7, thick=3.0)
    enclosed = enclosed_mask(maps.z1, maps.z2, maps.gait_plane)
    capture_inside = np.nanmean(np.where(enclosed, maps.capture_rate, np.nan)) if enclosed.any() else np.nan
    panels = [(maps.projected_ccf, ccf_scale, "projected CCF (flux per metric area)",
               "projected CCF (red > 0 adds to the forward displacement)"),
              (maps.capture_rate, capture_scale, "capture rate (1 = the plane of largest flux)",
               f"capture rate: mean {capture_inside:.2f} inside the gait, {np.mean(maps.capture_at_gait):.2f} "
               "at the gait's shapes")]
    fig = plt.figure(figsize=(12, 9.5))
    fig.subplots_adjust(top=0.9, bottom=0.06, hspace=0.02, wspace=0.15)
    for col, (values, (norm, cmap, ticks), label, title) in enumerate(panels):
        ax3 = fig.add_subplot(2, 2, col + 1, projection="3d")
        _draw_subspace_surface(ax3, maps, values, norm, cmap, widths)
        ax3.set_title(title, fontsize=10)
        ax2 = fig.add_subplot(2, 2, col + 3)
        _draw_subspace_plane(ax2, maps, values, norm, cmap, widths)
        fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=[ax3, ax2], shrink=0.5, label=label, ticks=ticks)
    sub = maps.subspace
    outside = 1.0 - maps.inside_limits.mean()
    head = f"{system.name}: optimal gait in its principal 2-D subspace"
    if sub is not None:
        head += (f"; the plane keeps {100 * sub.fraction:.1f} % of the gait's variance "
                 f"(reconstructs {100 * sub.reconstruction:.0f} % RMS, {100 * maps.reconstruction_metric:.0f} % in the cost metric)")
    phases = np.linspace(0.0, 2 * np.pi, 4 * len(maps.gait_plane), endpoint=False)
    shapes = gait(phases)
    keeps = bool(np.all(shapes >= system.shape_lower - 1e-9) and np.all(shapes <= system.shape_upper + 1e-9))
    gait_note = ("the gait itself keeps every shape limit: its shapes lie off this plane, so where its projection "
                 "crosses hatched points, those plane points are outside, not the gait" if keeps
                 else "the gait itself leaves its shape limits")
    fig.suptitle(f"{head}\n{100 * outside:.0f} % of the plane shown lies outside the joint limits (grey / hatched, "
                 f"left out of all statistics); top: isometric embedding; thicker line = slower\n{gait_note}",
                 fontsize=10.5)
    save_figure(fig, output_dir, f"subspace_{system.name}")
    plt.close(fig)
