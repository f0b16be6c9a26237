"""What a gait family costs: members by continuation against cold fixed-step solves, and the targets.

For each case, from the published max-efficiency gait (``results/gaits``):

- ``family``: a family of ``--members`` steps along x (the default ladder's
  first members, nearest the max-efficiency step first), each started from
  its neighbour (``optimization/gait_family.follow_family``);
- ``grid``: a steering grid of 5 steps in x times 5 steers in theta
  (``follow_grid``, steers 0 and +-1, +-2 times ``--steer``);
- ``cold``: for three of the family's steps, the same fixed step solved
  cold, from the default seed of ``optimize`` (``--init curvature``), and a
  cold max-efficiency ``optimize`` from that seed.

Prints and writes ``gait_families.md`` (per case: members, solved, wall
time, evaluations per member; the evaluations of each member against the
cold solve of the same step, as a ratio) and the targets of the
gait-families work: a 16-member family of swimmer_12 along x under 60 s,
a 5 x 5 grid of swimmer_6 under 120 s, each member in continuation fewer
evaluations than a cold solve.

    python benchmarks/gait_families.py [--members 16] [--steer 0.1] [--cases family grid] [--family-system swimmer_12]
        [--out results/benchmarks]
"""

import argparse
import dataclasses as dc
import time
from pathlib import Path

import _common as common  # first: it pins the BLAS threads


def _setup(name):
    from drake_geomp.geometry import Gait
    from drake_geomp.mechanics import load_system
    from drake_geomp.optimization import GaitOptimizationOptions, SolverOptions, verify_gait

    system = load_system(name)
    optimum = Gait.load(common.REPO / "results" / "gaits" / f"{name}.json")
    options = GaitOptimizationOptions(solver=SolverOptions(progress_every=0))
    _, exact, _, _ = verify_gait(system, optimum, 0, options)
    return system, optimum, options, float(exact.vector[0])


def family_case(name: str, members: int) -> tuple:
    """(row, members) of a family of ``members`` steps of ``name`` along x from its published optimum."""
    from drake_geomp.optimization import default_steps, follow_family

    system, optimum, options, s_opt = _setup(name)
    down, up = default_steps(s_opt)
    ladder = sorted(down + up, key=lambda s: abs(abs(s) / s_opt - 1))[:members - 1]
    start = time.perf_counter()
    found = follow_family(system, optimum, "x", s_opt, options, steps=ladder, progress=None)
    wall = time.perf_counter() - start
    evaluations = [m.result.evaluations for m in found]
    return {"case": f"{name} family along x", "members": len(found), "solved": sum(m.solved for m in found),
            "wall_s": wall, "evaluations_mean": sum(evaluations) / len(evaluations)}, found


def grid_case(name: str, steer: float) -> dict:
    from drake_geomp.optimization import GRID_STEPS, follow_grid

    system, optimum, options, s_opt = _setup(name)
    start = time.perf_counter()
    found = follow_grid(system, optimum, "x", s_opt, "theta", [f * s_opt for f in GRID_STEPS],
                        [-2 * steer, -steer, steer, 2 * steer], options, progress=None)
    wall = time.perf_counter() - start
    evaluations = [m.result.evaluations for m in found]
    return {"case": f"{name} 5 x 5 grid in (x, theta)", "members": len(found), "solved": sum(m.solved for m in found),
            "wall_s": wall, "evaluations_mean": sum(evaluations) / len(evaluations)}


def cold_ratios(name: str, members, picks: int = 3) -> list:
    """Each picked member's evaluations over those of the same fixed step solved cold from the default seed."""
    from drake_geomp.app import initial_seeds
    from drake_geomp.optimization import optimize_gait

    system, _, options, s_opt = _setup(name)
    seed = initial_seeds(system, "curvature", 0)[0][1]
    chosen = sorted((m for m in members if m.solved), key=lambda m: abs(m.step))
    chosen = [chosen[i] for i in sorted({0, len(chosen) // 2, len(chosen) - 1})][:picks]
    rows = []
    for m in chosen:
        start = time.perf_counter()
        cold = optimize_gait(system, seed, options=dc.replace(options, step={"x": m.step}), progress=None)
        rows.append({"case": name, "step / s_opt": m.step / s_opt, "continuation evaluations": m.result.evaluations,
                     "cold evaluations": cold.evaluations, "ratio": m.result.evaluations / cold.evaluations,
                     "continuation cost": m.result.cost_exact, "cold cost": cold.cost_exact, "cold outcome": cold.outcome,
                     "cold wall_s": time.perf_counter() - start})
    best = optimize_gait(system, seed, options=options, progress=None)
    rows.append({"case": name, "step / s_opt": float("nan"), "continuation evaluations": float("nan"),
                 "cold evaluations": best.evaluations, "ratio": float("nan"), "cold outcome":
                 f"max-efficiency optimize: {best.outcome}"})
    return rows


def report(cases, ratios, state, argv) -> str:
    text = "# Gait families: continuation against cold solves\n\n" + common.provenance_note(state, argv) + "\n"
    text += common.markdown_table(("case", "members", "solved", "wall_s", "evaluations_mean"), cases) + "\n"
    text += common.markdown_table(("case", "step / s_opt", "continuation evaluations", "cold evaluations", "ratio",
                                   "continuation cost", "cold cost", "cold outcome"), ratios) + "\n"
    text += "## Targets\n\n"
    for case, limit in (("swimmer_12 family along x", 60.0), ("swimmer_6 5 x 5 grid in (x, theta)", 120.0)):
        row = next((c for c in cases if c["case"] == case), None)
        if row:
            text += common.check_line(f"{case} under {limit:g} s", f"{row['wall_s']:.1f} s ({row['members']} members)",
                                      row["wall_s"] < limit)
    measured = [r["ratio"] for r in ratios if r["ratio"] == r["ratio"]]
    if measured:
        text += common.check_line("each member in continuation fewer evaluations than a cold solve",
                                  f"ratios {', '.join(f'{r:.2f}' for r in measured)}", max(measured) < 1)
    return text


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--members", type=int, default=16)
    parser.add_argument("--steer", type=float, default=0.1, help="the grid's steer unit in theta [rad per cycle]")
    parser.add_argument("--cases", nargs="+", choices=("family", "grid"), default=["family", "grid"])
    parser.add_argument("--family-system", default="swimmer_12")
    parser.add_argument("--out", default=str(common.RESULTS))
    args = parser.parse_args(argv)
    state = common.machine_state()
    cases, ratios = [], []
    if "family" in args.cases:
        row, members = family_case(args.family_system, args.members)
        cases.append(row)
        print(row, flush=True)
        ratios += cold_ratios(args.family_system, members)
        common.write_markdown(Path(args.out), "gait_families", report(cases, ratios, state, argv))
    if "grid" in args.cases:
        cases.append(grid_case("swimmer_6", args.steer))
        print(cases[-1], flush=True)
        common.write_markdown(Path(args.out), "gait_families", report(cases, ratios, state, argv))
    return cases, ratios


if __name__ == "__main__":
    main()
