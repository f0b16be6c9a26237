"""The Magnus series of a gait cycle (geometry/magnus_series.py) against the exact displacement."""

import json

import numpy as np
import pytest

from drake_geomp.app import main
from drake_geomp.errors import GaitError
from drake_geomp.geometry import (
    G3_NODES,
    SE2,
    SO3,
    Gait,
    bvi,
    cone_bracket_integral,
    integrate_samples,
    magnus6,
    magnus_prediction,
    optimize_coordinates,
    sample_gait,
)
from drake_geomp.geometry.magnus_series import (
    MAX_ORDER,
    cumulative_integral,
    magnus_terms,
    panel_phases,
    total_integral,
)
from drake_geomp.optimization import reference_gait
from drake_geomp.simulation import simulate_gait

# Cumulative Gauss-Legendre integrals of polynomials the panels resolve:
# round-off only.
QUADRATURE_TOL = 1e-12
# The Taylor coefficients of log g(eps) read off a degree-10 fit to 13
# integrations over |eps| <= 0.12: the fit's error is ~(0.12)^(11-k) times
# the next coefficient; measured ~4e-8 relative on these velocities.
TAYLOR_TOL = 1e-6
# Steps of the 6th-order Magnus integrator taken as exact: 256 steps agree
# with 512 to ~1e-14 on the gaits here, far below the smallest error whose
# slope is measured (~1e-12).
EXACT_STEPS = 256
# A log-log slope of the truncation error within this of the order + 1.
SLOPE_TOL = 0.1


def _random_velocity(seed):
    """A smooth body velocity xi(t) (..., 3): three harmonics and a drift."""
    C = np.random.default_rng(seed).normal(size=(2, 3, 3))
    k = np.arange(1, 4)

    def xi(t):
        angles = np.multiply.outer(t, k)
        return np.cos(angles) @ C[0].T + np.sin(angles) @ C[1].T + 0.3
    return xi


def _exact_log(group, xi, eps, steps=2000):
    """log g(2 pi) for g_dot = g hat(eps xi(t)) by the fixed-step 6th-order Magnus integrator."""
    h = 2 * np.pi / steps
    t = (np.arange(steps)[:, None] + G3_NODES[None]) * h
    g = np.eye(3)
    for S in group.exp(magnus6(group, eps * h * xi(t))):
        g = g @ S
    return group.log(g)


def _exact(system, gait, A_fn=None, coords=None):
    """log of the net displacement, in the original frame or beta(r0)^-1 g beta(r0)."""
    G = system.group
    g = integrate_samples(G, sample_gait(system, gait, EXACT_STEPS))
    if coords is not None:
        b0 = coords.beta(gait(0.0)[None])[0]
        g = G.inverse(b0) @ g @ b0
    return G.log(g)


def _scaled(gait, scale):
    """The gait scaled about its centre."""
    return Gait(gait.system, gait.a0, scale * gait.a, scale * gait.b)


def test_panel_integrals_are_exact_for_polynomials_the_panels_resolve():
    panels, h = 5, 2 * np.pi / 5
    t = panel_phases(panels, 8)
    for k in range(8):  # degree up to nodes - 1
        f = (t / np.pi) ** k
        F = cumulative_integral(f[..., None], h)[..., 0]
        exact = np.pi * (t / np.pi) ** (k + 1) / (k + 1)
        np.testing.assert_allclose(F, exact, rtol=0, atol=QUADRATURE_TOL * 2**k)
        assert total_integral(f, h) == pytest.approx(np.pi * 2 ** (k + 1) / (k + 1), rel=QUADRATURE_TOL)


@pytest.mark.parametrize("group", [SE2, SO3], ids=["SE2", "SO3"])
def test_each_term_is_the_taylor_coefficient_of_log_g(group):
    """Omega_k is the eps^k coefficient of log g(2 pi) for the velocity eps xi: the sign of every order."""
    xi = _random_velocity(1)
    eps = np.linspace(-0.12, 0.12, 13)
    logs = np.array([_exact_log(group, xi, e) for e in eps])
    taylor = np.polynomial.polynomial.polyfit(eps, logs, 10)[1:MAX_ORDER + 1]
    t = panel_phases()
    terms = magnus_terms(group, xi(t), 2 * np.pi / t.shape[0], MAX_ORDER)
    assert np.abs(terms[1]).max() > 0.5  # the brackets are not small
    np.testing.assert_allclose(terms, taylor, rtol=0, atol=TAYLOR_TOL * np.abs(taylor).max())


@pytest.mark.parametrize("group", [SE2, SO3], ids=["SE2", "SO3"])
def test_third_order_term_is_the_nested_bracket_integral(group):
    """Omega_3 = 1/6 int_{t3<t2<t1} [xi1, [xi2, xi3]] + [xi3, [xi2, xi1]], written as iterated integrals."""
    xi_fn = _random_velocity(2)
    panels = 48
    t = panel_phases(panels)
    h = 2 * np.pi / panels
    xi = xi_fn(t)
    omega1 = cumulative_integral(xi, h)
    # int_{t2<t1} [xi2, Omega_1(t2)], then bracketed by xi1 on the left.
    first = total_integral(group.bracket(xi, cumulative_integral(group.bracket(xi, omega1), h)), h)
    # [xi3, [xi2, xi1]] integrated over t3 < t2 is ad(Omega_1(t2)) ad(xi2) xi1.
    M = cumulative_integral(np.einsum("pkab,pkbc->pkac", group.ad(omega1), group.ad(xi)), h)
    second = total_integral(np.einsum("pkab,pkb->pka", M, xi), h)
    expected = (first + second) / 6
    assert np.linalg.norm(expected) > 0.1
    got = magnus_terms(group, xi_fn(panel_phases()), 2 * np.pi / panel_phases().shape[0], 3)[2]
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-10 * np.linalg.norm(expected))


@pytest.mark.parametrize("name", ["swimmer_3", "cassie_reduced"])
def test_first_two_orders_are_the_cbvi_for_a_constant_connection(systems, name):
    """With A frozen at the centroid, the ordered double integral is the cone's bracket integral (Stokes)."""
    dut = systems(name)
    gait = reference_gait(dut, 0.5)
    A0 = dut.evaluate(gait.centroid()[None], derivatives=False).A[0]

    def frozen(r, data):
        return np.broadcast_to(A0, (len(r),) + A0.shape)
    pred = magnus_prediction(dut, gait, order=2, A_fn=frozen)
    cbvi = bvi(sample_gait(dut, gait, A_fn=frozen)) + cone_bracket_integral(dut, gait, A_fn=frozen)
    assert np.linalg.norm(cbvi) > 1e-3
    np.testing.assert_allclose(pred.terms[0], 0.0, atol=QUADRATURE_TOL)  # a closed loop of a constant 1-form
    np.testing.assert_allclose(pred.omega(2), cbvi, rtol=0, atol=1e-10 * np.linalg.norm(cbvi))


def _slopes(system, gait, scales, A_fn=None, coords=None):
    """Log-log slopes of |Omega_1..k - log g| for k = 1..4 and of |cBVI - (Omega_1 + Omega_2)|, (5,)."""
    errors = []
    for s in scales:
        g = _scaled(gait, s)
        exact = _exact(system, g, coords=coords)
        pred = magnus_prediction(system, g, order=MAX_ORDER, A_fn=A_fn)
        cbvi = bvi(sample_gait(system, g, A_fn=A_fn)) + cone_bracket_integral(system, g, A_fn=A_fn)
        errors.append([np.linalg.norm(pred.omega(k) - exact) for k in range(1, MAX_ORDER + 1)]
                      + [np.linalg.norm(cbvi - pred.omega(2))])
    return np.polyfit(np.log(scales), np.log(np.array(errors)), 1)[0]


@pytest.fixture(scope="module")
def reference_coordinates(systems):
    """Optimal coordinates of each reference gait, held fixed while the gait is scaled."""
    return {name: optimize_coordinates(systems(name), reference_gait(systems(name)))
            for name in ("swimmer_3", "cassie_reduced")}


# (system, gait, scales, frame). The swimmer's circle has radius 0.05..0.4;
# the reference gaits are scaled to 2.5..10% of their size (Cassie's rms
# amplitude 0.85 rad, the swimmer's serpenoid 1.5 rad).
SLOPE_CASES = [
    ("swimmer_3", "circle", [0.05, 0.1, 0.2, 0.4], "original"),
    ("cassie_reduced", "reference", [0.025, 0.05, 0.1], "original"),
    ("swimmer_3", "reference", [0.025, 0.05, 0.1], "optimal"),
    ("cassie_reduced", "reference", [0.025, 0.05, 0.1], "optimal"),
]


@pytest.mark.parametrize("name, shape, scales, frame", SLOPE_CASES, ids=[f"{c[0]}-{c[1]}-{c[3]}" for c in SLOPE_CASES])
def test_truncation_at_order_k_errs_as_amplitude_to_the_k_plus_1(systems, reference_coordinates, name, shape, scales,
                                                                  frame):
    dut = systems(name)
    gait = Gait.circle(name, dut.n, radius=1.0) if shape == "circle" else reference_gait(dut)
    coords = reference_coordinates[name] if frame == "optimal" else None
    slopes = _slopes(dut, gait, scales, A_fn=coords.connection_fn() if coords else None, coords=coords)
    np.testing.assert_allclose(slopes[:MAX_ORDER], np.arange(2, MAX_ORDER + 2), rtol=0, atol=SLOPE_TOL)
    # The cBVI is Omega_1 + Omega_2 at the leading order a^2 only: they part at a^3.
    assert slopes[MAX_ORDER] == pytest.approx(3.0, abs=SLOPE_TOL)


def test_order_three_is_closer_to_the_simulated_displacement_than_the_cbvi_on_a_large_gait(systems):
    """Cassie's reference gait (a 0.42 rad pitch a cycle): errors measured 0.079 (cBVI), 9.5e-4 (order 3)."""
    dut = systems("cassie_reduced")
    gait = reference_gait(dut)
    exact = simulate_gait(dut, gait).coords
    pred = magnus_prediction(dut, gait, order=MAX_ORDER)
    cbvi = bvi(sample_gait(dut, gait)) + cone_bracket_integral(dut, gait)
    errors = [np.linalg.norm(pred.coords(k) - exact) for k in range(1, MAX_ORDER + 1)]
    assert np.linalg.norm(exact) > 0.4
    assert errors[2] < 0.05 * np.linalg.norm(cbvi - exact)
    assert errors[3] < errors[2] < errors[1] < errors[0]


def test_the_series_predicts_the_exact_displacement_in_optimal_coordinates(systems, reference_coordinates):
    """In the reference gait's optimal coordinates order 3 is within 1e-4 of the exact displacement there."""
    dut = systems("cassie_reduced")
    gait, coords = reference_gait(dut), reference_coordinates["cassie_reduced"]
    fn = coords.connection_fn()
    exact = _exact(dut, gait, coords=coords)
    pred = magnus_prediction(dut, gait, order=3, A_fn=fn)
    cbvi = bvi(sample_gait(dut, gait, A_fn=fn)) + cone_bracket_integral(dut, gait, A_fn=fn)
    assert np.linalg.norm(pred.omega() - exact) < 1e-4 < 1e-3 < np.linalg.norm(cbvi - exact)


def test_quadrature_has_converged_at_the_default_panels(systems):
    dut = systems("swimmer_6")
    gait = reference_gait(dut)
    coarse = magnus_prediction(dut, gait, order=MAX_ORDER)
    fine = magnus_prediction(dut, gait, order=MAX_ORDER, panels=48)
    np.testing.assert_allclose(coarse.terms, fine.terms, rtol=0, atol=1e-12)


def test_displacement_command_prints_order_three_beside_the_cbvi(systems, capsys, tmp_path, shipped_systems_loaded_once):
    path = tmp_path / "g.json"
    reference_gait(systems("cassie_reduced")).save(path)
    for frame in ("original", "optimal"):
        assert main(["displacement", "cassie_reduced", "--gait", str(path), "--integrator", "fast",
                     "--coordinates", frame, "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        exact, cbvi, magnus = (np.array(out[k]) for k in ("exact", "cbvi", "magnus3"))
        assert np.linalg.norm(magnus - exact) < 0.1 * np.linalg.norm(cbvi - exact), frame
    assert main(["displacement", "cassie_reduced", "--gait", str(path), "--integrator", "fast"]) == 0
    assert "magnus3" in capsys.readouterr().out


def test_an_order_outside_the_series_is_refused(systems):
    dut = systems("swimmer_3")
    with pytest.raises(GaitError, match="Magnus order 5: give an integer from 1 to 4"):
        magnus_prediction(dut, reference_gait(dut), order=5)
    with pytest.raises(ValueError, match="orders 1 to 3"):
        magnus_prediction(dut, reference_gait(dut), order=3).omega(4)


def test_the_convergence_measure_is_the_integral_of_the_angular_speed_on_so3(systems):
    """On SO(3) ||hat(w)||_2 = |w|: the measure is int |w| dt, here by the integrator's own Gauss samples."""
    dut = systems("cassie_reduced")
    gait = reference_gait(dut)
    samples = sample_gait(dut, gait, EXACT_STEPS)
    speed_integral = np.sum(samples.weights * np.linalg.norm(samples.xi, axis=-1))
    pred = magnus_prediction(dut, gait)
    assert pred.norm_integral == pytest.approx(speed_integral, rel=1e-10)
    assert 0.5 < pred.norm_integral < np.pi  # the series converges on this gait


def test_on_the_swimmers_large_gait_order_three_wins_in_norm_but_not_in_x(systems):
    """swimmer_3's reference gait, original frame (int ||xi|| = 2.7, near the bound pi): as the module says."""
    dut = systems("swimmer_3")
    gait = reference_gait(dut)
    exact = _exact(dut, gait)
    exact_coords = dut.group.to_coords(dut.group.exp(exact))
    pred = magnus_prediction(dut, gait, order=MAX_ORDER)
    cbvi = bvi(sample_gait(dut, gait)) + cone_bracket_integral(dut, gait)
    assert 2.0 < pred.norm_integral < np.pi
    err3, err4, err_cbvi = (np.abs(v - exact_coords) for v in (pred.coords(3), pred.coords(4), cbvi))
    assert np.linalg.norm(err3) < np.linalg.norm(err_cbvi) and err3[0] > err_cbvi[0]
    assert np.linalg.norm(err4) < np.linalg.norm(err3) and err4[0] < err_cbvi[0]
