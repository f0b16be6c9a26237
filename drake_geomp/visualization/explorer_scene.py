"""What the explorer draws in Meshcat: the robot (visual and collision geometry) at a shape and pose,
and the body frame's trail over the gait; the camera framed on the robot's region over the cycle.

The robot's body frame starts at the origin; planar systems are seen from above, free fall from the
-y side (``animation.camera_framing``). Every number is on the page beside the view, in HTML.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Rgba, Role
from pydrake.systems.framework import DiagramBuilder

from .posed_robot import PosedRobot, lift

TRAIL = "/explorer/trail"
TRAIL_RGBA = Rgba(0.1, 0.3, 0.9, 1.0)


class RobotScene:
    """The system's model posed in a plant of its own, drawn by two MeshcatVisualizers (visual, collision)."""

    def __init__(self, system, meshcat):
        self.system, self.meshcat = system, meshcat
        builder = DiagramBuilder()
        self.robot = PosedRobot(system, builder)
        self.plant = self.robot.plant
        MeshcatVisualizer.AddToBuilder(builder, self.robot.scene_graph, meshcat,
                                       MeshcatVisualizerParams(role=Role.kIllustration, prefix="visual"))
        MeshcatVisualizer.AddToBuilder(builder, self.robot.scene_graph, meshcat,
                                       MeshcatVisualizerParams(role=Role.kProximity, prefix="collision",
                                                               default_color=Rgba(0.4, 0.8, 0.4, 0.35)))
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = self.plant.GetMyMutableContextFromRoot(self.context)
        self.size = 1.0  # the robot's region over the cycle [m] (``frame_camera``)

    def pose(self, r, g, publish: bool = True) -> np.ndarray:
        """Pose the robot at shape r with its body frame at g (free fall: the centre of mass at the origin);
        returns the body origins in the world (B, 3)."""
        self.robot.pose(self.plant_context, r, g, com=np.zeros(3))
        if publish:
            self.diagram.ForcedPublish(self.context)
        return self.robot.body_origins(self.plant_context)

    def extent(self, shapes, poses) -> tuple:
        """(lo, hi) corners of the box holding the robot's bodies at the given shapes and body poses."""
        points = np.concatenate([self.pose(r, g, publish=False) for r, g in zip(shapes, poses)])
        points = np.concatenate([points, np.array([lift(self.system, g).translation() for g in poses])])
        return points.min(axis=0), points.max(axis=0)


def draw_trail(meshcat, system, path, scale: float) -> None:
    """The body frame's trail over one cycle: its origin (planar) or the tips of its x and z axes (SO(3))."""
    if system.planar:
        points = np.array([[g[0, 2], g[1, 2], 0.01] for g in path]).T
        meshcat.SetLine(f"{TRAIL}/origin", points, 3.0, TRAIL_RGBA)
        meshcat.Delete(f"{TRAIL}/tip_z")
        return
    for axis, name in ((0, "origin"), (2, "tip_z")):
        tips = np.array([scale * g[:, axis] for g in path]).T
        meshcat.SetLine(f"{TRAIL}/{name}", tips, 3.0, TRAIL_RGBA if axis == 0 else Rgba(0.2, 0.6, 0.2, 1.0))




def frame_camera(meshcat, robot: RobotScene, system, gait, path, views: int = 24) -> float:
    """Aim Meshcat's camera at the robot's region over the cycle (body poses ``path`` (S + 1, 3, 3)); returns
    the region's size [m]."""
    from .animation import camera_framing

    t = np.linspace(0, 2 * np.pi, views, endpoint=False)
    steps = len(path) - 1
    poses = [path[int(round(x / (2 * np.pi) * steps))] for x in t]
    lo, hi = robot.extent(gait(t), poses)
    robot.size = float(max(np.max(hi - lo), 0.2))
    camera, target = camera_framing(np.array([lo, hi]), system.planar, aspect=1.2, fill=0.85)
    meshcat.SetProperty("/Axes", "visible", False)
    if not system.planar:  # free fall has no ground
        meshcat.SetProperty("/Grid", "visible", False)
    meshcat.SetCameraPose(camera, target)
    return robot.size
