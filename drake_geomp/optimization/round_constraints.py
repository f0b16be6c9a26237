"""The constraints of a round's program beyond its cost: sampled joint limits and extra constraint blocks.

A round's variables are y = z / scale (``gait_program.GaitRound``); both
kinds of constraint here are built for them and added to its
MathematicalProgram.

- ``SampledJointLimits``: linear rows over the gait sampled at
  ``quadrature.limit_samples`` phases, with a small margin so the gait stays inside
  between the samples: each shape variable within its box, and every joint
  of the plant the shape moves beyond what the box implies (a coupled joint)
  within its range (``mechanics.joint_ranges``). The program holds all rows
  (``solver.limit_rows="all"``) or those near a bound (an active set the round
  widens when a solution breaks a row it left out).
- ``ConstraintBlocks``: blocks from ``executable_constraints`` and
  ``singular_shapes`` (or any object with name, lower, upper,
  evaluate(z) -> (values, Jacobian dz), linear: a matrix or None, and
  unusable_below), their values cached per point.

Also the band of the other directions (``band_ratios``) and the half-turn
bound of SO(3) gaits.
"""

from __future__ import annotations

from typing import Callable, Iterator, Tuple

import numpy as np
from pydrake.autodiffutils import AutoDiffXd

from ..errors import SingularConnectionError
from ..geometry.gait import fourier_basis, uniform_phases

# Extra blocks whose breach makes a gait meaningless, not merely worse.
HARD_BLOCKS = ("singular shapes",)
# The largest net rotation per cycle an SO(3) gait may make [rad]: just short
# of half a turn, where the rotation vector (and so the efficiency and the
# band) stops being a smooth function of the gait.
HALF_TURN = 0.98 * np.pi
# Fraction of each joint range kept free at the sampled limit constraints.
LIMIT_MARGIN = 0.005
# With the active-set joint limits (``solver.limit_rows="active"``), a sampled
# row the solver holds from the start: its value within this fraction of the
# range from a bound.
LIMIT_ACTIVE_FRACTION = 0.25


def band_ratios(vector: np.ndarray, k: int) -> np.ndarray:
    """The other directions' displacement relative to the forward one, (2,)."""
    forward = vector[k] if abs(vector[k]) > 1e-12 else 1e-12
    return np.delete(vector, k) / forward


class SampledJointLimits:
    """The joint-limit rows of a round: on the coefficients c (to check a gait) and on the solver's y (to hold)."""

    def __init__(self, system, param, limit_samples: int, scale: np.ndarray):
        phases = uniform_phases(limit_samples)
        basis = param.basis(phases)  # (M, n, C): r at the sampled phases from all coefficients c
        # The same rows applied to c by their structure (r = F c_j per joint, then the coupled joints' G r):
        # what a check of every evaluation uses (the dense rows read (M (n + j), C) numbers each time).
        self._fourier = fourier_basis(phases, param.K)  # (M, 2K + 1)
        self._n = param.n
        self._last = None
        lower, upper = system.shape_lower, system.shape_upper
        _, G, joint_lo, joint_hi = system.joint_ranges.rows_beyond(lower, upper)
        rows = [basis.reshape(-1, basis.shape[2]), np.einsum("jn,mnc->mjc", G, basis).reshape(-1, basis.shape[2])]
        lo = np.concatenate([np.tile(lower, len(phases)), np.tile(joint_lo, len(phases))])
        hi = np.concatenate([np.tile(upper, len(phases)), np.tile(joint_hi, len(phases))])
        span = hi - lo
        margin = np.where(np.isfinite(span), LIMIT_MARGIN * span, 0.0)
        self.rows_full = np.vstack(rows)  # (R, C)
        self._G = G
        self.lo, self.hi = lo + margin, hi - margin
        self.span = np.where(np.isfinite(span), span, 1.0)
        bounded = np.isfinite(lo) | np.isfinite(hi)
        # The rows on y with a bound: those the program may hold.
        self.rows = (self.rows_full @ param.P * scale[None])[bounded]
        self.rows_lo, self.rows_hi = self.lo[bounded], self.hi[bounded]
        self.held = np.zeros(len(self.rows), bool)

    def all_rows(self) -> np.ndarray:
        return np.ones(len(self.rows), bool)

    def hold(self, prog, y, rows) -> int:
        """Add the rows ``rows`` (a mask) the program does not hold yet; how many."""
        new = rows & ~self.held
        if new.any():
            prog.AddLinearConstraint(self.rows[new], self.rows_lo[new], self.rows_hi[new], y)
            self.held |= new
        return int(new.sum())

    def breaks_unheld(self, y) -> np.ndarray:
        """All rows (a mask) when y breaks a row the program does not hold, else none."""
        values = self.rows @ y
        broken = ((values < self.rows_lo - 1e-9) | (values > self.rows_hi + 1e-9)) & ~self.held
        return np.full(len(values), bool(broken.any()))

    def near_bounds(self, y) -> np.ndarray:
        """The rows within LIMIT_ACTIVE_FRACTION of their range from a bound at y, or beyond it."""
        values = self.rows @ y
        span = np.where(np.isfinite(self.rows_hi - self.rows_lo), self.rows_hi - self.rows_lo, np.inf)
        return np.minimum(values - self.rows_lo, self.rows_hi - values) < LIMIT_ACTIVE_FRACTION * span

    def values(self, c) -> np.ndarray:
        """rows_full @ c, from the gait's samples (the last point's cached)."""
        if self._last is None or not np.array_equal(self._last[0], c):
            r = self._fourier @ np.asarray(c, float).reshape(self._n, -1).T  # (M, n)
            self._last = (np.array(c, float), np.concatenate([r.reshape(-1), (r @ self._G.T).reshape(-1)]))
        return self._last[1]

    def inside(self, c) -> bool:
        """The gait meets the rows (to the solver's feasibility tolerance)."""
        values = self.values(c)
        return bool(np.all(values >= self.lo - 1e-9) and np.all(values <= self.hi + 1e-9))

    def excess(self, c) -> float:
        """The largest breach of a row, per unit range (0 inside)."""
        values = self.values(c)
        return float(np.max(np.maximum(np.maximum(self.lo - values, values - self.hi), 0.0) / self.span, initial=0.0))


class ConstraintBlocks:
    """Extra constraint blocks of a round, each evaluated once per point (values and Jacobian cached)."""

    def __init__(self, blocks):
        self.blocks = list(blocks)
        self._cache = [None] * len(self.blocks)

    def add_to(self, prog, y, scale: np.ndarray, unpack: Callable) -> None:
        """Add every block to the program over y = z / scale; ``unpack(y_ad)`` gives z and dz/d(solver's)."""
        for i, block in enumerate(self.blocks):
            if block.linear is not None:
                prog.AddLinearConstraint(block.linear * scale[None], block.lower, block.upper, y)
            else:
                prog.AddConstraint(lambda z_ad, i=i: self._values(i, z_ad, unpack), block.lower, block.upper,
                                   y, description=block.name)

    def evaluate(self, i, z):
        """(values, Jacobian) of block i at z."""
        cached = self._cache[i]
        if cached is None or not np.array_equal(cached[0], z):
            cached = (z.copy(), *self.blocks[i].evaluate(z))
            self._cache[i] = cached
        return cached[1], cached[2]

    def _values(self, i, z_ad, unpack):
        z, dz = unpack(z_ad)
        values, jac = self.evaluate(i, z)
        if dz is None:
            return values
        grads = jac @ dz
        return np.array([AutoDiffXd(v, g) for v, g in zip(values, grads)])

    def check_walls(self, z) -> None:
        """Raise SingularConnectionError at a trial point that a block declares no gait (``unusable_below``)."""
        for i, block in enumerate(self.blocks):
            if block.unusable_below is None:
                continue
            values, _ = self.evaluate(i, z)
            if values.min() < block.unusable_below:
                raise SingularConnectionError(f"a trial gait too near the {block.name} ({values.min():.3g} of "
                                              f"{block.unusable_below:.3g} at the least)")

    def excesses(self, z) -> Iterator[Tuple[bool, float]]:
        """Per block in order: (hard, its largest relative breach at z); hard ones are HARD_BLOCKS."""
        for i, block in enumerate(self.blocks):
            values, _ = self.evaluate(i, z)
            scale = np.maximum(np.abs(np.where(np.isfinite(block.lower), block.lower, block.upper)), 1e-9)
            excess = float((np.maximum(np.maximum(block.lower - values, values - block.upper), 0.0) / scale).max(
                initial=0.0))
            yield block.name in HARD_BLOCKS, excess

    def hold(self, z) -> bool:
        """Every block holds at z (to the solver's feasibility tolerance)."""
        for i, block in enumerate(self.blocks):
            values, _ = self.evaluate(i, z)
            if np.any(values < block.lower - 1e-6) or np.any(values > block.upper + 1e-6):
                return False
        return True
