"""se(3) maps batched over sample points and frames, in Drake's (w, v) ordering.

pydrake's SpatialVelocity and RigidTransform act on one element at a time;
the local connection needs them over every sample point and constraint
frame at once.
"""

from __future__ import annotations

import numpy as np

from ..geometry.lie_groups import SO3


def ad6(V):
    """ad(V) (..., 6, 6) in Drake's (w, v) ordering: [[w^, 0], [v^, w^]]."""
    out = np.zeros(V.shape[:-1] + (6, 6))
    wh, vh = SO3.hat(V[..., :3]), SO3.hat(V[..., 3:])
    out[..., :3, :3], out[..., 3:, 3:], out[..., 3:, :3] = wh, wh, vh
    return out


def cross(a, b):
    """Cross product on the first axis (3, ...) x (3, ...), broadcasting the rest."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def bracket6_pairs(J):
    """[J_m, J_k] for every pair of columns of J (..., 6, m): (..., 6, m, m), Drake (w, v) order."""
    Jt = np.moveaxis(J, -2, 0)  # (6, ..., m)
    w, v = Jt[:3], Jt[3:]
    wm, wk, vm, vk = w[..., :, None], w[..., None, :], v[..., :, None], v[..., None, :]
    out = np.concatenate([cross(wm, wk), cross(wm, vk) + cross(vm, wk)])  # (6, ..., m, m)
    return np.moveaxis(out, 0, -3)


def bracket6_columns(V, J):
    """[V_b, J_c] for columns b of V (..., 6, n) and c of J (..., 6, q): (..., n, 6, q)."""
    Vt, Jt = np.moveaxis(V, -2, 0), np.moveaxis(J, -2, 0)  # (6, ..., n), (6, ..., q)
    w, v = Vt[:3][..., :, None], Vt[3:][..., :, None]
    wj, vj = Jt[:3][..., None, :], Jt[3:][..., None, :]
    out = np.concatenate([cross(w, wj), cross(w, vj) + cross(v, wj)])  # (6, ..., n, q)
    return np.moveaxis(out, 0, -2)


def Ad6_inverse(X):
    """Ad(X^-1) for homogeneous X (..., 4, 4), Drake (w, v) ordering."""
    R, p = X[..., :3, :3], X[..., :3, 3]
    Rt = np.swapaxes(R, -1, -2)
    out = np.zeros(X.shape[:-2] + (6, 6))
    out[..., :3, :3] = Rt
    out[..., 3:, 3:] = Rt
    # Ad(X^-1) = [[R^T, 0], [-R^T p^, R^T]]
    out[..., 3:, :3] = -Rt @ SO3.hat(p)
    return out


def _cross_into(x, y, out, add=False):
    """x x y along axis -2 of (..., 3, q) arrays, written (or added) into out."""
    parts = (x[..., 1, :] * y[..., 2, :] - x[..., 2, :] * y[..., 1, :],
             x[..., 2, :] * y[..., 0, :] - x[..., 0, :] * y[..., 2, :],
             x[..., 0, :] * y[..., 1, :] - x[..., 1, :] * y[..., 0, :])
    for i, part in enumerate(parts):
        if add:
            out[..., i, :] += part
        else:
            out[..., i, :] = part


def bracket6(a, b):
    """[a, b] column by column: a, b (..., 6, q) (broadcast) -> (..., 6, q)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    _cross_into(a[..., :3, :], b[..., :3, :], out[..., :3, :])
    _cross_into(a[..., :3, :], b[..., 3:, :], out[..., 3:, :])
    _cross_into(a[..., 3:, :], b[..., :3, :], out[..., 3:, :], add=True)
    return out
