"""Momentum drift of free-floating systems: the locked inertia, the initial momentum, the reconstruction with
drift against Drake's free fall, pi = 0 against the connection alone, and the command line's option."""

import contextlib
import io
import json

import numpy as np
import pytest
from conftest import ALGEBRA_TOL
from pydrake.multibody.tree import BodyIndex, JacobianWrtVariable

from drake_geomp.errors import UserError
from drake_geomp.geometry import SO3
from drake_geomp.mechanics import drift_velocity, initial_momentum, locked_inertia
from drake_geomp.mechanics.momentum_drift import body_velocity, check_conserved_momentum, momentum_of
from drake_geomp.optimization import reference_gait
from drake_geomp.simulation import build_diagram, simulate_free_fall, simulate_gait
from drake_geomp.simulation.reconstruction import group_to_state

# The free fall's integrator accuracy is 1e-8, the reconstruction's 1e-11; both measured at ~1e-9 rad or less.
ROTATION_TOL = 1e-6
FREE_FLOATING = ["cassie_reduced", "space_snake_20"]


def gait_of(system):
    return reference_gait(system, 0.3) if system.name.startswith("cassie") else reference_gait(system)


def random_state(system, seed):
    """A shape inside the limits, a shape velocity and a base angular velocity."""
    rng = np.random.default_rng(seed)
    lo, hi = system.shape_box
    return (0.5 * (lo + hi) + 0.3 * (hi - lo) * rng.uniform(-1, 1, system.n), rng.normal(size=system.n),
            rng.normal(size=3))


def parallel_axis_inertia(system, r):
    """Sum over bodies of each one's inertia about its own CoM plus m (|c|^2 1 - c c^T), in the body frame."""
    plant, ctx = system.plant, system.context
    plant.SetPositions(ctx, system.joint_positions(r))
    com = plant.CalcCenterOfMassPositionInWorld(ctx)
    total = np.zeros((3, 3))
    for i in range(1, plant.num_bodies()):
        body = plant.get_body(BodyIndex(i))
        X_WB = plant.EvalBodyPoseInWorld(ctx, body)
        p_BBcm = body.CalcCenterOfMassInBodyFrame(ctx)
        I_B = body.CalcSpatialInertiaInBodyFrame(ctx).Shift(p_BBcm).CalcRotationalInertia().CopyToFullMatrix3()
        R, c = X_WB.rotation().matrix(), X_WB @ p_BBcm - com
        total += R @ I_B @ R.T + body.get_mass(ctx) * (c @ c * np.eye(3) - np.outer(c, c))
    R_WF = plant.CalcRelativeTransform(ctx, plant.world_frame(), system.frame_F0).rotation().matrix()
    return R_WF.T @ total @ R_WF


@pytest.mark.parametrize("name", FREE_FLOATING + ["cassie_full_rotors"])
def test_locked_inertia_is_every_bodys_inertia_about_the_centre_of_mass(systems, name):
    dut = systems(name)
    for seed in range(3):
        r = random_state(dut, seed)[0]
        inertia = locked_inertia(dut, r)
        expected = parallel_axis_inertia(dut, r)
        np.testing.assert_allclose(inertia, expected, atol=ALGEBRA_TOL * np.abs(expected).max())
        assert np.linalg.eigvalsh(inertia)[0] > 0


@pytest.mark.parametrize("name", FREE_FLOATING + ["cassie_full_rotors"])
def test_drakes_momentum_of_the_start_is_the_locked_inertia_times_omega_plus_a_r_dot(systems, name):
    """pi = I_loc (omega + A r_dot): Drake's CalcSpatialMomentumInWorldAboutPoint against the closed form."""
    dut = systems(name)
    plant, ctx = dut.plant, dut.context
    for seed in range(3):
        r, r_dot, omega = random_state(dut, seed)
        start = initial_momentum(dut, r, r_dot, omega)
        expected = momentum_of(dut, r, r_dot, omega)
        np.testing.assert_allclose(start.pi, expected, atol=1e-12 * max(1.0, np.abs(expected).max()))
        np.testing.assert_allclose(start.R_WF @ start.pi, start.pi_world, atol=1e-14)
        # The plant's velocities do what the start says: F turns at omega, the joints at S_v r_dot, the CoM is still.
        plant.SetPositions(ctx, dut.joint_positions(r))
        plant.SetVelocities(ctx, start.v)
        J = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, dut.frame_F0, np.zeros(3),
                                              plant.world_frame(), dut.frame_F0)
        np.testing.assert_allclose(J[:3] @ start.v, omega, atol=1e-12)
        assert np.abs(plant.CalcSpatialMomentumInWorldAboutPoint(ctx, np.zeros(3)).translational()).max() < 1e-12
        # Read back: the body velocity with that momentum at the start orientation (identity) is omega.
        np.testing.assert_allclose(body_velocity(dut, r, r_dot, np.eye(3), start.pi), omega, atol=1e-10)
        # A given linear velocity of the body frame moves the centre of mass and leaves pi as it was.
        u = np.array([0.2, -0.1, 0.3])
        moving = initial_momentum(dut, r, r_dot, omega, linear_velocity=u)
        np.testing.assert_allclose(moving.pi, expected, atol=1e-12 * max(1.0, np.abs(expected).max()))
        plant.SetVelocities(ctx, moving.v)
        J = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, dut.frame_F0, np.zeros(3),
                                              plant.world_frame(), dut.frame_F0)
        np.testing.assert_allclose(J @ moving.v, np.concatenate([omega, u]), atol=1e-12)
    plant.SetVelocities(ctx, np.zeros(plant.num_velocities()))


def test_the_connections_body_velocity_carries_no_momentum(systems):
    """omega = -A r_dot is the paper's zero-momentum motion: Drake measures pi = 0 there."""
    for name in FREE_FLOATING:
        dut = systems(name)
        r, r_dot, _ = random_state(dut, 7)
        start = initial_momentum(dut, r, r_dot, -dut.local_connection(r) @ r_dot)
        scale = np.abs(momentum_of(dut, r, r_dot, np.zeros(3))).max()
        assert scale > 1e-3  # the shape's own motion carries momentum, which the body's cancels
        assert np.abs(start.pi).max() < 1e-12 * scale


def test_the_drift_turns_with_the_body(systems):
    """Momentum fixed in the world is seen in the body frame as R^T pi: turning the body turns the drift."""
    dut = systems("cassie_reduced")
    r, _, omega = random_state(dut, 3)
    R = SO3.exp(np.array([0.3, -1.1, 0.7]))
    pi = np.array([0.2, -0.5, 0.4])
    np.testing.assert_allclose(locked_inertia(dut, r) @ drift_velocity(dut, r, R, R @ pi),
                               pi, atol=ALGEBRA_TOL)
    np.testing.assert_allclose(drift_velocity(dut, r, np.eye(3), pi), np.linalg.solve(parallel_axis_inertia(dut, r), pi),
                               rtol=1e-12)


def test_the_reconstructions_body_velocity_starts_at_the_initial_angular_velocity(systems):
    """The diagram's xi output at t = 0, the gait at a period of 2 s, is the omega the momentum was made from."""
    dut = systems("space_snake_20")
    gait, period, omega = gait_of(dut), 2.0, np.array([0.2, -0.3, 0.1])
    rate = 2 * np.pi / period
    pi = initial_momentum(dut, gait(0.0), rate * gait(0.0, 1), omega).pi
    diagram, reconstruction, _ = build_diagram(dut, gait, momentum=pi, rate=rate)
    context = diagram.CreateDefaultContext()
    xi = reconstruction.xi_output_port().Eval(reconstruction.GetMyContextFromRoot(context))
    np.testing.assert_allclose(xi, omega, atol=1e-10)
    # The drift follows the state: turned by R, the same momentum reads as R^T pi in the body.
    R = SO3.exp(np.array([0.4, 0.0, -0.9]))
    reconstruction.GetMyMutableContextFromRoot(context).SetContinuousState(group_to_state(R, False))
    xi = reconstruction.xi_output_port().Eval(reconstruction.GetMyContextFromRoot(context))
    r0 = gait(0.0)
    expected = -dut.local_connection(r0) @ (rate * gait(0.0, 1)) + np.linalg.solve(locked_inertia(dut, r0), R.T @ pi)
    np.testing.assert_allclose(xi, expected, atol=1e-10)


@pytest.mark.parametrize("name", FREE_FLOATING)
def test_zero_momentum_is_the_exact_displacement(systems, name):
    dut = systems(name)
    gait = gait_of(dut)
    exact = simulate_gait(dut, gait)
    assert np.linalg.norm(exact.coords) > 0.01
    # The same period: the drift term adds exactly zero.
    np.testing.assert_allclose(simulate_gait(dut, gait, momentum=np.zeros(3)).coords, exact.coords, atol=1e-10)
    # Another period: without momentum the motion does not depend on time (reparametrisation).
    np.testing.assert_allclose(simulate_gait(dut, gait, momentum=np.zeros(3), period=1.0).coords, exact.coords,
                               atol=1e-10)


def check_against_free_fall(dut, omega):
    gait = gait_of(dut)
    result = simulate_free_fall(dut, gait, periods=1, base_angular_velocity=omega)
    zero_momentum = simulate_gait(dut, gait).coords
    # The drift matters: its prediction is far from the zero-momentum one, and Drake agrees with it.
    assert np.linalg.norm(result.rotation_predicted - zero_momentum) > 0.1
    assert result.rotation_error < ROTATION_TOL
    assert result.relative_error < ROTATION_TOL
    assert result.max_tracking_error < 1e-6
    assert result.max_momentum < 1e-8  # the momentum stays what it was at the start
    # The momentum the free fall measured is the model's momentum of the same start.
    r0, rd0 = gait(0.0), 2 * np.pi * gait(0.0, 1)
    np.testing.assert_allclose(result.momentum, initial_momentum(dut, r0, rd0, omega).pi, atol=1e-12)
    return result


def test_cassie_drifts_as_drakes_free_fall_about_all_three_axes(systems):
    result = check_against_free_fall(systems("cassie_reduced"), np.array([0.3, -0.4, 0.6]))
    assert np.all(np.abs(result.momentum) > 0.01)


@pytest.mark.slow
@pytest.mark.parametrize("name", FREE_FLOATING)
@pytest.mark.parametrize("omega", [(0.5, 0, 0), (0, 0.5, 0), (0, 0, 0.5), (0.3, -0.4, 0.6)])
def test_drift_matches_drakes_free_fall(systems, name, omega):
    check_against_free_fall(systems(name), np.array(omega, float))


@pytest.mark.slow
def test_drift_with_rotors_matches_drakes_free_fall(systems):
    """The rotors are bodies of the plant: the locked inertia carries them, the connection their gyrostat."""
    check_against_free_fall(systems("cassie_full_rotors"), np.array([0.3, -0.4, 0.6]))


@pytest.mark.slow
def test_a_moving_centre_of_mass_turns_the_body_alike(systems):
    """Galilean invariance: the base's linear velocity changes neither the momentum nor the rotation."""
    dut = systems("cassie_reduced")
    omega = np.array([0.0, 0.5, 0.0])
    still = simulate_free_fall(dut, gait_of(dut), base_angular_velocity=omega)
    moving = simulate_free_fall(dut, gait_of(dut), base_angular_velocity=omega,
                                base_linear_velocity=np.array([0.4, -0.3, 0.2]))
    assert moving.rotation_error < ROTATION_TOL and moving.max_momentum < 1e-8
    np.testing.assert_allclose(moving.momentum, still.momentum, atol=1e-12)
    np.testing.assert_allclose(moving.rotation_simulated, still.rotation_simulated, atol=ROTATION_TOL)


def test_systems_without_conserved_momentum_refuse(systems):
    for name, why in [("swimmer_3", "drag"), ("kinematic_snake_3", "nonslip"), ("inertial_swimmer_3", "added-mass")]:
        with pytest.raises(UserError, match=why):
            check_conserved_momentum(systems(name))
    for name in FREE_FLOATING:
        check_conserved_momentum(systems(name))


# ------------------------------------------------------------------ command line
def run(argv):
    from drake_geomp.app import main

    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main([str(a) for a in argv])
    return code, stdout.getvalue(), stderr.getvalue()


@pytest.fixture(scope="module")
def cassie_gait_file(tmp_path_factory, systems):
    path = tmp_path_factory.mktemp("drift") / "cassie_gait.json"
    gait_of(systems("cassie_reduced")).save(path)
    return path


@pytest.mark.usefixtures("shipped_systems_loaded_once")
def test_displacement_command_reports_the_drift_and_the_momentum(systems, cassie_gait_file):
    dut = systems("cassie_reduced")
    gait = gait_of(dut)
    argv = ["displacement", "cassie_reduced", "--gait", cassie_gait_file, "--initial-angular-velocity", "0,0.5,0",
            "--period", "2"]
    code, out, err = run(argv + ["--json"])
    assert code == 0, err
    drift = json.loads(out)["drift"]
    rate = 2 * np.pi / 2.0
    pi = momentum_of(dut, gait(0.0), rate * gait(0.0, 1), np.array([0.0, 0.5, 0.0]))
    np.testing.assert_allclose(drift["momentum"], pi, atol=1e-12)
    assert drift["momentum_norm"] == pytest.approx(np.linalg.norm(pi), rel=1e-12)
    assert drift["period"] == 2.0
    expected = simulate_gait(dut, gait, momentum=pi, period=2.0).coords
    np.testing.assert_allclose(drift["exact"], expected, atol=1e-9)
    assert np.linalg.norm(np.asarray(drift["exact"]) - json.loads(out)["exact"]) > 0.1
    code, text, err = run(argv)
    assert code == 0, err
    assert "drift" in text and "momentum pi" in text and f"{np.linalg.norm(pi):.6g}" in text


@pytest.mark.usefixtures("shipped_systems_loaded_once")
def test_connection_command_shows_the_drift_beside_a(systems):
    dut = systems("space_snake_20")
    r = np.full(dut.n, 0.2)
    omega = np.array([0.1, -0.2, 0.3])
    argv = ["connection", "space_snake_20", "--shape", ",".join(map(str, r)),
            "--initial-angular-velocity", ",".join(map(str, omega))]
    code, out, err = run(argv + ["--json"])
    assert code == 0, err
    drift = json.loads(out)["drift"]
    inertia = parallel_axis_inertia(dut, r)
    scale = np.abs(inertia).max()
    np.testing.assert_allclose(drift["locked_inertia"], inertia, atol=ALGEBRA_TOL * scale)
    np.testing.assert_allclose(drift["momentum"], inertia @ omega, atol=ALGEBRA_TOL * scale)
    np.testing.assert_allclose(np.asarray(drift["drift_per_momentum"]) @ inertia, np.eye(3), atol=1e-9)
    np.testing.assert_allclose(drift["drift"], omega, atol=1e-10)  # the shape at rest: the momentum's own turn
    code, text, err = run(argv)
    assert code == 0 and "I_loc^-1" in text and "A:" in text, err


@pytest.mark.usefixtures("shipped_systems_loaded_once")
@pytest.mark.parametrize("argv, message", [
    (["connection", "swimmer_3", "--shape", "0.3,0.3"], "drag frames"),
    (["connection", "kinematic_snake_3", "--shape", "0.3,0.3"], "wheels"),
    (["connection", "inertial_swimmer_3", "--shape", "0.3,0.3"], "added-mass"),
    (["connection", "cassie_reduced", "--shape", "0,-1,0,-1", "--initial-angular-velocity", "0,1"], "three finite"),
    (["connection", "cassie_reduced", "--shape", "0,-1,0,-1", "--initial-angular-velocity", "0,1,nan"],
     "three finite"),
])
def test_the_option_is_refused_in_one_line(argv, message):
    if "--initial-angular-velocity" not in argv:
        argv = argv + ["--initial-angular-velocity", "0,0.5,0"]
    code, out, err = run(argv)
    assert code == 1 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], err


@pytest.mark.usefixtures("shipped_systems_loaded_once")
@pytest.mark.parametrize("extra, message", [
    (["--initial-angular-velocity", "0,0.5,0", "--coordinates", "optimal"], "original body frame"),
    (["--initial-angular-velocity", "0,0.5,0", "--integrator", "fast"], "original body frame"),
    (["--period", "2"], "only matters with momentum"),
    (["--initial-angular-velocity", "0,0.5,0", "--period", "0"], "not positive"),
])
def test_displacement_refuses_combinations_it_cannot_honour(cassie_gait_file, extra, message):
    code, out, err = run(["displacement", "cassie_reduced", "--gait", cassie_gait_file] + extra)
    assert code == 1 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], err
