"""What the explorer draws in Meshcat: the robot (visual and collision geometry) at a shape and pose,
the body frame's trail over the gait, the exact and cBVI end poses, and for n = 2 the CCF height
function with the gait on it.

The world layout: the robot's body frame starts at the origin; the text card sits below the robot's
region (planar systems, seen from above) or to its right (free fall, seen from the side); the CCF
surface to the right of the robot.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Rgba, Role, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from .posed_robot import PosedRobot, lift

TRAIL = "/explorer/trail"
TRIADS = "/explorer/triads"
CCF = "/explorer/ccf"
TRAIL_RGBA = Rgba(0.1, 0.3, 0.9, 1.0)
EXACT_RGBA = Rgba(0.1, 0.3, 0.9, 1.0)
CBVI_RGBA = Rgba(0.9, 0.45, 0.0, 1.0)


def ccf_values(system, shapes, k: int) -> np.ndarray:
    """Forward CCF D(-A)_12 at shapes (P, 2); NaN where the connection is undefined (singular constraints)."""
    from ..errors import UserError
    from ..geometry.constraint_curvature import curvature_from

    try:
        data = system.evaluate(shapes, check_limits=False)
        return curvature_from(system.group, data.A, data.dA)[:, k, 0, 1]
    except UserError:
        out = np.full(len(shapes), np.nan)
        for i, r in enumerate(shapes):
            try:
                data = system.evaluate(r[None], check_limits=False)
                out[i] = curvature_from(system.group, data.A, data.dA)[0, k, 0, 1]
            except UserError:
                pass
        return out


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


def _triad_segments(X: RigidTransform, length: float):
    start = np.repeat(X.translation()[:, None], 3, axis=1)
    end = start + length * X.rotation().matrix()
    return start, end


def draw_end_poses(meshcat, system, g_exact, g_cbvi, length: float, offset) -> None:
    """Triads at the exact and the cBVI end poses of one period (SO(3): beside the robot, at ``offset``)."""
    for name, g, rgba in (("exact", g_exact, EXACT_RGBA), ("cbvi", g_cbvi, CBVI_RGBA)):
        X = lift(system, g)
        if not system.planar:
            X = RigidTransform(X.rotation(), np.asarray(offset, float))
        start, end = _triad_segments(X, length)
        meshcat.SetLineSegments(f"{TRIADS}/{name}", start, end, 4.0 if name == "exact" else 2.5, rgba)
    if system.planar:  # the straight displacement from the start, to read the cBVI's error by eye
        for name, g, rgba in (("exact_chord", g_exact, EXACT_RGBA), ("cbvi_chord", g_cbvi, CBVI_RGBA)):
            meshcat.SetLine(f"{TRIADS}/{name}", np.array([[0, 0, 0.02], [g[0, 2], g[1, 2], 0.02]]).T, 2.0, rgba)


def ccf_mesh(values, lower, upper, inner=None, colormap="RdBu_r"):
    """Vertices (3, N), faces (3, F), colours (3, N) and the colour bound of a height field ``values`` (G, G)
    over a box; the colour range is set by the values inside ``inner`` (a (G, G) mask, e.g. the gait's box)."""
    from matplotlib import colormaps

    G = values.shape[0]
    u = np.linspace(lower[0], upper[0], G)
    v = np.linspace(lower[1], upper[1], G)
    U, V = np.meshgrid(u, v, indexing="ij")
    bad = ~np.isfinite(values)
    values = np.where(bad, 0.0, values)
    inside = values[inner & ~bad] if inner is not None and np.any(inner & ~bad) else values
    bound = float(np.percentile(np.abs(inside), 98)) or 1.0
    colours = colormaps[colormap](0.5 + 0.5 * np.clip(values / bound, -1, 1))[..., :3]
    colours[bad] = 0.6  # grey where the connection is undefined
    # Heights clipped to the colour range, so that a blow-up near a singular shape does not tower over the rest.
    vertices = np.stack([U.ravel(), V.ravel(), np.clip(values, -1.2 * bound, 1.2 * bound).ravel()])
    idx = np.arange(G * G).reshape(G, G)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, c]), np.stack([a, c, d])], axis=1)
    return vertices, np.asfortranarray(faces.astype(np.int32)), np.asfortranarray(colours.reshape(-1, 3).T), bound


class CcfSurface:
    """The forward CCF height function over a 2-D shape space, drawn beside the robot, with the gait on it."""

    def __init__(self, meshcat, system, gait, k: int, grid: int, X_WS: RigidTransform, size: float):
        from .plotting import shape_grid

        self.meshcat, self.system = meshcat, system
        X, Y, _ = shape_grid(system, gait, grid, margin=0.5)
        lo, hi = np.array([X.min(), Y.min()]), np.array([X.max(), Y.max()])
        self.lower, self.upper = lo, hi
        u, v = np.linspace(lo[0], hi[0], grid), np.linspace(lo[1], hi[1], grid)
        shapes = np.stack(np.meshgrid(u, v, indexing="ij"), axis=-1).reshape(-1, 2)
        values = ccf_values(system, shapes, k).reshape(grid, grid)
        r = gait(np.linspace(0, 2 * np.pi, 128, endpoint=False))
        inner = np.all((shapes >= r.min(axis=0)) & (shapes <= r.max(axis=0)), axis=1).reshape(grid, grid)
        vertices, faces, colours, self.bound = ccf_mesh(values, lo, hi, inner)
        # Shape space scaled into a square of side ``size``; heights so the largest is 0.3 size.
        self._scale = np.array([size / (hi[0] - lo[0]), size / (hi[1] - lo[1]), 0.3 * size / self.bound])
        self._X = X_WS
        verts = np.asfortranarray(self._to_world(vertices.T).T)
        meshcat.SetTriangleColorMesh(f"{CCF}/surface", verts, faces, colours, wireframe=False)
        frame = np.array([[lo[0], lo[1], 0], [hi[0], lo[1], 0], [hi[0], hi[1], 0], [lo[0], hi[1], 0], [lo[0], lo[1], 0]])
        meshcat.SetLine(f"{CCF}/frame", self._to_world(frame).T, 2.0, Rgba(0.2, 0.2, 0.2, 1))
        meshcat.SetObject(f"{CCF}/marker", Sphere(0.02 * size), Rgba(0.05, 0.05, 0.05, 1))

    def _to_world(self, points):
        local = (points - np.array([self.lower[0], self.lower[1], 0.0])) * self._scale
        return local @ self._X.rotation().matrix().T + self._X.translation()

    def height(self, r, k: int):
        return np.clip(np.nan_to_num(ccf_values(self.system, np.atleast_2d(r), k)), -1.2 * self.bound, 1.2 * self.bound)

    def draw_gait(self, gait, k: int) -> None:
        r = gait(np.linspace(0, 2 * np.pi, 121))
        z = self.height(r, k)
        self.meshcat.SetLine(f"{CCF}/gait", self._to_world(np.column_stack([r, z + 0.02 * self.bound])).T, 4.0,
                             Rgba(0.0, 0.0, 0.0, 1.0))

    def mark(self, r, k: int) -> None:
        z = float(self.height(r, k)[0])
        p = self._to_world(np.array([[r[0], r[1], z]]))[0]
        self.meshcat.SetTransform(f"{CCF}/marker", RigidTransform(p))

    def corners(self) -> np.ndarray:
        box = np.array([[self.lower[0], self.lower[1], 0], [self.upper[0], self.upper[1], 0],
                        [self.lower[0], self.upper[1], self.bound], [self.upper[0], self.lower[1], -self.bound]])
        return self._to_world(box)
