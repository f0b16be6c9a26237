"""PCA subspace, projected CCF, capture rate, joint-limit masking and isometric embedding."""

import numpy as np
import pytest
from conftest import ALGEBRA_TOL
from scipy.optimize import minimize

from drake_geomp.analysis import Subspace, capture_readings, principal_subspace, subspace_maps, summary
from drake_geomp.analysis.subspace_analysis import (
    curvature_and_metric,
    isometric_embedding,
    max_flux,
    max_flux_plane,
    plane_flux,
)
from drake_geomp.geometry import Gait, bvi, cone_bracket_integral, optimize_coordinates, sample_gait
from drake_geomp.optimization import reference_gait

# Linear algebra on 5x5 to 11x11 matrices (Cholesky, SVD): round-off only.
MATRIX_TOL = 1e-9
# A local optimiser over 2-planes stops within this of the supremum.
OPTIMIZER_TOL = 1e-6
# Stokes check: 3-point Gauss per step on the loop against a 48 x 12 polar
# rule on the disc, both spectrally accurate for these smooth integrands.
STOKES_TOL = 1e-6


def planar_gait(n, center, e1, e2, radii=(0.5, 0.3), system="swimmer_6"):
    """An ellipse c + a cos t e1 + b sin t e2, counterclockwise in (e1, e2)."""
    a = np.zeros((n, 2))
    b = np.zeros((n, 2))
    a[:, 0], b[:, 0] = radii[0] * e1, radii[1] * e2
    return Gait(system, center, a, b)


def random_plane(rng, n):
    return np.linalg.qr(rng.standard_normal((n, 2)))[0]


def test_pca_of_a_planar_gait_keeps_everything():
    gait = Gait.ellipse("s", 5, plane=(1, 3), center=[0.1, 0, 0.2, 0, 0], radii=(0.5, 0.2), angle=0.4)
    sub = principal_subspace(gait)
    assert abs(sub.fraction - 1.0) < ALGEBRA_TOL
    assert abs(sub.reconstruction - 1.0) < 1e-6  # 1 - sqrt(round-off)
    np.testing.assert_allclose(np.abs(sub.basis[[0, 2, 4]]), 0.0, atol=ALGEBRA_TOL)


def test_pca_reconstruction_of_a_gait_with_an_off_plane_harmonic_matches_the_closed_form():
    # r = (a cos t, b sin t, e cos 2t): in-plane variance (a^2 + b^2) / 2, off-plane e^2 / 2.
    a_, b_, e_ = 0.6, 0.4, 0.15
    gait = Gait("s", np.zeros(3), [[a_, 0], [0, 0], [0, e_]], [[0, 0], [b_, 0], [0, 0]])
    sub = principal_subspace(gait)
    total = a_**2 + b_**2 + e_**2
    assert abs(sub.fraction - (a_**2 + b_**2) / total) < ALGEBRA_TOL
    assert abs(sub.reconstruction - (1 - e_ / np.sqrt(total))) < ALGEBRA_TOL
    z = sub.to_plane(gait(np.linspace(0, 2 * np.pi, 100, endpoint=False)))
    area = 0.5 * np.sum(z[:, 0] * np.roll(z[:, 1], -1) - np.roll(z[:, 0], -1) * z[:, 1])
    assert area > 0  # oriented so the projected gait runs counterclockwise


def test_capture_rate_is_one_on_the_plane_of_largest_flux_and_no_plane_beats_it(systems):
    dut = systems("swimmer_6")
    rng = np.random.default_rng(0)
    r = reference_gait(dut, 0.6)(0.7)[None]
    D, M = curvature_and_metric(dut, r, 0)
    best = max_flux(D, M)[0]
    W = max_flux_plane(D[0], M[0])
    assert abs(abs(plane_flux(D, M, W)[0]) / best - 1.0) < MATRIX_TOL
    # The flux per metric area does not depend on the basis of the plane.
    mix = np.array([[2.0, 0.3], [-0.5, 1.0]])
    assert abs(plane_flux(D, M, W @ mix)[0] - plane_flux(D, M, W)[0] * np.sign(np.linalg.det(mix))) < MATRIX_TOL * best
    # Independently: maximise the flux over 2-planes from random starts.
    n = dut.n

    def negative_flux(x):
        return -abs(plane_flux(D, M, x.reshape(n, 2))[0])

    found = max(-minimize(negative_flux, random_plane(rng, n).ravel(), method="BFGS", options={"gtol": 1e-10}).fun
                for _ in range(4))
    assert found <= best * (1 + MATRIX_TOL)
    assert found >= best * (1 - OPTIMIZER_TOL)
    for _ in range(20):
        assert abs(plane_flux(D, M, random_plane(rng, n))[0]) <= best * (1 + MATRIX_TOL)


@pytest.mark.parametrize("frame", ["original", "optimal"])
def test_projected_ccf_integrates_to_the_cbvi_of_a_gait_in_its_plane(systems, frame):
    # Stokes: the flux of D(-A) through the disc the gait bounds equals the
    # BVI (a line integral of A only) plus the bracket term: no dA involved.
    dut = systems("swimmer_6")
    rng = np.random.default_rng(1)
    U = random_plane(rng, dut.n)
    gait = planar_gait(dut.n, 0.2 * rng.standard_normal(dut.n), U[:, 0], U[:, 1])
    k = 0
    coords = optimize_coordinates(dut, gait) if frame == "optimal" else None
    A_fn = coords.connection_fn() if coords is not None else None
    cbvi = (bvi(sample_gait(dut, gait, A_fn=A_fn)) + cone_bracket_integral(dut, gait, A_fn=A_fn))[k]
    sub = principal_subspace(gait)
    s, ws = np.polynomial.legendre.leggauss(12)
    s, ws = (s + 1) / 2, ws / 2
    t = 2 * np.pi * np.arange(48) / 48
    z, z_dot = sub.to_plane(gait(t)), gait(t, 1) @ sub.basis
    points = sub.to_shape((s[:, None, None] * z[None]).reshape(-1, 2))
    D, M = curvature_and_metric(dut, points, k, coords)
    area = np.sqrt(np.linalg.det(np.einsum("ia,pij,jb->pab", sub.basis, M, sub.basis)))
    density = (plane_flux(D, M, sub.basis) * area).reshape(len(s), len(t))
    flux = np.einsum("s,st,t->", ws * s, density, z[:, 0] * z_dot[:, 1] - z[:, 1] * z_dot[:, 0]) * (2 * np.pi / 48)
    assert abs(flux - cbvi) < STOKES_TOL * max(abs(cbvi), 1e-3)


def test_points_outside_the_joint_limits_are_masked_not_clipped(systems):
    dut = systems("swimmer_6")  # joint limits +-2.5 rad
    gait = Gait.circle("swimmer_6", 5, plane=(0, 1), center=[1.8, 0, 0, 0, 0], radius=0.6)
    sub = principal_subspace(gait)
    maps = subspace_maps(dut, gait, sub, 0, grid=9)
    Z = np.stack(np.meshgrid(maps.z1, maps.z2, indexing="ij"), axis=-1)
    r = sub.to_shape(Z.reshape(-1, 2)).reshape(9, 9, -1)
    expected_inside = np.all((r >= dut.shape_lower) & (r <= dut.shape_upper), axis=-1)
    assert 0 < expected_inside.sum() < expected_inside.size
    np.testing.assert_array_equal(maps.inside_limits, expected_inside)
    assert np.all(np.isnan(maps.capture_rate[~expected_inside])) and np.all(np.isfinite(maps.capture_rate[expected_inside]))
    assert np.all(np.isnan(maps.projected_ccf[~expected_inside]))
    s = summary(maps, sub)
    assert abs(s["grid_outside_limits"] - (1 - expected_inside.mean())) < ALGEBRA_TOL
    assert abs(maps.grid_limit_excess - (r - dut.shape_upper).max()) < ALGEBRA_TOL
    assert s["capture_rate_max"] <= 1 + MATRIX_TOL  # not clipped: could fail


def test_subspace_maps_agree_with_the_pointwise_flux(systems):
    dut = systems("swimmer_6")
    gait = reference_gait(dut, 0.6)
    sub = principal_subspace(gait)
    maps = subspace_maps(dut, gait, sub, 0, grid=7)
    i, j = 2, 5
    D, M = curvature_and_metric(dut, sub.to_shape([maps.z1[i], maps.z2[j]]), 0)
    flux = plane_flux(D, M, sub.basis)[0]
    assert abs(maps.projected_ccf[i, j] - flux) < MATRIX_TOL * abs(flux)
    assert abs(maps.capture_rate[i, j] - abs(flux) / max_flux(D, M)[0]) < MATRIX_TOL
    readings = capture_readings(dut, gait, sub, 0, t_points=16, s_points=4)
    assert abs(readings["pca_metric"] - np.mean(maps.capture_at_gait)) < MATRIX_TOL
    for key, value in readings.items():
        assert 0 <= value <= 1 + MATRIX_TOL, key


def test_capture_rate_is_one_with_two_shape_variables(systems):
    # With two shape variables every plane is the shape space.
    dut = systems("swimmer_3")
    gait = reference_gait(dut, 0.6)
    maps = subspace_maps(dut, gait, principal_subspace(gait), 0, grid=7)
    np.testing.assert_allclose(maps.capture_rate, 1.0, atol=MATRIX_TOL)
    np.testing.assert_allclose(maps.capture_at_gait, 1.0, atol=MATRIX_TOL)


def test_a_subspace_through_the_plane_of_largest_flux_captures_all_of_it_at_its_center(systems):
    dut = systems("swimmer_6")
    c = reference_gait(dut, 0.6)(0.3)
    D, M = curvature_and_metric(dut, c[None], 0)
    sub = Subspace(c, max_flux_plane(D[0], M[0]), 1.0)
    gait = planar_gait(dut.n, c, sub.basis[:, 0], sub.basis[:, 1], radii=(0.2, 0.2))
    maps = subspace_maps(dut, gait, sub, 0, grid=9)  # odd grid symmetric about c: the center is a node
    assert abs(maps.capture_rate[4, 4] - 1.0) < MATRIX_TOL


def test_isometric_embedding_of_a_flat_metric_keeps_distances():
    z = np.linspace(0, 1, 9)
    G = np.broadcast_to(np.diag([4.0, 1.0]), (9, 9, 2, 2))  # stretch z1 by 2
    E = isometric_embedding(z, z, G)
    # Isomap on a 9 x 9 grid graph: distances within 2 % (graph paths zig-zag).
    for a, b, length in (((-1, 0), (0, 0), 2.0), ((0, -1), (0, 0), 1.0), ((-1, -1), (0, 0), np.sqrt(5.0))):
        assert abs(np.linalg.norm(E[a] - E[b]) - length) < 0.02 * length
