"""Pictures of the geometry: connection fields, CCF maps, gaits with their pace, robots along a gait.

Functions draw into matplotlib axes and return them; studies save the
figures. Signed quantities use a diverging colour map centred at zero.
"""

from __future__ import annotations

import numpy as np

from .coordinate_optimization import CoordinateChange
from .locomotion_system import curvature_from

# The group's coordinates as tables and figures name them. SO(3) positions
# are rotation vectors (exponential coordinates): rot_x, rot_y, rot_z are
# its components about the body axes, not Drake's RollPitchYaw angles.
COMPONENT_LABELS = {"SE2": ("x", "y", "theta"), "SO3": ("rot_x", "rot_y", "rot_z")}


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


def plot_connection_ccf(system, gait, output_dir, grid: int = 41, label: str = "gait"):
    """Paper fig. 2: forward connection field and CCF in the gait's optimal coordinates (n = 2).

    ``label`` names the gait in the title (e.g. "optimal gait" for an optimiser's result).
    """
    import matplotlib.pyplot as plt

    from .coordinate_optimization import optimize_coordinates
    from .results_io import save_figure

    coords = optimize_coordinates(system, gait)
    X, Y, points = shape_grid(system, gait, grid)
    A_new, D_new = connection_and_ccf(system, points, coords)
    k = system.direction_index
    fig, (left, right) = plt.subplots(1, 2, figsize=(10.5, 4.6))
    step = max(1, grid // 16)
    U = -A_new[:, k, 0].reshape(X.shape)
    V = -A_new[:, k, 1].reshape(X.shape)
    left.quiver(X[::step, ::step], Y[::step, ::step], U[::step, ::step], V[::step, ::step], color="tab:blue", width=0.004)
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


def plot_subspace(system, gait, maps, output_dir):
    """Paper fig. 5: the gait on the isometric surface of its subspace, by projected CCF and capture rate."""
    import matplotlib.pyplot as plt
    from matplotlib import cm, colors

    from .results_io import save_figure

    E = maps.embedding
    fig = plt.figure(figsize=(11, 4.8))
    _, _, widths = pace_widths(system, gait, samples=len(maps.gait_embedded))
    lim = np.abs(maps.projected_ccf).max()
    panels = [(maps.projected_ccf, colors.Normalize(-lim, lim), "RdGy_r", "projected CCF (flux per metric area)"),
              (maps.capture_rate, colors.Normalize(0, 1), "RdGy_r", "CCF capture rate")]
    for col, (values, norm, cmap, label) in enumerate(panels):
        ax = fig.add_subplot(1, 2, col + 1, projection="3d")
        ax.plot_surface(E[..., 0], E[..., 1], E[..., 2], facecolors=plt.get_cmap(cmap)(norm(values)),
                        rstride=1, cstride=1, linewidth=0, antialiased=False, shade=False, alpha=0.9)
        g = maps.gait_embedded
        for i in range(len(g) - 1):
            ax.plot(g[i:i + 2, 0], g[i:i + 2, 1], g[i:i + 2, 2], color="tab:blue", lw=widths[i], zorder=10)
        fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.6, label=label)
        ax.set_title(label, fontsize=10)
        ax.set_box_aspect((np.ptp(E[..., 0]), np.ptp(E[..., 1]), max(np.ptp(E[..., 2]), 0.05 * np.ptp(E[..., 0]))))
        ax.view_init(elev=55, azim=-60)
        ax.set_axis_off()
    fig.suptitle(f"{system.name}: optimal gait in its principal subspace, isometric embedding "
                 "(thicker = slower)", fontsize=11)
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


def draw_cassie_quarter_points(axes, systems, gaits):
    """Legged robots at the quarter points of half a period into axes (rows, 4), sagittal view."""
    from .lie_groups import SO3
    from .optimal_frame import trajectory

    colors = {"left": "tab:blue", "right": "tab:orange"}
    for row, (system, gait) in enumerate(zip(systems, gaits)):
        phases, rot = trajectory(system, gait, steps=64)
        for col in range(4):
            i = col * 8  # quarter points of the half period [0, pi]
            ax = axes[row, col]
            for seg in stick_segments(system, gait(phases[i]), SO3.exp(rot[i])):
                side = "left" if seg[:, 1].mean() > 0 else "right"
                ax.plot(seg[:, 0], seg[:, 2], "-", color=colors[side], lw=2.5, solid_capstyle="round")
            ax.set_title(f"t = {['0', 'T/8', 'T/4', '3T/8'][col]}, rotation vector y {np.degrees(rot[i][1]):.0f} deg",
                         fontsize=9)
            ax.set_aspect("equal")
            ax.set_xlim(-0.8, 0.8)
            ax.set_ylim(-0.9, 0.6)
            ax.axis("off")
        axes[row, 0].text(-0.8, 0.55, system.name, fontsize=10, weight="bold")


def plot_cassie_quarter_points(systems, gaits, output_dir, stem: str = "cassie_gaits", label: str = "gaits"):
    """Paper fig. 6: each model at the quarter points of half a period, sagittal view, pelvis rotation included.

    ``label`` names the gaits in the title (e.g. "optimal gaits").
    """
    import matplotlib.pyplot as plt

    from .results_io import save_figure

    fig, axes = plt.subplots(len(systems), 4, figsize=(10, 3.0 * len(systems)), squeeze=False)
    draw_cassie_quarter_points(axes, systems, gaits)
    fig.suptitle(f"Cassie in free fall, {label}: half a period (left leg blue, right orange), "
                 "centre of mass fixed", fontsize=10)
    fig.tight_layout()
    save_figure(fig, output_dir, stem)
    plt.close(fig)
