"""What a gait asks of the motors: torques in free fall and joint speeds at unit rate, and their margins at a period.

Run at period T a gait's shape moves at rate w = 2 pi / T. With no gravity
and no external force the inverse dynamics is quadratic in the velocities,
so the torques scale exactly as w^2 and the speeds as w: ``FreeFallDynamics``
gives the torques at unit rate (the base in free fall, its velocity the
reconstruction's, ``mechanics.floating_base_dynamics``), and the margins at
a period scale them (``torque_margins``, ``speed_margins``). Used by the
feasibility check (``gait_feasibility``).
"""

from __future__ import annotations

from typing import List, Tuple

import numpy as np
from pydrake.multibody.tree import MultibodyForces

from ..errors import UserError
from ..mechanics.floating_base_dynamics import FreeBaseInverseDynamics

# Step in phase [rad] of the central difference giving the base acceleration.
PHASE_STEP = 1e-4


class FreeFallDynamics:
    """Motor torques of a gait at unit rate, the base in free fall (``mechanics.floating_base_dynamics``)."""

    def __init__(self, system):
        if system.metric_kind != "inertial":
            raise UserError(f"{system.name}: torques in free fall need an inertial system (momentum metric); "
                            f"its metric is {system.metric_kind}")
        self.system = system
        self.plant = system.plant
        self._dynamics = FreeBaseInverseDynamics(self.plant)
        self._forces = MultibodyForces(self.plant)

    def _velocities(self, r, rd):
        """Generalized velocities with the base at the identity: the base rows are its body-frame velocity."""
        return self.system.plant_velocities(r, rd, check_limits=False)  # a gait's range is reported on its own

    def generalized_forces(self, gait, phases) -> Tuple[np.ndarray, np.ndarray]:
        """tau (M, nv) at unit rate (T = 2 pi) and the shape variables' forces S_v^T tau (M, n).

        The base velocity is the reconstruction's (``plant_velocities``), its
        acceleration the one the dynamics gives; ``base_residual`` keeps, per
        phase, the base rows of Drake's ``CalcInverseDynamics`` at the
        reconstruction's own base acceleration (a central difference of its
        velocity), which vanish when the connection and the dynamics agree.
        """
        system, dyn = self.system, self._dynamics
        b, j = dyn.base, dyn.joints
        h = PHASE_STEP
        out = np.empty((len(phases), self.plant.num_velocities()))
        residual = np.empty((len(phases), len(b)))
        for i, t in enumerate(phases):
            r, r1, r2 = gait(t), gait(t, 1), gait(t, 2)
            v = self._velocities(r, r1)
            motion = dyn(system.joint_positions(r), v[j], (system.S_v @ r2)[j], v_base=v[b])
            out[i] = motion.tau
            # The base's body velocity (w, v) changes at (v_plus - v_minus) / 2h; its
            # generalized velocity is expressed in the world, so the translational
            # rows gain w x v where the base frame is the world's at this instant.
            dv = (self._velocities(gait(t + h), gait(t + h, 1))[b] - self._velocities(gait(t - h), gait(t - h, 1))[b]) / (2 * h)
            w, vt = v[b][:3], v[b][3:]
            a = motion.a.copy()
            a[b] = np.concatenate([dv[:3], dv[3:] + np.cross(w, vt)])
            residual[i] = self.plant.CalcInverseDynamics(dyn.context, a, self._forces)[b]
        self.base_residual = residual
        return out, out @ system.S_v

    @property
    def base_rows(self) -> np.ndarray:
        return self._dynamics.base


def velocity_joint_names(system, velocity_indices) -> List[str]:
    plant, names = system.plant, {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_velocities() == 1:
            names[joint.velocity_start()] = joint.name()
    return [names.get(int(i), f"velocity {int(i)}") for i in velocity_indices]


def torque_margins(system, effort, peak1, period) -> List[dict]:
    """Per shape variable's motor: its peak torque at ``period`` (None: at unit rate), limit, ratio, margin."""
    plant = system.plant
    motors = {plant.get_joint_actuator(i).joint().name(): plant.get_joint_actuator(i).name()
              for i in plant.GetJointActuatorIndices()}
    scale = (2 * np.pi / period) ** 2 if period else 1.0
    out = []
    for k, var in enumerate(system.config.shape):
        joint = next(iter(var.joints))
        peak = float(peak1[k] * scale)
        ratio = peak / effort[k] if np.isfinite(effort[k]) else None
        out.append({"actuator": motors.get(joint), "joint": joint, "variable": system.shape_names[k],
                    "peak_torque": peak, "limit": float(effort[k]) if np.isfinite(effort[k]) else None,
                    "ratio": ratio, "margin": None if ratio is None else 1.0 - ratio})
    return out


def speed_margins(system, velocity_indices, speed, peak1, period) -> List[dict]:
    """Per joint the shape moves with a speed limit: its peak speed at ``period``, limit, ratio, margin."""
    scale = 2 * np.pi / period if period else 1.0
    out = []
    for name, i, peak in zip(velocity_joint_names(system, velocity_indices), velocity_indices, peak1):
        ratio = float(peak * scale / speed[i])
        out.append({"joint": name, "peak_speed": float(peak * scale), "limit": float(speed[i]), "ratio": ratio,
                    "margin": 1.0 - ratio})
    return out
