"""Reference gaits for any system: starting points for studies and optimisation.

The system file's ``reference_gait`` key declares the pattern (see
system_config.ReferenceGaitConfig):

- serpenoid: a travelling wave ``r_j = c_j + A cos(t + (j - 1) phi)``,
  phi = 2 pi / (n + 2). For n = 2 this is a clockwise circle, which swims
  towards +x.
- ellipse: two variables trace an ellipse about the centre, each amplitude
  a fraction of its half range; declared symmetry pairs fill in the
  followers (legged robots).
- harmonics: the first harmonic's cosine and sine amplitudes as given.

Without the key, chains (shape variables ``alpha_1..alpha_n``) take the
serpenoid about the straight shape with A = 1.5 * 3 / (n + 1), so every
chain bends about as much in total, and anything else an ellipse of half
its ranges in its first two variables (or first two symmetry leaders).

``scale`` in (0, 1] multiplies every amplitude.
"""

from __future__ import annotations

import numpy as np

from ..geometry.gait import Gait, symmetric
from ..mechanics.system_config import ReferenceGaitConfig

# Serpenoid amplitude of an undeclared chain with n joints: CHAIN_AMPLITUDE * 3 / (n + 1) [rad].
CHAIN_AMPLITUDE = 1.5
# Fraction of the half ranges of an undeclared system's ellipse.
ELLIPSE_FRACTION = 0.5


def _mid_and_half(system):
    lo, hi = system.shape_lower, system.shape_upper
    finite = np.isfinite(lo) & np.isfinite(hi)
    mid = np.where(finite, (lo + hi) / 2, 0.0)
    half = np.where(finite, (hi - lo) / 2, 1.0)
    return mid, np.minimum(half, 1.0)


def is_chain(system):
    return all(name == f"alpha_{j + 1}" for j, name in enumerate(system.shape_names))


def declared_reference(system) -> ReferenceGaitConfig:
    """The system file's reference gait, or the default for its kind."""
    ref = system.config.reference_gait
    if ref.pattern:
        return ref
    names = system.shape_names
    if is_chain(system):
        return ReferenceGaitConfig(pattern="serpenoid", amplitude=CHAIN_AMPLITUDE * 3.0 / (system.n + 1),
                                   center={name: 0.0 for name in names})
    return ReferenceGaitConfig(pattern="ellipse", amplitude=ELLIPSE_FRACTION, variables=_default_pair(system))


def _default_pair(system):
    """The ellipse's default variables: the first two symmetry leaders, else the first two variables."""
    names = system.shape_names
    leaders = [names[p.leader] for p in system.symmetry_pairs] or names
    return [leaders[0], leaders[min(1, len(leaders) - 1)]]


def reference_gait(system, scale: float = 1.0, order: int = 4) -> Gait:
    """The system's reference gait (first harmonic only) with amplitudes times ``scale``."""
    ref = declared_reference(system)
    n = system.n
    a = np.zeros((n, order))
    b = np.zeros((n, order))
    mid, half = _mid_and_half(system)
    index = {name: i for i, name in enumerate(system.shape_names)}
    center = mid.copy()
    for name, value in ref.center.items():
        center[index[name]] = value
    if ref.pattern == "serpenoid":
        phi = 2 * np.pi / (n + 2)
        amp = ref.amplitude * scale
        for j in range(n):
            a[j, 0], b[j, 0] = amp * np.cos(j * phi), -amp * np.sin(j * phi)
    elif ref.pattern == "ellipse":
        u, v = (index[name] for name in (ref.variables or _default_pair(system)))
        a[u, 0] = ref.amplitude * half[u] * scale
        b[v, 0] = ref.amplitude * half[v] * scale
    else:  # harmonics
        for name, value in ref.cos.items():
            a[index[name], 0] = value * scale
        for name, value in ref.sin.items():
            b[index[name], 0] = value * scale
    gait = Gait(system.name, center, a, b)
    return symmetric(gait, system.symmetry_pairs) if system.symmetry_pairs else gait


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
