"""The Magnus series of one gait cycle: a prediction of the net displacement beyond the cBVI.

For g_dot = g hat(xi) from g(0) = identity (xi = -A(r) r_dot the body
velocity, in whatever body frame A is written), g(t) = exp(Omega(t)) with
Omega = Omega_1 + Omega_2 + ..., Omega_k of degree k in xi:

- Omega_1 = int xi dt, the BVI;
- Omega_2 = 1/2 int_{t2 < t1} [xi(t2), xi(t1)]: the earlier time stands
  first, the reverse of the usual left form Y_dot = B Y (the right-
  multiplied equation is the left one run backwards in time);
- Omega_3 = 1/6 int_{t3 < t2 < t1} ([xi1, [xi2, xi3]] + [xi3, [xi2, xi1]]),
  xi_i = xi(t_i);
- Omega_4 and on by the same recursion.

The terms come from Omega_dot = ad / (1 - exp(-ad)) (xi), the inverse of the
left-trivialised dexp of lie_groups, whose series sum_j (-1)^j B_j / j!
ad_Omega^j has the Bernoulli numbers with B_1 = -1/2 turned to +1/2.
Collecting degrees (Klarsfeld and Oteo's recursion):

    S_n^(0) = xi if n = 1 else 0,
    S_n^(j) = sum_{m=1}^{n-j} [Omega_m, S_{n-m}^(j-1)]      (1 <= j <= n - 1),
    Omega_n = sum_{j=1}^{n-1} (-1)^j B_j / j! int_0^t S_n^(j).

Every Omega_m(t) is a cumulative integral along the cycle, here on Gauss-
Legendre panels with each panel's own integration matrix (exact for
polynomials of degree nodes - 1), so the time-ordered integrals cost a few
brackets per node. For a gait of amplitude a about a fixed centre, Omega_1
and Omega_2 are O(a^2) and Omega_k is O(a^k) for k >= 2: the truncation at
order k errs as a^(k+1) against log g(2 pi) (tests/test_magnus_series.py
measures the slopes).

The cBVI (displacement.cone_bracket_integral plus the BVI) agrees with
Omega_1 + Omega_2 for a constant connection and at the leading order a^2;
for a connection that varies over the gait they differ at a^3, the order
of the cBVI's own error (the bracket 2-form on the surface and the ordered
double integral along the gait are different integrals of the same
leading term).

The series converges when int ||hat(xi)||_2 dt < pi (Moan and Niesen's
sufficient condition, the spectral norm of the 3x3 matrices; on SE(2) it
depends on the unit of length). ``MagnusPrediction.norm_integral`` gives it:
the reference gaits of swimmer_3, swimmer_6 and cassie_reduced have 0.98
(cassie_reduced) to 2.7 (swimmer_3) in the original frame and at most
0.43 in their optimal coordinates.
Near the bound the series converges slowly: on the swimmers' reference
gaits in the original frame order 3 is closer to the simulated
displacement than the cBVI in norm (0.028 against 0.036 on swimmer_3) but
not in x alone (0.021 against 0.016), and order 4 is closer in both. In
optimal coordinates order 3 errs by ~1e-9 there (the cBVI by ~5e-4).

The prediction is reported like the exact displacement: the coordinates
(x, y, theta) or rotation vector of exp(Omega), on the branch of Omega
itself (theta is not wrapped; it equals the BVI's theta on SE(2)). On SE(2)
these (x, y) differ from Omega's own at order a^4 (theta times the
translation), so the slopes are measured on log g, not on (x, y).
"""

from __future__ import annotations

import dataclasses as dc
from functools import lru_cache

import numpy as np

from ..errors import GaitError
from .gait import Gait
from .lie_groups import nearest_branch
from .shape_system import ShapeSystem

# Highest order of the series computed here.
MAX_ORDER = 4
# Gauss-Legendre panels over one period and nodes per panel. A panel's
# cumulative integral is exact to degree NODES - 1; 24 panels of 8 nodes
# give Omega_1 .. Omega_4 of the shipped reference gaits as 48 panels do to
# ~1e-15 (tests/test_magnus_series.py).
DEFAULT_PANELS = 24
DEFAULT_NODES = 8
# The order the displacement command reports.
REPORTED_ORDER = 3
# (-1)^j B_j / j! for j = 0..MAX_ORDER - 1: 1, 1/2, 1/12, 0.
_COEFFICIENTS = (1.0, 0.5, 1.0 / 12.0, 0.0)


@lru_cache(maxsize=None)
def panel_rule(nodes: int):
    """Gauss-Legendre nodes on [0, 1] (k,), weights (k,), integration matrix (k, k).

    ``S @ f`` is the integral from 0 to each node of the polynomial through
    the values f at the nodes.
    """
    x, w = np.polynomial.legendre.leggauss(nodes)
    V = np.polynomial.legendre.legvander(x, nodes - 1)
    coefficients = np.linalg.inv(V)  # column j: the Legendre coefficients of Lagrange polynomial j
    integrals = np.polynomial.legendre.legint(coefficients, lbnd=-1.0)
    S = np.polynomial.legendre.legval(x, integrals).T  # [node i, polynomial j]
    return (x + 1) / 2, w / 2, S / 2


def panel_phases(panels: int = DEFAULT_PANELS, nodes: int = DEFAULT_NODES, period: float = 2 * np.pi):
    """Times of the quadrature nodes over one period, (panels, nodes)."""
    x, _, _ = panel_rule(nodes)
    h = period / panels
    return (np.arange(panels)[:, None] + x[None, :]) * h


def cumulative_integral(f: np.ndarray, h: float) -> np.ndarray:
    """int_0^t f at every node, f (panels, nodes, ...) on panels of width h; same shape."""
    _, w, S = panel_rule(f.shape[1])
    within = h * np.einsum("ij,pj...->pi...", S, f)
    totals = h * np.einsum("j,pj...->p...", w, f)
    before = np.cumsum(totals, axis=0) - totals
    return within + before[:, None]


def total_integral(f: np.ndarray, h: float) -> np.ndarray:
    """int over all panels of f (panels, nodes, ...): shape (...)."""
    _, w, _ = panel_rule(f.shape[1])
    return h * np.einsum("j,pj...->...", w, f)


def magnus_terms(group, xi: np.ndarray, h: float, order: int = MAX_ORDER) -> np.ndarray:
    """Omega_1 .. Omega_order over the whole interval, (order, d).

    ``xi`` is the body velocity at the nodes of ``panel_phases`` (panels,
    nodes, d) on panels of width h; right multiplication, g_dot = g hat(xi).
    """
    if not 1 <= order <= MAX_ORDER:
        raise ValueError(f"Magnus order {order}: use an order from 1 to {MAX_ORDER}")
    xi = np.asarray(xi, float)
    omega = [None, cumulative_integral(xi, h)]  # Omega_m(t) at the nodes, m = 1..
    ends = [total_integral(xi, h)]  # Omega_m over the whole interval
    # S[n][j] = S_n^(j) at the nodes; S_1^(0) = xi.
    S = {1: {0: xi}}
    for n in range(2, order + 1):
        S[n] = {}
        total = np.zeros_like(xi)
        for j in range(1, n):
            S[n][j] = sum(group.bracket(omega[m], S[n - m][j - 1])
                          for m in range(1, n - j + 1) if j - 1 in S[n - m])
            total = total + _COEFFICIENTS[j] * S[n][j]
        if n < order:
            omega.append(cumulative_integral(total, h))
        ends.append(total_integral(total, h))
    return np.stack(ends)


def body_velocity_at_nodes(system: ShapeSystem, gait: Gait, panels: int = DEFAULT_PANELS, nodes: int = DEFAULT_NODES, A_fn=None):
    """xi = -A(r) r_dot at the nodes (panels, nodes, d) and the panel width. One Drake batch.

    ``A_fn(r, data)``, as for displacement.sample_gait, gives the connection
    in another body frame (e.g. ``CoordinateChange.connection_fn()``).
    """
    t = panel_phases(panels, nodes)
    flat = t.reshape(-1)
    r, r_dot = gait(flat), gait(flat, 1)
    data = system.evaluate(r, derivatives=False)
    A = data.A if A_fn is None else A_fn(r, data)
    xi = -np.einsum("pij,pj->pi", A, r_dot)
    return xi.reshape(panels, nodes, -1), 2 * np.pi / panels


@dc.dataclass
class MagnusPrediction:
    """The series of one gait cycle: Omega_k (order, d), k = 1..order."""

    group: object
    terms: np.ndarray
    norm_integral: float = float("nan")  # int ||hat(xi)||_2 dt; below pi the series converges

    @property
    def order(self) -> int:
        return len(self.terms)

    def omega(self, order: int | None = None) -> np.ndarray:
        """Omega_1 + ... + Omega_order, the truncated log of the net displacement, (d,)."""
        order = self.order if order is None else order
        if not 1 <= order <= self.order:
            raise ValueError(f"Magnus order {order}: this prediction has orders 1 to {self.order}")
        return self.terms[:order].sum(axis=0)

    def coords(self, order: int | None = None) -> np.ndarray:
        """The truncated prediction as the exact displacement is reported: coordinates of exp(Omega), (3,)."""
        return prediction_coords(self.group, self.omega(order))


def prediction_coords(group, omega) -> np.ndarray:
    """(x, y, theta) or the rotation vector of exp(omega), on omega's own branch, (3,)."""
    omega = np.asarray(omega, float)
    return nearest_branch(group, group.to_coords(group.exp(omega)), omega)


def magnus_prediction(system: ShapeSystem, gait: Gait, order: int = REPORTED_ORDER, A_fn=None, panels: int = DEFAULT_PANELS,
                      nodes: int = DEFAULT_NODES) -> MagnusPrediction:
    """The Magnus series of ``gait`` on ``system`` to ``order`` (1..MAX_ORDER), from g = identity.

    In the original body frame, or in the frame of ``A_fn`` (see
    body_velocity_at_nodes): in optimal coordinates beta, the series
    predicts beta(r0)^-1 g(2 pi) beta(r0).
    """
    if not (isinstance(order, (int, np.integer)) and 1 <= order <= MAX_ORDER):
        raise GaitError(f"Magnus order {order!r}: give an integer from 1 to {MAX_ORDER}")
    if panels < 1 or nodes < 2:
        raise GaitError(f"Magnus quadrature of {panels} panels of {nodes} nodes: give panels >= 1 and nodes >= 2")
    xi, h = body_velocity_at_nodes(system, gait, panels, nodes, A_fn)
    G = system.group
    size = total_integral(np.linalg.norm(G.hat(xi), ord=2, axis=(-2, -1)), h)
    return MagnusPrediction(G, magnus_terms(G, xi, h, order), float(size))
