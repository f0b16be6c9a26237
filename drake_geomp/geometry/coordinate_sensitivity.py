"""How the optimal coordinates' frame at the gait's start turns when the gait changes: its exact derivative.

The exact displacement in a gait's own optimal coordinates depends on
them only through the start frame ``beta(r0)`` (``gait_objectives``). When
the coordinates are re-solved for every evaluated gait, the objective's
gradient therefore needs

    J = d/dc log(beta_c(r0)^-1 beta_{c + dc}(r0)),   r0 held fixed,

the body-frame rate at which re-solving for the changed coefficients c
moves that frame. ``optimize_coordinates`` is a chain of differentiable
steps: arc-length samples of the gait, the RBF basis centred on them (its
width from the gait's amplitude), the connection there, the regularised
least-squares problems (SE(2): rotation, then translation; SO(3): the
linearised one) and the centring of the frame.
``optimal_coordinates_and_start_frame_jacobian`` differentiates that chain
in reverse mode, one pass for the three coordinates of the start frame at
once:

- a least-squares solution ``w = (M^T M + lam I)^-1 M^T v`` goes back to
  M and v through ``ThinSVDLeastSquares.adjoint``, from the factorisation
  the solve itself used (``regularized_least_squares``);
- the connection's part goes back through ``connection_and_pullback``
  (frame Jacobians, no dA/dr tensor);
- the arc-length samples move with c through the sampled curve and through
  the trapezoid arc length and its linear interpolation, differentiated as
  computed (piecewise smooth in c).

On SO(3) the solve ends with the rotation nearest the samples' mean
(undone on the right); its rate comes from the polar decomposition's
derivative.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from ..errors import GaitError
from .coordinate_optimization import (
    OptimalCoordinates,
    arc_length_samples_with_phases,
    default_settings,
    levi_civita,
    optimize_coordinates_from_samples,
    se2_design,
    so3_design,
    weight_roots,
    weighted_gradients,
)
from .gait import Gait, check_gait_for, degenerate_reason, fourier_basis, uniform_phases
from .lie_groups import SO3
from .regularized_least_squares import ThinSVDLeastSquares
from .shape_system import ShapeSystem


def optimal_coordinates_and_start_frame_jacobian(system: ShapeSystem, gait: Gait):
    """(coords, J): the gait's optimal coordinates (as ``optimize_coordinates``) and J (3, C), C = n (2K + 1).

    J's rows are the start frame's body-frame rates (SE(2): x, y, theta;
    SO(3): the rotation vector) per unit change of the coefficients
    ``gait.coefficients().reshape(-1)``.
    """
    check_gait_for(gait, system, "gait")
    reason = degenerate_reason(gait)
    if reason:
        raise GaitError(f"cannot optimise coordinates for a degenerate gait: {reason}")
    N, c_b = default_settings(gait)
    arc = arc_length_samples_with_phases(gait, N)
    A, pullback = system.connection_and_pullback(arc.shapes, check_limits=False)
    factors = {}
    coords = optimize_coordinates_from_samples(system.group_name, arc.shapes, arc.tangents, A, c_b, factors=factors)
    if coords.group_name == "SO3" and np.linalg.det(SO3.exp(coords.coords(arc.shapes)).sum(axis=0)) <= 0:
        raise GaitError("the optimal coordinates' mean rotation is not the polar factor of the samples' sum "
                        "(their rotations spread over more than a half turn)")
    return coords, _start_frame_jacobian(gait, coords, arc, A, pullback, factors)


def _least_squares(factors, label, M) -> ThinSVDLeastSquares:
    """The factorisation the solve left in ``factors``, or M's own (a solve that kept none)."""
    found = factors.get(label)
    return found if found is not None else ThinSVDLeastSquares.of(M)


@dc.dataclass
class _Pieces:
    """The forward quantities of the coordinate solve that its derivative reuses."""

    D: np.ndarray  # r_k - r_j (N, N, n)
    q: np.ndarray  # 1 + c^2 |D|^2 (N, N)
    phi: np.ndarray  # phi_j(r_k) (N, N)
    dphi: np.ndarray  # grad phi_j(r_k) (N, N, n)
    roots: np.ndarray  # W_k^(1/2) (N, n, n)
    G: np.ndarray  # (N, n, N)
    D0: np.ndarray  # r0 - r_j (N, n)
    q0: np.ndarray
    p0: np.ndarray  # phi_j(r0) (N,)


def _pieces(r, t_unit, r0, c_b) -> _Pieces:
    D = r[:, None, :] - r[None, :, :]
    q = 1.0 + c_b**2 * np.einsum("kjn,kjn->kj", D, D)
    dphi = (-2.0 * c_b**2 / q**2)[..., None] * D
    roots = weight_roots(t_unit, r.shape[1])
    G = weighted_gradients(t_unit, dphi)
    D0 = r0[None] - r
    q0 = 1.0 + c_b**2 * np.sum(D0 * D0, axis=1)
    return _Pieces(D, q, 1.0 / q, dphi, roots, G, D0, q0, 1.0 / q0)


def _start_frame_jacobian(gait: Gait, coords: OptimalCoordinates, arc, A, pullback, factors) -> np.ndarray:
    r0 = gait(0.0)
    c_b = coords.basis.c
    pc = _pieces(arc.shapes, arc.tangents, r0, c_b)
    if coords.group_name == "SE2":
        g_G, g_phi, g_p0, g_wA, finish = _se2_outputs(coords, pc, A, r0, factors)
    else:
        g_G, g_phi, g_p0, g_wA, finish = _so3_outputs(coords, pc, A, r0, factors)
    # wA[k, a] = roots[k] A[k, a];  G[k, :, j] = roots[k] dphi[k, j];  roots[k] = I + s t t^T.
    # Contracted with t as they arise, never forming the (n, n) gradient of each root.
    n = arc.shapes.shape[1]
    s = np.sqrt(n + 1.0) - 1.0
    t = arc.tangents
    wt = np.einsum("okan,kn->oka", g_wA, t)
    Gt = np.einsum("oknj,kn->okj", g_G, t)
    g_A = g_wA + s * wt[..., None] * t[None, :, None, :]
    g_dphi = np.swapaxes(g_G, -1, -2) + s * Gt[..., None] * t[None, :, None, :]
    # g_t = s (g_roots + g_roots^T) t, g_roots[o, k] = sum_a g_wA[o, k, a] A[k, a]^T + sum_j g_G[o, k, :, j] dphi[k, j]^T.
    At, Pt = np.einsum("kan,kn->ka", A, t), np.einsum("kjn,kn->kj", pc.dphi, t)
    g_t = s * (np.einsum("okam,ka->okm", g_wA, At) + np.einsum("okmj,kj->okm", g_G, Pt)
               + np.einsum("oka,kam->okm", wt, A) + np.einsum("okj,kjm->okm", Gt, pc.dphi))
    # phi = 1 / q, dphi = -2 c^2 D / q^2, q = 1 + c^2 |D|^2; p0 likewise with D0 = r0 - r_j.
    D, q, D0, q0 = pc.D, pc.q, pc.D0, pc.q0
    g_q = -g_phi / q**2 + 4 * c_b**2 * np.einsum("okjn,kjn->okj", g_dphi, D) / q**3
    g_D = (-2 * c_b**2 / q**2)[..., None] * g_dphi + 2 * c_b**2 * g_q[..., None] * D
    g_q0 = -g_p0 / q0**2
    g_c = (2 * c_b * np.einsum("okj,kj->o", g_q, q - 1.0) / c_b**2
           - 4 * c_b * np.einsum("okjn,kjn->o", g_dphi, D / q[..., None] ** 2)
           + 2 * c_b * g_q0 @ (q0 - 1.0) / c_b**2)
    g_r = g_D.sum(axis=2) - g_D.sum(axis=1) - 2 * c_b**2 * g_q0[..., None] * D0
    g_r += pullback(g_A)
    return finish(_through_samples(gait, arc, g_r, g_t) + _through_width(gait, c_b, g_c))


def _se2_outputs(coords, pc: _Pieces, A, r0, factors):
    """Gradients of (x0, y0, theta0) in G, phi, p0 and the weighted A, and the map to body-frame rates."""
    N, n = pc.G.shape[:2]
    w_x, w_y, w_t = coords.weights
    design = factors.get("design") or se2_design(pc.phi, pc.G, pc.roots, A)
    p0, phi = pc.p0, pc.phi
    # (x0, y0, theta0) = (p0 w_x, p0 w_y, p0 w_t - mean_k (phi w_t)_k).
    g_wt = np.zeros((3, N))
    g_wt[2] = p0 - phi.mean(axis=0)
    g_wxy = np.zeros((3, 2 * N))
    g_wxy[0, :N] = p0
    g_wxy[1, N:] = p0
    g_p0 = np.stack([w_x, w_y, w_t])  # (o, N)
    g_phi = np.zeros((3, N, N))
    g_phi[2] = -np.outer(np.full(N, 1.0 / N), w_t)
    # Least squares, back to their matrices and right-hand sides.
    gM1, gv1 = _least_squares(factors, "w_theta", design.M_theta).adjoint(design.M_theta, design.v_theta, w_t, g_wt)
    # The translation as its complex problem (Z_xy = -G + i Pa, nu_xy = -(wA_x + i wA_y)): gradients g
    # of complex inputs mean d out = Re sum conj(g) dX, so G gets -Re g_Z, Pa Im g_Z, wA_x -Re g_nu, wA_y -Im g_nu.
    g_Z, g_nu = _least_squares(factors, "w_xy", design.Z_xy).adjoint(
        design.Z_xy, design.nu_xy, w_x + 1j * w_y, g_wxy[:, :N] + 1j * g_wxy[:, N:])
    g_Z = g_Z.reshape(3, N, n, N)
    g_G = gM1.reshape(3, N, n, N) - g_Z.real
    gPa = g_Z.imag  # (o, N, n, N)
    g_wA = np.zeros((3, N, 3, n))
    g_wA[:, :, 2] = gv1.reshape(3, N, n)
    g_wA[:, :, 0] = -g_nu.real.reshape(3, N, n)
    g_wA[:, :, 1] = -g_nu.imag.reshape(3, N, n)
    # Pa[k, m, j] = phi[k, j] wA[k, 2, m].
    g_phi += np.einsum("okmj,km->okj", gPa, design.weighted_A[:, 2])
    g_wA[:, :, 2] += np.einsum("okmj,kj->okm", gPa, phi)
    theta0 = float(coords.coords(r0[None])[0, 2])
    ct, st = np.cos(theta0), np.sin(theta0)

    def body_rates(raw):  # (R^T (dx, dy), dtheta) at beta(r0)
        return np.stack([ct * raw[0] + st * raw[1], -st * raw[0] + ct * raw[1], raw[2]])

    return g_G, g_phi, g_p0, g_wA, body_rates


def _so3_outputs(coords, pc: _Pieces, A, r0, factors):
    """SO(3): beta(r0) = exp(b(r0)) Q^T, Q the rotation nearest S = sum_k exp(b(r_k)) (polar factor).

    Body-frame rate x = vee(beta^T d beta) = Q (dexp(b0) db0 - vee(Omega)),
    with Q^T dQ = hat(Omega) from ``_polar_rate``.
    """
    N, n = pc.G.shape[:2]
    w = coords.weights  # (3, N)
    b0 = pc.p0 @ w.T
    Q = coords.post_rotation.T
    b = pc.phi @ w.T  # coordinates at the samples (N, 3)
    E, T = SO3.exp(b), SO3.dexp(b)
    S = E.sum(axis=0)
    # x_o = Q[o] dexp(b0) db0 - Q[o] vee(Omega), vee(Omega) = L vec(dS).
    g_b0 = Q @ SO3.dexp(b0)  # (o, 3)
    g_S = -(Q @ _polar_rate(S, Q)).reshape(3, 3, 3)  # (o, 3, 3)
    # dS = sum_k E_k hat(T_k db_k);  <X, hat(y)> = y . vee2(X).
    X = np.einsum("kba,obc->okac", E, g_S)  # E_k^T g_S
    vee2 = np.stack([X[..., 2, 1] - X[..., 1, 2], X[..., 0, 2] - X[..., 2, 0], X[..., 1, 0] - X[..., 0, 1]], -1)
    g_b = np.einsum("kab,oka->okb", T, vee2)  # (o, N, 3)
    g_w = np.einsum("oj,k->ojk", g_b0, pc.p0) + np.einsum("okj,kl->ojl", g_b, pc.phi)  # (o, 3, N)
    g_p0 = g_b0 @ w  # (o, N)
    g_phi = np.einsum("okj,jl->okl", g_b, w)
    # The linearised problem: rows (i, k, m), columns (j, l) (``so3_design``).
    M, v = so3_design(pc.phi, pc.G, pc.roots, A)
    WA = np.einsum("kmn,kdn->kdm", pc.roots, A)
    eps = levi_civita()
    coef = np.einsum("ijq,kqm->ijkm", eps, WA)  # (3, 3, N, n)
    gM, gv = _least_squares(factors, "w_b", M).adjoint(M, v, w.reshape(-1), g_w.reshape(3, -1))
    gB = gM.reshape(3, 3, N, n, 3, N)  # (o, i, k, m, j, l)
    g_G = -np.einsum("oikmil->okml", gB)
    g_phi -= np.einsum("oikmjl,ijkm->okl", gB, coef)
    g_coef = -np.einsum("oikmjl,kl->oijkm", gB, pc.phi)
    g_WA = np.einsum("ijq,oijkm->okqm", eps, g_coef) - gv.reshape(3, 3, N, n).transpose(0, 2, 1, 3)
    return g_G, g_phi, g_p0, g_WA, lambda raw: raw


def _polar_rate(S, Q):
    """L (3, 9): vee(Omega) = L vec(dS) for the polar factor Q of S (Q^T dQ = hat(Omega)).

    With S = Q H (H symmetric): Q^T dS - dS^T Q = hat(Omega) H + H hat(Omega),
    solved in H's eigenbasis; needs det S > 0 (the nearest rotation is then
    the polar factor itself).
    """
    H = Q.T @ S
    H = 0.5 * (H + H.T)
    lam, V = np.linalg.eigh(H)
    L = np.zeros((3, 9))
    for e in range(9):
        dS = np.zeros(9)
        dS[e] = 1.0
        dS = dS.reshape(3, 3)
        K = V.T @ (Q.T @ dS - dS.T @ Q) @ V
        Om = V @ (K / (lam[:, None] + lam[None, :])) @ V.T
        L[:, e] = SO3.vee(Om)
    return L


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
    return np.swapaxes(g_speed[:, :, None] * u[None], 1, 2) @ f1  # sum_l g_speed[o, l] u[l, n] f1[l, c]
