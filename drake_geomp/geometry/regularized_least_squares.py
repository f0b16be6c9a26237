"""The regularised least squares of the coordinate solve, ``min |M w - v|^2 + lam |w|^2``, and its adjoint.

``lam = RELATIVE_REGULARIZATION s_1(M)^2`` (s_1 the largest singular value)
removes the near-null "constant beta" direction. Two solves of one problem:

- ``solve_as_program``: a MathematicalProgram (a 2-norm-squared cost plus
  the Tikhonov term) that Drake solves directly (``optimize_coordinates``);
- ``ThinSVDLeastSquares``: from M's thin SVD, ``w = V diag(s / (s^2 + lam)) U^T v``.
  The same factors give the reverse-mode derivative (``adjoint``), so the
  coordinate solve and its derivative (``coordinate_sensitivity``) share
  one factorisation.

The SE(2) translation problem's matrix is the real form
``[[Re Z, -Im Z], [Im Z, Re Z]]`` of a complex matrix Z acting on
``w_x + i w_y``; ``ThinSVDLeastSquares`` solves it as the complex problem
``min |Z w - nu|^2 + lam |w|^2`` (the same minimiser, singular values and
lam), whose SVD takes about a third of the time of the real form's.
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
    """The problem's matrix M = U diag(s) Vh (thin SVD, Vh = V^H) and its lam: the solve and its adjoint
    from one factorisation. M, v and w may be real or complex."""

    U: np.ndarray
    s: np.ndarray
    Vh: np.ndarray
    lam: float

    @classmethod
    def of(cls, M) -> "ThinSVDLeastSquares":
        U, sv, Vh = np.linalg.svd(M, full_matrices=False)
        return cls(U, sv, Vh, regularization(sv[0]))

    @property
    def condition_number(self) -> float:
        return condition_number(self.s)

    def solve(self, v) -> np.ndarray:
        """The regularised minimiser ``w = V diag(s / (s^2 + lam)) U^H v``."""
        return self.Vh.conj().T @ ((self.s / (self.s**2 + self.lam)) * (self.U.conj().T @ v))

    def adjoint(self, M, v, w, seeds):
        """Gradients of ``Re(conj(seeds) @ w)`` in M (o, rows, cols) and v (o, rows), w the solution for M and v.

        A gradient g of a complex input X means ``d out = Re sum conj(g) dX``
        (for real problems, the plain gradient). With ``mu = (M^H M + lam I)^-1 g``
        per seed g: ``M mu`` to v and ``(v - M w) mu^H - M mu w^H`` to M, and
        ``-Re(mu^H w)`` to lam = rho s_1(M)^2.
        """
        U, sv, Vh, lam = self.U, self.s, self.Vh, self.lam
        # (M^H M + lam I)^-1 from the SVD: V diag(1 / (s^2 + lam)) V^H, on the rows of seeds.
        mu = ((seeds @ Vh.T) / (sv**2 + lam)) @ Vh.conj()  # (o, cols)
        Mmu = mu @ M.T  # (o, rows)
        res = v - M @ w
        # lam = rho s_1^2: d lam = 2 rho Re(u_1^H dM v_1); d w / d lam = -(M^H M + lam I)^-1 w.
        g_lam = -(mu.conj() @ w).real  # (o,)
        # gM[o] = res mu[o]^H - (M mu[o]) w^H + c_o u_1 v_1^H: three outer products, as one batched product.
        left = np.stack([np.broadcast_to(res, Mmu.shape), -Mmu,
                         np.outer(g_lam * 2 * RELATIVE_REGULARIZATION * sv[0], U[:, 0])], axis=2)  # (o, rows, 3)
        right = np.stack([mu, np.broadcast_to(w, mu.shape), np.broadcast_to(Vh[0].conj(), mu.shape)], axis=1).conj()
        return left @ right, Mmu


def solve_least_squares_svd(M, v, label, factors):
    """As ``solve_as_program``, from the thin SVD of M (kept in ``factors[label]`` for the adjoint); M may be complex."""
    problem = ThinSVDLeastSquares.of(M)
    factors[label] = problem
    return problem.solve(v), problem.lam, problem.condition_number
