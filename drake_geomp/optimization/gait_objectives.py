"""The gait optimisation's objective: efficiency in one direction, with exact gradients.

``efficiency = displacement_k / S`` (drag and kinematic systems: S the
path length in the power metric, unit power) or ``displacement_k / E1^(1/4)``
(inertial systems: E1 the actuator-force effort of the gait run in unit
time). The displacement is measured in a fixed set of optimal coordinates
(a ``CoordinateChange``) and is either

- ``ExactEfficiency``: the exact net displacement from the 6th-order Magnus
  integrator (``displacement.magnus6_with_jacobian``), or
- ``CbviEfficiency``: the paper's estimate, BVI + cone brackets of A_new.

Both gradients are exact for their discretisation with the coordinates held
fixed; they need dA/dr from the plant and the RBF Hessians of beta (for
dA_new) and dM/dr (for the cost). Only the effort's second metric
derivatives, contracted with two vectors, come from forward differences of
the exact dM/dr (two evaluations per sample, whatever n is).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from ..geometry.coordinate_change import CoordinateChange
from ..geometry.displacement import G3_NODES, G3_WEIGHTS, magnus6_with_jacobian
from ..geometry.gait import fourier_basis, uniform_phases
from ..geometry.gait_parametrization import FourierParametrization
from ..geometry.lie_groups import SE2, SO3, continuous_coords, nearest_branch


@dc.dataclass
class Evaluation:
    """One objective evaluation at coefficients c (the gradients are d/dc)."""

    efficiency: float
    gradient: np.ndarray  # (C,)
    displacement: float  # in the objective's direction
    cost: float  # S, or E1^(1/4)
    vector: np.ndarray  # (3,) the whole displacement (x, y, theta or rotation vector)
    vector_gradient: np.ndarray  # (3, C)
    effort: float = float("nan")  # E1, inertial systems only
    cost_gradient: np.ndarray | None = None  # (C,) dS/dc (or d E1^(1/4)/dc)


def _matvec(M, x):
    """M x for stacks (T, a, b) and (T, b): (T, a)."""
    return np.einsum("tab,tb->ta", M, x)


def _along(dA, v):
    """sum_j dA[t, :, j, i] v[t, j]: the derivative of A(r) v in r for a fixed v, (T, d, n)."""
    return np.einsum("tdji,tj->tdi", dA, v)


def _quadratic_along(dM, x, y):
    """sum_ij x_i dM[t, i, j, m] y_j: (T, n_m), contracted one vector at a time."""
    return np.einsum("ti,tim->tm", x, np.einsum("tijm,tj->tim", dM, y))


def _through_basis(X, B):
    """X (T, ..., n) times a gait basis: (T, ..., C).

    B is either a dense basis (T, n, C) or the Fourier rows F (T, 2K + 1) of
    ``B(t) = I_n kron F(t)`` (``gait_parametrization``), whose product is an
    outer product, O(T n K) work instead of O(T n C).
    """
    if B.ndim == 3:
        return X @ B if X.ndim == 3 else np.einsum("tm,tmc->tc", X, B)
    F = B.reshape((B.shape[0],) + (1,) * (X.ndim - 1) + (B.shape[1],))
    return (X[..., None] * F).reshape(X.shape[:-1] + (-1,))


def _efficiency(vector, g_vector, k, cost, g_cost, extra) -> Evaluation:
    disp, g_disp = vector[k], g_vector[k]
    eff = disp / cost
    g_eff = g_disp / cost - disp * g_cost / cost**2
    return Evaluation(float(eff), g_eff, float(disp), float(cost), vector, g_vector, extra.get("effort", float("nan")),
                      g_cost)


class CbviEfficiency:
    """cBVI-in-optimal-coordinates efficiency and its exact gradient, coordinates fixed."""

    def __init__(self, system, param: FourierParametrization, coords: CoordinateChange, k: int, options):
        self.system, self.param, self.coords, self.k = system, param, coords, k
        self.inertial = system.config.cost_metric == "inertia"
        M = options.quadrature.line_samples
        self.t = uniform_phases(M)
        self.w = 2 * np.pi / M
        self.B0, self.B1, self.B2 = (param.basis(self.t, d) for d in (0, 1, 2))
        s, ws = np.polynomial.legendre.leggauss(options.quadrature.cone_radial)
        self.s, self.ws = (s + 1) / 2, ws / 2
        Mc = options.quadrature.cone_phases
        self.tc = uniform_phases(Mc)
        self.wc = 2 * np.pi / Mc
        self.C0, self.C1 = param.basis(self.tc, 0), param.basis(self.tc, 1)
        self.E0 = param.centroid_map()

    def _new_connection(self, r):
        data = self.system.evaluate(r, derivatives=True, check_limits=False)
        A_new, dA_new = self.coords.transform_connection_and_derivative(r, data.A, data.dA)
        return A_new, dA_new, data

    def value(self, c) -> Evaluation:
        """The estimate alone (gradients None): the connection without its derivatives at the cone points.

        What checks of a result need; the cone's 288 points with whole dA/dr
        tensors cost gigabytes on long chains.
        """
        r, v = self.B0 @ c, self.B1 @ c
        A = self.coords.transform_connection(r, self.system.evaluate(r, derivatives=False, check_limits=False).A)
        bvi = -self.w * np.einsum("tdn,tn->d", A, v)
        rc, vc, cen = self.C0 @ c, self.C1 @ c, self.E0 @ c
        u = rc - cen
        S, T = len(self.s), len(self.tc)
        p = (cen[None, None] + self.s[:, None, None] * u[None]).reshape(S * T, -1)
        Ap = self.coords.transform_connection(p, self.system.evaluate(p, derivatives=False, check_limits=False).A)
        Ap = Ap.reshape(S, T, 3, -1)
        br = self.system.group.bracket(np.einsum("stdn,tn->std", Ap, u), np.einsum("stdn,tn->std", Ap, vc))
        weight = np.broadcast_to((self.ws * self.s)[:, None] * self.wc, (S, T))
        cbvi = bvi + np.einsum("st,std->d", weight, br)
        data = self.system.evaluate(r, derivatives=self.inertial, check_limits=False)
        if self.inertial:  # the effort's Coriolis term needs dM/dr, at the line samples only
            cost, _, extra = cost_and_gradient(self.system, r, v, self.B2 @ c, data, self.w, self.B0, self.B1,
                                               self.B2, True)
        else:
            q = np.einsum("ti,tij,tj->t", v, data.metric, v)
            cost, extra = float(np.sum(self.w * np.sqrt(np.maximum(q, 1e-300)))), {}
        disp = cbvi[self.k]
        return Evaluation(float(disp / cost), None, float(disp), float(cost), cbvi, None, extra.get("effort", float("nan")))

    def __call__(self, c) -> Evaluation:
        sysg = self.system.group
        k = self.k
        # ---- BVI along the gait: sum_t w (-A_new(r_t) v_t)
        r, v = self.B0 @ c, self.B1 @ c
        A, dA, data = self._new_connection(r)
        bvi = -self.w * np.einsum("tdn,tn->d", A, v)
        # d/dc: -w sum_t (dA[.., j, i] B_i v_j + A_j B1_j)
        g_bvi = -self.w * (np.einsum("tdi,tic->dc", _along(dA, v), self.B0) + np.einsum("tdj,tjc->dc", A, self.B1))
        # ---- cone brackets: sum_{s,t} ws wc s [A(p) u, A(p) v]
        rc, vc = self.C0 @ c, self.C1 @ c
        cen = self.E0 @ c
        u = rc - cen
        S, T = len(self.s), len(self.tc)
        p = (cen[None, None] + self.s[:, None, None] * u[None]).reshape(S * T, -1)
        Ap, dAp, _ = self._new_connection(p)
        Ap = Ap.reshape(S, T, 3, -1)
        dAp = dAp.reshape(S, T, 3, Ap.shape[-1], -1)
        Au = np.einsum("stdn,tn->std", Ap, u)
        Av = np.einsum("stdn,tn->std", Ap, vc)
        weight = (self.ws * self.s)[:, None] * self.wc  # (S, 1)
        br = sysg.bracket(Au, Av)
        bracket = np.einsum("st,std->d", np.broadcast_to(weight, (S, T)), br)
        du = self.C0 - self.E0[None]  # (T, n, nc)
        dp = self.E0[None, None] + self.s[:, None, None, None] * du[None]  # (S, T, n, nc)
        dA_dp = np.einsum("stdji,stic->stdjc", dAp, dp)  # (S, T, d, n_j, nc)
        dAu = np.einsum("stdjc,tj->stdc", dA_dp, u) + np.einsum("stdj,tjc->stdc", Ap, du)
        dAv = np.einsum("stdjc,tj->stdc", dA_dp, vc) + np.einsum("stdj,tjc->stdc", Ap, np.broadcast_to(self.C1, du.shape))
        adAu = sysg.ad(Au)  # (S, T, d, d)
        adAv = sysg.ad(Av)
        dbr = np.einsum("stab,stbc->stac", adAu, dAv) - np.einsum("stab,stbc->stac", adAv, dAu)
        g_bracket = np.einsum("st,stdc->dc", np.broadcast_to(weight, (S, T)), dbr)
        cbvi = bvi + bracket
        g_cbvi = g_bvi + g_bracket
        cost, g_cost, extra = cost_and_gradient(self.system, r, v, self.B2 @ c, data, self.w, self.B0, self.B1, self.B2,
                                                self.inertial)
        return _efficiency(cbvi, g_cbvi, k, cost, g_cost, extra)


# Forward-difference step for the effort's second metric derivatives.
METRIC_FD_STEP = 1e-6


def path_length_and_gradient(Mv, dmetric_along, v, w, B0, B1):
    """S = sum_t w_t sqrt(v^T M v) and its gradient in c.

    Mv (T, n) the metric times v; dmetric_along (T, n) the derivative of
    v^T M(r) v in r with v fixed; B0, B1 the bases of r and v (dense or
    Fourier rows, see ``_through_basis``).
    """
    root = np.sqrt(np.maximum(np.einsum("ti,ti->t", v, Mv), 1e-300))
    dq = _through_basis(dmetric_along, B0) + 2 * _through_basis(Mv, B1)
    return float(np.sum(w * root)), np.einsum("t,tc->c", np.broadcast_to(w, root.shape) * 0.5 / root, dq)


def cost_and_gradient(system, r, v, a, data, w, B0, B1, B2, inertial):
    """S (or E1^(1/4)) by quadrature with weights w at points r, and its gradient in c.

    r, v, a: (T, n) shape, velocity, acceleration; B0, B1, B2: (T, n, C) their
    bases; data: the system's evaluation at r with derivatives.
    """
    Mr, dM = data.metric, data.dmetric  # (T, n, n), (T, n, n, n)
    w = np.broadcast_to(w, (len(r),))
    if not inertial:
        return (*path_length_and_gradient(_matvec(Mr, v), _quadratic_along(dM, v, v), v, w, B0, B1), {})
    Gam = dM - 0.5 * np.swapaxes(np.swapaxes(dM, 1, 3), 2, 3)  # Gam[t,i,j,l] = dM_ij/dr_l - 1/2 dM_jl/dr_i
    Gam_v = np.einsum("tijl,tl->tij", Gam, v)
    Gam_v_left = np.einsum("tijl,tj->til", Gam, v)
    tau = _matvec(Mr, a) + _matvec(Gam_v, v)
    # Unit time: tau scales by (2 pi)^2 and dt by 1/(2 pi): E1 = (2 pi)^3 sum w |tau|^2.
    E = float((2 * np.pi) ** 3 * np.sum(w[:, None] * tau * tau))
    # The second metric derivatives enter the gradient only contracted with
    # tau and v: d/dr_m [tau^T (d_v M) v - 1/2 v^T (d_tau M) v]. Each is dM
    # differentiated along one direction, by forward differences of the
    # exact dM: two more evaluations per sample whatever n is (relative
    # error ~1e-6 in that term, below the solver's tolerance).
    def along(direction):
        norm = np.linalg.norm(direction, axis=1, keepdims=True)
        unit = direction / np.maximum(norm, 1e-300)
        h = METRIC_FD_STEP
        plus = system.evaluate(r + h * unit, derivatives=True, check_limits=False).dmetric
        return (plus - dM) / h * norm[:, :, None, None]  # (T, n, n, n_m)

    second = _quadratic_along(along(v), tau, v) - 0.5 * _quadratic_along(along(tau), v, v)
    dtau = (np.einsum("tijm,tj->tim", dM, a) @ B0 + Mr @ B2 + (Gam_v + Gam_v_left) @ B1)
    g_E = (2 * np.pi) ** 3 * 2 * (np.einsum("ti,tic->c", w[:, None] * tau, dtau) + np.einsum("tm,tmc->c", w[:, None] * second, B0))
    cost = E**0.25
    return cost, 0.25 * E ** (-0.75) * g_E, {"effort": E}


class ExactEfficiency:
    """Efficiency with the exact displacement (6th-order Magnus) in the optimal frame.

    Gradient exact for the discretisation, coordinates held fixed: the
    Magnus steps are differentiated through dA/dr, the step product through
    the adjoint sensitivity ``G^-1 dG = sum_k Ad(S_k^-1) dexp(Omega_k) dOmega_k``
    (S_k the product of the later steps), and the frame change
    ``beta(r0)^-1 G beta(r0)`` through beta's gradient at r0.
    """

    def __init__(self, system, param: FourierParametrization, coords: CoordinateChange, k: int, options):
        self.system, self.param, self.coords, self.k = system, param, coords, k
        self.inertial = system.config.cost_metric == "inertia"
        steps = options.quadrature.line_samples
        self.steps = steps
        self.h = 2 * np.pi / steps
        t = ((np.arange(steps)[:, None] + G3_NODES[None]) * self.h).reshape(-1)
        self.w = np.tile(self.h * G3_WEIGHTS, steps)
        self.B0, self.B1, self.B2 = (param.basis(t, d) for d in (0, 1, 2))
        # The same bases as Fourier rows (T, 2K + 1): B(t) = I_n kron F(t).
        self.F0, self.F1 = (fourier_basis(t, param.K, d) for d in (0, 1))
        self.Bstart = param.basis(np.zeros(1), 0)[0]
        # None, or (c_ref, J) with J (3, C): how the start frame of the gait's
        # own optimal coordinates turns as the coefficients move from c_ref.
        self.start_frame_drift = None

    def __call__(self, c) -> Evaluation:
        G_ = self.system.group
        coef = c.reshape(self.param.n, -1)
        r, v = self.F0 @ coef.T, self.F1 @ coef.T
        if self.inertial:  # the effort needs the whole dM/dr
            data = self.system.evaluate(r, derivatives=True, check_limits=False)
            A, dA_v = data.A, _along(data.dA, v)
        else:
            data = self.system.evaluate_along(r, v, check_limits=False)
            A, dA_v = data.A, data.dA_along
        xi = -np.einsum("tdn,tn->td", A, v)
        dxi = -(_through_basis(dA_v, self.F0) + _through_basis(A, self.F1))
        d = xi.shape[1]
        h_xi = self.h * xi.reshape(self.steps, 3, d)
        h_dxi = self.h * dxi.reshape(self.steps, 3, d, -1)
        omega, domega = magnus6_with_jacobian(G_, h_xi, h_dxi)
        E = G_.exp(omega)
        # Suffix products S_k = E_{k+1} ... E_last, and G = E_1 ... E_last.
        suffix = np.empty_like(E)
        acc = np.eye(3)
        for j in range(self.steps - 1, -1, -1):
            suffix[j] = acc
            acc = E[j] @ acc
        G = acc
        zeta = np.einsum("kab,kbc,kcm->am", G_.Ad(G_.inverse(suffix)), G_.dexp(omega), domega)
        # Frame change: G_new = b0^-1 G b0, b0 = beta(r(0)).
        r0 = self.Bstart @ c
        b0 = self.coords.beta(r0[None])[0]
        eta0 = self.coords.gradient(r0[None])[0] @ self.Bstart  # (d, C): b0^-1 db0
        if self.start_frame_drift is not None:
            # The gait's own coordinates at r0, to first order in the change of
            # gait: b0 exp(J (c - c_ref)) (``geometry.coordinate_sensitivity``).
            c_ref, J = self.start_frame_drift
            delta = J @ (c - c_ref)
            E_drift = G_.exp(delta)
            b0 = b0 @ E_drift
            eta0 = G_.Ad(G_.inverse(E_drift)) @ eta0 + G_.dexp(delta) @ J
        b0inv = G_.inverse(b0)
        G_new = b0inv @ G @ b0
        zeta_new = G_.Ad(b0inv) @ zeta + eta0 - G_.Ad(G_.inverse(G_new)) @ eta0
        # The net turn without wrap. SE(2): the sum of the steps' turns (the
        # rotation part is abelian; conjugation keeps it). SO(3): the step
        # products followed continuously from the identity, seen from the
        # start frame.
        if self.system.planar:
            near = np.array([0.0, 0.0, omega[:, 2].sum()])
        else:
            prefix = np.empty_like(E)
            acc = np.eye(3)
            for j in range(self.steps):
                acc = acc @ E[j]
                prefix[j] = acc
            near = G_.Ad(b0inv) @ continuous_coords(G_, prefix)[-1]
        if self.system.planar:
            x = nearest_branch(SE2, SE2.to_coords(G_new), near)
            R = G_new[:2, :2]
            dx = np.vstack([R @ zeta_new[:2], zeta_new[2:3]])
        else:
            x = nearest_branch(SO3, SO3.log(G_new), near)
            dx = np.linalg.solve(SO3.dexp(x), zeta_new)
        if self.inertial:
            cost, g_cost, extra = cost_and_gradient(self.system, r, v, self.B2 @ c, data, self.w, self.B0, self.B1,
                                                    self.B2, True)
        else:
            cost, g_cost = path_length_and_gradient(data.metric_v, data.dmetric_along, v, self.w, self.F0, self.F1)
            extra = {}
        return _efficiency(x, dx, self.k, cost, g_cost, extra)


OBJECTIVES = {"exact": ExactEfficiency, "cbvi": CbviEfficiency}
