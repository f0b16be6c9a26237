"""Meshcat recordings of a robot running a gait, saved as self-contained HTML.

The body frame moves as the reconstruction equation says (g(t) from the
fast Lie-group integrator over a few cycles); SO(3) systems keep their
centre of mass fixed (free fall with zero momentum). Each frame sets the
plant's positions and publishes; ``Meshcat.StaticHtml()`` then gives one
HTML file that plays offline. The camera opens framing the robot over the
whole recording: from above for planar systems; for free fall from the side
(looking along the pitch axis) at the centre of mass, the view just holding
the robot's reach from it (the farthest point of its shapes over the
recording), so the robot fills the view whichever way it has turned.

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


def record_gait_html(system, gait, out_path, cycles: int = 3, frames_per_cycle: int = 60, period: float = 2.0) -> str:
    """Write an HTML animation of ``cycles`` periods of the gait; returns the path."""
    meshcat = shared_meshcat()
    meshcat.Delete()
    builder = DiagramBuilder()
    robot = PosedRobot(system, builder)
    plant = robot.plant
    visualizer = MeshcatVisualizer.AddToBuilder(builder, robot.scene_graph, meshcat)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    pctx = plant.GetMyMutableContextFromRoot(context)
    # Body-frame path over the cycles at the Magnus step boundaries.
    steps = frames_per_cycle
    samples = sample_gait(system, gait, steps)
    _, path = integrate_samples(system.group, samples, return_path=True)
    visualizer.StartRecording(False)
    G_cycle = path[-1]
    G_start = np.eye(3)
    com0 = None
    seen = []  # body origins over the recording, for the camera
    for c in range(cycles):
        for k in range(steps):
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
            context.SetTime((c * steps + k) * period / steps)
            diagram.ForcedPublish(context)
        G_start = G_start @ G_cycle
    visualizer.StopRecording()
    visualizer.PublishRecording()
    if system.planar:
        camera, target = camera_framing(np.array(seen), True)
    else:
        camera, target = reach_framing(np.array(seen), com0)
    meshcat.SetCameraPose(camera, target)
    html = meshcat.StaticHtml()
    write_text_atomic(out_path, html)
    return str(out_path)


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

