"""Run a plan in a world, open loop or closed loop, and measure where the robot ends.

The world is any object with ``start(schedule)``, ``follow(schedule)``,
``advance_to(t)``, ``time``, ``commanded_shape()``, ``pose()`` (the body frame in the frame the
run started in) and ``finish()``: ``simulation.plan_execution.PlanarWorld``
is Drake's; a user's own simulator or robot fits the same calls.

Open loop runs the plan's schedule to its end. Closed loop measures the
pose after every gait cycle and re-plans the rest from there: while the
plan has cycles left, their factors are solved again for the goal as seen
from the measured pose (``planner.resolve_rest``); when none are left and
the robot is not yet within the tolerance, a new turn-go-turn plan for the
remaining error is made (a correction) and run the same way.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time
from typing import List, Optional

import numpy as np

from ..errors import UserError
from ..geometry.lie_groups import SE2
from .plan_model import Plan, pose_error
from .planner import PlanRequest, plan_to, resolve_rest, wrap

# Success: the final position within this fraction of the goal's distance and the heading within
# SUCCESS_HEADING [rad] (2 degrees).
SUCCESS_FRACTION = 0.02
SUCCESS_HEADING = math.radians(2.0)
# Closed loop stops correcting when both errors are within this share of the tolerance.
STOP_SHARE = 0.5
MAX_CORRECTIONS = 4
# A goal nearer than this [body lengths] is held to 2 % of this distance instead of its own (a pure turn
# still has a position tolerance).
NEAREST_DISTANCE = 0.25


def tolerance(goal: np.ndarray) -> tuple:
    """(position [length], heading [rad]) a run must end within."""
    d = float(np.hypot(goal[0, 2], goal[1, 2]))
    return SUCCESS_FRACTION * max(d, NEAREST_DISTANCE), SUCCESS_HEADING


@dc.dataclass
class Execution:
    mode: str  # "open loop" or "closed loop"
    final_pose: np.ndarray
    error: dict  # position, heading
    success: bool
    cost: float  # the cost of the shape path actually commanded
    cycles: int
    replans: int
    corrections: int
    duration: float  # [s] simulated
    wall_time: float  # [s]
    max_tracking_error: float
    poses: List[np.ndarray]  # measured after each cycle
    times: List[float]

    def row(self) -> dict:
        return {"mode": self.mode, "position_error": self.error["position"],
                "heading_error_deg": math.degrees(self.error["heading"]), "success": self.success,
                "cost": self.cost, "cycles": self.cycles, "replans": self.replans,
                "corrections": self.corrections, "simulated_s": self.duration, "wall_s": self.wall_time}


def _cycle_ends(plan: Plan, t0: float) -> List[float]:
    """The times at which each gait cycle of the plan ends (transitions are run with the next cycle)."""
    out, t = [], t0
    for p in plan.pieces:
        for _ in range(p.repeats):
            t += p.period
            if p.kind == "cycle":
                out.append(t)
    return out


def _first_cycle_cost(plan: Plan) -> float:
    """The cost of the plan's pieces up to the end of its first cycle (its lead-in transition included)."""
    total = 0.0
    for p, m in zip(plan.pieces, plan.motions):
        if p.kind == "cycle":
            return total + m.cost / p.repeats
        total += m.cost
    return total


def _run_next(plan: Plan, structure_left: list) -> list:
    """The structure left once the plan's first cycle is run."""
    left, done = [], False
    for b, f, n in structure_left:
        if not done and n > 0:
            left.append((b, f, n - 1))
            done = True
        else:
            left.append((b, f, n))
    return left


def _misses(plan: Plan, tol) -> bool:
    """The plan's own prediction misses its goal by more than STOP_SHARE of the tolerance."""
    e = pose_error(plan.final_pose, plan.goal)
    return e["position"] > STOP_SHARE * tol[0] or e["heading"] > STOP_SHARE * tol[1]


def _try_plan(system, prims, goal, shape, period, progress) -> Optional[Plan]:
    try:
        return plan_to(system, prims, PlanRequest(goal, start_shape=shape, period=period))
    except UserError as e:  # nothing reaches so small a remainder from here
        if progress:
            progress(f"    no new plan: {e}")
        return None


def execute(system, plan: Plan, world, prims=None, closed_loop: bool = False, progress=None) -> Execution:
    """Run ``plan`` in ``world`` (see the module's doc); ``prims`` are needed for corrections (closed loop)."""
    start = time.perf_counter()
    goal = plan.goal
    world.start(plan.schedule)
    if not closed_loop:
        poses, times = [], []
        for t in _cycle_ends(plan, 0.0):  # measured after every cycle, as the closed loop would
            world.advance_to(t)
            poses.append(world.pose())
            times.append(world.time)
        world.advance_to(plan.duration)
        g = world.pose()
        world.finish()
        err = pose_error(g, goal)
        tol = tolerance(goal)
        return Execution("open loop", g, err, err["position"] <= tol[0] and err["heading"] <= tol[1], plan.cost,
                         plan.cycles, 0, 0, world.time, time.perf_counter() - start, world.max_tracking_error,
                         poses, times)
    tol = tolerance(goal)
    current, structure = plan, list(plan.structure)
    cost, cycles, replans, corrections, fresh_plans = 0.0, 0, 0, 0, 0
    poses, times = [], []
    limit = 3 * plan.cycles + 20
    g = np.eye(3)
    while cycles < limit:
        cost += _first_cycle_cost(current)
        world.advance_to(_cycle_ends(current, world.time)[0])
        cycles += 1
        g = world.pose()
        poses.append(g)
        times.append(world.time)
        rest_goal = np.linalg.solve(g, goal)
        err = pose_error(g, goal)
        if err["position"] <= STOP_SHARE * tol[0] and err["heading"] <= STOP_SHARE * tol[1]:
            break
        structure = _run_next(current, structure)
        shape = world.commanded_shape()  # where the joints are asked to be now
        rest = None
        if any(n > 0 for _, _, n in structure):
            rest = resolve_rest(system, rest_goal, structure, shape, current.period)
            replans += 1
            if _misses(rest, tol) and prims is not None:
                # The rest can no longer reach the goal (the first turn is behind it): a new plan from here.
                fresh = _try_plan(system, prims, rest_goal, shape, current.period, progress)
                if fresh is not None:
                    rest, fresh_plans = fresh, fresh_plans + 1
        elif prims is not None and (corrections < MAX_CORRECTIONS or (
                err["position"] <= STOP_SHARE * tol[0] and corrections < 2 * MAX_CORRECTIONS)):
            # A heading alone may still be mended after MAX_CORRECTIONS: turning barely moves the body
            # (swimmer_3 under a drag ratio of 1.2 ended 0.002 from its goal but 2.9 degrees off).
            if err["position"] <= STOP_SHARE * tol[0]:  # only the heading is off: turn cycles alone
                turn = [(prims.best("theta"), wrap(SE2.to_coords(rest_goal)[2]) / prims.best("theta").step, 1)]
                rest = resolve_rest(system, rest_goal, turn, shape, current.period)
            else:
                rest = _try_plan(system, prims, rest_goal, shape, current.period, progress)
            corrections += 1
            if progress and rest is not None:
                progress(f"    correction {corrections}: {rest.cycles} cycles for the remaining "
                         f"{err['position']:.3g} and {math.degrees(err['heading']):.2f} deg")
        if rest is None:
            break
        current = rest
        structure = list(current.structure)
        world.follow(current.schedule_from(world.time))
    world.finish()
    err = pose_error(g, goal)
    return Execution("closed loop", g, err, err["position"] <= tol[0] and err["heading"] <= tol[1], cost, cycles,
                     replans + fresh_plans, corrections, world.time, time.perf_counter() - start, world.max_tracking_error,
                     poses, times)

