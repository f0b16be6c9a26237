"""The simulation's own error from halved steps: observed order, each run's error, Richardson's extrapolation."""

import numpy as np
import pytest

from drake_geomp.analysis import attributed_to, rotation_distance, step_halving
from drake_geomp.geometry import SO3

# Closed-form algebra on a few numbers.
ALGEBRA_TOL = 1e-12


def test_first_order_runs_give_their_error_and_limit():
    # x(h) = x0 + c h + d h^2: first order, with a second-order term the estimates must see through.
    x0, c, d = np.array([1.0, -2.0, 0.5]), np.array([3.0, 1.0, -2.0]), np.array([40.0, -10.0, 5.0])
    steps = [4e-3, 2e-3, 1e-3]
    runs = [x0 + c * h + d * h**2 for h in steps]
    est = step_halving(runs, steps)
    assert est.order == pytest.approx(1.0, abs=0.05)
    true_errors = [np.linalg.norm(r - x0) for r in runs]
    np.testing.assert_allclose(est.errors, true_errors, rtol=0.1)
    # Richardson removes the first-order term: what is left is O(h^2), far below the finest run's error.
    assert np.linalg.norm(est.extrapolated - x0) < 0.05 * true_errors[-1]
    # The uncertainty it states (the change from the coarser pair of steps) covers what is left.
    assert np.linalg.norm(est.extrapolated - x0) <= est.extrapolation_uncertainty < 0.5 * true_errors[-1]


def test_second_order_runs_are_seen_as_such():
    steps = [0.1, 0.05, 0.025, 0.0125]
    runs = [np.array([2.0 + 7.0 * h**2]) for h in steps]
    est = step_halving(runs, steps)
    assert est.order == pytest.approx(2.0, abs=ALGEBRA_TOL)
    np.testing.assert_allclose(est.extrapolated, [2.0], atol=ALGEBRA_TOL)
    np.testing.assert_allclose(est.errors, [7.0 * h**2 for h in steps], rtol=ALGEBRA_TOL)


def test_steps_must_halve():
    with pytest.raises(ValueError, match="half"):
        step_halving([np.zeros(1)] * 3, [1e-3, 4e-4, 2e-4])
    with pytest.raises(ValueError, match="two or more"):
        step_halving([np.zeros(1)], [1e-3])


def test_rotation_distance_is_the_angle_between_rotations():
    axis = np.array([0.3, -0.4, 0.5]) / np.linalg.norm([0.3, -0.4, 0.5])
    assert rotation_distance(1.2 * axis, 0.7 * axis) == pytest.approx(0.5, abs=ALGEBRA_TOL)
    a, b = np.array([0.2, 1.1, -0.3]), np.array([0.25, 1.05, -0.28])
    R = SO3.exp(a).T @ SO3.exp(b)
    assert rotation_distance(a, b) == pytest.approx(np.arccos((np.trace(R) - 1) / 2), abs=1e-9)


def test_a_difference_is_physics_only_beyond_the_error():
    assert attributed_to(2e-3, 1e-3) == "physics"
    assert attributed_to(1e-3, 1e-3) != "physics" and attributed_to(5e-4, 1e-3) != "physics"
