"""The reconstruction equation as Drake systems: g_dot = g hat(xi), xi = -A(r) r_dot.

``ReconstructionSystem`` is a LeafSystem with inputs ``r`` and ``r_dot`` and
continuous state g: (x, y, theta) for SE(2), a unit quaternion (w, x, y, z)
for SO(3). Outputs: ``g`` (the state) and ``xi`` (the body velocity).
``GaitSource`` outputs a Fourier gait's r(t) and r_dot(t) exactly.
``simulate_gait`` wires both in a Diagram and runs it with Drake's
error-controlled integrator: the exact displacement of the paper.

The systems only evaluate; they never optimise.
"""

from __future__ import annotations

import dataclasses as dc
import time

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import BasicVector, ContinuousStateIndex, DiagramBuilder, EventStatus, LeafSystem
from pydrake.systems.primitives import VectorLogSink

from ..geometry.lie_groups import SE2, SO3, nearest_branch
from ..mechanics.momentum_drift import check_conserved_momentum, drift_velocity

# Relative accuracy asked of the error-controlled integrator; its global
# error on one period is ~1e-10 for the shipped systems.
EXACT_ACCURACY = 1e-11
EXACT_INTEGRATOR = "runge_kutta5"


class ReconstructionSystem(LeafSystem):
    """g_dot = g hat(xi) with xi = -A(r) r_dot; A from a LocomotionSystem.

    ``momentum`` (3,), SO(3) only: the angular momentum pi about the centre
    of mass in the frame g is measured in (constant there); xi then gains
    the drift I_loc(r)^-1 R^T pi (``mechanics.momentum_drift``) and depends
    on the state.
    """

    def __init__(self, system, momentum=None):
        super().__init__()
        self._system = system
        self._planar = system.planar
        self._momentum = None
        if momentum is not None:
            check_conserved_momentum(system, "a momentum")
            self._momentum = np.asarray(momentum, float).reshape(3)
        n = system.n
        self._r_port = self.DeclareVectorInputPort("r", n)
        self._r_dot_port = self.DeclareVectorInputPort("r_dot", n)
        initial = np.zeros(3) if self._planar else np.array([1.0, 0.0, 0.0, 0.0])
        self.DeclareContinuousState(BasicVector(initial))
        self._g_port = self.DeclareStateOutputPort("g", ContinuousStateIndex(0))
        self._xi_port = self.DeclareVectorOutputPort(
            "xi", 3, self._calc_xi,
            prerequisites_of_calc={self._r_port.ticket(), self._r_dot_port.ticket()}
            | ({self.all_state_ticket()} if self._momentum is not None else set()))

    def r_input_port(self):
        return self._r_port

    def r_dot_input_port(self):
        return self._r_dot_port

    def g_output_port(self):
        return self._g_port

    def xi_output_port(self):
        return self._xi_port

    def _xi(self, context):
        r = self._r_port.Eval(context)
        r_dot = self._r_dot_port.Eval(context)
        A = self._system.local_connection(r)
        if self._momentum is None:
            return -A @ r_dot
        R = state_to_group(context.get_continuous_state_vector().CopyToVector(), False)
        return -A @ r_dot + drift_velocity(self._system, r, R, self._momentum)

    def _calc_xi(self, context, output):
        output.SetFromVector(self._xi(context))

    def DoCalcTimeDerivatives(self, context, derivatives):
        g = context.get_continuous_state_vector().CopyToVector()
        xi = self._xi(context)
        derivatives.get_mutable_vector().SetFromVector(state_derivative(g, xi, self._planar))


def state_derivative(g, xi, planar: bool) -> np.ndarray:
    """d/dt of the state for body velocity xi: SE(2) coords or a quaternion."""
    if planar:
        c, s = np.cos(g[2]), np.sin(g[2])
        return np.array([c * xi[0] - s * xi[1], s * xi[0] + c * xi[1], xi[2]])
    w, x, y, z = g
    wx, wy, wz = xi
    # q_dot = 1/2 q (0, omega), body angular velocity omega. Not Drake's
    # CalculateQuaternionDtFromAngularVelocityExpressedInB: it needs a unit
    # Quaternion, and the integrator's stages step off the unit sphere.
    return 0.5 * np.array([
        -x * wx - y * wy - z * wz,
        w * wx + y * wz - z * wy,
        w * wy - x * wz + z * wx,
        w * wz + x * wy - y * wx,
    ])


class GaitSource(LeafSystem):
    """Outputs r(t) and r_dot(t) of a gait run at ``rate`` radians of phase per second."""

    def __init__(self, gait, rate: float = 1.0):
        super().__init__()
        self._gait = gait
        self._rate = float(rate)
        self.DeclareVectorOutputPort("r", gait.n, self._calc_r, prerequisites_of_calc={self.time_ticket()})
        self.DeclareVectorOutputPort("r_dot", gait.n, self._calc_r_dot, prerequisites_of_calc={self.time_ticket()})

    def _calc_r(self, context, output):
        output.SetFromVector(self._gait(self._rate * context.get_time()))

    def _calc_r_dot(self, context, output):
        output.SetFromVector(self._rate * self._gait(self._rate * context.get_time(), 1))


def state_to_group(g, planar: bool) -> np.ndarray:
    """The group element (3x3 matrix) of a ReconstructionSystem state."""
    if planar:
        return SE2.from_coords(g)
    q = np.asarray(g, float)
    return Quaternion(q / np.linalg.norm(q)).rotation()


def group_to_state(G, planar: bool) -> np.ndarray:
    if planar:
        return SE2.to_coords(G)
    q = RotationMatrix(np.asarray(G, float)).ToQuaternion()
    return np.array([q.w(), q.x(), q.y(), q.z()])


def state_to_coords(g, planar: bool) -> np.ndarray:
    """Coordinates of a state integrated from the identity, without wrap.

    SE(2): the state's theta is the integral of the angular velocity. SO(3):
    the quaternion integrated continuously from (1, 0, 0, 0) is
    (cos(t/2), sin(t/2) u) with t the rotation followed through the cycle, so
    t = 2 atan2(|v|, w) goes past pi when the body turns more than half a turn.
    """
    if planar:
        return np.asarray(g, float).copy()
    w, v = g[0], np.asarray(g[1:], float)
    s = np.linalg.norm(v)
    if s < 1e-300:
        return np.zeros(3)
    return 2 * np.arctan2(s, w) * v / s


@dc.dataclass
class SimulationResult:
    """Times (T,), states (T, state size), final group element g (3, 3), its unwrapped coordinates (3,)."""

    times: np.ndarray
    states: np.ndarray
    g_final: np.ndarray
    coords: np.ndarray


def build_diagram(system, gait, log_period: float = 0.0, momentum=None, rate: float = 1.0):
    """Diagram: GaitSource (``rate`` rad of phase per s) -> ReconstructionSystem (-> log of g)."""
    builder = DiagramBuilder()
    source = builder.AddSystem(GaitSource(gait, rate))
    dut = builder.AddSystem(ReconstructionSystem(system, momentum))
    builder.Connect(source.GetOutputPort("r"), dut.r_input_port())
    builder.Connect(source.GetOutputPort("r_dot"), dut.r_dot_input_port())
    logger = None
    if log_period > 0:
        logger = builder.AddSystem(VectorLogSink(dut.g_output_port().size(), log_period))
        builder.Connect(dut.g_output_port(), logger.get_input_port())
    return builder.Build(), dut, logger


class SimulationStopped(RuntimeError):
    """The simulation ran past its wall-time budget, or was asked to stop, before the end of the gait."""


def simulate_gait(system, gait, periods: float = 1.0, g0=None, accuracy: float = EXACT_ACCURACY,
                  log_samples: int = 0, budget: float | None = None, stop=None, momentum=None,
                  period: float = 2 * np.pi) -> SimulationResult:
    """Integrate the reconstruction equation over ``periods`` gait cycles.

    Error-controlled (Drake's RK5 with ``accuracy``). ``g0`` is the initial
    group element (default identity). ``log_samples`` > 0 records g at that
    many evenly spaced times per period. ``budget`` [s of wall time] and
    ``stop`` (anything true when work should stop, e.g. a StopRequest) bound
    the run: past either it raises SimulationStopped (a gait that runs near
    a singular shape can otherwise make the error control crawl).

    ``momentum`` (3,), SO(3): the angular momentum about the centre of mass
    in the frame g is measured in (``ReconstructionSystem``); the motion then
    depends on time, not only on the shape path: one cycle lasts ``period``
    [s] (default 2 pi: one radian of phase per second, what the connection
    alone does not notice).
    """
    if not period > 0 or not np.isfinite(period):
        raise ValueError(f"period must be a positive number of seconds, got {period!r}")
    T = period * periods
    log_period = (period / log_samples) if log_samples else 0.0
    diagram, dut, logger = build_diagram(system, gait, log_period, momentum, 2 * np.pi / period)
    simulator = Simulator(diagram)
    ApplySimulatorConfig(SimulatorConfig(integration_scheme=EXACT_INTEGRATOR, max_step_size=0.1, accuracy=accuracy,
                                         use_error_control=True), simulator)
    context = simulator.get_mutable_context()
    if g0 is not None:
        dut_context = dut.GetMyMutableContextFromRoot(context)
        dut_context.SetContinuousState(group_to_state(g0, system.planar))
    if budget is not None or stop is not None:
        deadline = None if budget is None else time.perf_counter() + budget

        def monitor(_context):
            if (deadline is not None and time.perf_counter() > deadline) or stop:
                return EventStatus.ReachedTermination(dut, "stopped")
            return EventStatus.Succeeded()

        simulator.set_monitor(monitor)
    simulator.Initialize()
    try:
        simulator.AdvanceTo(T)
    except RuntimeError as e:  # the error control gave up (a step below its minimum)
        raise SimulationStopped(f"Drake's simulator could not integrate the gait ({' '.join(str(e).split())[:160]})") from None
    if context.get_time() < T * (1 - 1e-12):
        reason = "it was asked to stop" if stop else f"its budget of {budget:g} s ran out"
        raise SimulationStopped(f"Drake's simulator reached t = {context.get_time():.4g} of {T:.4g} before {reason}")
    state = dut.GetMyContextFromRoot(context).get_continuous_state_vector().CopyToVector()
    if logger is not None:
        log = logger.FindLog(context)
        times, states = log.sample_times(), log.data().T
    else:
        times, states = np.array([T]), state[None]
    coords = state_to_coords(state, system.planar) if g0 is None else group_coords(system, state_to_group(
        state, system.planar))
    return SimulationResult(times, states, state_to_group(state, system.planar), coords)


def group_coords(system, G, near=None) -> np.ndarray:
    """Reported coordinates of a group element: (x, y, theta) or the rotation vector.

    ``near``: the branch nearest these coordinates (a net turn is measured
    without wrap; ``lie_groups.nearest_branch``); else theta in (-pi, pi]
    and a rotation angle in [0, pi].
    """
    coords = SE2.to_coords(G) if system.planar else SO3.log(G)
    return coords if near is None else nearest_branch(system.group, coords, near)
