"""Fixed-step optimisation and gait families: the step is met, and the family agrees with ``optimize``.

The theory the tests hold: the max-efficiency gait c_opt maximises step / cost over every gait, so
the cheapest gait for its own step s_opt costs what it does (cost per step = 1 / efficiency there), and
every other member of the family costs more per step.
"""

import dataclasses as dc
import json

import numpy as np
import pytest

from drake_geomp.app import main
from drake_geomp.errors import UserError
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import models_dir
from drake_geomp.optimization import GaitOptimizationOptions, SolverOptions, optimize_gait, parse_step, verify_gait
from drake_geomp.optimization.step_goal import step_goal

OPTIMUM = models_dir().parent / "results" / "gaits" / "swimmer_3.json"
OPTIONS = GaitOptimizationOptions(solver=SolverOptions(progress_every=0))


@pytest.fixture(scope="module")
def swimmer(systems):
    dut = systems("swimmer_3")
    gait = Gait.load(OPTIMUM)
    _, exact, _, violations = verify_gait(dut, gait, 0, OPTIONS)
    assert not violations
    return dut, gait, exact


@pytest.fixture(scope="module")
def at_optimum(swimmer):
    dut, gait, exact = swimmer
    return optimize_gait(dut, gait, options=dc.replace(OPTIONS, step={"x": float(exact.vector[0])}), progress=None)


def test_step_text_is_parsed_and_bad_steps_are_named(systems):
    assert parse_step("x=0.05, theta=-0.2") == {"x": 0.05, "theta": -0.2}
    for text, names in (("x", "NAME=VALUE"), ("x=1,x=2", "twice"), ("", "empty"), ("x=a", "NAME=VALUE")):
        with pytest.raises(UserError, match=names):
            parse_step(text)
    dut = systems("swimmer_3")
    goal = step_goal(dut, {"x": 0.05, "theta": 0.2}, 0.01)
    assert goal.main == 2 and goal.size == pytest.approx(np.hypot(0.05, 0.2)) and goal.text() == "x=0.05,theta=0.2"
    lo, hi = goal.bounds()
    np.testing.assert_allclose(hi, [goal.tolerance, 0.01, goal.tolerance])
    # The held y is a residual of its own value: 0.01 of the step's size is exactly at the band.
    assert goal.excess([0.05, 0.01 * goal.size, 0.2]) == pytest.approx(0.0, abs=1e-12)
    for step, words in (({"rot_x": 1.0}, "not a component"), ({"x": 0.0}, "nonzero")):
        with pytest.raises(UserError, match=words):
            step_goal(dut, step, 0.01)
    with pytest.raises(UserError, match="half a turn"):
        step_goal(systems("cassie_reduced"), {"rot_y": 3.2}, 0.01)


def test_the_step_of_the_max_efficiency_gait_costs_what_that_gait_does(swimmer, at_optimum):
    """c_opt is feasible for its own step, so the cheapest gait for it costs no more; c_opt is a local
    maximum of the efficiency, so nothing much cheaper lies nearby."""
    _, _, exact = swimmer
    r = at_optimum
    assert r.outcome == "solved" and not r.violations
    ratio = r.cost_exact / exact.cost
    assert 0.995 < ratio <= 1 + 1e-4
    np.testing.assert_allclose(r.displacement_exact[0], exact.vector[0], rtol=2e-4)
    assert np.abs(r.displacement_exact[1:]).max() <= 0.0102 * abs(exact.vector[0])


@pytest.mark.parametrize("factor", [0.5, pytest.param(1.6, marks=pytest.mark.slow)])
def test_other_steps_cost_more_per_step(swimmer, at_optimum, factor):
    dut, gait, exact = swimmer
    s = factor * float(exact.vector[0])
    r = optimize_gait(dut, at_optimum.gait, options=dc.replace(OPTIONS, step={"x": s}), progress=None)
    assert r.outcome == "solved"
    np.testing.assert_allclose(r.displacement_exact[0], s, rtol=2e-4)
    # Cost per step above the optimum's: the efficiency of every gait is at most the best one's.
    assert r.cost_exact / s > at_optimum.cost_exact / float(exact.vector[0])
    assert r.efficiency_exact < exact.efficiency


@pytest.mark.slow
def test_a_step_no_gait_reaches_is_refused_with_its_reason(tmp_path, capsys):
    """The 3-link swimmer within its joint limits steps about 0.3 at most: x=1 is out of reach."""
    code = main(["optimize", "swimmer_3", "--step", "x=1", "--out", str(tmp_path / "far")])
    err = capsys.readouterr().err
    assert code == 1 and "cannot make the step x=1" in err and "the step x=1 asks 1" in err


def test_family_command_writes_members_table_and_figure(tmp_path, capsys, swimmer):
    _, _, exact = swimmer
    s_opt = float(exact.vector[0])
    out = tmp_path / "family"
    steps = f"{0.7 * s_opt:.6g},{1.25 * s_opt:.6g}"
    assert main(["family", "swimmer_3", "--direction", "x", "--from", str(OPTIMUM), "--steps", steps,
                 "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["members"] == 3 and summary["solved"] == 3
    assert summary["consistency"] == pytest.approx(1.0, abs=5e-3)
    for name in ("family.csv", "family.md", "family.json", "family.png", "optimum.json", "config.yaml",
                 "provenance.json"):
        assert (out / name).is_file(), name
    lines = (out / "family.csv").read_text().splitlines()
    assert len(lines) == 4 and lines[0].startswith("step,component,outcome,cost,efficiency,cost_per_step")
    gaits = sorted((out / "members").glob("*.json"))
    assert len(gaits) == 3
    # Each saved member makes its step.
    rows = [dict(zip(lines[0].split(","), line.split(","))) for line in lines[1:]]
    for row in rows:
        assert row["outcome"] == "solved"
    assert float(summary["least_cost_per_step"]) == pytest.approx(min(float(r["cost_per_step"]) for r in rows))
    # A second run into the folder is refused without --overwrite.
    assert main(["family", "swimmer_3", "--from", str(OPTIMUM), "--out", str(out)]) == 1


@pytest.mark.slow
def test_steering_grid_members_make_both_components(tmp_path, capsys, swimmer):
    dut, _, exact = swimmer
    s_opt = float(exact.vector[0])
    out = tmp_path / "grid"
    assert main(["family", "swimmer_3", "--direction", "x", "--from", str(OPTIMUM), "--steps", f"{s_opt:.8g}",
                 "--steer", "theta", "--steer-steps", "0.05", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["members"] == 2 and summary["solved"] == 2
    lines = (out / "family.csv").read_text().splitlines()
    header = lines[0].split(",")
    rows = [dict(zip(header, line.split(","))) for line in lines[1:]]
    steered = next(r for r in rows if float(r["steer"]) == 0.05)
    gait = Gait.load(out / steered["gait"])
    opts = dc.replace(OPTIONS, step={"x": s_opt, "theta": 0.05})
    _, measured, _, violations = verify_gait(dut, gait, 2, opts)
    assert not violations
    np.testing.assert_allclose(measured.vector[[0, 2]], [s_opt, 0.05], rtol=2e-4)
    assert (out / "family.png").is_file()


def test_steer_needs_its_steps_and_another_component(tmp_path):
    out = str(tmp_path / "g")
    assert main(["family", "swimmer_3", "--steer", "theta", "--out", out]) == 1
    assert main(["family", "swimmer_3", "--direction", "x", "--steer", "x", "--steer-steps", "0.1", "--out", out]) == 1


@pytest.mark.slow
def test_small_steps_cost_as_the_square_root_of_the_step(swimmer):
    """Near zero the cheapest loop is a small circle where the curvature peaks: its step grows as the area
    it encloses, its path length as its size, so cost ~ step^(1/2)."""
    from drake_geomp.optimization import follow_family
    from drake_geomp.optimization.gait_family import local_slopes

    dut, gait, exact = swimmer
    s_opt = float(exact.vector[0])
    members = follow_family(dut, gait, "x", s_opt, OPTIONS, steps=[0.04 * s_opt, 0.02 * s_opt], progress=None)
    assert all(m.solved for m in members)
    (_, _, slope), = [s for s in local_slopes(members) if s[1] < s_opt]
    assert slope == pytest.approx(0.5, abs=0.03)


def test_members_below_the_optimum_re_solve_the_coordinates_at_every_evaluation_and_above_try_both_ways(
        swimmer, monkeypatch):
    """Down the family, members re-solve the optimal coordinates at every evaluation; up it, each is solved
    both with a first round with them fixed and re-solving them throughout, and the cheaper is kept."""
    from drake_geomp.optimization import gait_family

    dut, gait, exact = swimmer
    s_opt = float(exact.vector[0])
    runs = {}

    def recording(system, seed, options, **kwargs):
        result = optimize_gait(system, seed, options=options, **kwargs)
        runs.setdefault(options.step["x"], []).append((options.coordinates.update, result))
        return result

    monkeypatch.setattr(gait_family, "optimize_gait", recording)
    members = gait_family.follow_family(dut, gait, "x", s_opt, OPTIONS, steps=[0.7 * s_opt, 1.1 * s_opt],
                                        progress=None)
    assert all(m.solved for m in members)
    assert {step: [mode for mode, _ in r] for step, r in runs.items()} == {
        s_opt: ["evaluation"], 0.7 * s_opt: ["evaluation"], 1.1 * s_opt: ["hybrid", "evaluation"]}
    at = {m.step: m for m in members}
    up = at[1.1 * s_opt]
    assert up.result.cost_exact == min(r.cost_exact for _, r in runs[1.1 * s_opt])
    assert up.evaluations == sum(r.evaluations for _, r in runs[1.1 * s_opt])
    # Both kinds meet their step and cost more per step than the max-efficiency gait.
    for step in (0.7 * s_opt, 1.1 * s_opt):
        assert at[step].result.displacement_exact[0] == pytest.approx(step, rel=2e-3)
        assert at[step].result.cost_exact / step > at[s_opt].result.cost_exact / s_opt * (1 - 1e-4)


@pytest.mark.parametrize("component, direction", [("rot_y", "pitch")])
def test_a_rotation_step_moves_in_the_direction_of_its_component(tmp_path, component, direction):
    """A free-floating step names rotation-vector components (rot_x, rot_y, rot_z); the run then optimises
    along the direction that component measures (roll, pitch, yaw), not a direction called rot_y."""
    out = tmp_path / "step"
    code = main(["optimize", "cassie_reduced", "--step", f"{component}=0.05", "--max-iterations", "2",
                 "--out", str(out)])
    assert code in (0, 4)  # two iterations need not meet the step; the run itself must go through
    result = json.loads((out / "result.json").read_text())
    assert result["direction"] == direction
    assert result["displacement_exact"][1] > 0.5 * max(abs(v) for v in result["displacement_exact"])


def test_a_family_in_a_direction_the_symmetry_closes_is_refused_and_no_symmetry_frees_it(tmp_path, capsys,
                                                                                         monkeypatch):
    """cassie_reduced's declared symmetry cancels roll: the family says so and names --no-symmetry, which the
    family command then passes on to every solve."""
    from drake_geomp.app import family_runs

    assert main(["family", "cassie_reduced", "--direction", "roll", "--out", str(tmp_path / "a")]) == 1
    err = capsys.readouterr().err
    assert "cannot move in roll" in err and "--no-symmetry" in err
    seen = {}

    def captured(system, direction, out_dir, options, **kwargs):
        seen.update(direction=direction, symmetry=options.symmetry)
        raise UserError("stopped here by the test")

    monkeypatch.setattr(family_runs, "run_family", captured)
    assert main(["family", "cassie_reduced", "--direction", "roll", "--no-symmetry",
                 "--out", str(tmp_path / "b")]) == 1
    assert seen == {"direction": "roll", "symmetry": False}
