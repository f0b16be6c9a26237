"""``drake-geomp check``: can a robot run this gait (self-collision, joint limits, torque and speed at a period)?

Exit 0 when the gait is feasible, 1 with one line naming the first
violation when it is not (the full report is printed first). ``--json``
gives the margin of every limit (``margins``: per shape variable and per
joint of the plant, coupled and locked ones included, per motor's torque,
per joint's speed, per pair of bodies that may collide).
"""

from __future__ import annotations

import argparse
import sys

from .arguments import parse_number, print_result


def positive_float(text: str) -> float:
    value = parse_number(text, float, "a number > 0")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{text} is not positive; give a number > 0")
    return value


# Periods a gait may be run at [s]: below the shortest the rates overflow, nothing physical runs so fast or slow.
MIN_PERIOD, MAX_PERIOD = 1e-6, 1e6


def period_seconds(text: str) -> float:
    value = positive_float(text)
    if not MIN_PERIOD <= value <= MAX_PERIOD:
        raise argparse.ArgumentTypeError(f"{text} is out of range; give a period from {MIN_PERIOD:g} to "
                                         f"{MAX_PERIOD:g} seconds")
    return value


def cmd_check(args):
    from ..analysis.gait_feasibility import check_gait
    from ..analysis.heading_of_travel import heading_text
    from ..geometry.gait import Gait, check_gait_for
    from ..mechanics.actuator_limits import with_joint_limit
    from ..mechanics.systems import load_system

    system = load_system(args.system)
    if args.joint_limit is not None:
        system = with_joint_limit(system, args.joint_limit)
    gait = Gait.load(args.gait)
    check_gait_for(gait, system, args.gait)
    report = check_gait(system, gait, period=args.period)
    out = report.to_dict()
    out["gait"] = args.gait

    def fmt(value, spec):
        return "n/a" if value is None else format(value, spec)

    def text():
        pair = " and ".join(report.closest_pair) if report.closest_pair else "no pair may collide"
        lines = [f"{system.name}: {args.gait}: {'feasible' if report.feasible else 'not feasible'}",
                 f"  min_distance        {fmt(report.min_distance, '.4g')} m ({pair}"
                 + (f", phase {report.closest_phase:.3f} rad)" if report.closest_phase is not None else ")"),
                 f"  joint_limit_margin  {report.joint_limit_margin:.4g} rad ({report.joint_limit_where})",
                 f"  max_torque_ratio    {fmt(report.max_torque_ratio, '.4g')}",
                 f"  max_velocity_ratio  {fmt(report.max_velocity_ratio, '.4g')}",
                 "  period              " + (f"{report.period:.4g} s" if report.period is not None
                                                  else "any (the model declares no torque or speed limit)")
                 + ("" if report.period_given or report.period is None else " (where torque and speed reach their limits)")]
        if not report.period_given and report.period is not None:
            lines.append("  shortest_period     " + (f"{report.shortest_period:.4g} s" if report.shortest_period is not None
                                                     else "none: the gait collides or leaves its joint limits at any period"))
        if report.singular_distance is not None:
            lines.append(f"  singular_distance   {report.singular_distance:.4g} (relative conditioning of the "
                         f"constraints; at least {report.singular_limit:g} away from the shapes where they lose rank)")
        if report.displacement_per_period is not None:
            unit = "body lengths" if system.planar else "rad"
            lines.append(f"  displacement        {report.displacement_per_period:.6g} {unit} per period in "
                         f"{report.direction}, in the {report.frame}"
                         + (f", {report.rate:.4g} {report.rate_unit}" if report.rate is not None else ""))
        if report.heading is not None:
            lines.append(f"  heading             {heading_text(report.heading)}")
        return lines

    print_result(out, args.json, text)
    if not report.feasible:
        print(f"error: not feasible: {report.violations[0]}", file=sys.stderr)
        return 1
    return 0


def add_check_command(sub) -> None:
    p = sub.add_parser("check", help="can a robot run this gait: self-collision, limits, torque and speed at a period",
                       description="Check a gait for a real robot: the smallest signed distance between bodies that "
                                   "may collide over the cycle (Drake SceneGraph), the margin to the joint limits, and, "
                                   "at the period, the largest motor torque (Drake inverse dynamics, the base in free "
                                   "fall) and joint speed relative to the limits the model declares. Without --period: "
                                   "at the shortest period the limits allow, with what the gait then achieves. Exit 0 "
                                   "feasible, 1 not (one line names the first violation).")
    p.add_argument("system", help="a shipped system name, swimmer_N (N links, 3 to 201), or the path of a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file")
    p.add_argument("--period", type=period_seconds, default=None,
                   help=f"period of the gait in seconds ({MIN_PERIOD:g} to {MAX_PERIOD:g}) (default: the shortest period "
                        "at which the gait is feasible)")
    p.add_argument("--joint-limit", type=positive_float, default=None,
                   help="limit every shape variable to [-B, B] rad as well as its own limits (a real robot's range) "
                        "(default: its own limits only)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_check)


def add_executable_options(p) -> None:
    """Options of ``optimize`` for gaits a real robot can run."""
    p.add_argument("--collision-free", action="store_true",
                   help="keep every pair of bodies that may collide apart at the sampled phases (signed distance >= 0)")
    p.add_argument("--period", type=period_seconds, default=None,
                   help="keep the motor torques and joint speeds within the model's limits at this period [s] "
                        "(default: no torque or speed limit, unless --torque-limits)")
    p.add_argument("--torque-limits", action="store_true",
                   help="torque and speed limits at the initial gait's shortest feasible period (or at --period)")
    p.add_argument("--joint-limit", type=positive_float, default=None,
                   help="limit every shape variable to [-B, B] rad as well as its own limits (default: its own limits only)")
