"""Meshcat recordings of a robot running a gait, saved as self-contained HTML.

The body frame moves as the reconstruction equation says (g(t) from the
fast Lie-group integrator over a few cycles); SO(3) systems keep their
centre of mass fixed (free fall with zero momentum). Each frame sets the
plant's positions and publishes; ``Meshcat.StaticHtml()`` then gives one
HTML file that plays offline, in a loop, with the robot's collision shapes
(translucent) over its visual geometry, the body frame's axes and trail,
and a caption with the title and the running time (``recording_page``).
The camera opens framing the robot over the whole recording: from above
for planar systems; for free fall at the centre of mass from the side
(looking along the pitch axis, turned a little towards the front and
raised, so that both sides show), the view just holding the robot's reach
from it (the farthest point of its shapes over the recording), so the
robot fills the view whichever way it has turned; free fall shows no
ground grid.

``MeshcatRecording`` is what the simulations of ``simulation/`` are given
to record a run (they know no Meshcat): it attaches visualizers to their
diagram and writes the HTML when they finish.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Rgba, Role, Sphere
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import DiagramBuilder

from ..files.atomic_files import write_text_atomic
from ..geometry.displacement import integrate_samples, sample_gait
from .plotting import chain_outline
from .posed_robot import PosedRobot
from .recording_page import BODY_FRAME_PATH, add_body_frame, add_trail, loop_forever, with_caption

COLLISION_PATH = "/collision"
# Collision shapes by the side of the body frame's x-z plane they sit on at the nominal shape: +y, -y, on it.
SIDE_RGBA = {1: Rgba(0.12, 0.47, 0.71, 0.45), -1: Rgba(1.0, 0.5, 0.05, 0.45), 0: Rgba(0.45, 0.45, 0.5, 0.4)}
# Share of the view's height the robot's reach fills, below the caption at the top.
CAPTIONED_FILL = 0.8
# A shape's centre this close [m] to the body frame's x-z plane is on it.
ON_PLANE = 1e-3

_MESHCAT = None


def shared_meshcat() -> Meshcat:
    """One Meshcat server per process (each opens a port on localhost)."""
    global _MESHCAT
    if _MESHCAT is None:
        _MESHCAT = Meshcat()
    return _MESHCAT


class MeshcatRecording:
    """A simulation's run recorded in Meshcat and written to ``path`` as one HTML file.

    ``collision``: also draw the collision shapes (translucent red);
    ``frame_camera``: aim the camera at the bodies' final positions.
    """

    def __init__(self, path, collision: bool = False, frame_camera: bool = False):
        self.path, self.collision, self.frame_camera = path, collision, frame_camera
        self._visualizers = []
        self._meshcat = None

    def attach(self, builder, scene_graph) -> None:
        """Visualizers on the diagram (before it is built), recording from the start."""
        meshcat = self._meshcat = shared_meshcat()
        meshcat.Delete()
        self._visualizers = [MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)]
        if self.collision:
            params = MeshcatVisualizerParams()
            params.role, params.prefix = Role.kProximity, "collision"
            params.default_color = Rgba(0.85, 0.25, 0.2, 0.35)
            self._visualizers.append(MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params))
        for visualizer in self._visualizers:
            visualizer.StartRecording(False)

    def finish(self, plant, plant_context) -> None:
        """Stop recording and write the HTML (atomically)."""
        for visualizer in self._visualizers:
            visualizer.StopRecording()
            visualizer.PublishRecording()
        if self.frame_camera:
            points = np.array([plant.EvalBodyPoseInWorld(plant_context, plant.get_body(BodyIndex(i))).translation()
                               for i in range(1, plant.num_bodies())])
            camera, target = camera_framing(points, planar=False)
            self._meshcat.SetCameraPose(camera, target)
        write_text_atomic(self.path, self._meshcat.StaticHtml())


def record_gait_html(system, gait, out_path, cycles: int = 3, frames_per_cycle: int = 60, period: float = 2.0,
                     title: str | None = None) -> str:
    """Write an HTML animation of ``cycles`` periods of the gait, played in a loop; returns the path.

    Beside the robot's visual geometry it draws its collision shapes (translucent), the body frame's axes
    moving with it and its trail over the recording, and over the scene ``title`` (default: the system's
    name) with the time, the cycle and the gait's phase.
    """
    meshcat = shared_meshcat()
    meshcat.Delete()
    builder = DiagramBuilder()
    robot = PosedRobot(system, builder)
    plant = robot.plant
    visualizer = MeshcatVisualizer.AddToBuilder(builder, robot.scene_graph, meshcat)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    pctx = plant.GetMyMutableContextFromRoot(context)
    collision = robot.shapes(Role.kProximity)
    colours = side_colours(robot, pctx)
    for i, (shape, rgba) in enumerate(zip([s for _, _, s in collision], colours)):
        meshcat.SetObject(f"{COLLISION_PATH}/{i}", shape, rgba)
    # Body-frame path over the cycles at the Magnus step boundaries.
    steps = frames_per_cycle
    samples = sample_gait(system, gait, steps)
    _, path = integrate_samples(system.group, samples, return_path=True)
    visualizer.StartRecording(False)
    animation = visualizer.get_mutable_recording()
    G_cycle = path[-1]
    G_start = np.eye(3)
    com0 = None
    seen = []  # body origins over the recording, for the camera
    trail = []  # the body frame's origin
    for c in range(cycles):
        for k in range(steps + (1 if c == cycles - 1 else 0)):  # the last cycle ends where it ends
            phase = 2 * np.pi * k / steps
            r = gait(phase)
            g = G_start @ path[k]
            # Free fall: the centre of mass stays where the first frame put it.
            robot.pose(pctx, r, g, com=com0)
            if not system.planar and com0 is None:
                com0 = plant.CalcCenterOfMassPositionInWorld(pctx)
            if system.planar:  # the links' ends
                seen += [np.append(end, 0.0) for seg in chain_outline(system, r, g) for end in seg]
            else:
                seen += [p for X_WG, shape, _ in robot.geometry_poses(pctx) for p in shape_points(X_WG, shape)]
            time = (c * steps + k) * period / steps
            context.SetTime(time)
            diagram.ForcedPublish(context)
            frame = animation.frame(time)
            X_WF = robot.body_frame_pose(pctx, r)
            trail.append(X_WF.translation())
            animation.SetTransform(frame, BODY_FRAME_PATH, X_WF)
            for i, (X_WG, _, _) in enumerate(robot.geometry_poses(pctx, Role.kProximity)):
                animation.SetTransform(frame, f"{COLLISION_PATH}/{i}", X_WG)
        G_start = G_start @ G_cycle
    visualizer.StopRecording()
    loop_forever(animation)
    visualizer.PublishRecording()
    reach = np.ptp(np.array(seen), axis=0).max()
    add_body_frame(meshcat, 0.15 * reach)
    add_trail(meshcat, trail)
    if system.planar:
        camera, target = camera_framing(np.array(seen), True, fill=CAPTIONED_FILL)
    else:
        # Free fall: no ground to show; seen a little from the front and above, so both sides of the body show.
        meshcat.SetProperty("/Grid", "visible", False)
        meshcat.SetProperty("/Axes", "visible", False)
        camera, target = reach_framing(np.array(seen), com0, fill=CAPTIONED_FILL)
        camera = target + oblique(camera - target)
    meshcat.SetCameraPose(camera, target)
    subtitle = (f"{cycles} cycles in a loop; body frame: axes (x red, y green, z blue) and trail (purple)"
                + ("; collision shapes translucent" if collision else "")
                + (", blue on the body frame's +y side, orange on its -y side"
                   if {id(SIDE_RGBA[1]), id(SIDE_RGBA[-1])} <= {id(c) for c in colours} else ""))
    page = with_caption(meshcat.StaticHtml(), title or system.name, subtitle, period, cycles)
    write_text_atomic(out_path, page)
    return str(out_path)


def side_colours(robot, plant_context) -> list:
    """Per collision shape of ``robot``, its SIDE_RGBA: the side of the body frame's x-z plane its centre is on
    at the nominal shape (a biped's legs apart, a planar chain all on the plane). Poses ``plant_context``."""
    r0 = np.zeros(robot.system.n)
    robot.pose(plant_context, r0, np.eye(3))
    X_FW = robot.body_frame_pose(plant_context, r0).inverse()
    ys = [(X_FW @ X_WG).translation()[1] for X_WG, _, _ in robot.geometry_poses(plant_context, Role.kProximity)]
    return [SIDE_RGBA[0 if abs(y) < ON_PLANE else int(np.sign(y))] for y in ys]


def oblique(offset, azimuth_deg: float = 25.0, elevation_deg: float = 15.0) -> np.ndarray:
    """A camera offset from its target turned about the world z axis, then raised, keeping its length."""
    offset = np.asarray(offset, float)
    a, e = np.radians(azimuth_deg), np.radians(elevation_deg)
    Rz = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
    turned = Rz @ offset
    horizontal = np.hypot(turned[0], turned[1])
    return np.array([turned[0] * np.cos(e), turned[1] * np.cos(e), turned[2] + horizontal * np.sin(e)])


def camera_framing(points, planar: bool, fov_deg: float = 75.0, aspect: float = 4.0 / 3.0, fill: float = 0.9):
    """(camera, target) in the world so that ``points`` (N, 3), padded by a margin, fill ``fill`` of the view.

    Planar systems are seen from above (tilted a little towards -y, so that +y is up on screen and +x to
    the right); others from the -y side, +x to the right and +z up. ``fov_deg`` is Meshcat's default
    vertical field of view and ``aspect`` the window's width over height.
    """
    lo, hi = points.min(axis=0), points.max(axis=0)
    margin = 0.05 * max(np.ptp(points, axis=0).max(), 1e-3)
    lo, hi = lo - margin, hi + margin
    target = 0.5 * (lo + hi)
    across, up = (0, 1) if planar else (0, 2)  # world axes along the screen's width and height
    half_height = max(0.5 * (hi[up] - lo[up]), 0.5 * (hi[across] - lo[across]) / aspect) / fill
    distance = half_height / np.tan(np.radians(0.5 * fov_deg))
    if planar:
        tilt = np.radians(5.0)  # off the vertical, so that the camera's up direction is defined
        camera = target + (distance + 0.5 * np.ptp(points[:, 2])) * np.array([0.0, -np.sin(tilt), np.cos(tilt)])
    else:
        camera = target + np.array([0.0, -(distance + 0.5 * (hi[1] - lo[1])), 0.0])
    return camera, target


def shape_points(X_WG, shape) -> list:
    """Points bounding a sphere or cylinder posed at X_WG (its centre or axis ends, padded by the radius along
    the world axes); another shape gives its origin only."""
    if isinstance(shape, Sphere):
        pad, ends = shape.radius(), [X_WG.translation()]
    elif isinstance(shape, Cylinder):
        pad, ends = shape.radius(), [X_WG @ np.array([0.0, 0.0, s * 0.5 * shape.length()]) for s in (-1, 1)]
    else:
        return [X_WG.translation()]
    return [e + pad * d for e in ends for d in np.vstack([np.eye(3), -np.eye(3)])]


def reach_framing(points, centre, fov_deg: float = 75.0, fill: float = 0.95):
    """(camera, target) from the -y side looking at ``centre`` so that a disc holding every point of ``points``
    (N, 3) in the x-z plane about ``centre`` fills ``fill`` of the view's height.

    A robot turning about its pitch axis sweeps that disc; a box around all its poses would be no smaller, but
    centred elsewhere, and would leave the robot smaller in the view.
    """
    centre = np.asarray(centre, float)
    offsets = points - centre
    reach = np.hypot(offsets[:, 0], offsets[:, 2])  # the same for every pitch of the robot
    toward = -offsets[:, 1]  # how much nearer the camera than the centre; nearer points look larger
    distance = max(float(np.max(reach / (fill * np.tan(np.radians(0.5 * fov_deg))) + toward)), 1e-3)
    return centre + np.array([0.0, -distance, 0.0]), centre

