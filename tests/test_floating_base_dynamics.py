"""The one floating-base inverse dynamics: against Drake's CalcInverseDynamics and momentum, float and AutoDiff."""

import numpy as np
import pytest
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.multibody.tree import MultibodyForces

from drake_geomp.mechanics import FreeBaseInverseDynamics

# Algebra on the same plant quantities: rounding only.
ALGEBRA = 1e-10
# Central differences in one variable at step STEP: O(STEP^2) of the curvature.
STEP = 1e-6
FINITE_DIFFERENCE = 1e-6


@pytest.fixture(scope="module")
def cassie(systems):
    s = systems("cassie_full")
    return s, FreeBaseInverseDynamics(s.plant), FreeBaseInverseDynamics(s.plant.ToAutoDiffXd())


def _state(system, seed):
    rng = np.random.default_rng(seed)
    lo, hi = system.shape_box
    r = rng.uniform(lo, hi) * 0.8 + 0.1 * (lo + hi)
    return r, rng.normal(size=system.n), rng.normal(size=system.n)


@pytest.mark.parametrize("seed", [0, 1])
def test_base_rows_vanish_and_joints_match_calc_inverse_dynamics(cassie, seed):
    """Drake's own inverse dynamics at the solved base acceleration: base rows zero, joint rows equal."""
    system, dut, _ = cassie
    r, r1, r2 = _state(system, seed)
    j = dut.joints
    q, v_j, a_j = system.joint_positions(r), (system.S_v @ r1)[j], (system.S_v @ r2)[j]
    rng = np.random.default_rng(seed + 10)
    tau_ext = rng.normal(size=system.plant.num_velocities())
    motion = dut(q, v_j, a_j, tau_ext=tau_ext)
    plant = system.plant
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    plant.SetVelocities(ctx, motion.v)
    forces = MultibodyForces(plant)
    forces.mutable_generalized_forces()[:] = tau_ext
    expected = plant.CalcInverseDynamics(ctx, motion.a, forces)
    scale = np.abs(expected).max()
    assert np.abs(expected[dut.base]).max() < ALGEBRA * scale  # the base is free
    expected[dut.base] = 0.0
    assert np.allclose(motion.tau, expected, atol=ALGEBRA * scale)
    assert np.allclose(motion.v[j], v_j) and np.allclose(motion.a[j], a_j)


def test_zero_momentum_base_velocity(cassie):
    """With no base velocity given, the robot's spatial momentum (Drake's) is zero."""
    system, dut, _ = cassie
    r, r1, r2 = _state(system, 2)
    j = dut.joints
    motion = dut(system.joint_positions(r), (system.S_v @ r1)[j], (system.S_v @ r2)[j])
    plant = system.plant
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, system.joint_positions(r))
    plant.SetVelocities(ctx, motion.v)
    h = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, plant.CalcCenterOfMassPositionInWorld(ctx)).get_coeffs()
    ctx_probe = plant.CreateDefaultContext()
    plant.SetPositions(ctx_probe, system.joint_positions(r))
    plant.SetVelocities(ctx_probe, system.S_v @ r1)
    h_joints = plant.CalcSpatialMomentumInWorldAboutPoint(ctx_probe, plant.CalcCenterOfMassPositionInWorld(ctx_probe))
    assert np.abs(h).max() < ALGEBRA * np.abs(h_joints.get_coeffs()).max()
    # ... and it is the reconstruction's base velocity.
    assert np.allclose(motion.v, system.plant_velocities(r, r1), atol=1e-9)


def test_autodiff_is_the_float_path_with_its_derivative(cassie):
    """The AutoDiff plant gives the float values, and derivatives that central differences confirm."""
    system, dut, dut_ad = cassie
    r, r1, r2 = _state(system, 3)
    j = dut.joints
    n = system.n

    def joint_forces(rr, rr1, rr2):
        return dut(system.joint_positions(rr), (system.S_v @ rr1)[j], (system.S_v @ rr2)[j]).tau

    q, v, a = system.joint_positions(r), (system.S_v @ r1)[j], (system.S_v @ r2)[j]
    zq, zv = np.zeros((len(q), n)), np.zeros((len(j), n))
    tau_ad = dut_ad(InitializeAutoDiff(q, np.hstack([system.S_q, zq, zq])).reshape(-1),
                    InitializeAutoDiff(v, np.hstack([zv, system.S_v[j], zv])).reshape(-1),
                    InitializeAutoDiff(a, np.hstack([zv, zv, system.S_v[j]])).reshape(-1)).tau
    value, grad = ExtractValue(tau_ad).reshape(-1), ExtractGradient(tau_ad)
    tau = joint_forces(r, r1, r2)
    assert np.allclose(value, tau, atol=ALGEBRA * np.abs(tau).max())
    for k in (3, n + 3, 2 * n + 8):  # a knee position, a knee rate, a right-knee acceleration
        e = np.zeros(3 * n)
        e[k] = STEP
        plus = joint_forces(r + e[:n], r1 + e[n:2 * n], r2 + e[2 * n:])
        minus = joint_forces(r - e[:n], r1 - e[n:2 * n], r2 - e[2 * n:])
        fd = (plus - minus) / (2 * STEP)
        assert np.allclose(grad[:, k], fd, atol=FINITE_DIFFERENCE * max(np.abs(fd).max(), 1.0))
