"""Gait optimization: exact gradients, the optimum against sysplotter, the command's files."""

import json

import numpy as np
import pytest

from drake_geomp.analysis import optimal_displacement_report
from drake_geomp.app import main
from drake_geomp.errors import UserError
from drake_geomp.geometry import SE2, SO3, FourierParametrization, Gait, magnus6, optimize_coordinates
from drake_geomp.geometry.displacement import magnus6_with_jacobian
from drake_geomp.optimization import (
    CbviEfficiency,
    CoordinateOptions,
    ExactEfficiency,
    GaitOptimizationOptions,
    SolverOptions,
    optimize_gait,
    reference_gait,
    verify_gait,
)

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


@pytest.mark.parametrize("name", ["swimmer_6", "cassie_reduced", "inertial_swimmer_3"])
@pytest.mark.parametrize("cls", [ExactEfficiency, CbviEfficiency], ids=["exact", "cbvi"])
def test_objective_gradients_match_finite_differences(systems, name, cls):
    dut = systems(name)
    gait = reference_gait(dut, 0.6)
    param = FourierParametrization(dut.n, gait.order)
    objective = cls(dut, param, optimize_coordinates(dut, gait), dut.direction_index, GaitOptimizationOptions())
    c = param.to_coefficients(gait)
    e = objective(c)
    rng = np.random.default_rng(1)
    d = rng.normal(size=len(c))
    h = 1e-6
    plus, minus = objective(c + h * d), objective(c - h * d)
    assert e.gradient @ d == pytest.approx((plus.efficiency - minus.efficiency) / (2 * h), abs=GRADIENT_TOL)
    np.testing.assert_allclose(e.vector_gradient @ d, (plus.vector - minus.vector) / (2 * h), atol=GRADIENT_TOL)
    # The cost alone (what a fixed step minimises).
    assert e.cost_gradient @ d == pytest.approx((plus.cost - minus.cost) / (2 * h), abs=GRADIENT_TOL)


def test_exact_objective_is_the_reported_efficiency(systems):
    dut = systems("cassie_reduced")
    gait = reference_gait(dut, 0.6)
    coords = optimize_coordinates(dut, gait)
    param = FourierParametrization(dut.n, gait.order)
    eff = ExactEfficiency(dut, param, coords, dut.direction_index, GaitOptimizationOptions())(
        param.to_coefficients(gait)).efficiency
    report = optimal_displacement_report(dut, gait, exact="simulator", coords=coords)
    assert eff == pytest.approx(report["efficiency"], rel=1e-8)


# A whole optimisation to convergence; CI runs it too (the marker documents it).
@pytest.mark.slow
def test_three_link_optimum_beats_sysplotters_stroke(systems):
    dut = systems("swimmer_3")
    result = optimize_gait(dut, reference_gait(dut, 0.8), progress=None)
    assert result.success, (result.status, result.violations)
    report = optimal_displacement_report(dut, result.gait, exact="simulator")
    assert report["efficiency"] >= SYSPLOTTER_EFFICIENCY
    assert report["efficiency"] == pytest.approx(result.efficiency_exact, rel=1e-6)
    # No net turning or drift beyond the band, in the gait's own optimal coordinates.
    options = GaitOptimizationOptions()
    limit = options.other_directions_band * (1 + options.band_tolerance)
    assert max(abs(report["exact"][1]), abs(report["exact"][2])) <= limit * report["exact"][0]
    t = 2 * np.pi * np.arange(2048) / 2048
    dut.check_shape(result.gait(t))


def test_declared_symmetry_is_kept_with_its_signs(systems):
    dut = systems("cassie_full")
    options = GaitOptimizationOptions(solver=SolverOptions(max_iterations=3, rounds=1, progress_every=0))
    result = optimize_gait(dut, reference_gait(dut, 0.6), options=options, progress=None)
    t = np.linspace(0, 2 * np.pi, 13)
    r = result.gait(t)
    assert {p.sign for p in dut.symmetry_pairs} == {1.0, -1.0}
    for p in dut.symmetry_pairs:
        np.testing.assert_allclose(r[:, p.follower], p.sign * result.gait(t - 2 * np.pi * p.shift)[:, p.leader], atol=1e-12)


def test_reported_constraints_hold_or_are_named(systems):
    """verify_gait measures the band in the gait's own coordinates: a turning gait breaks it by name."""
    dut = systems("swimmer_3")
    turning = Gait.circle("swimmer_3", 2, center=[0.6, 0.0], radius=0.5)
    _, exact, _, violations = verify_gait(dut, turning, 0, GaitOptimizationOptions())
    ratio = max(abs(exact.vector[1]), abs(exact.vector[2])) / abs(exact.vector[0])
    options = GaitOptimizationOptions()
    limit = options.other_directions_band * (1 + options.band_tolerance)
    assert ratio > limit  # this gait turns: off the straight shape, the swimmer curves
    band = [v for v in violations if v.constraint == "other directions band"]
    assert len(band) == 1 and band[0].value == pytest.approx(ratio, rel=1e-12) and band[0].limit == pytest.approx(limit)


def test_a_gait_that_stands_still_is_not_solved(systems):
    """A car whose outer wheels turn together drives straight out and back: every net displacement is
    zero (its heading never changes, so the net drive is the closed integral of an exact form)."""
    dut = systems("diff_drive_3wheel")
    a = np.array([[0.8, 0.3], [0.4, -0.2], [0.8, 0.3]])  # phi_left == phi_right, the middle wheel off the mean
    b = np.array([[0.5, 0.1], [0.9, 0.2], [0.5, 0.1]])
    still = Gait("diff_drive_3wheel", np.zeros(3), a, b)
    _, exact, _, violations = verify_gait(dut, still, 0, GaitOptimizationOptions())
    assert np.abs(exact.vector).max() < 1e-12
    assert [v.constraint for v in violations if v.constraint == "forward motion"] == ["forward motion"]
    # The right wheel out of step with the left swings the heading: the car moves forward, and the
    # same loop run backwards moves it back; only the second is flagged.
    b_moving = np.array([[0.5, 0.1], [0.9, 0.2], [-0.5, 0.4]])
    for sign, flagged in ((1.0, False), (-1.0, True)):
        gait = Gait("diff_drive_3wheel", np.zeros(3), a, sign * b_moving)
        _, exact, _, violations = verify_gait(dut, gait, 0, GaitOptimizationOptions())
        assert sign * exact.efficiency > 1e-6
        assert any(v.constraint == "forward motion" for v in violations) == flagged


def test_optimize_command_writes_its_files(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["optimize", "swimmer_3", "--out", str(out), "--json"]) == 0
    result = json.loads((out / "result.json").read_text())
    for key in ("outcome", "efficiency_exact", "efficiency_cbvi", "displacement_exact", "violations", "solver", "status",
                "evaluations", "wall_time_s"):
        assert key in result
    assert result["solver"] == "snopt" and result["success"] and result["outcome"] == "solved"
    Gait.load(out / "gait.json")
    assert (out / "config.yaml").is_file() and (out / "provenance.json").is_file()


def test_a_solve_that_does_not_converge_keeps_its_gait(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["optimize", "swimmer_3", "--out", str(out), "--max-iterations", "1", "--json"])
    assert code == 4
    result = json.loads((out / "result.json").read_text())
    assert result["outcome"] == "not converged" and not result["success"] and "snopt" in result["status"]
    assert Gait.load(out / "gait.json").system == "swimmer_3"


def test_ipopt_option(systems):
    dut = systems("swimmer_3")
    options = GaitOptimizationOptions(solver=SolverOptions(name="ipopt", max_iterations=40, rounds=1))
    start = reference_gait(dut, 0.8)
    result = optimize_gait(dut, start, options=options, progress=None)
    assert result.solver == "ipopt" and "ipopt status" in result.status
    param = FourierParametrization(dut.n, start.order)
    e0 = ExactEfficiency(dut, param, optimize_coordinates(dut, start), 0, options)(param.to_coefficients(start))
    assert result.efficiency_exact > e0.efficiency


@pytest.mark.parametrize("name", ["swimmer_3", "cassie_reduced"])
def test_start_frame_derivative_gives_the_gradient_in_the_gaits_own_coordinates(systems, name):
    """With the start-frame Jacobian, the exact objective's gradient is that of the efficiency re-measured
    in each gait's own optimal coordinates (finite differences that re-solve the coordinates)."""
    from drake_geomp.geometry import optimal_coordinates_and_start_frame_jacobian

    dut = systems(name)
    gait = reference_gait(dut, 0.6)
    param = FourierParametrization(dut.n, gait.order)
    options = GaitOptimizationOptions()
    c = param.to_coefficients(gait)

    def own_efficiency(cc):
        g = param.to_gait(dut.name, cc)
        return ExactEfficiency(dut, param, optimize_coordinates(dut, g), dut.direction_index, options)(cc).efficiency

    coords = optimize_coordinates(dut, gait)
    objective = ExactEfficiency(dut, param, coords, dut.direction_index, options)
    fixed = objective(c).gradient
    objective.start_frame_drift = (c, optimal_coordinates_and_start_frame_jacobian(dut, gait)[1])
    with_drift = objective(c)
    rng = np.random.default_rng(2)
    d = rng.normal(size=len(c))
    h = 1e-5
    numeric = (own_efficiency(c + h * d) - own_efficiency(c - h * d)) / (2 * h)
    assert with_drift.efficiency == pytest.approx(objective.__class__(dut, param, coords, dut.direction_index,
                                                                      options)(c).efficiency, rel=1e-12)
    assert with_drift.gradient @ d == pytest.approx(numeric, rel=1e-3, abs=1e-5)
    # The fixed-coordinates gradient alone misses the coordinates' turn (the test can fail).
    assert abs(fixed @ d - numeric) > 10 * abs(with_drift.gradient @ d - numeric)


def test_the_exact_objective_settles_only_in_the_gaits_own_coordinates(systems):
    """hybrid, exact objective: one fixed round, then rounds that re-solve the coordinates until they settle."""
    dut = systems("swimmer_3")
    lines = []
    options = GaitOptimizationOptions(solver=SolverOptions(progress_every=0))
    result = optimize_gait(dut, reference_gait(dut, 0.8), options=options, progress=lines.append)
    rounds = [line for line in lines if line.startswith("round ")]
    assert rounds[0].startswith("round 1 (coordinates fixed)")
    assert all(line.startswith(f"round {i + 2} (coordinates re-solved per evaluation)")
               for i, line in enumerate(rounds[1:]))
    assert len(rounds) >= 2 and result.success
    # With the exact derivative the solver converges there (SNOPT info 1), not "cannot improve" (41).
    assert "snopt info 1)" in rounds[-1]


@pytest.mark.slow
def test_a_fixed_cbvi_round_at_its_iteration_cap_hands_over_to_re_solved_coordinates(systems):
    """hybrid, cBVI objective: after a fixed round that stops at its cap, the next round re-solves the coordinates."""
    dut = systems("swimmer_3")
    lines = []
    options = GaitOptimizationOptions(objective="cbvi", solver=SolverOptions(max_iterations=2, rounds=2, progress_every=0),
                                      coordinates=CoordinateOptions(live_iterations=2))
    optimize_gait(dut, reference_gait(dut, 0.8), options=options, progress=lines.append)
    rounds = [line for line in lines if line.startswith("round ")]
    assert "round 1 (coordinates fixed): kIterationLimit" in rounds[0]
    assert rounds[1].startswith("round 2 (coordinates re-solved per evaluation)")
    # With a cap that is not reached, the second round keeps the coordinates fixed.
    lines.clear()
    optimize_gait(dut, reference_gait(dut, 0.8), options=options.with_(solver={"max_iterations": 300}),
                  progress=lines.append)
    rounds = [line for line in lines if line.startswith("round ")]
    assert "kIterationLimit" not in rounds[0] and rounds[1].startswith("round 2 (coordinates fixed)")


@pytest.mark.parametrize("name", ["swimmer_6", "cassie_reduced"])
def test_cbvi_value_alone_is_the_objective_with_gradients(systems, name):
    """The checks' gradient-free cBVI equals the optimised one to round-off."""
    dut = systems(name)
    gait = reference_gait(dut, 0.6)
    param = FourierParametrization(dut.n, gait.order)
    objective = CbviEfficiency(dut, param, optimize_coordinates(dut, gait), dut.direction_index,
                               GaitOptimizationOptions())
    c = param.to_coefficients(gait)
    full, alone = objective(c), objective.value(c)
    np.testing.assert_allclose(alone.vector, full.vector, rtol=1e-12, atol=1e-14)
    assert alone.efficiency == pytest.approx(full.efficiency, rel=1e-12)
    assert alone.cost == pytest.approx(full.cost, rel=1e-12)


def test_an_unknown_snopt_qp_solver_is_refused(systems):
    with pytest.raises(UserError, match="QN"):
        optimize_gait(systems("swimmer_3"), reference_gait(systems("swimmer_3"), 0.8),
                      options=GaitOptimizationOptions(solver=SolverOptions(snopt_qp_solver="LU")), progress=None)


@pytest.mark.slow
def test_the_joint_limit_active_set_reaches_the_optimum_of_all_rows(systems):
    """Holding only the rows near a bound (then all, if a left-out one breaks) ends where holding every row
    does, inside every sampled limit."""
    from drake_geomp.geometry import uniform_phases

    system = systems("swimmer_3")
    gait = reference_gait(system, 1.2)  # a loop near the +-2.5 rad limits: rows near a bound from the start
    base = GaitOptimizationOptions(solver=SolverOptions(progress_every=0, rounds=2))
    results = {mode: optimize_gait(system, gait, options=base.with_(solver={"limit_rows": mode}), progress=None)
               for mode in ("active", "all")}
    for result in results.values():
        r = result.gait(uniform_phases(base.quadrature.limit_samples))
        assert np.all(r >= system.shape_lower - 1e-9) and np.all(r <= system.shape_upper + 1e-9)
    assert results["active"].efficiency_exact == pytest.approx(results["all"].efficiency_exact, rel=1e-4)


@pytest.mark.parametrize("name", ["swimmer_6", "cassie_full"])
def test_the_sampled_joint_limit_rows_are_checked_by_the_gaits_samples(systems, name):
    """What every evaluation checks (the gait at the sampled phases, and Cassie's coupled tarsus through its
    knee) is the dense rows applied to the coefficients, row for row, with the system's symmetry."""
    from drake_geomp.optimization import symmetry_parametrization
    from drake_geomp.optimization.round_constraints import SampledJointLimits

    dut = systems(name)
    param = symmetry_parametrization(dut, 3, None)
    limits = SampledJointLimits(dut, param, 64, 1.0 / param.harmonics())
    rng = np.random.default_rng(8)
    for _ in range(3):
        c = param.P @ rng.normal(scale=0.3, size=param.size)
        np.testing.assert_allclose(limits.values(c), limits.rows_full @ c, atol=1e-12)
        assert limits.inside(c) == bool(np.all(limits.rows_full @ c >= limits.lo - 1e-9)
                                        and np.all(limits.rows_full @ c <= limits.hi + 1e-9))
