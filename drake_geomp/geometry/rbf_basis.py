"""Inverse-quadratic radial basis functions, ``phi_k(r) = 1 / (1 + c^2 |r - r_k|^2)``, with their derivatives.

The parameters of the optimal coordinates' frame beta(r) are sums of these,
centred at the samples along the gait (``coordinate_optimization``).
"""

from __future__ import annotations

import numpy as np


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

    def hessians(self, r):
        """d^2 phi_k / dr dr (P, N, n, n)."""
        d = np.atleast_2d(r)[:, None, :] - self.centers[None]
        c2 = self.c**2
        q = 1.0 + c2 * np.einsum("pkn,pkn->pk", d, d)
        n = d.shape[-1]
        return ((-2.0 * c2 / q**2)[..., None, None] * np.eye(n)
                + (8.0 * c2**2 / q**3)[..., None, None] * np.einsum("pki,pkj->pkij", d, d))
