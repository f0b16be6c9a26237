"""``drake-geomp plan``: move a robot to a goal pose with gait cycles, and run the plan in Drake.

Planar robots (SE(2)) take ``--goal x,y,theta``; free-floating ones (SO(3),
conserved momentum) ``--goal-rotation rx,ry,rz``, optionally tumbling at
the start (``--initial-angular-velocity``), the goal at a time
(``--time``), the plan run in the free-floating world
(``rotation_plan_command``).

Exit codes: 0 the plan was made (and its runs done); 1 the goal cannot be
reached with the robot's gaits (a reason is printed), or bad input; 130
Ctrl-C during a run (the plan and the runs finished before are written).
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..files import input_files
from ..files.output_paths import check_output_dir, shorten
from ..files.result_folders import publish_folder, recover, result_folder_lock
from .arguments import int_in, parse_numbers, positive_float, print_result, run_inputs

EXECUTE_MODES = ("none", "open", "closed", "both")
# The metric kinds a plan can be run for in Drake (simulation.plan_execution.PlanarWorld).
WORLD_KINDS = ("dissipative", "kinematic")


def parse_goal(text: str) -> tuple:
    values = parse_numbers(text, "--goal")
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise UserError(f"--goal {text!r}: give three finite numbers x,y,theta (body lengths and rad in the start "
                        "frame), e.g. --goal 1.0,0.5,1.57")
    return tuple(values)


def results_folder(text: str) -> Path:
    """The --results folder: it must exist."""
    path = Path(text)
    if not path.is_dir():
        raise argparse.ArgumentTypeError(f"{shorten(text)!r} is not a folder; give a folder holding gaits/ "
                                         "(or leave --results out for the shipped gaits)")
    return path


def parse_triple(text: str, option: str, what: str) -> tuple:
    values = parse_numbers(text, option)
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise UserError(f"{option} {text!r}: give three finite numbers, {what}")
    return tuple(values)


def parse_gaits(items, kinds=None) -> dict:
    """['x=a.json', 'theta=b.json'] -> {'x': [Path], 'theta': [Path]} (``kinds``: the planar ones by default)."""
    from ..planning.primitives import KINDS

    kinds = kinds or KINDS
    out: dict = {}
    for item in items or ():
        kind, sep, path = item.partition("=")
        if not sep or kind not in kinds or not path:
            example = "theta=turn.json" if kinds == KINDS else f"{kinds[0]}=roll.json"
            raise UserError(f"--gaits {item!r}: write KIND=GAIT.json with KIND one of {', '.join(kinds)}, e.g. "
                            f"--gaits {example}")
        out.setdefault(kind, []).append(Path(path))
    return out


def add_plan_command(sub) -> None:
    p = sub.add_parser("plan", help="plan gait cycles that take a robot to a goal pose or orientation, and run them in Drake",
                       description="Plan a sequence of gait cycles (turn, go, turn) whose exact displacements, "
                                   "composed in the system's body frame, reach the goal pose from the identity; "
                                   "run it in a Drake simulation of the robot in its environment (drag field or "
                                   "wheels), open loop or closed loop (re-planned after every cycle), optionally "
                                   "under model error the plan does not know. Free-floating robots (--goal-rotation): "
                                   "cycles turning about each body axis whose factors are solved so that the "
                                   "orientation predicted with the momentum's drift is the goal at the plan's time, "
                                   "checked against the motors' torque and speed limits, the joint ranges and "
                                   "self-collision, and run in the robot's free-floating plant. Writes DIR/plan.json, "
                                   "predicted_path.csv, plan.png, runs.json and recording.html as one unit.")
    p.add_argument("system", help="a shipped system name, swimmer_N (N links, 3 to 201), or the path of a system .yaml")
    p.add_argument("--goal", type=parse_goal, default=None,
                   help="planar robots: x,y,theta of the goal pose of the body frame, in the frame it starts in (default: none; give it or --goal-rotation)")
    p.add_argument("--goal-rotation", default=None, metavar="RX,RY,RZ",
                   help="free-floating robots: the rotation vector [rad] of the goal orientation of the body frame, "
                        "in the frame it starts in (default: none; give it or --goal)")
    p.add_argument("--initial-angular-velocity", default=None, metavar="WX,WY,WZ",
                   help="free-floating robots: the body frame's angular velocity at the start [rad/s, body frame] "
                        "(a robot already tumbling); its momentum drifts the orientation, and the plan allows for it "
                        "(default: none, the robot starts at rest)")
    p.add_argument("--time", type=positive_float, default=None,
                   help="total duration of the plan [s] (default: 1 s a cycle); free-floating robots reach the goal "
                        "at this time, holding the last shape if the cycles end earlier")
    p.add_argument("--gaits", action="append", default=None, metavar="KIND=FILE",
                   help="a gait to plan with: x=FILE (forward) or theta=FILE (turning), rot_x, rot_y or rot_z=FILE "
                        "(free-floating robots); repeat for more. Default: the system's published families and "
                        "gaits under --results, else computed here")
    p.add_argument("--results", type=results_folder, default=None,
                   help="folder of published gaits to read, laid out as results/ (gaits/, gaits/families/) "
                        "(default: the gaits shipped with the package)")
    p.add_argument("--execute", choices=EXECUTE_MODES, default=None,
                   help="run the plan in Drake: open loop (the default for drag swimmers and wheeled snakes), closed "
                        "loop, both, or none (the default for systems with no Drake world for plans yet)")
    p.add_argument("--model-error", type=int_in(0), default=None, metavar="SEED",
                   help="run under random model error (drag ratio +-20 %%, link masses and inertias +-10 %%, wheel "
                        "rolling resistance up to 5 %%, motor torques off by 5 %% noise) drawn with this seed; "
                        "default: the nominal model")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--overwrite", action="store_true", help="replace a plan already in the output folder")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=cmd_plan)


def cmd_plan(args):
    if args.goal is None and args.goal_rotation is None:
        raise UserError("plan: give the goal: --goal x,y,theta (planar robots) or --goal-rotation rx,ry,rz "
                        "(free-floating robots)")
    if args.goal is not None and args.goal_rotation is not None:
        raise UserError("plan: give --goal (planar robots) or --goal-rotation (free-floating robots), not both")
    if args.goal_rotation is not None:
        from ..planning.rotation_primitives import AXES
        from .rotation_plan_command import cmd_plan_rotation

        goal = parse_triple(args.goal_rotation, "--goal-rotation", "the rotation vector rx,ry,rz [rad] of the goal "
                            "orientation in the start frame, e.g. --goal-rotation 0,0.5,0")
        omega = None
        if args.initial_angular_velocity is not None:
            omega = parse_triple(args.initial_angular_velocity, "--initial-angular-velocity",
                                 "the body frame's angular velocity wx,wy,wz [rad/s] at the start, e.g. 0.5,0,0")
        return cmd_plan_rotation(args, goal, omega, parse_gaits(args.gaits, AXES))
    from ..mechanics.systems import load_system
    from ..planning import PlanRequest, anchored, execute, goal_pose, plan_to
    from ..simulation.plan_execution import ModelError, PlanarWorld
    from ..visualization.animation import MeshcatRecording
    from ..visualization.plan_figures import plot_plan
    from .plan_runs import plan_primitives, summary_of, write_plan_unit

    given = parse_gaits(args.gaits)
    inputs = run_inputs(args) + [str(p) for paths in given.values() for p in paths]
    out = check_output_dir(args.out, inputs=inputs)
    with result_folder_lock(out):
        recover(out)
        if out.exists() and any(out.iterdir()) and not args.overwrite:
            raise UserError(f"{shorten(out)} already holds files; give --overwrite to replace a plan there, or "
                            "another --out")
        system = load_system(args.system)
        if not system.planar:
            raise UserError(f"{system.name}: --goal x,y,theta is a planar goal, and {system.name}'s group is "
                            f"{system.config.group}: give --goal-rotation rx,ry,rz (a free-floating robot's "
                            "orientation)")
        if args.initial_angular_velocity is not None:
            from ..mechanics.momentum_drift import check_conserved_momentum

            check_conserved_momentum(system, "--initial-angular-velocity")
        say = (lambda _m: None) if args.json else (lambda m: print(m, flush=True))
        has_world = system.metric_kind in WORLD_KINDS
        execute_mode = args.execute or ("open" if has_world else "none")
        if execute_mode != "none" and not has_world:
            raise UserError(f"{system.name}: plans run in Drake for drag swimmers and wheeled snakes so far; its "
                            f"metric is {system.metric_kind}: give --execute none (the plan alone)")
        computed: dict = {}
        prims = anchored(system, plan_primitives(system, given, args.results, say, computed))
        check_output_dir(args.out, inputs=inputs + sorted(input_files.inputs_read()))
        plan = plan_to(system, prims, PlanRequest(goal_pose(*args.goal), time=args.time))
        say(f"{system.name}: {plan.cycles} cycles, cost {plan.cost:.6g}, {plan.duration:.4g} s; predicted end "
            f"{np.round(system.group.to_coords(plan.final_pose), 6).tolist()}")
        for note in plan.notes:
            if note.startswith("period "):  # lengthened to keep the motors' limits
                say(f"  {note}")
        if args.execute is None and not has_world:
            say(f"  (no Drake world for {system.metric_kind} systems yet: the plan is not run)")
        modes = {"none": (), "open": (False,), "closed": (True,), "both": (False, True)}[execute_mode]
        error = ModelError() if args.model_error is None else ModelError.random(np.random.default_rng(
            args.model_error), len(system.W))
        runs, errors, interrupted = [], [], False
        with tempfile.TemporaryDirectory() as scratch:
            recording_html = Path(scratch) / "recording.html"
            for closed in modes:
                say(f"  running it {'closed' if closed else 'open'} loop in Drake ({plan.cycles} cycles planned)")
                world = PlanarWorld(system, error, recording=MeshcatRecording(recording_html, frame_camera=True))
                try:
                    run = execute(system, plan, world, prims, closed_loop=closed, progress=say)
                except KeyboardInterrupt:  # the plan and the runs finished so far are still written
                    interrupted = True
                    say("  stopped: the plan and the runs finished so far are written")
                    break
                runs.append(run)
                errors.append(error)
                say(f"  {run.mode} in Drake: position error {run.error['position']:.4g}, heading error "
                    f"{math.degrees(run.error['heading']):.3f} deg, {run.cycles} cycles, {run.replans} replans")

            def write(tmp: Path):
                write_plan_unit(tmp, system, plan, runs, errors, computed,
                                lambda path: plot_plan(system, plan, path, runs))
                if recording_html.is_file():
                    (tmp / "recording.html").write_bytes(recording_html.read_bytes())

            publish_folder(out, write, replace=args.overwrite)
    summary = summary_of(system, plan, runs)

    def text():
        return [f"wrote {shorten(out)}: plan.json, predicted_path.csv, plan.png"
                + (", runs.json, recording.html" if runs else "")]

    print_result(summary, args.json, text)
    return 130 if interrupted else 0
