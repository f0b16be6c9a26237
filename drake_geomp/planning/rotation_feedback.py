"""Run a rotation plan in a world, open loop or closed loop, and measure the orientation it ends at.

The world is any object with ``start(schedule)``, ``follow(schedule)``,
``advance_to(t)``, ``time``, ``commanded_shape()``, ``rotation()`` (the
body frame in the frame the run started in), ``angular_momentum()`` (about
the centre of mass, in that frame) and ``finish()``:
``simulation.free_floating_world.FreeFloatingWorld`` is Drake's.

Open loop runs the schedule to the plan's time. Closed loop measures the
orientation and the angular momentum after every gait cycle and re-solves
the factors of the cycles left for the goal at the plan's time, from
there, with the measured momentum (``rotation_planner.resolve_rotation_rest``).
Once a segment has run all its cycles the rest has fewer factors than the
orientation has dimensions; when it misses the goal in its own prediction
by more than ``REPLAN_DEG`` and the primitives are given, a new plan of
three segments for the time left is made from there (within the robot's
limits and at the plan's own period or longer, or not at all; at most
``MAX_FRESH`` per run) and run instead. When every cycle is run and the
prediction from the measured state still misses by more than
``REPLAN_DEG``, a correction (a new plan from there, at most
``MAX_CORRECTIONS``) follows if it is made of cycles alone (gaits that
start at one shape, ``rotation_primitives.anchored_rotations``): within
the plan's time when it has one (in the time its last shape would be
held), else after it.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time
from typing import List

import numpy as np

from ..errors import UserError
from .drift_prediction import DriftPredictor
from .rotation_plan import RotationPlan, rotation_error
from .rotation_planner import RotationRequest, plan_rotation, resolve_rotation_rest

SUCCESS_DEG = 2.0  # a run succeeds when it ends within this angle of the goal
REPLAN_DEG = 0.1  # a rest that misses the goal by more than this in its own prediction is planned anew
MAX_FRESH = 2  # new plans per run at most while cycles are left
MAX_CORRECTIONS = 2  # plans for what is left once they are all run


@dc.dataclass
class RotationExecution:
    mode: str  # "open loop" or "closed loop"
    final_rotation: np.ndarray
    error_rad: float
    success: bool
    cost: float  # the commanded shape path's length in the cost metric
    cycles: int
    replans: int
    duration: float  # [s] simulated
    wall_time: float  # [s]
    max_tracking_error: float  # [rad]
    rotations: List[np.ndarray]  # measured after each cycle
    times: List[float]

    @property
    def error_deg(self) -> float:
        return math.degrees(self.error_rad)

    def row(self) -> dict:
        return {"mode": self.mode, "error_deg": self.error_deg, "success": self.success, "cost": self.cost,
                "cycles": self.cycles, "replans": self.replans, "simulated_s": self.duration,
                "wall_s": self.wall_time, "max_tracking_error_rad": self.max_tracking_error}


def _cycle_ends(plan: RotationPlan, t0: float) -> List[float]:
    out, t = [], t0
    for p in plan.pieces:
        for _ in range(p.repeats):
            t += p.period
            if p.kind == "cycle":
                out.append(t)
    return out


def _first_cycle_cost(plan: RotationPlan, predictor: DriftPredictor) -> float:
    total = 0.0
    for p in plan.pieces:
        total += predictor.samples(p.path).cost
        if p.kind == "cycle":
            return total
    return total


def _one_run(structure: list) -> list:
    """The structure left once its next cycle is run."""
    left, done = [], False
    for b, f, n in structure:
        if not done and n > 0:
            left.append((b, f, n - 1))
            done = True
        else:
            left.append((b, f, n))
    return left


def _fresh(system, prims, plan, R, pi, shape, time_left, predictor, progress):
    try:
        fresh = plan_rotation(system, prims, RotationRequest(plan.goal, momentum=pi, time=time_left, period=plan.period,
                                                             start_rotation=R, start_shape=shape, attempts=3),
                              predictor)
    except UserError as e:
        if progress:
            progress(f"    no new plan from here: {e}")
        return None
    if time_left is not None and fresh.period < plan.period * (1 - 1e-9):  # faster than the plan's cycles
        return None
    return fresh


def execute_rotation(system, plan: RotationPlan, world, closed_loop: bool = False,
                     predictor: DriftPredictor = None, prims=None, progress=None) -> RotationExecution:
    """Run ``plan`` in ``world`` (see the module's doc); ``prims`` (the primitives) allow new plans."""
    start = time.perf_counter()
    predictor = predictor or DriftPredictor(system, plan.momentum)
    world.start(plan.schedule)
    rotations, times = [], []
    current, structure, replans, cost, cycles, fresh_plans = plan, list(plan.structure), 0, 0.0, 0, 0
    if not closed_loop:
        for t in _cycle_ends(plan, 0.0):
            world.advance_to(t)
            rotations.append(world.rotation())
            times.append(world.time)
        cost, cycles = plan.cost, plan.cycles
    else:
        end, corrections = plan.until, 0
        while True:
            ends = _cycle_ends(current, world.time)
            if not ends:
                break
            cost += _first_cycle_cost(current, predictor)
            world.advance_to(ends[0])
            cycles += 1
            R, pi, shape = world.rotation(), world.angular_momentum(), world.commanded_shape()
            rotations.append(R)
            times.append(world.time)
            structure = _one_run(structure)
            left = end - world.time
            rest = resolve_rotation_rest(system, plan, structure, shape, R, pi, left, predictor)
            if rest is None:  # no cycle left: what the hold to the end would leave, corrected if it is too much
                miss = rotation_error(predictor.with_momentum(pi).hold(shape, left, R), plan.goal)
                if prims is None or corrections >= MAX_CORRECTIONS or math.degrees(miss) <= REPLAN_DEG:
                    break
                rest = _fresh(system, prims, plan, R, pi, shape, left if plan.timed else None, predictor, progress)
                corrections += 1
                # A transition between gaits turns the body by as much as the model's error makes of it,
                # more than a small correction mends: only corrections of cycles alone are run.
                if rest is None or any(p.kind == "transition" for p in rest.pieces):
                    break
                if not plan.timed:
                    end = world.time + rest.until
                if progress:
                    progress(f"    correction {corrections}: {rest.cycles} cycles for the {math.degrees(miss):.3f} "
                             "deg left")
            else:
                live = sum(1 for _, _, n in structure if n > 0)
                if (prims is not None and live < 3 and fresh_plans < MAX_FRESH
                        and math.degrees(rest.predicted_error) > REPLAN_DEG):
                    fresh = _fresh(system, prims, plan, R, pi, shape, left, predictor, progress)
                    fresh_plans += 1
                    if fresh is not None and fresh.predicted_error < rest.predicted_error:
                        rest = fresh
            replans += 1
            if progress:
                progress(f"    cycle {cycles} at {world.time:.3f} s: {rest.cycles} cycles left, re-solved to "
                         f"{rest.predicted_error:.2g} rad in their prediction")
            current, structure = rest, list(rest.structure)
            world.follow(current.schedule_from(world.time))
        plan_end = end
    world.advance_to(max(plan_end if closed_loop else plan.until, world.time))
    R = world.rotation()
    world.finish()
    err = rotation_error(R, plan.goal)
    return RotationExecution("closed loop" if closed_loop else "open loop", R, err, math.degrees(err) <= SUCCESS_DEG,
                             cost, cycles, replans, world.time, time.perf_counter() - start, world.max_tracking_error,
                             rotations, times)

