"""Time of the local connection A alone, of A with its derivative along the gait, and of the full tensors.

For swimmers of n + 1 links (n = 2 ... 49 shape variables), at the shape
points one exact-objective evaluation uses (24 Magnus steps x 3 Gauss
points = 72 points on the reference gait, in one batch):

- ``A``: ``evaluate(r, derivatives=False)``, the connection (and metric) alone;
- ``along``: ``evaluate_along(r, v)``, A, d(A v)/dr, M and d(v^T M v)/dr,
  what the gait objective needs;
- ``full``: ``evaluate(r)``, with the (d, n, n) and (n, n, n) tensors.

Writes ``connection.md`` (times per shape point, the ratios along/A and
full/A, fitted growth exponents time ~ n^p, the check along/A <= 3) and
``connection.png`` (log-log time against n).

    python benchmarks/connection.py [--n 2 5 11 19 29 39 49] [--repeats 5] [--out results/benchmarks]
    python benchmarks/connection.py --quick      # n = 2, 5, 11, 2 repeats, into out/benchmarks_quick
"""

import argparse
from pathlib import Path

import _common as common  # first: it pins the BLAS threads; benchmarks/ is on the path of its scripts
import numpy as np

from drake_geomp.geometry import G3_NODES
from drake_geomp.mechanics import load_system
from drake_geomp.optimization import reference_gait

DIMENSIONS = (2, 5, 11, 19, 29, 39, 49)
QUICK_DIMENSIONS = (2, 5, 11)
STEPS = 24  # Magnus steps of one exact-objective evaluation (3 Gauss points each)
# A with its derivative along the gait may cost at most this many times A alone.
ALONG_RATIO_TARGET = 3.0
COLUMNS = ("n", "links", "points", "A [ms/pt]", "along [ms/pt]", "full [ms/pt]", "along/A", "full/A")


def gait_points(system, steps: int = STEPS):
    """Shapes r and velocities v (P, n) at the Gauss points of ``steps`` steps of the reference gait."""
    gait = reference_gait(system, 0.8)
    t = ((np.arange(steps)[:, None] + G3_NODES[None]) * (2 * np.pi / steps)).reshape(-1)
    return gait(t), gait(t, 1)


def measure(n: int, repeats: int) -> dict:
    """One row: the three times per shape point [s] for the (n + 1)-link swimmer."""
    system = load_system(f"swimmer_{n + 1}")
    r, v = gait_points(system)
    P = len(r)
    calls = {"A": lambda: system.evaluate(r, derivatives=False, check_limits=False),
             "along": lambda: system.evaluate_along(r, v, check_limits=False),
             "full": lambda: system.evaluate(r, derivatives=True, check_limits=False)}
    for fn in calls.values():  # warm up (first calls allocate)
        fn()
    t = {k: common.best_time(fn, repeats) / P for k, fn in calls.items()}
    return {"n": n, "links": n + 1, "points": P, "A [ms/pt]": 1e3 * t["A"], "along [ms/pt]": 1e3 * t["along"],
            "full [ms/pt]": 1e3 * t["full"], "along/A": t["along"] / t["A"], "full/A": t["full"] / t["A"]}


def exponents(rows) -> dict:
    n = [r["n"] for r in rows]
    return {k: common.fit_exponent(n, [r[f"{k} [ms/pt]"] for r in rows]) for k in ("A", "along", "full")}


def report(rows, state, argv) -> str:
    """The markdown: provenance, the table, the exponents, the check."""
    p = exponents(rows)
    n = [r["n"] for r in rows]
    worst = max(rows, key=lambda r: r["along/A"])
    text = ["# Local connection: A alone, along the gait, and the full tensors\n\n", common.provenance_note(state, argv),
            f"\nProcessor times per shape point (one BLAS thread), the best of the repeats, at the {rows[0]['points']} shape points of one "
            f"exact-objective evaluation ({STEPS} steps x 3 Gauss points on the reference gait), one batch each. "
            "`A`: `evaluate(r, derivatives=False)`; `along`: `evaluate_along(r, v)` (A, d(A v)/dr, M, "
            "d(v^T M v)/dr: what the objective needs); `full`: `evaluate(r)` (dA/dr and dM/dr as whole tensors).\n\n",
            common.markdown_table(COLUMNS, rows),
            f"\nGrowth exponents over n = {min(n)} ... {max(n)} (time ~ n^p): A {p['A']:.2f}, along "
            f"{p['along']:.2f}, full {p['full']:.2f}.\n\n## Target\n\n",
            common.check_line(f"A + dA/dr along the gait at most {ALONG_RATIO_TARGET:g} times A at every n",
                              f"largest along/A {worst['along/A']:.2f} (n = {worst['n']})",
                              worst["along/A"] <= ALONG_RATIO_TARGET)]
    return "".join(text)


def figure(rows, out_dir) -> Path:
    n = [r["n"] for r in rows]
    p = exponents(rows)
    fig, ax = common.loglog_axes(f"Local connection at {rows[0]['points']} shape points (swimmers of n + 1 links)",
                                 "time per shape point [ms]")
    for key, style, label in (("full", "s-", "full evaluate (dA/dr, dM/dr tensors)"),
                              ("along", "o-", "evaluate_along (A, d(A v)/dr, M, d(v'Mv)/dr)"),
                              ("A", "^-", "A alone")):
        ax.plot(n, [r[f"{key} [ms/pt]"] for r in rows], style, label=f"{label}: n^{p[key]:.2f}")
    common.reference_slope(ax, n, n[0], rows[0]["A [ms/pt]"] * 0.5, 1.0)
    common.reference_slope(ax, n, n[0], rows[0]["A [ms/pt]"] * 0.5, 2.0, "k:")
    common.set_n_ticks(ax, n)
    ax.legend(fontsize=8, loc="upper left")
    return common.save_png(fig, out_dir, "connection")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, nargs="+", help="shape dimensions (swimmers of n + 1 links)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", help="output folder (default results/benchmarks; --quick: out/benchmarks_quick)")
    parser.add_argument("--quick", action="store_true", help="n = 2, 5, 11 and 2 repeats")
    args = parser.parse_args(argv)
    state = common.machine_state()
    dims = args.n or (QUICK_DIMENSIONS if args.quick else DIMENSIONS)
    repeats = 2 if args.quick else args.repeats
    out = Path(args.out) if args.out else (common.QUICK_OUT if args.quick else common.RESULTS)
    print(" | ".join(COLUMNS))
    rows = []
    for n in dims:
        rows.append(measure(n, repeats))
        print(" | ".join(common.cell(rows[-1][c]) for c in COLUMNS), flush=True)
    md = common.write_markdown(out, "connection", report(rows, state, argv))
    png = figure(rows, out)
    print(f"wrote {md} and {png}")
    return rows


if __name__ == "__main__":
    main()
