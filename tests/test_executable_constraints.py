"""Executable-gait constraints of the optimisation: values against the check, gradients against finite differences."""

import numpy as np
import pytest

from drake_geomp.analysis import FreeFallDynamics, check_gait
from drake_geomp.geometry import FourierParametrization, Gait, uniform_phases
from drake_geomp.optimization import ExecutableOptions, GaitOptimizationOptions, reference_gait, verify_gait
from drake_geomp.optimization.executable_constraints import FreeFallTorques, collision_block, speed_block, torque_block

CASSIE_GAIT = "results/gaits/cassie_full.json"


@pytest.fixture(scope="module")
def cassie(systems):
    system = systems("cassie_full")
    gait = Gait.load(CASSIE_GAIT)
    param = FourierParametrization(system.n, gait.order, system.symmetry_pairs)
    return system, gait, param, param.decision_variables(gait), FreeFallTorques(system)


def _fd_jacobian(block, z, h):
    cols = [(block.evaluate(z + h * e)[0] - block.evaluate(z - h * e)[0]) / (2 * h) for e in np.eye(len(z))]
    return np.array(cols).T


def test_torques_agree_with_drake_inverse_dynamics(cassie):
    """AutoDiff M a + C (the constraint) vs CalcInverseDynamics with the base from the reconstruction (the check)."""
    system, gait, _, _, torques = cassie
    phases = uniform_phases(5)
    _, tau_check = FreeFallDynamics(system).generalized_forces(gait, phases)
    for t, expected in zip(phases, tau_check):
        tau, _ = torques(gait(t), gait(t, 1), gait(t, 2), gradient=False)
        np.testing.assert_allclose(tau, expected, atol=1e-6 * np.abs(expected).max())


def test_torque_block_gradient_is_the_finite_difference(cassie):
    system, _, param, z, torques = cassie
    block = torque_block(system, param, 3, 0.8, torques)
    values, jac = block.evaluate(z)
    fd = _fd_jacobian(block, z, 1e-6)
    np.testing.assert_allclose(jac, fd, atol=1e-6 * np.abs(fd).max())
    assert np.abs(values).max() < 1  # this gait needs a few % of its torque limits at 0.8 s


def test_collision_block_gradient_and_value(cassie):
    system, gait, param, z, _ = cassie
    block = collision_block(system, param, 6, 0.0)
    values, jac = block.evaluate(z)
    fd = _fd_jacobian(block, z, 1e-5)
    # Drake solves a pair of capsules iteratively: their witness points, so the
    # gradient, are good to ~0.3 % (a sphere's or box's pair to round-off).
    np.testing.assert_allclose(jac, fd, atol=5e-3 * np.abs(fd).max())
    assert np.abs(jac).max() > 1e-2
    expected = check_gait(system, gait, distance_samples=6)
    assert values.min() >= expected.min_distance - 1e-9  # the check refines between the samples


def test_speed_block_is_the_joint_speed(cassie):
    system, gait, param, z, _ = cassie
    period = 1.3
    block = speed_block(system, param, 7, period)
    values, _ = block.evaluate(z)
    qd = (2 * np.pi / period) * gait(uniform_phases(7), 1) @ system.S_v.T
    assert np.abs(values).max() == pytest.approx(np.abs(qd[:, np.abs(system.S_v).sum(axis=1) > 0]).max())


def test_verify_gait_names_collision_and_speed(cassie):
    system, gait, _, _, _ = cassie
    options = GaitOptimizationOptions(executable=ExecutableOptions(collision_free=True, period=1.0))
    k = system.direction_index
    _, _, _, violations = verify_gait(system, gait, k, options)
    names = {v.constraint for v in violations}
    assert {"self-collision", "speed limits"} <= names
    collision = next(v for v in violations if v.constraint == "self-collision")
    # The constraint samples collision_samples phases; the check refines between samples, so it finds at most
    # the same distance. (How much deeper depends on the gait: this optimum's shin capsules cross, where the
    # depth of deep penetration varies sharply with the phase.)
    refined = check_gait(system, gait).min_distance
    assert refined - 1e-9 <= collision.value < 0


@pytest.mark.slow
def test_saturated_run_matches_the_prediction(systems):
    """The reduced Cassie's reference gait on its own clipped motors turns as the reconstruction says."""
    from drake_geomp.simulation import simulate_saturated

    system = systems("cassie_reduced")
    result = simulate_saturated(system, reference_gait(system), period=2.0, periods=1)
    assert result.relative_error < 1e-2 and result.max_tracking_error < 1e-2
    assert result.max_torque_ratio < 1 and result.clipped_fraction == 0
    assert np.linalg.norm(result.rotation_predicted) > 0.1
