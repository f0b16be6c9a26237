"""Whether a system can move in a direction at all, known before any optimisation.

Some directions are closed by the system's structure, whatever the gait:

- a connection with no component in the direction at any shape, and
  brackets that cannot make one (Cassie's reduced model: every joint axis
  parallel, so it can only pitch);
- a planar net turn that is the closed integral of a curl-free 1-form (a
  differential drive: the turn is proportional to the difference of the
  wheels' net rotations, zero on every closed loop of wheel angles);
- a declared symmetry that cancels the direction's first-order motion (the
  mirror symmetry of Cassie's legs, half a period apart, cancels roll and
  yaw; ``--no-symmetry`` frees them);
- a declared symmetry that ties the direction's net motion to the others'
  (the space snake's half-turn symmetry keeps every shape symmetric, so the
  chain only turns about the symmetry's axis; read in a body frame that
  turns with the middle joint, that axis has a roll component, at most
  tan(1.2 / 2) = 0.68 of its pitch, never the 100 times the band asks).

``direction_closed(system, k, pairs)`` samples random gaits of the
parametrization (a fixed seed, inside the joint limits), measures each
one's body-velocity integral (the first-order displacement) and exact net
displacement (6th-order Magnus), and returns why the direction is closed,
or None if some gait moves in it.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ..errors import GaitError, ShapeError, SingularConnectionError, UserError
from ..geometry.displacement import bvi, net_coords, sample_gait
from ..geometry.gait import Gait, symmetric
from ..mechanics.system_config import COMPONENT_LABELS

# Random gaits sampled, their order, and the integrator's steps.
SAMPLE_GAITS = 8
SAMPLE_ORDER = 2
SAMPLE_STEPS = 24
# A direction whose displacement is below this fraction of the largest one
# over all sampled gaits (round-off of the quadrature and the Magnus steps)
# does not move.
ZERO_MOTION = 1e-9
# With a declared symmetry, a direction whose first-order motion is below
# this share of the others' in every sampled gait, and at least
# SYMMETRY_CONTRAST times more without the symmetry, is cancelled by it
# (Cassie's mirror symmetry leaves 0.2-1.6 % of roll and yaw, from the
# model's small asymmetries): the 1 % band on the other directions could
# only be met by cancelling their first-order motion to 1e-4 or less.
SYMMETRY_CANCELS = 5e-2
SYMMETRY_CONTRAST = 30
# With a declared symmetry, a direction whose exact net motion stays below
# this fraction of what the band needs (1 / band times the others') in every
# sampled gait, and at least SYMMETRY_CONTRAST / 3 times more without the
# symmetry, is tied to the others by it. The exact motion is read, not the
# first-order one: a body-velocity integral in a frame that turns with the
# shape can show a direction the net motion never has (the space snake's
# roll: 109 times its other first-order motion, 0.43 of the exact).
SYMMETRY_TIES = 0.1


class DirectionClosed(UserError):
    """The system cannot move in the requested direction; the message says why and what would allow it."""


def _random_gaits(system, pairs, rng) -> list:
    """SAMPLE_GAITS random gaits inside the limits of the shape and of every joint it moves (a draw that
    leaves them is drawn again, up to a bound)."""
    lo, hi = system.shape_box
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    phases = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    gaits = []
    for _ in range(20 * SAMPLE_GAITS):
        a0 = mid + 0.3 * half * rng.uniform(-1, 1, system.n)
        a = 0.25 * half[:, None] * rng.uniform(-1, 1, (system.n, SAMPLE_ORDER))
        b = 0.25 * half[:, None] * rng.uniform(-1, 1, (system.n, SAMPLE_ORDER))
        gait = symmetric(Gait(system.name, a0, a, b), pairs) if pairs else Gait(system.name, a0, a, b)
        r = gait(phases)
        if np.any(r < system.shape_lower) or np.any(r > system.shape_upper) or np.any(system.joint_ranges.excess(r) > 0):
            continue
        gaits.append(gait)
        if len(gaits) == SAMPLE_GAITS:
            break
    return gaits


def sampled_motion(system, pairs: Sequence = (), seed: int = 0) -> tuple:
    """(first-order, exact) displacement of random gaits, each (G, 3): BVI and the Magnus net displacement."""
    rng = np.random.default_rng(seed)
    first, exact = [], []
    for gait in _random_gaits(system, pairs, rng):
        try:
            samples = sample_gait(system, gait, SAMPLE_STEPS)
        except (GaitError, SingularConnectionError, ShapeError):  # through a singular shape, or out of range between samples: skip it
            continue
        first.append(bvi(samples))
        exact.append(net_coords(system.group, samples)[1])
    return np.array(first).reshape(-1, 3), np.array(exact).reshape(-1, 3)


def direction_closed(system, k: int, pairs: Sequence = (), band: float = 1e-2) -> Optional[str]:
    """Why no gait (with the symmetry ``pairs``) can move the system in direction k; None if one can.

    ``band``: the other directions' largest allowed share of the forward motion.
    """
    first, exact = sampled_motion(system, pairs)
    if not len(first):
        return None
    scale = max(np.abs(first).max(), np.abs(exact).max(), 1e-300)
    name = COMPONENT_LABELS[system.config.group][k]
    if pairs:
        # The symmetry cancels the direction at first order when, with it, no
        # sampled gait moves in it beyond a trace of its other motion, while
        # without it the same system does.
        share = _share(first, k)
        free_first, free_exact = sampled_motion(system, ())
        free_share = _share(free_first, k) if len(free_first) else 0.0
        if share < SYMMETRY_CANCELS and free_share > SYMMETRY_CONTRAST * share:
            return (f"the symmetry its system file declares (key 'symmetry') cancels {name} at first order: with it, "
                    f"{name} is at most {share:.2g} of the other directions' motion over {len(first)} sampled gaits "
                    f"(the paired shape variables, half a period apart, undo each other's {name}), without it "
                    f"up to {free_share:.2g}. Optimise with --no-symmetry to free it")
        exact_share = _share(exact, k)
        free_exact_share = _share(free_exact, k) if len(free_exact) else 0.0
        if exact_share < SYMMETRY_TIES / band and free_exact_share > SYMMETRY_CONTRAST / 3 * exact_share:
            return (f"the symmetry its system file declares (key 'symmetry') ties {name} to the other directions: with "
                    f"it, the net {name} of {len(exact)} sampled gaits is at most {exact_share:.2g} times their "
                    f"other net motion (without it up to {free_exact_share:.2g}), and the band of {band:g} needs "
                    f"{1 / band:.3g} times. Optimise with --no-symmetry to free it")
    if np.abs(first[:, k]).max() > ZERO_MOTION * scale:
        return None  # it moves at first order
    if np.abs(exact[:, k]).max() > ZERO_MOTION * scale:
        return None  # second-order motion (brackets): a gait can still move in it
    A_row = _largest_connection_row(system, k)
    if system.planar and k == 2:
        return (f"its net turn over a cycle is the closed integral of a curl-free form of the shape velocities "
                f"(largest turn of {len(exact)} sampled gaits {np.abs(exact[:, k]).max():.2g} rad): every closed loop "
                "of shapes returns the body to its heading. A turn needs shapes that wind (e.g. wheel angles that "
                "keep turning), which a periodic gait cannot give")
    if A_row <= ZERO_MOTION:
        return (f"its local connection has no {name} component at any sampled shape (largest |A| in {name} "
                f"{A_row:.2g}), and the brackets of its other components make none: the joints cannot move it in "
                f"{name} (e.g. every joint axis parallel to another direction's)")
    return (f"no sampled gait moves it in {name} (largest {np.abs(exact[:, k]).max():.2g}, against "
            f"{scale:.2g} in its other directions)")


def _share(first, k: int) -> float:
    """The largest share of direction k in the sampled gaits' first-order motion: max |b_k| / max_j |b_j| per gait."""
    others = np.abs(np.delete(first, k, axis=1)).max(axis=1)
    return float(np.max(np.abs(first[:, k]) / np.maximum(others, 1e-300)))


def _largest_connection_row(system, k: int) -> float:
    """max |A_k| over random shapes in the box, relative to max |A|."""
    lo, hi = system.shape_box
    r = np.random.default_rng(1).uniform(lo, hi, (64, system.n))
    try:
        A = system.evaluate(r, derivatives=False, check_limits=False).A
    except SingularConnectionError:
        return 1.0
    return float(np.abs(A[:, k]).max() / max(np.abs(A).max(), 1e-300))


def check_direction_open(system, k: int, pairs: Sequence = (), direction: str = "", band: float = 1e-2) -> None:
    """Raise DirectionClosed naming the system, the direction and why, if no gait can move it there."""
    reason = direction_closed(system, k, pairs, band)
    if reason:
        label = direction or COMPONENT_LABELS[system.config.group][k]
        raise DirectionClosed(f"{system.name} cannot move in {label}: {reason}")
