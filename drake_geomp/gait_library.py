"""Reference gaits for any system: starting points for studies and optimisation.

- chains (shape variables ``alpha_1..alpha_n``): a serpenoid travelling
  wave ``alpha_j = A cos(t + (j - 1) phi)``, phi = 2 pi / (n + 2), its
  amplitude scaled by 3 / (n + 1) so every chain bends about as much in
  total. For n = 2 this is a clockwise circle, which swims towards +x.
- systems with declared symmetry pairs (legged robots): the leaders' hip
  flexion and knee trace an ellipse about the mid-range, the followers
  copy them as the pairs say.
- anything else: a circle in the first two variables about mid-range.

``scale`` in (0, 1] sets the amplitude as a fraction of the largest one used
here (which stays inside the limits).
"""

from __future__ import annotations

import numpy as np

from .gait import Gait, symmetric


def _mid_and_half(system):
    lo, hi = system.shape_lower, system.shape_upper
    finite = np.isfinite(lo) & np.isfinite(hi)
    mid = np.where(finite, (lo + hi) / 2, 0.0)
    half = np.where(finite, (hi - lo) / 2, 1.0)
    return mid, np.minimum(half, 1.0)


def is_chain(system):
    return all(name == f"alpha_{j + 1}" for j, name in enumerate(system.shape_names))


def reference_gait(system, scale: float = 1.0, order: int = 4) -> Gait:
    """A reasonable gait for ``system`` at ``scale`` of the largest amplitude."""
    n = system.n
    a = np.zeros((n, order))
    b = np.zeros((n, order))
    mid, half = _mid_and_half(system)
    pairs = system.symmetry_pairs
    if system.name.startswith("kinematic_snake"):
        # Keep away from the straight and arc shapes where the wheels jam.
        center = np.zeros(n)
        center[0], center[-1] = 0.9, -0.6
        phi = 2 * np.pi / (n + 2)
        amp = 0.5 * scale
        for j in range(n):
            a[j, 0], b[j, 0] = amp * np.cos(j * phi), -amp * np.sin(j * phi)
        return Gait(system.name, center, a, b)
    if system.name.startswith("diff_drive"):
        # Outer wheels on a circle, the middle wheel at their mean rate (feasible).
        amp = 1.0 * scale
        a[0, 0], b[2, 0] = amp, amp
        a[1, 0], b[1, 0] = amp / 2, amp / 2
        return Gait(system.name, np.zeros(n), a, b)
    if is_chain(system):
        phi = 2 * np.pi / (n + 2)
        amp = 1.5 * 3.0 / (n + 1) * scale
        for j in range(n):
            a[j, 0], b[j, 0] = amp * np.cos(j * phi), -amp * np.sin(j * phi)
        return Gait(system.name, np.zeros(n), a, b)
    if pairs:
        leaders = [p.leader for p in pairs]
        center = mid.copy()
        # Joints locked in the reduced model stay at their home values.
        for i, name in enumerate(system.shape_names):
            if name.startswith("toe"):
                center[i] = -1.5968 if system.shape_lower[i] <= -1.5968 <= system.shape_upper[i] else mid[i]
            if name.startswith(("hip_abduction", "hip_rotation")):
                center[i] = 0.0
        moving = [i for i in leaders if system.shape_names[i].startswith(("hip_flexion", "knee"))] or leaders[:2]
        for k, i in enumerate(moving[:2]):
            amp = 0.6 * half[i] * scale
            if k == 0:
                a[i, 0] = amp
            else:
                b[i, 0] = amp
        return symmetric(Gait(system.name, center, a, b), pairs)
    a[0, 0], b[min(1, n - 1), 0] = 0.5 * half[0] * scale, 0.5 * half[min(1, n - 1)] * scale
    return Gait(system.name, mid, a, b)


def refine_chain_gait(gait: Gait, n_new: int, system_name: str) -> Gait:
    """Seed an (n_new + 1)-link chain with an (n + 1)-link chain's gait.

    When the new links subdivide the old ones, the old joints keep their
    angles and the new joints start straight (zero). Otherwise the bending
    is carried over as curvature: angle per unit length interpolated along
    the body (zero at the ends) and multiplied by the new link length.
    """
    n_old = gait.n
    N_old, N_new = n_old + 1, n_new + 1
    if N_new % N_old == 0:
        f = N_new // N_old
        return gait.embedded(system_name, n_new, [f * (j + 1) - 1 for j in range(n_old)])
    s_old = np.concatenate([[0.0], np.arange(1, N_old) / N_old, [1.0]])
    s_new = np.arange(1, N_new) / N_new
    scale = N_old / N_new

    def carry(coef):  # (n_old, K) -> (n_new, K): curvature interpolation per harmonic
        padded = np.vstack([np.zeros((1,) + coef.shape[1:]), coef, np.zeros((1,) + coef.shape[1:])])
        return np.stack([np.interp(s_new, s_old, padded[:, k]) for k in range(coef.shape[1])], axis=1) * scale

    a0 = carry(gait.a0[:, None])[:, 0]
    return Gait(system_name, a0, carry(gait.a), carry(gait.b))


def embed_reduced_gait(gait: Gait, reduced, full) -> Gait:
    """A reduced model's gait in the full model: the extra variables at the reduced model's locked values."""
    fill = np.zeros(full.n)
    for i, name in enumerate(full.shape_names):
        joint = full.plant.GetJointByName(next(iter(full.config.shape[i].joints)))
        fill[i] = reduced.q_nominal[joint.position_start()]
    index = [full.shape_names.index(name) for name in reduced.shape_names]
    return gait.embedded(full.name, full.n, index, fill=fill)
