"""A fixed step: the net displacement one cycle of the gait must make.

A step is a group element given by some of its components: ``x=0.05`` (a
step along x), ``theta=0.2`` (a turn), ``x=0.05,theta=0.2`` (both: the body
ends 0.05 along the start frame's x with its heading turned by 0.2), or
``rot_y=0.3`` (a rotation vector for SO(3)). The planar components are the
group element's coordinates (x, y, theta), the free-floating ones its
rotation vector, exactly as the exact displacement is reported; the
components left out are held at 0 within the band, relative to the step's
size.

The fixed-step problem minimises the gait's cost (the path length in the
power metric, or E1^(1/4) for inertial systems: the efficiency's
denominator) with the exact displacement, measured in the gait's own
optimal coordinates, equal to the step. At the max-efficiency gait's own
step the optimum is that gait (its cost per step is the efficiency).
"""

from __future__ import annotations

import dataclasses as dc
import math
from typing import Dict

import numpy as np

from ..errors import UserError
from ..geometry.gait import Gait, uniform_phases

# The given components of the step must hold to this, relative to the step's size.
STEP_TOLERANCE = 1e-4


@dc.dataclass(frozen=True)
class StepGoal:
    target: np.ndarray  # (3,) the step's components; 0 where left out
    given: np.ndarray  # (3,) bool: the components the step names
    band: float  # components left out: |value| <= band * size
    labels: tuple  # the group's component names
    tolerance: float = STEP_TOLERANCE

    @property
    def size(self) -> float:
        """|step| over the given components (the scale of every residual)."""
        return float(np.linalg.norm(self.target[self.given]))

    @property
    def main(self) -> int:
        """The given component of largest magnitude: the direction the step moves in most."""
        return int(np.argmax(np.where(self.given, np.abs(self.target), -1.0)))

    def residuals(self, vector: np.ndarray) -> np.ndarray:
        """(3,): (vector - target) / size; held components are their value / size."""
        return (np.asarray(vector, float) - self.target) / self.size

    def bounds(self):
        """(lower, upper) of the residuals: the tolerance on given components, the band on held ones."""
        half = np.where(self.given, self.tolerance, self.band)
        return -half, half

    def excess(self, vector: np.ndarray, slack: float = 1.0) -> float:
        """The largest residual as a multiple of its bound widened by ``slack``, minus 1 (<= 0: met)."""
        _, hi = self.bounds()
        return float(np.max(np.abs(self.residuals(vector)) / (slack * hi)) - 1.0)

    def text(self) -> str:
        """The step as the command line writes it, e.g. 'x=0.05,theta=0.2'."""
        return ",".join(f"{self.labels[i]}={self.target[i]:.6g}" for i in range(3) if self.given[i])

    def scaled(self, factor: float) -> "StepGoal":
        return dc.replace(self, target=self.target * factor)


def step_goal(system, step: Dict[str, float], band: float) -> StepGoal:
    """The StepGoal of ``step`` (component name -> value) for ``system``; a clear error for a bad one."""
    from ..mechanics.system_config import COMPONENT_LABELS

    labels = tuple(COMPONENT_LABELS[system.config.group])
    target, given = np.zeros(3), np.zeros(3, bool)
    for name, value in step.items():
        if name not in labels:
            raise UserError(f"--step: {name!r} is not a component of {system.name}'s group {system.config.group}; "
                            f"use {', '.join(labels)} (e.g. --step {labels[0]}=0.05)")
        if not math.isfinite(value):
            raise UserError(f"--step: {name}={value} is not a finite number")
        target[labels.index(name)], given[labels.index(name)] = float(value), True
    if not given.any() or not np.any(target[given]):
        raise UserError(f"--step needs at least one nonzero component, e.g. --step {labels[0]}=0.05 (a gait that "
                        "makes no step at all costs nothing: keep still)")
    if not system.planar and np.linalg.norm(target) >= math.pi:
        raise UserError(f"--step: a rotation of {np.linalg.norm(target):.4g} rad is half a turn or more; a cycle's "
                        "rotation vector is below pi: split the turn over several cycles")
    return StepGoal(target, given, band, labels)


def parse_step(text: str) -> Dict[str, float]:
    """'x=0.05,theta=0.2' -> {'x': 0.05, 'theta': 0.2}; a clear error for anything else."""
    out: Dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        name, sep, value = part.partition("=")
        name = name.strip()
        try:
            if not sep:
                raise ValueError
            number = float(value)
        except ValueError:
            raise UserError(f"--step {text!r}: {part!r} is not NAME=VALUE; write e.g. --step x=0.05,theta=0.2") from None
        if name in out:
            raise UserError(f"--step {text!r}: {name} is given twice")
        out[name] = number
    if not out:
        raise UserError("--step is empty; write e.g. --step x=0.05")
    return out


def scaled_to_step(system, gait: Gait, goal: StepGoal, displacement: float) -> Gait:
    """The gait's oscillation scaled about its centre so that, to first order in the area it encloses
    (the displacement grows as the amplitude squared), its step along ``goal.main`` is the goal's;
    ``displacement`` is the gait's own step there. Kept within the shape box."""
    want = abs(goal.target[goal.main])
    if not (displacement and math.isfinite(displacement)):
        return gait
    factor = math.sqrt(want / abs(displacement))
    lo, hi = system.shape_lower, system.shape_upper
    r = gait(uniform_phases(256)) - gait.a0
    for f in (factor, *(factor * 0.9 ** i for i in range(1, 40))):  # the largest factor that stays inside
        moved = gait.a0 + f * r
        if np.all(moved >= lo) and np.all(moved <= hi):
            factor = f
            break
    return Gait(gait.system, gait.a0, factor * gait.a, factor * gait.b)
