"""Kinematic systems: singular Pfaffians and the appendix's feasible projection."""

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable

from drake_geomp.errors import SingularConnectionError
from drake_geomp.mechanics.local_metrics import PLANAR_INDICES

CONSTRAINT_TOL = 1e-12


def constraint_velocities(system, r, r_dot):
    """Each constraint frame's constrained velocity components, from Drake directly.

    The plant's floating base is given the body velocity xi = -A r_dot of the
    body frame, and each frame's material velocity is read in world.
    """
    plant, ctx = system.plant, system.context
    v = system.plant_velocities(r, r_dot)
    kV = JacobianWrtVariable.kV
    W = plant.world_frame()
    out = []
    for i, (fc, moving, carrier, frame) in enumerate(system.constraint_frames):
        p_BC = plant.CalcRelativeTransform(ctx, moving.body_frame(), frame).translation()
        J = plant.CalcJacobianSpatialVelocity(ctx, kV, moving.body_frame(), p_BC, W, frame)
        V = (J @ v)[PLANAR_INDICES]
        out.append(system.W[i] @ V)
    return np.concatenate(out)


def test_three_link_snake_is_singular_when_straight(systems):
    dut = systems("kinematic_snake_3")
    with pytest.raises(SingularConnectionError, match=r"shape point \[0\.0, 0\.0\].*condition number"):
        dut.local_connection([0.0, 0.0])
    # Also singular when the wheel axles meet at one point (a circular arc).
    with pytest.raises(SingularConnectionError):
        dut.local_connection([0.4, 0.4])


def test_three_link_snake_satisfies_every_constraint(systems):
    dut = systems("kinematic_snake_3")
    rng = np.random.default_rng(0)
    r = np.array([0.5, -0.3])
    for _ in range(3):
        v = constraint_velocities(dut, r, rng.normal(size=2))
        np.testing.assert_allclose(v, 0.0, atol=CONSTRAINT_TOL)


@pytest.mark.parametrize("name, feasible_rank", [("kinematic_snake_5", 2), ("diff_drive_3wheel", 2)])
def test_overconstrained_projection_keeps_exactly_the_feasible_directions(systems, name, feasible_rank):
    dut = systems(name)
    rng = np.random.default_rng(1)
    r = rng.uniform(-0.6, 0.6, size=dut.n) + (0.3 if name.startswith("kinematic") else 0.0)
    data = dut.evaluate(r, derivatives=False)
    Pi = data.feasible_projector[0]
    np.testing.assert_allclose(Pi @ Pi, Pi, atol=1e-12)
    assert round(np.trace(Pi)) == feasible_rank
    for _ in range(3):
        r_dot = rng.normal(size=dut.n)
        feasible = Pi @ r_dot
        np.testing.assert_allclose(constraint_velocities(dut, r, feasible), 0.0, atol=CONSTRAINT_TOL)
        # A shape velocity outside the feasible directions violates some constraint.
        infeasible = r_dot - feasible
        assert np.linalg.norm(constraint_velocities(dut, r, infeasible)) > 1e-3 * np.linalg.norm(infeasible)


def test_diff_drive_middle_wheel_must_roll_at_the_mean_rate(systems):
    dut = systems("diff_drive_3wheel")
    Pi = dut.evaluate([0.1, 0.2, 0.3], derivatives=False).feasible_projector[0]
    # (phi_left, phi_middle, phi_right): feasible iff phi_middle = mean of the others.
    normal = np.array([1.0, -2.0, 1.0]) / np.sqrt(6.0)
    np.testing.assert_allclose(Pi, np.eye(3) - np.outer(normal, normal), atol=1e-12)
    # Rolling both outer wheels forward at the same rate drives straight ahead.
    A = dut.local_connection([0.1, 0.2, 0.3])
    xi = -A @ np.array([1.0, 1.0, 1.0])
    np.testing.assert_allclose(xi, [0.05, 0.0, 0.0], atol=1e-12)
