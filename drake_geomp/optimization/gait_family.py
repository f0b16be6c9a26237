"""Gait families: the cheapest gait for each step along one component, followed by continuation.

A family is s -> c*(s), the fixed-step optimum (``step_goal``) for steps s
along one component of the group (x, theta, rot_y, ...), the others held at
0. It starts at the max-efficiency gait, whose own step s_opt it solves
again as a fixed step (the consistency check: the cost per step there is
the efficiency), then follows the steps down towards zero and up until the
first step no gait within the constraints makes (the largest reachable
step). Each member starts from its neighbour's gait, scaled to its step
(the displacement grows as the square of the loop's size).

The members run one after another under one stop request: Ctrl-C or the
time limit ends the family after the member being solved, which is kept.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time
from typing import Callable, List, Optional, Sequence

from ..geometry.gait import Gait
from .gait_optimization import SOLVED, GaitOptimizationOptions, GaitOptimizationResult, optimize_gait
from .interruption import INTERRUPTED, StopRequest

# Steps of a family relative to the max-efficiency gait's own step: towards
# zero about a factor sqrt(2) apart, and above it until the first step no
# gait reaches (a family's cost per step falls off on both sides). Above,
# the first steps are closer: a loop grown by a quarter in one go left the
# swimmer_3 family's branch for a costlier one (efficiency 0.102 at 1.25
# s_opt; grown by tenths, the branch holds 0.110 at 1.1 s_opt).
DOWN_STEPS = (0.7, 0.5, 0.35, 0.25, 0.18, 0.12, 0.08, 0.05)
UP_STEPS = (1.1, 1.2, 1.35, 1.5, 1.7, 1.9, 2.2, 2.5, 2.9, 3.3, 4.0, 5.0, 6.0, 8.0)
# How a member's rounds update the optimal coordinates, by the side of s_opt it lies on. Below s_opt
# the members re-solve them at every evaluation: a neighbour's gait is optimal in its own coordinates
# already, and a first round with them fixed only moves it off its own frame (members agree with the
# hybrid rounds to 4 or 5 digits with 1.2 to 23 times fewer evaluations). Above s_opt the loops grow
# and each way of updating them can leave the family's branch for a costlier one: re-solved at every
# evaluation, the swimmer_6 x member at 4 s_opt cost 4.458 against 2.368 with a first round with them
# fixed; with that round, the swimmer_3 x member at 1.35 s_opt cost 1.330 against 1.300 at 1.5 s_opt.
# So a member above s_opt is solved both ways from its neighbour and the cheaper solved one is kept.
DOWN_COORDINATES_UPDATE = ("evaluation",)
UP_COORDINATES_UPDATE = ("hybrid", "evaluation")
# A steering grid's steps, relative to the max-efficiency gait's.
GRID_STEPS = (0.5, 0.75, 1.0, 1.25, 1.5)


@dc.dataclass
class FamilyMember:
    step: float  # the step asked for, along the family's component
    result: GaitOptimizationResult
    seed: str  # which gait it started from
    wall_time_s: float
    # A steering grid's second component and its value (0: held at 0 within the band).
    steer_component: str = ""
    steer: float = 0.0
    # Evaluations of every solve of this member (one per way of updating the coordinates tried).
    evaluations: int = 0
    # How the kept solve updated the optimal coordinates ("evaluation" or "hybrid"), and how many ways were tried.
    coordinates_update: str = ""
    tried: int = 1

    @property
    def solved(self) -> bool:
        return self.result.outcome == SOLVED

    def row(self, component: str) -> dict:
        r = self.result
        steer = {"steer_component": self.steer_component, "steer": self.steer} if self.steer_component else {}
        return {"step": self.step, "component": component, **steer, "outcome": r.outcome,
                "cost": r.cost_exact, "efficiency": r.efficiency_exact,
                "cost_per_step": r.cost_exact / abs(self.step) if self.step else float("nan"),
                "evaluations": self.evaluations or r.evaluations, "time_s": round(self.wall_time_s, 2),
                "seed": self.seed, "coordinates_update": self.coordinates_update, "ways_tried": self.tried,
                "broken": "; ".join(v.message for v in r.violations)}


def _member_solver(system, component, options, say, stop, members, on_member, steer_component=""):
    """solve(step, seed, label, steer=0.0, update) -> FamilyMember: one fixed-step optimum, recorded and saved
    (``update``: the ways of updating the optimal coordinates to solve it with; the cheapest solved is kept)."""

    def solve(step: float, seed: Gait, label: str, steer: float = 0.0, update=DOWN_COORDINATES_UPDATE
              ) -> FamilyMember:
        start = time.perf_counter()
        goal = {component: float(step), **({steer_component: float(steer)} if steer else {})}
        best, evaluations = None, 0
        for mode in update:
            # The member's own request: its time limit ends it alone; the family's signals end it too.
            own = StopRequest(parent=stop) if stop is not None else None
            member_options = options.with_(step=goal, coordinates={"update": mode})
            result = optimize_gait(system, seed, options=member_options, progress=None, stop=own)
            evaluations += result.evaluations
            key = (result.outcome == SOLVED, -result.cost_exact if math.isfinite(result.cost_exact) else -math.inf)
            if best is None or key > best[0]:
                best = (key, result, mode)
            if result.outcome == INTERRUPTED:
                break
        _, result, mode = best
        tried = f", {mode} coordinate updates" + (f" (cheapest of {len(update)})" if len(update) > 1 else "")
        member = FamilyMember(float(step), result, label, time.perf_counter() - start, steer_component,
                              float(steer), evaluations, mode, len(update))
        where = f"{component} = {step:.6g}" + (f", {steer_component} = {steer:.6g}" if steer_component else "")
        say(f"  {where}: {result.outcome}, cost {result.cost_exact:.6g}, efficiency "
            f"{result.efficiency_exact:.6g} (own optimal coordinates), {evaluations} evaluations, "
            f"{member.wall_time_s:.1f} s{tried}")
        members.append(member)
        if on_member is not None:
            on_member(member)
        return member

    return solve


def stopped(member: FamilyMember) -> bool:
    """The member's run was stopped by a signal: the family stops there (a member that ran out of its
    time limit is one not solved: the family goes on)."""
    return member.result.outcome == INTERRUPTED


def follow_grid(system, optimum: Gait, component: str, s_opt: float, steer_component: str, steps: Sequence[float],
                steers: Sequence[float], options: GaitOptimizationOptions,
                progress: Optional[Callable[[str], None]] = print, stop: Optional[StopRequest] = None,
                on_member: Optional[Callable[[FamilyMember], None]] = None) -> List[FamilyMember]:
    """A steering family: the cheapest gait for every (step, steer) of the grid ``steps`` x ``steers``.

    The steer-0 column is followed along ``steps`` from the max-efficiency gait (nearest s_opt first,
    outwards); each row then from its steer-0 member outwards in both signs of the steer, each member
    started from its neighbour. A member out of reach ends its row on that side.
    """
    say = progress or (lambda _m: None)
    members: List[FamilyMember] = []
    solve = _member_solver(system, component, options, say, stop, members, on_member, steer_component)
    column = {}
    for branch, update in zip(split_steps(steps, s_opt), (DOWN_COORDINATES_UPDATE, UP_COORDINATES_UPDATE)):
        previous = optimum
        for step in branch:
            member = solve(step, previous, "column neighbour", update=update)
            if stopped(member):
                return members
            column[step] = member
            if member.solved:
                previous = member.result.gait
    if any(abs(s - s_opt) <= 1e-12 * abs(s_opt) for s in steps):
        member = solve(s_opt, optimum, "max-efficiency gait")
        if stopped(member):
            return members
        column[s_opt] = member
    signs = (sorted((v for v in steers if v > 0)), sorted((v for v in steers if v < 0), reverse=True))
    for step, start in sorted(column.items(), key=lambda kv: abs(kv[0])):
        for side in signs:
            previous = start
            for steer in side:
                if not previous.solved:
                    break
                update = UP_COORDINATES_UPDATE if abs(step) > abs(s_opt) else DOWN_COORDINATES_UPDATE
                member = solve(step, previous.result.gait, "row neighbour", steer, update)
                if stopped(member):
                    return members
                previous = member
    return members


def default_steps(s_opt: float) -> tuple:
    """(down, up): the steps below s_opt, largest first, and above it, smallest first."""
    return tuple(f * s_opt for f in DOWN_STEPS), tuple(f * s_opt for f in UP_STEPS)


def split_steps(steps: Sequence[float], s_opt: float) -> tuple:
    """Given steps (same sign as s_opt), as (down, up) branches from s_opt outwards."""
    same = [s for s in steps if s * s_opt > 0]
    down = sorted((s for s in same if abs(s) < abs(s_opt)), key=abs, reverse=True)
    up = sorted((s for s in same if abs(s) > abs(s_opt)), key=abs)
    return tuple(down), tuple(up)


def follow_family(system, optimum: Gait, component: str, s_opt: float, options: GaitOptimizationOptions,
                  steps: Optional[Sequence[float]] = None, progress: Optional[Callable[[str], None]] = print,
                  stop: Optional[StopRequest] = None,
                  on_member: Optional[Callable[[FamilyMember], None]] = None) -> List[FamilyMember]:
    """The family's members, s_opt first, then down, then up (until the first unreachable step).

    ``optimum``: the max-efficiency gait, whose step along ``component`` is
    ``s_opt``; ``steps``: the steps to solve (default: ``default_steps``);
    ``on_member``: called with each member as it is solved (to save it).
    """
    say = progress or (lambda _m: None)
    down, up = default_steps(s_opt) if steps is None else split_steps(steps, s_opt)
    members: List[FamilyMember] = []

    solve = _member_solver(system, component, options, say, stop, members, on_member)
    first = solve(s_opt, optimum, "max-efficiency gait")
    if stopped(first):
        return members
    for branch, name, update in ((down, "down", DOWN_COORDINATES_UPDATE), (up, "up", UP_COORDINATES_UPDATE)):
        previous = first
        for step in branch:
            seed = previous.result.gait if previous.result.gait is not None else optimum
            member = solve(step, seed, f"member {previous.step:.6g}", update=update)
            if stopped(member):
                return members
            if member.solved:
                previous = member
            elif name == "up":  # the first step out of reach ends the family above s_opt
                why = ("ran out of its time limit" if member.result.outcome == "time limit"
                       else f"is out of reach ({member.result.outcome})")
                say(f"  {component} = {step:.6g} {why}: the family ends at {previous.step:.6g}")
                break
    return members


def small_step_exponent(members: Sequence[FamilyMember]) -> Optional[float]:
    """The local slope d log(cost) / d log(step) between the two smallest solved members (None if fewer):
    near zero the theory gives 1/2 for a path-length cost (the step grows as the area the loop encloses,
    the cost as the loop's size) and 1/4 for E1^(1/4)."""
    slopes = local_slopes(members)
    return slopes[0][2] if slopes else None


def local_slopes(members: Sequence[FamilyMember]) -> List[tuple]:
    """(step_a, step_b, slope) of log cost against log step between consecutive solved members (of a
    steering grid, those with no steer)."""
    solved = sorted((m for m in members if m.solved and m.result.cost_exact > 0 and not m.steer),
                    key=lambda m: abs(m.step))
    return [(a.step, b.step, math.log(b.result.cost_exact / a.result.cost_exact) / math.log(abs(b.step / a.step)))
            for a, b in zip(solved, solved[1:])]
