"""The range of every joint of the plant, as the shape moves it: ``q = q_nominal + S r``.

Every one-degree-of-freedom joint of the plant (the floating base aside)
has a range, read from the plant (``position_lower_limits`` and
``position_upper_limits``, the URDF's ``<limit lower upper>``). Through the
shape map its position is affine in the shape,

    q_j(r) = q0_j + G_j r,    G_j = S_q[j, :],  q0_j = q_nominal[j],

so its range is a pair of linear constraints on r. A joint is

- ``driven``: the first joint of a shape variable with gain 1 (its motor);
- ``coupled``: moved by the shape in any other way (Cassie's tarsus follows
  the knee through the achilles four-bar, ``ankle = 0.235772 - 0.988873
  knee``; a modal shape moves many joints at once);
- ``locked``: moved by no shape variable, held at its nominal position.

A driven joint's range is the shape variable's own box unless the system
file narrows it; a coupled joint's range is a constraint of its own, which
the optimiser imposes as linear rows (``rows_beyond``), the feasibility
check reports per joint (``margins``), and the shape check enforces. A
locked joint outside its range is an error of the system file.
"""

from __future__ import annotations

import dataclasses as dc
from typing import List, Optional

import numpy as np

# A joint's range counts as implied by the shape box when the box keeps the
# joint inside it to within this much [rad or m] (rounding of the limits).
IMPLIED_SLACK = 1e-9


@dc.dataclass(frozen=True)
class JointRange:
    """One joint of the plant: its range and how the shape moves it."""

    name: str
    kind: str  # "driven", "coupled" or "locked"
    position_index: int
    lower: float  # [rad] (revolute) or [m] (prismatic); -inf without a limit
    upper: float
    offset: float  # q0_j, the joint's position at r = 0
    gains: np.ndarray  # G_j (n,)
    unit: str  # "rad" or "m"

    @property
    def bounded(self) -> bool:
        return bool(np.isfinite(self.lower) or np.isfinite(self.upper))


class JointRanges:
    """The ranges of all 1-DOF joints of a finalized plant under the shape map ``q = q_nominal + S_q r``."""

    def __init__(self, plant, S_q: np.ndarray, q_nominal: np.ndarray, shape_joints: List[dict]):
        """``shape_joints``: each shape variable's ``{joint name: gain}`` in system-file order."""
        primary = {next(iter(joints)): k for k, joints in enumerate(shape_joints) if joints}
        self.joints: List[JointRange] = []
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            if joint.num_positions() != 1:
                continue  # welds (none) and the floating base (its own group)
            i = joint.position_start()
            gains = np.array(S_q[i], float)
            k = primary.get(joint.name())
            if not np.any(gains):
                kind = "locked"
            elif k is not None and gains[k] == 1.0 and np.count_nonzero(gains) == 1:
                kind = "driven"
            else:
                kind = "coupled"
            self.joints.append(JointRange(
                name=joint.name(), kind=kind, position_index=i, lower=float(joint.position_lower_limits()[0]),
                upper=float(joint.position_upper_limits()[0]), offset=float(q_nominal[i]), gains=gains,
                unit="m" if joint.type_name() == "prismatic" else "rad"))
        self.G = np.array([j.gains for j in self.joints]).reshape(len(self.joints), S_q.shape[1])
        self.offset = np.array([j.offset for j in self.joints], float)
        self.lower = np.array([j.lower for j in self.joints], float)
        self.upper = np.array([j.upper for j in self.joints], float)

    def __len__(self) -> int:
        return len(self.joints)

    @property
    def names(self) -> List[str]:
        return [j.name for j in self.joints]

    def positions(self, r) -> np.ndarray:
        """Joint positions q_j (M, J) at shapes r (M, n)."""
        return self.offset[None] + np.atleast_2d(np.asarray(r, float)) @ self.G.T

    def locked_outside(self) -> Optional[JointRange]:
        """The first locked joint whose nominal position is outside its range, or None."""
        for j in self.joints:
            if j.kind == "locked" and not j.lower <= j.offset <= j.upper:
                return j
        return None

    def excess(self, r) -> np.ndarray:
        """How far each joint is outside its range at each shape (M, J); <= 0 inside."""
        q = self.positions(r)
        with np.errstate(invalid="ignore"):
            return np.nan_to_num(np.maximum(self.lower[None] - q, q - self.upper[None]), nan=-np.inf)

    def margins(self, r, phases=None) -> List[dict]:
        """Per joint over the shapes r (M, n): its range, the least and largest position, and the margin.

        ``margin`` = min(q_min - lower, upper - q_max) (negative: outside), ``side`` the limit it is
        nearest, ``phase`` (if ``phases`` (M,) is given) where it comes nearest.
        """
        q = self.positions(r)
        out = []
        for col, j in enumerate(self.joints):
            lo_gap, hi_gap = q[:, col] - j.lower, j.upper - q[:, col]
            i_lo, i_hi = int(np.argmin(lo_gap)), int(np.argmin(hi_gap))
            side, at = ("lower", i_lo) if lo_gap[i_lo] <= hi_gap[i_hi] else ("upper", i_hi)
            margin = float(min(lo_gap[i_lo], hi_gap[i_hi]))
            out.append({"joint": j.name, "kind": j.kind, "unit": j.unit, "lower": _finite_or_none(j.lower),
                        "upper": _finite_or_none(j.upper),
                        "min": float(q[:, col].min()), "max": float(q[:, col].max()),
                        "margin": margin if np.isfinite(margin) else None, "side": side if np.isfinite(margin) else None,
                        "phase": None if phases is None else float(np.asarray(phases)[at])})
        return out

    def rows_beyond(self, shape_lower: np.ndarray, shape_upper: np.ndarray):
        """(joints, G (R, n), lower (R,), upper (R,)): the joints whose range the shape box does not imply,
        as linear constraints ``lower <= G r <= upper`` on the shape (R may be 0)."""
        keep = []
        for col, j in enumerate(self.joints):
            if j.kind == "locked" or not j.bounded:
                continue
            # The joint's reach over the box (interval arithmetic, exact for one variable).
            lo_r = np.where(j.gains > 0, shape_lower, shape_upper)
            hi_r = np.where(j.gains > 0, shape_upper, shape_lower)
            moving = j.gains != 0
            with np.errstate(invalid="ignore"):
                reach_lo = j.offset + float(np.sum(j.gains[moving] * lo_r[moving]))
                reach_hi = j.offset + float(np.sum(j.gains[moving] * hi_r[moving]))
            if not (reach_lo >= j.lower - IMPLIED_SLACK and reach_hi <= j.upper + IMPLIED_SLACK):
                keep.append(col)
        keep = np.array(keep, int)
        return ([self.joints[c] for c in keep], self.G[keep], self.lower[keep] - self.offset[keep],
                self.upper[keep] - self.offset[keep])


def _finite_or_none(value: float):
    """A limit for a report (JSON has no infinity): None where the joint has none."""
    return float(value) if np.isfinite(value) else None


def excursion_text(record: dict) -> str:
    """One line naming a joint outside its range, from a ``margins`` record:
    e.g. ``ankle_joint_left reaches 3.049 rad, above its upper limit 2.967 rad``."""
    unit = record["unit"]
    if record["side"] == "upper":
        return (f"{record['joint']} reaches {record['max']:.4g} {unit}, above its upper limit "
                f"{record['upper']:.4g} {unit}")
    return f"{record['joint']} reaches {record['min']:.4g} {unit}, below its lower limit {record['lower']:.4g} {unit}"
