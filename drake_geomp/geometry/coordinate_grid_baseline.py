"""The prior approach to optimal coordinates: a solve over a full shape-space grid.

The same functional as the gait-based method (the size of A_new; here
with unit weights, as over a region of shape space) is minimised over a
tensor grid of m^n nodes covering a box, with beta's coordinates as nodal
values and their gradients by finite differences (central inside, one-sided
on the faces). SE(2) only: theta first, then (x, y). The sparse least-squares
systems have n m^n rows, so memory and time grow exponentially with n; this
module exists for comparison (benchmarks) and for whole-shape-space plots
of two-dimensional systems.
"""

from __future__ import annotations

import dataclasses as dc
from typing import List

import numpy as np
import scipy.sparse as sp
from scipy.interpolate import RegularGridInterpolator
from scipy.sparse.linalg import spsolve

from .coordinate_change import CoordinateChange
from .gait import uniform_phases
from .regularized_least_squares import RELATIVE_REGULARIZATION
from .shape_system import ShapeSystem


def _difference_matrix(axis_points: np.ndarray) -> sp.csr_matrix:
    """First-derivative finite differences on a 1-D grid, (m, m)."""
    m = len(axis_points)
    h = axis_points[1] - axis_points[0]
    rows, cols, vals = [], [], []
    for i in range(m):
        if i == 0:
            entries = [(0, -1.0), (1, 1.0)]
        elif i == m - 1:
            entries = [(m - 2, -1.0), (m - 1, 1.0)]
        else:
            entries = [(i - 1, -0.5), (i + 1, 0.5)]
        for j, v in entries:
            rows.append(i)
            cols.append(j)
            vals.append(v / h)
    return sp.csr_matrix((vals, (rows, cols)), shape=(m, m))


def gradient_operators(axes: List[np.ndarray]) -> List[sp.csr_matrix]:
    """D_i with (D_i f)[node] ~ df/dr_i, nodes in C order over ``axes``."""
    n = len(axes)
    eyes = [sp.identity(len(a), format="csr") for a in axes]
    ops = []
    for i in range(n):
        factors = [eyes[j] if j != i else _difference_matrix(axes[i]) for j in range(n)]
        op = factors[0]
        for f in factors[1:]:
            op = sp.kron(op, f, format="csr")
        ops.append(op)
    return ops


@dc.dataclass
class GridCoordinates(CoordinateChange):
    """beta's coordinates at grid nodes, interpolated (cubic) between them."""

    axes: List[np.ndarray]
    values: np.ndarray  # (3, m, ..., m): x, y, theta at the nodes
    gradients: np.ndarray  # (3, n, m, ..., m)
    group_name: str = "SE2"

    def __post_init__(self):
        method = "cubic" if min(len(a) for a in self.axes) >= 4 else "linear"
        self._value_interp = [RegularGridInterpolator(self.axes, v, method=method, bounds_error=False, fill_value=None)
                              for v in self.values]
        self._grad_interp = [[RegularGridInterpolator(self.axes, g, method="linear", bounds_error=False, fill_value=None)
                              for g in comp] for comp in self.gradients]

    def coords(self, r) -> np.ndarray:
        r = np.atleast_2d(r)
        return np.stack([f(r) for f in self._value_interp], axis=1)

    def coords_gradient(self, r) -> np.ndarray:
        r = np.atleast_2d(r)
        return np.stack([np.stack([f(r) for f in comp], axis=1) for comp in self._grad_interp], axis=1)


def grid_for_box(lower, upper, nodes_per_axis: int) -> List[np.ndarray]:
    return [np.linspace(lo, hi, nodes_per_axis) for lo, hi in zip(lower, upper)]


def gait_box(gait, margin: float = 0.15, samples: int = 512):
    """The gait's bounding box widened by ``margin`` of its size on each side."""
    t = uniform_phases(samples)
    r = gait(t)
    lo, hi = r.min(axis=0), r.max(axis=0)
    pad = margin * np.maximum(hi - lo, 1e-3)
    return lo - pad, hi + pad


def _sparse_least_squares(M: sp.csr_matrix, v: np.ndarray) -> np.ndarray:
    """min |M w - v|^2 + lam |w|^2 by the normal equations (sparse)."""
    N = (M.T @ M).tocsc()
    lam = RELATIVE_REGULARIZATION * abs(N).max()
    return spsolve(N + lam * sp.identity(N.shape[0], format="csc"), M.T @ v)


def optimize_coordinates_on_grid(system: ShapeSystem, axes: List[np.ndarray], A_nodes=None) -> GridCoordinates:
    """Minimise sum over grid nodes of |A_new|^2 (SE(2)); returns interpolating coordinates."""
    if system.group_name != "SE2":
        raise ValueError("the grid baseline is implemented for SE(2) systems only")
    n = len(axes)
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, n)
    if A_nodes is None:
        A_nodes = system.evaluate(mesh, derivatives=False, check_limits=False).A  # (K, 3, n)
    K = len(mesh)
    D = gradient_operators(axes)
    Dstack = sp.vstack(D, format="csr")  # (n K, K): rows ordered (direction, node)

    def rows(comp):  # A[:, comp, :] ordered (direction, node)
        return A_nodes[:, comp, :].T.reshape(-1)

    theta = _sparse_least_squares(Dstack, rows(2))
    theta -= theta.mean()
    At = sp.diags(rows(2))  # (n K, n K)
    # Each direction block needs phi(node) = identity on the nodal values.
    lift = sp.vstack([sp.identity(K, format="csr")] * n, format="csr")
    Pa = At @ lift  # (n K, K): A_theta(node, dir) * value(node)
    top = sp.hstack([-Dstack, -Pa])
    bottom = sp.hstack([Pa, -Dstack])
    M = sp.vstack([top, bottom], format="csr")
    v = -np.concatenate([rows(0), rows(1)])
    xy = _sparse_least_squares(M, v)
    values = np.stack([xy[:K], xy[K:], theta]).reshape((3,) + tuple(len(a) for a in axes))
    grads = np.stack([np.stack([(Di @ comp.reshape(-1)).reshape(comp.shape) for Di in D]) for comp in values])
    return GridCoordinates(axes=list(axes), values=values, gradients=grads)
