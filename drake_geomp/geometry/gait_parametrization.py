"""The gait's Fourier coefficients as decision variables, with declared symmetry.

A gait of order K on n shape variables has the coefficient vector
``c = [a0_1, a_11..a_1K, b_11..b_1K, a0_2, ...]`` (length n (2K + 1)), so that
``r(t) = B(t) c`` with ``B(t) = I_n kron fourier_basis(t)``. Symmetry pairs
(``gait.SymmetryPair``) make each follower's coefficients a fixed linear map
of its leader's, so the optimiser's variables are the free ones, ``c = P z``.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .gait import Gait, SymmetryPair, fourier_basis


class FourierParametrization:
    """c = P z: the coefficients of every variable from those of the free ones."""

    def __init__(self, n: int, order: int, pairs: Sequence[SymmetryPair] = ()):
        self.n, self.K = n, order
        self.pairs = tuple(pairs)
        width = 2 * order + 1
        followers = {p.follower: p for p in self.pairs}
        free = [i for i in range(n) if i not in followers]
        P = np.zeros((n * width, len(free) * width))
        column = {i: col for col, i in enumerate(free)}
        for i in free:
            P[i * width:(i + 1) * width, column[i] * width:(column[i] + 1) * width] = np.eye(width)
        for f, p in followers.items():
            rows, cols = f * width, column[p.leader] * width
            R = p.harmonic_map(order)
            P[rows, cols] = p.sign
            k = np.arange(order)
            P[rows + 1 + k, cols + 1 + k] = R[:, 0, 0]
            P[rows + 1 + k, cols + 1 + order + k] = R[:, 0, 1]
            P[rows + 1 + order + k, cols + 1 + k] = R[:, 1, 0]
            P[rows + 1 + order + k, cols + 1 + order + k] = R[:, 1, 1]
        self.P = P

    @property
    def size(self) -> int:
        """Number of decision variables z."""
        return self.P.shape[1]

    def harmonics(self) -> np.ndarray:
        """(size,): the harmonic number k of each decision variable (a0 counts as 1).

        Each free variable owns a block of 2K + 1 consecutive columns of P,
        ordered as c: [a0, a_1..a_K, b_1..b_K].
        """
        part = np.arange(self.size) % (2 * self.K + 1)
        return np.where(part == 0, 1, np.where(part <= self.K, part, part - self.K))

    def index(self, i: int, part: int) -> int:
        """Position in c of variable i's coefficient: part 0 = a0, 1..K = a_k, K+1..2K = b_k."""
        return i * (2 * self.K + 1) + part

    def to_coefficients(self, gait: Gait) -> np.ndarray:
        return gait.coefficients().reshape(-1)

    def to_gait(self, system_name: str, c) -> Gait:
        return Gait.from_coefficients(system_name, np.asarray(c, float).reshape(self.n, 2 * self.K + 1))

    def decision_variables(self, gait: Gait) -> np.ndarray:
        """z whose P z is closest to the gait's coefficients (exact for a gait with the symmetry)."""
        return np.linalg.lstsq(self.P, self.to_coefficients(gait), rcond=None)[0]

    def basis(self, t, derivative: int = 0) -> np.ndarray:
        """B(t) with r^(m)(t) = B(t) c: (T, n, n(2K+1))."""
        row = fourier_basis(t, self.K, derivative)
        return np.einsum("ij,tk->tijk", np.eye(self.n), row).reshape(len(row), self.n, -1)

    def centroid_map(self) -> np.ndarray:
        """E0 (n, n(2K+1)) with E0 c = a0, the gait's centroid."""
        E0 = np.zeros((self.n, self.n * (2 * self.K + 1)))
        E0[np.arange(self.n), [self.index(i, 0) for i in range(self.n)]] = 1.0
        return E0
