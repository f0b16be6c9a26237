"""The read-only questions about a system or gait: ``systems``, ``connection``, ``displacement``, ``coordinates``."""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from .arguments import parse_numbers, positive_float, print_result

ANGULAR_VELOCITY_HELP = ("free-floating SO3 systems: the body frame's angular velocity at t = 0 [rad/s, body frame], "
                         "which sets the conserved angular momentum")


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
    from ..analysis.heading_of_travel import heading_text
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
        lines = [f"{system.name}: one period of {args.gait} ({names}, in the {out['frame']})"]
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
        lines.append(f"  efficiency ({out['direction']}, in the {out['frame']}) {out['efficiency']:.6g}")
        lines.append(f"  heading {heading_text(out['heading'])}")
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


def add_query_commands(sub) -> None:
    """systems, connection, displacement, coordinates: read-only questions about a system or gait."""
    p = sub.add_parser("systems", help="list the shipped systems", description="List the shipped systems with their group and shape dimension n.")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_systems)

    p = sub.add_parser("connection", help="local connection, metric and CCF at a shape",
                       description="Local connection A (xi = -A r_dot, body frame), cost metric and constraint curvature D(-A) at one shape.")
    p.add_argument("system", help="a shipped system name, swimmer_N (N links, 3 to 201), or the path of a system .yaml")
    p.add_argument("--shape", required=True, help="comma-separated shape values r_1,...,r_n")
    p.add_argument("--initial-angular-velocity", metavar="WX,WY,WZ", help=ANGULAR_VELOCITY_HELP
                   + "; shows the locked inertia's inverse and the drift of that momentum beside A (default: none, zero momentum)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_connection)

    p = sub.add_parser("displacement", help="exact displacement, BVI, cBVI and the Magnus series of a gait",
                       description="Net displacement over one period of a gait, from g = identity: exact (reconstruction "
                                   "equation), BVI, cBVI and the Magnus series to order 3 (magnus3), with path length, "
                                   "effort and efficiency.")
    p.add_argument("system", help="a shipped system name, swimmer_N (N links, 3 to 201), or the path of a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file (keys system, order, a0, a, b)")
    p.add_argument("--direction", help="direction of the reported efficiency: x, y, theta (SE2) or roll, pitch, "
                                       "yaw (SO3: rotation-vector components); default: the system's")
    p.add_argument("--coordinates", choices=["original", "optimal"], default="original",
                   help="body frame: the system's original one, or optimal coordinates for this gait")
    p.add_argument("--integrator", choices=["simulator", "fast"], default="simulator",
                   help="exact displacement from Drake's error-controlled Simulator or the fixed-step Magnus integrator")
    p.add_argument("--initial-angular-velocity", metavar="WX,WY,WZ", help=ANGULAR_VELOCITY_HELP
                   + ", the shape moving as the gait says; adds the displacement with that momentum's drift "
                   "(default: none, zero momentum)")
    p.add_argument("--period", type=positive_float, default=None,
                   help="the gait's period [s] with --initial-angular-velocity (default: 1)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_displacement)

    p = sub.add_parser("coordinates", help="optimal coordinates for a gait",
                       description="Gait-based optimal coordinates: beta at the samples along the gait, the RBF settings, "
                                   "and the oscillation of each direction over the cycle in the original and optimal frames.")
    p.add_argument("system", help="a shipped system name, swimmer_N (N links, 3 to 201), or the path of a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_coordinates)
