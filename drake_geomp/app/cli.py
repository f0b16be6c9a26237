"""The ``drake-geomp`` command line.

Exit codes: 0 success, 1 user error, usage errors included (one line saying
what to fix), 2 internal error (``--debug``, anywhere on the line, shows the
traceback), 3 time limit reached and 4 a result that breaks one of its
constraints (optimize), 130 interrupted. Options that write check ``--out``
before any work; number options are range-checked while parsing, and values
may be negative with or without ``=`` (``--shape -0.1,-1.9``).
"""

from __future__ import annotations

import sys

try:  # Ctrl-C while the modules load (start-up): one line and status 130, no traceback
    import argparse
    import contextlib
    import io
    import os
    import re
    import signal
    import traceback
    import warnings

    import numpy as np

    from ..blas_threads import single_threaded_blas
    from ..errors import UserError
    from ..files import input_files
    from ..files.output_paths import (
        USER_ERRNO_FIXES,
        check_new_outputs,
        check_output_dir,
        check_output_file,
        describe_os_error,
        path_in,
        refuse_inputs,
        shorten,
    )
    from .arguments import (
        ArgumentParser,
        int_in,
        nonnegative_float,
        parse_numbers,
        positive_float,
        positive_int,
        print_result,
        run_inputs,
    )
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None

ANGULAR_VELOCITY_HELP = ("free-floating SO3 systems: the body frame's angular velocity at t = 0 [rad/s, body frame], "
                         "which sets the conserved angular momentum")

# Largest grid of the plot command per axis, and most animation cycles.
MAX_GRID = 200
MAX_CYCLES = 100


def _matrix_lines(name, M, row_names=None):
    M = np.atleast_2d(M)
    lines = [f"{name}:"]
    for i, row in enumerate(M):
        label = f"{row_names[i]:>8s} " if row_names else "  "
        lines.append(label + " ".join(f"{v: .6g}".rjust(13) for v in row))
    return lines


def _vector(v) -> str:
    return "(" + ", ".join(f"{x:.6g}" for x in v) + ")"


def _initial_angular_velocity(system, args):
    """--initial-angular-velocity as (3,) floats, or None; refused by systems without conserved momentum."""
    if args.initial_angular_velocity is None:
        return None
    from ..analysis.drift_reports import check_angular_velocity
    from ..mechanics.momentum_drift import check_conserved_momentum

    check_conserved_momentum(system, "--initial-angular-velocity")
    return check_angular_velocity(parse_numbers(args.initial_angular_velocity, "--initial-angular-velocity"))


def cmd_systems(args):
    from ..mechanics.systems import MAX_GENERATED_LINKS, load_system, shipped_system_names

    rows = []
    for name in shipped_system_names():
        s = load_system(name)
        rows.append({"name": name, "group": s.config.group, "n": s.n, "metric": s.metric_kind,
                     "cost_metric": s.config.cost_metric, "description": s.config.description})
    rows.append({"name": "swimmer_N", "group": "SE2", "n": "N - 1", "metric": "drag", "cost_metric": "power",
                 "description": f"any N from 3 to {MAX_GENERATED_LINKS} links: built by the chain builder with the "
                                "shipped swimmers' conventions (total length 1, k = 2, c = 1)"})
    print_result(rows, args.json, lambda: [f"{r['name']:22s} {r['group']}  n={str(r['n']):<5s} {r['description']}" for r in rows])


def cmd_connection(args):
    from ..geometry.constraint_curvature import curvature_from
    from ..mechanics.system_config import COMPONENT_LABELS
    from ..mechanics.systems import load_system

    system = load_system(args.system)
    r = parse_numbers(args.shape, "--shape")
    omega = _initial_angular_velocity(system, args)
    data = system.evaluate(r)
    system.check_cost_metric(np.atleast_2d(r), data)
    ccf = curvature_from(system.group, data.A, data.dA)[0]
    rows = list(COMPONENT_LABELS[system.config.group])
    out = {
        "system": system.name,
        "group": system.config.group,
        "shape": list(map(float, r)),
        "shape_names": system.shape_names,
        "A": data.A[0].tolist(),
        "metric": data.metric[0].tolist(),
        "ccf": ccf.tolist(),
    }
    if data.feasible_projector is not None:
        out["feasible_projector"] = data.feasible_projector[0].tolist()
    if omega is not None:
        from ..analysis.drift_reports import drift_at_shape

        out["drift"] = drift_at_shape(system, r, omega)

    def text():
        lines = [f"{system.name} ({system.config.group}) at {dict(zip(system.shape_names, r))}",
                 "xi = -A r_dot, body frame" + (" (+ I_loc^-1 R^T pi with momentum pi)" if omega is not None else "")]
        lines += _matrix_lines("A", data.A[0], rows)
        if omega is not None:
            d = out["drift"]
            lines += _matrix_lines("I_loc^-1 (drift per unit momentum)", d["drift_per_momentum"], rows)
            lines.append(f"momentum pi of the base turning at {_vector(omega)} rad/s, shape at rest: {_vector(d['momentum'])}")
            lines.append(f"drift I_loc^-1 pi (body velocity from momentum alone, R = identity): {_vector(d['drift'])}")
        lines += _matrix_lines("metric", data.metric[0])
        for k, name in enumerate(rows):
            lines += _matrix_lines(f"ccf {name} (D(-A)_ij)", ccf[k])
        return lines

    print_result(out, args.json, text)


def cmd_displacement(args):
    from ..analysis.displacement_reports import displacement_report
    from ..geometry.gait import Gait
    from ..mechanics.systems import load_system

    system = load_system(args.system)
    gait = Gait.load(args.gait)
    omega = _initial_angular_velocity(system, args)
    if omega is not None and (args.coordinates != "original" or args.integrator != "simulator"):
        raise UserError("--initial-angular-velocity reports the drift in the original body frame with Drake's "
                        "simulator; leave out --coordinates optimal and --integrator fast")
    if args.period is not None and omega is None:
        raise UserError("--period only matters with momentum (the connection alone does not depend on time); "
                        "give --initial-angular-velocity too, or leave --period out")
    if args.coordinates == "optimal":
        from ..analysis.displacement_reports import optimal_displacement_report

        out = optimal_displacement_report(system, gait, exact=args.integrator, source=args.gait,
                                          direction=args.direction)
    else:
        out = displacement_report(system, gait, exact=args.integrator, source=args.gait, direction=args.direction)
    out["coordinates"] = args.coordinates
    if omega is not None:
        from ..analysis.drift_reports import drift_displacement_report

        period = 1.0 if args.period is None else args.period
        out["drift"] = drift_displacement_report(system, gait, omega, period, source=args.gait)

    def text():
        names = {"SE2": "x, y, theta", "SO3": "rotation vector"}[system.config.group]
        lines = [f"{system.name}: one period of {args.gait} ({names}, {args.coordinates} body frame)"]
        for key in ("exact", "bvi", "cbvi", "magnus3"):
            lines.append(f"  {key:7s} " + " ".join(f"{v: .6g}".rjust(13) for v in out[key]))
        if omega is not None:
            d = out["drift"]
            lines.append("  drift   " + " ".join(f"{v: .6g}".rjust(13) for v in d["exact"])
                         + f"   (exact, base turning at {_vector(omega)} rad/s at t = 0, period {d['period']:g} s)")
            lines.append(f"  momentum pi about the centre of mass (starting body frame) {_vector(d['momentum'])}, "
                         f"|pi| = {d['momentum_norm']:.6g} kg m^2/s")
        lines.append(f"  path length {out['path_length']:.6g}")
        if "effort" in out:
            lines.append(f"  effort E1   {out['effort']:.6g}")
        lines.append(f"  efficiency ({out['direction']}) {out['efficiency']:.6g}")
        return lines

    print_result(out, args.json, text)


def cmd_coordinates(args):
    from ..analysis.displacement_reports import coordinates_report
    from ..geometry.gait import Gait
    from ..mechanics.systems import load_system

    system = load_system(args.system)
    gait = Gait.load(args.gait)
    out = coordinates_report(system, gait, source=args.gait)

    def text():
        st = out["settings"]
        lines = [f"{system.name}: optimal coordinates for {args.gait}",
                 f"  {st['rbf_count']} RBFs, shape constant c = {st['shape_constant']:.4g}, regularisation {st['regularization']:.3g}, "
                 f"condition number {st['condition_number']:.3g}",
                 f"  weighted |A|^2 over the samples: original {st['residual_original']:.4g}, optimal {st['residual_optimal']:.4g}",
                 "  oscillation over the cycle (half peak-to-peak about steady progress):"]
        for name, v in out["oscillation"].items():
            tag = " (forward)" if v["forward"] else ""
            lines.append(f"    {name:6s} original {v['original']:.4g}  optimal {v['optimal']:.4g}{tag}")
        return lines

    print_result(out, args.json, text)


def cmd_animate(args):
    from ..geometry.displacement import check_usable_gait
    from ..geometry.gait import Gait
    from ..mechanics.systems import load_system
    from ..visualization.animation import record_gait_html

    out = check_output_file(args.out, suffix=".html", inputs=run_inputs(args), overwrite=args.overwrite)
    system = load_system(args.system)
    gait = Gait.load(args.gait)
    refuse_inputs([out], input_files.inputs_read())  # the URDF too, now that it is known
    check_usable_gait(system, gait, args.gait)
    path = record_gait_html(system, gait, out, cycles=args.cycles)
    print(f"wrote {path} (open it in a browser; it plays offline)")


def cmd_plot(args):
    from ..geometry.displacement import check_usable_gait
    from ..geometry.gait import Gait
    from ..mechanics.systems import load_system
    from ..visualization.plotting import plot_connection_ccf, plot_subspace

    out = check_output_dir(args.out, inputs=run_inputs(args))
    system = load_system(args.system)
    gait = Gait.load(args.gait)
    stem = path_in(out, f"{'connection_ccf' if args.kind == 'connection' else 'subspace'}_{system.name}")
    figures = [stem.with_name(stem.name + ext) for ext in (".png", ".pdf")]
    check_new_outputs(figures, args.overwrite, run_inputs(args) + sorted(input_files.inputs_read()))
    check_usable_gait(system, gait, args.gait)
    if args.kind == "connection":
        if system.n != 2:
            raise UserError(f"{system.name} has {system.n} shape variables; the connection/CCF plot needs 2 (use 'plot subspace')")
        plot_connection_ccf(system, gait, out, args.grid)
        print(f"wrote {figures[0]} and .pdf")
    else:
        from ..analysis.subspace_analysis import principal_subspace, subspace_maps, summary
        from ..geometry.coordinate_optimization import optimize_coordinates

        sub = principal_subspace(gait)
        maps = subspace_maps(system, gait, sub, system.direction_index, args.grid, coords=optimize_coordinates(system, gait))
        plot_subspace(system, gait, maps, out)
        print(f"wrote {figures[0]} and .pdf; {summary(maps, sub)}")


STUDIES = ("predicted_vs_simulated", "optimal_coordinates", "swimmer_gaits", "cassie_gaits", "validate_with_multibody",
           "paper_figures", "subspace_figures", "animations", "chain_sweep", "paper_scheme", "regenerate_results",
           "explorer_screenshots", "executable_gaits", "executable_validation", "direction_matrix", "joint_range_cost", "space_snake",
           "rotor_inertia", "gait_families", "momentum_drift", "motion_planning")


def cmd_study(args):
    import importlib
    import importlib.util

    if args.name not in STUDIES:
        raise UserError(f"unknown study {args.name!r}; studies: {', '.join(STUDIES)}")
    try:  # installed: the studies ship inside the package
        module = importlib.import_module(f"drake_geomp.studies.{args.name}")
    except ModuleNotFoundError:  # a source checkout run in place: studies/ beside the package
        from ..mechanics.models import models_dir

        spec = importlib.util.spec_from_file_location(args.name, path_in(models_dir().parent / "studies", args.name, ".py"))
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    # One stop for the whole study: a signal ends the optimisation running (its best gait kept), and
    # the study stops at its next run or at once if none is running, keeping what it has written.
    from ..optimization.interruption import StopRequest, stop_on_signals

    with stop_on_signals(StopRequest(), raise_when_idle=True):
        module.main(args.study_args)


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog="drake-geomp",
        description="Geometric motion planning of locomoting robots, built on Drake.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    from .optimize_command import add_optimize_command

    _add_query_commands(sub)
    add_optimize_command(sub)
    _add_output_commands(sub)
    from .explore import add_explore_command
    from .family_command import add_family_command

    add_family_command(sub, positive_int, nonnegative_float, int_in)
    from .plan_command import add_plan_command

    add_plan_command(sub)
    add_explore_command(sub, nonnegative_float, int_in)

    from .check import add_check_command

    add_check_command(sub)
    for p in sub.choices.values():  # --debug is taken out of the line before parsing; listed for --help
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    return parser


def _add_query_commands(sub) -> None:
    """systems, connection, displacement, coordinates: read-only questions about a system or gait."""
    p = sub.add_parser("systems", help="list the shipped systems", description="List the shipped systems with their group and shape dimension n.")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_systems)

    p = sub.add_parser("connection", help="local connection, metric and CCF at a shape",
                       description="Local connection A (xi = -A r_dot, body frame), cost metric and constraint curvature D(-A) at one shape.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--shape", required=True, help="comma-separated shape values r_1,...,r_n")
    p.add_argument("--initial-angular-velocity", metavar="WX,WY,WZ", help=ANGULAR_VELOCITY_HELP
                   + "; shows the locked inertia's inverse and the drift of that momentum beside A")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_connection)

    p = sub.add_parser("displacement", help="exact displacement, BVI, cBVI and the Magnus series of a gait",
                       description="Net displacement over one period of a gait, from g = identity: exact (reconstruction "
                                   "equation), BVI, cBVI and the Magnus series to order 3 (magnus3), with path length, "
                                   "effort and efficiency.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file (keys system, order, a0, a, b)")
    p.add_argument("--direction", help="direction of the reported efficiency: x, y, theta (SE2) or roll, pitch, "
                                       "yaw (SO3: rotation-vector components); default: the system's")
    p.add_argument("--coordinates", choices=["original", "optimal"], default="original",
                   help="body frame: the system's original one, or optimal coordinates for this gait")
    p.add_argument("--integrator", choices=["simulator", "fast"], default="simulator",
                   help="exact displacement from Drake's error-controlled Simulator or the fixed-step Magnus integrator")
    p.add_argument("--initial-angular-velocity", metavar="WX,WY,WZ", help=ANGULAR_VELOCITY_HELP
                   + ", the shape moving as the gait says; adds the displacement with that momentum's drift")
    p.add_argument("--period", type=positive_float, default=None,
                   help="the gait's period [s] with --initial-angular-velocity (default 1)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_displacement)

    p = sub.add_parser("coordinates", help="optimal coordinates for a gait",
                       description="Gait-based optimal coordinates: beta at the samples along the gait, the RBF settings, "
                                   "and the oscillation of each direction over the cycle in the original and optimal frames.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_coordinates)


def _add_output_commands(sub) -> None:
    """animate, plot, study: files made from a gait, and the studies."""
    p = sub.add_parser("animate", help="Meshcat animation of a gait as self-contained HTML",
                       description="Record the robot running the gait for a few cycles (body moving as the "
                                   "reconstruction says) and save a Meshcat HTML file that plays offline.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file")
    p.add_argument("--out", required=True, help="output .html file")
    p.add_argument("--cycles", type=int_in(1, MAX_CYCLES), default=3, help=f"periods to record, 1 to {MAX_CYCLES}")
    p.add_argument("--overwrite", action="store_true", help="replace the output file if it exists")
    p.set_defaults(func=cmd_animate)

    p = sub.add_parser("plot", help="figures of a gait: connection and CCF, or its principal subspace",
                       description="'connection': the forward connection field and CCF over shape space in the "
                                   "gait's optimal coordinates (2 shape variables). 'subspace': the gait in its "
                                   "principal 2-D subspace on an isometric surface, coloured by projected CCF and "
                                   "capture rate (any n).")
    p.add_argument("kind", choices=["connection", "subspace"])
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--grid", type=int_in(2, MAX_GRID), default=25, help=f"grid points per axis, 2 to {MAX_GRID}")
    p.add_argument("--overwrite", action="store_true", help="replace figures of the same name in the output folder")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("study", help="run a study script", description="Run one of the studies: "
                       + ", ".join(STUDIES) + ". Arguments after the name go to the study (--help lists them).")
    p.add_argument("name", help="study name")
    p.add_argument("study_args", nargs=argparse.REMAINDER, help="arguments of the study")
    p.set_defaults(func=cmd_study)


# The longest run of characters without a space a message echoes, and the longest message.
MAX_TOKEN_CHARS = 200
MAX_MESSAGE_CHARS = 1000


# Drake's C++ assertion text: where it failed is no use to a user; the condition is kept.
DRAKE_ASSERTION = re.compile(r"Failure at \S*bazel-out\S* in [^ ]*\(\): condition '(.*?)' failed\.?")


def one_line(message) -> str:
    """A message as the command line prints it: one line, long values shortened (shorten), bounded in length,
    Drake's assertion texts reduced to their condition."""
    message = DRAKE_ASSERTION.sub(lambda m: f"a check inside Drake failed ({m.group(1)})", " ".join(str(message).split()))
    words = [shorten(w, MAX_TOKEN_CHARS) for w in message.split()]
    text = " ".join(words)
    if len(text) > MAX_MESSAGE_CHARS:
        text = f"{text[:MAX_MESSAGE_CHARS - 300]} ...({len(text)} characters)... {text[-250:]}"
    return text


_one_line = one_line


def _is_user_os_error(e: OSError) -> bool:
    """An OSError about a path or disk the user gave (not, say, a socket the library opened)."""
    return e.filename is not None or e.errno in USER_ERRNO_FIXES


# Ctrl-C seen during this run: whatever error follows it (an import that failed half-way) is an interruption.
_SIGINT_SEEN: list = []


def _on_sigint(signum, _frame):
    _SIGINT_SEEN.append(signum)
    raise KeyboardInterrupt


def _start_drake() -> None:
    """Import pydrake with Ctrl-C held back: interrupted inside its initialisation it fails and logs instead of
    stopping. A Ctrl-C pressed meanwhile is raised right after (KeyboardInterrupt).

    The Python handler is swapped for one that only notes the signal (a signal mask would not do: the
    threads numpy's BLAS started earlier leave SIGINT unblocked, and any of them may receive it).
    """
    held: list = []
    try:
        previous = signal.signal(signal.SIGINT, lambda signum, _frame: held.append(signum))
    except ValueError:  # not the main thread: signals are not ours to hold
        previous = None
    try:
        import pydrake.common  # noqa: F401
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    if held and previous is not None:
        if callable(previous):
            previous(held[0], None)
        elif previous != signal.SIG_IGN:
            raise KeyboardInterrupt


def main(argv=None) -> int:
    """Run one command line; returns the exit status. The one place errors become messages and statuses."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    _SIGINT_SEEN.clear()
    previous = None
    with contextlib.suppress(ValueError):  # not the main thread: leave signals alone
        if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
            previous = signal.signal(signal.SIGINT, _on_sigint)
    try:
        return _run(argv, debug)
    finally:
        if previous is not None:
            with contextlib.suppress(ValueError, TypeError):
                signal.signal(signal.SIGINT, previous)


def _run(argv, debug) -> int:
    try:
        input_files.begin_run()
        with warnings.catch_warnings():
            if not debug:  # overflow in huge inputs: the error that follows says what to fix
                warnings.simplefilter("ignore", RuntimeWarning)
            args = build_parser().parse_args(argv)
            _start_drake()
            # Every command works on many small matrices: a threaded BLAS
            # only adds contention there (see single_threaded_blas).
            with single_threaded_blas():
                code = args.func(args)
    except SystemExit as e:  # --help, or a study that exits by itself
        if isinstance(e.code, str):
            print(f"error: {one_line(e)}", file=sys.stderr)
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    except UserError as e:
        if debug:
            traceback.print_exc()
        print(f"error: {one_line(e)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader stopped reading (e.g. "| head"): nothing is wrong
        with contextlib.suppress(OSError, ValueError, io.UnsupportedOperation):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as e:
        if debug:
            traceback.print_exc()
        if _is_user_os_error(e):  # a path or disk the user gave: full, read-only, not permitted, too long
            print(f"error: {one_line(describe_os_error(e))}", file=sys.stderr)
            return 1
        print(f"internal error: {type(e).__name__}: {one_line(e)} (run with --debug for the traceback)", file=sys.stderr)
        return 2
    except MemoryError:
        print("error: out of memory; give a smaller input (fewer shape variables, a lower order, a coarser grid)",
              file=sys.stderr)
        return 1
    except Exception as e:  # an internal error: say so, with the traceback on request
        if debug:
            traceback.print_exc()
        if _SIGINT_SEEN:  # e.g. an extension module's import that Ctrl-C broke off
            print("interrupted", file=sys.stderr)
            return 130
        print(f"internal error: {type(e).__name__}: {one_line(e)} (run with --debug for the traceback)", file=sys.stderr)
        return 2
    return code or 0


if __name__ == "__main__":
    sys.exit(main())
