"""Rotation plans for free-floating robots: the drift prediction, the plans, their refusals, their runs in Drake.

The drift prediction (RKMK4 over the schedule's real time, the shape's samples cached per path) is checked
against Drake's own error-controlled reconstruction with the momentum (``simulate_gait(momentum=...)``,
itself checked against Drake free fall by the momentum_drift study), for its order of convergence, and at
zero momentum against the composition of the cycles' Magnus displacements. A plan's end is integrated
again by scipy's DOP853 on the quaternion, from the connection and the locked inertia at every instant.
"""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from drake_geomp.app import main
from drake_geomp.geometry import SO3, Gait
from drake_geomp.mechanics import initial_momentum, locked_inertia, models_dir
from drake_geomp.planning import (
    DriftPredictor,
    Piece,
    RotationRequest,
    ShapeSchedule,
    Transition,
    goal_rotation,
    load_rotation_primitives,
    phase_shifted,
    plan_rotation,
    published_rotation_sources,
    rotation_error,
    signed_scaled,
)
from drake_geomp.planning.plan_model import piece_motion
from drake_geomp.planning.rotation_planner import PLAN_TOLERANCE
from drake_geomp.simulation import simulate_gait

RESULTS = models_dir().parent / "results"
# RKMK4 at 96 steps a cycle against Drake's reconstruction (its accuracy 1e-11) on cassie_reduced's
# schedule below: its own error is about 2e-8 rad there.
DRAKE_TOL = 1e-6
# The independent integration's tolerance (DOP853, rtol 1e-10) plus the plan's RKMK4 error at 48 steps.
INDEPENDENT_TOL = 1e-5


def schedule_pieces(gait):
    """Two cycles, a transition to the gait phase-shifted and halved, run backwards, one cycle of that."""
    other = signed_scaled(phase_shifted(gait, 1.0), -0.5)
    return [Piece(gait, 0.9, 2), Piece(Transition(gait(0.0), other(0.0)), 0.45, 1, "transition"), Piece(other, 1.2)]


@pytest.fixture(scope="module")
def reduced(systems):
    dut = systems("cassie_reduced")
    gait = Gait.load(RESULTS / "gaits" / "cassie_reduced.json")
    pi = initial_momentum(dut, gait(0.0), np.zeros(dut.n), [0.4, -0.2, 0.3]).pi
    return dut, gait, pi


def test_the_drift_prediction_matches_drakes_reconstruction_with_momentum(reduced):
    dut, gait, pi = reduced
    pieces = schedule_pieces(gait)
    hold = 0.4
    T = ShapeSchedule(pieces).end_time + hold
    exact = simulate_gait(dut, ShapeSchedule(pieces), periods=T / (2 * math.pi), momentum=pi).g_final
    predicted = DriftPredictor(dut, pi, steps=96).final(pieces, until=T)
    assert rotation_error(predicted, exact) < DRAKE_TOL
    # the drift matters here: without it the end is far off
    assert rotation_error(DriftPredictor(dut, None, steps=96).final(pieces, until=T), exact) > 1e3 * DRAKE_TOL


def test_the_drift_prediction_converges_at_fourth_order(reduced):
    dut, gait, pi = reduced
    pieces = schedule_pieces(gait)
    reference = DriftPredictor(dut, pi, steps=768).final(pieces, until=4.0)
    errors = [rotation_error(DriftPredictor(dut, pi, steps=n).final(pieces, until=4.0), reference) for n in (24, 48, 96)]
    rates = [math.log2(a / b) for a, b in zip(errors, errors[1:])]
    assert all(3.6 < r < 4.5 for r in rates), (errors, rates)


def test_zero_momentum_is_the_composition_of_the_cycles_displacements(reduced):
    dut, gait, _ = reduced
    pieces = schedule_pieces(gait)
    composed = np.eye(3)
    for p in pieces:
        composed = composed @ piece_motion(dut, p).displacement
    for momentum in (None, np.zeros(3)):
        predictor = DriftPredictor(dut, momentum, steps=96)
        assert rotation_error(predictor.final(pieces), composed) < 1e-7
        # and holding the last shape without momentum does not turn the body
        assert rotation_error(predictor.final(pieces, until=10.0), composed) < 1e-7


def integrate_independently(system, plan):
    """The orientation at the plan's time by DOP853 on the quaternion, xi = -A r_dot + I_loc^-1 R^T pi."""
    sched = plan.schedule
    pi = np.zeros(3) if plan.momentum is None else np.asarray(plan.momentum, float)

    def f(t, q):
        r, rd = sched(t), sched(t, 1)
        w, x, y, z = q / np.linalg.norm(q)
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        xi = -system.local_connection(r) @ rd + np.linalg.solve(locked_inertia(system, r), R.T @ pi)
        return 0.5 * np.array([-x * xi[0] - y * xi[1] - z * xi[2], w * xi[0] + y * xi[2] - z * xi[1],
                               w * xi[1] - x * xi[2] + z * xi[0], w * xi[2] + x * xi[1] - y * xi[0]])

    q, t0 = np.array([1.0, 0.0, 0.0, 0.0]), 0.0
    for b in [b for b in sched.starts[1:] if b < plan.until] + [plan.until]:
        q = solve_ivp(f, (t0, b), q, rtol=1e-10, atol=1e-12, method="DOP853").y[:, -1]
        t0 = b
    w, v = q[0], q[1:] / np.linalg.norm(q)
    return SO3.exp(2 * math.atan2(np.linalg.norm(v), w / np.linalg.norm(q)) * v / max(np.linalg.norm(v), 1e-300))


@pytest.fixture(scope="module")
def snake(systems):
    dut = systems("space_snake_20")
    return dut, load_rotation_primitives(dut, published_rotation_sources(dut, RESULTS))


@pytest.mark.slow
def test_a_plan_reaches_its_goal_in_its_prediction_and_in_an_independent_integration(snake):
    dut, prims = snake
    goal = goal_rotation(0.3, 0.5, -0.2)
    plan = plan_rotation(dut, prims, RotationRequest(goal, angular_velocity=np.array([0.0, 0.05, 0.0]), time=8.0))
    assert plan.predicted_error < PLAN_TOLERANCE
    assert plan.until == 8.0 and plan.hold >= 0 and plan.momentum is not None
    assert rotation_error(integrate_independently(dut, plan), goal) < INDEPENDENT_TOL
    assert all(abs(f) <= 1 for _, f, _ in plan.structure)
    assert plan.limits["holds"], plan.limits["violations"]


def test_the_rotation_command_writes_one_unit_and_refuses_what_it_cannot_do(tmp_path, capsys,
                                                                           shipped_systems_loaded_once):
    out = tmp_path / "plan"
    assert main(["plan", "space_snake_20", "--goal-rotation", "0.2,-0.3,0.1", "--execute", "none",
                 "--results", str(RESULTS), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "plan.png", "predicted_path.csv"]
    plan = json.loads((out / "plan.json").read_text())
    np.testing.assert_allclose(plan["predicted_final_rotation"], [0.2, -0.3, 0.1], atol=1e-7)
    assert plan["limits"]["holds"] and [s["axis"] for s in plan["segments"]] == ["rot_x", "rot_y", "rot_z"]
    rows = (out / "predicted_path.csv").read_text().splitlines()
    assert rows[0] == "t_s,rot_x,rot_y,rot_z" and float(rows[-1].split(",")[0]) == pytest.approx(plan["time_s"])
    # a planar goal on a free-floating robot, and a rotation goal on a planar one
    assert main(["plan", "cassie_full", "--goal", "0,0,1", "--out", str(tmp_path / "b")]) == 1
    assert "--goal-rotation" in capsys.readouterr().err
    assert main(["plan", "swimmer_3", "--goal-rotation", "0,0.5,0", "--out", str(tmp_path / "c")]) == 1
    assert "--goal x,y,theta" in capsys.readouterr().err
    # no conserved momentum to drift with
    assert main(["plan", "inertial_swimmer_3", "--goal", "0.3,0,0", "--initial-angular-velocity", "0,0,0.5",
                 "--execute", "none", "--out", str(tmp_path / "d")]) == 1
    err = capsys.readouterr().err
    assert "--initial-angular-velocity" in err and "conserved angular momentum" in err and "added-mass" in err
    for bad in ("0,0.5", "0,nan,0"):
        assert main(["plan", "space_snake_20", "--goal-rotation", bad, "--out", str(tmp_path / "e")]) == 1
        assert "--goal-rotation" in capsys.readouterr().err
    assert main(["plan", "space_snake_20", "--goal-rotation", "0,0.5,0", "--gaits", "x=a.json",
                 "--out", str(tmp_path / "e")]) == 1
    assert "rot_x" in capsys.readouterr().err
    assert not any((tmp_path / name).exists() for name in "bcde")


@pytest.mark.slow
def test_a_goal_beyond_the_motors_within_the_time_is_refused_by_name(tmp_path, capsys, shipped_systems_loaded_once):
    """Cassie tumbling at 0.5 rad/s about pitch cannot be held to a goal 8 s later: its gaits about the axes
    would need cycles faster than its joints' speed limits allow."""
    assert main(["plan", "cassie_full", "--goal-rotation", "-0.2,-0.4,0", "--initial-angular-velocity", "0,0.5,0",
                 "--time", "8", "--execute", "none", "--results", str(RESULTS), "--out", str(tmp_path / "a")]) == 1
    err = capsys.readouterr().err
    assert "--time 8" in err and "speed" in err and "limit" in err
    assert not (tmp_path / "a").exists()


@pytest.mark.slow
def test_closed_loop_ends_nearer_the_goal_than_open_loop_under_model_error_in_drake(snake):
    from drake_geomp.planning import execute_rotation
    from drake_geomp.simulation import FreeFloatingWorld, ModelError

    dut, prims = snake
    plan = plan_rotation(dut, prims, RotationRequest(goal_rotation(0.3, 0.5, -0.2)))
    error = ModelError.random(np.random.default_rng(3), len(dut.W), 0.0, 0.1, 0.0)
    nominal = execute_rotation(dut, plan, FreeFloatingWorld(dut))
    opened = execute_rotation(dut, plan, FreeFloatingWorld(dut, error))
    closed = execute_rotation(dut, plan, FreeFloatingWorld(dut, error), closed_loop=True, prims=prims)
    assert nominal.error_deg < 0.01  # the world without error is the plan's model: the prediction holds in Drake
    assert opened.error_deg > 10 * nominal.error_deg  # the model error moves the open-loop end
    assert closed.error_deg < opened.error_deg and closed.replans == closed.cycles - 1
