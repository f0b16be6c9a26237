"""``drake-geomp optimize``: one gait optimisation into an output folder (``optimization_runs``).

Exit codes beyond the command line's: 3 the time limit was reached, 4 the
result breaks one of its constraints or did not converge (saved and named),
1 when no gait met the constraints at all (the closest saved), 130/143
stopped by Ctrl-C/SIGTERM with the best gait saved.
"""

from __future__ import annotations

import sys

import numpy as np

from ..errors import UserError
from ..files import input_files
from ..files.output_paths import check_output_dir
from .arguments import int_in, nonnegative_float, positive_int, print_result, run_inputs


def check_executable_options(system, args) -> None:
    """Refuse, before any work, --period / --torque-limits on a system that has no motors to limit."""
    wanted = [o for o, given in (("--torque-limits", args.torque_limits), ("--period", args.period)) if given]
    if not wanted:
        return
    options = " and ".join(wanted)
    if system.metric_kind != "inertial":
        raise UserError(f"{options}: {system.name} is a {system.metric_kind} system (its metric is not momentum), "
                        "so it has no motor torques to limit; leave the option out")
    from ..mechanics.actuator_limits import actuator_limits

    effort, _ = actuator_limits(system)
    if not np.isfinite(effort).any():
        raise UserError(f"{options}: the model of {system.name} declares no motor effort limits (URDF <limit "
                        "effort> with a <transmission>); add them to its URDF or leave the option out")


# Exit codes of ``optimize`` beyond 0 (solved), 1 (user error) and 2 (internal error).
EXIT_TIME_LIMIT = 3
EXIT_VIOLATED = 4


def cmd_optimize(args):
    from ..files.result_folders import result_folder_lock
    from .optimization_runs import check_result_folder

    inputs = run_inputs(args)
    out = check_output_dir(args.out, inputs=inputs)
    with result_folder_lock(out):  # before any work: a second run into this folder is refused at once
        check_result_folder(out, args.overwrite, inputs)
        return _optimize(args, inputs)


def _optimize(args, inputs):
    from ..mechanics.system_config import DIRECTIONS, direction_index
    from ..mechanics.systems import load_system
    from ..optimization.gait_options import CoordinateOptions, ExecutableOptions, GaitOptimizationOptions, SolverOptions
    from .optimization_runs import Interrupted, check_result_folder, initial_seeds, run_optimization

    system = load_system(args.system)
    step = {}
    if args.step is not None:
        from ..optimization.step_goal import parse_step, step_goal

        if args.direction:
            raise UserError("--step and --direction: give one (a step names its own direction)")
        step = parse_step(args.step)
        goal = step_goal(system, step, GaitOptimizationOptions().other_directions_band)
        args.direction = DIRECTIONS[system.config.group][goal.main]  # rot_y names pitch
    direction = args.direction or system.direction
    k = direction_index(system.config, direction)
    check_executable_options(system, args)
    if args.init not in ("circle", "curvature"):
        from ..geometry.gait import Gait

        Gait.load(args.init)  # read (and checked) before the seeds' search over the connection
    inputs = inputs + sorted(input_files.inputs_read())
    check_result_folder(args.out, args.overwrite, inputs)  # the URDF is known now
    seeds = initial_seeds(system, args.init, k, args.starts, args.order, args.joint_limit)
    options = GaitOptimizationOptions(
        objective=args.objective, symmetry=False if args.no_symmetry else None, step=step,
        solver=SolverOptions(name=args.solver, max_iterations=args.max_iterations, time_limit=args.time_limit,
                             progress_every=0.0 if args.json else 2.0),
        coordinates=CoordinateOptions(update=args.coordinates_update),
        executable=ExecutableOptions(collision_free=args.collision_free, period=args.period,
                                     torque_limits=args.torque_limits, joint_limit=args.joint_limit))
    say = (lambda _m: None) if args.json else (lambda m: print(m, flush=True))
    aim = f"the cheapest gait for the step {args.step}" if step else f"{direction}"
    say(f"optimising {system.name} ({system.n} shape variables) for {aim} with {args.solver}, "
        f"objective {args.objective}, initial gait: {args.init}")
    try:
        summary = run_optimization(system, seeds, args.out, direction, options, init_label=args.init, progress=say,
                                   overwrite=args.overwrite, inputs=inputs)
    except Interrupted as e:
        print(f"error: {e}", file=sys.stderr)
        return e.exit_code

    def text():
        lines = [f"{system.name}: {summary['outcome']}: efficiency {summary['efficiency_exact']:.6g} (exact), "
                 f"{summary['efficiency_cbvi']:.6g} (cBVI) in {direction}, in the gait's own optimal coordinates; "
                 f"{summary['status']}; {summary['evaluations']} evaluations in {summary['wall_time_s']:.1f} s"]
        if step:
            made = ", ".join(f"{name} {value:.6g}" for name, value in summary["step_made"].items())
            lines.append(f"step {args.step}: the cycle makes {made} (Drake's simulator, own optimal coordinates) at "
                         f"cost {summary['cost']:.6g}")
        st = summary.get("starts") or {}
        if st.get("count", 0) > 1:
            lines.append(f"{st['agreed']} of {st['count']} starts reached this optimum (solved: {st['solved']}, "
                         f"spread {st['spread'] if st['spread'] is not None else float('nan'):.3g})")
        if "rotation_axis_angle_deg" in summary:
            lines.append(f"net rotation axis (body frame, mean over the starting phase) "
                         f"{summary['rotation_axis_angle_deg']:.3g} degrees from {direction}")
        lines += [f"constraint violated: {v['message']}" for v in summary["violations"]]
        lines += [f"note: {b}" for b in summary.get("boundaries", [])]
        if summary.get("solver_log"):
            lines.append(f"the solver printed {len(summary['solver_log'])} message(s), kept in result.json "
                         "('solver_log')")
        lines.append(f"wrote {summary['out_dir']}/gait.json, result.json, config.yaml, provenance.json")
        return lines

    print_result(summary, args.json, text)
    if summary["interrupted"]:
        return 128 + summary.get("signal", 2)  # the shell's convention: 130 for SIGINT, 143 for SIGTERM
    if summary["time_limit_reached"]:
        return EXIT_TIME_LIMIT
    unreachable = unreachable_reason(summary)
    if unreachable:
        what = f"make the step {args.step}" if step else f"move in {direction}"
        raise UserError(f"{system.name} cannot {what} within its constraints: {unreachable} "
                        f"(the closest gait is saved in {summary['out_dir']})")
    if (summary["violations"] or summary["outcome"] != "solved") and not args.allow_violations:
        return EXIT_VIOLATED
    return 0


def unreachable_reason(summary) -> str:
    """Why a run that did not converge found no gait meeting its constraints ('' if it came close)."""
    if summary["outcome"] != "not converged" or "Infeasible" not in summary["status"]:
        return ""
    broken = [v for v in summary["violations"] if v["constraint"] != "integrator agreement"]
    if not broken:
        return ""
    return ("the solver found no gait that meets them (" + summary["status"] + "); the closest breaks "
            + "; ".join(v["message"] for v in broken))


def add_optimize_command(sub) -> None:
    """optimize: a gait optimisation run into an output folder."""
    p = sub.add_parser("optimize", help="optimise a gait for efficiency",
                       description="Maximise the efficiency of a gait in one direction: by default the exact displacement "
                                   "(Magnus integrator) measured in the gait's optimal coordinates, or the paper's cBVI "
                                   "estimate (--objective cbvi); analytic gradients; joint limits and a band on the "
                                   "other directions as constraints, checked again on the result in its own optimal "
                                   "coordinates. Writes DIR/gait.json, DIR/result.json and DIR/config.yaml. Exit 0 "
                                   "solved, 3 time limit reached, 4 a constraint broken (saved and named), 130/143 "
                                   "stopped by Ctrl-C/SIGTERM (best gait saved).")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--direction", help="x, y, theta (SE2) or roll, pitch, yaw (SO3); default: the system's")
    p.add_argument("--step", metavar="NAME=VALUE[,...]",
                   help="instead of the best efficiency, the cheapest gait whose cycle makes this net displacement in "
                        "its own optimal coordinates, e.g. x=0.05, theta=0.2, x=0.05,theta=0.2 or rot_y=0.3 (SO3: "
                        "rot_x, rot_y, rot_z of the rotation vector); components left out are held at 0 within the "
                        "band")
    p.add_argument("--init", default="curvature",
                   help="initial gait: 'curvature' (default: loops read off the direction's constraint curvature, "
                        "beside the reference gait, best first), 'circle' (the reference gait, or for two shape "
                        "variables a circle over the curvature's peak) or a gait JSON file")
    p.add_argument("--starts", type=int_in(1, 16), default=1,
                   help="with --init curvature: optimise from this many of its seeds, 1 to 16, and keep the best "
                        "(result.json says how many agreed)")
    p.add_argument("--solver", choices=["snopt", "ipopt"], default="snopt")
    p.add_argument("--objective", choices=["exact", "cbvi"], default="exact",
                   help="displacement in the objective: exact (Magnus integrator) or the paper's cBVI estimate, "
                        "both in the gait's optimal coordinates")
    p.add_argument("--coordinates-update", choices=["hybrid", "evaluation", "round"], default="hybrid",
                   help="when the optimal coordinates are re-solved: at every evaluation after a first round with "
                        "them fixed (default), at every evaluation (the paper's scheme), or once per round")
    p.add_argument("--order", type=int_in(1, 64), default=None,
                   help="Fourier order of the gait, 1 to 64 (default: the initial gait's)")
    p.add_argument("--no-symmetry", action="store_true",
                   help="optimise every shape variable freely, ignoring the symmetry the system file declares")
    p.add_argument("--max-iterations", type=positive_int, default=300, help="at least 1")
    p.add_argument("--time-limit", type=nonnegative_float, default=0.0,
                   help="stop after this many seconds, keeping the best gait (exit 3); 0 (default): no limit")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--overwrite", action="store_true", help="replace a result already in the output folder")
    p.add_argument("--allow-violations", action="store_true",
                   help="exit 0 even if the result breaks one of its constraints (it is saved and marked either way)")
    from .check import add_executable_options

    add_executable_options(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=cmd_optimize)
