"""How the optimal coordinates' frame at the gait's start turns when the gait changes (SE(2), exact).

The exact displacement in a gait's own optimal coordinates depends on
them only through the start frame ``beta(r0)`` (``gait_objectives``). When
the coordinates are re-solved for every evaluated gait, the objective's
gradient therefore needs

    J = d/dc log(beta_c(r0)^-1 beta_{c + dc}(r0)),   r0 held fixed,

the body-frame rate at which re-solving for the changed coefficients c
moves that frame. ``optimize_coordinates`` is a chain of differentiable
steps: arc-length samples of the gait, the RBF basis centred on them (its
width from the gait's amplitude), the connection there, two regularised
least-squares problems and the centring of theta. ``start_frame_jacobian``
differentiates that chain in reverse mode, one pass for the three
coordinates of the start frame at once:

- a least-squares solution ``w = (M^T M + lam I)^-1 M^T v`` with adjoint
  ``mu = (M^T M + lam I)^-1 g`` passes ``M mu`` to v and
  ``(v - M w) mu^T - M mu w^T`` to M (and ``-mu^T w`` to lam = rho s_1(M)^2);
- the connection's part goes back through ``connection_and_pullback``
  (frame Jacobians, no dA/dr tensor);
- the arc-length samples move with c through the sampled curve and through
  the trapezoid arc length and its linear interpolation, differentiated as
  computed (piecewise smooth in c).

Only SE(2) is covered: the SO(3) solve ends with a rotation fitted by SVD;
its systems keep the finite-difference Jacobian of ``start_frame_drift``.
"""

from __future__ import annotations

import numpy as np

from .coordinate_optimization import (
    RELATIVE_REGULARIZATION,
    OptimalCoordinates,
    _weight_roots,
    arc_length_samples_with_phases,
    default_settings,
    optimize_coordinates_from_samples,
    se2_design,
)
from .gait import Gait, fourier_basis, uniform_phases


def optimal_coordinates_and_start_frame_jacobian(system, gait: Gait):
    """(coords, J): the gait's optimal coordinates (as ``optimize_coordinates``) and J (3, C), C = n (2K + 1).

    J's rows are the start frame's body-frame rates (x, y, theta) per unit
    change of the coefficients ``gait.coefficients().reshape(-1)``.
    """
    if system.config.group != "SE2":
        raise ValueError("start_frame_jacobian covers SE(2) systems only")
    N, c_b = default_settings(gait)
    arc = arc_length_samples_with_phases(gait, N)
    A, pullback = system.connection_and_pullback(arc.shapes, check_limits=False)
    coords = optimize_coordinates_from_samples("SE2", arc.shapes, arc.tangents, A, c_b)
    return coords, _start_frame_jacobian(gait, coords, arc, A, pullback)


def _ls_adjoint(M, v, w, seeds):
    """Gradients of seeds @ w in M (o, rows, cols) and v (o, rows), w the regularised solution of |M w - v|^2."""
    U, sv, Vt = np.linalg.svd(M, full_matrices=False)
    lam = RELATIVE_REGULARIZATION * sv[0] ** 2
    # (M^T M + lam I)^-1 from the SVD: V diag(1 / (s^2 + lam)) V^T.
    mu = ((seeds @ Vt.T) / (sv**2 + lam)) @ Vt  # (o, cols)
    Mmu = mu @ M.T  # (o, rows)
    res = v - M @ w
    gM = np.einsum("r,oc->orc", res, mu) - np.einsum("or,c->orc", Mmu, w)
    # lam = rho s_1^2: d lam = 2 rho s_1 u_1^T dM v_1; d w / d lam = -(M^T M + lam I)^-1 w.
    g_lam = -mu @ w  # (o,)
    gM += np.einsum("o,rc->orc", g_lam * 2 * RELATIVE_REGULARIZATION * sv[0], np.outer(U[:, 0], Vt[0]))
    return gM, Mmu


def _start_frame_jacobian(gait: Gait, coords: OptimalCoordinates, arc, A, pullback) -> np.ndarray:
    r, t_unit = arc.shapes, arc.tangents
    N, n = r.shape
    c_b = coords.basis.c
    w_x, w_y, w_t = coords.weights
    r0 = gait(0.0)
    # Forward pieces, as optimize_coordinates_from_samples builds them.
    D = r[:, None, :] - r[None, :, :]  # (N, N, n), r_k - r_j
    q = 1.0 + c_b**2 * np.einsum("kjn,kjn->kj", D, D)
    phi = 1.0 / q
    dphi = (-2.0 * c_b**2 / q**2)[..., None] * D
    roots = _weight_roots(t_unit, n)
    G = np.einsum("kmn,kjn->kmj", roots, dphi)
    design = se2_design(phi, G, roots, A)
    D0 = r0[None] - r  # (N, n)
    q0 = 1.0 + c_b**2 * np.sum(D0 * D0, axis=1)
    p0 = 1.0 / q0
    # Outputs o = (x0, y0, theta0) = (p0 w_x, p0 w_y, p0 w_t - mean_k (phi w_t)_k).
    g_wt = np.zeros((3, N))
    g_wt[2] = p0 - phi.mean(axis=0)
    g_wxy = np.zeros((3, 2 * N))
    g_wxy[0, :N] = p0
    g_wxy[1, N:] = p0
    g_p0 = np.stack([w_x, w_y, w_t])  # (o, N)
    g_phi = np.zeros((3, N, N))
    g_phi[2] = -np.outer(np.full(N, 1.0 / N), w_t)
    # Least squares, back to their matrices and right-hand sides.
    gM1, gv1 = _ls_adjoint(design.M_theta, design.v_theta, w_t, g_wt)
    gM2, gv2 = _ls_adjoint(design.M_xy, design.v_xy, np.concatenate([w_x, w_y]), g_wxy)
    gG = gM1.reshape(3, N, n, N)
    T = gM2.reshape(3, 2, N, n, 2, N)
    gG = gG - T[:, 0, :, :, 0] - T[:, 1, :, :, 1]
    gPa = T[:, 1, :, :, 0] - T[:, 0, :, :, 1]  # (o, N, n, N)
    g_wA = np.zeros((3, N, 3, n))
    g_wA[:, :, 2] = gv1.reshape(3, N, n)
    g_wA[:, :, 0] = -gv2[:, :N * n].reshape(3, N, n)
    g_wA[:, :, 1] = -gv2[:, N * n:].reshape(3, N, n)
    # Pa[k, m, j] = phi[k, j] wA[k, 2, m].
    g_phi += np.einsum("okmj,km->okj", gPa, design.weighted_A[:, 2])
    g_wA[:, :, 2] += np.einsum("okmj,kj->okm", gPa, phi)
    # wA[k, a] = roots[k] A[k, a];  G[k, :, j] = roots[k] dphi[k, j].
    g_roots = np.einsum("okam,kan->okmn", g_wA, A) + np.einsum("okmj,kjn->okmn", gG, dphi)
    g_A = np.einsum("kmn,okam->okan", roots, g_wA)
    g_dphi = np.einsum("okmj,kmn->okjn", gG, roots)
    # roots[k] = I + s t t^T.
    s = np.sqrt(n + 1.0) - 1.0
    g_t = s * np.einsum("okmn,kn->okm", g_roots + np.swapaxes(g_roots, -1, -2), t_unit)
    # phi = 1 / q, dphi = -2 c^2 D / q^2, q = 1 + c^2 |D|^2; p0 likewise with D0 = r0 - r_j.
    g_q = -g_phi / q**2 + 4 * c_b**2 * np.einsum("okjn,kjn->okj", g_dphi, D) / q**3
    g_D = (-2 * c_b**2 / q**2)[..., None] * g_dphi + 2 * c_b**2 * g_q[..., None] * D
    g_q0 = -g_p0 / q0**2
    g_c = (2 * c_b * np.einsum("okj,kj->o", g_q, q - 1.0) / c_b**2
           - 4 * c_b * np.einsum("okjn,kjn->o", g_dphi, D / q[..., None] ** 2)
           + 2 * c_b * g_q0 @ (q0 - 1.0) / c_b**2)
    g_r = g_D.sum(axis=2) - g_D.sum(axis=1) - 2 * c_b**2 * g_q0[..., None] * D0
    g_r += np.stack([pullback(g_A[o]) for o in range(3)])
    raw = _through_samples(gait, arc, g_r, g_t) + _through_width(gait, c_b, g_c)
    # Body-frame rates: (R^T (dx, dy), dtheta) at beta(r0).
    theta0 = float(coords.coords(r0[None])[0, 2])
    ct, st = np.cos(theta0), np.sin(theta0)
    return np.stack([ct * raw[0] + st * raw[1], -st * raw[0] + ct * raw[1], raw[2]])


def _through_width(gait: Gait, c_b, g_c):
    """Gradient (o, C) through the RBF shape constant c = 1 / (WIDTH_PER_RADIUS amplitude) (default_settings)."""
    amp = gait.amplitude()
    coef = gait.coefficients()
    d_amp = np.zeros_like(coef)
    d_amp[:, 1:] = 0.5 * coef[:, 1:] / amp
    d_c = -c_b / amp * d_amp  # dc/dcoef
    return np.einsum("o,ij->oij", g_c, d_c).reshape(len(g_c), -1)


def _through_samples(gait: Gait, arc, g_r, g_t):
    """Gradient (o, C) of the outputs through the samples r_k and unit tangents t_k (o, N, n)."""
    coef = gait.coefficients()
    K = gait.order
    f0, f1, f2 = (fourier_basis(arc.phases, K, m) for m in range(3))
    r_dot = f1 @ coef.T  # (N, n)
    r_ddot = f2 @ coef.T
    speed = np.linalg.norm(r_dot, axis=1)
    t_unit = r_dot / speed[:, None]
    g_rdot = (g_t - np.einsum("okn,kn->ok", g_t, t_unit)[..., None] * t_unit) / speed[:, None]
    g_coef = np.einsum("okn,kc->onc", g_r, f0) + np.einsum("okn,kc->onc", g_rdot, f1)
    g_phase = np.einsum("okn,kn->ok", g_r, r_dot) + np.einsum("okn,kn->ok", g_rdot, r_ddot)
    g_coef += _through_phases(gait, arc, g_phase)
    return g_coef.reshape(len(g_r), -1)


def _through_phases(gait: Gait, arc, g_phase):
    """Gradient (o, n, 2K + 1) through the arc-length phases: np.interp of the trapezoid arc length."""
    coef = gait.coefficients()
    dense = arc.dense
    t = uniform_phases(dense)
    step = 2 * np.pi / dense
    f1 = fourier_basis(t, gait.order, 1)
    r_dot = f1 @ coef.T
    speed = np.linalg.norm(r_dot, axis=1)
    cum = arc.cumulative
    N = len(arc.phases)
    targets = cum[-1] * np.arange(N) / N
    j = np.clip(np.searchsorted(cum, targets, side="right") - 1, 0, dense - 1)
    seg = cum[j + 1] - cum[j]
    frac = targets - cum[j]
    o = len(g_phase)
    g_cum = np.zeros((o, dense + 1))
    g_target = g_phase * step / seg
    np.add.at(g_cum, (slice(None), j), g_phase * (-step / seg + step * frac / seg**2))
    np.add.at(g_cum, (slice(None), j + 1), -g_phase * step * frac / seg**2)
    g_cum[:, -1] += g_target @ (np.arange(N) / N)
    # cum_i = sum_{l < i} inc_l, inc_l = step (speed_l + speed_{l+1}) / 2.
    g_inc = np.cumsum(g_cum[:, :0:-1], axis=1)[:, ::-1]  # sum_{i > l} g_cum_i, (o, dense)
    g_speed = 0.5 * step * (g_inc + np.roll(g_inc, 1, axis=1))
    u = r_dot / speed[:, None]
    return np.einsum("ol,ln,lc->onc", g_speed, u, f1)
