"""Wall time, evaluations and peak memory of the gait optimisation for swimmers of 3 to 50 links, beside baselines.

For each shape dimension n (the swimmer of n + 1 links) and each method,
one optimisation from the default seed of ``drake-geomp optimize`` (the
reference gait), each in a child process of its own (so its peak resident
memory is its own), with a time budget passed as the time limit (the best
gait so far is kept and the row says "time limit"):

- ``default``: ``GaitOptimizationOptions()``, the exact objective in the
  gait's optimal coordinates, analytic gradients, SNOPT;
- ``identity``: the same objective with the coordinates held at the identity
  (``CoordinateOptions(optimal=False)``): what the optimal coordinates bring;
- ``paper``: the paper's scheme, the cBVI objective with the coordinates
  re-solved at every evaluation, one solve (as ``studies/paper_scheme.py``);
- ``direct``: SNOPT on the exact efficiency in the original frame with
  central finite-difference gradients over all coefficients.

Every gait reached is measured the same way: the exact efficiency (6th-order
Magnus) in the gait's own optimal coordinates, and whether it keeps the 1 %
band on the other directions there. A baseline that hits the budget at some
n is not run at larger n; the default runs at every n. Writes ``gait_optimization.md`` (a table per method,
the fitted growth exponent of the default's time, the target checks) and
``gait_optimization.png`` (log-log time against n).

    python benchmarks/gait_optimization.py [--n 2 5 8 11 19 29 39 49] [--methods default identity paper direct]
                                           [--budget 300] [--out results/benchmarks]
    python benchmarks/gait_optimization.py --quick    # n = 2, 3, budget 30 s, into out/benchmarks_quick
"""

import argparse
import csv
import json
import subprocess
import sys
import time
from pathlib import Path

import _common as common  # first: it pins the BLAS threads; benchmarks/ is on the path of its scripts
import numpy as np

DIMENSIONS = (2, 5, 11, 19, 29, 49, 99)
QUICK_DIMENSIONS = (2, 3)
METHODS = ("default", "identity", "paper", "direct")
LABELS = {"default": "default (exact, optimal coordinates)", "identity": "exact, identity coordinates",
          "paper": "paper's scheme (cBVI, re-solved per evaluation)", "direct": "direct, finite differences"}
TIME_LIMIT = "time limit"
RESULT_MARK = "BENCHMARK RESULT "
COLUMNS = ("n", "links", "time [s]", "cpu [s]", "evaluations", "time/evaluation [s]", "peak memory [MiB]",
           "efficiency (own coordinates)", "efficiency (original frame)", "band kept", "outcome")
# Targets of the default (issue 27).
TARGET_TIMES = {49: 60.0, 99: 300.0}
TARGET_MEMORY_MIB = 2048.0
# The all-size fit is reported beside the local growth between consecutive sizes from LOCAL_FROM on.
TARGET_EXPONENT = 1.5
TARGET_LOCAL_EXPONENT = 2.0
LOCAL_FROM = 11
OPTIMA_TOLERANCE = 1e-4


def default_seed(system):
    """The seed of ``drake-geomp optimize SYSTEM`` (``--init circle``)."""
    from drake_geomp.app import initial_gait

    return initial_gait(system, "circle", system.direction_index)


def method_options(method: str, budget: float):
    from drake_geomp.optimization import CoordinateOptions, GaitOptimizationOptions, SolverOptions

    solver = SolverOptions(time_limit=budget, progress_every=0)
    if method == "identity":
        return GaitOptimizationOptions(solver=solver, coordinates=CoordinateOptions(optimal=False))
    if method == "paper":
        return GaitOptimizationOptions(objective="cbvi", solver=SolverOptions(time_limit=budget, progress_every=0, rounds=1),
                                       coordinates=CoordinateOptions(update="evaluation",
                                                                     live_iterations=solver.max_iterations))
    return GaitOptimizationOptions(solver=solver)


def measured(system, gait) -> dict:
    """Exact efficiency in the gait's own optimal coordinates (band kept?) and in the original frame."""
    from drake_geomp.geometry import FourierParametrization, IdentityCoordinates
    from drake_geomp.optimization import ExactEfficiency, GaitOptimizationOptions, verify_gait

    options, k = GaitOptimizationOptions(), system.direction_index
    _, exact, _, violations = verify_gait(system, gait, k, options)
    param = FourierParametrization(gait.n, gait.order)
    original = ExactEfficiency(system, param, IdentityCoordinates(system.config.group), k, options)
    return {"efficiency (own coordinates)": exact.efficiency,
            "efficiency (original frame)": original(param.to_coefficients(gait)).efficiency,
            "band kept": "yes" if not any(v.constraint == "other directions band" for v in violations) else "no"}


def run_method(n: int, method: str, budget: float) -> dict:
    """One optimisation in this process: its row (without the peak memory)."""
    from drake_geomp.mechanics import load_system
    from drake_geomp.optimization import optimize_gait

    system = load_system(f"swimmer_{n + 1}")
    seed = default_seed(system)
    t0, cpu0 = time.perf_counter(), time.process_time()
    if method == "direct":
        gait, evaluations, outcome = direct_baseline(system, seed, deadline=t0 + budget)
    else:
        result = optimize_gait(system, seed, options=method_options(method, budget), progress=None)
        gait, evaluations, outcome = result.gait, result.evaluations, result.outcome
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    row = {"n": n, "links": n + 1, "method": method, "time [s]": elapsed, "cpu [s]": cpu, "evaluations": evaluations,
           "time/evaluation [s]": elapsed / max(evaluations, 1), "outcome": outcome}
    row.update(measured(system, gait))
    return row


def direct_baseline(system, gait, deadline: float, max_iterations: int = 300, band: float = 1e-2):
    """SNOPT on the exact efficiency (original frame), central finite-difference gradients.

    Returns (best gait, evaluations, outcome); past ``deadline`` the best
    point evaluated inside the band is kept and the outcome is "time limit".
    """
    from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue
    from pydrake.solvers import MathematicalProgram, SnoptSolver, SolverOptions

    from drake_geomp.geometry import FourierParametrization, Gait, integrate_samples, path_length, sample_gait
    from drake_geomp.optimization import LIMIT_MARGIN
    from drake_geomp.simulation import group_coords

    param, k, h = FourierParametrization(system.n, gait.order), system.direction_index, 1e-6
    state = {"evaluations": 0, "best": (False, -np.inf, None), "cache": {}}

    def efficiency_and_others(c):
        samples = sample_gait(system, param.to_gait(system.name, c), 32)
        x = group_coords(system, integrate_samples(system.group, samples))
        return x[k] / path_length(samples), np.delete(x, k) / x[k]

    def both(c):
        key = c.tobytes()
        if key not in state["cache"]:
            if time.perf_counter() > deadline:
                raise TimeoutError
            f0, o0 = efficiency_and_others(c)
            state["evaluations"] += 1
            state["best"] = max(state["best"], (bool(np.abs(o0).max() <= band), f0, c.copy()), key=lambda b: b[:2])
            gf, go = np.zeros(len(c)), np.zeros((2, len(c)))
            for i in range(len(c)):
                e = np.zeros(len(c))
                e[i] = h
                (fp, op), (fm, om) = efficiency_and_others(c + e), efficiency_and_others(c - e)
                gf[i], go[:, i] = (fp - fm) / (2 * h), (op - om) / (2 * h)
            state["cache"] = {key: (f0, gf, o0, go)}
        return state["cache"][key]

    def cost(z):
        f, gf, _, _ = both(ExtractValue(z).reshape(-1))
        return AutoDiffXd(-f, -gf @ ExtractGradient(z))

    def others(z):
        _, _, o, go = both(ExtractValue(z).reshape(-1))
        return np.array([AutoDiffXd(o[i], go[i] @ ExtractGradient(z)) for i in range(2)])

    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(param.P.shape[1])
    prog.AddCost(cost, z)
    prog.AddConstraint(others, -np.full(2, band), np.full(2, band), z)
    BL = param.basis(2 * np.pi * np.arange(128) / 128).reshape(-1, param.P.shape[0])
    margin = LIMIT_MARGIN * (system.shape_upper - system.shape_lower)
    prog.AddLinearConstraint(BL, np.tile(system.shape_lower + margin, 128), np.tile(system.shape_upper - margin, 128), z)
    options = SolverOptions()
    options.SetOption(SnoptSolver.id(), "Major iterations limit", max_iterations)
    options.SetOption(SnoptSolver.id(), "Major optimality tolerance", 1e-5)
    c0 = param.to_coefficients(gait)
    if efficiency_and_others(c0)[0] < 0:
        c0 = param.to_coefficients(Gait(gait.system, gait.a0, gait.a, -gait.b))
    try:
        result = SnoptSolver().Solve(prog, c0, options)
        c_best, outcome = result.GetSolution(z), str(result.get_solution_result()).split(".")[-1]
    except Exception:  # the TimeoutError, possibly wrapped by the solver
        if time.perf_counter() <= deadline:
            raise
        c_best, outcome = state["best"][2], TIME_LIMIT
    return param.to_gait(system.name, c_best), state["evaluations"], outcome


def child_main(n: int, method: str, budget: float) -> None:
    """Run one (n, method) and print its row, with this process's peak memory, as one JSON line."""
    row = run_method(n, method, budget)
    row["peak memory [MiB]"] = common.peak_rss_mib()
    print(RESULT_MARK + json.dumps(row), flush=True)


def run_in_child(n: int, method: str, budget: float) -> dict:
    """``child_main`` in a fresh interpreter; a child past twice its budget is ended and reported so."""
    command = [sys.executable, str(Path(__file__).resolve()), "--child", str(n), method, "--budget", str(budget)]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=2 * budget + 120)
    except subprocess.TimeoutExpired:
        return {"n": n, "links": n + 1, "method": method, "time [s]": 2 * budget + 120, "outcome": "killed"}
    lines = [line for line in done.stdout.splitlines() if line.startswith(RESULT_MARK)]
    if done.returncode != 0 or not lines:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        return {"n": n, "links": n + 1, "method": method, "outcome": f"failed: {tail[:120]}"}
    return json.loads(lines[-1][len(RESULT_MARK):])


def sweep(dims, methods, budget, say=print, on_row=None) -> list:
    """Rows for every (n, method); a baseline that hits the budget is not run at larger n (the default always is).

    ``on_row(rows)`` is called after each run (the report is rewritten, so an interrupted sweep keeps what it measured).
    """
    rows, stopped = [], set()
    for n in dims:
        for method in methods:
            if method in stopped and method != "default":
                rows.append({"n": n, "links": n + 1, "method": method, "outcome": "not run (budget hit at smaller n)"})
                continue
            rows.append(run_in_child(n, method, budget))
            if rows[-1]["outcome"] in (TIME_LIMIT, "killed") or rows[-1]["outcome"].startswith("failed"):
                stopped.add(method)
            say(f"n = {n:2d} {method:8s} " + ", ".join(f"{c} {common.cell(rows[-1].get(c, ''))}" for c in COLUMNS[2:]))
            if on_row is not None:
                on_row(rows)
    return rows


def finished(rows, method):
    """The method's rows that ran to the end (not stopped by the budget)."""
    return [r for r in rows if r["method"] == method and "time [s]" in r and r["outcome"] not in (TIME_LIMIT, "killed")]


def committed_optima() -> dict:
    """{n: efficiency} of the committed swimmer optima (results/swimmer_gaits.csv)."""
    path = common.REPO / "results" / "swimmer_gaits.csv"
    with path.open() as f:
        return {int(r["n"]): float(r["efficiency_exact"]) for r in csv.DictReader(f)}


def local_exponents(timed):
    """(n_a, n_b, p) with t_b / t_a = (n_b / n_a)^p for consecutive timed rows from LOCAL_FROM on."""
    rows = [r for r in timed if r["n"] >= LOCAL_FROM]
    return [(a["n"], b["n"], float(np.log(b["time [s]"] / a["time [s]"]) / np.log(b["n"] / a["n"])))
            for a, b in zip(rows, rows[1:])]


def target_checks(rows, budget) -> str:
    """The issue's targets for the default, each as measured numbers and pass or fail."""
    by_n = {r["n"]: r for r in rows if r["method"] == "default"}
    done = finished(rows, "default")
    lines = []
    for n, limit in TARGET_TIMES.items():
        r = by_n.get(n)
        if r is not None and "time [s]" in r:
            ok = r["outcome"] != TIME_LIMIT and r["time [s]"] < limit
            lines.append(common.check_line(f"{n + 1}-link swimmer (n = {n}) in under {limit:g} s",
                                           f"{r['time [s]']:.1f} s wall, {r.get('cpu [s]', np.nan):.1f} s CPU "
                                           f"({r['outcome']})", ok))
    memory = [r["peak memory [MiB]"] for r in by_n.values() if "peak memory [MiB]" in r]
    if memory:
        lines.append(common.check_line(f"peak memory under {TARGET_MEMORY_MIB / 1024:g} GB",
                                       f"largest {max(memory):.0f} MiB", max(memory) < TARGET_MEMORY_MIB))
    timed = sorted((r for r in by_n.values() if "time [s]" in r), key=lambda r: r["n"])
    local = local_exponents(timed)
    if local:
        cut = [str(r["n"]) for r in timed if r not in done and r["n"] >= LOCAL_FROM]
        note = f"; stopped by the budget at n = {', '.join(cut)}, so lower bounds" if cut else ""
        lines.append(common.check_line(
            f"local growth exponent at most {TARGET_LOCAL_EXPONENT:g} between consecutive sizes from "
            f"{LOCAL_FROM + 1} links on", ", ".join(f"n = {a} to {b}: n^{p:.2f}" for a, b, p in local) + note,
            max(p for _, _, p in local) <= TARGET_LOCAL_EXPONENT and not cut))
    if len(timed) >= 2:
        p = common.fit_exponent([r["n"] for r in timed], [r["time [s]"] for r in timed])
        cut = [str(r["n"]) for r in timed if r not in done]
        note = f"; stopped by the budget at n = {', '.join(cut)}, so a lower bound" if cut else ""
        lines.append(common.check_line(f"time grows no faster than n^{TARGET_EXPONENT:g} (all sizes, beside the local growth)",
                                       f"fitted n^{p:.2f} over n = {timed[0]['n']} ... {timed[-1]['n']}{note}",
                                       p <= TARGET_EXPONENT and not cut))
    eff = [r["efficiency (own coordinates)"] for r in sorted(by_n.values(), key=lambda r: r["n"])
           if "efficiency (own coordinates)" in r]
    if len(eff) >= 2:
        lines.append(common.check_line("the efficiency rises with the number of links",
                                       ", ".join(f"{e:.4f}" for e in eff), bool(np.all(np.diff(eff) > 0))))
    optima = committed_optima()
    gaps = {n: abs(by_n[n]["efficiency (own coordinates)"] / e - 1) for n, e in optima.items()
            if n in by_n and "efficiency (own coordinates)" in by_n[n]}
    if gaps:
        worst = max(gaps, key=gaps.get)
        lines.append(common.check_line(
            f"committed optima unchanged within {OPTIMA_TOLERANCE:g} (relative, against results/swimmer_gaits.csv, "
            "whose 6- to 12-link runs start from the previous swimmer's optimum, these from the reference gait)",
            ", ".join(f"n = {n}: {g:.1e}" for n, g in sorted(gaps.items())) + f" (largest at n = {worst})",
            gaps[worst] <= OPTIMA_TOLERANCE))
    return "".join(lines)


def report(rows, methods, budget, state, argv) -> str:
    text = ["# Gait optimisation: swimmers of 3 to 50 links, the default beside three baselines\n\n",
            common.provenance_note(state, argv),
            f"\nEach run from the reference gait (the default seed of `drake-geomp optimize`), in a child process of "
            f"its own, with a budget of {budget:g} s passed as the time limit. Efficiency: exact displacement "
            "(6th-order Magnus) per unit power-metric path length, in the reached gait's own optimal coordinates "
            "(\"own coordinates\", the figure to compare) and in the original body frame; \"band kept\": the other "
            "directions within 1 % of the forward displacement in those coordinates. Peak memory: the child's "
            "resident high-water mark (Python, Drake and numpy included). \"cpu\": the child's processor time, "
            "less disturbed by other work than the wall time when the machine is loaded. \"time/evaluation\": the wall "
            "time over the objective evaluations (each with its gradient; coordinate solves and checks included; "
            "for the direct method one evaluation is 2 C + 1 displacements, C coefficients).\n"]
    for method in methods:
        mine = [r for r in rows if r["method"] == method]
        done = finished(rows, method)
        p = common.fit_exponent([r["n"] for r in done], [r["time [s]"] for r in done])
        text += [f"\n## {LABELS[method]}\n\n", common.markdown_table(COLUMNS, mine)]
        if len(done) >= 2:
            text.append(f"\nGrowth exponent of the time: n^{p:.2f} over the {len(done)} finished runs "
                        f"(n = {done[0]['n']} ... {done[-1]['n']}).\n")
    text += ["\n## Targets (default method)\n\n", target_checks(rows, budget)]
    return "".join(text)


def figure(rows, methods, budget, out_dir) -> Path:
    dims = sorted({r["n"] for r in rows})
    fig, ax = common.loglog_axes("Gait optimisation from the reference gait (swimmers of n + 1 links)",
                                 "wall time [s]")
    for method, style in zip(methods, ("o-", "s-", "^-", "D-")):
        mine = [r for r in rows if r["method"] == method and "time [s]" in r]
        if not mine:
            continue
        line, = ax.plot([r["n"] for r in mine], [r["time [s]"] for r in mine], style, label=LABELS[method])
        hit = [r for r in mine if r["outcome"] in (TIME_LIMIT, "killed")]
        ax.plot([r["n"] for r in hit], [r["time [s]"] for r in hit], style[0], ms=11, mfc="none", color=line.get_color())
    default = finished(rows, "default")
    if default:
        common.reference_slope(ax, dims, default[0]["n"], default[0]["time [s]"], TARGET_EXPONENT)
    ax.axhline(budget, color="grey", lw=1, ls=":", label=f"budget {budget:g} s (open marker: hit)")
    shown = {n: t for n, t in TARGET_TIMES.items() if n in dims}
    if shown:
        ax.plot(list(shown), list(shown.values()), "k*", ms=9, label="time targets of the default")
    common.set_n_ticks(ax, dims)
    ax.set_ylim(top=2 * max([budget, *shown.values()]))
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    return common.save_png(fig, out_dir, "gait_optimization")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, nargs="+", help="shape dimensions (swimmers of n + 1 links)")
    parser.add_argument("--methods", nargs="+", choices=METHODS, default=list(METHODS))
    parser.add_argument("--budget", type=float, help="seconds per run (default 300; --quick: 30)")
    parser.add_argument("--out", help="output folder (default results/benchmarks; --quick: out/benchmarks_quick)")
    parser.add_argument("--quick", action="store_true", help="n = 2, 3 with a 30 s budget")
    parser.add_argument("--child", nargs=2, metavar=("N", "METHOD"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    budget = args.budget or (30.0 if args.quick else 300.0)
    if args.child:
        return child_main(int(args.child[0]), args.child[1], budget)
    state = common.machine_state()
    dims = args.n or (QUICK_DIMENSIONS if args.quick else DIMENSIONS)
    out = Path(args.out) if args.out else (common.QUICK_OUT if args.quick else common.RESULTS)

    def write(rows):
        common.write_markdown(out, "gait_optimization", report(rows, args.methods, budget, state, argv))
        figure(rows, args.methods, budget, out)

    rows = sweep(dims, args.methods, budget, on_row=write)
    print(f"wrote {out / 'gait_optimization.md'} and {out / 'gait_optimization.png'}")
    return rows


if __name__ == "__main__":
    main()
