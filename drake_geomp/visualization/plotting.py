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
    plant, ctx = system.plant, system.context
    plant.SetPositions(ctx, system.joint_positions(r))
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
        ax.legend(handles=[Patch(facecolor="white", edgecolor="0.3", hatch="///", label="outside joint limits")],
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
    fig.suptitle(f"{head}\n{100 * outside:.0f} % of the plane shown lies outside the joint limits (grey / hatched, "
                 f"left out of all statistics); top: isometric embedding; thicker line = slower", fontsize=10.5)
    save_figure(fig, output_dir, f"subspace_{system.name}")
    plt.close(fig)


def stick_segments(system, r, R_WP=None):
    """Bones of a legged robot at shape r: (J, 2, 3) world points, pelvis turned by R_WP, COM at the origin."""
    plant, ctx = system.plant, system.context
    plant.SetPositions(ctx, system.joint_positions(r))
    R = np.eye(3) if R_WP is None else np.asarray(R_WP)
    com = plant.CalcCenterOfMassPositionInWorld(ctx)
    segments = []
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_velocities() == 6:  # the floating base
            continue
        a = plant.EvalBodyPoseInWorld(ctx, joint.parent_body()).translation()
        b = plant.EvalBodyPoseInWorld(ctx, joint.child_body()).translation()
        segments.append([R @ (a - com), R @ (b - com)])
    return np.array(segments)


# Pelvis box in the pelvis frame (m): behind / ahead of the hips, between them, below / above.
PELVIS_BOX = ((-0.09, 0.12), (-0.135, 0.135), (-0.03, 0.12))
PELVIS_EDGES = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)]
LEG_COLORS = {"left": "tab:blue", "right": "tab:orange"}
# Side view from the robot's right (-y): x forward to the right; front view facing the robot: +y (its left) to the right.
VIEWS = {"side": (0, 2, -1), "front": (1, 2, 1)}  # (screen x axis, screen y axis, sign of the depth towards the viewer)
QUARTERS = ["0", "T/8", "T/4", "3T/8"]


def legged_pose(system, r, R_WP=None):
    """A legged robot at shape r turned by R_WP about its centre of mass (at the origin), as 3-D points.

    Returns a dict: ``legs`` {side: (J, 2, 3) bones}, ``pelvis`` (8, 3) box corners,
    ``axes`` (3, 3) the pelvis's unit x, y, z axes in the world, ``hip_angles``
    {joint name: rad} for the hip joints.
    """
    plant, ctx = system.plant, system.context
    bones = stick_segments(system, r, R_WP)
    legs = {"left": [], "right": []}
    for index, seg in zip([i for i in plant.GetJointIndices() if plant.get_joint(i).num_velocities() != 6], bones):
        name = plant.get_joint(index).name()
        legs["left" if "left" in name else "right"].append(seg)
    R = np.eye(3) if R_WP is None else np.asarray(R_WP)
    com = plant.CalcCenterOfMassPositionInWorld(ctx)
    X_WP = plant.EvalBodyPoseInWorld(ctx, system.frame_F0.body())
    corners = np.array([[x, y, z] for x in PELVIS_BOX[0] for y in PELVIS_BOX[1] for z in PELVIS_BOX[2]])
    pelvis = (X_WP.rotation().matrix() @ corners.T).T + X_WP.translation()
    hips = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_velocities() == 1 and joint.name().startswith("hip_"):
            hips[joint.name()] = float(joint.GetOnePosition(ctx))
    return {"legs": {k: np.array(v) for k, v in legs.items()}, "pelvis": (pelvis - com) @ R.T,
            "axes": (R @ X_WP.rotation().matrix()).T, "hip_angles": hips}


def _draw_legged_view(ax, pose, view, limits):
    """One orthographic view of a legged pose: far leg pale, pelvis box, near leg; reference and body axes."""
    i, j, toward = VIEWS[view]
    legs = pose["legs"]
    depth = {side: toward * legs[side][..., 3 - i - j].mean() if len(legs[side]) else 0.0 for side in legs}
    far, near = sorted(legs, key=lambda side: depth[side])
    ax.axhline(0.0, color="0.55", lw=0.8, ls="--", zorder=0)  # world horizontal through the centre of mass
    ax.axvline(0.0, color="0.8", lw=0.6, ls=":", zorder=0)
    for seg in legs[far]:
        ax.plot(seg[:, i], seg[:, j], "-", color=LEG_COLORS[far], lw=2.2, alpha=0.45, solid_capstyle="round", zorder=1)
    box = pose["pelvis"]
    for a, b in PELVIS_EDGES:
        ax.plot(box[[a, b], i], box[[a, b], j], "-", color="0.25", lw=1.2, zorder=2)
    for seg in legs[near]:
        ax.plot(seg[:, i], seg[:, j], "-", color=LEG_COLORS[near], lw=2.8, solid_capstyle="round", zorder=3)
    centre = box.mean(axis=0)
    for axis, color in zip(pose["axes"][[0, 2]], ("tab:red", "tab:green")):
        tip = centre + 0.22 * axis
        ax.annotate("", xy=(tip[i], tip[j]), xytext=(centre[i], centre[j]),
                    arrowprops=dict(arrowstyle="-|>", color=color, lw=1.3, mutation_scale=9), zorder=4)
    ax.plot(0.0, 0.0, "k+", ms=7, mew=1.2, zorder=4)
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_color("0.8")


def _view_limits(poses, margin=0.06):
    """Equal-scale limits {view: ((lo, hi), (lo, hi))} holding every drawn point of every pose, with a margin (m).

    Both views share the vertical range, so one metre is as long in each.
    """
    points = []
    for pose in poses:
        points += [pose["pelvis"]] + [legs.reshape(-1, 3) for legs in pose["legs"].values() if len(legs)]
        points.append(pose["pelvis"].mean(axis=0) + 0.22 * pose["axes"][[0, 2]])
    points = np.vstack(points + [np.zeros((1, 3))])
    lo, hi = points.min(axis=0) - margin, points.max(axis=0) + margin
    return {view: ((lo[i], hi[i]), (lo[j], hi[j])) for view, (i, j, _) in VIEWS.items()}


def cassie_quarter_data(system, gait, steps: int = 64):
    """Poses at the quarter points of half a period, pitch so far (deg) at each, the net pitch per period
    (deg) and the period at unit cost (the metric length of the gait)."""
    from ..analysis.displacement_reports import trajectory
    from ..geometry.displacement import path_length, sample_gait
    from ..geometry.lie_groups import SO3

    phases, rot = trajectory(system, gait, steps=steps)
    k = system.direction_index
    idx = [col * steps // 8 for col in range(4)]
    poses = [legged_pose(system, gait(phases[i]), SO3.exp(rot[i])) for i in idx]
    so_far = [float(np.degrees(rot[i][k])) for i in idx]
    period = float(path_length(sample_gait(system, gait)))
    return poses, so_far, float(np.degrees(rot[-1][k])), period


def _hip_text(pose, shape_names):
    """The hip abduction and rotation angles of both legs, one line each ("fixed" when not in the shape)."""
    h = pose["hip_angles"]
    lines = []
    for kind in ("abduction", "rotation"):
        if f"hip_{kind}_left" in h:
            fixed = "" if f"hip_{kind}_left" in shape_names else " (fixed)"
            lines.append(f"hip {kind} L {np.degrees(h[f'hip_{kind}_left']):+.0f}°, "
                         f"R {np.degrees(h[f'hip_{kind}_right']):+.0f}°{fixed}")
    return "\n".join(lines)


def cassie_layout(fig, rows, data, spec=None):
    """Axes (rows, 4, 2): per quarter point a side and a front view, widths in proportion to their extents.

    ``spec`` is a region of the figure (a SubplotSpec) to fill, else the whole figure.
    """
    limits = _view_limits([p for poses, *_ in data for p in poses])
    widths = [np.ptp(limits["side"][0]), np.ptp(limits["front"][0]), 0.12] * 4
    options = dict(width_ratios=widths[:-1] + [1e-3], wspace=0.05, hspace=0.55)
    grid = fig.add_gridspec(rows, 12, **options) if spec is None else spec.subgridspec(rows, 12, **options)
    return np.array([[[fig.add_subplot(grid[r, 3 * c]), fig.add_subplot(grid[r, 3 * c + 1])] for c in range(4)]
                     for r in range(rows)]), limits


def draw_cassie_quarter_points(fig, systems, gaits, spec=None):
    """Legged robots at the quarter points of half a period, one row per system in ``spec`` (a SubplotSpec, else
    the whole figure): each quarter point a side (sagittal) view beside a front view, orthographic, equal scales."""
    data = [cassie_quarter_data(system, gait) for system, gait in zip(systems, gaits)]
    axes, limits = cassie_layout(fig, len(systems), data, spec)
    for m, (system, (poses, so_far, net, period)) in enumerate(zip(systems, data)):
        for col, pose in enumerate(poses):
            side, front = axes[m, col]
            _draw_legged_view(side, pose, "side", limits["side"])
            _draw_legged_view(front, pose, "front", limits["front"])
            side.set_title(f"t = {QUARTERS[col]}: pitch so far {so_far[col]:+.1f}°", fontsize=8.5, loc="left")
            side.set_xlabel(_hip_text(pose, system.shape_names), fontsize=7, loc="left")
            front.set_xlabel("front", fontsize=7)
        axes[m, 0, 0].set_ylabel("side", fontsize=7)
        axes[m, 0, 0].annotate(
            f"{system.name}: net pitch {net:+.1f}° per period; period at unit force metric T = {period:.2f}, "
            f"so {net / period:+.1f}° per unit of T",
            xy=(0.0, 1.0), xycoords="axes fraction", xytext=(0, 20), textcoords="offset points",
            fontsize=10, weight="bold", ha="left")
    return axes


def plot_cassie_quarter_points(systems, gaits, output_dir, stem: str = "cassie_gaits", label: str = "gaits"):
    """Paper fig. 6: each model at the quarter points of half a period, side and front views, pelvis rotation included.

    ``label`` names the gaits in the title (e.g. "optimal gaits").
    """
    import matplotlib.pyplot as plt

    from ..files.results_io import save_figure

    fig = plt.figure(figsize=(12, 3.0 * len(systems) + 0.8))
    draw_cassie_quarter_points(fig, systems, gaits)
    fig.suptitle(f"Cassie in free fall, {label}: half a period; left leg blue, right orange, far leg pale; "
                 "pelvis box with its forward (red) and up (green) axes;\ndashed line: world horizontal through "
                 "the centre of mass (+, fixed); pitch so far is the rotation since t = 0; each quarter point: side view from the right, front view", fontsize=9.5)
    fig.subplots_adjust(left=0.03, right=0.99, bottom=0.08, top=1 - 1.2 / (3.0 * len(systems) + 0.8))
    save_figure(fig, output_dir, stem)
    plt.close(fig)
