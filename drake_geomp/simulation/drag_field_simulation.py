"""A swimmer in a drag field: Drake multibody dynamics against the kinematic prediction.

The swimmer's plant with every link's mass and inertia scaled by eps; each
constraint frame feels the same resistive-force drag as its local metric,
``F = -W V`` on its planar body velocity V, applied by ``DragForceSystem`` as
one ExternallyAppliedSpatialForce per frame. A computed-torque controller
makes the joints follow the gait exactly, solving the floating base's
dynamics with the drag included. As eps -> 0 inertia vanishes and the net
displacement tends to the kinematic (force-balance) prediction, with an
error of order eps.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import JacobianWrtVariable, SpatialInertia
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from ..geometry.displacement import check_usable_gait
from ..geometry.lie_groups import SE2
from ..mechanics.local_metrics import PLANAR_INDICES
from .free_fall_simulation import (
    GaitTrackingController,
    check_tracking,
    simulation_plant,
    start_simulation,
)
from .reconstruction import simulate_gait


def drag_wrenches(plant, context, frames, metrics):
    """(body, p_BoCo_B, spatial force at Co in world) for each constraint frame: F = -W V."""
    out = []
    for (body, X_BC), W in zip(frames, metrics):
        X_WB = plant.EvalBodyPoseInWorld(context, body)
        R_WC = X_WB.rotation().matrix() @ X_BC.rotation().matrix()
        V_WB = plant.EvalBodySpatialVelocityInWorld(context, body)
        V_WC = V_WB.Shift(X_WB.rotation().matrix() @ X_BC.translation())
        V_C = np.concatenate([R_WC.T @ V_WC.rotational(), R_WC.T @ V_WC.translational()])
        F_planar = -W @ V_C[PLANAR_INDICES]
        torque_C = np.array([0.0, 0.0, F_planar[2]])
        force_C = np.array([F_planar[0], F_planar[1], 0.0])
        out.append((body, X_BC.translation(), SpatialForce(R_WC @ torque_C, R_WC @ force_C)))
    return out


def scale_inertias(plant, context, bodies, eps):
    """Set each body's mass (and so its inertia) to eps times the model's in ``context``."""
    for body in bodies:
        M = body.default_spatial_inertia()
        body.SetSpatialInertiaInBodyFrame(context, SpatialInertia(eps * M.get_mass(), M.get_com(), M.get_unit_inertia()))


class DragForceSystem(LeafSystem):
    """Resistive-force drag on each constraint frame, from the plant's state."""

    def __init__(self, plant, frames, metrics):
        super().__init__()
        self._plant, self._context = plant, plant.CreateDefaultContext()
        self._frames, self._metrics = frames, metrics
        self._state_port = self.DeclareVectorInputPort("state", plant.num_positions() + plant.num_velocities())
        self.DeclareAbstractOutputPort("spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                                       self._calc_forces)

    def state_input_port(self):
        return self._state_port

    @property
    def plant_context(self):
        """The plant context the drag is computed in (its parameters may be set)."""
        return self._context

    def _calc_forces(self, context, output):
        self._plant.SetPositionsAndVelocities(self._context, self._state_port.Eval(context))
        forces = []
        for body, p_B, F_W in drag_wrenches(self._plant, self._context, self._frames, self._metrics):
            f = ExternallyAppliedSpatialForce()
            f.body_index, f.p_BoBq_B, f.F_Bq_W = body.index(), p_B, F_W
            forces.append(f)
        output.set_value(forces)


class DragTrackingController(GaitTrackingController):
    """Gait tracking with the drag on every constraint frame acting on the free base."""

    def __init__(self, plant, system, gait, period, frames, metrics):
        super().__init__(plant, system, gait, period)
        self._frames, self._metrics = frames, metrics

    def external_generalized_force(self, ctx):
        plant = self._plant
        tau_ext = np.zeros(plant.num_velocities())
        for body, p_B, F_W in drag_wrenches(plant, ctx, self._frames, self._metrics):
            J = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, body.body_frame(), p_B,
                                                  plant.world_frame(), plant.world_frame())
            tau_ext += J.T @ F_W.get_coeffs()
        return tau_ext


@dc.dataclass
class DragFieldResult:
    eps: float
    displacement_simulated: np.ndarray  # (x, y, theta) of the body frame after one period
    displacement_predicted: np.ndarray
    error: float  # |simulated - predicted| / |predicted|
    max_tracking_error: float


def body_frame_pose(system, plant, ctx, r):
    """SE(2) matrix of the system's body frame F = F0 Rz(c . r) in world."""
    X = plant.CalcRelativeTransform(ctx, plant.world_frame(), plant.GetFrameByName(system.frame_F0.name())).GetAsMatrix4()
    g0 = SE2.from_coords([X[0, 3], X[1, 3], np.arctan2(X[1, 0], X[0, 0])])
    return g0 @ SE2.from_coords([0.0, 0.0, system.body_frame_angle(r)])


def simulate_in_drag(system, gait, eps: float, period: float = 1.0, accuracy: float = 1e-9,
                     recording=None) -> DragFieldResult:
    """One period of the swimmer with masses scaled by eps, against the kinematic prediction."""
    if system.metric_kind != "dissipative":
        raise ValueError(f"{system.name} has no drag metric; the drag-field simulation is for drag swimmers")
    check_usable_gait(system, gait, "gait")
    builder = DiagramBuilder()
    plant, scene_graph = simulation_plant(builder, system)
    system.add_body_frame_to(plant)
    plant.Finalize()
    frames = system.constraint_frames_in(plant)
    drag = builder.AddSystem(DragForceSystem(plant, frames, list(system.W)))
    controller = builder.AddSystem(DragTrackingController(plant, system, gait, period, frames, list(system.W)))
    builder.Connect(plant.get_state_output_port(), drag.state_input_port())
    builder.Connect(plant.get_state_output_port(), controller.state_input_port())
    builder.Connect(drag.get_output_port(0), plant.get_applied_spatial_force_input_port())
    builder.Connect(controller.get_output_port(0), plant.get_applied_generalized_force_input_port())
    simulator, root, pctx = start_simulation(builder, plant, scene_graph, accuracy, recording)
    bodies = [body for body, _ in frames]
    for ctx in (pctx, controller.plant_context, drag.plant_context):
        scale_inertias(plant, ctx, bodies, eps)
    r0, rd0 = gait(0.0), gait(0.0, 1) * 2 * np.pi / period
    plant.SetPositions(pctx, system.joint_positions(r0))
    plant.SetVelocities(pctx, system.plant_velocities(r0, rd0))
    g_start = body_frame_pose(system, plant, pctx, r0)
    max_err = 0.0
    for k in range(1, 21):
        simulator.AdvanceTo(k * period / 20)
        qd, _, _ = controller.desired(root.get_time())
        max_err = max(max_err, float(np.abs(plant.GetPositions(pctx)[controller.joint_positions] - qd).max()))
    check_tracking(system, max_err)
    if recording is not None:
        recording.finish(plant, pctx)
    g_end = body_frame_pose(system, plant, pctx, gait(2 * np.pi))
    simulated = SE2.to_coords(SE2.inverse(g_start) @ g_end)
    predicted = SE2.to_coords(simulate_gait(system, gait).g_final)
    error = float(np.linalg.norm(simulated - predicted) / np.linalg.norm(predicted))
    return DragFieldResult(eps, simulated, predicted, error, max_err)
