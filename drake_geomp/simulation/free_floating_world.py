"""A rotation plan run in Drake: the free-floating robot's MultibodyPlant, its joints driven along a shape schedule.

``FreeFloatingWorld`` is the world a free-floating (SO(3)) plan is
executed in: the robot's own plant in free fall (no gravity: it does not
turn the body about its centre of mass), its joints driven by computed
torque with stiff PD feedback along the commanded shape
(``free_fall_simulation.GaitTrackingController``, following a schedule
that can be replaced while the run goes on), the base started turning at
a given angular velocity (``momentum_drift.initial_momentum``).

Model error the plan does not know (``plan_execution.ModelError``): each
link's mass and rotational inertia scaled by its factor (the controller's
model is the world's: a stiff servo holds its joint on the schedule), and
``torque_noise``: every motor's torque off by a Gaussian share of itself of
that standard deviation (a motor's gain error; 0.05 is 5 %), varying in
time within 1-20 Hz (``TorqueNoise``, seeded).
Joint torques are internal: the angular momentum stays the world's own.

``rotation()`` measures the body frame's orientation in the frame the run
started in, ``angular_momentum()`` the total angular momentum about the
centre of mass in that frame (what an IMU and the joint encoders give).
"""

from __future__ import annotations

from typing import Optional

import numpy as np
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from ..mechanics.actuator_limits import actuator_limits
from ..mechanics.momentum_drift import initial_momentum
from .free_fall_simulation import GaitTrackingController, simulation_plant, start_simulation
from .plan_execution import ModelError

# A free-floating run's integrator accuracy (Drake's error control, relative).
WORLD_ACCURACY = 1e-5
# Motor torque noise: this many sinusoids per joint, at frequencies in this band [Hz].
NOISE_TONES, NOISE_BAND = 8, (1.0, 20.0)


class _Follower:
    """The schedule the controller follows (at one radian of phase per second: t is time), replaceable."""

    def __init__(self, schedule):
        self.schedule, self.n = schedule, schedule.n

    def __call__(self, t, derivative: int = 0):
        return self.schedule(t, derivative)


class TorqueNoise(LeafSystem):
    """tau (1 + e(t)) per joint: e a band-limited Gaussian-like noise of standard deviation ``sigma`` (per joint),
    a sum of ``NOISE_TONES`` sinusoids of random phases at frequencies drawn in ``NOISE_BAND`` [Hz] (seeded).
    Smooth in time, so the error-controlled integrator takes it in its stride."""

    def __init__(self, nv: int, sigma: np.ndarray, seed: int = 0):
        super().__init__()
        rng = np.random.default_rng(seed)
        self._sigma = np.asarray(sigma, float)
        self._omega = 2 * np.pi * rng.uniform(*NOISE_BAND, size=(nv, NOISE_TONES))
        self._phase = rng.uniform(0.0, 2 * np.pi, size=(nv, NOISE_TONES))
        self._in = self.DeclareVectorInputPort("tau", nv)
        self.DeclareVectorOutputPort("tau_noisy", nv, self._calc_tau)

    def factors(self, t: float) -> np.ndarray:
        tones = np.sin(self._omega * t + self._phase).sum(axis=1)
        return 1.0 + self._sigma * np.sqrt(2.0 / NOISE_TONES) * tones

    def _calc_tau(self, context, output):
        output.SetFromVector(self._in.Eval(context) * self.factors(context.get_time()))


class FreeFloatingWorld:
    """The robot floating free (see the module's doc), ready to follow schedules."""

    def __init__(self, system, error: Optional[ModelError] = None, base_angular_velocity=None,
                 torque_noise: float = 0.0, noise_seed: int = 0, accuracy: float = WORLD_ACCURACY, recording=None):
        if system.config.group != "SO3" or system.metric_kind != "inertial":
            raise ValueError(f"{system.name}: the free-floating world is for SO(3) systems with the momentum "
                             f"metric; its group is {system.config.group}, its metric {system.metric_kind}")
        self.system, self.error, self.recording = system, error or ModelError(), recording
        self.omega0 = np.zeros(3) if base_angular_velocity is None else np.asarray(base_angular_velocity, float)
        self.torque_noise, self.noise_seed, self._accuracy = float(torque_noise), int(noise_seed), accuracy
        self.max_tracking_error = 0.0

    def start(self, schedule) -> None:
        """Start at the schedule's first shape and velocity, the body frame turning at the given velocity."""
        system = self.system
        builder = DiagramBuilder()
        plant, scene_graph = simulation_plant(builder, system)
        plant.Finalize()
        self._follower = _Follower(schedule)
        control = builder.AddSystem(GaitTrackingController(plant, system, self._follower, 2 * np.pi))
        builder.Connect(plant.get_state_output_port(), control.state_input_port())
        if self.torque_noise > 0:
            effort, _ = actuator_limits(system)
            motors = np.isfinite(effort)  # the shape variables with a motor
            sigma = self.torque_noise * (np.abs(system.S_v[:, motors]).sum(axis=1) > 0)
            noise = builder.AddSystem(TorqueNoise(plant.num_velocities(), sigma, self.noise_seed))
            builder.Connect(control.get_output_port(0), noise.get_input_port(0))
            builder.Connect(noise.get_output_port(0), plant.get_applied_generalized_force_input_port())
        else:
            builder.Connect(control.get_output_port(0), plant.get_applied_generalized_force_input_port())
        sim, root, pctx = start_simulation(builder, plant, scene_graph, self._accuracy, self.recording)
        masses = self.error.masses
        if masses:
            bodies = [body for body, _ in system.constraint_frames_in(plant)]
            seen = set()
            for body, m in zip(bodies, masses):
                if body.index() in seen:
                    continue
                seen.add(body.index())
                M = body.default_spatial_inertia()
                scaled = SpatialInertia(m * M.get_mass(), M.get_com(), M.get_unit_inertia())
                body.SetSpatialInertiaInBodyFrame(pctx, scaled)
                body.SetSpatialInertiaInBodyFrame(control.plant_context, scaled)
        t0 = schedule.t0
        r0, rd0 = schedule(t0), schedule(t0, 1)
        plant.SetPositions(pctx, system.joint_positions(r0))
        plant.SetVelocities(pctx, initial_momentum(system, r0, rd0, self.omega0).v)
        root.SetTime(t0)
        self._plant, self._pctx, self._root, self._simulator, self._control = plant, pctx, root, sim, control
        self._body = plant.GetBodyByName(system.config.body_frame.body)
        self._R_BF = system.frame_F0.GetFixedPoseInBodyFrame().rotation().matrix()
        self._R_start = self._R_WF()

    def _R_WF(self) -> np.ndarray:
        return self._plant.EvalBodyPoseInWorld(self._pctx, self._body).rotation().matrix() @ self._R_BF

    def follow(self, schedule) -> None:
        """Follow ``schedule`` from now on (it should start at the current time and shape)."""
        self._follower.schedule = schedule

    @property
    def time(self) -> float:
        return float(self._root.get_time())

    def advance_to(self, t: float, samples: int = 8) -> None:
        """Run to time t, measuring the joints' tracking error at ``samples`` times on the way."""
        for s in np.linspace(self.time, t, samples + 1)[1:]:
            self._simulator.AdvanceTo(float(s))
            qd, _, _ = self._control.desired(self.time)
            q = self._plant.GetPositions(self._pctx)[self._control.joint_positions]
            self.max_tracking_error = max(self.max_tracking_error, float(np.abs(q - qd).max()))

    def commanded_shape(self) -> np.ndarray:
        return np.asarray(self._follower(self.time), float)

    def rotation(self) -> np.ndarray:
        """The body frame's orientation (3, 3) in the frame the run started in."""
        return self._R_start.T @ self._R_WF()

    def angular_momentum(self) -> np.ndarray:
        """The angular momentum about the centre of mass (3,) [kg m^2/s] in the frame the run started in."""
        plant, ctx = self._plant, self._pctx
        h = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, plant.CalcCenterOfMassPositionInWorld(ctx))
        return self._R_start.T @ h.rotational()

    def finish(self) -> None:
        if self.recording is not None:
            self.recording.finish(self._plant, self._pctx)
