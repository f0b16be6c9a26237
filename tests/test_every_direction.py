"""Every system in every direction: net turns without wrap, closed directions, singular shapes, seeds, unusable trial steps."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from conftest import FD_STEP
from hypothesis import given, settings
from hypothesis import strategies as st

from drake_geomp.geometry import (
    SE2,
    SO3,
    FourierParametrization,
    Gait,
    net_coords,
    sample_gait,
    symmetric,
    uniform_phases,
)
from drake_geomp.geometry.lie_groups import continuous_coords, nearest_branch
from drake_geomp.optimization import (
    DirectionClosed,
    ExactEfficiency,
    GaitOptimizationOptions,
    check_direction_open,
    curvature_seeds,
    reference_gait,
)
from drake_geomp.optimization.direction_reach import direction_closed
from drake_geomp.optimization.seeds import measured_efficiency
from drake_geomp.optimization.singular_shapes import SINGULAR_DISTANCE, singular_distance, singular_violation
from drake_geomp.simulation import SimulationStopped, simulate_gait
from drake_geomp.simulation.reconstruction import state_to_coords


# ------------------------------------------------------------------ no wrap
@settings(max_examples=40, deadline=None)
@given(angle=st.floats(0.05, 1.9 * np.pi), axis=st.sampled_from([0, 1, 2]), steps=st.integers(8, 40))
def test_a_rotation_followed_continuously_keeps_counting_past_half_a_turn(angle, axis, steps):
    u = np.eye(3)[axis]
    path = SO3.exp(np.outer(np.linspace(0, angle, steps + 1), u))
    np.testing.assert_allclose(continuous_coords(SO3, path)[-1], angle * u, atol=1e-9)
    planar = SE2.from_coords(np.stack([np.zeros(steps + 1), np.zeros(steps + 1), np.linspace(0, -angle, steps + 1)], -1))
    assert continuous_coords(SE2, planar)[-1][2] == pytest.approx(-angle, abs=1e-12)
    # The principal coordinates wrap past pi; the branch nearest the true turn does not.
    assert nearest_branch(SO3, SO3.log(path[-1]), 1.01 * angle * u) == pytest.approx(angle * u, abs=1e-9)


def test_the_quaternion_state_gives_the_turn_past_half_a_turn():
    u = np.array([0.0, 0.6, 0.8])
    for angle in (0.3, 2.9, 3.5, 5.0):
        q = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * u])
        np.testing.assert_allclose(state_to_coords(q, planar=False), angle * u, atol=1e-12)


@pytest.fixture(scope="module")
def turning_gait(systems):
    """A 12-link swimmer loop read off its turning curvature: it turns more than half a turn per cycle."""
    system = systems("swimmer_12")
    return system, curvature_seeds(system, 2)[0][1]


def test_a_planar_net_turn_is_the_integral_of_the_angular_velocity(turning_gait):
    system, gait = turning_gait
    # Independent: the trapezoid integral of theta_dot = -A_theta r_dot over many phases (spectral for a periodic integrand).
    t = uniform_phases(2048)
    A = system.evaluate(gait(t), derivatives=False).A
    turn = float(np.sum(-np.einsum("tn,tn->t", A[:, 2], gait(t, 1))) * 2 * np.pi / len(t))
    assert turn > np.pi  # past half a turn, where atan2 wraps
    run = simulate_gait(system, gait)
    assert run.coords[2] == pytest.approx(turn, rel=1e-8)
    assert net_coords(system.group, sample_gait(system, gait))[1][2] == pytest.approx(turn, rel=1e-8)
    assert SE2.to_coords(run.g_final)[2] == pytest.approx(turn - 2 * np.pi, rel=1e-6)
    # The optimiser's objective (24 Magnus steps) measures the same turn, and its gradient is that of the unwrapped turn.
    options = GaitOptimizationOptions()
    param = FourierParametrization(gait.n, gait.order)
    from drake_geomp.geometry import IdentityCoordinates

    objective = ExactEfficiency(system, param, IdentityCoordinates("SE2"), 2, options)
    c = param.to_coefficients(gait)
    e = objective(c)
    assert e.vector[2] == pytest.approx(turn, rel=1e-6)
    rng = np.random.default_rng(0)
    d = rng.normal(size=c.size)
    fd = (objective(c + FD_STEP * d).vector[2] - objective(c - FD_STEP * d).vector[2]) / (2 * FD_STEP)
    assert e.vector_gradient[2] @ d == pytest.approx(fd, rel=1e-5)


def test_a_simulation_past_its_budget_stops_with_a_reason(turning_gait):
    system, gait = turning_gait
    with pytest.raises(SimulationStopped, match="budget"):
        simulate_gait(system, gait, budget=0.0)
    with pytest.raises(SimulationStopped, match="asked to stop"):
        simulate_gait(system, gait, stop=True)


# ------------------------------------------------------- closed directions
def test_a_differential_drive_cannot_turn_with_a_closed_loop_of_wheel_angles(systems):
    system = systems("diff_drive_3wheel")
    # Independent of the check: the turn's row of the connection is the same at every shape, so
    # its closed integral over any loop is zero.
    r = np.random.default_rng(3).uniform(-3, 3, (20, system.n))
    A = system.evaluate(r, derivatives=False).A
    assert np.abs(A[:, 2] - A[0, 2]).max() < 1e-12 and np.abs(A[0, 2]).max() > 0.1
    reason = direction_closed(system, 2)
    assert reason is not None and "closed integral" in reason
    assert direction_closed(system, 0) is None  # it can still move along x (parallel parking)


def test_a_declared_symmetry_that_cancels_a_direction_is_named_with_the_fix(systems):
    system = systems("cassie_full")
    with pytest.raises(DirectionClosed, match="--no-symmetry"):
        check_direction_open(system, 0, system.symmetry_pairs, "roll")
    check_direction_open(system, 0, (), "roll")  # without the symmetry it rolls
    check_direction_open(system, 1, system.symmetry_pairs, "pitch")


def test_a_symmetry_that_ties_roll_to_pitch_is_named_and_its_axis_is_the_closed_form(systems):
    system = systems("space_snake_20")
    pairs = system.symmetry_pairs
    # Independent of the check: a gait of shapes with the half-turn symmetry turns the frame
    # bisecting the middle joint (alpha_10, about z) only about its own y axis, so read in
    # link_10's frame the net rotation is about Rz(alpha_10(0) / 2) e_y: roll rides on pitch.
    middle = [v.name for v in system.config.shape].index("alpha_10")
    lo, hi = system.shape_box
    rng = np.random.default_rng(7)
    for _ in range(3):
        gait = symmetric(Gait(system.name, rng.uniform(0.3 * lo, 0.3 * hi), 0.2 * rng.uniform(-1, 1, (system.n, 2)),
                              0.2 * rng.uniform(-1, 1, (system.n, 2))), pairs)
        turn = net_coords(system.group, sample_gait(system, gait, 64))[1]
        half = gait(np.array([0.0]))[0][middle] / 2
        axis = np.array([-np.sin(half), np.cos(half), 0.0])
        assert np.linalg.norm(np.cross(turn / np.linalg.norm(turn), axis)) < 1e-6
    with pytest.raises(DirectionClosed, match="ties rot_x to the other directions.*--no-symmetry"):
        check_direction_open(system, 0, pairs, "roll")
    # A band loose enough for roll's share of the pitch (at most tan(0.6) = 0.68) lets it through.
    assert direction_closed(system, 0, pairs, band=5.0) is None
    check_direction_open(system, 0, (), "roll")  # without the symmetry it rolls
    check_direction_open(system, 1, pairs, "pitch")


def test_the_optimize_command_refuses_a_closed_direction_at_once(tmp_path, capsys):
    from drake_geomp.app import main

    out = tmp_path / "run"
    assert main(["optimize", "diff_drive_3wheel", "--direction", "theta", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot move in theta" in err[0] and not out.exists()


# -------------------------------------------------------- singular shapes
def test_conditioning_gradient_matches_finite_differences(systems):
    system = systems("kinematic_snake_3")
    r = np.random.default_rng(1).uniform(-2, 2, (30, 2))
    ratio, grad = system.pfaffian_conditioning(r)
    for i in range(2):
        e = np.zeros(2)
        e[i] = FD_STEP
        fd = (system.pfaffian_conditioning(r + e)[0] - system.pfaffian_conditioning(r - e)[0]) / (2 * FD_STEP)
        np.testing.assert_allclose(grad[:, i], fd, atol=1e-7 * np.abs(grad).max())
    # On the singular line r1 = r2 the wheel axles meet at one point: H loses rank.
    assert system.pfaffian_conditioning(np.array([[0.7, 0.7]]))[0][0] < 1e-12


def test_a_gait_through_the_singular_shapes_is_a_violation_and_the_reference_is_not(systems):
    system = systems("kinematic_snake_3")
    crossing = Gait.circle(system.name, 2, center=[0.3, 0.3], radius=0.4)
    v = singular_violation(system, crossing)
    assert v is not None and v[0] == "singular shapes" and v[1] < 1e-3
    assert singular_violation(system, reference_gait(system, 0.8)) is None
    assert singular_distance(system, reference_gait(system, 0.8))["distance"] > SINGULAR_DISTANCE
    assert singular_distance(systems("swimmer_3"), reference_gait(systems("swimmer_3"))) is None


# --------------------------------------------------------------- seeds
@pytest.mark.parametrize("name", ["swimmer_3", "swimmer_6", "inertial_swimmer_3"])
def test_curvature_seeds_turn_where_the_reference_gait_cannot(systems, name):
    system = systems(name)
    ref = measured_efficiency(system, reference_gait(system), 2)
    assert abs(ref) < 1e-6  # the symmetric reference loop does not turn
    seeds = curvature_seeds(system, 2)
    assert seeds
    eff, gait = seeds[0]
    assert eff > 0.1 and measured_efficiency(system, gait, 2) == pytest.approx(eff)
    r = gait(uniform_phases(512))
    assert np.all(r >= system.shape_lower) and np.all(r <= system.shape_upper)


@pytest.mark.parametrize("name", ["swimmer_3", "inertial_swimmer_3", "kinematic_snake_3"])
def test_every_open_direction_of_a_two_variable_system_has_a_curvature_seed(systems, name):
    # Whatever the shape box holds (the kinematic snake's singular line crosses its grid), each
    # direction the structure leaves open gets a seed that moves forwards in it, kept from the
    # singular shapes by twice the stated distance.
    system = systems(name)
    for k in range(3):
        if direction_closed(system, k) is not None:
            continue
        seeds = curvature_seeds(system, k)
        assert seeds, f"{name}: no curvature seed in direction {k}"
        eff, gait = seeds[0]
        assert eff > 0 and measured_efficiency(system, gait, k) == pytest.approx(eff)
        distance = singular_distance(system, gait)
        assert distance is None or distance["distance"] >= 2 * SINGULAR_DISTANCE * (1 - 1e-9)


# ---------------------------------------------------- unusable trial steps
def test_a_trial_step_onto_a_degenerate_gait_is_an_infeasible_step_not_an_error(systems):
    from drake_geomp.optimization import EvaluationLog, GaitRound, StopRequest
    from drake_geomp.optimization import ExactEfficiency as Exact
    from drake_geomp.optimization.gait_program import UNUSABLE_COST

    system = systems("swimmer_3")
    gait = reference_gait(system, 0.8)
    param = FourierParametrization(system.n, gait.order)
    options = GaitOptimizationOptions()
    log = EvaluationLog(lambda _m: None, 0.0, "exact")
    from drake_geomp.geometry import optimize_coordinates

    objective = Exact(system, param, optimize_coordinates(system, gait), 0, options)
    rnd = GaitRound(system, param, objective, 0, options, True, log, StopRequest(), 1, None, exact_start_frame=True)
    z = param.decision_variables(gait)
    point = np.zeros_like(z)
    point[param.index(0, 0)] = 0.1  # a single point: no area, no coordinates, no efficiency
    e = rnd.evaluate(point)
    assert e.efficiency == -UNUSABLE_COST and log.unusable == 1 and "degenerate" in log.last_unusable
    assert rnd.evaluate(z).efficiency > 0  # and the round goes on


def test_a_trial_step_deep_into_the_singular_shapes_is_unusable_for_the_solver(systems):
    from drake_geomp.geometry import optimize_coordinates
    from drake_geomp.optimization import EvaluationLog, GaitRound, StopRequest
    from drake_geomp.optimization import ExactEfficiency as Exact
    from drake_geomp.optimization.gait_program import UNUSABLE_COST
    from drake_geomp.optimization.singular_shapes import UNUSABLE_FRACTION, singular_block

    system = systems("kinematic_snake_3")
    seed = curvature_seeds(system, 2)[0][1]
    param = FourierParametrization(system.n, seed.order)
    options = GaitOptimizationOptions()
    log = EvaluationLog(lambda _m: None, 0.0, "exact")
    block = singular_block(system, param)
    rnd = GaitRound(system, param, Exact(system, param, optimize_coordinates(system, seed), 2, options), 2, options,
                    False, log, StopRequest(), 1, None, constraint_blocks=[block])
    assert rnd.evaluate(param.decision_variables(seed)).efficiency > 0
    # The same loop moved onto the singular line r1 = r2 (centre on it): a finite number comes
    # out of the integrator there, but it is no gait's efficiency.
    crossing = Gait(system.name, np.array([0.4, 0.4]), seed.a, seed.b)
    z = param.decision_variables(crossing)
    least = singular_distance(system, crossing, 256)["distance"]
    assert least < UNUSABLE_FRACTION * SINGULAR_DISTANCE
    assert np.sqrt(least) == pytest.approx(block.evaluate(z)[0].min(), rel=1e-9)  # the block's own measure
    e = rnd.evaluate(z)
    assert e.efficiency == -UNUSABLE_COST and "singular shapes" in log.last_unusable


def test_a_round_that_ends_past_the_singular_shapes_keeps_its_start(systems, monkeypatch):
    # SNOPT's last point when it declares the constraints infeasible may lie anywhere, here on the
    # singular line: the round is not accepted, the run goes on from where the round began.
    from drake_geomp.optimization import EvaluationLog, GaitRound, StopRequest
    from drake_geomp.optimization import gait_optimization as go
    from drake_geomp.optimization.gait_program import RoundResult

    system = systems("kinematic_snake_3")
    seed = curvature_seeds(system, 2)[0][1]
    param = FourierParametrization(system.n, seed.order)
    z_start = param.decision_variables(seed)
    z_bad = param.decision_variables(Gait(system.name, np.array([0.4, 0.4]), seed.a, seed.b))
    monkeypatch.setattr(GaitRound, "solve", lambda self, z0: RoundResult(z_bad, "kInfeasibleConstraints", False))
    log = EvaluationLog(lambda _m: None, 0.0, "exact")
    accepted = go.run_round(system, param, 2, GaitOptimizationOptions(), log, StopRequest(), z_start, 0)
    assert np.array_equal(accepted.z, z_start) and not accepted.success
    assert "past a hard constraint" in accepted.status and "constraints lose rank" in accepted.violations[0].message


# -------------------------------------------------------- solver output
def test_native_output_goes_to_the_log_and_python_prints_to_the_terminal():
    script = textwrap.dedent("""
        import os
        from drake_geomp.optimization.solver_output import native_output_to
        lines = []
        import pydrake.common  # noqa: F401  (Drake's logger and its terminal handler)
        import logging
        with native_output_to(lines):
            os.write(1, b"XXX Singular basis after 40 factorization attempts\\n")
            logging.getLogger("drake").warning("IPOPT terminated after exceeding the maximum iteration limit.")
            print("progress line", flush=True)
        logging.getLogger("drake").warning("after the solve")
        print("captured:", lines)
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env={**os.environ},
                         timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines()[0] == "progress line"
    assert ("captured: ['WARNING: IPOPT terminated after exceeding the maximum iteration limit.', "
            "'XXX Singular basis after 40 factorization attempts']") in out.stdout
    assert "IPOPT terminated" not in out.stderr and "after the solve" in out.stderr  # the handler is back


def test_seeds_fit_a_joint_limit_given_on_the_command_line(systems):
    from drake_geomp.app import initial_seeds

    system = systems("swimmer_3")
    free = initial_seeds(system, "curvature", 2, starts=3)
    assert max(np.abs(g(uniform_phases(256))).max() for _, g in free) > 0.8  # the turning loops bend far
    fitted = initial_seeds(system, "curvature", 2, starts=3, joint_limit=0.8)
    for _, gait in fitted:
        assert np.abs(gait(uniform_phases(1024))).max() <= 0.8
    assert measured_efficiency(system, fitted[0][1], 2) > 0.01  # the best still turns forwards


def test_a_stopped_run_whose_best_point_cannot_be_measured_keeps_the_last_rounds(systems):
    from drake_geomp.optimization import EvaluationLog, final_result

    system = systems("swimmer_3")
    gait = reference_gait(system, 0.8)
    param = FourierParametrization(system.n, gait.order)
    point = np.zeros(param.P.shape[0])
    point[param.index(0, 0)] = 0.1  # encloses no area: its optimal coordinates do not exist
    log = EvaluationLog(lambda _m: None, 0.0, "exact")
    result = final_result(system, param, point, 0, GaitOptimizationOptions(), "time limit", "time limit", 1, log,
                           fallback=param.to_coefficients(gait))
    assert result.outcome == "time limit" and np.allclose(result.gait.coefficients(), gait.coefficients())
    with pytest.raises(Exception, match="degenerate"):
        final_result(system, param, point, 0, GaitOptimizationOptions(), "time limit", "time limit", 1, log)


@settings(max_examples=60, deadline=None)
@given(limit=st.floats(0.0, 1e4), elapsed=st.floats(0.0, 1e4), stopped=st.booleans())
def test_the_final_check_ends_within_the_time_limit_or_its_short_budget(limit, elapsed, stopped):
    # A run that ends before its time limit checks its gait in what the limit leaves: the whole run
    # then ends by the limit, or at most the short budget after it.
    from drake_geomp.app.optimization_runs import SIMULATION_BUDGET, STOPPED_SIMULATION_BUDGET, check_budget

    budget = check_budget(stopped, limit, elapsed)
    assert STOPPED_SIMULATION_BUDGET <= budget <= SIMULATION_BUDGET
    if stopped:
        assert budget == STOPPED_SIMULATION_BUDGET
    elif limit > 0:
        assert elapsed + budget <= max(limit, elapsed + STOPPED_SIMULATION_BUDGET) + 1e-9
    else:
        assert budget == SIMULATION_BUDGET
