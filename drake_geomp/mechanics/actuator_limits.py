"""The limits a real robot declares in its model: motor torque, joint speed, and a narrower joint range.

Everything is read from the MultibodyPlant, so a user's URDF works the same
way as the shipped ones: a shape variable's motor is the JointActuator on
its first joint (its ``effort_limit``, inf if the joint has no actuator);
speed limits are the joints' velocity limits (inf if the URDF gives none).
"""

from __future__ import annotations

import dataclasses as dc
from typing import Tuple

import numpy as np

from ..errors import UserError


def actuator_limits(system) -> Tuple[np.ndarray, np.ndarray]:
    """Effort limit of each shape variable's motor (n,) [N m] and each velocity dof's speed limit (nv,) [rad/s]."""
    plant = system.plant
    by_joint = {}
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        by_joint[actuator.joint().name()] = actuator.effort_limit()
    effort = np.array([by_joint.get(next(iter(v.joints)), np.inf) for v in system.config.shape], float)
    speed = np.full(plant.num_velocities(), np.inf)
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_velocities() == 1:
            limit = min(-joint.velocity_lower_limits()[0], joint.velocity_upper_limits()[0])
            # A URDF's velocity="0" (the wheeled models') is a limit left unspecified, not a joint that may
            # never move: no limit (it divided a speed by zero in the gait check).
            speed[joint.velocity_start()] = limit if limit > 0 else np.inf
    return effort, speed


def driven_speed_limits(system) -> Tuple[np.ndarray, np.ndarray]:
    """(velocity indices, limits) of the joints the shape drives that have a finite speed limit."""
    _, speed = actuator_limits(system)
    driven = np.flatnonzero(np.abs(system.S_v).sum(axis=1) > 0)
    keep = driven[np.isfinite(speed[driven])]
    return keep, speed[keep]


def with_joint_limit(system, bound: float):
    """The system with every shape variable limited to [-bound, bound] [rad] as well as its own limits."""
    if not (np.isfinite(bound) and bound > 0):
        raise UserError(f"joint limit {bound}: give a positive bound in radians")
    shape = [dc.replace(v, limits=[max(lo, -bound), min(hi, bound)])
             for v, lo, hi in zip(system.config.shape, system.shape_lower, system.shape_upper)]
    return system.with_config(dc.replace(system.config, shape=shape))
