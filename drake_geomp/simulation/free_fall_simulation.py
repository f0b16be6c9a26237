"""Free fall in Drake: a MultibodyPlant whose joints track a gait, checked against the connection.

The plant is the system's own (floating base, continuous time, no gravity:
the rotation about the centre of mass does not feel it). A computed-torque
controller (``GaitTrackingController``) drives every joint along
``q(t) = q_nominal + S r(t)``: locked joints stay at their nominal values and
coupled joints (Cassie's tarsus) follow their driver. It solves the floating
base's dynamics for the base acceleration, so the torques act on the joints
only and the robot's momentum stays what it was at the start: zero, or the
momentum of a given initial base velocity. The pelvis orientation after whole
periods is compared with the ReconstructionSystem's exact prediction (with
the momentum's drift, ``mechanics.momentum_drift``, when it is not zero).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from ..errors import GaitError
from ..geometry.displacement import check_usable_gait
from ..geometry.lie_groups import SO3
from ..mechanics.floating_base_dynamics import FreeBaseInverseDynamics
from ..mechanics.momentum_drift import initial_momentum
from ..mechanics.system_model import joint_coordinates
from .reconstruction import simulate_gait

# A run whose joints stray further than this from the gait [rad] did not
# track it; its comparison would be meaningless.
TRACKING_LIMIT = 1e-3

# PD gains on the joint error [1/s^2, 1/s] on top of the feed-forward.
TRACKING_KP = 400.0
TRACKING_KD = 40.0


def check_tracking(system, max_error):
    if not np.isfinite(max_error) or max_error > TRACKING_LIMIT:
        raise GaitError(f"{system.name}: the simulated joints strayed {max_error:.3g} rad from the gait (limit "
                        f"{TRACKING_LIMIT:g}); the gait cannot be tracked: slow it down (longer period) or shrink it")


def simulation_plant(builder, system):
    """The system's plant in a diagram, continuous time, no gravity; not yet finalized."""
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    system.add_model_to(plant)
    plant.mutable_gravity_field().set_gravity_vector(np.zeros(3))
    # The reconstruction it is checked against knows no contact: the bodies
    # pass through one another here (``drake-geomp check`` measures whether
    # they would collide). Contact between the collision shapes would also
    # make the continuous-time integration stiff.
    shapes = scene_graph.model_inspector().GetAllGeometryIds()
    scene_graph.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(shapes)))
    return plant, scene_graph


def start_simulation(builder, plant, scene_graph, accuracy, recording=None, integrator: str = "",
                     max_step: float = 0.05):
    """Build the diagram (with ``recording`` attached, if given): simulator, root context, plant context.

    ``integrator``: a Drake integrator scheme (``ResetIntegratorFromFlags``, e.g. "radau3" for a stiff
    world), with steps of at most ``max_step`` seconds; empty: the simulator's default (RK3).

    ``recording``: any object with ``attach(builder, scene_graph)``, called
    before the diagram is built, and ``finish(plant, plant_context)``, called
    by the simulation when it ends (e.g. ``visualization.animation.MeshcatRecording``).
    """
    if recording is not None:
        recording.attach(builder, scene_graph)
    simulator = Simulator(builder.Build())
    if integrator:
        ResetIntegratorFromFlags(simulator, integrator, max_step)
    simulator.get_mutable_integrator().set_target_accuracy(accuracy)
    root = simulator.get_mutable_context()
    return simulator, root, plant.GetMyMutableContextFromRoot(root)


class GaitTrackingController(LeafSystem):
    """Joint torques that make the plant's joints follow q_nominal + S r(t).

    Computed torque with the floating base left free
    (``mechanics.floating_base_dynamics``): the base acceleration comes from
    the base rows of the dynamics, including any environment forces a
    subclass reports in ``external_generalized_force``.
    """

    def __init__(self, plant, system, gait, period: float):
        super().__init__()
        self._plant = plant
        # The torques' own workspace: external forces are evaluated in its context.
        self._dynamics = FreeBaseInverseDynamics(plant)
        self._context = self._dynamics.context
        self._system, self._gait = system, gait
        self._rate = 2 * np.pi / period
        nq, nv = plant.num_positions(), plant.num_velocities()
        self._state_port = self.DeclareVectorInputPort("state", nq + nv)
        self.DeclareVectorOutputPort("generalized_force", nv, self._calc_force)
        self._S_q, self._S_v = system.S_q, system.S_v
        # The floating base's coordinates (b) and the joints' (j), of the model's plant and of this one.
        _, self._q_desired, self._v_desired = joint_coordinates(system.plant)
        self._b, self._q_j, self._j = joint_coordinates(plant)

    def state_input_port(self):
        return self._state_port

    @property
    def plant_context(self):
        """The plant context the torques are computed in (its parameters may be set)."""
        return self._context

    @property
    def joint_positions(self) -> np.ndarray:
        """Indices of the tracked joints' positions in the plant's q."""
        return self._q_j

    def desired(self, t):
        """Desired joint positions, velocities, accelerations (joints only)."""
        phase = self._rate * t
        r, rd, rdd = self._gait(phase), self._rate * self._gait(phase, 1), self._rate**2 * self._gait(phase, 2)
        q = self._system.q_nominal + self._S_q @ r
        return q[self._q_desired], (self._S_v @ rd)[self._v_desired], (self._S_v @ rdd)[self._v_desired]

    def external_generalized_force(self, context) -> np.ndarray:
        """Generalized forces of the environment at the plant context (none in free fall)."""
        return np.zeros(self._plant.num_velocities())

    def _calc_force(self, context, output):
        x = self._state_port.Eval(context)
        nq = self._plant.num_positions()
        q, v = x[:nq], x[nq:]
        qd, vd, ad = self.desired(context.get_time())
        a_j = ad + TRACKING_KP * (qd - q[self._q_j]) + TRACKING_KD * (vd - v[self._j])
        self._plant.SetPositionsAndVelocities(self._context, x)
        tau_ext = self.external_generalized_force(self._context)
        output.SetFromVector(self._dynamics(q, v[self._j], a_j, v_base=v[self._b], tau_ext=tau_ext).tau)


@dc.dataclass
class FreeFallResult:
    periods: int
    rotation_simulated: np.ndarray  # rotation vector of the body frame after the periods, in its starting frame
    rotation_predicted: np.ndarray
    rotation_error: float  # angle between them [rad]
    relative_error: float  # over the net rotation angle
    max_tracking_error: float  # [rad]
    max_momentum: float  # largest change of the total spatial momentum from its start, at the logged times
    momentum: np.ndarray = dc.field(default_factory=lambda: np.zeros(3))  # pi about the CoM, starting body frame


def simulate_free_fall(system, gait, periods: int = 1, period: float = 1.0, accuracy: float = 1e-8,
                       recording=None, base_angular_velocity=None, base_linear_velocity=None) -> FreeFallResult:
    """Run the Drake multibody simulation and compare with the exact reconstruction.

    ``recording``: a recording of the run (see ``start_simulation``).
    ``base_angular_velocity`` (3,) [rad/s]: the body frame's angular velocity
    at t = 0, in the body frame, the shape moving as the gait says and the
    centre of mass at rest (``momentum_drift.initial_momentum``) unless
    ``base_linear_velocity`` (3,) [m/s, body frame] gives the body frame
    origin's velocity; None starts with zero momentum (the base velocity
    from the connection).
    """
    if system.config.group != "SO3":
        raise ValueError("free-fall simulation is for SO(3) systems")
    check_usable_gait(system, gait, "gait")
    builder = DiagramBuilder()
    plant, scene_graph = simulation_plant(builder, system)
    plant.Finalize()
    controller = builder.AddSystem(GaitTrackingController(plant, system, gait, period))
    builder.Connect(plant.get_state_output_port(), controller.state_input_port())
    builder.Connect(controller.get_output_port(0), plant.get_applied_generalized_force_input_port())
    simulator, root, pctx = start_simulation(builder, plant, scene_graph, accuracy, recording)
    # Start on the gait at rest in momentum: joints from the gait, base from the connection.
    r0, rd0 = gait(0.0), gait(0.0, 1) * 2 * np.pi / period
    plant.SetPositions(pctx, system.joint_positions(r0))
    start = None
    if base_angular_velocity is None and base_linear_velocity is None:
        plant.SetVelocities(pctx, system.plant_velocities(r0, rd0))
    else:
        omega = np.zeros(3) if base_angular_velocity is None else base_angular_velocity
        start = initial_momentum(system, r0, rd0, omega, base_linear_velocity)
        plant.SetVelocities(pctx, start.v)
    h0 = plant.CalcSpatialMomentumInWorldAboutPoint(pctx, plant.CalcCenterOfMassPositionInWorld(pctx)).get_coeffs()
    h0 = h0 if start is not None else np.zeros(6)
    # The body frame's orientation at the start (identity when its body is the floating base).
    body = plant.GetBodyByName(system.config.body_frame.body)
    R_BF = system.frame_F0.GetFixedPoseInBodyFrame().rotation().matrix()
    R_start = plant.EvalBodyPoseInWorld(pctx, body).rotation().matrix() @ R_BF
    max_err, max_momentum = 0.0, 0.0
    for k in range(1, 20 * periods + 1):
        simulator.AdvanceTo(k * period / 20)
        q = plant.GetPositions(pctx)
        qd, _, _ = controller.desired(root.get_time())
        max_err = max(max_err, float(np.abs(q[controller.joint_positions] - qd).max()))
        h = plant.CalcSpatialMomentumInWorldAboutPoint(pctx, plant.CalcCenterOfMassPositionInWorld(pctx))
        max_momentum = max(max_momentum, float(np.abs(h.get_coeffs() - h0).max()))
    check_tracking(system, max_err)
    if recording is not None:
        recording.finish(plant, pctx)
    R_sim = R_start.T @ plant.EvalBodyPoseInWorld(pctx, body).rotation().matrix() @ R_BF
    if start is None:
        R_pred, pi = simulate_gait(system, gait, periods=periods).g_final, np.zeros(3)
    else:  # Drake's momentum of this plant at t = 0, in the starting body frame (the reconstruction's world)
        pi = R_start.T @ h0[:3]
        R_pred = simulate_gait(system, gait, periods=periods, momentum=pi, period=period).g_final
    err = float(np.linalg.norm(SO3.log(R_pred.T @ R_sim)))
    net = float(np.linalg.norm(SO3.log(R_pred)))
    return FreeFallResult(periods, SO3.log(R_sim), SO3.log(R_pred), err, err / net, max_err, max_momentum, pi)
