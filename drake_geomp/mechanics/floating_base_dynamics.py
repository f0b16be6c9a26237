"""Inverse dynamics of a robot on a floating base that no motor drives: one implementation, float and AutoDiff.

The plant's equations of motion, with the base's coordinates b and the
joints' j (``system_model.joint_coordinates``),

    M(q) a + C(q, v) = tau + tau_ext,    tau_b = 0 (nothing pushes on the base),

give, for joint positions, velocities v_j and accelerations a_j:

- the base velocity, given (a measured state, the reconstruction's) or
  from zero momentum: the base rows of the generalized momentum M v are
  the robot's spatial momentum (about the base origin, in the base frame
  when the base sits at the identity), so v_b = -M_bb^-1 M_bj v_j;
- the base acceleration from the base rows: a_b = M_bb^-1 (tau_ext_b - C_b - M_bj a_j);
- the joint forces from Drake's ``CalcInverseDynamics`` at that
  acceleration, tau = M a + C - tau_ext, whose base rows then vanish to
  rounding (they are returned exactly zero).

Joint rows include every joint of the plant: a coupled or locked joint's
force is what holds it on its path; a shape variable's motor carries
``S_v^T tau``.

The scalar type is the plant's: a ``MultibodyPlant`` with float arrays, or
its ``ToAutoDiffXd()`` with AutoDiffXd arrays (``InitializeAutoDiff``), the
gradients of the result then exact. The code path is the same for both
(``pydrake.math.inv`` and numpy's object arithmetic carry AutoDiffXd).
"""

from __future__ import annotations

from typing import NamedTuple, Optional

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.math import inv
from pydrake.multibody.plant import MultibodyPlant_
from pydrake.multibody.tree import MultibodyForces_

from .system_model import joint_coordinates


class FreeBaseMotion(NamedTuple):
    """Generalized forces (nv,) with zero base rows, velocities (nv,), accelerations (nv,): the plant's scalar."""

    tau: np.ndarray
    v: np.ndarray
    a: np.ndarray


def plant_scalar(plant):
    """float or AutoDiffXd: the scalar type of a MultibodyPlant."""
    for scalar in (float, AutoDiffXd):
        if isinstance(plant, MultibodyPlant_[scalar]):
            return scalar
    raise TypeError(f"{type(plant).__name__} is not a MultibodyPlant of float or AutoDiffXd")


class FreeBaseInverseDynamics:
    """Joint forces that move a free-floating plant's joints as asked, its base left free.

    Owns its context (build once, call in loops). ``plant`` is finalized,
    of float or AutoDiffXd.
    """

    def __init__(self, plant):
        self.plant = plant
        self.scalar = plant_scalar(plant)
        self.context = plant.CreateDefaultContext()
        self._forces = MultibodyForces_[self.scalar](plant)
        self.base, self.q_joints, self.joints = joint_coordinates(plant)
        if not len(self.base):
            raise ValueError("FreeBaseInverseDynamics needs a plant with a floating base")

    def _full(self, base_part, joint_part):
        b, j = self.base, self.joints
        dtype = object if self.scalar is AutoDiffXd else float
        out = np.zeros(self.plant.num_velocities(), dtype=dtype)
        out[b] = base_part
        out[j] = joint_part
        return out

    def __call__(self, q, v_joints, a_joints, v_base=None, tau_ext: Optional[np.ndarray] = None) -> FreeBaseMotion:
        """The motion and forces at positions q (nq,), joint velocities (nj,) and accelerations (nj,).

        ``v_base`` (6,): the base's generalized velocity; None solves it from
        zero momentum. ``tau_ext`` (nv,): generalized forces of the
        environment (none in free fall).
        """
        plant, ctx, b, j = self.plant, self.context, self.base, self.joints
        plant.SetPositions(ctx, q)
        M = plant.CalcMassMatrix(ctx)
        M_bb_inv = inv(M[np.ix_(b, b)])
        M_bj = M[np.ix_(b, j)]
        if v_base is None:
            v_base = -M_bb_inv @ (M_bj @ v_joints)
        v = self._full(v_base, v_joints)
        plant.SetVelocities(ctx, v)
        C_b = plant.CalcBiasTerm(ctx)[b]
        rhs = -C_b - M_bj @ a_joints
        if tau_ext is not None:
            rhs = rhs + tau_ext[b]
        a = self._full(M_bb_inv @ rhs, a_joints)
        self._forces.SetZero()
        tau = plant.CalcInverseDynamics(ctx, a, self._forces)
        if tau_ext is not None:
            tau = tau - tau_ext
        tau[b] = tau[b] * 0.0
        return FreeBaseMotion(tau, v, a)
