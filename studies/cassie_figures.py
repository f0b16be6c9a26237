"""Cassie's paper figures drawn as stick figures: the robot at the quarter points of half a period (paper fig. 6).

The legs, their sides and the joints the panels name come from the system
files (systems/cassie_*.yaml, through the loaded system's config): each
subtree of the floating base is a leg, the left one where the symmetry
pairs' leaders drive a joint; the hip angles printed under the side views
are the pairs whose mirror image negates the angle (sign -1: hip abduction
and rotation, the joints out of the sagittal plane), read in the plant by
their shape variables' primary joints. Used by studies/paper_figures.py and
studies/cassie_renders.py; not a study of its own.
"""

import os

import numpy as np

from drake_geomp.analysis import trajectory
from drake_geomp.files import save_figure
from drake_geomp.geometry import SO3, path_length, sample_gait


def leg_sides(system) -> dict:
    """{body name: "left" | "right" | None} of the bodies below the floating base.

    Each subtree of the base is the left leg if a symmetry pair's leader drives one of its joints, the right leg
    if a follower does (Cassie's files pair every left joint with its right one); else None.
    """
    plant, config = system.plant, system.config
    drives = {s.name: set(s.joints) for s in config.shape}
    leaders = set().union(*[drives[p.leader] for p in config.symmetry])
    followers = set().union(*[drives[p.follower] for p in config.symmetry])
    children = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_velocities() != 6:
            children.setdefault(joint.parent_body().index(), []).append(joint)
    base = plant.get_body(sorted(plant.GetFloatingBaseBodies())[0])
    sides = {}
    for top in children.get(base.index(), []):
        joints, stack = [], [top]
        while stack:
            joints.append(stack.pop())
            stack += children.get(joints[-1].child_body().index(), [])
        names = {j.name() for j in joints}
        side = "left" if names & leaders else "right" if names & followers else None
        sides.update({j.child_body().name(): side for j in joints})
    return sides


def mirrored_pairs(systems) -> list:
    """[(label, leader, left joint, right joint)] of the symmetry pairs of any of ``systems`` whose mirror image
    negates the angle (sign -1), each joint its shape variable's primary (first) joint; the label is what the
    leader's and the follower's names share ("hip_abduction_left", "hip_abduction_right": "hip abduction")."""
    pairs = []
    for system in systems:
        drives = {s.name: list(s.joints) for s in system.config.shape}
        for p in system.config.symmetry:
            label = os.path.commonprefix([p.leader, p.follower]).strip("_").replace("_", " ")
            pair = (label, p.leader, drives[p.leader][0], drives[p.follower][0])
            if p.sign < 0 and pair not in pairs:
                pairs.append(pair)
    return pairs


def mirrored_lines(system, angles: dict, pairs) -> str:
    """One line per mirrored pair: its left (L) and right (R) angles, "(fixed)" when not a shape variable here."""
    lines = []
    for label, leader, left, right in pairs:
        if left in angles and right in angles:
            fixed = "" if leader in system.shape_names else " (fixed)"
            lines.append(f"{label} L {np.degrees(angles[left]):+.0f}°, R {np.degrees(angles[right]):+.0f}°{fixed}")
    return "\n".join(lines)


def stick_segments(system, context, r, R_WP=None):
    """Bones of a legged robot at shape r: (J, 2, 3) world points, pelvis turned by R_WP, COM at the origin.

    ``context``: a Context of the system's plant, set to the shape here.
    """
    plant, ctx = system.plant, context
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


def legged_pose(system, r, R_WP=None, pairs=()):
    """A legged robot at shape r turned by R_WP about its centre of mass (at the origin), as 3-D points.

    Returns a dict: ``legs`` {side: (J, 2, 3) bones} (bones off the left leg are drawn with the right, the
    pelvis's IMU mount among them), ``pelvis`` (8, 3) box corners, ``axes`` (3, 3) the pelvis's unit x, y, z
    axes in the world, ``hip_angles`` {joint name: rad} of the joints of the mirrored ``pairs``.
    """
    plant = system.plant
    ctx = plant.CreateDefaultContext()
    bones = stick_segments(system, ctx, r, R_WP)
    sides = leg_sides(system)
    legs = {"left": [], "right": []}
    for index, seg in zip([i for i in plant.GetJointIndices() if plant.get_joint(i).num_velocities() != 6], bones):
        child = plant.get_joint(index).child_body().name()
        legs["left" if sides.get(child) == "left" else "right"].append(seg)
    R = np.eye(3) if R_WP is None else np.asarray(R_WP)
    com = plant.CalcCenterOfMassPositionInWorld(ctx)
    X_WP = plant.EvalBodyPoseInWorld(ctx, system.frame_F0.body())
    corners = np.array([[x, y, z] for x in PELVIS_BOX[0] for y in PELVIS_BOX[1] for z in PELVIS_BOX[2]])
    pelvis = (X_WP.rotation().matrix() @ corners.T).T + X_WP.translation()
    hips = {name: float(plant.GetJointByName(name).GetOnePosition(ctx))
            for _, _, left, right in pairs for name in (left, right) if plant.HasJointNamed(name)}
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


def cassie_quarter_data(system, gait, steps: int = 64, pairs=()):
    """Poses at the quarter points of half a period, pitch so far (deg) at each, the net pitch per period
    (deg) and the period at unit cost (the metric length of the gait)."""
    phases, rot = trajectory(system, gait, steps=steps)
    k = system.direction_index
    idx = [col * steps // 8 for col in range(4)]
    poses = [legged_pose(system, gait(phases[i]), SO3.exp(rot[i]), pairs) for i in idx]
    so_far = [float(np.degrees(rot[i][k])) for i in idx]
    period = float(path_length(sample_gait(system, gait)))
    return poses, so_far, float(np.degrees(rot[-1][k])), period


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
    pairs = mirrored_pairs(systems)
    data = [cassie_quarter_data(system, gait, pairs=pairs) for system, gait in zip(systems, gaits)]
    axes, limits = cassie_layout(fig, len(systems), data, spec)
    for m, (system, (poses, so_far, net, period)) in enumerate(zip(systems, data)):
        for col, pose in enumerate(poses):
            side, front = axes[m, col]
            _draw_legged_view(side, pose, "side", limits["side"])
            _draw_legged_view(front, pose, "front", limits["front"])
            side.set_title(f"t = {QUARTERS[col]}: pitch so far {so_far[col]:+.1f}°", fontsize=8.5, loc="left")
            side.set_xlabel(mirrored_lines(system, pose["hip_angles"], pairs), fontsize=7, loc="left")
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

    fig = plt.figure(figsize=(12, 3.0 * len(systems) + 0.8))
    draw_cassie_quarter_points(fig, systems, gaits)
    fig.suptitle(f"Cassie in free fall, {label}: half a period; left leg blue, right orange, far leg pale; "
                 "pelvis box with its forward (red) and up (green) axes;\ndashed line: world horizontal through "
                 "the centre of mass (+, fixed); pitch so far is the rotation since t = 0; each quarter point: side view from the right, front view", fontsize=9.5)
    fig.subplots_adjust(left=0.03, right=0.99, bottom=0.08, top=1 - 1.2 / (3.0 * len(systems) + 0.8))
    save_figure(fig, output_dir, stem)
    plt.close(fig)
