"""Renders of a free-falling legged robot from its own geometry: Meshcat scenes saved by headless Chromium.

The robot is posed at points of its gait with the body orientation the
reconstruction equation gives, turned about its centre of mass (fixed in free
fall, placed at the origin). Every visual shape of the model is sent to
Meshcat as its own object, coloured by leg, with a translucent pelvis box and
the pelvis's forward (red) and up (green) axes added, and a fixed world
horizontal through the centre of mass. An orthographic camera with one scale
for every view looks from the robot's right (side view, +x to the right) or
from ahead of it (front view, +y, its left, to the right), so panels compare
and nothing is clipped. ``plot_cassie_renders`` composes the screenshots into
one matplotlib figure.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Cylinder, Meshcat, Rgba, Role, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from ..files.output_paths import path_in
from .headless_browser import HeadlessBrowser, find_chromium
from .plotting import PELVIS_BOX, QUARTERS

LEG_RGBA = {"left": Rgba(0.12, 0.47, 0.71, 1.0), "right": Rgba(1.0, 0.50, 0.05, 1.0), None: Rgba(0.3, 0.3, 0.3, 1.0)}
PIXELS_PER_METRE = 500.0
ROOT = "/robot"
# Camera direction (from the target towards the camera) per view; up is +z.
VIEW_DIRECTIONS = {"side": np.array([0.0, -1.0, 0.0]), "front": np.array([1.0, 0.0, 0.0])}
VIEW_AXES = {"side": (0, 2), "front": (1, 2)}  # world axes along the screen's width and height


# The control panel and the frame-rate meter would cover part of the view.
HIDE_OVERLAYS = ("(() => { if (viewer.gui) viewer.gui.domElement.style.display = 'none'; "
                 "for (const e of document.body.querySelectorAll('div')) "
                 "{ if (e.style.position === 'fixed' && e.style.zIndex === '10000') e.style.display = 'none'; } "
                 "return true; })()")


def chromium_available() -> bool:
    """Whether renders can be taken here (a chromium executable and the websocket-client package)."""
    try:
        import websocket  # noqa: F401
    except ImportError:
        return False
    return find_chromium() is not None


class RobotScene:
    """A system's model with its visual geometry, posed by shape and body orientation about the centre of mass."""

    def __init__(self, system):
        self.system = system
        builder = DiagramBuilder()
        self.plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        system.add_model_to(self.plant)
        self.plant.Finalize()
        self.context = self.plant.CreateDefaultContext()
        base_index = sorted(self.plant.GetFloatingBaseBodies())[0]
        self.base = self.plant.get_body(base_index)
        self.body_frame = self.plant.GetBodyByName(system.frame_F0.body().name())
        inspector = scene_graph.model_inspector()
        self.shapes = []  # (body, X_BG, shape, side)
        for gid in inspector.GetAllGeometryIds(Role.kIllustration):
            body = self.plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
            name = body.name()
            side = "left" if "left" in name else "right" if "right" in name else None
            self.shapes.append((body, inspector.GetPoseInFrame(gid), inspector.GetShape(gid), side))

    def pose(self, r, R_WB=None) -> None:
        """Shape ``r``; the whole robot turned by ``R_WB`` about its centre of mass, which goes to the origin.

        With the plant's default base pose the body frame is the world frame, so ``R_WB`` is the body frame's
        orientation in the world (the reconstruction equation's g for SO(3) systems).
        """
        plant, ctx = self.plant, self.context
        R = RotationMatrix() if R_WB is None else RotationMatrix(np.asarray(R_WB))
        plant.SetPositions(ctx, self.system.joint_positions(r))
        X_W_base0 = plant.EvalBodyPoseInWorld(ctx, self.base)
        com = plant.CalcCenterOfMassPositionInWorld(ctx)
        X_turn = RigidTransform(R, -(R.matrix() @ com))
        plant.SetFreeBodyPose(ctx, self.base, X_turn @ X_W_base0)

    def geometry_poses(self):
        """[(X_WG, shape, side)] of the visual shapes in the current pose."""
        return [(self.plant.EvalBodyPoseInWorld(self.context, body) @ X_BG, shape, side)
                for body, X_BG, shape, side in self.shapes]

    def pelvis_pose(self) -> RigidTransform:
        return self.plant.EvalBodyPoseInWorld(self.context, self.body_frame)

    def extent_points(self) -> np.ndarray:
        """Points bounding everything drawn in the current pose (shapes padded by their radius, pelvis box, axes)."""
        points = []
        for X_WG, shape, _ in self.geometry_poses():
            if isinstance(shape, Sphere):
                pad = shape.radius()
                ends = [X_WG.translation()]
            elif isinstance(shape, Cylinder):
                pad = shape.radius()
                ends = [X_WG @ np.array([0, 0, s * 0.5 * shape.length()]) for s in (-1, 1)]
            else:  # any other shape: its frame's origin, padded generously
                pad, ends = 0.1, [X_WG.translation()]
            for e in ends:
                points += [e + pad * d for d in np.vstack([np.eye(3), -np.eye(3)])]
        X_WP = self.pelvis_pose()
        points += [X_WP @ c for c in _box_corners()]
        centre = X_WP @ _box_centre()
        points += [centre + AXIS_LENGTH * X_WP.rotation().matrix()[:, k] for k in (0, 2)]
        return np.array(points)


AXIS_LENGTH = 0.22


def _box_corners():
    return np.array([[x, y, z] for x in PELVIS_BOX[0] for y in PELVIS_BOX[1] for z in PELVIS_BOX[2]])


def _box_centre():
    return np.array([0.5 * sum(b) for b in PELVIS_BOX])


def _segment_transform(a, b) -> RigidTransform:
    """Pose of a cylinder (axis z, centred) from point a to point b."""
    d = np.asarray(b) - np.asarray(a)
    z = d / np.linalg.norm(d)
    helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return RigidTransform(RotationMatrix(np.column_stack([x, np.cross(z, x), z])), 0.5 * (np.asarray(a) + b))


def send_scene(meshcat: Meshcat, scene: RobotScene, reference_half_length: float, first: bool) -> None:
    """Publish the current pose of ``scene`` to Meshcat (objects are created on the first call)."""
    for k, (X_WG, shape, side) in enumerate(scene.geometry_poses()):
        path = f"{ROOT}/shape_{k}"
        if first:
            meshcat.SetObject(path, shape, LEG_RGBA[side])
        meshcat.SetTransform(path, X_WG)
    X_WP = scene.pelvis_pose()
    lo, hi = np.array([b[0] for b in PELVIS_BOX]), np.array([b[1] for b in PELVIS_BOX])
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
            meshcat.SetTransform(f"/reference/{name}", _segment_transform(-end, end))
        meshcat.SetObject("/reference/com", Sphere(0.018), Rgba(0, 0, 0, 1))
    meshcat.SetTransform(f"{ROOT}/pelvis_box", X_WP @ RigidTransform(_box_centre()))
    centre = X_WP @ _box_centre()
    for name, k in (("forward", 0), ("up", 2)):
        tip = centre + AXIS_LENGTH * X_WP.rotation().matrix()[:, k]
        meshcat.SetTransform(f"{ROOT}/{name}", _segment_transform(centre, tip))
        meshcat.SetTransform(f"{ROOT}/{name}_tip", RigidTransform(tip))


def view_box(points, margin: float = 0.05):
    """Per view, (centre (3,), width, height) in metres of the screen rectangle holding ``points`` (N, 3)."""
    lo, hi = points.min(axis=0) - margin, points.max(axis=0) + margin
    boxes = {}
    for view, (i, j) in VIEW_AXES.items():
        centre = np.zeros(3)
        centre[[i, j]] = 0.5 * (lo[[i, j]] + hi[[i, j]])
        boxes[view] = (centre, hi[i] - lo[i], hi[j] - lo[j])
    return boxes


def set_view(meshcat: Meshcat, view: str, centre, width: float, height: float, distance: float = 4.0) -> None:
    """Orthographic camera looking at ``centre`` from the view's direction, the screen ``width`` x ``height`` metres."""
    camera = Meshcat.OrthographicCamera()
    camera.left, camera.right = -0.5 * width, 0.5 * width
    camera.top, camera.bottom = 0.5 * height, -0.5 * height
    camera.near, camera.far, camera.zoom = 0.01, 2 * distance + 10.0, 1.0
    meshcat.SetCamera(camera)
    meshcat.SetCameraPose(np.asarray(centre) + distance * VIEW_DIRECTIONS[view], np.asarray(centre))


def prepare_page(meshcat: Meshcat) -> None:
    """A white background and no default grid or axes."""
    meshcat.SetProperty("/Background", "visible", False)
    meshcat.SetProperty("/Grid", "visible", False)
    meshcat.SetProperty("/Axes", "visible", False)


def render_poses(system, poses, out_dir, meshcat: Meshcat | None = None, settle: float = 1.0):
    """Screenshots of ``system`` at each (name, r, R_WB) of ``poses``, from the side and the front.

    Returns ({(name, view): png path}, boxes) with ``boxes`` as :func:`view_box` gives for the union of all
    poses, so every screenshot of a view has the same camera and scale ``PIXELS_PER_METRE``.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    scene = RobotScene(system)
    points = []
    for _, r, R in poses:
        scene.pose(r, R)
        points.append(scene.extent_points())
    boxes = view_box(np.vstack(points))
    return render_with_boxes(scene, poses, boxes, out_dir, meshcat, settle), boxes


def render_with_boxes(scene, poses, boxes, out_dir, meshcat=None, settle: float = 1.0):
    """As :func:`render_poses` with given view boxes (shared between systems so their scales agree)."""
    from .animation import shared_meshcat

    meshcat = meshcat or shared_meshcat()
    meshcat.Delete()
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    half = 0.5 * max(max(w, h) for _, w, h in boxes.values()) + 1.0
    written = {}
    size = {view: (int(round(w * PIXELS_PER_METRE)), int(round(h * PIXELS_PER_METRE))) for view, (_, w, h) in
            boxes.items()}
    for view in boxes:
        centre, w, h = boxes[view]
        with HeadlessBrowser(*size[view]) as browser:
            browser.open(meshcat.web_url(), settle=2.0)
            browser.evaluate(HIDE_OVERLAYS)
            prepare_page(meshcat)
            for k, (name, r, R) in enumerate(poses):
                scene.pose(r, R)
                send_scene(meshcat, scene, half, first=(k == 0))
                set_view(meshcat, view, centre, w, h)
                meshcat.Flush()
                time.sleep(settle)
                written[(name, view)] = browser.screenshot(path_in(out_dir, f"{scene.system.name}_{name}_{view}", ".png"))
    meshcat.Delete()
    return written


def cassie_render_data(system, gait, steps: int = 64):
    """The quarter points of half a period (as the stick figure): [(name, r, R_WB)], pitch so far (deg) at
    each, the net pitch per period (deg) and the period at unit cost (the gait's metric length)."""
    from ..analysis.displacement_reports import trajectory
    from ..geometry.displacement import path_length, sample_gait
    from ..geometry.lie_groups import SO3

    phases, rot = trajectory(system, gait, steps=steps)
    k = system.direction_index
    idx = [col * steps // 8 for col in range(4)]
    poses = [(f"q{col}", gait(phases[i]), SO3.exp(rot[i])) for col, i in enumerate(idx)]
    so_far = [float(np.degrees(rot[i][k])) for i in idx]
    period = float(path_length(sample_gait(system, gait)))
    return poses, so_far, float(np.degrees(rot[-1][k])), period


def plot_cassie_renders(systems, gaits, output_dir, work_dir, stem: str = "cassie_renders", label: str = "gaits"):
    """Each model rendered at the quarter points of half a period, side and front views, one scale throughout.

    Returns the figure's paths, or None (with a one-line message) when no headless Chromium is available.
    """
    import matplotlib.pyplot as plt

    from ..files.results_io import save_figure

    if not chromium_available():
        print(f"skipping {stem}: it needs a chromium executable and the websocket-client package", flush=True)
        return None
    data = [cassie_render_data(system, gait) for system, gait in zip(systems, gaits)]
    scenes = [RobotScene(system) for system in systems]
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
                    ax.set_title(f"t = {QUARTERS[col]}: pitch so far {so_far[col]:+.1f}°", fontsize=8.5, loc="left")
                    ax.set_xlabel(_hip_line(system, r), fontsize=7, loc="left")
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


def _hip_line(system, r) -> str:
    """Hip abduction and rotation of both legs at shape r ("fixed" when not a shape variable)."""
    q = dict(zip(_joint_names(system), system.joint_positions(r)))
    lines = []
    for kind in ("abduction", "rotation"):
        left, right = q.get(f"hip_{kind}_left"), q.get(f"hip_{kind}_right")
        if left is None:
            continue
        fixed = "" if f"hip_{kind}_left" in system.shape_names else " (fixed)"
        lines.append(f"hip {kind} L {np.degrees(left):+.0f}°, R {np.degrees(right):+.0f}°{fixed}")
    return "\n".join(lines)


def _joint_names(system):
    """Name of each position of the system's plant (one-degree-of-freedom joints by name, others by index)."""
    plant = system.plant
    names = [f"q{i}" for i in range(plant.num_positions())]
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_positions() == 1:
            names[joint.position_start()] = joint.name()
    return names
