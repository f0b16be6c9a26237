"""The regularised least squares of the coordinate solve, ``min |M w - v|^2 + lam |w|^2``, and its adjoint.

``lam = RELATIVE_REGULARIZATION s_1(M)^2`` (s_1 the largest singular value)
removes the near-null "constant beta" direction. Two solves of one problem:

- ``solve_as_program``: a MathematicalProgram (a 2-norm-squared cost plus
  the Tikhonov term) that Drake solves directly (``optimize_coordinates``);
- ``ThinSVDLeastSquares``: from M's thin SVD, ``w = V diag(s / (s^2 + lam)) U^T v``.
  The same factors give the reverse-mode derivative (``adjoint``), so the
  coordinate solve and its derivative (``coordinate_sensitivity``) share
  one factorisation.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.solvers import MathematicalProgram, Solve

# Tikhonov weight relative to the largest squared singular value of the
# design matrix: removes the near-null "constant beta" direction.
RELATIVE_REGULARIZATION = 1e-10


def regularization(largest_singular_value: float) -> float:
    """lam of a design matrix whose largest singular value is given."""
    return RELATIVE_REGULARIZATION * largest_singular_value ** 2


def condition_number(sv) -> float:
    """s_1 / s_min of the singular values ``sv`` (largest first); inf when singular."""
    return float(sv[0] / sv[-1]) if sv.size and sv[-1] > 0 else float("inf")


def solve_as_program(M, v, label):
    """min |M w - v|^2 + lam |w|^2 as a MathematicalProgram; returns w, lam, cond(M).

    Solve picks Drake's EqualityConstrainedQPSolver (a direct KKT solve) for
    this program; pydrake does not bind that solver to name it here.
    """
    sv = np.linalg.svd(M, compute_uv=False)
    lam = regularization(sv[0]) if sv.size else 0.0
    prog = MathematicalProgram()
    w = prog.NewContinuousVariables(M.shape[1], label)
    prog.Add2NormSquaredCost(M, v, w)
    prog.AddQuadraticCost(2 * lam * np.eye(M.shape[1]), np.zeros(M.shape[1]), w, is_convex=True)
    result = Solve(prog)
    if not result.is_success():
        raise RuntimeError(f"coordinate optimization ({label}) failed: solver {result.get_solver_id().name()} "
                           f"returned {result.get_solution_result()}")
    return result.GetSolution(w), lam, condition_number(sv)


@dc.dataclass
class ThinSVDLeastSquares:
    """The problem's matrix M = U diag(s) Vt (thin SVD) and its lam: the solve and its adjoint from one factorisation."""

    U: np.ndarray
    s: np.ndarray
    Vt: np.ndarray
    lam: float

    @classmethod
    def of(cls, M) -> "ThinSVDLeastSquares":
        U, sv, Vt = np.linalg.svd(M, full_matrices=False)
        return cls(U, sv, Vt, regularization(sv[0]))

    @property
    def condition_number(self) -> float:
        return condition_number(self.s)

    def solve(self, v) -> np.ndarray:
        """The regularised minimiser ``w = V diag(s / (s^2 + lam)) U^T v``."""
        return self.Vt.T @ ((self.s / (self.s**2 + self.lam)) * (self.U.T @ v))

    def adjoint(self, M, v, w, seeds):
        """Gradients of seeds @ w in M (o, rows, cols) and v (o, rows), w the solution for M and v.

        With ``mu = (M^T M + lam I)^-1 g`` per seed g: ``M mu`` to v and
        ``(v - M w) mu^T - M mu w^T`` to M, and ``-mu^T w`` to lam = rho s_1(M)^2.
        """
        U, sv, Vt, lam = self.U, self.s, self.Vt, self.lam
        # (M^T M + lam I)^-1 from the SVD: V diag(1 / (s^2 + lam)) V^T.
        mu = ((seeds @ Vt.T) / (sv**2 + lam)) @ Vt  # (o, cols)
        Mmu = mu @ M.T  # (o, rows)
        res = v - M @ w
        gM = np.einsum("r,oc->orc", res, mu) - np.einsum("or,c->orc", Mmu, w)
        # lam = rho s_1^2: d lam = 2 rho s_1 u_1^T dM v_1; d w / d lam = -(M^T M + lam I)^-1 w.
        g_lam = -mu @ w  # (o,)
        gM += np.einsum("o,rc->orc", g_lam * 2 * RELATIVE_REGULARIZATION * sv[0], np.outer(U[:, 0], Vt[0]))
        return gM, Mmu


def solve_least_squares_svd(M, v, label, factors):
    """As ``solve_as_program``, from the thin SVD of M (kept in ``factors[label]`` for the adjoint)."""
    problem = ThinSVDLeastSquares.of(M)
    factors[label] = problem
    return problem.solve(v), problem.lam, problem.condition_number
