"""Gait-based optimal coordinates, the grid baseline, and displacement in the new frame."""

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import FD_STEP

from drake_geomp.analysis import displacement_in, oscillation, trajectory
from drake_geomp.app import main
from drake_geomp.errors import GaitError
from drake_geomp.geometry import (
    Gait,
    arc_length_samples,
    bvi,
    cone_bracket_integral,
    fast_displacement,
    gait_box,
    grid_for_box,
    optimize_coordinates,
    optimize_coordinates_on_grid,
    sample_gait,
)
from drake_geomp.geometry.coordinate_optimization import weight_roots, weighted_norm2
from drake_geomp.optimization import reference_gait
from drake_geomp.simulation import group_coords

SYSPLOTTER = Path(__file__).parent / "data" / "sysplotter_lowre_max_efficiency.json"


def cbvi_errors(system, gait, coords):
    """Relative error of the forward cBVI: original frame, then the new frame."""
    k = system.direction_index
    G = fast_displacement(system, gait)
    exact = group_coords(system, G)
    cb = bvi(sample_gait(system, gait)) + cone_bracket_integral(system, gait)
    exact_new = displacement_in(system, coords, gait, G)
    fn = coords.connection_fn()
    cb_new = bvi(sample_gait(system, gait, A_fn=fn)) + cone_bracket_integral(system, gait, A_fn=fn)
    return abs(cb[k] - exact[k]) / abs(exact[k]), abs(cb_new[k] - exact_new[k]) / abs(exact_new[k])


@pytest.mark.parametrize("name", ["swimmer_3", "swimmer_12", "inertial_swimmer_3", "cassie_reduced", "cassie_full"])
def test_optimal_coordinates_shrink_the_cbvi_error(systems, name):
    dut = systems(name)
    gait = Gait.load(SYSPLOTTER) if name == "swimmer_3" else reference_gait(dut, 1.0)
    coords = optimize_coordinates(dut, gait)
    before, after = cbvi_errors(dut, gait, coords)
    assert after < 0.05 and after < before, (before, after)
    assert coords.residual_optimal < coords.residual_original


@pytest.mark.parametrize("name", ["swimmer_6", "inertial_swimmer_3"])
def test_se2_solution_is_the_minimum_of_the_exact_functional(systems, name):
    """Perturbing any RBF weight raises the weighted |A_new|^2 at the samples."""
    dut = systems(name)
    gait = reference_gait(dut, 0.8)
    coords = optimize_coordinates(dut, gait)
    r, tangents = coords.samples, coords.tangents
    A = dut.evaluate(r, derivatives=False).A
    roots = weight_roots(tangents, dut.n)
    best = weighted_norm2(coords.transform_connection(r, A), roots)
    assert best == pytest.approx(coords.residual_optimal)
    rng = np.random.default_rng(0)
    w0 = coords.weights.copy()
    for _ in range(5):
        coords.weights = w0 + 1e-3 * rng.normal(size=w0.shape) * np.abs(w0).max()
        assert weighted_norm2(coords.transform_connection(r, A), roots) > best
    coords.weights = w0


@pytest.mark.parametrize("name", ["swimmer_3", "cassie_reduced"])
def test_beta_gradient_matches_finite_differences_on_the_group(systems, name):
    dut = systems(name)
    coords = optimize_coordinates(dut, reference_gait(dut, 0.7))
    G = dut.group
    r = coords.samples[::7] + 0.05
    h = FD_STEP
    b = coords.beta(r)
    for k in range(dut.n):
        e = np.zeros(dut.n)
        e[k] = h
        numeric = G.vee(G.inverse(b) @ (coords.beta(r + e) - coords.beta(r - e)) / (2 * h))
        np.testing.assert_allclose(coords.gradient(r)[:, :, k], numeric, atol=1e-6)


def test_gait_based_and_grid_solutions_agree_near_the_gait(systems):
    """Measure: along the gait, theta(beta) within 5% of its range, the position
    within 5% of its range, and the tangential part of A_new within 15% of the
    original connection's tangential RMS. Both frames shrink the cBVI error."""
    dut = systems("swimmer_3")
    gait = Gait.load(SYSPLOTTER)
    ours = optimize_coordinates(dut, gait)
    lo, hi = gait_box(gait)
    grid = optimize_coordinates_on_grid(dut, grid_for_box(lo, hi, 31))
    _, r, tangents, _ = arc_length_samples(gait, 64)
    A = dut.evaluate(r, derivatives=False).A
    th_o, th_g = ours.coords(r)[:, 2], grid.coords(r)[:, 2]
    assert np.abs((th_o - th_o.mean()) - (th_g - th_g.mean())).max() < 0.05 * np.ptp(th_o)
    xy_o, xy_g = ours.coords(r)[:, :2], grid.coords(r)[:, :2]
    assert np.all(np.abs(xy_o - xy_g).max(axis=0) < 0.05 * np.ptp(xy_o, axis=0))
    tang = lambda An: np.einsum("pdn,pn->pd", An, tangents)  # noqa: E731
    diff = tang(ours.transform_connection(r, A)) - tang(grid.transform_connection(r, A))
    assert np.sqrt(np.mean(diff**2)) < 0.15 * np.sqrt(np.mean(tang(A) ** 2))
    for coords in (ours, grid):
        before, after = cbvi_errors(dut, gait, coords)
        assert after < before / 3


def test_optimal_frame_reduces_oscillation(systems):
    dut = systems("swimmer_12")
    gait = reference_gait(dut, 1.0)
    coords = optimize_coordinates(dut, gait)
    phases, orig = trajectory(dut, gait)
    _, new = trajectory(dut, gait, coords)
    # The new frame's net displacement is the conjugated one.
    np.testing.assert_allclose(new[-1], displacement_in(dut, coords, gait, fast_displacement(dut, gait)), atol=1e-6)
    osc_orig, osc_new = oscillation(phases, orig), oscillation(phases, new)
    assert osc_new[2] < 0.2 * osc_orig[2]  # rotation
    assert osc_new[1] < osc_orig[1]  # sideways


def test_degenerate_gait_is_an_error(systems):
    dut = systems("swimmer_3")
    segment = Gait("swimmer_3", [0.1, 0.1], [[0.5, 0, 0, 0], [0.5, 0, 0, 0]], np.zeros((2, 4)))
    with pytest.raises(GaitError, match="degenerate"):
        optimize_coordinates(dut, segment)


def test_ill_conditioned_rbf_system_warns_with_the_fix(systems):
    dut = systems("swimmer_3")
    gait = Gait.load(SYSPLOTTER)
    with pytest.warns(RuntimeWarning, match="larger shape constant"):
        optimize_coordinates(dut, gait, shape_constant=0.05)


def test_coordinates_and_optimal_displacement_commands(capsys):
    assert main(["coordinates", "swimmer_3", "--gait", str(SYSPLOTTER), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["settings"]["rbf_count"] == len(out["beta"]) == len(out["samples"])
    for key in ("shape_constant", "regularization", "condition_number"):
        assert key in out["settings"]
    osc = out["oscillation"]
    assert osc["theta"]["optimal"] < 0.1 * osc["theta"]["original"] and osc["x"]["forward"]
    assert main(["displacement", "swimmer_3", "--gait", str(SYSPLOTTER), "--coordinates", "optimal",
                 "--integrator", "fast", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert abs(out["cbvi"][0] - out["exact"][0]) < 0.01 * out["exact"][0]
