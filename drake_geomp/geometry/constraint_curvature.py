"""The constraint curvature D(-A) of a local connection (the integrand of the cBVI).

Pure Lie algebra on the connection's values: it knows the group (its
bracket) and the arrays A and dA/dr, not where they came from.
"""

from __future__ import annotations

import numpy as np


def curvature_from(group, A, dA):
    """D(-A)_ij = -(dA_j/dr_i - dA_i/dr_j) + [A_i, A_j]; A (P, d, n), dA (P, d, n, n) with dA[..., i] = dA/dr_i.

    Returns (P, d, n, n), skew in its last two axes.
    """
    exterior = -(np.swapaxes(dA, -1, -2) - dA)  # [:, :, i, j] = -(dA_j/dr_i - dA_i/dr_j)
    Ai = np.swapaxes(A, -1, -2)  # (P, n, d)
    br = group.bracket(Ai[:, :, None, :], Ai[:, None, :, :])  # (P, n, n, d)
    return exterior + np.moveaxis(br, -1, 1)
