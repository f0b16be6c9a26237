"""A gait's principal 2-D subspace: PCA, projected CCF, capture rate, isometric embedding.

- PCA: the gait's samples about their centroid c; the two leading
  directions U (n, 2) and the fraction of the gait's variance they keep.
- Projected CCF at p = c + U z: the flux of D(-A)_k through the subspace per
  unit metric area, ``u1^T D_k u2 / sqrt(det(U^T M U))``.
- Capture rate: that flux over the largest flux per metric area through any
  2-plane at p, i.e. the largest singular value of ``L^-1 D_k L^-T``
  (M = L L^T); it lies in [0, 1].
- Isometric embedding: Isomap of the subspace grid, with graph edges measured
  in the pulled-back cost metric U^T M U, so 3-D path lengths match the cost
  of moving through shape space (shortest paths, then classical scaling).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from scipy.interpolate import RegularGridInterpolator
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import shortest_path

from .locomotion_system import curvature_from


@dc.dataclass
class Subspace:
    center: np.ndarray  # (n,)
    basis: np.ndarray  # (n, 2), orthonormal columns
    fraction: float  # variance of the gait kept by the two directions

    def to_shape(self, z):
        return self.center + np.atleast_2d(z) @ self.basis.T

    def to_plane(self, r):
        return (np.atleast_2d(r) - self.center) @ self.basis


def principal_subspace(gait, samples: int = 256) -> Subspace:
    t = 2 * np.pi * np.arange(samples) / samples
    r = gait(t)
    c = r.mean(axis=0)
    _, sv, Vt = np.linalg.svd(r - c, full_matrices=False)
    fraction = float((sv[:2] ** 2).sum() / (sv**2).sum())
    return Subspace(c, Vt[:2].T, fraction)


@dc.dataclass
class SubspaceMaps:
    z1: np.ndarray  # (m,) grid axes in the plane
    z2: np.ndarray
    projected_ccf: np.ndarray  # (m, m) flux per metric area, direction k
    capture_rate: np.ndarray  # (m, m) in [0, 1]
    embedding: np.ndarray  # (m, m, 3)
    gait_plane: np.ndarray  # (T, 2) the gait projected into the plane
    gait_embedded: np.ndarray  # (T, 3)


def subspace_maps(system, gait, subspace: Subspace, k: int, grid: int = 25, margin: float = 0.3,
                  coords=None) -> SubspaceMaps:
    """Projected CCF, capture rate and Isomap embedding over a grid of the plane."""
    t = 2 * np.pi * np.arange(200) / 200
    zg = subspace.to_plane(gait(t))
    lo, hi = zg.min(axis=0), zg.max(axis=0)
    pad = margin * (hi - lo)
    z1, z2 = np.linspace(lo[0] - pad[0], hi[0] + pad[0], grid), np.linspace(lo[1] - pad[1], hi[1] + pad[1], grid)
    Z = np.stack(np.meshgrid(z1, z2, indexing="ij"), axis=-1).reshape(-1, 2)
    r = subspace.to_shape(Z)
    r = np.clip(r, system.shape_lower + 1e-9, system.shape_upper - 1e-9)
    data = system.evaluate(r)
    D = curvature_from(system.group, data.A, data.dA)[:, k]  # (P, n, n)
    if coords is not None:  # the CCF is covariant: D_new = Ad(beta^-1) D
        Ad = system.group.Ad(system.group.inverse(coords.beta(r)))
        D = np.einsum("pb,pbij->pij", Ad[:, k], curvature_from(system.group, data.A, data.dA))
    M = data.metric
    U = subspace.basis
    G = np.einsum("ia,pij,jb->pab", U, M, U)  # pulled-back metric (P, 2, 2)
    flux = np.einsum("i,pij,j->p", U[:, 0], D, U[:, 1]) / np.sqrt(np.linalg.det(G))
    L = np.linalg.cholesky(M)
    Linv = np.linalg.inv(L)
    Dt = np.einsum("pai,pij,pbj->pab", Linv, D, Linv)
    best = np.linalg.svd(Dt, compute_uv=False)[:, 0]
    capture = np.abs(flux) / np.maximum(best, 1e-300)
    emb = isometric_embedding(z1, z2, G.reshape(grid, grid, 2, 2))
    interp = RegularGridInterpolator((z1, z2), emb)
    return SubspaceMaps(z1, z2, flux.reshape(grid, grid), np.clip(capture, 0.0, 1.0).reshape(grid, grid),
                        emb, zg, interp(zg))


def isometric_embedding(z1, z2, G):
    """Isomap of a grid with metric G (m1, m2, 2, 2): 3-D points (m1, m2, 3)."""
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
    dist = shortest_path(graph, directed=False)
    # Classical scaling of the geodesic distances.
    n = len(dist)
    J = np.eye(n) - 1.0 / n
    B = -0.5 * J @ (dist**2) @ J
    w, V = np.linalg.eigh(B)
    order = np.argsort(w)[::-1][:3]
    X = V[:, order] * np.sqrt(np.maximum(w[order], 0.0))
    return X.reshape(m1, m2, 3)


def enclosed_mask(z1, z2, polygon):
    """Grid points inside a closed polygon in the plane (even-odd rule)."""
    from matplotlib.path import Path

    Z = np.stack(np.meshgrid(z1, z2, indexing="ij"), axis=-1).reshape(-1, 2)
    return Path(polygon).contains_points(Z).reshape(len(z1), len(z2))


def summary(maps: SubspaceMaps, subspace: Subspace) -> dict:
    """Numbers for the results table."""
    inside = enclosed_mask(maps.z1, maps.z2, maps.gait_plane)
    interp = RegularGridInterpolator((maps.z1, maps.z2), maps.capture_rate)
    return {
        "pca_fraction": subspace.fraction,  # of the variance
        "pca_amplitude_fraction": float(np.sqrt(subspace.fraction)),  # of the RMS amplitude
        "capture_rate_min": float(maps.capture_rate.min()),
        "capture_rate_max": float(maps.capture_rate.max()),
        "capture_rate_along_gait": float(interp(maps.gait_plane).mean()),
        "ccf_inside_over_grid": float(np.abs(maps.projected_ccf[inside]).mean() / np.abs(maps.projected_ccf).mean())
        if inside.any() else float("nan"),
    }
