"""How long a plan takes: a swimmer_6 goal 3 body lengths away with a 90 degree turn, and a Cassie re-orientation,
the gaits already at hand.

The gaits are gathered first and not timed (the published families and
max-efficiency gaits, and for a kind with none the gait ``drake-geomp plan``
would optimise: ``app.plan_runs``); then ``planning.plan_to`` is timed,
the least processor time of ``--repeats`` runs, for each case. Prints and
writes ``motion_planning.md`` (and ``motion_planning.png``, the times) with the targets of the planning work: the
swimmer_6 plan under 10 s, the Cassie re-orientation under 60 s.

The re-orientation (``--rotation-systems``): cassie_full, tumbling at (0.05, 0.2, 0.05) rad/s at the start, to
the rotation vector (0.39, 1.47, 0.45) rad at 10 s (the study's tumbling case), from the published gaits about
each body axis
(``results/gaits/``, ``systems/primitives/``); ``planning.plan_rotation`` is timed whole: the solve
with the drift and the check of the robot's limits on the schedule.

    python benchmarks/motion_planning.py [--systems swimmer_3 swimmer_6] [--rotation-systems cassie_full]
        [--repeats 3] [--out results/benchmarks]
"""

import argparse
import math
import sys
import time
from pathlib import Path

import _common as common  # first: it pins the BLAS threads
import numpy as np

from drake_geomp.app import plan_primitives, rotation_primitives_for
from drake_geomp.mechanics import cached_system
from drake_geomp.planning import (
    PlanRequest,
    RotationRequest,
    anchored,
    goal_pose,
    goal_rotation,
    plan_rotation,
    plan_to,
)

TARGET_S = 10.0
DISTANCE, BEARING, TURN = 3.0, 0.4, math.pi / 2
ROTATION_TARGET_S = 60.0
# The tumbling case of studies/motion_planning.py: upright at 10 s.
ROTATION_GOAL, ROTATION_OMEGA, ROTATION_TIME = (0.39, 1.47, 0.45), (0.05, 0.2, 0.05), 10.0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--systems", nargs="+", default=["swimmer_3", "swimmer_6"])
    parser.add_argument("--rotation-systems", nargs="*", default=["cassie_full"])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", default=str(common.RESULTS))
    args = parser.parse_args(argv)
    state = common.machine_state()
    goal = (DISTANCE * math.cos(BEARING), DISTANCE * math.sin(BEARING), TURN)
    rows = []
    for name in args.systems:
        system = cached_system(name)
        t0 = time.perf_counter()
        prims = anchored(system, plan_primitives(system, {}, common.REPO / "results", print, {}))
        gather = time.perf_counter() - t0
        plans = []
        seconds = common.best_time(lambda: plans.append(plan_to(system, prims, PlanRequest(goal_pose(*goal)))),
                                   args.repeats)
        plan = plans[-1]
        rows.append({"system": name, "goal": ", ".join(f"{v:.4g}" for v in goal), "cycles": plan.cycles,
                     "cost": plan.cost, "plan_s": seconds, "gaits_s (not timed)": gather,
                     "x gaits": len(prims.of("x")), "theta gaits": len(prims.of("theta"))})
        print(f"{name}: {plan.cycles} cycles, cost {plan.cost:.4g}, planned in {seconds:.2f} s of processor time "
              f"(gathering the gaits took {gather:.1f} s)", flush=True)
    for name in args.rotation_systems:
        system = cached_system(name)
        t0 = time.perf_counter()
        prims = rotation_primitives_for(system, {}, common.REPO / "results", print, {})
        gather = time.perf_counter() - t0
        plans = []
        request = RotationRequest(goal_rotation(*ROTATION_GOAL), angular_velocity=np.array(ROTATION_OMEGA),
                                  time=ROTATION_TIME)
        seconds = common.best_time(lambda: plans.append(plan_rotation(system, prims, request)), args.repeats)
        plan = plans[-1]
        rows.append({"system": name, "goal": "rotation " + ", ".join(f"{v:.4g}" for v in ROTATION_GOAL)
                     + f" rad at {ROTATION_TIME:g} s, tumbling " + ", ".join(f"{v:.3g}" for v in ROTATION_OMEGA)
                     + " rad/s",
                     "cycles": plan.cycles, "cost": plan.cost, "plan_s": seconds, "gaits_s (not timed)": gather,
                     "x gaits": "", "theta gaits": ""})
        print(f"{name}: {plan.cycles} cycles of {plan.period:.3g} s, cost {plan.cost:.4g}, limits "
              f"{'hold' if plan.limits['holds'] else 'broken'}, planned in {seconds:.2f} s of processor time",
              flush=True)
    text = ["# Motion planning\n", common.provenance_note(state, sys.argv[1:] if argv is None else argv),
            "\nThe planar goal: 3 body lengths away at a bearing of 0.4 rad, the heading turned by 90 degrees; the "
            "rotation: cassie_full tumbling at (0.05, 0.2, 0.05) rad/s to the rotation vector (0.39, 1.47, 0.45) at "
            "10 s. Processor "
            "time of `plan_to` (`plan_rotation`), least of the repeats.\n\n",
            common.markdown_table(list(rows[0]), rows), "\n## Targets\n\n"]
    for row in rows:
        if row["system"] == "swimmer_6":
            text.append(common.check_line("a swimmer_6 plan 3 body lengths away with a 90 degree turn under 10 s",
                                          f"{row['plan_s']:.2f} s", row["plan_s"] < TARGET_S))
        if row["system"] == "cassie_full" and row["goal"].startswith("rotation"):
            text.append(common.check_line("a tumbling Cassie re-orientation plan under 60 s", f"{row['plan_s']:.2f} s",
                                          row["plan_s"] < ROTATION_TARGET_S))
    path = common.write_markdown(Path(args.out), "motion_planning", "".join(text))
    plt = common.pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 3.8))
    names = [r["system"] for r in rows]
    ax.bar(names, [r["plan_s"] for r in rows], color="tab:blue")
    ax.axhline(TARGET_S, color="tab:red", ls="--", label=f"target for swimmer_6: {TARGET_S:g} s")
    if args.rotation_systems:
        ax.axhline(ROTATION_TARGET_S, color="tab:purple", ls=":", label=f"target for Cassie: {ROTATION_TARGET_S:g} s")
        ax.set_yscale("log")
    for i, r in enumerate(rows):
        ax.text(i, r["plan_s"], f"{r['plan_s']:.2f} s, {r['cycles']} cycles", ha="center", va="bottom", fontsize=9)
    ax.set_ylabel("processor time of plan_to [s]")
    ax.set_title("A plan 3 body lengths away with a 90 degree turn; a Cassie re-orientation")
    ax.legend(fontsize=8)
    common.save_png(fig, Path(args.out), "motion_planning")
    print(f"wrote {path} and its figure")


if __name__ == "__main__":
    main()
