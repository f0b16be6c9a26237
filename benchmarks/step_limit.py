"""What limiting SNOPT's first steps gives the rounds that re-solve the coordinates, measured in one run.

A round that re-solves the optimal coordinates at every evaluation, with
their exact derivative, starts from the previous round's optimum with a
fresh quasi-Newton Hessian. With
SNOPT's default "Major step limit" of 2 (a line search may move the
variables by 2 (1 + |y|)) its first steps can throw a long chain's gait far
from that optimum; the default of ``drake-geomp optimize`` is 0.5
(``optimization/gait_program.LIVE_STEP_LIMIT``). For swimmers of n + 1
links, the default optimisation from the reference gait runs with each
limit, each in a child process of its own (the same run as
``benchmarks/gait_optimization.py``, with a budget passed as the time
limit): wall and processor time, evaluations, the efficiency reached in the
gait's own optimal coordinates, and the ratio of processor times. Writes
``step_limit.md`` and ``step_limit.png``.

    python benchmarks/step_limit.py [--n 11 19 29 49 99] [--budget 300] [--out results/benchmarks]
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import _common as common  # first: it pins the BLAS threads
import gait_optimization as runs

DIMENSIONS = (11, 19, 29, 49, 99)
LIMITS = (2.0, 0.5)  # SNOPT's default (the lever off), the default of drake-geomp optimize
COLUMNS = ("n", "links", "step limit", "time [s]", "cpu [s]", "evaluations", "efficiency (own coordinates)",
           "band kept", "outcome")
RESULT_MARK = "STEP_LIMIT_ROW "


def child_main(n: int, limit: float, budget: float) -> None:
    from drake_geomp.optimization import gait_program

    gait_program.LIVE_STEP_LIMIT = limit
    row = runs.run_method(n, "default", budget)
    row["step limit"] = limit
    print(RESULT_MARK + json.dumps(row), flush=True)


def run_in_child(n: int, limit: float, budget: float) -> dict:
    command = [sys.executable, str(Path(__file__).resolve()), "--child", str(n), str(limit), "--budget", str(budget)]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=2 * budget + 120)
    except subprocess.TimeoutExpired:
        return {"n": n, "links": n + 1, "step limit": limit, "outcome": "killed"}
    lines = [line for line in done.stdout.splitlines() if line.startswith(RESULT_MARK)]
    if done.returncode != 0 or not lines:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        return {"n": n, "links": n + 1, "step limit": limit, "outcome": f"failed: {tail[:120]}"}
    return json.loads(lines[-1][len(RESULT_MARK):])


def ratios(rows) -> list:
    """(n, processor time with SNOPT's default limit over the default's, efficiency difference)."""
    out = []
    for n in sorted({r["n"] for r in rows}):
        pair = {r["step limit"]: r for r in rows if r["n"] == n and "cpu [s]" in r}
        if len(pair) == 2:
            off, on = pair[LIMITS[0]], pair[LIMITS[1]]
            out.append((n, off["cpu [s]"] / on["cpu [s]"],
                        on["efficiency (own coordinates)"] - off["efficiency (own coordinates)"]))
    return out


def report(rows, budget, state, argv) -> str:
    lines = ["# SNOPT's step limit in the rounds that re-solve the coordinates", "",
             common.provenance_note(state, argv), "",
             " ".join(__doc__.split("\n\n")[1].split()) + f" Budget: {budget:g} s per run.", "",
             common.markdown_table(COLUMNS, rows), ""]
    for n, ratio, gain in ratios(rows):
        lines.append(f"- n = {n} ({n + 1} links): processor time with the limit {LIMITS[0]:g} over {LIMITS[1]:g}: "
                     f"{ratio:.2f}x; efficiency reached with {LIMITS[1]:g} minus with {LIMITS[0]:g}: {gain:+.2e}")
    return "\n".join(lines) + "\n"


def figure(rows, out_dir) -> Path:
    fig, ax = common.loglog_axes("The default optimisation of swimmers of n + 1 links, by SNOPT's step limit",
                                 "processor time [s]")
    for limit, style in zip(LIMITS, ("s--", "o-")):
        done = sorted((r["n"], r["cpu [s]"]) for r in rows if r.get("step limit") == limit and "cpu [s]" in r)
        if done:
            label = f"Major step limit {limit:g}" + (" (SNOPT's default)" if limit == LIMITS[0] else " (the default)")
            ax.plot(*zip(*done), style, label=label)
    common.set_n_ticks(ax, sorted({r["n"] for r in rows}))
    ax.legend()
    return common.save_png(fig, out_dir, "step_limit")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, nargs="+", default=list(DIMENSIONS))
    parser.add_argument("--budget", type=float, default=300.0, help="seconds per run (default 300)")
    parser.add_argument("--out", default=str(common.RESULTS))
    parser.add_argument("--child", nargs=2, metavar=("N", "LIMIT"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        return child_main(int(args.child[0]), float(args.child[1]), args.budget)
    state = common.machine_state()
    rows = []
    for n in args.n:
        for limit in LIMITS:
            start = time.perf_counter()
            rows.append(run_in_child(n, limit, args.budget))
            print(f"n = {n}, step limit {limit:g}: {time.perf_counter() - start:.1f} s, "
                  + ", ".join(f"{k} {common.cell(v)}" for k, v in rows[-1].items() if k in COLUMNS[4:]), flush=True)
    print("wrote", common.write_markdown(args.out, "step_limit", report(rows, args.budget, state, argv)))
    print("wrote", figure(rows, args.out))


if __name__ == "__main__":
    main()
