"""Motion planning to a goal pose: the plan reaches it in an independent integration, and in Drake.

The plan composes each cycle's Magnus displacement; here its schedule (the shape over time, with the
smoothstep timing, scaled and reversed gaits, transitions) is integrated again with an adaptive ODE
solver of the reconstruction equation g_dot = g xi, xi = -A(r(t)) r_dot(t), from the connection alone,
and its cost is the path length integrated independently. The execution tests run the plan in a
Drake MultibodyPlant in its drag field (the masses scaled by eps), whose error against the
prediction must fall with eps.
"""

import json
import math
import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from drake_geomp.app import main
from drake_geomp.errors import UserError
from drake_geomp.geometry import SE2, Gait
from drake_geomp.mechanics import models_dir
from drake_geomp.planning import (
    Piece,
    PlanRequest,
    ShapeSchedule,
    Transition,
    anchored,
    goal_pose,
    load_primitives,
    phase_shifted,
    plan_to,
    pose_error,
    published_sources,
    signed_scaled,
)
from drake_geomp.planning.plan_model import piece_motion
from drake_geomp.planning.planner import MAX_FACTOR

RESULTS = models_dir().parent / "results"


@pytest.fixture(scope="module")
def swimmer(systems):
    dut = systems("swimmer_3")
    return dut, anchored(dut, load_primitives(dut, published_sources(dut, RESULTS)))


def _goals(n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        d, bearing = rng.uniform(0.2, 0.8), rng.uniform(-math.pi, math.pi)
        out.append((d * math.cos(bearing), d * math.sin(bearing), rng.uniform(-math.pi, math.pi)))
    return out


def integrate_schedule(system, schedule, t_end, rtol):
    """g at t_end from the identity, by an adaptive RK45 on (x, y, theta) of the reconstruction equation."""

    def f(t, z):
        r, rd = schedule(t), schedule(t, 1)
        xi = -system.evaluate(r[None], derivatives=False).A[0] @ rd
        c, s = math.cos(z[2]), math.sin(z[2])
        return [c * xi[0] - s * xi[1], s * xi[0] + c * xi[1], xi[2]]

    breaks = [b for b in schedule.starts if 0 < b < t_end] + [t_end]
    z, t0 = np.zeros(3), 0.0
    for b in breaks:  # one solve per piece: the timing is smooth inside each
        z = solve_ivp(f, (t0, b), z, rtol=rtol, atol=1e-2 * rtol, method="DOP853").y[:, -1]
        t0 = b
    return SE2.from_coords(z)


def path_length_of(system, schedule, t_end, samples=20000):
    t = np.linspace(0.0, t_end, samples)
    r, rd = schedule(t), schedule(t, 1)
    M = system.evaluate(r, derivatives=False).metric
    speed = np.sqrt(np.maximum(np.einsum("pi,pij,pj->p", rd, M, rd), 0.0))
    return float(np.trapezoid(speed, t))


def test_a_gait_run_backwards_makes_exactly_the_inverse_step_and_a_small_one_scales_linearly(swimmer):
    dut, prims = swimmer
    gait = prims.best("x").gait
    fwd = piece_motion(dut, Piece(gait, 1.0)).displacement
    back = piece_motion(dut, Piece(signed_scaled(gait, -1.0), 1.0)).displacement
    assert np.abs(fwd @ back - np.eye(3)).max() < 1e-9
    small = [SE2.to_coords(piece_motion(dut, Piece(signed_scaled(gait, f), 1.0)).displacement)[:2] / f
             for f in (0.01, 0.02)]
    assert np.linalg.norm(small[0] - small[1]) < 0.02 * np.linalg.norm(small[0])
    assert signed_scaled(gait, 0.3)(0.0) == pytest.approx(gait(0.0), abs=1e-12)  # every size starts alike


def test_a_phase_shifted_gait_is_the_same_loop_started_later(swimmer):
    gait = swimmer[1].best("theta").gait
    t = np.random.default_rng(0).uniform(0, 2 * math.pi, 9)
    for phase in (0.3, 2.0, -1.1):
        np.testing.assert_allclose(phase_shifted(gait, phase)(t), gait(t + phase), atol=1e-12)


def test_a_schedule_is_continuous_and_its_derivatives_are_its_own(swimmer):
    gait = swimmer[1].best("x").gait
    pieces = [Piece(Transition(np.zeros(2), gait(0.0)), 0.5, 1, "transition"), Piece(gait, 1.3, 2),
              Piece(signed_scaled(gait, -0.4), 0.7, 1)]
    sch = ShapeSchedule(pieces)
    h = 1e-6
    for t in sch.starts[1:-1]:  # the shape and its velocity are continuous across the junctions
        for k in (0, 1):
            assert np.abs(sch(t + 1e-9, k) - sch(t - 1e-9, k)).max() < 1e-6
    for t in np.random.default_rng(1).uniform(0, sch.end_time, 12):  # r_dot and r_ddot are the derivatives
        for k in (0, 1):
            fd = (sch(t + h, k) - sch(t - h, k)) / (2 * h)
            assert np.abs(fd - sch(t, k + 1)).max() < 1e-5 * max(1.0, np.abs(fd).max())
    for b in sch.starts:  # every piece starts and ends at rest
        assert np.abs(sch(b, 1)).max() < 1e-12


def _check_plan_reaches(swimmer, goal, rtol, within):
    dut, prims = swimmer
    plan = plan_to(dut, prims, PlanRequest(goal_pose(*goal)))
    assert pose_error(plan.final_pose, plan.goal)["position"] < 1e-7
    g = integrate_schedule(dut, plan.schedule, plan.duration, rtol)
    err = pose_error(g, plan.goal)
    assert err["position"] < within and err["heading"] < within, err
    assert plan.cost == pytest.approx(path_length_of(dut, plan.schedule, plan.duration), rel=1e-4)
    assert all(abs(f) <= MAX_FACTOR for _, f, _ in plan.structure)
    r = plan.schedule(np.linspace(0, plan.duration, 4000))
    assert np.all(r >= dut.shape_lower) and np.all(r <= dut.shape_upper)


def test_a_plan_reaches_its_goal_in_an_independent_integration(swimmer):
    # At rtol 1e-8 the ODE itself errs by up to 2e-6 over a plan (on the slow tier's goal 3: 1.7e-6 in
    # heading, 1e-9 at rtol 1e-10); the slow tier integrates at 1e-10.
    _check_plan_reaches(swimmer, (0.2, -0.15, 0.8), 1e-8, 1e-5)


@pytest.mark.slow
@pytest.mark.parametrize("goal", _goals(8, seed=7))
def test_plans_to_generated_goals_reach_them_in_an_independent_integration(swimmer, goal):
    _check_plan_reaches(swimmer, goal, 1e-10, 1e-7)


def test_a_plan_with_a_time_fills_it_and_moves_the_same(swimmer):
    dut, prims = swimmer
    free = plan_to(dut, prims, PlanRequest(goal_pose(0.4, -0.2, 0.5)))
    timed = plan_to(dut, prims, PlanRequest(goal_pose(0.4, -0.2, 0.5), time=40.0))
    assert timed.duration == pytest.approx(40.0)
    assert timed.cost == pytest.approx(free.cost, rel=1e-9)  # the timing changes no shape path
    with pytest.raises(UserError, match="--time"):
        plan_to(dut, prims, PlanRequest(goal_pose(0.4, -0.2, 0.5), time=-1.0))


def test_the_plan_command_writes_one_unit_and_refuses_what_it_cannot_do(tmp_path, capsys, systems,
                                                                          shipped_systems_loaded_once):
    out = tmp_path / "plan"
    assert main(["plan", "swimmer_3", "--goal", "0.3,0.2,-0.5", "--execute", "none", "--results", str(RESULTS),
                 "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "plan.png", "predicted_path.csv"]
    plan = json.loads((out / "plan.json").read_text())
    np.testing.assert_allclose(plan["predicted_final"], [0.3, 0.2, -0.5], atol=1e-7)
    assert [p["kind"] for p in plan["pieces"]].count("cycle") == 3
    # a second run into the same folder needs --overwrite, and nothing is left half-written
    assert main(["plan", "swimmer_3", "--goal", "0.3,0.2,-0.5", "--execute", "none", "--results", str(RESULTS),
                 "--out", str(out)]) == 1
    assert "--overwrite" in capsys.readouterr().err
    for goal in ("0.3,0.2", "0.3,0.2,nan", "0,inf,0"):
        assert main(["plan", "swimmer_3", "--goal", goal, "--out", str(tmp_path / "b")]) == 1
        assert "--goal" in capsys.readouterr().err
    assert main(["plan", "swimmer_3", "--goal", "0,0,0", "--out", str(tmp_path / "b")]) == 1
    assert "nothing to plan" in capsys.readouterr().err
    assert main(["plan", "space_snake_20", "--goal", "0,0,1", "--out", str(tmp_path / "c")]) == 1
    assert "planar" in capsys.readouterr().err
    # a system with no Drake world for plans yet: a run is refused before any work, the plan alone is not
    assert main(["plan", "inertial_swimmer_3", "--goal", "0.3,0,0", "--execute", "open",
                 "--out", str(tmp_path / "e")]) == 1
    assert "--execute none" in capsys.readouterr().err
    # the car cannot turn: refused at once, naming why, before any gait is optimised
    assert main(["plan", "diff_drive_3wheel", "--goal", "0,1,0", "--out", str(tmp_path / "d")]) == 1
    err = capsys.readouterr().err
    assert "theta" in err and "curl-free" in err
    # wheels that overconstrain the body: no gait to optimise (the optimiser would slip them), and a given gait
    # that slips them is refused, each naming the wheels and the way out; nothing is written
    assert main(["plan", "kinematic_snake_5", "--goal", "0.3,0.1,0.3", "--out", str(tmp_path / "f")]) == 1
    err = capsys.readouterr().err
    assert "5 nonslip wheels" in err and "--gaits" in err
    from drake_geomp.optimization.gait_library import reference_gait

    slipping = tmp_path / "slipping.json"
    reference_gait(systems("kinematic_snake_5")).save(slipping)
    assert main(["plan", "kinematic_snake_5", "--goal", "0.3,0.1,0.3", "--gaits", f"x={slipping}",
                 "--gaits", f"theta={slipping}", "--out", str(tmp_path / "f")]) == 1
    err = capsys.readouterr().err
    assert "wheels slip" in err and "slipping.json" in err and "%" in err
    assert not (tmp_path / "f").exists()
    assert not any((tmp_path / name).exists() for name in "bcde")


def test_gaits_given_by_file_are_checked(tmp_path, capsys, shipped_systems_loaded_once):
    bad = tmp_path / "g.json"
    Gait.circle("swimmer_6", 5, radius=0.3).save(bad)
    assert main(["plan", "swimmer_3", "--goal", "0.3,0,0", "--gaits", f"x={bad}", "--out", str(tmp_path / "o")]) == 1
    assert "swimmer_6" in capsys.readouterr().err
    assert main(["plan", "swimmer_3", "--goal", "0.3,0,0", "--gaits", f"y={bad}", "--out", str(tmp_path / "o")]) == 1
    assert "KIND=GAIT.json" in capsys.readouterr().err


@pytest.mark.slow
def test_the_plan_run_in_drake_converges_to_the_prediction_as_inertia_vanishes(swimmer):
    from drake_geomp.planning import execute
    from drake_geomp.simulation import PlanarWorld

    dut, prims = swimmer
    plan = plan_to(dut, prims, PlanRequest(goal_pose(0.3, 0.15, 0.5)))
    errors = []
    for eps in (0.02, 0.01):
        run = execute(dut, plan, PlanarWorld(dut, eps=eps, accuracy=1e-5), prims)
        errors.append(run.error["position"] + run.error["heading"])
        assert run.max_tracking_error < 1e-3
    assert errors[0] < 1e-2
    assert 1.6 < errors[0] / errors[1] < 2.5  # first order in eps


@pytest.mark.slow
def test_closed_loop_reaches_the_goal_under_model_error_that_open_loop_misses(swimmer):
    from drake_geomp.planning import execute
    from drake_geomp.simulation import ModelError, PlanarWorld

    dut, prims = swimmer
    plan = plan_to(dut, prims, PlanRequest(goal_pose(0.6, 0.3, 1.0)))
    error = ModelError(drag_ratio=1.2, masses=(1.1, 0.9, 1.0))
    open_run = execute(dut, plan, PlanarWorld(dut, error), prims)
    closed = execute(dut, plan, PlanarWorld(dut, error), prims, closed_loop=True)
    assert not open_run.success and open_run.error["position"] > 0.05
    assert closed.success and closed.replans >= plan.cycles - 1


@pytest.mark.slow
def test_the_readme_python_example_runs(monkeypatch, capsys):
    text = (RESULTS.parent / "README.md").read_text()
    section = text[text.index("\n## Python\n"):]
    begin = section.index("```python\n") + len("```python\n")
    code = section[begin:section.index("\n```", begin)]
    assert "plan_to" in code
    monkeypatch.chdir(RESULTS.parent)
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "position" in out and "heading" in out


def test_ctrl_c_during_a_run_keeps_the_plan(tmp_path, monkeypatch, shipped_systems_loaded_once):
    import drake_geomp.planning as planning

    def interrupted(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(planning, "execute", interrupted)
    out = tmp_path / "plan"
    assert main(["plan", "swimmer_3", "--goal", "0.3,0.1,0", "--results", str(RESULTS), "--out", str(out)]) == 130
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "plan.png", "predicted_path.csv"]


def test_the_wheeled_snake_world_tends_to_the_kinematic_prediction_at_first_order(systems):
    """The wheels as stiff lateral dampers (run by Radau): the error of one cycle against the connection's
    prediction falls as the inertia scale eps does."""
    from drake_geomp.optimization.gait_library import reference_gait
    from drake_geomp.planning.plan_model import Plan
    from drake_geomp.planning.shape_paths import Piece
    from drake_geomp.simulation import PlanarWorld

    dut = systems("kinematic_snake_3")
    gait = reference_gait(dut)
    piece = Piece(gait, 1.0, 1)
    predicted = piece_motion(dut, piece).displacement
    plan = Plan(dut.name, predicted, [piece], gait(np.array([0.0]))[0])
    errors = []
    for eps in (1e-4, 1e-5):
        world = PlanarWorld(dut, eps=eps)
        world.start(plan.schedule)
        world.advance_to(1.0)
        errors.append(np.abs(SE2.to_coords(SE2.inverse(predicted) @ world.pose())).max())
    assert errors[1] < 3e-4 and 5 < errors[0] / errors[1] < 20, errors  # first order: 10


@pytest.mark.slow
def test_the_wheeled_snake_world_runs_its_max_efficiency_gait_under_a_mass_error(systems):
    """Near the singular shapes a large implicit step once threw the world off its slow motion and the steps
    shrank to 1e-6 s for good (a cycle never finished, with unequal link masses or equal ones): with the
    step capped, a cycle takes a bounded number of steps and ends where the connection says."""
    from drake_geomp.optimization import optimize_gait
    from drake_geomp.optimization.gait_library import reference_gait
    from drake_geomp.planning.plan_model import Plan
    from drake_geomp.planning.shape_paths import Piece
    from drake_geomp.simulation import ModelError, PlanarWorld

    dut = systems("kinematic_snake_3")
    result = optimize_gait(dut, reference_gait(dut), progress=None)
    assert result.success
    piece = Piece(result.gait, 1.0, 1)
    predicted = piece_motion(dut, piece).displacement
    plan = Plan(dut.name, predicted, [piece], result.gait(np.array([0.0]))[0])
    for masses in ((1.08, 0.93, 1.0), (1.0, 1.0, 1.0)):
        world = PlanarWorld(dut, ModelError(masses=masses))
        world.start(plan.schedule)
        world.advance_to(1.0)
        assert world.integrator_steps < 2000, (masses, world.integrator_steps)
        # First order in eps = 1e-5 near the singular shapes: about 2e-3 (module doc of plan_execution).
        assert np.abs(SE2.to_coords(SE2.inverse(predicted) @ world.pose())).max() < 5e-3, masses


def test_a_stalled_world_is_stopped_with_an_error_that_names_it(systems):
    """The stall guard: steps that advance the world by almost nothing for STALL_WINDOW steps fail the run;
    steady steps of the cap's size never do."""
    from pydrake.systems.framework import EventStatus

    from drake_geomp.simulation import PlanarWorld
    from drake_geomp.simulation import plan_execution as pe

    class Clock:
        def __init__(self, t):
            self.t = t

        def get_time(self):
            return self.t

    world = PlanarWorld(systems("kinematic_snake_3"))
    steady = world._stall_monitor(0.002)
    failed = EventStatus.Severity.kFailed
    assert all(steady(Clock(k * 0.002)).severity() != failed for k in range(3 * pe.STALL_WINDOW))
    stuck = world._stall_monitor(0.002)
    statuses = [stuck(Clock(0.25 + k * 8e-7)) for k in range(pe.STALL_WINDOW + 1)]
    assert all(s.severity() != failed for s in statuses[:pe.STALL_WINDOW])
    assert statuses[-1].severity() == failed and "0.2516" in statuses[-1].message()


def _limited_swimmer(tmp_path, effort: float, speed: float):
    """swimmer_3 as a user's system file whose URDF gives each joint a motor (effort limit) and a speed limit."""
    urdf = (models_dir() / "swimmer_3.urdf").read_text()
    urdf = urdf.replace('<limit lower="-2.5" upper="2.5"/>',
                        f'<limit lower="-2.5" upper="2.5" effort="{effort}" velocity="{speed}"/>')
    motors = "".join(f'<transmission name="m{j}"><type>transmission_interface/SimpleTransmission</type>'
                     f'<joint name="joint_{j}"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>'
                     f'<actuator name="motor_{j}"/></transmission>' for j in (1, 2))
    (tmp_path / "limited.urdf").write_text(urdf.replace("</robot>", motors + "</robot>"))
    config = (models_dir().parent / "systems" / "swimmer_3.yaml").read_text()
    config = config.replace("urdf: package://drake_geomp/swimmer_3.urdf", "urdf: limited.urdf")  # its gaits fit
    (tmp_path / "limited.yaml").write_text(config)
    from drake_geomp.mechanics import load_system

    return load_system(str(tmp_path / "limited.yaml"))


def test_a_drag_robots_motor_torque_is_the_power_metric_times_the_shape_velocity(tmp_path):
    """The planar plan's torque model, tau = M(r) r_dot, against Drake: the drag wrenches on every link at the
    connection's body velocity, mapped to generalized forces, balance on the base and give the joints' torques."""
    from pydrake.multibody.tree import JacobianWrtVariable

    from drake_geomp.simulation.drag_field_simulation import drag_wrenches

    dut = _limited_swimmer(tmp_path, 1.0, 10.0)
    plant, ctx = dut.plant, dut.context
    frames = dut.constraint_frames_in(plant)
    rng = np.random.default_rng(4)
    for _ in range(3):
        r, r_dot = rng.uniform(-1.0, 1.0, 2), rng.normal(size=2)
        v = dut.plant_velocities(r, r_dot)
        plant.SetVelocities(ctx, v)
        tau = np.zeros(plant.num_velocities())
        for body, p_B, F_W in drag_wrenches(plant, ctx, frames, dut.W):
            J = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, body.body_frame(), p_B,
                                                  plant.world_frame(), plant.world_frame())
            tau += J.T @ F_W.get_coeffs()
        motors = -(tau @ dut.S_v)  # what the motors supply against the drag, per shape variable
        np.testing.assert_allclose(motors, dut.metric(r) @ r_dot, atol=1e-10 * max(1.0, np.abs(motors).max()))
        np.testing.assert_allclose(np.delete(tau, np.flatnonzero(np.abs(dut.S_v).sum(axis=1))), 0.0,
                                   atol=1e-10 * max(1.0, np.abs(tau).max()))


def test_a_planar_plan_keeps_its_motors_within_their_limits(tmp_path):
    """Torques and speeds scale with the rate: a plan that breaks a limit at the default period gets the period
    that just keeps it; within --time it is refused, naming the limit and the shortest time."""
    from drake_geomp.planning.plan_limits import schedule_limits

    free = _limited_swimmer(tmp_path, 1e6, 1e6)
    prims = anchored(free, load_primitives(free, published_sources(free, RESULTS)))
    goal = goal_pose(0.4, 0.1, 0.3)
    nominal = plan_to(free, prims, PlanRequest(goal))
    at_one = schedule_limits(free, nominal, collision=False)
    tight = _limited_swimmer(tmp_path, 0.5 * at_one["torque_ratio"] * 1e6, 1e6)  # half the torque needed at 1 s
    prims = anchored(tight, load_primitives(tight, published_sources(tight, RESULTS)))
    plan = plan_to(tight, prims, PlanRequest(goal))
    assert plan.period == pytest.approx(2.0 * nominal.period, rel=1e-2)
    assert plan.limits["torque_ratio"] == pytest.approx(1.0, abs=2e-3) and plan.limits["holds"]
    np.testing.assert_allclose(SE2.to_coords(plan.final_pose), SE2.to_coords(nominal.final_pose), atol=1e-9)
    with pytest.raises(UserError, match=r"within --time 5 s.*torque: .* give --time ([\d.]+) or more") as e:
        plan_to(tight, prims, PlanRequest(goal, time=5.0))
    needed = float(re.search(r"give --time ([\d.]+)", str(e.value)).group(1))
    assert needed == pytest.approx(2.0 * nominal.duration, rel=1e-2)
    assert plan_to(tight, prims, PlanRequest(goal, time=needed)).limits["holds"]


@pytest.mark.slow
def test_anchoring_never_moves_a_gait_towards_the_singular_shapes(systems):
    """kinematic_snake_3's turning gait, moved so its loop passes the forward gait's anchor, ran through the
    shapes where the wheels' axles meet (and was predicted to turn 2.3 rad where its own loop turns 0.3): every
    anchored primitive keeps the optimiser's distance from them, and the move refused is one that would not."""
    from drake_geomp.app import plan_primitives
    from drake_geomp.geometry import Gait
    from drake_geomp.optimization.singular_shapes import VERIFY_SLACK, singular_distance
    from drake_geomp.planning.shape_paths import nearest_phase

    dut = systems("kinematic_snake_3")
    prims = plan_primitives(dut, {}, RESULTS, lambda _m: None, {})
    kept = anchored(dut, prims)
    for kind in ("x", "theta"):
        for p in kept.of(kind):
            near = singular_distance(dut, p.gait)
            assert near["distance"] >= near["limit"] * (1 - VERIFY_SLACK), (kind, near)
    turn = prims.best("theta")
    shifted = phase_shifted(turn.gait, nearest_phase(turn.gait, kept.anchor))
    moved = Gait(shifted.system, shifted.a0 + (kept.anchor - shifted(0.0)), shifted.a, shifted.b)
    assert singular_distance(dut, moved)["distance"] < 0.5 * singular_distance(dut, moved)["limit"]
    assert abs(kept.best("theta").step) == pytest.approx(abs(turn.step), rel=1e-6)
    # The two gaits lie on the two sides of those shapes, so the transition joining them crosses them: no plan
    # (its prediction would integrate through the singular connection).
    with pytest.raises(UserError, match="transition .* passes within .* of the shapes where the constraints lose rank"):
        plan_to(dut, kept, PlanRequest(goal_pose(0.14, -1.13, -2.88)))
