"""Motion planning to random goals, run in Drake open and closed loop under model error.

For each system it draws ``goals`` random goal poses (seeded): a distance
between ``distance_range`` body lengths in a random direction, a random
final heading. Each goal is planned from the system's published gaits
(families and max-efficiency gaits under results/gaits; a kind with none
is optimised first, ``app.plan_runs``, and saved as
``computed_SYSTEM_KIND.json``), then run in the
Drake world (``simulation.plan_execution``) under a model error drawn for
that goal (drag ratio +-20 %, link masses +-10 %) which the planner does
not know: open loop, and closed loop (the pose measured after every cycle
and the rest of the plan re-solved from it, then corrections).

Success: the final position within 2 % of the goal's distance and the
heading within 2 degrees. The cost is the commanded shape path's length
in the power metric, against the straight-line bound (the distance times
the x family's least cost per step); the planning time is the wall time
of the first plan.

Writes ``motion_planning.csv/.md`` (one row per goal and mode),
``motion_planning_summary.csv/.md`` (per system and mode) and
``plan_SYSTEM.png`` (the first goal's plan and both runs).

    python studies/motion_planning.py --out out/motion_planning [--publish results]
"""

import dataclasses as dc
import math
import time
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import plan_primitives, study_main
from drake_geomp.files import path_in, write_provenance, write_table
from drake_geomp.mechanics import cached_system
from drake_geomp.planning import PlanRequest, anchored, execute, goal_pose, plan_to, published_sources, tolerance
from drake_geomp.simulation import ModelError, PlanarWorld
from drake_geomp.visualization import plot_plan

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_3", "swimmer_6"])
    goals: int = 20
    distance_range: List[float] = dc.field(default_factory=lambda: [0.5, 1.5])
    random_seed: int = 0
    drag_ratio_error: float = 0.2
    mass_error: float = 0.1
    results_folder: str = "results"


def draw_goals(config, rng):
    out = []
    lo, hi = config.distance_range
    for _ in range(config.goals):
        d, bearing, heading = rng.uniform(lo, hi), rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi)
        out.append((d * math.cos(bearing), d * math.sin(bearing), heading))
    return out


def summary_rows(rows):
    out = []
    keys = dict.fromkeys((r["system"], r["mode"]) for r in rows)
    for system, mode in keys:
        sel = [r for r in rows if r["system"] == system and r["mode"] == mode]
        pos = np.array([r["position_error_share"] for r in sel])
        head = np.array([r["heading_error_deg"] for r in sel])
        out.append({"system": system, "mode": mode, "goals": len(sel),
                    "success": sum(bool(r["success"]) for r in sel),
                    "median_position_error_share": float(np.median(pos)), "worst_position_error_share": float(pos.max()),
                    "median_heading_error_deg": float(np.median(head)), "worst_heading_error_deg": float(head.max()),
                    "median_cost_over_bound": float(np.median([r["cost_over_bound"] for r in sel])),
                    "median_cycles": float(np.median([r["cycles"] for r in sel])),
                    "median_replans": float(np.median([r["replans"] for r in sel])),
                    "median_planning_s": float(np.median([r["planning_s"] for r in sel])),
                    "median_run_wall_s": float(np.median([r["wall_s"] for r in sel]))})
    return out


def run(config: Config, output_dir: Path) -> List[dict]:
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    rng = np.random.default_rng(config.random_seed)
    start = time.perf_counter()
    rows: List[dict] = []
    for name in config.systems:
        system = cached_system(name)
        computed = {}
        prims = anchored(system, plan_primitives(system, {}, REPO / config.results_folder, print, computed))
        for kind, gait in computed.items():  # a kind with no published gait, optimised here: kept with the run
            gait.save(path_in(output_dir, f"computed_{name}_{kind}", ".json"))
        bound_rate = prims.least_cost_per_step("x")
        for i, goal in enumerate(draw_goals(config, rng)):
            error = ModelError.random(rng, len(system.W), config.drag_ratio_error, config.mass_error, 0.0)
            t0 = time.perf_counter()
            plan = plan_to(system, prims, PlanRequest(goal_pose(*goal)))
            planning = time.perf_counter() - t0
            d = math.hypot(goal[0], goal[1])
            runs = []
            for closed in (False, True):
                res = execute(system, plan, PlanarWorld(system, error), prims, closed_loop=closed)
                runs.append(res)
                rows.append({"system": name, "goal": i, "x": goal[0], "y": goal[1], "theta": goal[2],
                             "distance": d, "drag_ratio_factor": error.drag_ratio, **res.row(),
                             "position_error_share": res.error["position"] / d,
                             "position_tolerance": tolerance(plan.goal)[0],
                             "planned_cycles": plan.cycles, "planned_cost": plan.cost,
                             "cost_over_bound": res.cost / (d * bound_rate), "planning_s": planning,
                             "predicted_position_error": float(np.hypot(*(np.linalg.solve(plan.goal, plan.final_pose)[:2, 2])))})
                print(f"[{time.perf_counter() - start:7.1f}s] {name} goal {i} ({goal[0]:+.3f}, {goal[1]:+.3f}, "
                      f"{goal[2]:+.3f}) {res.mode}: error {res.error['position']:.4f} ({res.error['position'] / d:.2%}), "
                      f"{math.degrees(res.error['heading']):.2f} deg, {'success' if res.success else 'missed'}, "
                      f"{res.cycles} cycles, {res.replans} replans, cost {res.cost:.4g}", flush=True)
            if i == 0:
                plot_plan(system, plan, path_in(output_dir, f"plan_{name}", ".png"), runs,
                          title=f"{name}: goal 0 under model error (drag ratio x{error.drag_ratio:.3f})")
            write_table(output_dir, "motion_planning", rows)
            write_table(output_dir, "motion_planning_summary", summary_rows(rows))
    return rows


def inputs(config: Config) -> list:
    """The gaits the plans are made of (the published families and optima)."""
    out = []
    for name in config.systems:
        for paths in published_sources(cached_system(name), REPO / config.results_folder).values():
            out += paths
    return out


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/motion_planning", inputs=inputs)


if __name__ == "__main__":
    main()
