"""Group identities of SE(2) and SO(3), checked as properties."""

import numpy as np
import pytest
from conftest import ALGEBRA_TOL, FD_STEP, FD_TOL
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.linalg import expm

from drake_geomp.geometry import SE2, SO3

GROUPS = [SE2, SO3]
# Algebra elements of moderate size: |theta| < 3 keeps log on its principal branch.
element = arrays(np.float64, 3, elements=st.floats(-1.7, 1.7, allow_nan=False))


@pytest.mark.parametrize("G", GROUPS, ids=lambda G: G.name)
@settings(max_examples=60, deadline=None)
@given(x=element)
def test_exp_matches_matrix_exponential_and_log_inverts_it(G, x):
    g = G.exp(x)
    np.testing.assert_allclose(g, expm(G.hat(x)), atol=ALGEBRA_TOL * 10)
    np.testing.assert_allclose(G.log(g), x, atol=1e-9)


@pytest.mark.parametrize("G", GROUPS, ids=lambda G: G.name)
@settings(max_examples=60, deadline=None)
@given(x=element, y=element, z=element)
def test_bracket_is_commutator_and_satisfies_jacobi(G, x, y, z):
    commutator = G.vee(G.hat(x) @ G.hat(y) - G.hat(y) @ G.hat(x))
    np.testing.assert_allclose(G.bracket(x, y), commutator, atol=ALGEBRA_TOL)
    jacobi = (G.bracket(x, G.bracket(y, z)) + G.bracket(y, G.bracket(z, x)) + G.bracket(z, G.bracket(x, y)))
    np.testing.assert_allclose(jacobi, 0.0, atol=1e-11)


@pytest.mark.parametrize("G", GROUPS, ids=lambda G: G.name)
@settings(max_examples=60, deadline=None)
@given(x=element, y=element, v=element)
def test_adjoint_of_product_and_conjugation(G, x, y, v):
    g, h = G.exp(x), G.exp(y)
    np.testing.assert_allclose(G.Ad(g @ h), G.Ad(g) @ G.Ad(h), atol=1e-11)
    np.testing.assert_allclose(G.Ad(g) @ v, G.vee(g @ G.hat(v) @ G.inverse(g)), atol=1e-11)
    np.testing.assert_allclose(G.inverse(g) @ g, np.eye(3), atol=1e-12)
    # Ad is a Lie algebra automorphism: Ad [x, v] = [Ad x, Ad v].
    np.testing.assert_allclose(G.Ad(g) @ G.bracket(y, v), G.bracket(G.Ad(g) @ y, G.Ad(g) @ v), atol=1e-10)


@pytest.mark.parametrize("G", GROUPS, ids=lambda G: G.name)
@settings(max_examples=40, deadline=None)
@given(x=element, d=element)
def test_dexp_is_the_left_trivialised_derivative(G, x, d):
    h = FD_STEP
    numeric = G.vee(G.inverse(G.exp(x)) @ (G.exp(x + h * d) - G.exp(x - h * d)) / (2 * h))
    np.testing.assert_allclose(G.dexp(x) @ d, numeric, atol=FD_TOL)


@pytest.mark.parametrize("G", GROUPS, ids=lambda G: G.name)
def test_small_angle_branches_are_continuous(G):
    # The closed forms switch to series below 1e-4 rad; both sides must agree.
    for t in (0.0, 5e-5, 1e-4, 2e-4):
        x = np.array([0.3, -0.2, t])
        np.testing.assert_allclose(G.exp(x), expm(G.hat(x)), atol=ALGEBRA_TOL)
        np.testing.assert_allclose(G.log(G.exp(x)), x, atol=1e-12)


def test_so3_log_near_pi():
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    for t in (np.pi - 1e-6, np.pi - 1e-3, np.pi - 0.1):
        R = SO3.exp(t * axis)
        np.testing.assert_allclose(SO3.exp(SO3.log(R)), R, atol=1e-9)


def test_se2_coordinates_round_trip_and_batches():
    rng = np.random.default_rng(0)
    c = rng.uniform(-2, 2, size=(5, 4, 3))
    np.testing.assert_allclose(SE2.to_coords(SE2.from_coords(c)), c, atol=ALGEBRA_TOL)
    assert SE2.exp(c).shape == (5, 4, 3, 3)
    assert SO3.dexp(c).shape == (5, 4, 3, 3)
