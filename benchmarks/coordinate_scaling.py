"""Cost of optimal coordinates against the shape dimension n: gait-based (linear) against the full grid (exponential).

Gait-based method (RBFs at samples along the gait): the swimmer of n + 1
links, n = 2 ... 49, its reference gait; wall time split into sampling the
connection and the least-squares solves, peak Python memory (tracemalloc),
and fitted growth exponents (time ~ n^p).

Full-grid baseline (the prior approach): m nodes per axis over the gait's
bounding box, n = 2, 3, ... until the next grid is predicted to pass the
time or memory budget; the growth per added dimension shows the exponential.

Writes ``coordinate_scaling.md`` (both tables, the exponents, the grid's
growth factor per dimension) and ``coordinate_scaling.png`` (time and peak
memory against n, log-log).

    python benchmarks/coordinate_scaling.py [--max-n 49] [--grid-nodes 9] [--budget-seconds 60] [--out results/benchmarks]
    python benchmarks/coordinate_scaling.py --quick    # n <= 11, grid up to 3-D, into out/benchmarks_quick
"""

import argparse
import time
import tracemalloc
from pathlib import Path

import _common as common  # first: it pins the BLAS threads; benchmarks/ is on the path of its scripts
import numpy as np

from drake_geomp.geometry import (
    arc_length_samples,
    default_settings,
    gait_box,
    grid_for_box,
    optimize_coordinates_from_samples,
    optimize_coordinates_on_grid,
)
from drake_geomp.mechanics import load_system
from drake_geomp.optimization import reference_gait

DIMENSIONS = (2, 3, 4, 5, 6, 8, 11, 14, 19, 24, 29, 39, 49)
GAIT_COLUMNS = ("n", "RBFs", "sample [s]", "solve [s]", "total [s]", "peak [MiB]")
GRID_COLUMNS = ("n", "nodes", "sample [s]", "solve [s]", "total [s]", "peak [MiB]", "grid / gait-based time")


def gait_based(system, traced: bool) -> dict:
    """One gait-based solve: times [s] of sampling and solving, peak traced memory [MiB] if ``traced``."""
    gait = reference_gait(system, 0.8)
    if traced:
        tracemalloc.start()
    t0 = time.perf_counter()
    N, c = default_settings(gait)
    _, r, tangents, _ = arc_length_samples(gait, N)
    A = system.evaluate(r, derivatives=False).A
    t1 = time.perf_counter()
    coords = optimize_coordinates_from_samples(system.config.group, r, tangents, A, c)
    t2 = time.perf_counter()
    peak = tracemalloc.get_traced_memory()[1] if traced else float("nan")
    if traced:
        tracemalloc.stop()
    return {"n": system.n, "RBFs": coords.rbf_count, "sample [s]": t1 - t0, "solve [s]": t2 - t1,
            "total [s]": t2 - t0, "peak [MiB]": peak / 2**20}


def best_gait_based(system, repeats: int) -> dict:
    """The fastest of ``repeats`` timed solves (after one to warm up), with the peak memory of a traced one."""
    gait_based(system, traced=False)
    row = min((gait_based(system, traced=False) for _ in range(repeats)), key=lambda r: r["total [s]"])
    row["peak [MiB]"] = gait_based(system, traced=True)["peak [MiB]"]
    return row


def grid_based(system, m: int) -> dict:
    """One full-grid solve with m nodes per axis: times [s], peak traced memory [MiB]."""
    lo, hi = gait_box(reference_gait(system, 0.8))
    axes = grid_for_box(lo, hi, m)
    tracemalloc.start()
    t0 = time.perf_counter()
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, system.n)
    A = system.evaluate(mesh, derivatives=False, check_limits=False).A
    t1 = time.perf_counter()
    optimize_coordinates_on_grid(system, axes, A_nodes=A)
    t2 = time.perf_counter()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return {"n": system.n, "nodes": m ** system.n, "sample [s]": t1 - t0, "solve [s]": t2 - t1,
            "total [s]": t2 - t0, "peak [MiB]": peak / 2**20}


def grid_sweep(max_n: int, m: int, budget_s: float, budget_mib: float, gait_rows, say=print):
    """Grid rows for n = 2, 3, ... until the next one is predicted past a budget; and why it stopped."""
    rows, stop = [], f"reached n = {max_n}"
    by_n = {r["n"]: r for r in gait_rows}
    for n in range(2, max_n + 1):
        if len(rows) >= 2:
            next_t = rows[-1]["total [s]"] ** 2 / rows[-2]["total [s]"]
            next_m = rows[-1]["peak [MiB]"] ** 2 / rows[-2]["peak [MiB]"]
            if next_t > budget_s or next_m > budget_mib:
                stop = (f"stopped before n = {n}: predicted {next_t:.0f} s and {next_m:.0f} MiB "
                        f"(budget {budget_s:g} s, {budget_mib:g} MiB)")
                break
        row = grid_based(load_system(f"swimmer_{n + 1}"), m)
        if n in by_n:
            row["grid / gait-based time"] = row["total [s]"] / by_n[n]["total [s]"]
        rows.append(row)
        say(" | ".join(common.cell(row.get(c, "")) for c in GRID_COLUMNS))
    return rows, stop


def report(gait_rows, grid_rows, stop, m, state, argv) -> str:
    n = [r["n"] for r in gait_rows]
    p = {c: common.fit_exponent(n, [r[c] for r in gait_rows]) for c in ("sample [s]", "solve [s]", "total [s]", "peak [MiB]")}
    text = ["# Optimal coordinates: cost against the shape dimension\n\n", common.provenance_note(state, argv),
            "\n## Gait-based (RBFs at samples along the reference gait)\n\n",
            "Swimmers of n + 1 links; each solve run once to warm up, then the fastest of the timed repeats; the grid's "
            "solves are timed once. Peak: the largest Python allocation traced during one solve (tracemalloc, "
            "numpy's arrays included; what compiled solvers such as scipy's sparse LU allocate "
            "inside is not traced, so the grid's figures are lower bounds).\n\n", common.markdown_table(GAIT_COLUMNS, gait_rows),
            f"\nGrowth exponents over n = {min(n)} ... {max(n)} (~ n^p): sampling {p['sample [s]']:.2f}, solve "
            f"{p['solve [s]']:.2f}, total {p['total [s]']:.2f}, peak memory {p['peak [MiB]']:.2f}.\n",
            f"\n## Full-grid baseline ({m} nodes per axis over the gait's bounding box)\n\n",
            common.markdown_table(GRID_COLUMNS, grid_rows), f"\nThe sweep {stop}.\n"]
    if len(grid_rows) >= 2:
        per_dim = np.exp(np.polyfit([r["n"] for r in grid_rows], np.log([r["total [s]"] for r in grid_rows]), 1)[0])
        text.append(f"The grid's time grows x{per_dim:.1f} per added shape dimension (exponential in n); "
                    f"its nodes x{m}.\n")
    return "".join(text)


def figure(gait_rows, grid_rows, m, out_dir) -> Path:
    n = [r["n"] for r in gait_rows]
    fig, axes = common.pyplot().subplots(1, 2, figsize=(11, 4.3))
    for ax, column, label in zip(axes, ("total [s]", "peak [MiB]"), ("wall time [s]", "peak traced memory [MiB]")):
        p = common.fit_exponent(n, [r[column] for r in gait_rows])
        ax.loglog(n, [r[column] for r in gait_rows], "o-", label=f"gait-based: n^{p:.2f}")
        ax.loglog([r["n"] for r in grid_rows], [r[column] for r in grid_rows], "s-", label=f"full grid, {m} nodes per axis")
        common.reference_slope(ax, n, n[0], gait_rows[0][column], 1.0)
        ax.set_xlabel("shape variables n")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.25)
        common.set_n_ticks(ax, [d for d in n if d in (2, 3, 4, 6, 11, 19, 29, 49)])
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    fig.suptitle("Optimal coordinates of the reference gait (swimmers of n + 1 links)", fontsize=11)
    return common.save_png(fig, out_dir, "coordinate_scaling")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--max-n", type=int, default=49)
    parser.add_argument("--grid-nodes", type=int, default=9, help="grid nodes per axis for the baseline")
    parser.add_argument("--budget-seconds", type=float, default=60.0, help="skip a grid predicted to take longer")
    parser.add_argument("--budget-mib", type=float, default=4096.0, help="skip a grid predicted to need more memory")
    parser.add_argument("--repeats", type=int, default=3, help="timed gait-based solves per n (the fastest is kept)")
    parser.add_argument("--out", help="output folder (default results/benchmarks; --quick: out/benchmarks_quick)")
    parser.add_argument("--quick", action="store_true", help="n <= 11 and a grid budget of 2 s")
    args = parser.parse_args(argv)
    state = common.machine_state()
    max_n = min(args.max_n, 11) if args.quick else args.max_n
    budget = 2.0 if args.quick else args.budget_seconds
    out = Path(args.out) if args.out else (common.QUICK_OUT if args.quick else common.RESULTS)
    print(" | ".join(GAIT_COLUMNS))
    gait_rows = []
    for n in (d for d in DIMENSIONS if d <= max_n):
        gait_rows.append(best_gait_based(load_system(f"swimmer_{n + 1}"), args.repeats))
        print(" | ".join(common.cell(gait_rows[-1][c]) for c in GAIT_COLUMNS), flush=True)
    print(" | ".join(GRID_COLUMNS))
    grid_rows, stop = grid_sweep(max_n, args.grid_nodes, budget, args.budget_mib, gait_rows)
    md = common.write_markdown(out, "coordinate_scaling", report(gait_rows, grid_rows, stop, args.grid_nodes, state, argv))
    png = figure(gait_rows, grid_rows, args.grid_nodes, out)
    print(f"wrote {md} and {png}")
    return gait_rows, grid_rows


if __name__ == "__main__":
    main()
