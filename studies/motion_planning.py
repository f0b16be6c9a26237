"""Motion planning to random goals, run in Drake open and closed loop under model error.

For each system it draws ``goals`` random goal poses (seeded): a distance
between ``distance_range`` body lengths in a random direction, a random
final heading. Each goal is planned from the system's published gaits
(families and max-efficiency gaits under results/gaits; a kind with none
is optimised first, ``app.plan_runs``, and saved as
``computed_SYSTEM_KIND.json``), then run in the
Drake world (``simulation.plan_execution``) under a model error drawn for
that goal (drag ratio +-20 %, link masses +-10 %; for wheels, a rolling
resistance up to ``rolling_resistance`` of their lateral stiffness, 0 by
default: ``studies/wheel_sensitivity.py``) which the planner does not know: open loop, and closed loop (the pose measured after every cycle
and the rest of the plan re-solved from it, then corrections).

Success: the final position within 2 % of the goal's distance and the
heading within 2 degrees. The cost is the commanded shape path's length
in the power metric, against the straight-line bound (the distance times
the x family's least cost per step); the planning time is the wall time
of the first plan.

Each planar system draws its goals and model errors from its own generator
seeded with ``random_seed``. Its goals run as tasks on ``workers`` local
processes (or a Dask cluster, ``backend``; ``app.sweeps``), each finished
goal kept in ``tasks/`` at once: a stopped study run again into the same
folder with the same config goes on from there. The gaits a system has no
published one of are optimised first, in the study's own process, and read
by every task.

Writes ``motion_planning.csv/.md`` (one row per goal and mode),
``motion_planning_summary.csv/.md`` (per system and mode) and
``plan_SYSTEM.png`` (the first goal's plan and both runs).

Free-floating (SO(3)) systems (``cassie_full``, ``space_snake_20``) are
re-oriented instead: ``goals`` random goal orientations (a random axis, an
angle in ``rotation_range`` rad), each planned from the gaits about each
body axis (``app.plan_runs.rotation_primitives_for``) with the drift
prediction and the robot's limits checked on the schedule
(``planning.rotation_planner``), then run in the free-floating world
(``simulation.free_floating_world``) under link masses and inertias
+-10 % and, where the model has motors, motor torques off by
``torque_noise``, open and closed loop (orientation and angular momentum
measured after every cycle, the rest re-solved). Success: within 2
degrees. The cost against the bound: the turn's angle times the primitives'
least cost per radian. Writes ``motion_planning_SYSTEM.csv/.md``,
``motion_planning_SYSTEM_summary.csv/.md`` and ``plan_SYSTEM.png``.

The tumbling case (``tumbling_system``, e.g. cassie_full): the robot
falls turning at ``tumbling_angular_velocity`` [rad/s, body frame] and is
to reach the orientation ``tumbling_goal`` (a rotation vector in the frame
it starts in: upright, when it starts tilted by its inverse) at
``tumbling_time`` seconds; the plan (its limits along the schedule
included) is run open and closed loop under one model error. Writes
``motion_planning_tumbling.csv/.md`` and ``plan_tumbling_SYSTEM.png``.

Each free-floating system draws its goals from its own generator seeded
with ``random_seed``, so its rows are the same run alone or with others.
``studies/rotation_planning.py`` is this study with the free-floating
systems and the tumbling case as its defaults, published under its own
record (the planar run keeps ``motion_planning``'s).

    python studies/motion_planning.py --out out/motion_planning [--publish results]
"""

import dataclasses as dc
import hashlib
import json
import math
import time
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import ScriptTask, plan_primitives, rotation_primitives_for, run_sweep, study_main
from drake_geomp.errors import UserError
from drake_geomp.files import path_in, write_provenance, write_table
from drake_geomp.geometry import SO3
from drake_geomp.mechanics import cached_system
from drake_geomp.planning import (
    KINDS,
    DriftPredictor,
    PlanRequest,
    RotationRequest,
    anchored,
    execute,
    execute_rotation,
    goal_pose,
    plan_rotation,
    plan_to,
    published_rotation_sources,
    published_sources,
    rotation_error,
    tolerance,
)
from drake_geomp.simulation import FreeFloatingWorld, ModelError, PlanarWorld
from drake_geomp.visualization import plot_plan, plot_rotation_plan

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    # kinematic_snake_3 is not among them: its forward and turning gaits lie on the two sides of the shapes
    # where its axles meet, so every plan's transition between them crosses those shapes, and plan_to refuses
    # it (before that check, its plans missed by 88 % open loop, under no error that changes its motion).
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_12", "swimmer_6", "swimmer_3"])
    goals: int = 20
    distance_range: List[float] = dc.field(default_factory=lambda: [0.5, 1.5])
    random_seed: int = 0
    drag_ratio_error: float = 0.2
    mass_error: float = 0.1
    # Wheeled robots: each wheel's drag along itself, up to this share of its lateral stiffness (a wheel that
    # does not roll freely). Drag robots ignore it. 0 by default: the wheeled snake's max-efficiency gait runs
    # at the optimiser's distance from its singular shapes, where a little of it undoes the step
    # (studies/wheel_sensitivity.py: 46 % of it left at 1 %, 8 % at 5 %), so its runs here are under the
    # masses alone, which a kinematic robot's motion does not depend on.
    rolling_resistance: float = 0.0
    results_folder: str = "results"
    # SO(3) systems: the goal's angle [rad], and the motors' torque noise (a share of each torque).
    rotation_range: List[float] = dc.field(default_factory=lambda: [0.3, 1.0])
    torque_noise: float = 0.05
    # The tumbling case: "" for none, else an SO(3) system; its goal rotation vector [rad], its angular
    # velocity at the start [rad/s, body frame], the time of the goal [s], the model error's seed.
    tumbling_system: str = ""
    tumbling_goal: List[float] = dc.field(default_factory=lambda: [0.39, 1.47, 0.45])
    tumbling_angular_velocity: List[float] = dc.field(default_factory=lambda: [0.05, 0.2, 0.05])
    tumbling_time: float = 10.0
    tumbling_seed: int = 1
    # Where the planar goals run: local processes or a Dask cluster (``app.sweeps``).
    backend: str = "processes"
    workers: int = 2
    scheduler: str = ""  # a Dask scheduler address; empty starts a LocalCluster


def is_rotation(system) -> bool:
    return system.config.group == "SO3"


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


def draw_rotations(config, rng):
    lo, hi = config.rotation_range
    out = []
    for _ in range(config.goals):
        axis = rng.standard_normal(3)
        out.append(axis / np.linalg.norm(axis) * rng.uniform(lo, hi))
    return out


def rotation_summary_rows(rows):
    out = []
    for system, mode in dict.fromkeys((r["system"], r["mode"]) for r in rows):
        sel = [r for r in rows if r["system"] == system and r["mode"] == mode]
        ran = [r for r in sel if r["mode"] != "refused"]
        err = np.array([r["error_deg"] for r in ran]) if ran else np.array([np.nan])
        out.append({"system": system, "mode": mode, "goals": len(sel), "success": sum(bool(r["success"]) for r in sel),
                    "median_error_deg": float(np.median(err)), "worst_error_deg": float(err.max()),
                    "median_cost_over_bound": float(np.median([r["cost_over_bound"] for r in ran])) if ran else None,
                    "median_cycles": float(np.median([r["cycles"] for r in ran])) if ran else None,
                    "median_replans": float(np.median([r["replans"] for r in ran])) if ran else None,
                    "median_planning_s": float(np.median([r["planning_s"] for r in sel])),
                    "median_run_wall_s": float(np.median([r["wall_s"] for r in ran])) if ran else None})
    return out


def run_rotations(config, system, rng, output_dir, rows, start):
    """The SO(3) system's goals (see the module's doc): its rows into ``rows``, its tables rewritten after each goal."""
    computed = {}
    prims = rotation_primitives_for(system, {}, REPO / config.results_folder, print, computed)
    for axis, gait in computed.items():
        gait.save(path_in(output_dir, f"computed_{system.name}_{axis}", ".json"))
    rate = min(p.cost / p.step for p in prims.all())
    for i, rv in enumerate(draw_rotations(config, rng)):
        error = ModelError.random(rng, len(system.W), 0.0, config.mass_error, 0.0)
        noise = config.torque_noise if motors_of(system) else 0.0
        base = {"system": system.name, "goal": i, "rot_x": rv[0], "rot_y": rv[1], "rot_z": rv[2],
                "angle": float(np.linalg.norm(rv)), "torque_noise": noise}
        t0 = time.perf_counter()
        try:
            plan = plan_rotation(system, prims, RotationRequest(SO3.exp(rv)))
        except UserError as e:
            rows.append({**base, "mode": "refused", "success": False, "planning_s": time.perf_counter() - t0,
                         "reason": str(e)})
            print(f"[{time.perf_counter() - start:7.1f}s] {system.name} goal {i} refused: {e}", flush=True)
            continue
        planning = time.perf_counter() - t0
        runs = []
        for closed in (False, True):
            res = execute_rotation(system, plan, FreeFloatingWorld(system, error, torque_noise=noise, noise_seed=i),
                                   closed_loop=closed, prims=prims)
            runs.append(res)
            rows.append({**base, **res.row(), "planned_cycles": plan.cycles, "period_s": plan.period,
                         "planned_cost": plan.cost, "cost_over_bound": res.cost / (base["angle"] * rate),
                         "planning_s": planning, "predicted_error_rad": plan.predicted_error,
                         "limits_hold": plan.limits["holds"], "reason": ""})
            print(f"[{time.perf_counter() - start:7.1f}s] {system.name} goal {i} ({base['angle']:.3f} rad) {res.mode}: "
                  f"{res.error_deg:.3f} deg, {'success' if res.success else 'missed'}, {res.cycles} cycles, "
                  f"{res.replans} replans, planned in {planning:.1f} s", flush=True)
        if i == 0:
            plot_rotation_plan(system, plan, path_in(output_dir, f"plan_{system.name}", ".png"), runs,
                               title=f"{system.name}: goal 0 under model error (masses and inertias +-10 %"
                                     f"{', torque noise 5 %' if noise else ''})")
        write_table(output_dir, f"motion_planning_{system.name}", rows)
        write_table(output_dir, f"motion_planning_{system.name}_summary", rotation_summary_rows(rows))


def motors_of(system) -> bool:
    return bool(np.isfinite([system.plant.get_joint_actuator(k).effort_limit()
                             for k in system.plant.GetJointActuatorIndices()]).any())


def run_tumbling(config, output_dir, start) -> List[dict]:
    """The tumbling case (see the module's doc): one row per mode, the plan's limits with each."""
    system = cached_system(config.tumbling_system)
    prims = rotation_primitives_for(system, {}, REPO / config.results_folder, print, {})
    omega = np.array(config.tumbling_angular_velocity, float)
    t0 = time.perf_counter()
    plan = plan_rotation(system, prims, RotationRequest(SO3.exp(np.array(config.tumbling_goal, float)),
                                                        angular_velocity=omega, time=config.tumbling_time))
    planning = time.perf_counter() - t0
    rng = np.random.default_rng(config.tumbling_seed)
    error = ModelError.random(rng, len(system.W), 0.0, config.mass_error, 0.0)
    noise = config.torque_noise if motors_of(system) else 0.0
    drift = DriftPredictor(system, plan.momentum).hold(plan.start_shape, plan.until, np.eye(3))
    lim = plan.limits
    rows, runs = [], []
    for closed in (False, True):
        res = execute_rotation(system, plan, FreeFloatingWorld(system, error, omega, torque_noise=noise,
                                                               noise_seed=config.tumbling_seed),
                               closed_loop=closed, prims=prims)
        runs.append(res)
        rows.append({"system": system.name, "goal": " ".join(f"{v:.4g}" for v in config.tumbling_goal),
                     "angular_velocity": " ".join(f"{v:.4g}" for v in omega), "time_s": plan.until,
                     "momentum_norm": float(np.linalg.norm(plan.momentum)),
                     "drift_alone_error_deg": float(np.degrees(rotation_error(drift, plan.goal))),
                     "cycles": plan.cycles, "period_s": plan.period, "hold_s": plan.hold,
                     "predicted_error_rad": plan.predicted_error, "planning_s": planning,
                     "limits_hold": lim["holds"], "torque_ratio": lim["torque_ratio"], "speed_ratio": lim["speed_ratio"],
                     "joint_range_margin_rad": lim["joint_range_margin_rad"], "min_distance_m": lim["min_distance_m"],
                     "torque_noise": noise, **res.row()})
        print(f"[{time.perf_counter() - start:7.1f}s] tumbling {system.name} {res.mode}: {res.error_deg:.3f} deg, "
              f"{res.replans} replans", flush=True)
    plot_rotation_plan(system, plan, path_in(output_dir, f"plan_tumbling_{system.name}", ".png"), runs,
                       title=f"{system.name} tumbling at {np.round(omega, 3).tolist()} rad/s, to the goal at "
                             f"{plan.until:g} s (masses and inertias +-10 %{', torque noise 5 %' if noise else ''})")
    write_table(output_dir, "motion_planning_tumbling", rows)
    return rows


def run(config: Config, output_dir: Path) -> List[dict]:
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    start = time.perf_counter()
    rows: List[dict] = []
    rotation_rows: List[dict] = []
    planar: List[str] = []
    if config.tumbling_system:
        rotation_rows += run_tumbling(config, output_dir, start)
    for name in config.systems:
        system = cached_system(name)
        if is_rotation(system):
            mine: List[dict] = []
            # Each free-floating system draws its goals and errors from its own generator of the seed: its
            # run is the same alone or beside others.
            run_rotations(config, system, np.random.default_rng(config.random_seed), output_dir, mine, start)
            rotation_rows += mine
            continue
        computed = {}
        plan_primitives(system, computed_files(system, output_dir), REPO / config.results_folder, print, computed)
        for kind, gait in computed.items():  # a kind with no published gait, optimised here: kept with the run
            gait.save(path_in(output_dir, f"computed_{name}_{kind}", ".json"))
        planar.append(name)
    if planar:
        task = ScriptTask(str(Path(__file__).resolve()), "planar_goal",
                          (("out", str(output_dir)), ("config", dc.asdict(config))))
        # A finished goal is reused by a rerun into the same folder only if it was run with the same setup.
        setup = config_fingerprint(config)
        tasks = [{"system": name, "goal": i, "setup": setup} for name in planar for i in range(config.goals)]
        done = run_sweep(task, tasks, output_dir, config.backend, config.workers, config.scheduler or None)
        rows = [row for record in done for row in record["rows"]]
        write_table(output_dir, "motion_planning", rows)
        write_table(output_dir, "motion_planning_summary", summary_rows(rows))
    return rows + rotation_rows


def config_fingerprint(config: Config) -> str:
    """A short digest of every field that changes a goal's run: not where the tasks run, nor which other
    systems the study runs (each system draws its goals and errors from its own generator of the seed)."""
    fields = {k: v for k, v in dc.asdict(config).items() if k not in ("backend", "workers", "scheduler", "systems")}
    return hashlib.sha256(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:12]


def planar_draws(config: Config):
    """The goals and model errors of a planar system, from its own generator of the seed."""
    rng = np.random.default_rng(config.random_seed)
    goals = draw_goals(config, rng)
    return goals, rng


_PRIMITIVES: dict = {}  # (system, run folder) -> its primitives, loaded once per worker process


def planar_primitives(system, config: Config, out: Path):
    """The primitives every goal of ``system`` plans with: the published gaits, and those the study
    optimised first (``computed_SYSTEM_KIND.json`` in its folder)."""
    key = (system.name, str(out))
    if key not in _PRIMITIVES:
        _PRIMITIVES[key] = anchored(system, plan_primitives(system, computed_files(system, out),
                                                            REPO / config.results_folder, print, {}))
    return _PRIMITIVES[key]


def computed_files(system, out: Path) -> dict:
    """kind -> [file] of the gaits this run optimised for ``system`` (none yet: {})."""
    return {kind: [p] for kind in KINDS if (p := path_in(out, f"computed_{system.name}_{kind}", ".json")).is_file()}


def planar_goal(task) -> dict:
    """A sweep task: goal ``goal`` of planar system ``system``, planned and run open and closed loop."""
    config, out, name, i = Config(**task["config"]), Path(task["out"]), task["system"], task["goal"]
    system = cached_system(name)
    prims = planar_primitives(system, config, out)
    goals, rng = planar_draws(config)
    errors = [ModelError.random(rng, len(system.W), config.drag_ratio_error, config.mass_error,
                                config.rolling_resistance) for _ in goals]
    goal, error = goals[i], errors[i]
    t0 = time.perf_counter()
    plan = plan_to(system, prims, PlanRequest(goal_pose(*goal)))
    planning = time.perf_counter() - t0
    d = math.hypot(goal[0], goal[1])
    bound_rate = prims.least_cost_per_step("x")
    runs, rows = [], []
    for closed in (False, True):
        res = execute(system, plan, PlanarWorld(system, error), prims, closed_loop=closed)
        runs.append(res)
        rows.append({"system": name, "goal": i, "x": goal[0], "y": goal[1], "theta": goal[2],
                     "distance": d, "drag_ratio_factor": error.drag_ratio,
                     "rolling_resistance": error.rolling_resistance, **res.row(),
                     "position_error_share": res.error["position"] / d,
                     "position_tolerance": tolerance(plan.goal)[0],
                     "planned_cycles": plan.cycles, "planned_cost": plan.cost,
                     "cost_over_bound": res.cost / (d * bound_rate), "planning_s": planning,
                     "predicted_position_error": float(np.hypot(*(np.linalg.solve(plan.goal, plan.final_pose)[:2, 2])))})
        print(f"{name} goal {i} ({goal[0]:+.3f}, {goal[1]:+.3f}, {goal[2]:+.3f}) {res.mode}: error "
              f"{res.error['position']:.4f} ({res.error['position'] / d:.2%}), "
              f"{math.degrees(res.error['heading']):.2f} deg, {'success' if res.success else 'missed'}, "
              f"{res.cycles} cycles, {res.replans} replans, cost {res.cost:.4g}", flush=True)
    if i == 0:
        plot_plan(system, plan, path_in(out, f"plan_{name}", ".png"), runs,
                  title=f"{name}: goal 0 under model error (drag ratio x{error.drag_ratio:.3f})")
    return {"rows": [{k: (v.item() if isinstance(v, np.generic) else v) for k, v in r.items()} for r in rows]}


def inputs(config: Config) -> list:
    """The gaits the plans are made of (the published families, optima and primitives)."""
    out = []
    for name in list(config.systems) + ([config.tumbling_system] if config.tumbling_system else []):
        system = cached_system(name)
        sources = published_rotation_sources if is_rotation(system) else published_sources
        for paths in sources(system, REPO / config.results_folder).values():
            out += paths
    return out


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/motion_planning", inputs=inputs)


if __name__ == "__main__":
    main()
