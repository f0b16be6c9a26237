"""What the explorer's shape-space views show: a plane of shape space and, on a grid over it, the local
connection's vector fields, the constraint curvature D(-A) and the cost metric, in either body frame.

The plane: for two shape variables, shape space itself; for more, the gait's principal plane (the two
directions of largest variance of its samples, ``analysis.principal_subspace``) or two shape variables
the user picks, the others held at the gait's mean. A point z of the plane is the shape
``r = center + basis z``.

On the plane the views show, for each direction k of the group (x, y, theta or rot_x, rot_y, rot_z):

- the vector field -A_k basis (shape velocities z_dot give the body velocity xi_k = -A_k basis z_dot, so
  the arrow points where a shape change moves the body most in k);
- the curvature D(-A)_k on the plane's two directions, basis_1^T D(-A)_k basis_2 (the integrand of the
  cBVI over a surface in the plane);
- the metric restricted to the plane, basis^T M basis, as the ellipse of unit-cost shape velocities.

The connection and its curvature come from ``visualization.plotting.connection_and_ccf`` (the library's
A, D(-A), and their change of frame to optimal coordinates, where the curvature is covariant).
"""

from __future__ import annotations

import dataclasses as dc
import itertools
from typing import Optional, Tuple

import numpy as np

from ..errors import UserError

PRINCIPAL = "principal plane"
GRID = 25  # grid points per side of the field views (arrows at every other one)
MARGIN = 0.35  # the grid extends this share of the gait's extent beyond it (shape space itself)
# In a plane of a larger shape space the plane soon leaves the joint-limit box outside the loop (the other
# variables are held at the gait's mean); a smaller margin spends the grid where the fields are defined.
PLANE_MARGIN = 0.12
ARROW_CELL = 0.8  # the longest arrow spans this share of a grid cell


@dc.dataclass(frozen=True)
class ShapePlane:
    """A plane of shape space: r = center + basis z, with names for its two axes."""

    name: str
    center: np.ndarray  # (n,)
    basis: np.ndarray  # (n, 2), orthonormal columns
    labels: Tuple[str, str]

    def to_plane(self, r) -> np.ndarray:
        """Plane coordinates (P, 2) of shapes r (P, n) (their orthogonal projection)."""
        return (np.atleast_2d(r) - self.center) @ self.basis

    def to_shape(self, z) -> np.ndarray:
        return self.center + np.atleast_2d(z) @ self.basis.T


def plane_choices(system) -> list:
    """The planes a user can pick: shape space itself for n = 2; else the principal plane and every pair."""
    names = system.shape_names
    if system.n == 2:
        return [f"{names[0]}, {names[1]}"]
    return [PRINCIPAL] + [f"{a}, {b}" for a, b in itertools.combinations(names, 2)]


def shape_plane(system, gait, choice: str = "") -> ShapePlane:
    """The plane named ``choice`` (one of ``plane_choices``; empty: the first)."""
    from ..analysis.subspace_analysis import principal_subspace

    choices = plane_choices(system)
    choice = choice or choices[0]
    if choice not in choices:
        raise UserError(f"plane {choice!r}: choose one of {', '.join(choices[:4])}, ...")
    n, names = system.n, system.shape_names
    if n == 2:
        return ShapePlane(choice, np.zeros(2), np.eye(2), (names[0], names[1]))
    if choice == PRINCIPAL:
        sub = principal_subspace(gait)
        return ShapePlane(f"{choice} ({sub.fraction:.0%} of the gait's variance)", sub.center, sub.basis,
                          ("principal direction 1", "principal direction 2"))
    a, b = (names.index(x) for x in choice.split(", "))
    basis = np.zeros((n, 2))
    basis[a, 0] = basis[b, 1] = 1.0
    center = gait.centroid()
    center[[a, b]] = 0.0
    return ShapePlane(choice, center, basis, (names[a], names[b]))


def plane_extent(system, gait, plane: ShapePlane, margin: Optional[float] = None):
    """(lo, hi) of the view in plane coordinates: a square about the gait's box grown by ``margin`` (so that
    arrows and ellipses keep their shape; default MARGIN for n = 2, PLANE_MARGIN above), within the shape
    box for n = 2."""
    if margin is None:
        margin = MARGIN if system.n == 2 else PLANE_MARGIN
    z = plane.to_plane(gait(np.linspace(0, 2 * np.pi, 256, endpoint=False)))
    mid, span = 0.5 * (z.min(axis=0) + z.max(axis=0)), max(float(np.ptp(z, axis=0).max()), 1e-3)
    half = 0.5 * span * (1 + 2 * margin)
    lo, hi = mid - half, mid + half
    if system.n == 2:
        lo, hi = np.maximum(lo, system.shape_lower), np.minimum(hi, system.shape_upper)
    return lo, hi


@dc.dataclass
class FieldGrid:
    """The views' data on a G x G grid of the plane, in one body frame."""

    z1: np.ndarray  # (G,) plane coordinate 1 of the grid columns
    z2: np.ndarray  # (G,) plane coordinate 2 of the grid rows
    # (G, G) [row = z2, column = z1]: the shape is inside the shape box and the connection is defined there
    # (every joint it drives, coupled ones too, within its limits; not a singular shape)
    inside: np.ndarray
    arrows: np.ndarray  # (G, G, 3, 2): -A_k basis, per direction k
    curvature: np.ndarray  # (G, G, 3): basis_1^T D(-A)_k basis_2 (NaN outside the box or where A is undefined)
    metric: np.ndarray  # (G, G, 2, 2): basis^T M basis

    @property
    def cell(self) -> float:
        return float(min(self.z1[1] - self.z1[0], self.z2[1] - self.z2[0]))


def _connection_data(system, shapes, coords):
    """(A, D(-A), M) at shapes (P, n), NaN where the connection is undefined (a singular shape)."""
    from .plotting import connection_and_ccf

    try:
        A, D = connection_and_ccf(system, shapes, coords)
        return A, D, system.evaluate(shapes, derivatives=False).metric
    except UserError:
        P, n = shapes.shape
        A, D, M = np.full((P, 3, n), np.nan), np.full((P, 3, n, n), np.nan), np.full((P, n, n), np.nan)
        for p, r in enumerate(shapes):
            try:
                A[p], D[p] = (x[0] for x in connection_and_ccf(system, r[None], coords))
                M[p] = system.evaluate(r[None], derivatives=False).metric[0]
            except UserError:
                pass
        return A, D, M


def field_grid(system, plane: ShapePlane, lo, hi, coords=None, grid: int = GRID) -> FieldGrid:
    """The connection's fields, the curvature and the metric over the plane's box [lo, hi], in the frame of
    ``coords`` (None: the original body frame)."""
    z1, z2 = np.linspace(lo[0], hi[0], grid), np.linspace(lo[1], hi[1], grid)
    Z1, Z2 = np.meshgrid(z1, z2, indexing="xy")  # rows follow z2, as an image's
    shapes = plane.to_shape(np.column_stack([Z1.ravel(), Z2.ravel()]))
    inside = np.all((shapes >= system.shape_lower) & (shapes <= system.shape_upper), axis=1)
    P, n = shapes.shape
    A, D, M = np.full((P, 3, n), np.nan), np.full((P, 3, n, n), np.nan), np.full((P, n, n), np.nan)
    if inside.any():
        A[inside], D[inside], M[inside] = _connection_data(system, shapes[inside], coords)
    inside &= np.all(np.isfinite(A), axis=(1, 2)) & np.all(np.isfinite(D), axis=(1, 2, 3))
    B = plane.basis
    arrows = -np.einsum("pkn,nj->pkj", A, B)
    curvature = np.einsum("n,pknm,m->pk", B[:, 0], D, B[:, 1])
    metric = np.einsum("ni,pnm,mj->pij", B, M, B)
    G = grid
    return FieldGrid(z1, z2, inside.reshape(G, G), arrows.reshape(G, G, 3, 2), curvature.reshape(G, G, 3),
                     metric.reshape(G, G, 2, 2))


def outside_cells(fields: FieldGrid) -> dict:
    """The grid cells where the views show no field (the shape, or a coupled joint it drives, outside its
    limits; or a singular shape), as rectangles: columns x, y, width, height."""
    Z1, Z2 = np.meshgrid(fields.z1, fields.z2, indexing="xy")
    out = ~fields.inside
    dz1, dz2 = fields.z1[1] - fields.z1[0], fields.z2[1] - fields.z2[0]
    count = int(out.sum())
    return {"x": Z1[out], "y": Z2[out], "width": np.full(count, dz1), "height": np.full(count, dz2)}


def arrow_segments(fields: FieldGrid, k: int, every: int = 2) -> dict:
    """Arrows of direction k at every ``every``-th grid point as columns x0, y0, x1, y1, centred on their
    points, the longest ARROW_CELL of the spacing between arrows."""
    sel = (slice(None, None, every), slice(None, None, every))
    Z1, Z2 = (Z[sel] for Z in np.meshgrid(fields.z1, fields.z2, indexing="xy"))
    v = fields.arrows[:, :, k, :][sel]
    length = np.linalg.norm(v, axis=-1)
    finite = np.isfinite(length)
    scale = ARROW_CELL * every * fields.cell / max(float(np.max(length[finite], initial=0.0)), 1e-300)
    half = 0.5 * scale * np.where(finite[..., None], v, 0.0)
    keep = finite.ravel()
    return {"x0": (Z1 - half[..., 0]).ravel()[keep], "y0": (Z2 - half[..., 1]).ravel()[keep],
            "x1": (Z1 + half[..., 0]).ravel()[keep], "y1": (Z2 + half[..., 1]).ravel()[keep]}


def metric_ellipses(fields: FieldGrid, every: int = 2) -> dict:
    """Ellipses z_dot^T M z_dot = s^2 at every ``every``-th grid point, scaled so that the largest fits a cell:
    columns x, y, width, height, angle [rad]."""
    Z1, Z2 = np.meshgrid(fields.z1, fields.z2, indexing="xy")
    sel = (slice(None, None, every), slice(None, None, every))
    M = fields.metric[sel].reshape(-1, 2, 2)
    x, y = Z1[sel].ravel(), Z2[sel].ravel()
    ok = np.all(np.isfinite(M), axis=(1, 2))
    M, x, y = M[ok], x[ok], y[ok]
    if not len(M):
        return {"x": [], "y": [], "width": [], "height": [], "angle": []}
    w, V = np.linalg.eigh(0.5 * (M + np.swapaxes(M, 1, 2)))
    semi = 1.0 / np.sqrt(np.maximum(w, 1e-300))  # along each eigenvector: the unit-cost speed
    # The 90th percentile of the long axes fits the spacing (near a singular shape the unit-cost speed diverges).
    scale = 0.45 * every * fields.cell / float(np.percentile(semi.max(axis=1), 90))
    semi = np.minimum(semi, 1.2 * float(np.percentile(semi.max(axis=1), 90)))
    return {"x": x, "y": y, "width": 2 * scale * semi[:, 0], "height": 2 * scale * semi[:, 1],
            "angle": np.arctan2(V[:, 1, 0], V[:, 0, 0])}


def colour_bound(fields: FieldGrid, k: int, gait_box: Optional[tuple] = None) -> float:
    """The colour scale's bound of direction k's curvature: the 98th percentile of |D| (inside the gait's box if given)."""
    values = fields.curvature[:, :, k]
    mask = np.isfinite(values)
    if gait_box is not None:
        Z1, Z2 = np.meshgrid(fields.z1, fields.z2, indexing="xy")
        (lo1, lo2), (hi1, hi2) = gait_box
        box = (Z1 >= lo1) & (Z1 <= hi1) & (Z2 >= lo2) & (Z2 <= hi2) & mask
        mask = box if box.any() else mask
    return float(np.percentile(np.abs(values[mask]), 98)) if mask.any() else 1.0
