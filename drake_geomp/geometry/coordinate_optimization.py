"""Gait-based coordinate optimization (paper section III) and its grid baseline.

A new body frame sits at ``beta(r)`` in the original one, and the
connection transforms to A_new (``coordinate_change``); optimal coordinates
minimise the weighted size of A_new. Here the functional is sampled at N
points along the gait, and each parameter of beta is a sum of
inverse-quadratic RBFs centred at the samples,
``phi_k(r) = 1 / (1 + c^2 |r - r_k|^2)`` (``rbf_basis``). The weighted
Frobenius norm counts the gait's tangent direction n + 1 times and the other
shape directions once (the tangent appears in all n - 1 CCF pairs of the
variational gradient).

- SE(2), beta = (x, y, theta): the rotation row is ``A_theta - grad theta``,
  linear in theta's weights, solved first. The translation rows are
  ``R^T (A_v + J p A_theta - grad p)`` (p = (x, y), J the quarter turn);
  R^T does not change the norm, so (x, y) is a second linear problem.
- SO(3), beta = exp(b): linearised, ``A_new ~ A - b x A - grad b``
  (truncated BCH), solved for b; A_new is then recovered exactly with
  ``R^T A - dexp(b) grad b``.

Each least-squares problem is a MathematicalProgram (a 2-norm-squared cost
plus a small Tikhonov term) solved by Drake, or, when the start frame's
derivative is wanted, from its thin SVD, which the derivative reuses
(``regularized_least_squares``); cost grows linearly with the shape
dimension n (N samples, n entries each). The grid baseline minimises the
same functional (unit weights) over a full tensor grid with
finite-difference gradients, at a cost exponential in n.
"""

from __future__ import annotations

import dataclasses as dc
import warnings
from typing import Optional

import numpy as np

from ..errors import GaitError
from .coordinate_change import CoordinateChange
from .gait import Gait, check_gait_for, degenerate_reason, uniform_phases
from .lie_groups import SO3
from .rbf_basis import RBFBasis
from .regularized_least_squares import solve_as_program, solve_least_squares_svd
from .shape_system import ShapeSystem

# Samples along the gait: enough to resolve a Fourier series of order K
# (about 8 per harmonic), never fewer than 24.
SAMPLES_PER_HARMONIC = 8
MIN_SAMPLES = 24
# Shape constant: the RBF width 1/c is this fraction of the gait's RMS
# radius, wide enough to reach across the gait (so gradients normal to it
# are representable), narrow enough to stay well conditioned.
WIDTH_PER_RADIUS = 1.0
# Above this condition number of the (unregularised) design matrix the
# RBF fit is numerically meaningless off the samples: we warn. The default
# c gives ~1e6 on the shipped systems; 1/3 of it already ~1e13.
CONDITION_WARNING = 1e12


@dc.dataclass
class OptimalCoordinates(CoordinateChange):
    """beta(r) as RBF sums; evaluates beta, its gradient and A_new anywhere.

    ``weights`` has shape (3, N): one row per coordinate of beta, (x, y,
    theta) for SE(2) and the rotation vector b for SO(3). ``offset`` (3,) is
    subtracted from the coordinates (it centres theta on the samples).
    """

    group_name: str
    basis: RBFBasis
    weights: np.ndarray
    offset: np.ndarray
    samples: np.ndarray
    tangents: np.ndarray
    regularization: float
    condition_number: float
    residual_original: float
    residual_optimal: float

    @property
    def rbf_count(self) -> int:
        return len(self.basis.centers)

    @property
    def shape_constant(self) -> float:
        return self.basis.c

    def coords(self, r) -> np.ndarray:
        """Coordinates of beta(r): (P, 3), (x, y, theta) or the rotation vector."""
        return self.basis.values(r) @ self.weights.T - self.offset

    def coords_gradient(self, r) -> np.ndarray:
        """d coords / dr: (P, 3, n)."""
        return np.einsum("dk,pkn->pdn", self.weights, self.basis.gradients(r))

    def coords_hessian(self, r) -> np.ndarray:
        """d^2 coords / dr dr: (P, 3, n, n)."""
        return np.einsum("dk,pkij->pdij", self.weights, self.basis.hessians(r))

    def settings(self) -> dict:
        return {"rbf_count": self.rbf_count, "shape_constant": self.shape_constant,
                "regularization": self.regularization, "condition_number": self.condition_number,
                "residual_original": self.residual_original, "residual_optimal": self.residual_optimal}


@dc.dataclass
class ArcLengthSamples:
    """N points of a gait evenly spaced in Euclidean arc length, and the dense trapezoid arc length behind them."""

    phases: np.ndarray  # (N,)
    shapes: np.ndarray  # (N, n)
    tangents: np.ndarray  # unit, (N, n)
    cumulative: np.ndarray  # arc length at the dense phases and at 2 pi, (dense + 1,)
    dense: int

    @property
    def length(self) -> float:
        return float(self.cumulative[-1])


def arc_length_samples_with_phases(gait: Gait, N: int, dense: int = 2048) -> ArcLengthSamples:
    """The samples by linear interpolation of the trapezoid arc length on ``dense`` uniform phases."""
    t = uniform_phases(dense)
    speed = np.linalg.norm(gait(t, 1), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (speed + np.roll(speed, -1)) * (2 * np.pi / dense))])
    targets = cum[-1] * np.arange(N) / N
    phases = np.interp(targets, cum, np.concatenate([t, [2 * np.pi]]))
    r_dot = gait(phases, 1)
    return ArcLengthSamples(phases, gait(phases), r_dot / np.linalg.norm(r_dot, axis=1, keepdims=True), cum, dense)


def arc_length_samples(gait: Gait, N: int, dense: int = 2048):
    """N points evenly spaced in Euclidean arc length: phases (N,), shapes (N, n), unit tangents (N, n), length."""
    arc = arc_length_samples_with_phases(gait, N, dense)
    return arc.phases, arc.shapes, arc.tangents, arc.length


def default_settings(gait: Gait, n_samples: Optional[int] = None, shape_constant: Optional[float] = None):
    """N and c from the gait: N ~ 8 per harmonic; 1/c ~ the gait's RMS radius."""
    N = n_samples or max(MIN_SAMPLES, SAMPLES_PER_HARMONIC * gait.order)
    radius = gait.amplitude()
    c = shape_constant or 1.0 / (WIDTH_PER_RADIUS * radius)
    return N, c


def weight_roots(tangents, n):
    """W^(1/2) per sample: I + (sqrt(n+1) - 1) t t^T, so W = I + n t t^T."""
    return np.eye(n)[None] + (np.sqrt(n + 1.0) - 1.0) * np.einsum("ki,kj->kij", tangents, tangents)


def weighted_gradients(tangents, dphi, tangent_weighting=True):
    """G[k, :, j] = W_k^(1/2) grad phi_j(r_k) (N, n, N_rbf) for the roots of ``weight_roots`` (or W = I).

    W_k^(1/2) = I + s t_k t_k^T is applied as a rank-one update, never as an (n, n) product.
    """
    G = np.swapaxes(dphi, 1, 2)
    if not tangent_weighting:
        return np.ascontiguousarray(G)
    s = np.sqrt(tangents.shape[1] + 1.0) - 1.0
    return G + s * tangents[:, :, None] * np.einsum("kn,kjn->kj", tangents, dphi)[:, None, :]


def weighted_norm2(A, roots):
    """sum_k |A_k|^2_W with W^(1/2) = roots: A (N, d, n)."""
    return float(np.sum(np.einsum("kdn,knm->kdm", A, roots) ** 2))


@dc.dataclass
class SE2Design:
    """The two SE(2) least-squares problems of the coordinate solve, and the pieces they are built from.

    Rotation: rows ``W^(1/2) (A_theta - grad theta)`` at every sample,
    ``|M_theta w - v_theta|^2`` with ``M_theta = G`` (N n, N). Translation: x
    rows ``A_x - y A_theta - grad x`` and y rows ``A_y + x A_theta - grad y``,
    one complex problem ``|Z_xy (w_x + i w_y) - nu_xy|^2`` with
    ``Z_xy = -G + i Pa`` (N n, N), ``Pa[k, :, j] = phi_j(r_k) W_k^(1/2) A_theta(r_k)``
    and ``nu_xy = -W^(1/2) (A_x + i A_y)``. Its real form ``M_xy = [[-G, -Pa], [Pa, -G]]``
    (2 N n, 2 N) on ``(w_x, w_y)`` is what a real solver takes.
    """

    M_theta: np.ndarray
    v_theta: np.ndarray
    Z_xy: np.ndarray
    nu_xy: np.ndarray
    weighted_A: np.ndarray  # W_k^(1/2) A_k row by row: (N, 3, n)
    Pa: np.ndarray  # (N, n, N)

    @property
    def M_xy(self) -> np.ndarray:
        Z = self.Z_xy
        return np.block([[Z.real, -Z.imag], [Z.imag, Z.real]])

    @property
    def v_xy(self) -> np.ndarray:
        return np.concatenate([self.nu_xy.real, self.nu_xy.imag])


def se2_design(phi, G, roots, A) -> SE2Design:
    """The SE(2) problems from phi (N, N), G (N, n, N), the weight roots (N, n, n) and A (N, 3, n)."""
    N, n = G.shape[:2]
    wA = np.einsum("kmn,kdn->kdm", roots, A)  # (N, 3, n)
    Pa = phi[:, None, :] * wA[:, 2, :, None]  # (N, n, N)
    Z_xy = (-G + 1j * Pa).reshape(N * n, N)
    nu_xy = -(wA[:, 0] + 1j * wA[:, 1]).reshape(-1)
    return SE2Design(G.reshape(N * n, N), wA[:, 2].reshape(-1), Z_xy, nu_xy, wA, Pa)


def levi_civita() -> np.ndarray:
    """eps (3, 3, 3) with (a x b)_i = sum_jk eps_ijk a_j b_k."""
    eps = np.zeros((3, 3, 3))
    for i, j, k in [(0, 1, 2), (1, 2, 0), (2, 0, 1)]:
        eps[i, j, k], eps[i, k, j] = 1.0, -1.0
    return eps


def so3_design(phi, G, roots, A):
    """M (3 N n, 3 N) and v of the linearised SO(3) problem |M w - v|^2, A_new ~ A - b x A - grad b.

    Rows (i, k, m): component i of the weighted residual at sample k, shape
    direction m; columns (j, l): RBF l of coordinate j of b. With
    ``coef[i, j] = sum_q eps_ijq W^(1/2) A_q``, the residual is
    ``W^(1/2) A_i - sum_j coef[i, j] phi w_j - G w_i``.
    """
    N, n = G.shape[:2]
    WA = np.einsum("kmn,kdn->kdm", roots, A)  # (N, 3, n) weighted
    coef = np.einsum("ijq,kqm->ijkm", levi_civita(), WA)  # (3, 3, N, n)
    blocks = np.zeros((N, 3, n, 3, N))
    for i in range(3):
        blocks[:, i, :, i, :] -= G
        for j in range(3):
            blocks[:, i, :, j, :] -= coef[i, j][:, :, None] * phi[:, None, :]
    M = blocks.transpose(1, 0, 2, 3, 4).reshape(3 * N * n, 3 * N)
    return M, -WA.transpose(1, 0, 2).reshape(-1)


def optimize_coordinates(system: ShapeSystem, gait: Gait, n_samples: Optional[int] = None, shape_constant: Optional[float] = None,
                         tangent_weighting: bool = True, source: str = "gait") -> OptimalCoordinates:
    """Optimal coordinates for ``gait`` from N samples of the connection along it."""
    check_gait_for(gait, system, source)
    reason = degenerate_reason(gait)
    if reason:
        raise GaitError(f"{source}: cannot optimise coordinates for a degenerate gait: {reason}; "
                        "give the gait two shape oscillations out of phase")
    N, c = default_settings(gait, n_samples, shape_constant)
    _, r, tangents, _ = arc_length_samples(gait, N)
    A = system.evaluate(r, derivatives=False).A  # (N, 3, n)
    return optimize_coordinates_from_samples(system.group_name, r, tangents, A, c, tangent_weighting)


def optimize_coordinates_from_samples(group_name, r, tangents, A, c, tangent_weighting=True,
                                      factors: Optional[dict] = None) -> OptimalCoordinates:
    """The least-squares solve itself, given the connection at the samples.

    With a dict ``factors`` the problems are solved from their SVDs, which
    are left there by label (what the start frame's derivative reuses);
    without, as MathematicalPrograms.
    """
    if factors is None:
        solve = solve_as_program
    else:
        def solve(M, v, label):
            return solve_least_squares_svd(M, v, label, factors)
    N, n = r.shape
    basis = RBFBasis(r, c)
    phi = basis.values(r)  # (N, N)
    dphi = basis.gradients(r)  # (N, N_rbf, n)
    roots = weight_roots(tangents, n) if tangent_weighting else np.broadcast_to(np.eye(n), (N, n, n))
    # G[k, :, j] = W_k^(1/2) dphi_j(r_k): the weighted gradient design block.
    G = weighted_gradients(tangents, dphi, tangent_weighting)  # (N, n, N_rbf)
    weights = np.zeros((3, N))
    conds = []
    lam_max = 0.0

    if group_name == "SE2":
        design = se2_design(phi, G, roots, A)
        if factors is not None:
            factors["design"] = design
        w, lam, cond = solve(design.M_theta, design.v_theta, "w_theta")
        weights[2] = w
        conds.append(cond)
        lam_max = max(lam_max, lam)
        if factors is None:  # a real solver: the real form
            w, lam, cond = solve(design.M_xy, design.v_xy, "w_xy")
            weights[0], weights[1] = w[:N], w[N:]
        else:
            w, lam, cond = solve(design.Z_xy, design.nu_xy, "w_xy")
            weights[0], weights[1] = w.real, w.imag
        conds.append(cond)
        lam_max = max(lam_max, lam)
    else:
        M, v = so3_design(phi, G, roots, A)
        w, lam, cond = solve(M, v, "w_b")
        weights = w.reshape(3, N)
        conds.append(cond)
        lam_max = lam
    # Only the SE(2) rotation is free up to a constant (the translation rows
    # see p itself through J p A_theta): centre theta on the samples.
    offset = np.zeros(3)
    if group_name == "SE2":
        offset[2] = (phi @ weights[2]).mean()
    result = OptimalCoordinates(group_name, basis, weights, offset, r, tangents, lam_max, max(conds),
                                weighted_norm2(A, roots), 0.0)
    if group_name == "SO3":
        # The closest rotation to the mean of exp(b) over the samples, undone on the right.
        U, _, Vt = np.linalg.svd(SO3.exp(result.coords(r)).sum(axis=0))
        mean = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt
        result.post_rotation = mean.T
    result.residual_optimal = weighted_norm2(result.transform_connection(r, A), roots)
    if result.condition_number > CONDITION_WARNING:
        warnings.warn(f"the RBF system is ill-conditioned (condition number {result.condition_number:.3g}); "
                      "use a larger shape constant c (narrower RBFs) or fewer samples", RuntimeWarning, stacklevel=2)
    return result
