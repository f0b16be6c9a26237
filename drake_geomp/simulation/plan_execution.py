"""A plan run in Drake: the robot's MultibodyPlant in its environment, its joints tracking a shape schedule.

``PlanarWorld`` is the world a planar plan is executed in. It is not the
planning model: the robot's own plant, with every link's mass and inertia
scaled by ``eps`` (the limit in which the connection holds), and at each
constraint frame the force of its environment, applied as an
ExternallyAppliedSpatialForce:

- drag swimmers: resistive-force drag ``F = -W V`` on the frame's planar
  velocity;
- wheeled snakes: each nonslip wheel as a stiff lateral damper (``W =
  diag(0, 1, 0)``, the constraint in the limit eps -> 0), with an optional
  rolling resistance along the wheel.

Model error the plan does not know (``ModelError``): the drag ratio scaled
(the lateral and rotational drag of every link), each link's mass and
inertia scaled, the wheels' rolling resistance. The planner knows none of
it. The joints are driven by computed torque with the world's own model
(stiff servos: each joint stays on the schedule whatever its load), so
what the error changes is how the body moves for a given shape path. ``pose()`` measures the
body frame's pose (as the system file declares it) in the frame the run
started in: what a motion-capture system would report.

The schedule can be replaced while the run goes on (``follow``): the
feedback loop re-plans after each cycle and hands the new rest of the
plan to the same simulation.
"""

from __future__ import annotations

import dataclasses as dc
from typing import Optional

import numpy as np
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import DiagramBuilder, EventStatus

from ..errors import SimulationStalled
from ..geometry.lie_groups import SE2
from .drag_field_simulation import DragForceSystem, DragTrackingController, body_frame_pose
from .free_fall_simulation import simulation_plant, start_simulation

# Inertia scale of the executed world (the connection is its eps -> 0 limit), per metric kind, and the
# integrator that runs it. The error against the prediction is first order in eps: a swimmer_3 plan of
# 11 cycles ends 3.5e-4 from it at 0.01. The wheeled snake's unit lateral damping holds its links less
# firmly than a swimmer's drag: a cycle of kinematic_snake_3's reference gait is off by 0.14 rad at 0.01,
# 9.7e-4 rad at 1e-4 and 1.0e-4 rad at 1e-5 (its max-efficiency gait, nearer the singular shapes, by
# 0.020 and 0.0020 rad). So stiff a world is Radau's (implicit: 64 to 154 steps, 2 to 5 s a cycle; Drake's
# default explicit RK3 took 10464 steps and 25 s at 1e-4). At 1e-6 Radau's steps collapse on the
# max-efficiency gait. The swimmers' worlds are not stiff: RK3 runs them three times faster than Radau.
#
# Radau's steps are capped at 2 ms in the wheeled world. Uncapped (Drake's default cap of 0.05 s here), a
# large step near the singular shapes could throw the state off the slow motion, after which the step size
# settled at about 8e-7 s and did not grow again: one cycle of the max-efficiency gait then never finished,
# with or without a mass error (masses (1, 1, 1) at a cap of 5 ms stuck at t = 0.253 s after 3300 steps).
# Capped at 3 ms or less, every run tried finished its cycle in 360 to 1000 steps and the same end pose to
# 1e-5 (2 ms: 520 steps, about 8 s).
EXECUTION_EPS = {"dissipative": 0.01, "kinematic": 1e-5}
EXECUTION_INTEGRATOR = {"dissipative": "", "kinematic": "radau3"}
EXECUTION_MAX_STEP = {"dissipative": 0.05, "kinematic": 0.002}
# A world run by an implicit integrator is stopped, with an error, when its last STALL_WINDOW steps took
# on average less than STALL_FRACTION of its step cap each (the stuck run above: 1.6e-4 of its 5 ms cap).
STALL_WINDOW = 2000
STALL_FRACTION = 0.01
EXECUTION_ACCURACY = 1e-3


@dc.dataclass(frozen=True)
class ModelError:
    """What the world has that the planning model does not: factors on the nominal values."""

    drag_ratio: float = 1.0  # lateral and rotational drag of every link (drag metrics)
    masses: Optional[tuple] = None  # one factor per constraint frame's link (None: 1)
    rolling_resistance: float = 0.0  # nonslip wheels: drag along the wheel, relative to the lateral stiffness

    @classmethod
    def random(cls, rng, links: int, drag: float = 0.2, mass: float = 0.1, rolling: float = 0.05) -> "ModelError":
        return cls(float(1 + rng.uniform(-drag, drag)), tuple(1 + rng.uniform(-mass, mass, links)),
                   float(rng.uniform(0.0, rolling)))

    def metric(self, W: np.ndarray, kind: str) -> np.ndarray:
        W = np.array(W, float)
        if kind == "dissipative":
            W[1, 1] *= self.drag_ratio
            W[2, 2] *= self.drag_ratio
        elif kind == "kinematic":
            W[0, 0] += self.rolling_resistance * W[1, 1]
        return W

    def to_dict(self) -> dict:
        return {"drag_ratio": self.drag_ratio, "masses": list(self.masses) if self.masses else None,
                "rolling_resistance": self.rolling_resistance}


class _Follower:
    """The schedule the controller follows, replaceable while the simulation runs."""

    def __init__(self, schedule):
        self.schedule = schedule
        self.n = schedule.n

    def __call__(self, t, derivative: int = 0):
        return self.schedule(t, derivative)


class PlanarWorld:
    """The robot in its environment (see the module's doc), ready to follow schedules."""

    def __init__(self, system, error: ModelError = ModelError(), eps: Optional[float] = None,
                 accuracy: float = EXECUTION_ACCURACY, recording=None):
        if not system.planar or system.metric_kind not in ("dissipative", "kinematic"):
            raise ValueError(f"{system.name}: plans are executed for planar drag swimmers and wheeled snakes; "
                             f"its metric is {system.metric_kind}")
        self.system, self.error, self.recording = system, error, recording
        self._builder = DiagramBuilder()
        self._plant, self._scene_graph = simulation_plant(self._builder, system)
        system.add_body_frame_to(self._plant)
        self._plant.Finalize()
        self._frames = system.constraint_frames_in(self._plant)
        self._nominal = [np.array(W) for W in system.W]
        self._world_metrics = [error.metric(W, system.metric_kind) for W in system.W]
        self._eps = EXECUTION_EPS[system.metric_kind] if eps is None else eps
        self._accuracy = accuracy
        self._simulator = None
        self.max_tracking_error = 0.0

    def start(self, schedule) -> None:
        """Start at rest in momentum at the schedule's first shape (the world frame is the body frame then)."""
        plant, system = self._plant, self.system
        self._follower = _Follower(schedule)
        drag = self._builder.AddSystem(DragForceSystem(plant, self._frames, self._world_metrics))
        # The joints' servos know the world they move in (a stiff servo holds its joint on the schedule
        # whatever the load): the plan does not.
        control = self._builder.AddSystem(DragTrackingController(plant, system, self._follower, 2 * np.pi,
                                                                 self._frames, self._world_metrics))
        self._builder.Connect(plant.get_state_output_port(), drag.state_input_port())
        self._builder.Connect(plant.get_state_output_port(), control.state_input_port())
        self._builder.Connect(drag.get_output_port(0), plant.get_applied_spatial_force_input_port())
        self._builder.Connect(control.get_output_port(0), plant.get_applied_generalized_force_input_port())
        sim, root, pctx = start_simulation(self._builder, plant, self._scene_graph, self._accuracy, self.recording,
                                           integrator=EXECUTION_INTEGRATOR[system.metric_kind],
                                           max_step=EXECUTION_MAX_STEP[system.metric_kind])
        bodies = [body for body, _ in self._frames]
        masses = self.error.masses or (1.0,) * len(bodies)
        seen = set()
        for body, m in zip(bodies, masses):
            if body.index() in seen:
                continue
            seen.add(body.index())
            M = body.default_spatial_inertia()
            world = SpatialInertia(self._eps * m * M.get_mass(), M.get_com(), M.get_unit_inertia())
            body.SetSpatialInertiaInBodyFrame(pctx, world)
            body.SetSpatialInertiaInBodyFrame(drag.plant_context, world)
            body.SetSpatialInertiaInBodyFrame(control.plant_context, world)
        r0, rd0 = schedule(schedule.t0), schedule(schedule.t0, 1)
        plant.SetPositions(pctx, system.joint_positions(r0))
        plant.SetVelocities(pctx, system.plant_velocities(r0, rd0))
        root.SetTime(schedule.t0)
        self._simulator, self._root, self._pctx, self._control = sim, root, pctx, control
        if EXECUTION_INTEGRATOR[system.metric_kind]:
            sim.set_monitor(self._stall_monitor(EXECUTION_MAX_STEP[system.metric_kind]))
        self._g_start = body_frame_pose(system, plant, pctx, r0)

    def _stall_monitor(self, max_step: float):
        """A simulator monitor that fails the run once its steps stop advancing it (see STALL_WINDOW)."""
        times = np.full(STALL_WINDOW, -np.inf)
        count = [0]

        def monitor(root):
            t = root.get_time()
            oldest = times[count[0] % STALL_WINDOW]
            times[count[0] % STALL_WINDOW] = t
            count[0] += 1
            if t - oldest < STALL_WINDOW * STALL_FRACTION * max_step:
                self._stalled_at = t
                return EventStatus.Failed(None, f"stalled at t = {t:.6g} s")
            return EventStatus.Succeeded()

        return monitor

    def follow(self, schedule) -> None:
        """Follow ``schedule`` from now on (it should start at the current time and shape)."""
        self._follower.schedule = schedule

    @property
    def integrator_steps(self) -> int:
        """Steps the integrator has taken since the start."""
        return int(self._simulator.get_integrator().get_num_steps_taken())

    @property
    def time(self) -> float:
        return float(self._root.get_time())

    def advance_to(self, t: float, samples: int = 8) -> None:
        """Run to time t, measuring the joints' tracking error at ``samples`` times on the way."""
        t0 = self.time
        for s in np.linspace(t0, t, samples + 1)[1:]:
            try:
                self._simulator.AdvanceTo(float(s))
            except RuntimeError as e:
                if getattr(self, "_stalled_at", None) is None:
                    raise
                raise SimulationStalled(
                    f"{self.system.name}: the Drake world stalled at t = {self._stalled_at:.6g} s: its last "
                    f"{STALL_WINDOW} integrator steps advanced it by under {STALL_FRACTION:g} of the step cap "
                    f"each; run it with a smaller step cap (plan_execution.EXECUTION_MAX_STEP) or a larger "
                    f"inertia scale eps") from e
            qd, _, _ = self._control.desired(self.time)
            q = self._plant.GetPositions(self._pctx)[self._control.joint_positions]
            self.max_tracking_error = max(self.max_tracking_error, float(np.abs(q - qd).max()))

    def commanded_shape(self) -> np.ndarray:
        """The shape the schedule asks for now."""
        return np.asarray(self._follower(self.time), float)

    def shape(self) -> np.ndarray:
        """The shape the joints are at now (least squares through q = q_nominal + S r)."""
        q = self._plant.GetPositions(self._pctx)
        idx = self._control.joint_positions
        S = self.system.S_q[idx]
        return np.linalg.lstsq(S, q[idx] - self.system.q_nominal[idx], rcond=None)[0]

    def pose(self) -> np.ndarray:
        """The body frame's pose (3, 3) in the frame the run started in."""
        g = body_frame_pose(self.system, self._plant, self._pctx, self.shape())
        return SE2.inverse(self._g_start) @ g

    def finish(self) -> None:
        if self.recording is not None:
            self.recording.finish(self._plant, self._pctx)
