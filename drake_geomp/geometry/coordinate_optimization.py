"""Gait-based coordinate optimization (paper section III) and its grid baseline.

A new body frame sits at ``beta(r)`` in the original one. The connection
transforms as (eq. localconnectiontrans)

    A_new = Ad(beta^-1) A - beta^-1 dbeta/dr,

and optimal coordinates minimise the weighted size of A_new. Here the
functional is sampled at N points along the gait, and each parameter of
beta is a sum of inverse-quadratic RBFs centred at the samples,
``phi_k(r) = 1 / (1 + c^2 |r - r_k|^2)``. The weighted Frobenius norm counts
the gait's tangent direction n + 1 times and the other shape directions
once (the tangent appears in all n - 1 CCF pairs of the variational gradient).

- SE(2), beta = (x, y, theta): the rotation row is ``A_theta - grad theta``,
  linear in theta's weights, solved first. The translation rows are
  ``R^T (A_v + J p A_theta - grad p)`` (p = (x, y), J the quarter turn);
  R^T does not change the norm, so (x, y) is a second linear problem.
- SO(3), beta = exp(b): linearised, ``A_new ~ A - b x A - grad b``
  (truncated BCH), solved for b; A_new is then recovered exactly with
  ``R^T A - dexp(b) grad b``.

Each least-squares problem is a MathematicalProgram (a 2-norm-squared cost
plus a small Tikhonov term) solved by Drake; cost grows linearly with the
shape dimension n (N samples, n entries each). The grid baseline minimises
the same functional (unit weights) over a full tensor grid with
finite-difference gradients, at a cost exponential in n.
"""

from __future__ import annotations

import dataclasses as dc
import warnings
from typing import Optional

import numpy as np

from ..errors import GaitError
from .coordinate_least_squares import (
    se2_design,
    so3_design,
    solve_least_squares,
    solve_least_squares_svd,
    weight_roots,
    weighted_norm2,
)
from .gait import Gait, check_gait_for, degenerate_reason, uniform_phases
from .lie_groups import SE2, SO3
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


class RBFBasis:
    """Inverse-quadratic RBFs with centres (N, n) and shape constant c."""

    def __init__(self, centers, c):
        self.centers = np.asarray(centers, float)
        self.c = float(c)

    def values(self, r):
        """phi (P, N)."""
        d = np.atleast_2d(r)[:, None, :] - self.centers[None]
        return 1.0 / (1.0 + self.c**2 * np.einsum("pkn,pkn->pk", d, d))

    def gradients(self, r):
        """dphi_k/dr (P, N, n)."""
        d = np.atleast_2d(r)[:, None, :] - self.centers[None]
        q = 1.0 + self.c**2 * np.einsum("pkn,pkn->pk", d, d)
        return (-2.0 * self.c**2 / q**2)[..., None] * d


class CoordinateChange:
    """A shape-dependent change of body frame beta(r); subclasses give its coordinates.

    Subclasses define ``group_name``, ``coords(r)`` (P, 3) and
    ``coords_gradient(r)`` (P, 3, n).
    """

    @property
    def group(self):
        return SE2 if self.group_name == "SE2" else SO3

    # SO(3): beta(r) = exp(coords(r)) @ post_rotation. A constant rotation
    # applied on the right turns A_new by a rotation and leaves its norm
    # unchanged, so it is fixed by convention: the mean of beta over the
    # samples is the identity (the new frame agrees with the original on
    # average, and "pitch" keeps meaning the body's pitch).
    post_rotation = None

    def _post(self):
        return np.eye(3) if self.post_rotation is None else self.post_rotation

    def beta(self, r) -> np.ndarray:
        """beta(r) as group elements (P, 3, 3)."""
        b = self.group.from_coords(self.coords(r))
        return b if self.group_name == "SE2" else b @ self._post()

    def gradient(self, r) -> np.ndarray:
        """beta^-1 dbeta/dr as Lie algebra coordinates: (P, 3, n)."""
        c, dc_ = self.coords(r), self.coords_gradient(r)
        if self.group_name == "SE2":
            theta = c[:, 2]
            ct, st = np.cos(theta), np.sin(theta)
            out = np.empty_like(dc_)
            out[:, 0] = ct[:, None] * dc_[:, 0] + st[:, None] * dc_[:, 1]
            out[:, 1] = -st[:, None] * dc_[:, 0] + ct[:, None] * dc_[:, 1]
            out[:, 2] = dc_[:, 2]
            return out
        return np.einsum("ji,pjk,pkn->pin", self._post(), SO3.dexp(c), dc_)

    def transform_connection(self, r, A) -> np.ndarray:
        """A_new = Ad(beta^-1) A - beta^-1 dbeta/dr at shapes r (P, n), A (P, 3, n)."""
        G = self.group
        binv = G.inverse(self.beta(r))
        return np.einsum("pij,pjn->pin", G.Ad(binv), A) - self.gradient(r)

    def gradient_derivative(self, r) -> np.ndarray:
        """d/dr_i of (beta^-1 dbeta/dr_j): (P, 3, n_j, n_i). Needs ``coords_hessian``."""
        c, dc_, H = self.coords(r), self.coords_gradient(r), self.coords_hessian(r)
        if self.group_name == "SE2":
            theta = c[:, 2]
            ct, st = np.cos(theta), np.sin(theta)
            # eta_j = (R^T dp_j, dtheta_j); d_i(R^T v) = R^T (d_i v - dtheta_i J v).
            dp = dc_[:, :2]  # (P, 2, n_j)
            Jdp = np.stack([-dp[:, 1], dp[:, 0]], axis=1)
            inner = H[:, :2] - np.einsum("pi,pxj->pxji", dc_[:, 2], Jdp)  # (P, 2, n_j, n_i)
            out = np.empty_like(H)
            out[:, 0] = ct[:, None, None] * inner[:, 0] + st[:, None, None] * inner[:, 1]
            out[:, 1] = -st[:, None, None] * inner[:, 0] + ct[:, None, None] * inner[:, 1]
            out[:, 2] = H[:, 2]
            return out
        from .lie_groups import so3_dexp_directional

        T = SO3.dexp(c)  # (P, 3, 3)
        n = dc_.shape[-1]
        out = np.einsum("pab,pbji->paji", T, H)
        for i in range(n):
            dT = so3_dexp_directional(c, dc_[:, :, i])  # (P, 3, 3)
            out[:, :, :, i] += np.einsum("pab,pbj->paj", dT, dc_)
        return np.einsum("ba,pbji->paji", self._post(), out)

    def transform_connection_and_derivative(self, r, A, dA):
        """A_new (P, 3, n) and dA_new (P, 3, n, n), [:, :, j, i] = d A_new_j / d r_i."""
        G = self.group
        binv = G.inverse(self.beta(r))
        Ad = G.Ad(binv)
        A_tilde = np.einsum("pij,pjn->pin", Ad, A)
        eta = self.gradient(r)  # (P, 3, n)
        A_new = A_tilde - eta
        # d_i (Ad(beta^-1) A_j) = -ad(eta_i) Ad A_j + Ad d_i A_j
        ad_eta = G.ad(np.swapaxes(eta, 1, 2))  # (P, n_i, 3, 3)
        dA_new = (np.einsum("pab,pbji->paji", Ad, dA) - np.einsum("piab,pbj->paji", ad_eta, A_tilde)
                  - self.gradient_derivative(r))
        return A_new, dA_new

    def connection_fn(self):
        """An ``A_fn(r, data)`` hook for displacement.sample_gait."""
        return lambda r, data: self.transform_connection(r, data.A)


@dc.dataclass
class IdentityCoordinates(CoordinateChange):
    """beta(r) = identity: the original body frame, as a CoordinateChange (A_new = A)."""

    group_name: str

    def coords(self, r) -> np.ndarray:
        return np.zeros((len(np.atleast_2d(r)), 3))

    def coords_gradient(self, r) -> np.ndarray:
        r = np.atleast_2d(r)
        return np.zeros((len(r), 3, r.shape[1]))

    def coords_hessian(self, r) -> np.ndarray:
        r = np.atleast_2d(r)
        return np.zeros((len(r), 3, r.shape[1], r.shape[1]))


def _rbf_hessians(basis, r):
    """d^2 phi_k / dr dr (P, N, n, n)."""
    d = np.atleast_2d(r)[:, None, :] - basis.centers[None]
    c2 = basis.c**2
    q = 1.0 + c2 * np.einsum("pkn,pkn->pk", d, d)
    n = d.shape[-1]
    return ((-2.0 * c2 / q**2)[..., None, None] * np.eye(n)
            + (8.0 * c2**2 / q**3)[..., None, None] * np.einsum("pki,pkj->pkij", d, d))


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
        return np.einsum("dk,pkij->pdij", self.weights, _rbf_hessians(self.basis, r))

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
        solve = solve_least_squares
    else:
        def solve(M, v, label):
            return solve_least_squares_svd(M, v, label, factors)
    N, n = r.shape
    basis = RBFBasis(r, c)
    phi = basis.values(r)  # (N, N)
    dphi = basis.gradients(r)  # (N, N_rbf, n)
    roots = weight_roots(tangents, n) if tangent_weighting else np.broadcast_to(np.eye(n), (N, n, n))
    # G[k, :, j] = W_k^(1/2) dphi_j(r_k): the weighted gradient design block.
    G = np.einsum("kmn,kjn->kmj", roots, dphi)  # (N, n, N_rbf)
    weights = np.zeros((3, N))
    conds = []
    lam_max = 0.0

    if group_name == "SE2":
        design = se2_design(phi, G, roots, A)
        w, lam, cond = solve(design.M_theta, design.v_theta, "w_theta")
        weights[2] = w
        conds.append(cond)
        lam_max = max(lam_max, lam)
        w, lam, cond = solve(design.M_xy, design.v_xy, "w_xy")
        weights[0], weights[1] = w[:N], w[N:]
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
