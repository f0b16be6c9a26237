"""Planar serial chains: the connection and its derivatives along the gait by recursions along the chain.

For a planar chain of revolute joints (axes along z) whose constraint
frames ride on its links, everything ``connection_along`` computes from
Drake's dense frame Jacobians follows from prefix and suffix sums along
the chain, O(N) work per shape point instead of O(N m^2).

Work in the body frame F. Joint k (and the virtual rotation of F about F0,
which comes first on every path) moves the links beyond it (away from F)
rigidly with the twist ``Z_k`` per unit joint speed: ``s (c_y, -c_x, 1)``
for a joint at point c of F with axis s z, its sign flipped for a joint
between F and the chain's root (the root side moves relative to F the
other way); the virtual rotation has ``(0, 0, -1)``. With ``W~_i = Ad_i^T
W_i Ad_i`` (``Ad_i = Ad(X_FC_i^-1)``) frame i's metric in F, ``w_i`` its
velocity relative to F (the sum of ``Z_j qdot_j`` over its path) and, for
each joint k, the sums over the frames beyond it ``SW_k = sum W~_i`` and
``Sw_k = sum W~_i w_i``, and ``P_k`` the velocity of the link just beyond k:

    H = SW_virtual,  u = B v = Sw_virtual,  B = [SW_k Z_k] S,  y = A v = H^-1 u,
    v^T M v = sum_i w_i^T W~_i w_i - u^T y,  M v = S^T [Z_k^T (Sw_k - SW_k y)].

Moving joint k turns the frames beyond it and the joints beyond it by
``ad(Z_k)``: ``dW~_i = -(ad^T W~_i + W~_i ad)`` and ``dw_i = ad (w_i - P_k)``,
so that

    du_k = -ad^T Sw_k - SW_k ad P_k,   dH_k y = -ad^T SW_k y - SW_k ad y,
    dy_k = H^-1 (du_k - dH_k y),
    d(v^T M v)_k = -2 Sw_k^T ad P_k - 2 y^T du_k + y^T dH_k y,

with ``ad = ad(Z_k)``, each then mapped to the shape variables by S
(``d/dr_b = sum_k S[k, b] d/dq_k``). ``chain_for`` returns None for any
system this does not cover, which keeps the general path.
"""

from __future__ import annotations

import dataclasses as dc
from typing import Optional

import numpy as np

from .connection_along import ConnectionAlong

# Joint axes and frame rotations count as "about z" to this tolerance.
PLANAR_TOL = 1e-12


def _planar_pose(X):
    """(angle, (x, y)) of a RigidTransform that turns about z only, else None."""
    R = X.rotation().matrix()
    if abs(R[2, 2] - 1.0) > PLANAR_TOL:
        return None
    return float(np.arctan2(R[1, 0], R[0, 0])), X.translation()[:2].copy()


def _rotate(angle, p):
    """R(angle) p for angles (...,) and points (..., 2)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * p[..., 0] - s * p[..., 1], s * p[..., 0] + c * p[..., 1]], axis=-1)


def _mv(M, x):
    """M x for stacks of 3 x 3 matrices (..., 3, 3) and vectors (..., 3), component by component
    (einsum, matmul and broadcast sums are several times slower on stacks of 3 x 3 matrices)."""
    return np.stack([M[..., i, 0] * x[..., 0] + M[..., i, 1] * x[..., 1] + M[..., i, 2] * x[..., 2]
                     for i in range(3)], axis=-1)


def _inverse3(H):
    """Inverses of 3 x 3 matrices (P, 3, 3) by the adjugate (np.linalg is slow on stacks this small).

    Only for H = J_g^T W J_g, whose conditioning the system checks before it is used.
    """
    C = np.empty_like(H)
    for i in range(3):
        for j in range(3):
            i1, i2, j1, j2 = (i + 1) % 3, (i + 2) % 3, (j + 1) % 3, (j + 2) % 3
            C[:, j, i] = H[:, i1, j1] * H[:, i2, j2] - H[:, i1, j2] * H[:, i2, j1]
    det = (H[:, 0] * C[:, :, 0]).sum(axis=1)
    return C / det[:, None, None]


def _metric_in_F(angle, point, W):
    """Ad^T W Ad (..., 3, 3), Ad = Ad(X_FC^-1) for frames at (angle, point) in F, W (N, 3, 3) symmetric.

    With Ad = [[R^T, h], [0, 1]], h = (q_y, -q_x), q = -R^T p: the blocks are R W_vv R^T,
    R (W_vv h + W_vw) and h^T W_vv h + 2 h^T W_vw + W_ww.
    """
    c, s = np.cos(angle), np.sin(angle)
    qx, qy = -(c * point[..., 0] + s * point[..., 1]), -(-s * point[..., 0] + c * point[..., 1])
    h0, h1 = qy, -qx
    a, b, d = W[:, 0, 0], W[:, 0, 1], W[:, 1, 1]
    x00, x01, x10, x11 = c * a - s * b, c * b - s * d, s * a + c * b, s * b + c * d  # R W_vv
    g0 = a * h0 + b * h1 + W[:, 0, 2]
    g1 = b * h0 + d * h1 + W[:, 1, 2]
    out = np.empty(angle.shape + (3, 3))
    out[..., 0, 0] = x00 * c - x01 * s
    out[..., 0, 1] = out[..., 1, 0] = x00 * s + x01 * c
    out[..., 1, 1] = x10 * s + x11 * c
    out[..., 0, 2] = out[..., 2, 0] = c * g0 - s * g1
    out[..., 1, 2] = out[..., 2, 1] = s * g0 + c * g1
    out[..., 2, 2] = h0 * (a * h0 + b * h1) + h1 * (b * h0 + d * h1) + 2 * (h0 * W[:, 0, 2] + h1 * W[:, 1, 2]) + W[:, 2, 2]
    return out


def _dot(a, b):
    return (a * b).sum(axis=-1)


def _ad_v(Z, x):
    """ad(Z) x = [Z, x] in SE(2), Z and x (..., 3)."""
    a = -Z[..., 2] * x[..., 1] + Z[..., 1] * x[..., 2]
    return np.stack([a, Z[..., 2] * x[..., 0] - Z[..., 0] * x[..., 2], np.zeros_like(a)], axis=-1)


def _adT_v(Z, s):
    """ad(Z)^T s, Z and s (..., 3)."""
    return np.stack([Z[..., 2] * s[..., 1], -Z[..., 2] * s[..., 0], Z[..., 1] * s[..., 0] - Z[..., 0] * s[..., 1]],
                    axis=-1)


@dc.dataclass
class ChainKinematics:
    """At P shape points: Z (P, K, 3) the joints' twists (K = joints + 1, the virtual rotation last),
    Wt (P, N, 3, 3) the frames' metrics in F, SW (P, K, 3, 3) their sums beyond each joint, H (P, 3, 3)."""

    Z: np.ndarray
    Wt: np.ndarray
    SW: np.ndarray
    H: np.ndarray
    H_inv: np.ndarray


class PlanarChain:
    """The chain's fixed geometry, read once from the plant; see the module docstring for the recursions."""

    def __init__(self, joints, frames, f_body, F0_pose, W, q0, S_q, S_ext):
        # joints: per joint k (connecting body k and k + 1, bodies numbered from the root):
        # (angle, point) of its frame on the parent, of its frame on the child, its axis sign.
        self.aP = np.array([j[0][0] for j in joints])
        self.pP = np.array([j[0][1] for j in joints]).reshape(-1, 2)
        self.aC = np.array([j[1][0] for j in joints])
        self.pC = np.array([j[1][1] for j in joints]).reshape(-1, 2)
        self.sign = np.array([j[2] for j in joints], float)
        self.nj = len(joints)
        order = np.argsort([b for b, _ in frames], kind="stable")
        self.frame_order = order
        self.frame_body = np.array([frames[i][0] for i in order], int)
        self.frame_angle = np.array([frames[i][1][0] for i in order])
        self.frame_point = np.array([frames[i][1][1] for i in order]).reshape(-1, 2)
        self.W = np.asarray(W, float)[order]
        self.f = f_body
        self.aF0, self.pF0 = F0_pose
        self.q0, self.S_q, self.S_ext = q0, S_q, S_ext  # chain joints' q = q0 + S_q r; qdot_ext = S_ext r_dot
        nj, f = self.nj, f_body
        # Joint k (0-based, between bodies k and k + 1): beyond it, the bodies > k if k >= f, else the bodies <= k.
        self.far = np.arange(nj) >= f
        self.sigma = np.where(self.far, 1.0, -1.0)
        # Frames beyond joint k as a range [lo, hi) of the sorted frames; the virtual rotation: all of them.
        lo = np.where(self.far, np.searchsorted(self.frame_body, np.arange(nj) + 1, side="left"), 0)
        hi = np.where(self.far, len(self.frame_body), np.searchsorted(self.frame_body, np.arange(nj), side="right"))
        self.lo, self.hi = np.append(lo, 0), np.append(hi, len(self.frame_body))
        # The last joint on each frame's path from F (the virtual rotation for frames on F's body).
        b = self.frame_body
        self.frame_last = np.where(b > f, b - 1, np.where(b < f, b, nj))
        # nested[k, m]: m lies on the same side as k and at least as far from F (every joint is beyond the virtual one).
        k, m = np.arange(nj)[:, None], np.arange(nj)[None, :]
        nested = (self.far[:, None] & self.far[None, :] & (m >= k)) | (~self.far[:, None] & ~self.far[None, :] & (m <= k))
        self.nested = np.zeros((nj + 1, nj + 1), bool)
        self.nested[:nj, :nj] = nested
        self.nested[nj, :] = True

    # ------------------------------------------------------------ kinematics
    def _poses(self, shapes):
        """Joint points (P, nj, 2) and frame poses (angle (P, N), point (P, N, 2)), all in F."""
        q = self.q0[None] + shapes @ self.S_q.T  # (P, nj)
        P = len(shapes)
        inc = self.aP[None] + self.sign[None] * q - self.aC[None]
        theta = np.concatenate([np.zeros((P, 1)), np.cumsum(inc, axis=1)], axis=1)  # bodies (P, nb)
        joint_pt = _rotate(theta[:, :-1], self.pP[None])  # relative to the parent body's origin
        step = joint_pt - _rotate(theta[:, 1:], self.pC[None])
        origin = np.concatenate([np.zeros((P, 1, 2)), np.cumsum(step, axis=1)], axis=1)  # bodies (P, nb, 2)
        joint_pt = joint_pt + origin[:, :-1]
        phi = shapes @ self.S_ext[-1]
        thF = theta[:, self.f] + self.aF0 + phi
        pF = origin[:, self.f] + _rotate(theta[:, self.f], self.pF0[None])

        def in_F(p):
            return _rotate(-thF[:, None], p - pF[:, None])

        tb = theta[:, self.frame_body]
        frame_pt = in_F(origin[:, self.frame_body] + _rotate(tb, self.frame_point[None]))
        return in_F(joint_pt), tb + self.frame_angle[None] - thF[:, None], frame_pt

    def _beyond(self, X, axis=1):
        """Sums of X over the frames beyond each joint: the frames' axis (N) of X becomes the joints' (K)."""
        X = np.moveaxis(X, axis, 0)
        C = np.concatenate([np.zeros_like(X[:1]), np.cumsum(X, axis=0)])
        return np.moveaxis(C[self.hi] - C[self.lo], 0, axis)

    def kinematics(self, shapes) -> ChainKinematics:
        c, angle, point = self._poses(shapes)
        P = len(shapes)
        Z = np.zeros((P, self.nj + 1, 3))
        s = (self.sigma * self.sign)[None]
        Z[:, :-1, 0], Z[:, :-1, 1], Z[:, :-1, 2] = s * c[..., 1], -s * c[..., 0], s
        Z[:, -1, 2] = -1.0
        Wt = _metric_in_F(angle, point, self.W)
        SW = self._beyond(Wt)
        return ChainKinematics(Z, Wt, SW, SW[:, -1], _inverse3(SW[:, -1]))

    # ------------------------------------------------------------ quantities
    def connection(self, kin: ChainKinematics):
        """A (P, 3, n) and B (P, 3, n)."""
        Bq = np.swapaxes(_mv(kin.SW, kin.Z), 1, 2)  # (P, 3, K)
        B = Bq @ self.S_ext
        return kin.H_inv @ B, B, Bq

    def metric(self, kin: ChainKinematics, B, A, Bq):
        """The cost metric M = D - B^T A (P, n, n), D from the nested sums."""
        X = np.where(self.nested[None], kin.Z @ Bq, 0.0)  # [k, m] = Z_k . SW_m Z_m for m beyond k
        Dq = X + np.swapaxes(X, 1, 2) - X * np.eye(self.nj + 1)[None]
        D = self.S_ext.T[None] @ Dq @ self.S_ext[None]
        M = D - np.swapaxes(B, 1, 2) @ A
        return 0.5 * (M + np.swapaxes(M, 1, 2)), np.trace(D, axis1=1, axis2=2)

    def _rates(self, kin: ChainKinematics, v):
        """The recursions' sums for velocities v (..., P, n): leading axes of v are a batch over one ``kin``."""
        Z, Wt, SW = kin.Z, kin.Wt, kin.SW
        nj = self.nj
        Y = Z * (v @ self.S_ext.T)[..., None]  # Z_k qdot_k (..., P, K, 3)
        # P_k, the velocity (relative to F) of the link just beyond joint k: the virtual
        # rotation plus the joints from F out to k, on either side of F.
        Pk = np.empty_like(Y)
        f = self.f
        Pk[..., f:nj, :] = np.cumsum(Y[..., f:nj, :], axis=-2)
        if f > 0:
            Pk[..., :f, :] = np.cumsum(Y[..., f - 1::-1, :], axis=-2)[..., ::-1, :]
        Pk += Y[..., -1:, :]
        Pk[..., -1, :] = Y[..., -1, :]
        w = Pk[..., self.frame_last, :]  # each frame's velocity (..., P, N, 3)
        Sw = self._beyond(_mv(Wt, w), axis=-2)  # (..., P, K, 3)
        u = Sw[..., -1, :]
        y = _mv(kin.H_inv, u)
        adP = _ad_v(Z, Pk)
        du = -_adT_v(Z, Sw) - _mv(SW, adP)
        SWy = _mv(SW, y[..., None, :])
        dHy = -_adT_v(Z, SWy) - _mv(SW, _ad_v(Z, y[..., None, :]))
        dy_q = kin.H_inv @ np.swapaxes(du - dHy, -1, -2)  # (..., P, 3, K)
        return Pk, Sw, y, adP, du, SWy, dHy, dy_q @ self.S_ext

    def along(self, kin: ChainKinematics, v, with_metric=True) -> ConnectionAlong:
        """A, d(A v)/dr, M v and d(v^T M v)/dr at the shapes of ``kin`` for velocities v (P, n)."""
        Z, H = kin.Z, kin.H
        Pk, Sw, y, adP, du, SWy, dHy, dA_along = self._rates(kin, v)
        A, B, Bq = self.connection(kin)
        if with_metric:
            dq = -2 * _dot(Sw, adP) - 2 * _dot(y[:, None], du) + _dot(y[:, None], dHy)
            Mv = _dot(Z, Sw - SWy) @ self.S_ext
            return ConnectionAlong(A, dA_along, None, dq @ self.S_ext, H, metric_v=Mv)
        n = v.shape[1]
        return ConnectionAlong(A, dA_along, None, np.zeros((len(v), n)), H, metric_v=v.copy())


    def pullback(self, kin: ChainKinematics, L):
        """sum_ij L[..., p, i, j] dA[p, i, j] / dr_b (..., P, n): the rate of A along each row of L as a
        velocity, all rows and leading indices of L in one batch over the same kinematics."""
        dA = self._rates(kin, np.moveaxis(L, -2, 0))[-1]  # (i, ..., P, 3, n): row i of L as the velocity
        return sum(dA[i, ..., i, :] for i in range(3))


def chain_for(system) -> Optional[PlanarChain]:
    """The system's PlanarChain, or None unless it is one: SE(2), drag or momentum metrics, every
    constraint frame riding on a link of one serial chain of revolute z joints that every shape variable drives."""
    if not system.planar or system.metric_kind == "kinematic":
        return None
    plant = system.plant
    joints = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.parent_body().index() == plant.world_body().index():
            continue
        if joint.num_velocities() == 0:
            continue
        if joint.type_name() != "revolute":
            return None
        axis = np.asarray(joint.revolute_axis())
        if abs(abs(axis[2]) - 1.0) > PLANAR_TOL:
            return None
        parent, child = int(joint.parent_body().index()), int(joint.child_body().index())
        if parent in joints:  # a branch: not a serial chain
            return None
        joints[parent] = (joint, child, float(np.sign(axis[2])))
    children = {child for _, child, _ in joints.values()}
    roots = [b for b in joints if b not in children]
    if len(roots) > 1:
        return None
    bodies = [roots[0]] if roots else [int(system.frame_F0.body().index())]
    chain_joints = []
    while bodies[-1] in joints:
        joint, child, sign = joints[bodies[-1]]
        pose_P = _planar_pose(joint.frame_on_parent().GetFixedPoseInBodyFrame())
        pose_C = _planar_pose(joint.frame_on_child().GetFixedPoseInBodyFrame())
        if pose_P is None or pose_C is None:
            return None
        chain_joints.append((joint, pose_P, pose_C, sign))
        bodies.append(child)
    position = {b: i for i, b in enumerate(bodies)}
    f_body = position.get(int(system.frame_F0.body().index()))
    F0_pose = _planar_pose(system.frame_F0.GetFixedPoseInBodyFrame())
    if f_body is None or F0_pose is None:
        return None
    frames = []
    for cf in system.constraint_frames:
        if cf.body.index() != cf.carrier.index() or int(cf.carrier.index()) not in position:
            return None
        pose = _planar_pose(cf.frame.GetFixedPoseInBodyFrame())
        if pose is None:
            return None
        frames.append((position[int(cf.carrier.index())], pose))
    driven = np.flatnonzero(np.any(system.S_v != 0, axis=1))
    chain_v = [j.velocity_start() for j, *_ in chain_joints]
    if not set(driven) <= set(chain_v):
        return None
    q_idx = [j.position_start() for j, *_ in chain_joints]
    S_ext = np.vstack([system.S_v[chain_v], system.rotation_from_shape[None]])
    return PlanarChain([(pP, pC, s) for _, pP, pC, s in chain_joints], frames, f_body, F0_pose, system.W,
                       system.q_nominal[q_idx], system.S_q[q_idx], S_ext)
