"""Geometric gait optimization with MathematicalProgram (SNOPT or IPOPT).

Variables: the gait's Fourier coefficients (for legged systems with leg
symmetry, only the left leg's; the right leg is the left delayed by pi).
Objective: the efficiency in a chosen direction, with the displacement
estimated by the cBVI in the optimal coordinates of the gait,

    efficiency = cBVI_new[k] / S         (drag and kinematic systems, unit power)
    efficiency = cBVI_new[k] / E1^(1/4)  (inertial systems, unit average effort).

cBVI_new = BVI + cone brackets of A_new (see displacement.py), A_new the
connection in the gait's optimal coordinates. The gradient is analytic and
exact for this discretisation with the coordinates held fixed: it uses dA/dr
from the plant, the RBF Hessians of beta (for dA_new), and dM/dr; only the
effort's second metric derivatives come from central differences of the
exact dM/dr in shape space (n extra evaluations per sample). The
coordinates are re-solved for the new gait between rounds of the solver
until the efficiency settles (each round a consistent smooth problem).

Joint limits are linear constraints on the gait sampled at ``limit_samples``
phases. The solver is chosen explicitly and its status checked. Progress is
printed; Ctrl-C stops the run and returns the best gait so far.
"""


import dataclasses as dc
import time
from typing import Callable, List, Optional

import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue
from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions

from .coordinate_optimization import CoordinateChange, optimize_coordinates
from .displacement import check_usable_gait
from .errors import GaitError, UserError
from .gait import Gait
from .gait_library import leg_pairs
from .system_config import direction_index

SOLVERS = {"snopt": SnoptSolver, "ipopt": IpoptSolver}
OBJECTIVES = ("exact", "cbvi")
# A polishing round (re-solved coordinates) may change the efficiency by
# this much either way and still be accepted as converged.
ROUND_LOSS_TOLERANCE = 1e-3
# Fraction of each joint range kept free at the sampled limit constraints.
LIMIT_MARGIN = 0.005


@dc.dataclass
class GaitOptimizationOptions:
    # snopt or ipopt.
    solver: str = "snopt"
    # Iteration cap of each solver round (SNOPT major / IPOPT iterations).
    max_iterations: int = 300
    # Displacement in the objective: "exact" (6th-order Magnus, measured in
    # the gait's optimal coordinates) or "cbvi" (the paper's geometric
    # estimate in those coordinates). Both with exact analytic gradients.
    objective: str = "exact"
    # When the optimal coordinates are re-solved: "round" (once per round,
    # held fixed within it: each round a consistent smooth problem whose
    # solver status is meaningful), "evaluation" (at every evaluation, the
    # paper's scheme; the gradient holds them fixed, so SNOPT ends with info
    # 41, accepted), or "hybrid" (the first round fixed, later ones per
    # evaluation).
    coordinates_update: str = "round"
    # Later rounds (polishing, coordinates fixed) may move each decision
    # variable by at most this fraction of the largest one: the fixed
    # coordinates are accurate near their own gait only, and a solver given
    # room exploits their error far from it. A round that does not improve
    # the efficiency (measured in its own coordinates) is discarded.
    trust_region: float = 0.0
    # Rounds of (solve coordinates, optimise gait); stop early when the
    # efficiency changes by less than round_tolerance (relative). With
    # "evaluation" one round is the paper's scheme; further rounds polish.
    rounds: int = 2
    round_tolerance: float = 1e-3
    # Solver optimality tolerance.
    tolerance: float = 1e-5
    # Steps per period along the gait: the exact objective takes 3 Gauss
    # points a step (6th-order Magnus: ~1e-9 relative at 24 steps on the
    # shipped systems, far below the solver tolerance), the cBVI objective
    # this many uniform phases.
    line_samples: int = 24
    # Cone quadrature for the bracket term: phases x radial Gauss points.
    cone_phases: int = 48
    cone_radial: int = 6
    # Phases at which the joint limits are imposed.
    limit_samples: int = 128
    # Keep the right leg the left delayed by pi (legged systems); None = auto.
    leg_symmetry: Optional[bool] = None
    # Constrain the cBVI in the other directions to zero: no net turning or
    # sideways drift, so the efficiency measures straight-line progress.
    zero_other_directions: bool = True
    # Half-width of that band, relative to the forward displacement: an
    # equality would be degenerate where symmetry already nearly cancels
    # these directions (Cassie's legs half a period apart).
    other_directions_band: float = 1e-2
    # Stop after this wall time [s] (0: no limit); the best gait is kept.
    time_limit: float = 0.0
    # Seconds between progress lines (0: silent).
    progress_every: float = 2.0


@dc.dataclass
class GaitOptimizationResult:
    gait: Gait
    efficiency_cbvi: float
    efficiency_exact: float
    solver: str
    status: str
    success: bool
    iterations: int
    rounds: int
    wall_time_s: float
    interrupted: bool
    history: List[dict]
    coordinates: Optional[CoordinateChange] = None


class _Parametrization:
    """Full Fourier coefficients c = P z from the decision variables z."""

    def __init__(self, n: int, K: int, legs=None):
        self.n, self.K = n, K
        size = n * (2 * K + 1)
        if not legs:
            self.P = np.eye(size)
            return
        left, right = legs
        keep = [i for i in range(n) if i not in right]
        sign = (-1.0) ** np.arange(1, K + 1)
        P = np.zeros((size, len(keep) * (2 * K + 1)))
        for col, i in enumerate(keep):
            for part in range(2 * K + 1):
                P[self.index(i, part), col * (2 * K + 1) + part] = 1.0
            if i in left:
                j = right[left.index(i)]
                P[self.index(j, 0), col * (2 * K + 1)] = 1.0
                for k in range(K):
                    P[self.index(j, 1 + k), col * (2 * K + 1) + 1 + k] = sign[k]
                    P[self.index(j, 1 + K + k), col * (2 * K + 1) + 1 + K + k] = sign[k]
        self.P = P

    def index(self, i, part):
        """Position of variable i's coefficient: part 0 = a0, 1..K = a_k, K+1..2K = b_k."""
        return i * (2 * self.K + 1) + part

    def to_coefficients(self, gait: Gait) -> np.ndarray:
        return np.concatenate([np.concatenate([[gait.a0[i]], gait.a[i], gait.b[i]]) for i in range(self.n)])

    def to_gait(self, system_name, c) -> Gait:
        c = c.reshape(self.n, 2 * self.K + 1)
        return Gait(system_name, c[:, 0], c[:, 1:self.K + 1], c[:, self.K + 1:])

    def basis(self, t, derivative=0):
        """B(t) with r(t) = B(t) c: (T, n, n(2K+1))."""
        t = np.asarray(t, float)
        k = np.arange(1, self.K + 1)
        kt = np.outer(t, k)
        km = k.astype(float) ** derivative
        cos_d = [np.cos, lambda x: -np.sin(x), lambda x: -np.cos(x), np.sin][derivative % 4]
        sin_d = [np.sin, np.cos, lambda x: -np.sin(x), lambda x: -np.cos(x)][derivative % 4]
        row = np.concatenate([np.full((len(t), 1), 1.0 if derivative == 0 else 0.0), cos_d(kt) * km, sin_d(kt) * km], axis=1)
        B = np.zeros((len(t), self.n, self.n * (2 * self.K + 1)))
        for i in range(self.n):
            B[:, i, i * (2 * self.K + 1):(i + 1) * (2 * self.K + 1)] = row
        return B


class EfficiencyObjective:
    """cBVI-in-optimal-coordinates efficiency and its exact gradient, coordinates fixed."""

    def __init__(self, system, param: _Parametrization, coords: CoordinateChange, k: int, options: GaitOptimizationOptions):
        self.system, self.param, self.coords, self.k = system, param, coords, k
        self.inertial = system.config.cost_metric == "inertia"
        M = options.line_samples
        self.t = 2 * np.pi * np.arange(M) / M
        self.w = 2 * np.pi / M
        self.B0, self.B1, self.B2 = (param.basis(self.t, d) for d in (0, 1, 2))
        s, ws = np.polynomial.legendre.leggauss(options.cone_radial)
        self.s, self.ws = (s + 1) / 2, ws / 2
        Mc = options.cone_phases
        self.tc = 2 * np.pi * np.arange(Mc) / Mc
        self.wc = 2 * np.pi / Mc
        self.C0, self.C1 = param.basis(self.tc, 0), param.basis(self.tc, 1)
        # a0 of every variable: E0 c = centroid.
        self.E0 = np.zeros((param.n, param.n * (2 * param.K + 1)))
        for i in range(param.n):
            self.E0[i, param.index(i, 0)] = 1.0
        self.fd_step = 1e-5

    def _new_connection(self, r):
        data = self.system.evaluate(r, derivatives=True, check_limits=False)
        A_new, dA_new = self.coords.transform_connection_and_derivative(r, data.A, data.dA)
        return A_new, dA_new, data

    def value_and_gradient(self, c):
        sysg = self.system.group
        k = self.k
        # ---- BVI along the gait: sum_t w (-A_new(r_t) v_t)
        r, v = self.B0 @ c, self.B1 @ c
        A, dA, data = self._new_connection(r)
        bvi = -self.w * np.einsum("tdn,tn->d", A, v)
        # d/dc: -w sum_t (dA[.., j, i] B_i v_j + A_j B1_j)
        g_bvi = -self.w * (np.einsum("tdji,tic,tj->dc", dA, self.B0, v) + np.einsum("tdj,tjc->dc", A, self.B1))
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
        disp, g_disp = cbvi[k], g_cbvi[k]
        cost, g_cost, extra = cost_and_gradient(self.system, r, v, self.B2 @ c, data, self.w, self.B0, self.B1, self.B2,
                                                self.inertial)
        eff = disp / cost
        g_eff = g_disp / cost - disp * g_cost / cost**2
        return eff, g_eff, {"displacement": disp, "cost": cost, "vector": cbvi, "g_vector": g_cbvi, **extra}


# Forward-difference step for the effort's second metric derivatives.
METRIC_FD_STEP = 1e-6


def cost_and_gradient(system, r, v, a, data, w, B0, B1, B2, inertial):
    """S (or E1^(1/4)) by quadrature with weights w at points r, and its gradient in c.

    r, v, a: (T, n) shape, velocity, acceleration; B0, B1, B2: (T, n, C) their
    bases; data: the system's evaluation at r with derivatives.
    """
    Mr, dM = data.metric, data.dmetric  # (T, n, n), (T, n, n, n)
    w = np.broadcast_to(w, (len(r),))
    if not inertial:
        q = np.einsum("ti,tij,tj->t", v, Mr, v)
        root = np.sqrt(np.maximum(q, 1e-300))
        cost = float(np.sum(w * root))
        dq = np.einsum("ti,tijm,tj,tmc->tc", v, dM, v, B0) + 2 * np.einsum("tij,tj,tic->tc", Mr, v, B1)
        return cost, np.einsum("t,tc->c", w * 0.5 / root, dq), {}
    Gam = dM - 0.5 * np.swapaxes(np.swapaxes(dM, 1, 3), 2, 3)  # Gam[t,i,j,l] = dM_ij/dr_l - 1/2 dM_jl/dr_i
    tau = np.einsum("tij,tj->ti", Mr, a) + np.einsum("tijl,tj,tl->ti", Gam, v, v)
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

    second = (np.einsum("ti,tj,tijm->tm", tau, v, along(v)) - 0.5 * np.einsum("tj,tl,tjlm->tm", v, v, along(tau)))
    dtau = (np.einsum("tijm,tj,tmc->tic", dM, a, B0) + np.einsum("tij,tjc->tic", Mr, B2)
            + np.einsum("tijl,tjc,tl->tic", Gam, B1, v) + np.einsum("tijl,tj,tlc->tic", Gam, v, B1))
    g_E = (2 * np.pi) ** 3 * 2 * (np.einsum("t,ti,tic->c", w, tau, dtau) + np.einsum("t,tm,tmc->c", w, second, B0))
    cost = E**0.25
    return cost, 0.25 * E ** (-0.75) * g_E, {"effort": E}


class ExactEfficiencyObjective:
    """Efficiency with the exact displacement (6th-order Magnus) in the optimal frame.

    Gradient exact for the discretisation, coordinates held fixed: the
    Magnus steps are differentiated through dA/dr, the step product through
    the adjoint sensitivity ``G^-1 dG = sum_k Ad(S_k^-1) dexp(Omega_k) dOmega_k``
    (S_k the product of the later steps), and the frame change
    ``beta(r0)^-1 G beta(r0)`` through beta's gradient at r0.
    """

    def __init__(self, system, param: "_Parametrization", coords: CoordinateChange, k: int, options: "GaitOptimizationOptions"):
        from .displacement import _G3_NODES, _G3_WEIGHTS

        self.system, self.param, self.coords, self.k = system, param, coords, k
        self.inertial = system.config.cost_metric == "inertia"
        steps = options.line_samples
        self.steps = steps
        self.h = 2 * np.pi / steps
        t = ((np.arange(steps)[:, None] + _G3_NODES[None]) * self.h).reshape(-1)
        self.w = np.tile(self.h * _G3_WEIGHTS, steps)
        self.B0, self.B1, self.B2 = (param.basis(t, d) for d in (0, 1, 2))
        self.Bstart = param.basis(np.zeros(1), 0)[0]

    def value_and_gradient(self, c):
        from .displacement import magnus6_with_jacobian

        G_ = self.system.group
        r, v = self.B0 @ c, self.B1 @ c
        data = self.system.evaluate(r, derivatives=True, check_limits=False)
        A, dA = data.A, data.dA
        xi = -np.einsum("tdn,tn->td", A, v)
        dxi = -(np.einsum("tdji,tic,tj->tdc", dA, self.B0, v) + np.einsum("tdj,tjc->tdc", A, self.B1))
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
        b0inv = G_.inverse(b0)
        G_new = b0inv @ G @ b0
        zeta_new = G_.Ad(b0inv) @ zeta + eta0 - G_.Ad(G_.inverse(G_new)) @ eta0
        if self.system.planar:
            from .lie_groups import SE2

            x = SE2.to_coords(G_new)
            R = G_new[:2, :2]
            dx = np.vstack([R @ zeta_new[:2], zeta_new[2:3]])
        else:
            from .lie_groups import SO3

            x = SO3.log(G_new)
            dx = np.linalg.solve(SO3.dexp(x), zeta_new)
        disp, g_disp = x[self.k], dx[self.k]
        cost, g_cost, extra = cost_and_gradient(self.system, r, v, self.B2 @ c, data, self.w, self.B0, self.B1, self.B2,
                                                self.inertial)
        eff = disp / cost
        g_eff = g_disp / cost - disp * g_cost / cost**2
        return eff, g_eff, {"displacement": disp, "cost": cost, "vector": x, "g_vector": dx, **extra}


def _orient_forward(system, gait: Gait, k: int, coords: CoordinateChange, options) -> Gait:
    """Reverse the gait's direction of travel if it moves backwards."""
    param = _Parametrization(gait.n, gait.order)
    obj = EfficiencyObjective(system, param, coords, k, options)
    eff, _, _ = obj.value_and_gradient(param.to_coefficients(gait))
    if eff < 0:
        return Gait(gait.system, gait.a0, gait.a, -gait.b)
    return gait


def optimize_gait(system, initial_gait: Gait, direction: Optional[str] = None,
                  options: Optional[GaitOptimizationOptions] = None,
                  progress: Optional[Callable[[str], None]] = print) -> GaitOptimizationResult:
    """Maximise the efficiency of ``initial_gait`` in ``direction`` (default: the system's)."""
    options = options or GaitOptimizationOptions()
    if options.solver not in SOLVERS:
        raise UserError(f"solver {options.solver!r} is not available; use one of {sorted(SOLVERS)}")
    solver = SOLVERS[options.solver]()
    if not (solver.available() and solver.enabled()):
        raise UserError(f"the {options.solver} solver is not available in this Drake build; use --solver ipopt")
    if options.objective not in OBJECTIVES:
        raise UserError(f"objective {options.objective!r} is unknown; use one of {list(OBJECTIVES)}")
    objective_class = ExactEfficiencyObjective if options.objective == "exact" else EfficiencyObjective
    check_usable_gait(system, initial_gait, "initial gait")
    k = direction_index(system.config, direction or system.direction)
    legs = leg_pairs(system)
    use_legs = bool(legs[0]) if options.leg_symmetry is None else options.leg_symmetry
    if use_legs and not legs[0]:
        raise GaitError(f"{system.name} has no *_left/*_right shape variables for leg symmetry")
    param = _Parametrization(system.n, initial_gait.order, legs if use_legs else None)
    gait = initial_gait
    if use_legs:
        from .gait import leg_symmetric

        gait = leg_symmetric(gait, *legs)
    start = time.perf_counter()
    history: List[dict] = []
    best = {"eff": -np.inf, "c": param.to_coefficients(gait)}
    state = {"evals": 0, "last_print": start, "interrupted": False, "timed_out": False}
    say = progress or (lambda _msg: None)

    coords = optimize_coordinates(system, gait)
    gait = _orient_forward(system, gait, k, coords, options)
    status, success, eff_prev, rounds_done = "not run", False, None, 0
    previous_status = (status, success)
    z0 = np.linalg.lstsq(param.P, param.to_coefficients(gait), rcond=None)[0]
    for round_index in range(options.rounds):
        coords = optimize_coordinates(system, param.to_gait(system.name, param.P @ z0))
        objective = objective_class(system, param, coords, k, options)
        live = options.coordinates_update == "evaluation" or (options.coordinates_update == "hybrid" and round_index > 0)
        cache = {}  # the last evaluation, shared by the cost and the constraint

        def cost(z_ad, objective=objective, round_index=round_index, live=live, cache=cache):
            try:
                return evaluate_cost(z_ad, objective, round_index, live, cache)
            except KeyboardInterrupt:  # Ctrl-C (or the time limit) lands in Python here
                state["interrupted"] = True
                raise

        def evaluate_cost(z_ad, objective, round_index, live, cache):
            autodiff = z_ad.dtype == object
            z = ExtractValue(z_ad).reshape(-1) if autodiff else np.asarray(z_ad, float)
            dz = ExtractGradient(z_ad) if autodiff else np.eye(len(z))
            if options.time_limit and time.perf_counter() - start > options.time_limit:
                state["timed_out"] = True
                raise KeyboardInterrupt
            c = param.P @ z
            if live:
                objective.coords = optimize_coordinates(system, param.to_gait(system.name, c))
            eff, g, info = objective.value_and_gradient(c)
            state["evals"] += 1
            cache.update(z=z.copy(), info=info)
            others = np.delete(info["vector"], k)
            feasible = (not options.zero_other_directions
                        or np.abs(others).max() <= 1.01 * options.other_directions_band * abs(info["vector"][k]))
            if eff > best["eff"] and feasible:
                best.update(eff=eff, c=c.copy())
            now = time.perf_counter()
            if options.progress_every and now - state["last_print"] >= options.progress_every:
                state["last_print"] = now
                say(f"  round {round_index + 1} evaluation {state['evals']:4d}: efficiency ({options.objective}) {eff:.6f}  "
                    f"best {best['eff']:.6f}  elapsed {now - start:6.1f} s")
            history.append({"evaluation": state["evals"], "round": round_index + 1, "efficiency": float(eff),
                            "elapsed_s": now - start})
            return AutoDiffXd(-eff, -(g @ param.P) @ dz) if autodiff else -eff

        def other_directions(z_ad, objective=objective, live=live, cache=cache):
            autodiff = z_ad.dtype == object
            z = ExtractValue(z_ad).reshape(-1) if autodiff else np.asarray(z_ad, float)
            dz = ExtractGradient(z_ad) if autodiff else np.eye(len(z))
            if "z" not in cache or not np.array_equal(cache["z"], z):
                c = param.P @ z
                if live:
                    objective.coords = optimize_coordinates(system, param.to_gait(system.name, c))
                cache.update(z=z.copy(), info=objective.value_and_gradient(c)[2])
            info = cache["info"]
            rows = [i for i in range(3) if i != k]
            fwd, g_fwd = info["vector"][k], info["g_vector"][k]
            scale = fwd if abs(fwd) > 1e-12 else 1e-12
            values = info["vector"][rows] / scale
            grads = (info["g_vector"][rows] / scale - np.outer(values, g_fwd) / scale) @ param.P @ dz
            if not autodiff:
                return values
            return np.array([AutoDiffXd(v, g) for v, g in zip(values, grads)])

        prog = MathematicalProgram()
        z = prog.NewContinuousVariables(param.P.shape[1], "z")
        prog.AddCost(cost, z)
        if options.zero_other_directions:
            band = np.full(2, options.other_directions_band)
            prog.AddConstraint(other_directions, -band, band, z, description="zero_other_directions")
        tl = 2 * np.pi * np.arange(options.limit_samples) / options.limit_samples
        BL = param.basis(tl).reshape(-1, param.P.shape[0]) @ param.P
        # A small margin keeps the gait inside the limits between the samples.
        margin = LIMIT_MARGIN * (system.shape_upper - system.shape_lower)
        lo = np.tile(system.shape_lower + margin, options.limit_samples)
        hi = np.tile(system.shape_upper - margin, options.limit_samples)
        finite = np.isfinite(lo) | np.isfinite(hi)
        if finite.any():
            prog.AddLinearConstraint(BL[finite], np.where(np.isfinite(lo), lo, -1e30)[finite],
                                     np.where(np.isfinite(hi), hi, 1e30)[finite], z)
        if not live and options.trust_region > 0:
            radius = options.trust_region * np.abs(z0).max()
            prog.AddBoundingBoxConstraint(z0 - radius, z0 + radius, z)
        solver_options = SolverOptions()
        if options.solver == "snopt":
            sid = SnoptSolver.id()
            solver_options.SetOption(sid, "Major iterations limit", options.max_iterations)
            solver_options.SetOption(sid, "Major optimality tolerance", options.tolerance)
            solver_options.SetOption(sid, "Iterations limit", 100000)
        else:
            sid = IpoptSolver.id()
            solver_options.SetOption(sid, "max_iter", options.max_iterations)
            solver_options.SetOption(sid, "tol", options.tolerance)
            solver_options.SetOption(sid, "print_level", 0)
        try:
            result = solver.Solve(prog, z0, solver_options)
        except (RuntimeError, KeyboardInterrupt):
            if not state["interrupted"]:
                raise
            status = "time limit reached" if state["timed_out"] else "interrupted"
            say(f"  {status}: keeping the best gait so far (efficiency {best['eff']:.6f})")
            rounds_done = round_index + 1
            break
        rounds_done = round_index + 1
        status = str(result.get_solution_result()).split(".")[-1]
        success = result.is_success()
        if options.solver == "snopt":
            info = result.get_solver_details().info
            status += f" (snopt info {info})"
            # Info 41, "current point cannot be improved", is where SNOPT stops
            # when the gradient holds coordinates fixed that the objective
            # re-solves: converged to the accuracy of that gradient.
            success = success or (live and info == 41)
        else:
            code = result.get_solver_details().status
            status += f" (ipopt status {code})"
            success = success or code == 1  # solved to acceptable level
        z_new = result.GetSolution(z)
        # The round's result measured in its own optimal coordinates.
        c_new = param.P @ z_new
        own = optimize_coordinates(system, param.to_gait(system.name, c_new))
        eff_now, _, _ = objective_class(system, param, own, k, options).value_and_gradient(c_new)
        say(f"round {round_index + 1} ({'coordinates re-solved per evaluation' if live else 'coordinates fixed'}): "
            f"{status}, efficiency ({options.objective}) {eff_now:.6f}, "
            f"{state['evals']} evaluations, {time.perf_counter() - start:.1f} s")
        if eff_prev is not None and eff_now < eff_prev * (1 - ROUND_LOSS_TOLERANCE):
            say(f"round {round_index + 1} lost efficiency ({eff_prev:.6f} -> {eff_now:.6f}): kept the previous gait")
            status, success = previous_status
            break
        z0 = z_new
        previous_status = (status, success)
        if eff_prev is not None and abs(eff_now - eff_prev) <= options.round_tolerance * abs(eff_prev):
            break
        eff_prev = eff_now

    interrupted = state["interrupted"]
    c_final = best["c"] if interrupted else param.P @ z0
    final_gait = param.to_gait(system.name, c_final)
    coords = optimize_coordinates(system, final_gait)
    eff_final, _, _ = EfficiencyObjective(system, param, coords, k, options).value_and_gradient(c_final)
    eff_exact, _, _ = ExactEfficiencyObjective(system, param, coords, k, options).value_and_gradient(c_final)
    return GaitOptimizationResult(
        gait=final_gait, efficiency_cbvi=float(eff_final), efficiency_exact=float(eff_exact), solver=options.solver, status=status,
        success=bool(success) and not interrupted, iterations=state["evals"], rounds=rounds_done,
        wall_time_s=time.perf_counter() - start, interrupted=interrupted, history=history, coordinates=coords)
