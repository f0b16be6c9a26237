"""The least-squares problems of the gait-based coordinate solve (coordinate_optimization.py).

The coordinates' RBF weights minimise the weighted size of the new
connection at the samples, ``|M w - v|^2`` plus a small Tikhonov term
``lam |w|^2`` (lam = RELATIVE_REGULARIZATION times the largest squared
singular value of M). Here are the weights W^(1/2) that count the gait's
tangent n + 1 times, the design matrices of SE(2) (the rotation, then the
translation) and of the linearised SO(3) problem, and the two solvers:
a MathematicalProgram, or the thin SVD kept for the start frame's adjoint
(coordinate_sensitivity.py).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.solvers import MathematicalProgram, Solve

# Tikhonov weight relative to the largest squared singular value of the
# design matrix: removes the near-null "constant beta" direction.
RELATIVE_REGULARIZATION = 1e-10


def weight_roots(tangents, n):
    """W^(1/2) per sample: I + (sqrt(n+1) - 1) t t^T, so W = I + n t t^T."""
    return np.eye(n)[None] + (np.sqrt(n + 1.0) - 1.0) * np.einsum("ki,kj->kij", tangents, tangents)


def solve_least_squares(M, v, label):
    """min |M w - v|^2 + lam |w|^2 as a MathematicalProgram; returns w, lam, cond(M).

    Solve picks Drake's EqualityConstrainedQPSolver (a direct KKT solve) for
    this program; pydrake does not bind that solver to name it here.
    """
    sv = np.linalg.svd(M, compute_uv=False)
    lam = RELATIVE_REGULARIZATION * sv[0] ** 2 if sv.size else 0.0
    prog = MathematicalProgram()
    w = prog.NewContinuousVariables(M.shape[1], label)
    prog.Add2NormSquaredCost(M, v, w)
    prog.AddQuadraticCost(2 * lam * np.eye(M.shape[1]), np.zeros(M.shape[1]), w, is_convex=True)
    result = Solve(prog)
    if not result.is_success():
        raise RuntimeError(f"coordinate optimization ({label}) failed: solver {result.get_solver_id().name()} "
                           f"returned {result.get_solution_result()}")
    cond = float(sv[0] / sv[-1]) if sv.size and sv[-1] > 0 else float("inf")
    return result.GetSolution(w), lam, cond


def solve_least_squares_svd(M, v, label, factors):
    """As ``solve_least_squares``, from the thin SVD of M (kept in ``factors[label]`` for the adjoint).

    The regularised minimiser is ``w = V diag(s / (s^2 + lam)) U^T v``: one
    factorisation serves the solve and ``coordinate_sensitivity``'s adjoint.
    """
    U, sv, Vt = np.linalg.svd(M, full_matrices=False)
    lam = RELATIVE_REGULARIZATION * sv[0] ** 2
    factors[label] = (U, sv, Vt)
    w = Vt.T @ ((sv / (sv**2 + lam)) * (U.T @ v))
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    return w, lam, cond


def weighted_norm2(A, roots):
    """sum_k |A_k|^2_W with W^(1/2) = roots: A (N, d, n)."""
    return float(np.sum(np.einsum("kdn,knm->kdm", A, roots) ** 2))


@dc.dataclass
class SE2Design:
    """The two SE(2) least-squares problems |M w - v|^2 of the coordinate solve, and the pieces they are built from.

    Rotation: rows ``W^(1/2) (A_theta - grad theta)`` at every sample,
    ``M_theta = G`` (N n, N). Translation: x rows ``A_x - y A_theta - grad x``
    and y rows ``A_y + x A_theta - grad y``, ``M_xy = [[-G, -Pa], [Pa, -G]]``
    (2 N n, 2 N) with ``Pa[k, :, j] = phi_j(r_k) W_k^(1/2) A_theta(r_k)``.
    """

    M_theta: np.ndarray
    v_theta: np.ndarray
    M_xy: np.ndarray
    v_xy: np.ndarray
    weighted_A: np.ndarray  # W_k^(1/2) A_k row by row: (N, 3, n)
    Pa: np.ndarray  # (N, n, N)


def se2_design(phi, G, roots, A) -> SE2Design:
    """The SE(2) problems from phi (N, N), G (N, n, N), the weight roots (N, n, n) and A (N, 3, n)."""
    N, n = G.shape[:2]
    wA = np.einsum("kmn,kdn->kdm", roots, A)  # (N, 3, n)
    Pa = phi[:, None, :] * wA[:, 2, :, None]  # (N, n, N)
    top = np.concatenate([-G, -Pa], axis=2)
    bottom = np.concatenate([Pa, -G], axis=2)
    M_xy = np.concatenate([top.reshape(N * n, 2 * N), bottom.reshape(N * n, 2 * N)])
    v_xy = -np.concatenate([wA[:, 0].reshape(-1), wA[:, 1].reshape(-1)])
    return SE2Design(G.reshape(N * n, N), wA[:, 2].reshape(-1), M_xy, v_xy, wA, Pa)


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
