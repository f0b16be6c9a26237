"""Cassie's paper figure rendered from its own geometry: Meshcat scenes screenshotted by headless Chromium.

The robot is posed at the quarter points of half a period with the body
orientation the reconstruction equation gives, turned about its centre of
mass (fixed in free fall, placed at the origin). Every visual shape of the
model is sent to Meshcat as its own object, coloured by leg (the legs as
studies/cassie_figures.py reads them from the system file), with a
translucent pelvis box and the pelvis's forward (red) and up (green) axes
added, and a fixed world horizontal through the centre of mass; the
orthographic views and their one scale are drake_geomp's robot renders.
``plot_cassie_renders`` composes the screenshots into one matplotlib figure.
Used by studies/paper_figures.py; not a study of its own.
"""

from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from drake_geomp.analysis import trajectory
from drake_geomp.app import module_from_file
from drake_geomp.files import save_figure
from drake_geomp.geometry import SO3, path_length, sample_gait
from drake_geomp.visualization import (
    VIEW_AXES,
    PosedRobot,
    chromium_available,
    render_views,
    segment_transform,
    send_shapes,
    shape_points,
    view_box,
)

figures = module_from_file(Path(__file__).with_name("cassie_figures.py"))
LEG_RGBA = {"left": Rgba(0.12, 0.47, 0.71, 1.0), "right": Rgba(1.0, 0.50, 0.05, 1.0), None: Rgba(0.3, 0.3, 0.3, 1.0)}
ROOT = "/robot"
AXIS_LENGTH = 0.22
BOX_CORNERS = np.array([[x, y, z] for x in figures.PELVIS_BOX[0] for y in figures.PELVIS_BOX[1]
                        for z in figures.PELVIS_BOX[2]])
BOX_CENTRE = np.array([0.5 * sum(b) for b in figures.PELVIS_BOX])


class CassieScene:
    """A system's model with its visual geometry, posed by shape and body orientation about the centre of mass."""

    def __init__(self, system):
        self.system = system
        self.robot = PosedRobot(system, DiagramBuilder())
        self.plant = self.robot.plant
        self.context = self.plant.CreateDefaultContext()
        self.body_frame = self.plant.GetBodyByName(system.frame_F0.body().name())
        self.sides = figures.leg_sides(system)

    def pose(self, r, R_WB=None) -> None:
        """Shape ``r``; the body frame turned by ``R_WB`` (the reconstruction equation's g), the centre of mass at
        the origin."""
        self.robot.pose(self.context, r, np.eye(3) if R_WB is None else np.asarray(R_WB), com=np.zeros(3))

    def geometry_poses(self):
        """[(X_WG, shape, side)] of the visual shapes in the current pose."""
        return [(X_WG, shape, self.sides.get(body.name())) for X_WG, shape, body in
                self.robot.geometry_poses(self.context)]

    def pelvis_pose(self) -> RigidTransform:
        return self.plant.EvalBodyPoseInWorld(self.context, self.body_frame)

    def extent_points(self) -> np.ndarray:
        """Points bounding everything drawn in the current pose (shapes padded by their radius, pelvis box, axes)."""
        points = [p for X_WG, shape, _ in self.geometry_poses() for p in shape_points(X_WG, shape)]
        X_WP = self.pelvis_pose()
        points += [X_WP @ c for c in BOX_CORNERS]
        centre = X_WP @ BOX_CENTRE
        points += [centre + AXIS_LENGTH * X_WP.rotation().matrix()[:, k] for k in (0, 2)]
        return np.array(points)


def send_scene(meshcat: Meshcat, scene: CassieScene, reference_half_length: float, first: bool) -> None:
    """Publish the current pose of ``scene`` to Meshcat (objects are created on the first call)."""
    send_shapes(meshcat, ROOT, [(X_WG, shape, LEG_RGBA[side]) for X_WG, shape, side in scene.geometry_poses()], first)
    X_WP = scene.pelvis_pose()
    lo, hi = np.array([b[0] for b in figures.PELVIS_BOX]), np.array([b[1] for b in figures.PELVIS_BOX])
    if first:
        meshcat.SetObject(f"{ROOT}/pelvis_box", Box(*(hi - lo)), Rgba(0.35, 0.35, 0.35, 0.3))
        for name, rgba in (("forward", Rgba(0.84, 0.15, 0.16, 1)), ("up", Rgba(0.17, 0.63, 0.17, 1))):
            meshcat.SetObject(f"{ROOT}/{name}", Cylinder(0.008, AXIS_LENGTH), rgba)
            meshcat.SetObject(f"{ROOT}/{name}_tip", Sphere(0.016), rgba)
        # The world horizontal through the centre of mass: one rod along x, one along y; and the centre of mass.
        for name, axis in (("horizontal_x", 0), ("horizontal_y", 1)):
            end = np.zeros(3)
            end[axis] = reference_half_length
            meshcat.SetObject(f"/reference/{name}", Cylinder(0.004, 2 * reference_half_length), Rgba(0.45, 0.45, 0.45, 1))
            meshcat.SetTransform(f"/reference/{name}", segment_transform(-end, end))
        meshcat.SetObject("/reference/com", Sphere(0.018), Rgba(0, 0, 0, 1))
    meshcat.SetTransform(f"{ROOT}/pelvis_box", X_WP @ RigidTransform(BOX_CENTRE))
    centre = X_WP @ BOX_CENTRE
    for name, k in (("forward", 0), ("up", 2)):
        tip = centre + AXIS_LENGTH * X_WP.rotation().matrix()[:, k]
        meshcat.SetTransform(f"{ROOT}/{name}", segment_transform(centre, tip))
        meshcat.SetTransform(f"{ROOT}/{name}_tip", RigidTransform(tip))


def render_poses(system, poses, out_dir, meshcat: Meshcat | None = None, settle: float = 1.0):
    """Screenshots of ``system`` at each (name, r, R_WB) of ``poses``, from the side and the front.

    Returns ({(name, view): png path}, boxes) with ``boxes`` as ``view_box`` gives for the union of all
    poses, so every screenshot of a view has the same camera and scale ``PIXELS_PER_METRE``.
    """
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    scene = CassieScene(system)
    points = []
    for _, r, R in poses:
        scene.pose(r, R)
        points.append(scene.extent_points())
    boxes = view_box(np.vstack(points))
    return render_with_boxes(scene, poses, boxes, out_dir, meshcat, settle), boxes


def render_with_boxes(scene, poses, boxes, out_dir, meshcat=None, settle: float = 1.0):
    """As :func:`render_poses` with given view boxes (shared between systems so their scales agree)."""
    half = 0.5 * max(max(w, h) for _, w, h in boxes.values()) + 1.0

    def draw(meshcat, pose, first):
        _, r, R = pose
        scene.pose(r, R)
        send_scene(meshcat, scene, half, first)

    return render_views(poses, boxes, draw, out_dir, scene.system.name, meshcat, settle)


def cassie_render_data(system, gait, steps: int = 64):
    """The quarter points of half a period (as the stick figure): [(name, r, R_WB)], pitch so far (deg) at
    each, the net pitch per period (deg) and the period at unit cost (the gait's metric length)."""
    phases, rot = trajectory(system, gait, steps=steps)
    k = system.direction_index
    idx = [col * steps // 8 for col in range(4)]
    poses = [(f"q{col}", gait(phases[i]), SO3.exp(rot[i])) for col, i in enumerate(idx)]
    so_far = [float(np.degrees(rot[i][k])) for i in idx]
    period = float(path_length(sample_gait(system, gait)))
    return poses, so_far, float(np.degrees(rot[-1][k])), period


def mirrored_line(system, r, pairs) -> str:
    """The mirrored pairs' angles at shape r (figures.mirrored_lines), read from the joint positions q(r)."""
    plant, q = system.plant, system.joint_positions(r)
    angles = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_positions() == 1:
            angles[joint.name()] = q[joint.position_start()]
    return figures.mirrored_lines(system, angles, pairs)


def plot_cassie_renders(systems, gaits, output_dir, work_dir, stem: str = "cassie_renders", label: str = "gaits"):
    """Each model rendered at the quarter points of half a period, side and front views, one scale throughout.

    Returns the figure's paths, or None (with a one-line message) when no headless Chromium is available.
    """
    import matplotlib.pyplot as plt

    if not chromium_available():
        print(f"skipping {stem}: it needs a chromium executable and the websocket-client package", flush=True)
        return None
    pairs = figures.mirrored_pairs(systems)
    data = [cassie_render_data(system, gait) for system, gait in zip(systems, gaits)]
    scenes = [CassieScene(system) for system in systems]
    points = []
    for scene, (poses, *_) in zip(scenes, data):
        for _, r, R in poses:
            scene.pose(r, R)
            points.append(scene.extent_points())
    boxes = view_box(np.vstack(points))
    images = [render_with_boxes(scene, poses, boxes, work_dir) for scene, (poses, *_) in zip(scenes, data)]

    widths = [boxes["side"][1], boxes["front"][1], 0.08] * 4
    height = boxes["side"][2]
    fig_w = 13.0
    panel_h = fig_w * height / sum(widths[:-1])
    fig = plt.figure(figsize=(fig_w, len(systems) * (panel_h + 1.1) + 0.7))
    grid = fig.add_gridspec(len(systems), 12, width_ratios=widths[:-1] + [1e-3], wspace=0.04, hspace=0.38)
    for m, (system, (poses, so_far, net, period)) in enumerate(zip(systems, data)):
        for col, (name, r, _) in enumerate(poses):
            for v, view in enumerate(("side", "front")):
                ax = fig.add_subplot(grid[m, 3 * col + v])
                centre, w, h = boxes[view]
                i, j = VIEW_AXES[view]
                ax.imshow(plt.imread(images[m][(name, view)]),
                          extent=(centre[i] - w / 2, centre[i] + w / 2, centre[j] - h / 2, centre[j] + h / 2))
                ax.set_xticks([])
                ax.set_yticks([])
                for spine in ax.spines.values():
                    spine.set_color("0.8")
                if v == 0:
                    ax.set_title(f"t = {figures.QUARTERS[col]}: pitch so far {so_far[col]:+.1f}°", fontsize=8.5,
                                 loc="left")
                    ax.set_xlabel(mirrored_line(system, r, pairs), fontsize=7, loc="left")
                    if col == 0:
                        ax.set_ylabel("side, from the right", fontsize=7)
                        ax.annotate(
                            f"{system.name}: net pitch {net:+.1f}° per period; period at unit force metric "
                            f"T = {period:.2f}, so {net / period:+.1f}° per unit of T",
                            xy=(0.0, 1.0), xycoords="axes fraction", xytext=(0, 20), textcoords="offset points",
                            fontsize=10, weight="bold", ha="left")
                else:
                    ax.set_xlabel("front", fontsize=7)
    fig.suptitle(f"Cassie in free fall rendered from its model, {label}: half a period; left leg blue, right "
                 "orange, pelvis box (translucent) with its forward (red) and up (green) axes;\ngrey rods: world "
                 "horizontal through the centre of mass (black, fixed); pitch so far is the rotation since t = 0; "
                 "orthographic, one scale in every view", fontsize=9.5)
    fig.subplots_adjust(left=0.03, right=0.99, bottom=0.06, top=1 - 1.0 / fig.get_figheight())
    paths = save_figure(fig, output_dir, stem)
    plt.close(fig)
    return paths
