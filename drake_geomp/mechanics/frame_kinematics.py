"""Kinematics of the constraint frames in the body frame: their poses and Jacobians at shape points.

For each constraint frame C_i and shape point r this gives the pose X_F0C
(from Drake's ``CalcRelativeTransform``) and the body Jacobian of C_i
relative to F0 in the velocities of the joints the shape drives (Drake's
``CalcJacobianSpatialVelocity`` measured relative to F0), by one of two
strategies that agree to rounding:

- ``frame_by_frame``: one Drake Jacobian query per frame and shape point;
- ``by_twists``: the joints' twists in F0 about its origin are the same for
  every body beyond a joint, so one Jacobian per *representative* body
  (the ends of the chain's paths) gives every frame's columns, and the body
  poses come from one evaluation of the plant's pose port:
  ``J_C = Ad(X_F0C^-1) (T restricted to C's path)``. It needs every frame
  to follow its own carrier's material points (not a wheel on an axle).

``frame_jacobians`` then adds the virtual rotation of F about F0 and
returns what the connection is made of: Jq_ext, J_g = Ad(X_FC^-1) and
J_r = Jq_ext S_ext. The path masks say which joints lie before which on
each frame's path (``dJ_m/dq_k = [J_m, J_k]`` when joint k lies after m).

Every query takes the Context to pose; the caller owns it.
"""

from __future__ import annotations

from typing import NamedTuple, Optional

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from .spatial_algebra import Ad6_inverse
from .system_model import SystemModel, parent_map


class FrameJacobians(NamedTuple):
    """Of every constraint frame at P shape points (N frames, m driven joints).

    ``Jq_ext`` (P, N, 6, m+1): the frame's body Jacobian in the driven
    joints' velocities plus the virtual rotation of F about F0; ``Jg6``
    (P, N, 6, 6) = Ad(X_FC^-1), per unit body velocity of F; ``Jr6``
    (P, N, 6, n) = Jq_ext S_ext, per unit shape velocity.
    """

    Jq_ext: np.ndarray
    Jg6: np.ndarray
    Jr6: np.ndarray


class Representatives(NamedTuple):
    """Bodies whose Jacobians about F0's origin hold every frame's joint twists (``by_twists``)."""

    bodies: list  # RigidBody, one per distinct path end
    rep_of: np.ndarray  # (N,): the representative of each frame
    paths: np.ndarray  # (N, m): 1 for the joints on each frame's path


def path_joints(parent, from_body, to_body):
    """Joints on the tree path from ``from_body`` to ``to_body``, in order (``parent`` as system_model.parent_map)."""
    def chain(b):
        out = [b]
        while b in parent:
            b = parent[b][1]
            out.append(b)
        return out
    up, down = chain(from_body), chain(to_body)
    common = next(b for b in up if b in set(down))
    joints_up = [parent[b][0] for b in up[: up.index(common)]]
    joints_down = [parent[b][0] for b in down[: down.index(common)]][::-1]
    return joints_up + joints_down


class FrameKinematics:
    """The constraint frames' paths through the plant and their poses and Jacobians at shape points.

    ``masks`` (N, m+1, m+1): 1 where joint k lies after joint m on frame i's
    path from F0 (the virtual body-frame rotation, index m, first);
    ``moves_frame`` (N, m+1): the dofs that move the constraint frame itself
    (not only its material point: a wheel's spin moves the contact point, not
    the contact frame); ``representatives``: a Representatives, or None when
    a frame follows a material point of another body (then ``frame_by_frame``).
    """

    def __init__(self, model: SystemModel):
        self.model = model
        frames = model.constraint_frames
        parent = parent_map(model.plant)
        f0_body = int(model.frame_F0.body().index())
        m = len(model.active_joints)
        masks, moves_frame = [], []
        for fc, moving, carrier, frame in frames:
            path = path_joints(parent, f0_body, int(carrier.index()))
            order = np.full(m + 1, -1)
            order[m] = 0  # the virtual body-frame rotation comes first
            for pos, joint in enumerate(path):
                if joint in model.active_joints:
                    order[model.active_joints.index(joint)] = pos + 1
            masks.append((order[:, None] >= 0) & (order[None, :] > order[:, None]))
            moves_frame.append(order >= 0)
        self.masks = np.array(masks, float)  # (N, m+1, m+1)
        self.moves_frame = np.array(moves_frame, float)  # (N, m+1)
        self.moving_is_carrier = [moving.index() == carrier.index() for _, moving, carrier, _ in frames]
        self.representatives = self._path_representatives()

    def _path_representatives(self) -> Optional[Representatives]:
        """The representative bodies (a chain: its two ends), or None when a frame rides on another body."""
        if not all(self.moving_is_carrier):
            return None
        paths = self.masks[:, -1, :-1] > 0  # (N, m): the joints on each frame's path
        order = np.argsort(-paths.sum(axis=1), kind="stable")
        reps, rep_of = [], np.empty(len(paths), int)
        for i in order:
            for j, rep in enumerate(reps):
                if not (paths[i] & ~paths[rep]).any():
                    rep_of[i] = j
                    break
            else:
                rep_of[i] = len(reps)
                reps.append(i)
        frames = self.model.constraint_frames
        return Representatives([frames[i].carrier for i in reps], rep_of, paths.astype(float))

    def poses_and_jacobians(self, context, shapes):
        """Relative poses X_F0C (P, N, 4, 4) and joint body Jacobians (P, N, 6, m) at shapes (P, n)."""
        if self.representatives is not None:
            return self.by_twists(context, shapes)
        return self.frame_by_frame(context, shapes)

    def by_twists(self, context, shapes):
        """As ``poses_and_jacobians``: the body poses in one port evaluation, the twists from the representatives."""
        model = self.model
        plant, F0, frames = model.plant, model.frame_F0, model.constraint_frames
        bodies, rep_of, paths = self.representatives
        P, N, m = len(shapes), len(frames), len(model.active_joints)
        poses = plant.get_body_poses_output_port()
        body_index = [int(carrier.index()) for _, _, carrier, _ in frames]
        X_BC = np.array([frame.GetFixedPoseInBodyFrame().GetAsMatrix4() for _, _, _, frame in frames])
        f0_body = int(F0.body().index())
        X_BF0 = F0.GetFixedPoseInBodyFrame().GetAsMatrix4()
        X_WB = np.empty((P, N + 1, 4, 4))
        T = np.empty((P, len(bodies), 6, m))
        kV, av = JacobianWrtVariable.kV, model.active_v
        for p, r in enumerate(shapes):
            model.set_shape(context, r)
            X_W = poses.Eval(context)
            for i, b in enumerate(body_index):
                X_WB[p, i] = X_W[b].GetAsMatrix4()
            X_WB[p, N] = X_W[f0_body].GetAsMatrix4()
            for j, body in enumerate(bodies):
                p_BF0 = plant.CalcRelativeTransform(context, body.body_frame(), F0).translation()
                T[p, j] = plant.CalcJacobianSpatialVelocity(context, kV, body.body_frame(), p_BF0, F0, F0)[:, av]
        X_WF0 = X_WB[:, N] @ X_BF0
        X = np.linalg.inv(X_WF0)[:, None] @ X_WB[:, :N] @ X_BC[None]  # X_F0C (P, N, 4, 4)
        J = Ad6_inverse(X) @ (T[:, rep_of] * paths[None, :, None, :])
        return X, J

    def frame_by_frame(self, context, shapes):
        """As ``poses_and_jacobians``, one Drake query per frame and shape point."""
        model = self.model
        plant, F0, frames = model.plant, model.frame_F0, model.constraint_frames
        P, N, m = len(shapes), len(frames), len(model.active_joints)
        X = np.empty((P, N, 4, 4))
        J = np.empty((P, N, 6, m))
        zero = np.zeros(3)
        kV = JacobianWrtVariable.kV
        av = model.active_v
        for p, r in enumerate(shapes):
            model.set_shape(context, r)
            for i, (fc, moving, carrier, frame) in enumerate(frames):
                X[p, i] = plant.CalcRelativeTransform(context, F0, frame).GetAsMatrix4()
                if self.moving_is_carrier[i]:
                    Ji = plant.CalcJacobianSpatialVelocity(context, kV, frame, zero, F0, frame)
                else:
                    p_BC = plant.CalcRelativeTransform(context, moving.body_frame(), frame).translation()
                    Ji = plant.CalcJacobianSpatialVelocity(context, kV, moving.body_frame(), p_BC, F0, frame)
                J[p, i] = Ji[:, av]
        return X, J

    def frame_jacobians(self, context, shapes) -> FrameJacobians:
        """Jq_ext, J_g and J_r of every constraint frame at shapes (P, n) (FrameJacobians)."""
        P = len(shapes)
        X_F0C, Jq = self.poses_and_jacobians(context, shapes)
        phi = self.model.body_frame_angle(shapes)  # (P,)
        # X_FC = Rz(-phi) X_F0C, batched over the P shapes (MakeZRotation takes one angle).
        Rz = np.zeros((P, 4, 4))
        c, s = np.cos(phi), np.sin(phi)
        Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1] = c, s, -s, c
        Rz[:, 2, 2] = Rz[:, 3, 3] = 1.0
        X_FC = np.einsum("pij,pnjk->pnik", Rz, X_F0C)
        e_z = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
        J_virtual = np.einsum("pnij,j->pni", Ad6_inverse(X_F0C), e_z)
        Jq_ext = np.concatenate([Jq, J_virtual[..., None]], axis=-1)  # (P, N, 6, m+1)
        return FrameJacobians(Jq_ext, Ad6_inverse(X_FC), Jq_ext @ self.model.S_ext)
