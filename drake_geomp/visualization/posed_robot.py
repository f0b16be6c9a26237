"""A robot posed from its shape r and body-frame pose g, in a plant of its own (animations, the explorer, renders).

``PosedRobot`` adds the system's model (and its body frame F0) to a new
plant and scene graph in a diagram being built; ``pose`` then sets a plant
Context the caller owns, as in Drake: the joints at ``q(r)`` and the floating
base where the body frame F = F0 Rz(phi(r)) lands on ``g`` (SE(2) in the
x-y plane, SO(3) a rotation about the origin). A free-falling robot can be
moved so that its centre of mass sits at a given point. The system's own
plant and Context are never written.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Role
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph


def lift(system, g) -> RigidTransform:
    """A 3x3 group element as a 3-D pose: SE(2) in the x-y plane, SO(3) a rotation."""
    if system.planar:
        R = np.eye(3)
        R[:2, :2] = g[:2, :2]
        return RigidTransform(RotationMatrix(R), [g[0, 2], g[1, 2], 0.0])
    return RigidTransform(RotationMatrix(g), np.zeros(3))


class PosedRobot:
    """The system's model in a new plant and scene graph of ``builder`` (a DiagramBuilder), posed by (r, g)."""

    def __init__(self, system, builder):
        self.system = system
        self.plant, self.scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        system.add_model_to(self.plant)
        self.frame_F0 = system.add_body_frame_to(self.plant)
        self.plant.Finalize()
        base = system.plant.get_body(sorted(system.plant.GetFloatingBaseBodies())[0])
        self.base = self.plant.GetBodyByName(base.name())
        self.bodies = [self.plant.get_body(i) for i in self.plant.GetBodyIndices(self.base.model_instance())]

    def pose(self, plant_context, r, g, com=None) -> None:
        """Shape r with the body frame at g; a free-falling robot then moved to put its centre of mass at ``com``
        (a point in the world; None: where g puts it). Planar systems ignore ``com``."""
        plant, system = self.plant, self.system
        plant.SetPositions(plant_context, system.joint_positions(r))
        X_F0_base = plant.CalcRelativeTransform(plant_context, self.frame_F0, self.base.body_frame())
        X_F_F0 = RigidTransform(RotationMatrix.MakeZRotation(-system.body_frame_angle(r)))
        X_W_base = lift(system, g) @ X_F_F0 @ X_F0_base
        plant.SetFreeBodyPose(plant_context, self.base, X_W_base)
        if com is not None and not system.planar:
            now = plant.CalcCenterOfMassPositionInWorld(plant_context)
            plant.SetFreeBodyPose(plant_context, self.base,
                                  RigidTransform(X_W_base.rotation(), X_W_base.translation() + com - now))

    def body_frame_pose(self, plant_context, r) -> RigidTransform:
        """X_WF: the system's body frame F = F0 Rz(phi(r)) in the world, in the pose of ``plant_context`` at shape r."""
        X_W_F0 = self.plant.CalcRelativeTransform(plant_context, self.plant.world_frame(), self.frame_F0)
        return X_W_F0 @ RigidTransform(RotationMatrix.MakeZRotation(self.system.body_frame_angle(r)))

    def body_origins(self, plant_context) -> np.ndarray:
        """The origins of the model's bodies in the world (B, 3)."""
        return np.array([self.plant.EvalBodyPoseInWorld(plant_context, b).translation() for b in self.bodies])

    def shapes(self, role=Role.kIllustration) -> list:
        """[(body, X_BG, shape)] of the model's geometries of ``role``."""
        inspector = self.scene_graph.model_inspector()
        return [(self.plant.GetBodyFromFrameId(inspector.GetFrameId(gid)), inspector.GetPoseInFrame(gid),
                 inspector.GetShape(gid)) for gid in inspector.GetAllGeometryIds(role)]

    def geometry_poses(self, plant_context, role=Role.kIllustration) -> list:
        """[(X_WG, shape, body)] of the model's geometries of ``role`` in the pose of ``plant_context``."""
        return [(self.plant.EvalBodyPoseInWorld(plant_context, body) @ X_BG, shape, body)
                for body, X_BG, shape in self.shapes(role)]
