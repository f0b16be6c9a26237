"""A gait run by the robot's own motors: free fall in Drake with torques clipped at the actuators' effort limits.

Unlike ``free_fall_simulation`` (generalized forces on every joint, no
limits), only the model's JointActuators act here, each saturated at its
``effort_limit`` as a real drive would. The joints the shape does not drive
directly are held by the mechanism, as Drake holonomic constraints of a
discrete (SAP) plant: a coupled joint (Cassie's tarsus, driven by the knee
through the achilles four-bar) follows its driver by a coupler constraint,
so does a motor's rotor (``rotor_inertia: true``) at its gear ratio, and
every other joint is locked at its nominal value. The controller is
computed torque on the measured state, the base left free (its acceleration
from the base rows of the dynamics, ``mechanics.floating_base_dynamics``), with PD on the joint error; each motor
gets its shape variable's generalized force ``S_v^T tau``, then is clipped.

The pelvis orientation after whole periods is compared with the
reconstruction's exact prediction. A Meshcat recording shows the
illustration and, in translucent red, the collision shapes.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from ..errors import GaitError
from ..geometry.lie_groups import SO3
from ..mechanics.floating_base_dynamics import FreeBaseInverseDynamics
from ..mechanics.system_model import joint_coordinates
from .reconstruction import simulate_gait

# Discrete step of the plant [s] and the PD gains on the joint error [1/s^2, 1/s].
TIME_STEP = 5e-4
KP = 400.0
KD = 40.0


def _add_mechanism_constraints(plant, system):
    """Coupler constraints for coupled joints, locks for the undriven ones; returns how many."""
    driven = set()
    count = 0
    first_primary = None
    for var in system.config.shape:
        names = list(var.joints)
        primary = plant.GetJointByName(names[0])
        first_primary = first_primary or primary
        driven.update(names)
        g_p = var.joints[names[0]]
        for name in names[1:]:
            g = var.joints[name]
            joint = plant.GetJointByName(name)
            ratio = g / g_p
            offset = system.q_nominal[system.plant.GetJointByName(name).position_start()] - ratio * system.q_nominal[
                system.plant.GetJointByName(names[0]).position_start()]
            plant.AddCouplerConstraint(joint, primary, ratio, offset)
            count += 1
    for rotor in system.rotors:  # a rotor turns at its gear ratio times its joint
        plant.AddCouplerConstraint(plant.GetJointByName(rotor.joint_name), plant.GetJointByName(rotor.joint),
                                   rotor.gear_ratio, 0.0)
        driven.add(rotor.joint_name)
        count += 1
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_positions() == 1 and joint.name() not in driven:
            nominal = system.q_nominal[system.plant.GetJointByName(joint.name()).position_start()]
            plant.AddCouplerConstraint(joint, first_primary, 0.0, nominal)
            count += 1
    return count


class SaturatedTracking(LeafSystem):
    """Motor torques tracking q_nominal + S r(t): computed torque on the measured state, clipped at the effort limits."""

    def __init__(self, plant, system, gait, period):
        super().__init__()
        self._plant, self._system, self._gait = plant, system, gait
        self._dynamics = FreeBaseInverseDynamics(plant)
        self._rate = 2 * np.pi / period
        nq, nv = plant.num_positions(), plant.num_velocities()
        self._state = self.DeclareVectorInputPort("state", nq + nv)
        self._b, self._q_j, self._j = joint_coordinates(plant)
        _, self._q_desired, self._v_desired = joint_coordinates(system.plant)
        # Each actuator drives the shape variable whose first joint it sits on;
        # one on a locked joint (no shape variable) stays idle.
        column = {next(iter(v.joints)): k for k, v in enumerate(system.config.shape)}
        S = np.zeros((plant.num_actuators(), system.n))
        self._limits = np.empty(plant.num_actuators())
        for i, index in enumerate(plant.GetJointActuatorIndices()):
            actuator = plant.get_joint_actuator(index)
            if actuator.joint().name() in column:
                S[i, column[actuator.joint().name()]] = 1.0
            self._limits[i] = actuator.effort_limit()
        self._select = S
        self.DeclareVectorOutputPort("actuation", plant.num_actuators(), self._calc)
        self.max_ratio = 0.0  # largest |unclipped torque| / limit seen
        self.clipped_steps = 0
        self.steps = 0

    def state_input_port(self):
        return self._state

    def desired(self, t):
        phase = self._rate * t
        g, w = self._gait, self._rate
        q = self._system.q_nominal + self._system.S_q @ g(phase)
        return q[self._q_desired], (self._system.S_v @ (w * g(phase, 1)))[self._v_desired], \
            (self._system.S_v @ (w * w * g(phase, 2)))[self._v_desired]

    def _calc(self, context, output):
        x = self._state.Eval(context)
        nq = self._plant.num_positions()
        q, v = x[:nq], x[nq:]
        qd, vd, ad = self.desired(context.get_time())
        a_j = ad + KP * (qd - q[self._q_j]) + KD * (vd - v[self._j])
        tau = self._dynamics(q, v[self._j], a_j, v_base=v[self._b]).tau
        u = self._select @ (self._system.S_v.T @ tau)
        ratio = np.abs(u) / self._limits
        self.max_ratio = max(self.max_ratio, float(ratio.max()))
        self.steps += 1
        self.clipped_steps += int((ratio > 1).any())
        output.SetFromVector(np.clip(u, -self._limits, self._limits))


@dc.dataclass
class SaturatedRunResult:
    periods: int
    period: float
    rotation_simulated: np.ndarray
    rotation_predicted: np.ndarray
    relative_error: float  # rotation error angle over the predicted net rotation angle
    max_tracking_error: float  # [rad]
    max_torque_ratio: float  # largest |commanded torque| / limit before clipping
    clipped_fraction: float  # of the controller's evaluations
    constraints: int  # mechanism constraints (couplers and locks)


def simulate_saturated(system, gait, period: float, periods: int = 2, recording=None,
                       time_step: float = TIME_STEP) -> SaturatedRunResult:
    """Run ``gait`` at ``period`` [s] with the model's saturated actuators on a discrete plant of ``time_step`` [s];
    compare the net rotation with the prediction (the run's error is first order in the step)."""
    if system.config.group != "SO3":
        raise ValueError("saturated free fall is for SO(3) systems")
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step)
    system.add_model_to(plant)
    plant.mutable_gravity_field().set_gravity_vector(np.zeros(3))
    constraints = _add_mechanism_constraints(plant, system)
    plant.Finalize()
    if plant.num_actuators() == 0:
        raise GaitError(f"{system.name}: its model has no actuators (URDF <transmission>); nothing to saturate")
    controller = builder.AddSystem(SaturatedTracking(plant, system, gait, period))
    builder.Connect(plant.get_state_output_port(), controller.state_input_port())
    builder.Connect(controller.get_output_port(0), plant.get_actuation_input_port())
    if recording is not None:  # see free_fall_simulation.start_simulation
        recording.attach(builder, scene_graph)
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    pctx = plant.GetMyMutableContextFromRoot(root)
    w = 2 * np.pi / period
    r0, rd0 = gait(0.0), w * gait(0.0, 1)
    plant.SetPositions(pctx, system.joint_positions(r0))
    plant.SetVelocities(pctx, system.plant_velocities(r0, rd0))
    max_err = 0.0
    for k in range(1, 40 * periods + 1):
        simulator.AdvanceTo(k * period / 40)
        qd, _, _ = controller.desired(root.get_time())
        _, q_j, _ = joint_coordinates(plant)
        max_err = max(max_err, float(np.abs(plant.GetPositions(pctx)[q_j] - qd).max()))
    if recording is not None:
        recording.finish(plant, pctx)
    R_sim = plant.EvalBodyPoseInWorld(pctx, plant.GetBodyByName(system.config.body_frame.body)).rotation().matrix()
    R_pred = simulate_gait(system, gait, periods=periods).g_final
    err = float(np.linalg.norm(SO3.log(R_pred.T @ R_sim)))
    net = float(np.linalg.norm(SO3.log(R_pred)))
    return SaturatedRunResult(periods, period, SO3.log(R_sim), SO3.log(R_pred), err / net, max_err,
                              controller.max_ratio, controller.clipped_steps / max(controller.steps, 1), constraints)
