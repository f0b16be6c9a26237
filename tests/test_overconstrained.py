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


def test_rolling_slip_is_the_share_of_the_shape_velocity_the_wheels_cannot_roll(systems):
    """diff_drive_3wheel in closed form (its middle wheel must roll at the outer wheels' mean rate: the
    unrollable direction is n = (1, -2, 1) / sqrt 6); a gait that keeps it rolling has none, and check_gait
    names the slip of one that does not."""
    from drake_geomp.analysis import check_gait, overconstrained, rolling_slip
    from drake_geomp.geometry import Gait
    from drake_geomp.geometry.gait import uniform_phases

    dut = systems("diff_drive_3wheel")
    assert overconstrained(dut) and not overconstrained(systems("kinematic_snake_3"))
    a, b = np.array([[0.4], [0.0], [0.1]]), np.array([[0.1], [0.0], [0.5]])
    rolling = Gait(dut.name, np.zeros(3), a.copy(), b.copy())
    rolling.a[1], rolling.b[1] = (a[0] + a[2]) / 2, (b[0] + b[2]) / 2  # the middle wheel at the mean
    assert rolling_slip(dut, rolling)[0] < 1e-12
    assert not any("slip" in v for v in check_gait(dut, rolling).violations)
    slipping = Gait(dut.name, np.zeros(3), a, b)
    phases = uniform_phases(256)
    r_dot = slipping(phases, 1)
    normal = np.array([1.0, -2.0, 1.0]) / np.sqrt(6.0)
    share = np.abs(r_dot @ normal) / np.linalg.norm(r_dot, axis=1)
    slip, phase = rolling_slip(dut, slipping)
    assert slip == pytest.approx(share.max(), rel=1e-9) and phase == pytest.approx(phases[np.argmax(share)])
    report = check_gait(dut, slipping)
    assert not report.feasible and report.rolling_slip == pytest.approx(slip)
    assert any(v.startswith("wheels slip") and f"{slip:.1%}" in v for v in report.violations)


@pytest.mark.slow
def test_a_slipping_gait_runs_in_drake_as_the_unprojected_connection_says(systems):
    """Why a slipping gait cannot be planned with: the connection projects the unrollable part of the shape
    velocity away, while the Drake world (the wheels as stiff dampers, eps -> 0) slips and moves as the
    least-squares connection A_full says, somewhere else."""
    from drake_geomp.analysis import rolling_slip
    from drake_geomp.geometry import SE2
    from drake_geomp.geometry.gait import uniform_phases
    from drake_geomp.optimization.gait_library import reference_gait
    from drake_geomp.planning.plan_model import Plan, piece_motion
    from drake_geomp.planning.shape_paths import Piece
    from drake_geomp.simulation import PlanarWorld

    dut = systems("kinematic_snake_5")
    gait = reference_gait(dut)
    assert rolling_slip(dut, gait)[0] > 0.5
    N = 2000
    phases = uniform_phases(N)
    data = dut.evaluate(gait(phases), derivatives=False)
    r_dot = gait(phases, 1)

    def integrated(A):  # the reconstruction g_dot = g xi, xi = -A r_dot, by the midpoint rule's exponentials
        g = np.eye(3)
        for k in range(N):
            g = g @ SE2.exp(-A[k] @ r_dot[k] * (2 * np.pi / N))
        return g

    projected, unprojected = integrated(data.A), integrated(data.A_full)
    piece = Piece(gait, 1.0, 1)
    predicted = piece_motion(dut, piece).displacement
    np.testing.assert_allclose(SE2.to_coords(projected), SE2.to_coords(predicted), atol=1e-5)
    world = PlanarWorld(dut, eps=1e-4)
    world.start(Plan(dut.name, predicted, [piece], gait(np.array([0.0]))[0]).schedule)
    world.advance_to(1.0)
    ran = SE2.to_coords(world.pose())
    assert np.abs(ran - SE2.to_coords(unprojected)).max() < 5e-3
    assert np.abs(ran - SE2.to_coords(projected)).max() > 0.1


def test_every_shipped_system_is_overconstrained_exactly_when_a_random_gait_slips(systems):
    """Over every shipped system and random gaits about its reference gait: robots without wheels have no
    rolling slip at all; a wheeled one's random gaits slip exactly when it is overconstrained (a chosen gait
    may still roll: diff_drive_3wheel's reference gait keeps its middle wheel at the mean)."""
    from drake_geomp.analysis import overconstrained, rolling_slip
    from drake_geomp.geometry import Gait
    from drake_geomp.mechanics import shipped_system_names
    from drake_geomp.optimization.gait_library import reference_gait

    rng = np.random.default_rng(12)
    seen = set()
    for name in shipped_system_names():
        dut = systems(name)
        ref = reference_gait(dut)
        for _ in range(2):
            gait = Gait(dut.name, ref.a0, ref.a + rng.normal(scale=0.05, size=ref.a.shape),
                        ref.b + rng.normal(scale=0.05, size=ref.b.shape))
            slip = rolling_slip(dut, gait)
            if dut.metric_kind != "kinematic":
                assert slip is None and not overconstrained(dut), name
                continue
            seen.add(overconstrained(dut))
            assert overconstrained(dut) == (slip[0] > 1e-6), (name, slip)
    assert seen == {True, False}  # both kinds of wheeled robot are shipped
