"""``drake-geomp family``: the cheapest gait for each step in one direction (``family_runs``)."""

from __future__ import annotations

import sys

from ..errors import UserError
from ..files import input_files
from ..files.output_paths import check_output_dir
from .arguments import print_result, run_inputs


def parse_steps(text: str) -> list:
    """'0.01,0.02,0.05' -> [0.01, 0.02, 0.05]; a clear error for anything else."""
    try:
        steps = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UserError(f"--steps {text!r}: write the steps as numbers separated by commas, e.g. --steps "
                        "0.01,0.02,0.05") from None
    if not steps or any(not (s == s and abs(s) != float("inf")) or s == 0 for s in steps):
        raise UserError(f"--steps {text!r}: give nonzero finite steps, e.g. --steps 0.01,0.02,0.05")
    return steps


def add_family_command(sub, positive_int, nonnegative_float, int_in) -> None:
    p = sub.add_parser("family", help="the cheapest gait for each step in one direction (a gait family)",
                       description="Follow the fixed-step optimum (optimize --step) by continuation: from the "
                                   "max-efficiency gait (optimised first, or --from GAIT) down towards zero step and "
                                   "up to the largest step a gait within the constraints makes, each member started "
                                   "from its neighbour. Writes DIR/family.csv/.md (step, cost, efficiency, cost per "
                                   "step, outcome, time), DIR/members/*.json, DIR/optimum.json, DIR/family.json and "
                                   "the figure DIR/family.png. Ctrl-C keeps every member solved so far.")
    p.add_argument("system", help="a shipped system name, swimmer_N (N links, 3 to 201), or the path of a system .yaml")
    p.add_argument("--direction", help="x, y, theta (SE2) or roll, pitch, yaw (SO3); default: the system's")
    p.add_argument("--from", dest="gait", default=None,
                   help="the max-efficiency gait to start from (a gait JSON file, e.g. results/gaits/swimmer_3.json); "
                        "default: optimise it first from the default seed")
    p.add_argument("--steps", type=parse_steps, default=None,
                   help="the steps to solve, comma-separated (default: 0.05 to 8 times the max-efficiency gait's "
                        "own step, ending above it at the first step out of reach)")
    p.add_argument("--steer", default="",
                   help="a second component (e.g. theta with --direction x): the steering grid over both, each "
                        "member started from its neighbour (default: none, a family along --direction alone)")
    p.add_argument("--steer-steps", type=parse_steps, default=None,
                   help="with --steer: its values, comma-separated (e.g. -0.2,-0.1,0.1,0.2); the steps along "
                        "--direction are --steps, or 0.5 to 1.5 times the max-efficiency gait's own (default: none; "
                        "required with --steer)")
    p.add_argument("--order", type=int_in(1, 64), default=None,
                   help="Fourier order of the gaits, 1 to 64 (default: the starting gait's)")
    p.add_argument("--no-symmetry", action="store_true",
                   help="optimise every shape variable freely, ignoring the symmetry the system file declares (a "
                        "direction the symmetry closes, such as a symmetric Cassie's roll, needs it)")
    p.add_argument("--max-iterations", type=positive_int, default=300, help="at least 1")
    p.add_argument("--time-limit", type=nonnegative_float, default=0.0,
                   help="stop each member after this many seconds (0, the default: no limit)")
    p.add_argument("--joint-limit", type=float, default=None,
                   help="limit every shape variable to [-B, B] rad as well as its own limits (default: its own limits only)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--overwrite", action="store_true", help="replace a family already in the output folder")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=cmd_family)


def cmd_family(args):
    from ..geometry.displacement import check_usable_gait
    from ..geometry.gait import Gait
    from ..mechanics.system_config import direction_index
    from ..mechanics.systems import load_system
    from ..optimization.gait_options import ExecutableOptions, GaitOptimizationOptions, SolverOptions
    from .family_runs import check_family_folder, run_family
    from .optimization_runs import initial_seeds

    inputs = run_inputs(args)
    out = check_output_dir(args.out, inputs=inputs)
    check_family_folder(out, args.overwrite)
    system = load_system(args.system)
    direction = args.direction or system.direction
    k = direction_index(system.config, direction)
    if bool(args.steer) != bool(args.steer_steps):
        raise UserError("--steer and --steer-steps go together: name the second component and its values, e.g. "
                        "--steer theta --steer-steps -0.2,-0.1,0.1,0.2")
    if args.steer:
        from ..mechanics.system_config import COMPONENT_LABELS

        labels = COMPONENT_LABELS[system.config.group]
        if args.steer not in labels or args.steer == labels[k]:
            raise UserError(f"--steer {args.steer}: give another component of {system.name}'s group than the "
                            f"direction {labels[k]}: one of {', '.join(c for c in labels if c != labels[k])}")
    if args.joint_limit is not None and not args.joint_limit > 0:
        raise UserError(f"--joint-limit {args.joint_limit:g}: give a positive bound in rad")
    optimum = seed = None
    if args.gait:
        optimum = Gait.load(args.gait)
        check_usable_gait(system, optimum, args.gait)
        if args.order:
            optimum = optimum.with_order(args.order)
    else:
        seed = initial_seeds(system, "curvature", k, 1, args.order, args.joint_limit)[0][1]
    check_output_dir(args.out, inputs=inputs + sorted(input_files.inputs_read()))
    options = GaitOptimizationOptions(
        symmetry=False if args.no_symmetry else None,
        solver=SolverOptions(max_iterations=args.max_iterations, time_limit=args.time_limit,
                             progress_every=0.0 if args.json else 2.0),
        executable=ExecutableOptions(joint_limit=args.joint_limit))
    say = (lambda _m: None) if args.json else (lambda m: print(m, flush=True))
    summary = run_family(system, direction, out, options, optimum=optimum, seed=seed, steps=args.steps,
                         progress=say, overwrite=args.overwrite, optimum_label=args.gait or "", steer=args.steer,
                         steer_steps=args.steer_steps or ())

    def text():
        exponent = summary["small_step_exponent"]
        lines = [f"{system.name} family in {direction}: {summary['solved']} of {summary['members']} members solved, "
                 f"steps {summary['smallest_solved_step']:.4g} to {summary['largest_solved_step']:.4g} per cycle"
                 if summary["solved"] else f"{system.name} family in {direction}: no member solved",
                 f"the max-efficiency gait steps {summary['step_max_efficiency']:.6g} at efficiency (exact, in its own "
                 "optimal coordinates) "
                 f"{summary['efficiency_max']:.6g}; the family's member there costs "
                 + (f"{summary['consistency']:.6f} times its step over that efficiency" if summary["consistency"]
                    else "(not solved)")]
        if exponent is not None:
            lines.append(f"cost grows as step^{exponent:.3g} between the two smallest steps")
        if summary["stopped"]:
            lines.append(f"stopped ({summary['stopped']}): the members solved so far are saved")
        lines.append(f"wrote {out}/family.csv, family.md, family.json, family.png, members/")
        return lines

    print_result(summary, args.json, text)
    if summary["stopped"]:
        from ..optimization.interruption import INTERRUPTED

        return 130 if summary["stopped"] == INTERRUPTED else 3
    if not summary["solved"]:
        print("error: no member of the family was solved", file=sys.stderr)
        return 4
    return 0
