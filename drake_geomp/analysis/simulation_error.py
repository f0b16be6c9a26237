"""The error of a simulation itself, so that a difference from a prediction is attributed to physics only beyond it.

Two estimates:

- **Step halving** (a fixed-step or discrete-time run): runs at steps
  h, h/2, h/4, ... of a method of order p give ``x(h) = x0 + c h^p + ...``.
  The observed order is ``p = log2(|x(h) - x(h/2)| / |x(h/2) - x(h/4)|)``,
  the error of the run at step h is ``|x(h) - x(h/2)| / (1 - 2^-p)`` (the
  last, smallest step's ``|x(h/2) - x(h)| / (2^p - 1)``), and Richardson's
  extrapolation ``x0 = x(h) + (x(h) - x(2h)) / (2^p - 1)`` removes the
  leading term; its own uncertainty is the change of x0 from one pair of
  steps to the next.
- **Tolerance tightening** (an error-controlled run): the distance of the
  run at the stated accuracy from one at a much tighter accuracy.

Distances between values are the caller's (``distance(a, b)``): the
Euclidean norm by default, the rotation angle between two rotation vectors
for SO(3) (``rotation_distance``).
"""

from __future__ import annotations

import dataclasses as dc
from typing import Callable, List, Optional, Sequence

import numpy as np

from ..geometry.lie_groups import SO3


def euclidean(a, b) -> float:
    return float(np.linalg.norm(np.asarray(a, float) - np.asarray(b, float)))


def rotation_distance(a, b) -> float:
    """The angle [rad] of the rotation between two rotation vectors (3,)."""
    Ra, Rb = SO3.exp(np.asarray(a, float)), SO3.exp(np.asarray(b, float))
    return float(np.linalg.norm(SO3.log(Ra.T @ Rb)))


@dc.dataclass
class StepHalving:
    steps: List[float]  # [s], each half the one before
    order: float  # observed order p (from the last three steps; 1 assumed with two)
    errors: List[float]  # error estimate of each run, in ``distance``'s units
    extrapolated: np.ndarray  # Richardson's x0 from the last two steps
    extrapolation_uncertainty: Optional[float]  # |x0(last two) - x0(the two before)|; None with two steps


def step_halving(values: Sequence, steps: Sequence[float],
                 distance: Callable[[object, object], float] = euclidean) -> StepHalving:
    """The error of each run from runs at steps halved one after the other (at least two)."""
    steps = [float(h) for h in steps]
    if len(steps) < 2 or any(not np.isclose(b, a / 2, rtol=1e-9) for a, b in zip(steps, steps[1:])):
        raise ValueError(f"step halving needs two or more steps, each half the one before; got {steps}")
    values = [np.asarray(v, float) for v in values]
    gaps = [distance(a, b) for a, b in zip(values, values[1:])]  # |x(h_i) - x(h_i+1)|
    if len(gaps) >= 2 and gaps[-1] > 0 and gaps[-2] > 0:
        order = float(np.log2(gaps[-2] / gaps[-1]))
    else:
        order = 1.0
    p = max(order, 0.5)  # a noisy observed order must not blow the estimates up
    errors = [g / (1 - 2.0 ** -p) for g in gaps] + [gaps[-1] / (2.0 ** p - 1)]

    def richardson(coarse, fine):
        return fine + (fine - coarse) / (2.0 ** p - 1)

    x0 = richardson(values[-2], values[-1])
    uncertainty = distance(x0, richardson(values[-3], values[-2])) if len(values) >= 3 else None
    return StepHalving(steps, order, errors, x0, uncertainty)


def attributed_to(difference: float, simulation_error: float) -> str:
    """``physics`` when a difference from the prediction exceeds the simulation's own error, else what it is."""
    return "physics" if difference > simulation_error else "within the simulation's error"
