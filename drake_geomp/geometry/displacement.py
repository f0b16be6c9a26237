"""Net displacement of a gait: exact (reconstruction equation), BVI and cBVI.

- Exact: the reconstruction equation g_dot = g hat(xi), xi = -A(r) r_dot,
  integrated over one period from g = identity. ``fast_displacement`` is a
  fixed-step 6th-order Magnus integrator (3 Gauss points a step) for inner
  loops; ``reconstruction.simulate_gait`` is the Drake Simulator reference.
- BVI = integral of xi dt = closed integral of -A dr.
- cBVI = integral of D(-A) over a surface bounded by the gait = BVI + the
  integral of the brackets [A_i, A_j] dr_i ^ dr_j over the cone from the
  gait's centroid c (Stokes turns the -dA part into the BVI). On the cone
  p(s, t) = c + s (r(t) - c) the bracket 2-form is ``s [A u, A r_dot]`` with
  u = r(t) - c, so only A is needed. For n = 2 the cone covers the enclosed
  region.
- Path length S = closed integral of sqrt(r_dot^T M r_dot); actuator-force
  effort of inertial systems E1 = integral over unit time of tau^T tau,
  tau = M r_ddot + C(r, r_dot) r_dot.
- Efficiency: displacement / S (unit power), or displacement / E1^(1/4)
  (unit average effort).
"""

from __future__ import annotations

import dataclasses as dc
from typing import Optional

import numpy as np

from ..errors import GaitError
from .constraint_curvature import curvature_from
from .gait import Gait, check_gait_for, degenerate_reason, uniform_phases
from .lie_groups import continuous_coords, nearest_branch
from .shape_system import ShapeSystem

# 3-point Gauss-Legendre nodes and weights on [0, 1]. The weights are the
# exact 5/18, 8/18, 5/18: leggauss's w / 2 is one ulp off in the outer two.
G3_NODES = (np.polynomial.legendre.leggauss(3)[0] + 1) / 2
G3_WEIGHTS = np.array([5.0, 8.0, 5.0]) / 18.0
# Steps per period of the fast integrator. The 6th-order Magnus error
# falls 64-fold per doubling; 64 steps agree with the error-controlled Drake
# run to ~1e-11 on the shipped systems (tests/test_displacement.py).
DEFAULT_STEPS = 64
# Cone quadrature for the bracket surface integral: trapezoid in the gait
# phase (spectrally accurate for a periodic integrand) times Gauss-Legendre
# in the radial direction.
DEFAULT_CONE_T = 96
DEFAULT_CONE_S = 10
# Shape points along the gait where check_usable_gait checks the cost metric.
METRIC_CHECK_POINTS = 32
# A path length or effort at most this fraction of the gait's amplitude
# (measured with the identity) is numerically zero: no efficiency exists.
ZERO_COST = 1e-9


def magnus6(group, h_xi):
    """One 6th-order Magnus step for g_dot = g hat(xi).

    ``h_xi`` is the step size times xi at the three Gauss nodes, shape
    (..., 3, d). Returns Omega with g(t + h) = g(t) exp(Omega).
    """
    # Blanes, Casas and Ros (2000) give Omega_B for Y' = B Y. With
    # Z = g^-1, Z' = -xi Z, so Omega = -Omega_B(B = -xi).
    b1, b2, b3 = -h_xi[..., 0, :], -h_xi[..., 1, :], -h_xi[..., 2, :]
    br = group.bracket
    a1 = b2
    a2 = np.sqrt(15) / 3 * (b3 - b1)
    a3 = 10.0 / 3 * (b3 - 2 * b2 + b1)
    c1 = br(a1, a2)
    c2 = -br(a1, 2 * a3 + c1) / 60.0
    omega_B = a1 + a3 / 12.0 + br(-20 * a1 - a3 + c1, a2 + c2) / 240.0
    return -omega_B


def magnus6_with_jacobian(group, h_xi, h_dxi):
    """magnus6 and its derivative: h_xi (S, 3, d), h_dxi (S, 3, d, C) -> (S, d), (S, d, C)."""
    def br(x, y):  # [x, y] with y carrying a trailing coefficient axis
        return np.einsum("sab,sbc->sac", group.ad(x), y)

    b1, b2, b3 = -h_xi[:, 0], -h_xi[:, 1], -h_xi[:, 2]
    d1, d2, d3 = -h_dxi[:, 0], -h_dxi[:, 1], -h_dxi[:, 2]
    r15 = np.sqrt(15) / 3
    a1, a2, a3 = b2, r15 * (b3 - b1), 10.0 / 3 * (b3 - 2 * b2 + b1)
    e1, e2, e3 = d2, r15 * (d3 - d1), 10.0 / 3 * (d3 - 2 * d2 + d1)
    c1 = group.bracket(a1, a2)
    dc1 = br(a1, e2) - br(a2, e1)
    x = 2 * a3 + c1
    c2 = -group.bracket(a1, x) / 60.0
    dc2 = -(br(a1, 2 * e3 + dc1) - br(x, e1)) / 60.0
    p, q = -20 * a1 - a3 + c1, a2 + c2
    dp, dq = -20 * e1 - e3 + dc1, e2 + dc2
    omega_B = a1 + a3 / 12.0 + group.bracket(p, q) / 240.0
    domega_B = e1 + e3 / 12.0 + (br(p, dq) - br(q, dp)) / 240.0
    return -omega_B, -domega_B


@dc.dataclass
class GaitSamples:
    """The gait at the Gauss nodes of ``steps`` equal steps over one period."""

    t: np.ndarray  # (steps, 3)
    weights: np.ndarray  # (steps, 3) quadrature weights summing to 2 pi
    r: np.ndarray  # (steps, 3, n)
    r_dot: np.ndarray
    A: np.ndarray  # (steps, 3, d, n)
    xi: np.ndarray  # (steps, 3, d)
    metric: np.ndarray  # (steps, 3, n, n)
    dmetric: Optional[np.ndarray] = None
    r_ddot: Optional[np.ndarray] = None


def sample_gait(system: ShapeSystem, gait: Gait, steps: int = DEFAULT_STEPS, derivatives: bool = False, A_fn=None) -> GaitSamples:
    """Evaluate A (and the metric) at the Gauss nodes of each step. One Drake batch."""
    h = 2 * np.pi / steps
    t = (np.arange(steps)[:, None] + G3_NODES[None, :]) * h
    flat = t.reshape(-1)
    r, r_dot = gait(flat), gait(flat, 1)
    data = system.evaluate(r, derivatives=derivatives)
    A = data.A if A_fn is None else A_fn(r, data)
    xi = -np.einsum("pij,pj->pi", A, r_dot)
    n, d = gait.n, A.shape[1]
    shape = (steps, 3)
    out = GaitSamples(
        t=t, weights=np.broadcast_to(h * G3_WEIGHTS, shape).copy(),
        r=r.reshape(shape + (n,)), r_dot=r_dot.reshape(shape + (n,)),
        A=A.reshape(shape + (d, n)), xi=xi.reshape(shape + (d,)),
        metric=data.metric.reshape(shape + (n, n)))
    if derivatives:
        out.dmetric = data.dmetric.reshape(shape + (n, n, n))
        out.r_ddot = gait(flat, 2).reshape(shape + (n,))
    return out


def integrate_samples(group, samples: GaitSamples, g0=None, return_path: bool = False):
    """Compose the Magnus steps: g at the end (3, 3), and optionally after each step."""
    h = samples.weights.sum(axis=1)  # step sizes, (steps,)
    steps = group.exp(magnus6(group, samples.xi * h[:, None, None]))
    g = np.eye(3) if g0 is None else np.asarray(g0, float)
    path = [g]
    for S in steps:
        g = g @ S
        if return_path:
            path.append(g)
    return (g, np.array(path)) if return_path else g


def net_coords(group, samples: GaitSamples, return_path: bool = False):
    """The net displacement from the identity (3, 3) and its coordinates followed without wrap (3,).

    The coordinates are those of the Magnus path followed continuously
    (``lie_groups.continuous_coords``): a planar body that turns 1.2 pi in a
    cycle reports theta = 1.2 pi, not -0.8 pi. With ``return_path``, also
    the group elements after each step (steps + 1, 3, 3).
    """
    G, path = integrate_samples(group, samples, return_path=True)
    if group.name == "SE2":
        # The rotation part is abelian: the net turn is the sum of the steps'
        # turns, the Gauss quadrature of the angular velocity (the BVI's theta).
        coords = nearest_branch(group, group.to_coords(G), bvi(samples))
    else:
        coords = continuous_coords(group, path)[-1]
    return (G, coords, path) if return_path else (G, coords)


def fast_displacement(system: ShapeSystem, gait: Gait, steps: int = DEFAULT_STEPS, g0=None):
    """g after one period from g0 (default identity), fixed-step Magnus. (3, 3)."""
    return integrate_samples(system.group, sample_gait(system, gait, steps), g0)


def bvi(samples: GaitSamples) -> np.ndarray:
    """Body velocity integral, (d,)."""
    return np.einsum("sk,skd->d", samples.weights, samples.xi)


def cone_quadrature(gait: Gait, t_points: int = DEFAULT_CONE_T, s_points: int = DEFAULT_CONE_S):
    """Points p = c + s (r(t) - c) of the cone from the centroid c, with weights.

    Returns s (S,), the combined weights (S,) of the radial Gauss rule times
    the phase step, u = r(t) - c (T, n), r_dot (T, n) and the points flattened
    to (S T, n).
    """
    t = uniform_phases(t_points)
    s, ws = np.polynomial.legendre.leggauss(s_points)
    s, ws = (s + 1) / 2, ws / 2
    c = gait.centroid()
    u, r_dot = gait(t) - c, gait(t, 1)
    points = (c + s[:, None, None] * u[None]).reshape(-1, gait.n)
    return s, ws * (2 * np.pi / t_points), u, r_dot, points


def cone_bracket_integral(system: ShapeSystem, gait: Gait, t_points: int = DEFAULT_CONE_T, s_points: int = DEFAULT_CONE_S,
                          A_fn=None) -> np.ndarray:
    """Integral of sum_{i<j} [A_i, A_j] dr_i ^ dr_j over the cone from the centroid, (d,)."""
    s, w, u, r_dot, flat = cone_quadrature(gait, t_points, s_points)
    data = system.evaluate(flat, derivatives=False)
    A = data.A if A_fn is None else A_fn(flat, data)
    A = A.reshape(s_points, t_points, -1, gait.n)
    Au = np.einsum("stdn,tn->std", A, u)
    Av = np.einsum("stdn,tn->std", A, r_dot)
    return np.einsum("s,std->d", w * s, system.group.bracket(Au, Av))


def cone_curvature_integral(system: ShapeSystem, gait: Gait, t_points: int = DEFAULT_CONE_T, s_points: int = DEFAULT_CONE_S) -> np.ndarray:
    """Integral of the whole D(-A) over the cone (uses dA); equals the cBVI by Stokes."""

    s, w, u, r_dot, flat = cone_quadrature(gait, t_points, s_points)
    data = system.evaluate(flat)
    D = curvature_from(system.group, data.A, data.dA).reshape(s_points, t_points, -1, gait.n, gait.n)
    return np.einsum("s,std->d", w * s, np.einsum("stdij,ti,tj->std", D, u, r_dot))


def path_length(samples: GaitSamples) -> float:
    """Closed integral of sqrt(r_dot^T M r_dot) dt."""
    q = np.einsum("ski,skij,skj->sk", samples.r_dot, samples.metric, samples.r_dot)
    return float(np.sum(samples.weights * np.sqrt(np.maximum(q, 0.0))))


def actuator_effort(samples: GaitSamples) -> float:
    """E1: integral of tau^T tau over the gait run in unit time (period 1)."""
    M, dM, v, a = samples.metric, samples.dmetric, samples.r_dot, samples.r_ddot
    # (C r_dot)_i = sum_jk (dM_ij/dr_k - 1/2 dM_jk/dr_i) v_j v_k
    coriolis = np.einsum("skijl,skj,skl->ski", dM, v, v) - 0.5 * np.einsum("skjli,skj,skl->ski", dM, v, v)
    tau = np.einsum("skij,skj->ski", M, a) + coriolis
    # Unit time: phase t = 2 pi s, so derivatives scale by (2 pi)^2 and dt = 2 pi ds.
    tau1 = (2 * np.pi) ** 2 * tau
    return float(np.sum(samples.weights * np.einsum("ski,ski->sk", tau1, tau1)) / (2 * np.pi))


def efficiency(system: ShapeSystem, displacement_in_direction: float, samples: GaitSamples) -> dict:
    """Efficiency and its cost: displacement / S, or / E1^(1/4) for inertial systems.

    Raises GaitError if the cost is numerically zero (no efficiency exists).
    """
    S = path_length(samples)
    out = {"path_length": S}
    cost, name = S, "path length"
    if system.cost_metric == "inertia":
        E1 = actuator_effort(samples)
        out["effort"] = E1
        cost, name = E1**0.25, "effort E1^(1/4)"
    euclidean = float(np.sum(samples.weights * np.linalg.norm(samples.r_dot, axis=-1)))
    if not cost > ZERO_COST * euclidean:
        raise GaitError(f"{system.name}: key 'cost_metric': the gait's {name} is {cost:.3g}, numerically zero "
                        f"(its euclidean length is {euclidean:.3g}), so it has no efficiency; check the system's "
                        "constraint frames and metrics")
    out["efficiency"] = displacement_in_direction / cost
    return out


def check_usable_gait(system: ShapeSystem, gait: Gait, source: str = "gait") -> None:
    """A gait must be for this system, inside its limits, and enclose some area."""
    check_gait_for(gait, system, source)
    reason = degenerate_reason(gait)
    if reason:
        raise GaitError(f"{source}: the gait is degenerate: {reason}; give it two shape oscillations out of phase")
    t = uniform_phases(512)
    system.check_shape(gait(t))
    r = gait(t[:: 512 // METRIC_CHECK_POINTS])
    system.check_cost_metric(r, system.evaluate(r, derivatives=False))


def cost_of(system: ShapeSystem, efficiency_dict) -> float:
    """The divisor of the efficiency: S, or E1^(1/4) for inertial systems."""
    if system.cost_metric == "inertia":
        return efficiency_dict["effort"] ** 0.25
    return efficiency_dict["path_length"]
