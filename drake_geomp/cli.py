"""The ``drake-geomp`` command line.

Exit codes: 0 success, 1 user error (the message says what to fix),
2 internal error. ``--debug`` shows tracebacks.
"""

from __future__ import annotations

import argparse
import json
import sys
import traceback

import numpy as np

from .errors import UserError


def _parse_vector(text: str, what: str) -> list:
    try:
        values = [float(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise UserError(f"--{what} {text!r}: give comma-separated numbers, e.g. --{what} 0.5,-0.5") from None
    if not values:
        raise UserError(f"--{what} is empty: give comma-separated numbers, e.g. --{what} 0.5,-0.5")
    return values


def _print(obj, as_json: bool, text_lines):
    if as_json:
        print(json.dumps(obj, indent=2))
    else:
        print("\n".join(text_lines()))


def _matrix_lines(name, M, row_names=None):
    M = np.atleast_2d(M)
    lines = [f"{name}:"]
    for i, row in enumerate(M):
        label = f"{row_names[i]:>8s} " if row_names else "  "
        lines.append(label + " ".join(f"{v: .6g}".rjust(13) for v in row))
    return lines


def cmd_systems(args):
    from .systems import load_system, shipped_system_names

    rows = []
    for name in shipped_system_names():
        s = load_system(name)
        rows.append({"name": name, "group": s.config.group, "n": s.n, "metric": s.metric_kind,
                     "cost_metric": s.config.cost_metric, "description": s.config.description})
    _print(rows, args.json, lambda: [f"{r['name']:22s} {r['group']}  n={r['n']:<3d} {r['description']}" for r in rows])


def cmd_connection(args):
    from .locomotion_system import curvature_from
    from .systems import load_system

    system = load_system(args.system)
    r = _parse_vector(args.shape, "shape")
    data = system.evaluate(r)
    ccf = curvature_from(system.group, data.A, data.dA)[0]
    rows = {"SE2": ["x", "y", "theta"], "SO3": ["roll", "pitch", "yaw"]}[system.config.group]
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

    def text():
        lines = [f"{system.name} ({system.config.group}) at {dict(zip(system.shape_names, r))}",
                 "xi = -A r_dot, body frame"]
        lines += _matrix_lines("A", data.A[0], rows)
        lines += _matrix_lines("metric", data.metric[0])
        for k, name in enumerate(rows):
            lines += _matrix_lines(f"ccf {name} (D(-A)_ij)", ccf[k])
        return lines

    _print(out, args.json, text)


def cmd_displacement(args):
    from .displacement import displacement_report
    from .gait import Gait
    from .systems import load_system

    system = load_system(args.system)
    gait = Gait.load(args.gait)
    if args.coordinates == "optimal":
        from .optimal_frame import optimal_displacement_report

        out = optimal_displacement_report(system, gait, exact=args.integrator, source=args.gait)
    else:
        out = displacement_report(system, gait, exact=args.integrator, source=args.gait)
    out["coordinates"] = args.coordinates

    def text():
        names = {"SE2": "x, y, theta", "SO3": "rotation vector"}[system.config.group]
        lines = [f"{system.name}: one period of {args.gait} ({names}, {args.coordinates} body frame)"]
        for key in ("exact", "bvi", "cbvi"):
            lines.append(f"  {key:6s} " + " ".join(f"{v: .6g}".rjust(13) for v in out[key]))
        lines.append(f"  path length {out['path_length']:.6g}")
        if "effort" in out:
            lines.append(f"  effort E1   {out['effort']:.6g}")
        lines.append(f"  efficiency ({out['direction']}) {out['efficiency']:.6g}")
        return lines

    _print(out, args.json, text)


def cmd_coordinates(args):
    from .gait import Gait
    from .optimal_frame import coordinates_report
    from .systems import load_system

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

    _print(out, args.json, text)


def cmd_optimize(args):
    from .gait_optimization import GaitOptimizationOptions
    from .optimization_runs import initial_gait, run_optimization
    from .system_config import direction_index
    from .systems import load_system

    system = load_system(args.system)
    direction = args.direction or system.direction
    k = direction_index(system.config, direction)
    gait = initial_gait(system, args.init, k)
    options = GaitOptimizationOptions(solver=args.solver, max_iterations=args.max_iterations,
                                      time_limit=args.time_limit, progress_every=0.0 if args.json else 2.0)
    say = (lambda _m: None) if args.json else (lambda m: print(m, flush=True))
    say(f"optimising {system.name} ({system.n} shape variables) for {direction} with {args.solver}, "
        f"initial gait: {args.init}")
    summary = run_optimization(system, gait, args.out, direction, options, init_label=args.init, progress=say)

    def text():
        return [f"{system.name}: efficiency {summary['efficiency_exact']:.6g} (exact), {summary['efficiency_cbvi']:.6g} (cBVI) "
                f"in {direction}; {summary['status']}; {summary['iterations']} evaluations in {summary['wall_time_s']:.1f} s",
                f"wrote {args.out}/gait.json, result.json, config.yaml"]

    _print(summary, args.json, text)
    if summary["interrupted"]:
        raise KeyboardInterrupt


def cmd_animate(args):
    from .animation import record_gait_html
    from .displacement import check_usable_gait
    from .gait import Gait
    from .systems import load_system

    system = load_system(args.system)
    gait = Gait.load(args.gait)
    check_usable_gait(system, gait, args.gait)
    path = record_gait_html(system, gait, args.out, cycles=args.cycles)
    print(f"wrote {path} (open it in a browser; it plays offline)")


def cmd_plot(args):
    from pathlib import Path

    from .displacement import check_usable_gait
    from .gait import Gait
    from .plotting import plot_connection_ccf, plot_subspace
    from .systems import load_system

    system = load_system(args.system)
    gait = Gait.load(args.gait)
    check_usable_gait(system, gait, args.gait)
    out = Path(args.out)
    if args.kind == "connection":
        if system.n != 2:
            raise UserError(f"{system.name} has {system.n} shape variables; the connection/CCF plot needs 2 (use 'plot subspace')")
        plot_connection_ccf(system, gait, out, args.grid)
        print(f"wrote {out}/connection_ccf_{system.name}.png and .pdf")
    else:
        from .coordinate_optimization import optimize_coordinates
        from .subspace_analysis import principal_subspace, subspace_maps, summary

        sub = principal_subspace(gait)
        maps = subspace_maps(system, gait, sub, system.direction_index, args.grid, coords=optimize_coordinates(system, gait))
        plot_subspace(system, gait, maps, out)
        print(f"wrote {out}/subspace_{system.name}.png and .pdf; {summary(maps, sub)}")


STUDIES = ("predicted_vs_simulated", "optimal_coordinates", "swimmer_gaits", "cassie_gaits", "validate_with_multibody",
           "paper_figures", "subspace_figures", "animations", "chain_sweep", "paper_scheme", "regenerate_results")


def cmd_study(args):
    import importlib
    import importlib.util

    if args.name not in STUDIES:
        raise UserError(f"unknown study {args.name!r}; studies: {', '.join(STUDIES)}")
    try:  # installed: the studies ship inside the package
        module = importlib.import_module(f"drake_geomp.studies.{args.name}")
    except ModuleNotFoundError:  # a source checkout run in place: studies/ beside the package
        from .models import models_dir

        spec = importlib.util.spec_from_file_location(args.name, models_dir().parent / "studies" / f"{args.name}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    module.main(args.study_args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-geomp",
        description="Geometric motion planning of locomoting robots, built on Drake.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("systems", help="list the shipped systems", description="List the shipped systems with their group and shape dimension n.")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_systems)

    p = sub.add_parser("connection", help="local connection, metric and CCF at a shape",
                       description="Local connection A (xi = -A r_dot, body frame), cost metric and constraint curvature D(-A) at one shape.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--shape", required=True, help="comma-separated shape values r_1,...,r_n")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_connection)

    p = sub.add_parser("displacement", help="exact displacement, BVI and cBVI of a gait",
                       description="Net displacement over one period of a gait, from g = identity: exact (reconstruction "
                                   "equation), BVI and cBVI, with path length, effort and efficiency.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file (keys system, order, a0, a, b)")
    p.add_argument("--coordinates", choices=["original", "optimal"], default="original",
                   help="body frame: the system's original one, or optimal coordinates for this gait")
    p.add_argument("--integrator", choices=["simulator", "fast"], default="simulator",
                   help="exact displacement from Drake's error-controlled Simulator or the fixed-step Magnus integrator")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_displacement)

    p = sub.add_parser("coordinates", help="optimal coordinates for a gait",
                       description="Gait-based optimal coordinates: beta at the samples along the gait, the RBF settings, "
                                   "and the oscillation of each direction over the cycle in the original and optimal frames.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_coordinates)

    p = sub.add_parser("optimize", help="optimise a gait for efficiency",
                       description="Maximise the efficiency of a gait in one direction (cBVI in the gait's optimal "
                                   "coordinates, analytic gradient, joint limits as constraints). Writes DIR/gait.json, "
                                   "DIR/result.json and DIR/config.yaml. Ctrl-C keeps the best gait so far.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--direction", help="x, y, theta (SE2) or roll, pitch, yaw (SO3); default: the system's")
    p.add_argument("--init", default="circle", help="initial gait: 'circle' or a gait JSON file")
    p.add_argument("--solver", choices=["snopt", "ipopt"], default="snopt")
    p.add_argument("--max-iterations", type=int, default=300)
    p.add_argument("--time-limit", type=float, default=0.0, help="stop after this many seconds, keeping the best gait")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=cmd_optimize)

    p = sub.add_parser("animate", help="Meshcat animation of a gait as self-contained HTML",
                       description="Record the robot running the gait for a few cycles (body moving as the "
                                   "reconstruction says) and save a Meshcat HTML file that plays offline.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file")
    p.add_argument("--out", required=True, help="output .html file")
    p.add_argument("--cycles", type=int, default=3)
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
    p.add_argument("--grid", type=int, default=25, help="grid points per axis")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("study", help="run a study script", description="Run one of the studies: "
                       + ", ".join(STUDIES) + ". Arguments after the name go to the study (--help lists them).")
    p.add_argument("name", help="study name")
    p.add_argument("study_args", nargs=argparse.REMAINDER, help="arguments of the study")
    p.set_defaults(func=cmd_study)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except UserError as e:
        if args.debug:
            traceback.print_exc()
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # an internal error: say so, with the traceback on request
        if args.debug:
            traceback.print_exc()
        print(f"internal error: {type(e).__name__}: {e} (run with --debug for the traceback)", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
