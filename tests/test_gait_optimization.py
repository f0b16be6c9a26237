"""Gait optimization: exact gradients, the optimum against sysplotter, the command's files."""

import json
from pathlib import Path

import numpy as np
import pytest

from drake_geomp.cli import main
from drake_geomp.coordinate_optimization import optimize_coordinates
from drake_geomp.displacement import magnus6, magnus6_with_jacobian
from drake_geomp.gait import Gait
from drake_geomp.gait_library import leg_pairs, reference_gait
from drake_geomp.gait_optimization import (
    EfficiencyObjective,
    ExactEfficiencyObjective,
    GaitOptimizationOptions,
    _Parametrization,
    optimize_gait,
)
from drake_geomp.lie_groups import SE2, SO3
from drake_geomp.optimal_frame import optimal_displacement_report

SYSPLOTTER_EFFICIENCY = 0.110949  # exact re-evaluation of sysplotter's stored stroke (test_displacement)
# Central differences of the objectives with h = 1e-6 (values ~0.1, smooth).
GRADIENT_TOL = 1e-6


@pytest.mark.parametrize("G", [SE2, SO3], ids=["SE2", "SO3"])
def test_magnus_step_jacobian(G):
    rng = np.random.default_rng(0)
    h_xi = 0.3 * rng.normal(size=(4, 3, 3))
    d = rng.normal(size=(4, 3, 3, 1))
    _, dom = magnus6_with_jacobian(G, h_xi, d)
    h = 1e-6
    numeric = (magnus6(G, h_xi + h * d[..., 0]) - magnus6(G, h_xi - h * d[..., 0])) / (2 * h)
    np.testing.assert_allclose(dom[..., 0], numeric, atol=1e-8)


@pytest.mark.parametrize("name", ["swimmer_6", "cassie_reduced"])
@pytest.mark.parametrize("cls", [ExactEfficiencyObjective, EfficiencyObjective], ids=["exact", "cbvi"])
def test_objective_gradients_match_finite_differences(systems, name, cls):
    dut = systems(name)
    gait = reference_gait(dut, 0.6)
    param = _Parametrization(dut.n, gait.order)
    objective = cls(dut, param, optimize_coordinates(dut, gait), dut.direction_index, GaitOptimizationOptions())
    c = param.to_coefficients(gait)
    f, g, info = objective.value_and_gradient(c)
    rng = np.random.default_rng(1)
    d = rng.normal(size=len(c))
    h = 1e-6
    fp, _, ip = objective.value_and_gradient(c + h * d)
    fm, _, im = objective.value_and_gradient(c - h * d)
    assert g @ d == pytest.approx((fp - fm) / (2 * h), abs=GRADIENT_TOL)
    np.testing.assert_allclose(info["g_vector"] @ d, (ip["vector"] - im["vector"]) / (2 * h), atol=GRADIENT_TOL)


def test_exact_objective_is_the_reported_efficiency(systems):
    dut = systems("cassie_reduced")
    gait = reference_gait(dut, 0.6)
    coords = optimize_coordinates(dut, gait)
    param = _Parametrization(dut.n, gait.order)
    eff, _, _ = ExactEfficiencyObjective(dut, param, coords, dut.direction_index,
                                         GaitOptimizationOptions()).value_and_gradient(param.to_coefficients(gait))
    report = optimal_displacement_report(dut, gait, exact="simulator", coords=coords)
    assert eff == pytest.approx(report["efficiency"], rel=1e-8)


def test_three_link_optimum_beats_sysplotters_stroke(systems):
    dut = systems("swimmer_3")
    result = optimize_gait(dut, reference_gait(dut, 0.8), progress=None)
    assert result.success, result.status
    report = optimal_displacement_report(dut, result.gait, exact="simulator")
    assert report["efficiency"] >= SYSPLOTTER_EFFICIENCY
    assert report["efficiency"] == pytest.approx(result.efficiency_exact, rel=5e-3)
    # No net turning or drift beyond the band.
    assert abs(report["exact"][2]) < 0.02 * report["exact"][0]
    t = 2 * np.pi * np.arange(2048) / 2048
    dut.check_shape(result.gait(t))


def test_leg_symmetry_is_kept(systems):
    dut = systems("cassie_reduced")
    options = GaitOptimizationOptions(max_iterations=5, rounds=1)
    result = optimize_gait(dut, reference_gait(dut, 0.6), options=options, progress=None)
    left, right = leg_pairs(dut)
    t = np.linspace(0, 2 * np.pi, 13)
    r = result.gait(t)
    np.testing.assert_allclose(r[:, right], result.gait(t - np.pi)[:, left], atol=1e-12)


def test_optimize_command_writes_its_files(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["optimize", "swimmer_3", "--out", str(out), "--json"]) == 0
    result = json.loads((out / "result.json").read_text())
    for key in ("efficiency_exact", "efficiency_cbvi", "displacement_exact", "solver", "status", "iterations", "wall_time_s"):
        assert key in result
    assert result["solver"] == "snopt" and result["success"]
    Gait.load(out / "gait.json")
    assert (out / "config.yaml").is_file() and (out / "provenance.json").is_file()


def test_failed_solve_writes_nothing_and_keeps_old_results(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "gait.json").write_text("keep me")
    code = main(["optimize", "swimmer_3", "--out", str(out), "--max-iterations", "1"])
    err = capsys.readouterr().err
    assert code == 1 and "did not converge" in err and "snopt" in err
    assert (out / "gait.json").read_text() == "keep me" and not (out / "result.json").exists()


def test_interrupted_run_keeps_the_best_gait(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["optimize", "swimmer_6", "--out", str(out), "--time-limit", "3"])
    assert code == 130
    result = json.loads((out / "result.json").read_text())
    assert result["interrupted"] and Path(out / "gait.json").is_file()


def test_ipopt_option(systems):
    dut = systems("swimmer_3")
    options = GaitOptimizationOptions(solver="ipopt", max_iterations=40, rounds=1)
    start = reference_gait(dut, 0.8)
    result = optimize_gait(dut, start, options=options, progress=None)
    assert result.solver == "ipopt" and "ipopt status" in result.status
    param = _Parametrization(dut.n, start.order)
    e0, _, _ = ExactEfficiencyObjective(dut, param, optimize_coordinates(dut, start), 0,
                                        options).value_and_gradient(param.to_coefficients(start))
    assert result.efficiency_exact > e0
