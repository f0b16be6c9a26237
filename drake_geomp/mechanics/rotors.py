"""Motor rotors in the model: each spins at its gear ratio times its joint's rate (a gyrostat).

The data are the URDF's: a ``<transmission>`` whose actuator declares
``<drake:rotor_inertia value="J"/>`` and ``<drake:gear_ratio value="N"/>``
becomes a Drake JointActuator with that rotor inertia and gear ratio.

Physics. A motor on joint j (axis a, unit, fixed in the parent body P) has
its housing on P and its rotor spinning relative to it at N q_dot_j about a.
The rotor's angular velocity is w_R = w_P + N q_dot_j a, its angular
momentum about its centre I_R w_R = I_R w_P + J N q_dot_j a (I_R a = J a for
a rotor symmetric about its axis), and its kinetic energy

    T_R = 1/2 w_P . I_R w_P  +  J N q_dot_j (a . w_P)  +  1/2 J N^2 q_dot_j^2.
          (1) rigid, with P    (2) gyrostat coupling      (3) reflected inertia

Drake's JointActuator models term (3) only: N^2 J on the joint's diagonal of
the mass matrix. Term (2) adds J N q_dot_j a to the robot's angular
momentum: in free fall, zero momentum, it turns the base (with the shape
velocity of every motor), and in the mass matrix it couples joint j with
every velocity that turns P (the base's included) by J N a^T J_w,P, J_w,P
the angular-velocity Jacobian of P. Term (1) is a small inertia riding on P.

With ``rotor_inertia: true`` the model gets each rotor as a body of the
plant: a thin disk (moments J about a, J / 2 across it) on a revolute joint
``<joint>_rotor`` at the joint's frame on P, about the joint's axis, which
the shape map drives at N times the joint (``q_rotor = N q_j``). Its
spatial inertia then carries terms (1)-(3) exactly into everything built
on the plant: the mass matrix, bias terms and inverse dynamics (the motor
torque is the shape variable's generalized force, the rotor's share
included), and the local connection, where each rotor is a momentum
constraint frame like any link (the frame Jacobians see its spin through
its joint). The actuators' own rotor inertia is then set to zero, so that
term (3) is not counted twice. With ``rotor_inertia: false`` (the paper's
model) there are no rotor bodies and the actuators' rotor inertia is zero:
no term of the rotors is in the model.

Assumptions (the facts give no motor axes or rotor masses): the motor axis
is the joint axis and the housing sits on the parent link; the rotor's mass
is in the link's (ROTOR_MASS is a placeholder Drake's spatial inertia
needs), and term (1) comes on top of the link's URDF inertia.
``tests/test_rotors.py`` checks the rotor bodies against Drake's reflected
inertia plus terms (1)-(2) written out, and the connection against the
momentum of the plant.
"""

from __future__ import annotations

from typing import List, NamedTuple

import numpy as np
from pydrake.multibody.tree import RevoluteJoint, RotationalInertia, SpatialInertia

# Mass of a rotor body [kg]: a placeholder (Drake's spatial inertia needs a
# positive mass); the rotor's real mass is part of its link's. At 1e-9 kg
# it moves no computed number above 1e-9 relative.
ROTOR_MASS = 1e-9


class Rotor(NamedTuple):
    """A motor's rotor: the joint it drives, its gear ratio N and its inertia J [kg m^2] about its axis."""

    joint: str
    gear_ratio: float
    inertia: float

    @property
    def joint_name(self) -> str:
        """Name of the rotor's own joint in a plant with rotors."""
        return rotor_joint_name(self.joint)

    @property
    def reflected_inertia(self) -> float:
        """N^2 J [kg m^2]: what Drake's JointActuator adds to the joint's diagonal."""
        return self.gear_ratio ** 2 * self.inertia


def rotor_joint_name(joint: str) -> str:
    return f"{joint}_rotor"


def rotor_body_name(joint: str) -> str:
    return f"{joint}_rotor"


def declared_rotors(plant) -> List[Rotor]:
    """Rotors the plant's JointActuators declare (rotor inertia > 0), in actuator order."""
    out = []
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        if actuator.default_rotor_inertia() > 0:
            out.append(Rotor(actuator.joint().name(), float(actuator.default_gear_ratio()),
                             float(actuator.default_rotor_inertia())))
    return out


def rotor_spatial_inertia(rotor: Rotor, axis) -> SpatialInertia:
    """A thin disk about ``axis`` (unit, in the rotor's frame) centred at its origin, of mass ROTOR_MASS."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    I_R = rotor.inertia * (0.5 * np.eye(3) + 0.5 * np.outer(a, a))
    inertia = RotationalInertia(I_R[0, 0], I_R[1, 1], I_R[2, 2], I_R[0, 1], I_R[0, 2], I_R[1, 2])
    return SpatialInertia.MakeFromCentralInertia(ROTOR_MASS, np.zeros(3), inertia)


def add_rotors(plant, enabled: bool) -> List[Rotor]:
    """Set the actuators' rotor inertia to zero and, if ``enabled``, add a rotor body per declared rotor.

    ``plant`` is parsed, not finalized. Returns the rotors added (none when
    not enabled). A rotor's joint has no limits and no actuator.
    """
    rotors = declared_rotors(plant)
    for index in plant.GetJointActuatorIndices():
        plant.get_joint_actuator(index).set_default_rotor_inertia(0.0)
    if not enabled:
        return []
    for rotor in rotors:
        joint = plant.GetJointByName(rotor.joint)
        if not isinstance(joint, RevoluteJoint):
            raise ValueError(f"joint {rotor.joint!r}: a rotor needs a revolute joint (its axis is the motor's), "
                             f"not a {type(joint).__name__}; drop drake:rotor_inertia from its transmission")
        instance = joint.model_instance()
        body = plant.AddRigidBody(rotor_body_name(rotor.joint), instance,
                                  rotor_spatial_inertia(rotor, joint.revolute_axis()))
        plant.AddJoint(RevoluteJoint(rotor_joint_name(rotor.joint), joint.frame_on_parent(), body.body_frame(),
                                     joint.revolute_axis()))
    return rotors


def plant_rotors(plant) -> List[Rotor]:
    """The rotors of a plant built with them (``add_rotors(plant, True)``), read back from its bodies."""
    out = []
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        name = actuator.joint().name()
        if plant.HasJointNamed(rotor_joint_name(name)):
            joint = plant.GetJointByName(rotor_joint_name(name))
            axis = joint.revolute_axis()
            I_R = joint.child_body().default_rotational_inertia().CopyToFullMatrix3()
            out.append(Rotor(name, float(actuator.default_gear_ratio()), float(axis @ I_R @ axis)))
    return out
