"""A shape-dependent change of body frame beta(r), and how the local connection transforms under it.

A new body frame sits at ``beta(r)`` in the original one. The connection
transforms as (eq. localconnectiontrans)

    A_new = Ad(beta^-1) A - beta^-1 dbeta/dr.

``CoordinateChange`` holds that algebra (and its derivative in r) for any
frame given by its coordinates, (x, y, theta) on SE(2) and the rotation
vector on SO(3); ``IdentityCoordinates`` is the original frame (a
baseline). The optimal coordinates (``coordinate_optimization``) are one.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from .lie_groups import SE2, SO3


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
