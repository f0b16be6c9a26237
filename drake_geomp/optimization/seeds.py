"""Seeds that know the geometry: starting gaits read off the constraint curvature of a direction.

A sysplotter user picks a first loop from the CCF plot: around the region
where the direction's curvature D(-A)_k keeps one sign, since the
displacement is (to first order) its integral over the enclosed area. This
module does the same for any n:

- n = 2: on a grid over the shape box, the connected region of one sign of
  D_k around its largest |D_k|; ellipses of two sizes fitted to that
  region's second moments (its centre and principal axes);
- n > 2: at the centre of the reference gait, the planes of largest flux
  of the 2-form D_k (the top singular pairs of the skew matrix, restricted
  to the gaits the declared symmetry allows); circles in the top three.

Each candidate is kept inside the joint limits (and away from singular
shapes), symmetrised as the system declares, oriented to move forwards,
and measured (exact displacement by the Magnus integrator over its cost);
``curvature_seeds`` returns them best first, and ``default_seeds`` them
beside the reference gait.
"""

from __future__ import annotations

from typing import List, Tuple

import numpy as np
from scipy import ndimage

from ..errors import GaitError, SingularConnectionError
from ..geometry.constraint_curvature import curvature_from
from ..geometry.displacement import efficiency, net_coords, sample_gait
from ..geometry.gait import Gait, symmetric
from .gait_library import reference_gait
from .singular_shapes import SINGULAR_DISTANCE, has_singular_shapes, typical_conditioning

GRID = 31
# Ellipse sizes as fractions of the one-sign region's extent (its 2-sigma ellipse).
REGION_FRACTIONS = (0.5, 0.8)
# Circle radius in a plane of largest flux, as a fraction of the room the joint limits leave.
PLANE_FRACTIONS = (0.5, 0.8)
PLANES = 3
# Centres tried for the planes of largest flux (n > 2).
CENTERS = 8
# Integrator steps when measuring a candidate.
MEASURE_STEPS = 16


def measured_efficiency(system, gait: Gait, k: int) -> float:
    """Efficiency of the gait in direction k (original frame, exact by Magnus), nan if it has none."""
    try:
        samples = sample_gait(system, gait, MEASURE_STEPS, derivatives=system.config.cost_metric == "inertia")
        _, x = net_coords(system.group, samples)
        return float(efficiency(system, float(x[k]), samples)["efficiency"])
    except (GaitError, SingularConnectionError):
        return float("nan")


def _usable(system, gait: Gait) -> bool:
    """Inside the joint limits (sampled finely; every joint the shape moves, coupled ones too) and away
    from singular shapes."""
    lo, hi = system.shape_lower, system.shape_upper
    r = gait(np.linspace(0, 2 * np.pi, 256, endpoint=False))
    if np.any(r < lo) or np.any(r > hi) or np.any(system.joint_ranges.excess(r) > 0):
        return False
    if has_singular_shapes(system):
        ratio, _ = system.pfaffian_conditioning(r)
        return bool(ratio.min() / typical_conditioning(system) >= 2 * SINGULAR_DISTANCE)
    return True


def _forward(system, gait: Gait, k: int) -> Tuple[float, Gait]:
    """(efficiency, gait) with the gait run the way that moves forwards in k."""
    eff = measured_efficiency(system, gait, k)
    if np.isfinite(eff) and eff < 0:
        return -eff, Gait(gait.system, gait.a0, gait.a, -gait.b)
    return eff, gait


def _fit_inside(system, center, u, v, radius) -> float:
    """The largest radius up to ``radius`` for which center + rho (u cos t + v sin t) stays inside the box."""
    lo, hi = system.shape_lower, system.shape_upper
    reach = np.sqrt(u**2 + v**2)  # how far each variable swings per unit radius
    room = np.minimum(center - lo, hi - center)
    with np.errstate(divide="ignore", invalid="ignore"):
        limit = np.where(reach > 1e-12, 0.98 * room / reach, np.inf)
    return float(max(min(radius, limit.min()), 0.0))


def _loop(system, center, u, v, radius, order) -> Gait:
    a = np.zeros((system.n, order))
    b = np.zeros((system.n, order))
    a[:, 0], b[:, 0] = radius * u, radius * v
    gait = Gait(system.name, np.asarray(center, float), a, b)
    return symmetric(gait, system.symmetry_pairs) if system.symmetry_pairs else gait


def _planar_candidates(system, k: int, order: int) -> List[Gait]:
    """n = 2: ellipses over the one-sign region of D_k around its peak."""
    lo, hi = system.shape_box
    axes = [np.linspace(l_, h_, GRID) for l_, h_ in zip(lo, hi)]
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    # The peaks of a kinematic system sit on its singular shapes (where the
    # grid may even meet them: the kinematic snake's r1 = r2 runs through its
    # diagonal): the curvature is read only at the grid points kept from them.
    keep = np.ones(len(mesh), bool)
    if has_singular_shapes(system):
        ratio, _ = system.pfaffian_conditioning(mesh)
        keep = ratio / typical_conditioning(system) >= 2 * SINGULAR_DISTANCE
    if not keep.any():
        return []
    try:
        data = system.evaluate(mesh[keep], check_limits=False)
    except SingularConnectionError:
        return []
    D = np.zeros(len(mesh))
    D[keep] = curvature_from(system.group, data.A, data.dA)[:, k, 0, 1]
    D = D.reshape(GRID, GRID)
    peak = np.unravel_index(np.argmax(np.abs(D)), D.shape)
    if D[peak] == 0:
        return []
    labels, _ = ndimage.label(np.sign(D) == np.sign(D[peak]))
    region = labels == labels[peak]
    points = mesh.reshape(GRID, GRID, 2)[region]
    weights = np.abs(D[region])
    center = np.average(points, axis=0, weights=weights)
    cov = np.cov(points.T, aweights=weights) + 1e-12 * np.eye(2)
    w, V = np.linalg.eigh(cov)
    out = []
    for fraction in REGION_FRACTIONS:
        u, v = V[:, 1] * 2 * np.sqrt(w[1]), V[:, 0] * 2 * np.sqrt(w[0])
        scale = _fit_inside(system, center, u, v, fraction)
        if scale > 0:
            out.append(_loop(system, center, u, v, scale, order))
    return out


def _symmetric_subspace(system) -> np.ndarray:
    """Orthonormal basis (n, m) of the first-harmonic amplitude vectors the declared symmetry allows."""
    pairs = system.symmetry_pairs
    if not pairs:
        return np.eye(system.n)
    cols = []
    followers = {p.follower for p in pairs}
    for i in range(system.n):
        if i in followers:
            continue
        col = np.zeros(system.n)
        col[i] = 1.0
        for p in pairs:
            if p.leader == i:
                # The follower's first harmonic is the leader's delayed by the shift, times the sign; for
                # the shipped half-period shifts that is -sign times the leader's.
                col[p.follower] = p.sign * np.cos(2 * np.pi * p.shift)
        cols.append(col / np.linalg.norm(col))
    return np.array(cols).T


def _plane_candidates(system, k: int, order: int) -> List[Gait]:
    """n > 2: circles in the planes of largest flux of D_k, about the reference gait's centre or a bent shape.

    At a symmetric shape (a straight chain) the curvature of some
    directions vanishes (a straight swimmer cannot start to turn), so
    centres are also drawn at random in the inner half of the box (fixed
    seed, symmetrised as declared), and the one of largest flux is kept.
    """
    lo, hi = system.shape_box
    half = (hi - lo) / 2
    reference = reference_gait(system).a0
    rng = np.random.default_rng(0)
    centers = [reference] + [reference + 0.4 * half * rng.uniform(-1, 1, system.n) for _ in range(CENTERS - 1)]
    if system.symmetry_pairs:
        centers = [symmetric(Gait(system.name, c, np.zeros((system.n, 1)), np.zeros((system.n, 1))),
                             system.symmetry_pairs).a0 for c in centers]
    centers = np.clip(np.array(centers), lo + 0.1 * half, hi - 0.1 * half)
    try:
        data = system.evaluate(centers, check_limits=False)
    except SingularConnectionError:
        return []
    Q = _symmetric_subspace(system)
    flux = curvature_from(system.group, data.A, data.dA)[:, k]  # (C, n, n), skew
    restricted = np.einsum("ia,cij,jb->cab", Q, flux, Q)
    best = int(np.argmax(np.linalg.norm(restricted, ord=2, axis=(1, 2))))
    center = centers[best]
    U, s, Vt = np.linalg.svd(restricted[best])
    out = []
    # A real skew matrix's singular values come in equal pairs, one pair per plane.
    for plane in range(min(PLANES, len(s) // 2)):
        u, v = Q @ U[:, 2 * plane], Q @ U[:, 2 * plane + 1]
        if s[2 * plane] <= 1e-12 * max(s[0], 1e-300):
            break
        for fraction in PLANE_FRACTIONS:
            rho = _fit_inside(system, center, u, v, fraction * float(np.min(half / np.maximum(
                np.sqrt(u**2 + v**2), 1e-12))))
            if rho > 0:
                out.append(_loop(system, center, u, v, rho, order))
    return out


def curvature_seeds(system, k: int, order: int = 4) -> List[Tuple[float, Gait]]:
    """(efficiency, gait) of the curvature-read candidates that are usable, best first."""
    candidates = _planar_candidates(system, k, order) if system.n == 2 else _plane_candidates(system, k, order)
    scored = []
    for gait in candidates:
        if not _usable(system, gait):
            continue
        eff, gait = _forward(system, gait, k)
        if np.isfinite(eff) and eff > 0:
            scored.append((eff, gait))
    return sorted(scored, key=lambda pair: -pair[0])


def default_seeds(system, k: int, fallback: Gait) -> List[Tuple[float, str, Gait]]:
    """The starts of a run, best first: (efficiency in the original frame, label, gait).

    The curvature seeds and ``fallback`` (e.g. the reference gait), each run
    forwards; the fallback is kept even if it does not move in k (then last).
    """
    seeds = [(eff, "curvature seed", gait) for eff, gait in curvature_seeds(system, k, fallback.order)]
    eff, gait = _forward(system, fallback, k)
    seeds.append((eff if np.isfinite(eff) else -np.inf, "reference gait", gait))
    distinct = []
    for seed in sorted(seeds, key=lambda seed: -seed[0]):
        c = seed[2].coefficients()
        if all(np.abs(c - other[2].coefficients()).max() > 1e-6 * max(np.abs(c).max(), 1.0) for other in distinct):
            distinct.append(seed)
    return distinct
