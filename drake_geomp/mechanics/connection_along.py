"""The local connection and the cost metric differentiated along a fixed shape velocity.

The gait objective's gradient needs dA/dr and dM/dr only contracted with
the shape velocity v at each sample: the derivative of ``A(r) v`` and of
``v^T M(r) v`` in r, v held fixed. Both follow from the constraint frames'
Jacobians without the (d, n, n) tensor, in O(N m^2) work per shape point
(N frames, m joints) instead of O(N m^3):

- the frame velocity ``J_r v`` changes with joint k as ``[U_k, J_k]``,
  ``U_k = sum_m J_m qdot_m`` over the joints m before k on the frame's path
  (``qdot = S v``): one matrix product with the path masks;
- with ``H = sum J_g^T W J_g``, ``u = sum J_g^T W J_r v`` and ``y = A v =
  H^-1 u``: ``d y = H^-1 (d u - dH y)``, and for ``M = D - B^T A``:
  ``d(v^T M v) = 2 sum (J_r v)^T W d(J_r v) - 2 y^T d u + y^T dH y``.
"""

from __future__ import annotations

import dataclasses as dc
from typing import Optional

import numpy as np

from ..geometry.lie_groups import SO3
from .spatial_algebra import ad6, bracket6


@dc.dataclass
class ConnectionAlong:
    """At P shape points with shape velocities v (P, n).

    ``A`` (P, d, n); ``dA_along`` (P, d, n) with ``[p, :, b] = sum_a dA[p, :, a, b] v[p, a]``,
    the derivative of A v in r_b; ``metric`` (P, n, n), or None where only
    ``metric_v`` is formed (``planar_chain``); ``dmetric_along`` (P, n),
    the derivative of ``v^T M v`` in r_b; ``metric_v`` (P, n), M v.
    """

    A: np.ndarray
    dA_along: np.ndarray
    metric: Optional[np.ndarray]
    dmetric_along: np.ndarray
    H: Optional[np.ndarray] = None  # J_g^T W J_g (P, d, d), for the conditioning check
    metric_v: Optional[np.ndarray] = None


def frame_sum(X, Y):
    """sum over frames of X^T Y: X (P, N, d, a), Y (P, N, d, b) -> (P, a, b), one batched product."""
    P, N, d = X.shape[:3]
    return np.swapaxes(X.reshape(P, N * d, -1), 1, 2) @ Y.reshape(P, N * d, -1)


def _times(X, S):
    """X @ S for a stack X (..., k) and a matrix S (k, n), as one matrix product."""
    return (X.reshape(-1, X.shape[-1]) @ S).reshape(X.shape[:-1] + (S.shape[1],))


def _embedded(x, idx):
    """Vectors x (..., d) in the solved rows idx of zero 6-vectors."""
    out = np.zeros(x.shape[:-1] + (6,))
    out[..., idx] = x
    return out


def _coad_matrix(w):
    """K(w) (..., 6, 6) with ad(a)^T w = K(w) a: for w = (m, f), [[m^, f^], [f^, 0]]."""
    out = np.zeros(w.shape[:-1] + (6, 6))
    mh, fh = SO3.hat(w[..., :3]), SO3.hat(w[..., 3:])
    out[..., :3, :3], out[..., :3, 3:], out[..., 3:, :3] = mh, fh, fh
    return out


def along_from_full(data, v) -> ConnectionAlong:
    """The same quantities contracted from a full evaluation (``ConnectionData`` with derivatives)."""
    dA_along = np.einsum("pdab,pa->pdb", data.dA, v)
    dmetric_along = np.einsum("pi,pib->pb", v, np.einsum("pijb,pj->pib", data.dmetric, v))
    return ConnectionAlong(data.A, dA_along, data.metric, dmetric_along, metric_v=np.einsum("pij,pj->pi", data.metric, v))


@dc.dataclass
class AlongSetup:
    """What ``connection_along`` needs that does not depend on the velocity: one per set of shape points."""

    Jq_ext: np.ndarray
    Jg6: np.ndarray
    Jg: np.ndarray
    Jr: np.ndarray
    W: np.ndarray
    WJg: np.ndarray
    WJr: np.ndarray
    H: np.ndarray
    B: np.ndarray
    A: np.ndarray
    Jf: np.ndarray
    masks: np.ndarray
    S_ext: np.ndarray
    idx: np.ndarray


def along_setup(Jq_ext, Jg6, Jr6, W, masks, moves_frame, S_ext, idx) -> AlongSetup:
    """The velocity-independent part of ``connection_along`` (see there for the arguments)."""
    Jg = Jg6[..., idx[:, None], idx[None, :]]  # (P, N, d, d)
    Jr = Jr6[..., idx, :]  # (P, N, d, n)
    WJg = W[None] @ Jg
    WJr = W[None] @ Jr
    H = frame_sum(Jg, WJg)
    B = frame_sum(Jg, WJr)
    A = np.linalg.solve(H, B)  # (P, d, n)
    # The dofs that move the frame itself, per unit shape velocity (see along_velocity).
    Jf = _times(Jq_ext * moves_frame[None, :, None, :], S_ext)  # (P, N, 6, n_b)
    return AlongSetup(Jq_ext, Jg6, Jg, Jr, W, WJg, WJr, H, B, A, Jf, masks, S_ext, idx)


def connection_along(Jq_ext, Jg6, Jr6, W, masks, moves_frame, S_ext, idx, v, with_metric=True) -> ConnectionAlong:
    """Drag and momentum metrics (no overconstraint projection): A, M and their derivatives along v.

    Jq_ext (P, N, 6, m+1), Jg6 (P, N, 6, 6), Jr6 (P, N, 6, n) the frames'
    Jacobians; W (N, d, d) the local metrics (symmetric); masks (N, m+1, m+1)
    with ``[m, k]`` 1 where joint m comes before joint k on the frame's path;
    moves_frame (N, m+1); S_ext (m+1, n); idx the solved rows of se(3).
    """
    return along_velocity(along_setup(Jq_ext, Jg6, Jr6, W, masks, moves_frame, S_ext, idx), v, with_metric)


def along_velocity(setup: AlongSetup, v, with_metric=True) -> ConnectionAlong:
    """``connection_along`` for the velocities v (P, n) from its velocity-independent part."""
    Jq_ext, Jg6, Jg, Jr, W, WJg, WJr = setup.Jq_ext, setup.Jg6, setup.Jg, setup.Jr, setup.W, setup.WJg, setup.WJr
    H, B, A, Jf, masks, S_ext, idx = setup.H, setup.B, setup.A, setup.Jf, setup.masks, setup.S_ext, setup.idx
    P, n = v.shape
    y = np.einsum("pdn,pn->pd", A, v)
    # d(J_r v)/dr_b: brackets of the path-ordered partial sums with each joint column.
    qdot = v @ S_ext.T  # (P, m+1)
    U = (Jq_ext * qdot[:, None, None, :]) @ masks[None]  # (P, N, 6, m+1)
    dJrv = _times(bracket6(U, Jq_ext)[:, :, idx, :], S_ext)  # (P, N, d, n_b)
    # dJ_g/dr_b = -ad(J_f,b) J_g, J_f the dofs that move the frame itself. Needed only
    # applied to y, (dJ_g/dr_b) y = [ad(g) J_f,b]_idx with g = J_g y (in 6-D), and
    # transposed on W x: (dJ_g/dr_b)^T W x = -J_g^T ad(J_f,b)^T w = -J_g^T K(w) J_f,b,
    # K((m, f)) = [[m^, f^], [f^, 0]]. Each term is a 6 x 6 matrix per frame times J_f,
    # summed over the frames in one product.
    Jrv = np.einsum("pndk,pk->pnd", Jr, v)  # (P, N, d)
    Jgy = np.einsum("pnij,pj->pni", Jg, y)
    y6 = np.zeros((P, 6))
    y6[:, idx] = y
    WJrv = np.einsum("njk,pnk->pnj", W, Jrv)
    WJgy = np.einsum("njk,pnk->pnj", W, Jgy)
    JgT = np.swapaxes(Jg6, -1, -2)
    L_u = -(JgT @ _coad_matrix(_embedded(WJrv, idx)))[:, :, idx, :]  # (P, N, d, 6)
    L_H = (-(JgT @ _coad_matrix(_embedded(WJgy, idx)))[:, :, idx, :]
           + np.swapaxes(WJg, -1, -2) @ ad6(np.einsum("pnij,pj->pni", Jg6, y6))[:, :, idx, :])
    du = frame_sum(np.swapaxes(L_u, -1, -2), Jf) + frame_sum(WJg, dJrv)  # (P, d, n_b)
    dHy = frame_sum(np.swapaxes(L_H, -1, -2), Jf)
    dy = np.linalg.solve(H, du - dHy)  # (P, d, n_b)
    if with_metric:
        D = frame_sum(Jr, WJr)
        metric = D - np.einsum("pji,pjk->pik", B, A)
        metric = 0.5 * (metric + np.swapaxes(metric, -1, -2))
        dmetric_along = (2 * np.einsum("pnj,pnjb->pb", WJrv, dJrv) - 2 * np.einsum("pi,pib->pb", y, du)
                         + np.einsum("pi,pib->pb", y, dHy))
    else:
        metric = np.broadcast_to(np.eye(n), (P, n, n)).copy()
        dmetric_along = np.zeros((P, n))
    return ConnectionAlong(A, dy, metric, dmetric_along, H, metric_v=np.einsum("pij,pj->pi", metric, v))
