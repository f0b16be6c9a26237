"""The local connection from the constraint frames' Jacobians: the paper's eqs. (2)-(4).

With ``g_i = X_FC_i`` the pose of constraint frame i in the body frame F,

    J_g^i = Ad(g_i^-1)                (body velocity xi of F -> body velocity of C_i)
    J_r^i = g_i^-1 dg_i/dr            (shape velocity -> body velocity of C_i)
    H = sum J_g^T W_i J_g,  B = sum J_g^T W_i J_r,  A = H^-1 B,  xi = -A r_dot.

dA/dr is exact and analytic: for a kinematic chain the body Jacobian's
columns satisfy ``dJ_m/dq_k = [J_m, J_k]`` when joint k lies after joint m
on the path from F to C_i (else 0), and ``dJ_g/dr_k = -ad(J_r,k) J_g``.
The cost metric is ``M = D - B^T A`` (D = J_r^T W J_r): the power of drag
systems, the reduced mass matrix of inertial ones.

For SO(3) systems the translation of the body frame is solved too (the robot
is free; zero total spatial momentum) and only the rotation rows are reported:
the rotation part of the reconstruction does not depend on translation.

Overconstrained kinematic systems (paper appendix): the constraint
residuals at xi = -A r_dot, ``E = P^T W (J_r - J_g A)``, span the same rows
as the appendix's G (since J_g^T W (J_r - J_g A) = 0), so the feasible shape
velocities are ker(E) and ``A_feasible = A (I - E^+ E)``.

Everything here is a function of arrays: the frame Jacobians at the shape
points (frame_kinematics.FrameJacobians) and a system's ConnectionStructure.
"""

from __future__ import annotations

import dataclasses as dc
from typing import Optional

import numpy as np

from ..errors import ConfigError, SingularConnectionError
from . import local_metrics
from .connection_along import along_setup, along_velocity, connection_along, frame_sum
from .spatial_algebra import bracket6_columns, bracket6_pairs

# H = J_g^T W J_g with a condition number above this is treated as singular:
# A would carry fewer than ~4 significant digits.
SINGULAR_CONDITION = 1e12
# Relative singular-value cut for the rank of the overconstrained residual E.
RANK_TOLERANCE = 1e-9
# The cost metric M = D - B^T A must be positive definite: its smallest
# eigenvalue above this fraction of trace(D), the metric of the joints alone.
# Shipped systems sit at 1e-5 or more; a body that no constraint holds (a
# single drag frame) or a drag frame without lateral drag gives 1e-16 or less.
METRIC_DEFINITE = 1e-10


@dc.dataclass
class ConnectionData:
    """Local connection and friends at P shape points.

    Shapes: ``A`` (P, d, n) with ``xi = -A r_dot``; ``dA`` (P, d, n, n) with
    ``dA[p, :, a, b] = d A[:, a] / d r_b``; ``metric`` (P, n, n) the cost
    metric; ``dmetric`` (P, n, n, n) with the derivative index last. d is dim G.
    ``A_full`` keeps the translation rows of SO(3) systems (P, 6, n).
    """

    A: np.ndarray
    dA: Optional[np.ndarray]
    metric: np.ndarray
    dmetric: Optional[np.ndarray]
    A_full: np.ndarray
    feasible_projector: Optional[np.ndarray] = None
    # trace(D) (P,), D = J_r^T W J_r the metric before the body's motion is
    # eliminated: the scale the cost metric's eigenvalues are measured on.
    metric_scale: Optional[np.ndarray] = None


@dc.dataclass(frozen=True)
class ConnectionStructure:
    """What a system's connection is made of besides the frame Jacobians at the shape points.

    ``W`` (N, d, d) the frames' local metrics; ``masks``, ``moves_frame``
    and ``S_ext`` as frame_kinematics.FrameKinematics and
    system_model.SystemModel; ``solved`` the rows of se(3) solved in
    (SE(2): w_z, v_x, v_y), ``reported`` the rows of the solution reported
    (SO(3): the rotation); ``constraint_rows`` P_i^T W_i of kinematic
    metrics; ``name`` names the system in messages.
    """

    name: str
    W: np.ndarray
    masks: np.ndarray
    moves_frame: np.ndarray
    S_ext: np.ndarray
    solved: np.ndarray
    reported: np.ndarray
    metric_kind: str
    cost_metric: str
    constraint_rows: Optional[list] = None

    @property
    def kinematic(self) -> bool:
        return self.metric_kind == "kinematic"

    @property
    def identity_metric(self) -> bool:
        """Euclidean and kinematic systems measure gaits by the identity."""
        return self.cost_metric == "euclidean" or self.kinematic


def solved_indices(planar: bool) -> np.ndarray:
    """The rows of se(3) the connection is solved in (SE(2): w_z, v_x, v_y)."""
    return local_metrics.PLANAR_INDICES if planar else np.arange(6)


def check_conditioning(H, shapes, name: str) -> None:
    """Raise SingularConnectionError where H = J_g^T W J_g (P, d, d) is singular at shapes (P, n)."""
    cond = np.linalg.cond(H)
    bad = ~np.isfinite(cond) | (cond > SINGULAR_CONDITION)
    if bad.any():
        p = int(np.argmax(bad))
        raise SingularConnectionError(
            f"{name}: J_g^T W J_g is singular at shape point {np.round(shapes[p], 6).tolist()} "
            f"(condition number {cond[p]:.3g}); the constraints do not determine the body velocity there "
            "(e.g. all wheel axles parallel or meeting at one point); move the shape away from it")


def connection_data(s: ConnectionStructure, jac, shapes, derivatives: bool = True) -> ConnectionData:
    """A, dA/dr and the cost metric at shapes (P, n) from the frame Jacobians there (FrameJacobians)."""
    P, n = shapes.shape
    Jq_ext, Jg6, Jr6 = jac
    idx = s.solved
    Jg = Jg6[..., idx[:, None], idx[None, :]]
    Jr = Jr6[..., idx, :]
    W = s.W
    WJg, WJr = W[None] @ Jg, W[None] @ Jr
    H = frame_sum(Jg, WJg)
    B = frame_sum(Jg, WJr)
    check_conditioning(H, shapes, s.name)
    A_full = np.linalg.solve(H, B)
    D = frame_sum(Jr, WJr)

    dA_full = dB = dD = dJg = dJr = None
    if derivatives:
        dJq = bracket6_pairs(Jq_ext) * s.masks[None, :, None, :, :]  # [J_m, J_k] (P, N, 6, m+1, m+1)
        # dJr6[..., a, b] = sum_mk S_ma S_kb dJq[..., m, k], as two matrix products.
        dJr6 = np.swapaxes(np.swapaxes(dJq @ s.S_ext, -1, -2) @ s.S_ext, -1, -2)
        # g_i changes only through the dofs that move the frame itself.
        Jr6_frame = (Jq_ext * s.moves_frame[None, :, None, :]) @ s.S_ext
        # dJg/dr_b = -ad(J_r,b) J_g, column by column of J_g.
        dJg6 = -bracket6_columns(Jr6_frame, Jg6)
        dJg = dJg6[..., idx[:, None], idx[None, :]]  # (P, N, n, d, d)
        dJr = dJr6[:, :, idx]  # (P, N, d, n, n)
        dH = np.einsum("pnbji,njk,pnkl->pbil", dJg, W, Jg, optimize=True)
        dH = dH + np.swapaxes(dH, -1, -2)
        dB = np.einsum("pnbji,njk,pnkl->pbil", dJg, W, Jr, optimize=True) + np.einsum("pnji,njk,pnklb->pbil", Jg, W, dJr, optimize=True)
        rhs = dB - np.einsum("pbij,pjk->pbik", dH, A_full)
        dA_b = np.linalg.solve(H[:, None], rhs)  # (P, n_b, d, n)
        dA_full = np.moveaxis(dA_b, 1, -1)  # (P, d, n, n_b)
        dD = np.einsum("pnjib,njk,pnkl->pbil", dJr, W, Jr, optimize=True)
        dD = dD + np.swapaxes(dD, -1, -2)

    projector = None
    A_use, dA_use = A_full, dA_full
    if s.kinematic:
        A_use, dA_use, projector = project_feasible(Jg, Jr, A_full, dJg, dJr, dA_full, s.constraint_rows)

    # Cost metric M = D - B^T A (power or reduced mass matrix).
    if s.identity_metric:
        metric = np.broadcast_to(np.eye(n), (P, n, n)).copy()
        dmetric = np.zeros((P, n, n, n)) if derivatives else None
    else:
        metric = D - np.einsum("pji,pjk->pik", B, A_full)
        metric = 0.5 * (metric + np.swapaxes(metric, -1, -2))
        dmetric = None
        if derivatives:
            dM = dD - np.einsum("pbji,pjk->pbik", dB, A_full) - np.einsum("pji,pjkb->pbik", B, dA_full)
            dM = 0.5 * (dM + np.swapaxes(dM, -1, -2))
            dmetric = np.moveaxis(dM, 1, -1)

    rows = s.reported
    return ConnectionData(
        A=A_use[:, rows], dA=None if dA_use is None else dA_use[:, rows],
        metric=metric, dmetric=dmetric, A_full=A_full, feasible_projector=projector,
        metric_scale=np.trace(D, axis1=-2, axis2=-1))


def chain_connection_data(chain, s: ConnectionStructure, shapes) -> ConnectionData:
    """A and the cost metric (no derivatives) at shapes (P, n) by a planar_chain.PlanarChain's recursions."""
    kin = chain.kinematics(shapes)
    check_conditioning(kin.H, shapes, s.name)
    A, B, Bq = chain.connection(kin)
    metric, scale = chain.metric(kin, B, A, Bq)
    if s.cost_metric == "euclidean":
        metric = np.broadcast_to(np.eye(shapes.shape[1]), metric.shape).copy()
    return ConnectionData(A=A, dA=None, metric=metric, dmetric=None, A_full=A, metric_scale=scale)


def project_feasible(Jg, Jr, A, dJg, dJr, dA, constraint_rows):
    """Appendix eq. (proj): A_feasible = A (I - E^+ E); returns it, its derivative (or None) and I - E^+ E."""
    resid = Jr - np.einsum("pnij,pjk->pnik", Jg, A)  # (P, N, d, n)
    E = np.concatenate([np.einsum("ij,pjk->pik", R, resid[:, i]) for i, R in enumerate(constraint_rows)], axis=1)
    n = E.shape[-1]
    U, sv, Vt = np.linalg.svd(E, full_matrices=False)
    tol = RANK_TOLERANCE * np.maximum(1.0, sv[:, :1])
    keep = sv > tol
    Epinv = np.einsum("pki,pk,pjk->pij", Vt, np.where(keep, 1.0 / np.where(keep, sv, 1.0), 0.0), U, optimize=True)
    Prow = Epinv @ E
    Pi = np.eye(n)[None] - Prow
    A_f = A @ Pi
    dA_f = None
    if dA is not None:
        # d resid_b = dJr_b - dJg_b A - Jg dA_b
        dres = (dJr - np.einsum("pnbij,pjk->pnikb", dJg, A) - np.einsum("pnij,pjkb->pnikb", Jg, dA))
        dE = np.concatenate([np.einsum("ij,pjkb->pikb", R, dres[:, i]) for i, R in enumerate(constraint_rows)], axis=1)
        # Orthogonal projector onto the row space: dP = E^+ dE Pi + (E^+ dE Pi)^T
        T = np.einsum("pij,pjkb,pkl->pilb", Epinv, dE, Pi, optimize=True)
        dProw = T + np.swapaxes(T, 1, 2)
        dA_f = np.einsum("pijb,pjk->pikb", dA, Pi) - np.einsum("pij,pjkb->pikb", A, dProw)
    return A_f, dA_f, Pi


def pfaffian_conditioning(s: ConnectionStructure, jac):
    """1 / cond(J_g^T W J_g) (P,) and its gradient in r (P, n), from the frame Jacobians (FrameJacobians).

    The gradient follows from dH/dr by first-order eigenvalue perturbation (dlambda = v^T dH v).
    """
    Jq_ext, Jg6, Jr6 = jac
    idx = s.solved
    Jg = Jg6[..., idx[:, None], idx[None, :]]
    H = frame_sum(Jg, s.W[None] @ Jg)
    Jr6_frame = (Jq_ext * s.moves_frame[None, :, None, :]) @ s.S_ext
    dJg = (-bracket6_columns(Jr6_frame, Jg6))[..., idx[:, None], idx[None, :]]
    dH = np.einsum("pnbji,njk,pnkl->pbil", dJg, s.W, Jg, optimize=True)
    dH = dH + np.swapaxes(dH, -1, -2)  # (P, n_b, d, d)
    lam, V = np.linalg.eigh(H)
    lo, hi = lam[:, 0], lam[:, -1]
    v_lo, v_hi = V[:, :, 0], V[:, :, -1]
    d_lo = np.einsum("pi,pbij,pj->pb", v_lo, dH, v_lo)
    d_hi = np.einsum("pi,pbij,pj->pb", v_hi, dH, v_hi)
    ratio = lo / hi
    return ratio, d_lo / hi[:, None] - (lo / hi**2)[:, None] * d_hi


def needs_full_derivative(s: ConnectionStructure) -> bool:
    """Kinematic systems (the projection) and the inertia cost (the whole dM/dr) contract the full dA, dM."""
    return s.kinematic or s.cost_metric == "inertia"


def along_of_frames(s: ConnectionStructure, jac, shapes, r_dot):
    """A, the cost metric and their derivatives along r_dot (P, n) from the frame Jacobians (ConnectionAlong)."""
    Jq_ext, Jg6, Jr6 = jac
    along = connection_along(Jq_ext, Jg6, Jr6, s.W, s.masks, s.moves_frame, s.S_ext, s.solved, r_dot,
                             with_metric=s.cost_metric != "euclidean")
    check_conditioning(along.H, shapes, s.name)
    rows = s.reported
    return dc.replace(along, A=along.A[:, rows], dA_along=along.dA_along[:, rows], H=None)


def along_of_chain(chain, s: ConnectionStructure, shapes, r_dot):
    """The same by a planar_chain.PlanarChain's recursions."""
    kin = chain.kinematics(shapes)
    check_conditioning(kin.H, shapes, s.name)
    along = chain.along(kin, r_dot, with_metric=s.cost_metric != "euclidean")
    return dc.replace(along, H=None)


def pullback_of_frames(s: ConnectionStructure, jac, shapes):
    """A (P, d, n) and the function L (..., P, d, n) -> sum_ij L_ij dA_ij/dr (..., P, n), from the frame Jacobians.

    One ``connection_along`` per row of A (with that row of L as the
    velocity) on the Jacobians given, never the (d, n, n) tensor.
    """
    setup = along_setup(*jac, s.W, s.masks, s.moves_frame, s.S_ext, s.solved)
    check_conditioning(setup.H, shapes, s.name)
    rows = s.reported

    def pullback(L):
        if L.ndim > 3:  # a batch of cotangents
            return np.stack([pullback(x) for x in L])
        out = np.zeros_like(shapes)
        for i, row in enumerate(rows):
            if np.any(L[:, i]):
                out += along_velocity(setup, L[:, i], with_metric=False).dA_along[:, row]
        return out

    return setup.A[:, rows], pullback


def pullback_of_chain(chain, s: ConnectionStructure, shapes):
    """The same by a planar_chain.PlanarChain's recursions."""
    kin = chain.kinematics(shapes)
    check_conditioning(kin.H, shapes, s.name)
    return chain.connection(kin)[0], lambda L: chain.pullback(kin, L)


def pullback_of_full(data: ConnectionData):
    """The same contracted from a full evaluation with derivatives (kinematic systems)."""
    return data.A, lambda L: np.einsum("...pij,pijb->...pb", L, data.dA)


def check_cost_metric(s: ConnectionStructure, shapes, data: ConnectionData, source: str) -> None:
    """Raise ConfigError (``source``: the system file) unless the cost metric is positive definite at shapes (P, n)."""
    if s.identity_metric:
        return
    lowest = np.linalg.eigvalsh(data.metric)[:, 0]
    ratio = lowest / np.maximum(data.metric_scale, np.finfo(float).tiny)
    bad = ~(ratio > METRIC_DEFINITE)
    if bad.any():
        p = int(np.argmax(bad))
        raise ConfigError(
            f"{source}: key 'cost_metric': the {s.cost_metric} metric is not positive definite at shape point "
            f"{np.round(np.asarray(shapes, float)[p], 6).tolist()}: smallest eigenvalue {lowest[p]:.3g} "
            f"({ratio[p]:.2g} of trace {data.metric_scale[p]:.3g}); the constraint frames must hold the "
            "body in every direction (give more than one frame, with drag_ratio > 0 and bodies with mass)")
