"""A gait's principal 2-D subspace: PCA, projected CCF, capture rate, isometric embedding.

- PCA: the gait's samples about their centroid c; the two leading
  directions U (n, 2), oriented so the projected gait runs counterclockwise
  (then a positive projected CCF inside it adds to the displacement). Its
  quality is given three ways: the fraction of the gait's variance kept,
  the RMS amplitude kept (square root of that), and the reconstruction
  ``1 - RMS|r - r_proj| / RMS|r - c|`` over the cycle (also in the cost
  metric M), the measure closest to the paper's footnote ("reconstruct the
  gait").
- Projected CCF at p = c + U z: the flux of D(-A)_k through the subspace per
  unit metric area, ``u1^T D_k u2 / sqrt(det(U^T M U))``.
- Capture rate: the absolute value of that flux over the largest flux per
  metric area through any 2-plane at p, the largest singular value of
  ``L^-1 D_k L^-T`` (M = L L^T). It is at most 1 by construction and equals
  1 when U spans the plane of maximal flux; it is never clipped, so a value
  above 1 would show an error.
- Joint limits: plane points whose shape lies outside the shape or URDF
  limits are not valid robot shapes; their CCF and capture rate are NaN and
  every statistic leaves them out (the fractions excluded are reported).
  The metric there is still evaluated, at the true (unclipped) shape, so the
  embedding's surface continues across them.
- Isometric embedding: Isomap of the subspace grid, with graph edges measured
  in the pulled-back cost metric U^T M U, so 3-D path lengths match the cost
  of moving through shape space (shortest paths, then classical scaling).
- ``capture_readings``: the plausible readings of the paper's capture rate
  (metric or Euclidean normalisation, the PCA plane or the gait's own
  surface, per point or integrated), each evaluated at the gait's shapes.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from scipy.interpolate import RegularGridInterpolator
from scipy.sparse import coo_matrix

from ..errors import ShapeError
from ..geometry.constraint_curvature import curvature_from
from ..geometry.gait import uniform_phases

# Phase samples of the gait for PCA and for values along the gait.
GAIT_SAMPLES = 200


@dc.dataclass
class Subspace:
    center: np.ndarray  # (n,)
    basis: np.ndarray  # (n, 2), orthonormal columns
    fraction: float  # variance of the gait kept by the two directions
    reconstruction: float = float("nan")  # 1 - RMS residual / RMS distance from c (Euclidean)

    def to_shape(self, z):
        return self.center + np.atleast_2d(z) @ self.basis.T

    def to_plane(self, r):
        return (np.atleast_2d(r) - self.center) @ self.basis

    def residual(self, r):
        """r minus its projection onto the plane, (P, n)."""
        return np.atleast_2d(r) - self.to_shape(self.to_plane(r))


def principal_subspace(gait, samples: int = 256) -> Subspace:
    t = uniform_phases(samples)
    r = gait(t)
    c = r.mean(axis=0)
    _, sv, Vt = np.linalg.svd(r - c, full_matrices=False)
    U = Vt[:2].T.copy()
    z = (r - c) @ U
    if np.sum(z[:, 0] * np.roll(z[:, 1], -1) - np.roll(z[:, 0], -1) * z[:, 1]) < 0:  # shoelace: clockwise
        U[:, 1] *= -1
    fraction = float((sv[:2] ** 2).sum() / (sv**2).sum())
    reconstruction = 1.0 - float(np.sqrt(max(1.0 - fraction, 0.0)))  # RMS residual / RMS amplitude
    return Subspace(c, U, fraction, reconstruction)


def within_limits(system, r) -> np.ndarray:
    """True where a shape (P, n) is inside the shape and URDF joint limits, (P,)."""
    ok = np.ones(len(r), bool)
    for p, rp in enumerate(np.atleast_2d(r)):
        try:
            system.check_shape(rp)
        except ShapeError:
            ok[p] = False
    return ok


def limit_excess(system, r) -> float:
    """Largest distance (rad) by which any shape variable of r (P, n), or any joint it moves, passes its limits."""
    r = np.atleast_2d(r)
    over = np.maximum(system.shape_lower - r, r - system.shape_upper)
    return float(max(over.max(initial=0.0), system.joint_ranges.excess(r).max(initial=0.0), 0.0))


def curvature_and_metric(system, r, k: int, coords=None):
    """D(-A)_k (P, n, n), in the frame of ``coords`` if given, and the metric M (P, n, n) at shapes r.

    Limits are not checked here: callers mask shapes outside them.
    """
    data = system.evaluate(r, check_limits=False)
    D = curvature_from(system.group, data.A, data.dA)
    if coords is None:
        return D[:, k], data.metric
    Ad = system.group.Ad(system.group.inverse(coords.beta(r)))
    return np.einsum("pb,pbij->pij", Ad[:, k], D), data.metric  # the CCF is covariant


def plane_flux(D, M, basis):
    """Flux of D (P, n, n) through the planes of ``basis`` ((n, 2) or (P, n, 2)) per metric area, (P,)."""
    B = np.broadcast_to(basis, (len(D),) + np.shape(basis)[-2:])
    G = np.einsum("pia,pij,pjb->pab", B, M, B)
    return np.einsum("pi,pij,pj->p", B[..., 0], D, B[..., 1]) / np.sqrt(np.linalg.det(G))


def metric_whitened(D, M):
    """L^-1 D L^-T with M = L L^T, (P, n, n): D in metric-orthonormal coordinates."""
    L = np.linalg.cholesky(M)
    X = np.linalg.solve(L, D)
    return np.swapaxes(np.linalg.solve(L, np.swapaxes(X, -1, -2)), -1, -2)


def max_flux(D, M):
    """Largest flux of D per metric area through any 2-plane at each point, (P,)."""
    return np.linalg.svd(metric_whitened(D, M), compute_uv=False)[:, 0]


def max_flux_plane(D, M):
    """An orthonormal basis (n, 2) of the plane of maximal flux per metric area, for one point D, M (n, n)."""
    L = np.linalg.cholesky(M)
    u, _, vt = np.linalg.svd(metric_whitened(D[None], M[None])[0])
    W = np.linalg.solve(L.T, np.column_stack([u[:, 0], vt[0]]))  # back to shape coordinates
    return np.linalg.qr(W)[0]


@dc.dataclass
class SubspaceMaps:
    z1: np.ndarray  # (m,) grid axes in the plane
    z2: np.ndarray
    projected_ccf: np.ndarray  # (m, m) flux per metric area, direction k; NaN outside the limits
    capture_rate: np.ndarray  # (m, m) |flux| / largest flux; NaN outside the limits
    embedding: np.ndarray  # (m, m, 3)
    gait_plane: np.ndarray  # (T, 2) the gait projected into the plane
    gait_embedded: np.ndarray  # (T, 3)
    inside_limits: np.ndarray = None  # (m, m) bool: the grid shape is a valid shape
    projection_inside_limits: np.ndarray = None  # (T,) bool, for gait_plane
    capture_on_projection: np.ndarray = None  # (T,) at the projected gait; NaN outside the limits
    capture_at_gait: np.ndarray = None  # (T,) at the gait's own shapes, through planes parallel to U
    ccf_at_gait: np.ndarray = None  # (T,) projected CCF at the gait's own shapes
    reconstruction_metric: float = float("nan")  # PCA reconstruction measured in the cost metric
    grid_limit_excess: float = 0.0  # rad, largest excursion of the grid past the limits (shape or joint)
    projection_limit_excess: float = 0.0  # rad, the same for the projected gait
    subspace: Subspace = None  # the plane the maps are drawn in


def _flux_and_capture(system, r, basis, k, coords):
    D, M = curvature_and_metric(system, r, k, coords)
    flux = plane_flux(D, M, basis)
    return flux, np.abs(flux) / np.maximum(max_flux(D, M), 1e-300), M


def subspace_maps(system, gait, subspace: Subspace, k: int, grid: int = 25, margin: float = 0.3,
                  coords=None) -> SubspaceMaps:
    """Projected CCF, capture rate and Isomap embedding over a grid of the plane (NaN outside the limits)."""
    t = uniform_phases(GAIT_SAMPLES)
    r_gait = gait(t)
    zg = subspace.to_plane(r_gait)
    lo, hi = zg.min(axis=0), zg.max(axis=0)
    pad = margin * (hi - lo)
    z1, z2 = np.linspace(lo[0] - pad[0], hi[0] + pad[0], grid), np.linspace(lo[1] - pad[1], hi[1] + pad[1], grid)
    Z = np.stack(np.meshgrid(z1, z2, indexing="ij"), axis=-1).reshape(-1, 2)
    r_grid, r_proj = subspace.to_shape(Z), subspace.to_shape(zg)
    U = subspace.basis
    flux, capture, M = _flux_and_capture(system, r_grid, U, k, coords)
    inside = within_limits(system, r_grid)
    flux[~inside], capture[~inside] = np.nan, np.nan
    _, capture_proj, _ = _flux_and_capture(system, r_proj, U, k, coords)
    proj_inside = within_limits(system, r_proj)
    capture_proj[~proj_inside] = np.nan
    ccf_gait, capture_gait, M_gait = _flux_and_capture(system, r_gait, U, k, coords)
    G = np.einsum("ia,pij,jb->pab", U, M, U)  # pulled-back metric (P, 2, 2)
    emb = isometric_embedding(z1, z2, G.reshape(grid, grid, 2, 2))
    interp = RegularGridInterpolator((z1, z2), emb)
    e, u = subspace.residual(r_gait), r_gait - subspace.center
    recon_metric = 1.0 - np.sqrt(np.einsum("pi,pij,pj->", e, M_gait, e) / np.einsum("pi,pij,pj->", u, M_gait, u))
    return SubspaceMaps(z1, z2, flux.reshape(grid, grid), capture.reshape(grid, grid), emb, zg, interp(zg),
                        inside.reshape(grid, grid), proj_inside, capture_proj, capture_gait, ccf_gait,
                        float(recon_metric), limit_excess(system, r_grid), limit_excess(system, r_proj), subspace)


def isometric_embedding(z1, z2, G):
    """Isomap of a grid with metric G (m1, m2, 2, 2): 3-D points (m1, m2, 3)."""
    from sklearn.manifold import Isomap
    from sklearn.neighbors import sort_graph_by_row_values

    m1, m2 = len(z1), len(z2)
    idx = np.arange(m1 * m2).reshape(m1, m2)
    rows, cols, lengths = [], [], []
    # Grid neighbours in 16 directions: graph distances then overestimate
    # straight-line ones by at most ~1 %.
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2),
                   (3, 1), (1, 3), (3, -1), (1, -3), (3, 2), (2, 3), (3, -2), (2, -3)):
        for i in range(m1):
            for j in range(m2):
                a, b = i + di, j + dj
                if 0 <= a < m1 and 0 <= b < m2:
                    dz = np.array([z1[a] - z1[i], z2[b] - z2[j]])
                    Gm = 0.5 * (G[i, j] + G[a, b])
                    rows.append(idx[i, j])
                    cols.append(idx[a, b])
                    lengths.append(np.sqrt(dz @ Gm @ dz))
    graph = coo_matrix((lengths, (rows, cols)), shape=(m1 * m2, m1 * m2)).tocsr()
    graph = sort_graph_by_row_values(graph + graph.T, warn_when_not_sorted=False)
    # Isomap on the graph as given (every stored edge a neighbour): geodesic distances by shortest paths,
    # then classical scaling (dense eigensolver: deterministic).
    X = Isomap(n_neighbors=None, radius=np.inf, metric="precomputed", n_components=3,
               eigen_solver="dense").fit_transform(graph)
    return X.reshape(m1, m2, 3)


def enclosed_mask(z1, z2, polygon):
    """Grid points inside a closed polygon in the plane (even-odd rule)."""
    from matplotlib.path import Path

    Z = np.stack(np.meshgrid(z1, z2, indexing="ij"), axis=-1).reshape(-1, 2)
    return Path(polygon).contains_points(Z).reshape(len(z1), len(z2))


def _nanmean(x):
    return float(np.nanmean(x)) if np.isfinite(x).any() else float("nan")


def summary(maps: SubspaceMaps, subspace: Subspace) -> dict:
    """Numbers for the results table; statistics over plane points inside the limits only."""
    inside = enclosed_mask(maps.z1, maps.z2, maps.gait_plane)
    valid = maps.inside_limits
    ccf = np.abs(maps.projected_ccf)
    return {
        "pca_variance_fraction": subspace.fraction,
        "pca_amplitude_fraction": float(np.sqrt(subspace.fraction)),  # RMS |r_proj - c| / RMS |r - c|
        "pca_reconstruction": subspace.reconstruction,  # 1 - RMS |r - r_proj| / RMS |r - c|
        "pca_reconstruction_metric": maps.reconstruction_metric,  # the same in the cost metric
        "grid_outside_limits": float(1.0 - valid.mean()),
        "enclosed_outside_limits": float(1.0 - valid[inside].mean()) if inside.any() else float("nan"),
        "projection_outside_limits": float(1.0 - maps.projection_inside_limits.mean()),
        "projection_limit_excess_rad": maps.projection_limit_excess,  # shape-variable and joint limits
        "grid_limit_excess_rad": maps.grid_limit_excess,
        "capture_rate_min": float(np.nanmin(maps.capture_rate)) if valid.any() else float("nan"),
        "capture_rate_max": float(np.nanmax(maps.capture_rate)) if valid.any() else float("nan"),
        "capture_rate_enclosed": _nanmean(maps.capture_rate[inside]),
        "capture_rate_along_projection": _nanmean(maps.capture_on_projection),
        "capture_rate_at_gait": float(np.mean(maps.capture_at_gait)),
        "ccf_enclosed_over_grid": _nanmean(ccf[inside]) / _nanmean(ccf),
    }


def capture_readings(system, gait, subspace: Subspace, k: int, coords=None, t_points: int = 64,
                     s_points: int = 8) -> dict:
    """Readings of "captured flux over the largest attainable", all at valid shapes of the gait.

    Per point along the gait r(t) (phase means): ``pca_metric`` the PCA plane,
    metric areas (the definition of ``subspace_maps``); ``pca_euclidean`` the
    same with Euclidean areas (|u1^T D u2| / largest singular value of D);
    ``pca_over_global_max`` the PCA plane's flux over the largest attainable
    anywhere along the gait; ``pca_over_frobenius`` over the CCF's
    magnitude ``|L^-1 D L^-T|_F / sqrt(2)``; ``tangent_best`` the best plane
    that contains the gait's tangent (an upper bound for any surface the gait
    bounds). On the gait's own surface (the cone from the centroid whose
    integral is the cBVI): ``surface_local`` the metric-area-weighted mean of
    the local capture, and ``surface_integrated`` |flux of D_k through it|
    over the integral of the largest attainable flux per metric area.
    """
    from ..geometry.displacement import cone_quadrature

    t = uniform_phases(GAIT_SAMPLES)
    r, r_dot = gait(t), gait(t, 1)
    D, M = curvature_and_metric(system, r, k, coords)
    U = subspace.basis
    best = max_flux(D, M)
    flux = np.abs(plane_flux(D, M, U))
    Dt = metric_whitened(D, M)
    v = np.einsum("pji,pj->pi", np.linalg.cholesky(M), r_dot)  # L^T r_dot
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    Uc = U / np.linalg.norm(U, axis=0)
    e_flux = np.abs(np.einsum("i,pij,j->p", Uc[:, 0], D, Uc[:, 1])) / np.linalg.svd(D, compute_uv=False)[:, 0]
    out = {
        "pca_metric": float(np.mean(flux / best)),
        "pca_euclidean": float(np.mean(e_flux)),
        "pca_over_global_max": float(np.mean(flux) / best.max()),
        "pca_over_frobenius": float(np.mean(flux / (np.linalg.norm(Dt, axis=(1, 2)) / np.sqrt(2)))),
        "tangent_best": float(np.mean(np.linalg.norm(np.einsum("pij,pj->pi", Dt, v), axis=1) / best)),
    }
    s, w, u, v_dot, flat = cone_quadrature(gait, t_points, s_points)
    Dc, Mc = curvature_and_metric(system, flat, k, coords)
    n = gait.n
    # Surface element at (s, t): d/ds = u, d/dt = s r_dot; area s |u ^ r_dot|_M ds dt.
    basis = np.stack(np.broadcast_arrays(u[None], v_dot[None] * np.ones((s_points, 1, 1))), axis=-1).reshape(-1, n, 2)
    G = np.einsum("pia,pij,pjb->pab", basis, Mc, basis)
    area = (w * s)[:, None] * np.sqrt(np.linalg.det(G)).reshape(s_points, t_points)
    local = plane_flux(Dc, Mc, basis).reshape(s_points, t_points)
    best_c = max_flux(Dc, Mc).reshape(s_points, t_points)
    out["surface_local"] = float(np.sum(area * np.abs(local) / best_c) / np.sum(area))
    out["surface_integrated"] = float(abs(np.sum(area * local)) / np.sum(area * best_c))
    return out


def max_plane_comparison(system, subspace: Subspace, k: int, coords=None) -> dict:
    """The PCA plane against the plane of largest flux per metric area at the centroid.

    ``max_plane_overlap``: |det(U^T W)|, the product of the cosines of the
    principal angles (1 = the same plane, 0 = a direction of one is
    orthogonal to the other). ``max_plane_area_ratio``: metric area per
    unit shape area (rad^2) of the PCA plane over that of the best plane; a
    loop of equal metric cost in the best plane is sqrt(ratio) times wider.
    """
    D, M = curvature_and_metric(system, subspace.center[None], k, coords)
    W = max_flux_plane(D[0], M[0])
    U = subspace.basis

    def area(B):
        return np.sqrt(np.linalg.det(B.T @ M[0] @ B))

    return {"max_plane_overlap": float(abs(np.linalg.det(U.T @ W))), "max_plane_area_ratio": float(area(U) / area(W))}
