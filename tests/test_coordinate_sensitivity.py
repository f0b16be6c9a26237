"""The exact derivative of the optimal coordinates' start frame, against finite differences of the solve itself."""

import numpy as np
import pytest

from drake_geomp.app import initial_gait
from drake_geomp.errors import GaitError
from drake_geomp.geometry import Gait, optimal_coordinates_and_start_frame_jacobian, optimize_coordinates

# The coordinate solve is accurate to ~1e-9 (its normal equations square a
# condition number of ~1e6), so central differences need a large step:
# Richardson's combination of h and 2h at h = 1e-4 leaves ~1e-5 of error.
# Each dropped term of the derivative (the RBF width, the arc-length phases,
# the regularisation's dependence on M) changes J by 1e-3 or more.
STEP = 1e-4
TOLERANCE = 2e-4


def perturbed_gait(system, size=0.05, seed=3):
    """The default seed with every coefficient moved, so that no term vanishes by symmetry."""
    gait = initial_gait(system, "circle", system.direction_index)
    coef = gait.coefficients() + size * np.random.default_rng(seed).normal(size=gait.coefficients().shape)
    return Gait.from_coefficients(system.name, coef)


def finite_difference_columns(system, gait, coords, columns):
    """Richardson-extrapolated central differences of log(beta(r0)^-1 beta_own(r0)), r0 fixed."""
    coef = gait.coefficients()
    c = coef.reshape(-1)
    r0 = gait(0.0)[None]
    group = system.group
    b_inv = group.inverse(coords.beta(r0)[0])

    def start_frame(cc):
        own = optimize_coordinates(system, Gait.from_coefficients(system.name, cc.reshape(coef.shape)))
        return group.log(b_inv @ own.beta(r0)[0])

    def central(i, h):
        e = np.zeros_like(c)
        e[i] = h
        return (start_frame(c + e) - start_frame(c - e)) / (2 * h)

    return np.array([(4 * central(i, STEP) - central(i, 2 * STEP)) / 3 for i in columns]).T


@pytest.mark.parametrize("name, columns", [("swimmer_3", None), ("swimmer_9", 12), ("cassie_reduced", 12),
                                           ("space_snake_20", 4)])
def test_start_frame_jacobian_matches_finite_differences(systems, name, columns):
    """SE(2) (the swimmers) and SO(3) (Cassie's pelvis, the space snake's middle link)."""
    system = systems(name)
    gait = perturbed_gait(system, 0.05 if system.planar else 0.02)
    coords, J = optimal_coordinates_and_start_frame_jacobian(system, gait)
    C = J.shape[1]
    assert C == gait.coefficients().size
    picked = np.arange(C) if columns is None else np.random.default_rng(0).choice(C, columns, replace=False)
    fd = finite_difference_columns(system, gait, coords, picked)
    scale = np.abs(fd).max()
    assert scale > 0.1
    assert np.abs(J[:, picked] - fd).max() < TOLERANCE * scale


def test_coordinates_are_those_of_the_plain_solve(systems):
    system = systems("swimmer_6")
    gait = perturbed_gait(system)
    coords, _ = optimal_coordinates_and_start_frame_jacobian(system, gait)
    plain = optimize_coordinates(system, gait)
    shapes = gait(np.linspace(0, 2 * np.pi, 17))
    # The plain solve goes through Drake's KKT solve (the normal equations, ~1e-9 relative
    # at these condition numbers); this one through the SVD (next test).
    assert np.abs(coords.beta(shapes) - plain.beta(shapes)).max() < 1e-9


def test_svd_solve_is_the_regularised_least_squares_minimiser():
    """The SVD solve against numpy's QR least squares of the augmented system [M; sqrt(lam) I] w = [v; 0]."""
    from drake_geomp.geometry.regularized_least_squares import solve_least_squares_svd

    rng = np.random.default_rng(4)
    M = rng.normal(size=(60, 12)) @ np.diag(np.logspace(0, -4, 12))
    v = rng.normal(size=60)
    factors = {}
    w, lam, cond = solve_least_squares_svd(M, v, "w", factors)
    augmented = np.vstack([M, np.sqrt(lam) * np.eye(12)])
    reference = np.linalg.lstsq(augmented, np.concatenate([v, np.zeros(12)]), rcond=None)[0]
    assert np.abs(w - reference).max() < 1e-10 * np.abs(reference).max()
    assert abs(cond / np.linalg.cond(M) - 1) < 1e-10
    kept = factors["w"]  # the factorisation the adjoint reuses
    assert np.abs(kept.U * kept.s @ kept.Vh - M).max() < 1e-12 and kept.lam == lam


def real_form(Z):
    """[[Re Z, -Im Z], [Im Z, Re Z]]: Z acting on w_x + i w_y, written on (w_x, w_y)."""
    return np.block([[Z.real, -Z.imag], [Z.imag, Z.real]])


def test_complex_problem_is_its_real_forms_problem():
    """The SE(2) translation solved as a complex problem: the real form's minimiser, singular values and lam,
    and an adjoint that is the real form's gradient along perturbations that keep the complex structure."""
    from drake_geomp.geometry.regularized_least_squares import ThinSVDLeastSquares

    rng = np.random.default_rng(5)
    Z = (rng.normal(size=(40, 9)) + 1j * rng.normal(size=(40, 9))) @ np.diag(np.logspace(0, -3, 9))
    nu = rng.normal(size=40) + 1j * rng.normal(size=40)
    M, v = real_form(Z), np.concatenate([nu.real, nu.imag])
    fast, plain = ThinSVDLeastSquares.of(Z), ThinSVDLeastSquares.of(M)
    assert np.abs(np.repeat(fast.s, 2) - plain.s).max() < 1e-12
    assert fast.lam == pytest.approx(plain.lam, rel=1e-12)
    assert fast.condition_number == pytest.approx(plain.condition_number, rel=1e-9)
    w = fast.solve(nu)
    w_real = plain.solve(v)
    assert np.abs(np.concatenate([w.real, w.imag]) - w_real).max() < 1e-9 * np.abs(w_real).max()
    # The adjoint against the real form's own and against central differences of the complex solve.
    seeds = rng.normal(size=(2, 18))
    sigma = seeds[:, :9] + 1j * seeds[:, 9:]
    g_Z, g_nu = fast.adjoint(Z, nu, w, sigma)
    g_M, g_v = plain.adjoint(M, v, w_real, seeds)
    dZ = rng.normal(size=Z.shape) + 1j * rng.normal(size=Z.shape)
    dnu = rng.normal(size=40) + 1j * rng.normal(size=40)
    h = 1e-6

    def outputs(t):
        return (np.conj(sigma) @ ThinSVDLeastSquares.of(Z + t * dZ).solve(nu + t * dnu)).real

    fd = (outputs(h) - outputs(-h)) / (2 * h)
    exact = (np.einsum("orc,rc->o", g_Z.conj(), dZ) + g_nu.conj() @ dnu).real
    real = np.einsum("orc,rc->o", g_M, real_form(dZ)) + g_v @ np.concatenate([dnu.real, dnu.imag])
    assert np.abs(exact - fd).max() < 1e-6 * np.abs(fd).max()
    assert np.abs(exact - real).max() < 1e-9 * np.abs(fd).max()


@pytest.mark.parametrize("name", ["swimmer_6", "kinematic_snake_3", "cassie_reduced"])
def test_connection_pullback_contracts_the_full_derivative(systems, name):
    """The chain recursions (swimmer_6), the projection (kinematic_snake_3), the frame Jacobians (cassie_reduced)."""
    system = systems(name)
    rng = np.random.default_rng(1)
    gait = initial_gait(system, "circle", system.direction_index)
    shapes = gait(np.linspace(0, 2 * np.pi, 5, endpoint=False))
    L = rng.normal(size=(len(shapes), 3, system.n))
    A, pullback = system.connection_and_pullback(shapes)
    full = system.evaluate(shapes, derivatives=True)
    assert np.abs(A - full.A).max() < 1e-12
    expected = np.einsum("pij,pijb->pb", L, full.dA)
    assert np.abs(pullback(L) - expected).max() < 1e-10 * max(1.0, np.abs(expected).max())
    # A batch of cotangents at once, as the start frame's derivative passes its three outputs.
    batch = np.stack([L, rng.normal(size=L.shape)])
    expected = np.einsum("opij,pijb->opb", batch, full.dA)
    assert np.abs(pullback(batch) - expected).max() < 1e-10 * max(1.0, np.abs(expected).max())


def test_a_degenerate_gait_is_refused_by_name(systems):
    system = systems("swimmer_3")
    gait = Gait.from_coefficients(system.name, np.zeros((system.n, 9)))
    with pytest.raises(GaitError, match="degenerate"):
        optimal_coordinates_and_start_frame_jacobian(system, gait)
