"""Fourier gaits: evaluation, derivatives, fitting, symmetry, JSON."""

import json

import numpy as np
import pytest
from conftest import FD_STEP

from drake_geomp.errors import GaitError
from drake_geomp.geometry import FourierParametrization, Gait, SymmetryPair, symmetric
from drake_geomp.geometry.gait import area_matrix, degenerate_reason


def random_gait(n=3, K=4, seed=0, system="sys"):
    rng = np.random.default_rng(seed)
    return Gait(system, rng.normal(size=n), rng.normal(size=(n, K)), rng.normal(size=(n, K)))


def test_derivatives_match_finite_differences():
    g = random_gait()
    t = np.linspace(0, 2 * np.pi, 7)
    h = FD_STEP
    for m in (1, 2, 3):
        numeric = (g(t + h, m - 1) - g(t - h, m - 1)) / (2 * h)
        np.testing.assert_allclose(g(t, m), numeric, atol=1e-6)


def test_gait_is_closed_and_fit_recovers_coefficients():
    g = random_gait(K=3)
    np.testing.assert_allclose(g(0.0), g(2 * np.pi), atol=1e-12)
    t, r, _ = g.sample(40)
    fitted = Gait.fit("sys", r, order=3)
    for name in ("a0", "a", "b"):
        np.testing.assert_allclose(getattr(fitted, name), getattr(g, name), atol=1e-12)


def test_circle_and_ellipse_lie_in_their_plane():
    c = Gait.circle("sys", 4, plane=(1, 3), center=[0.1, 0.2, 0.3, 0.4], radius=0.5)
    t, r, _ = c.sample(16)
    np.testing.assert_allclose(np.hypot(r[:, 1] - 0.2, r[:, 3] - 0.4), 0.5, atol=1e-14)
    np.testing.assert_allclose(r[:, [0, 2]], [[0.1, 0.3]] * 16, atol=1e-14)
    # Counterclockwise: positive signed area pi R^2 in the (1, 3) plane.
    assert area_matrix(c)[1, 3] == pytest.approx(np.pi * 0.25)
    e = Gait.ellipse("sys", 2, radii=(0.4, 0.1), angle=0.3)
    assert area_matrix(e)[0, 1] == pytest.approx(np.pi * 0.04)


PAIRS = [SymmetryPair(0, 2, 0.5, 1.0), SymmetryPair(1, 3, 0.5, -1.0), SymmetryPair(4, 5, 0.3, -1.0)]


def test_symmetry_is_a_delay_with_a_sign():
    g = symmetric(random_gait(n=6), PAIRS)
    t = np.linspace(0, 2 * np.pi, 9)
    for p in PAIRS:
        np.testing.assert_allclose(g(t)[:, p.follower], p.sign * g(t - 2 * np.pi * p.shift)[:, p.leader], atol=1e-12)


def test_parametrization_spans_exactly_the_symmetric_gaits():
    param = FourierParametrization(6, 4, PAIRS)
    assert param.size == 3 * 9
    rng = np.random.default_rng(3)
    gait = param.to_gait("sys", param.P @ rng.normal(size=param.size))
    # P z is symmetric, and the symmetric projection of any gait is recovered from its own variables.
    np.testing.assert_allclose(param.to_coefficients(symmetric(gait, PAIRS)), param.to_coefficients(gait), atol=1e-12)
    other = symmetric(random_gait(n=6, seed=5), PAIRS)
    np.testing.assert_allclose(param.P @ param.decision_variables(other), param.to_coefficients(other), atol=1e-12)
    # The basis reproduces the gait's own evaluation.
    t = np.linspace(0, 2 * np.pi, 5)
    for m in (0, 1, 2):
        np.testing.assert_allclose(param.basis(t, m) @ param.to_coefficients(gait), gait(t, m), atol=1e-12)


def test_json_round_trip_and_format(tmp_path):
    g = random_gait(n=2, K=4, system="swimmer_3")
    path = tmp_path / "g.json"
    g.save(path)
    data = json.loads(path.read_text())
    assert set(data) == {"system", "order", "a0", "a", "b"}
    assert data["order"] == 4 and len(data["a"]) == 2 and len(data["a"][0]) == 4
    back = Gait.load(path)
    np.testing.assert_array_equal(back.b, g.b)
    assert not list(tmp_path.glob(".*tmp"))


@pytest.mark.parametrize("change, words", [
    (lambda d: d.pop("order"), ["missing ['order']"]),
    (lambda d: d.update(extra=1), ["unknown ['extra']"]),
    (lambda d: d.update(a=[[1.0, 2.0]]), ["'a' must be 2 lists of 4 numbers"]),
    (lambda d: d.update(order=0), ["positive integer"]),
    (lambda d: d["b"][0].__setitem__(0, float("nan")), ["NaN or inf"]),
])
def test_malformed_gaits_are_named(tmp_path, change, words):
    data = random_gait(n=2, K=4, system="swimmer_3").to_dict()
    change(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data).replace("NaN", "NaN"))
    with pytest.raises(GaitError) as e:
        Gait.load(path)
    for w in words:
        assert w in str(e.value)


def test_degenerate_gaits_are_recognised():
    point = Gait("s", [0.1, 0.2], np.zeros((2, 4)), np.zeros((2, 4)))
    assert "single point" in degenerate_reason(point)
    segment = Gait("s", [0.0, 0.0], [[1.0, 0, 0, 0], [0.5, 0, 0, 0]], np.zeros((2, 4)))
    assert "retraces" in degenerate_reason(segment)
    # Back and forth along a curved path: r2 = r1^2 encloses nothing either.
    t = 2 * np.pi * np.arange(64) / 64
    curve = Gait.fit("s", np.column_stack([np.cos(t), np.cos(t) ** 2]), order=4)
    assert "retraces" in degenerate_reason(curve)
    assert degenerate_reason(Gait.circle("s", 2)) is None


def test_fitting_an_open_path_is_refused():
    t = np.linspace(0, np.pi, 40)  # half a circle: the ends do not meet
    with pytest.raises(GaitError, match="closed cycle"):
        Gait.fit("s", np.column_stack([np.cos(t), np.sin(t)]))
