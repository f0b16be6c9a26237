"""What each lever of the long-chain work gives one evaluation of the gait optimisation, measured in one run.

For swimmers of n + 1 links, at the default seed of ``drake-geomp optimize``
(the reference gait), the processor time of one evaluation of a round that
re-solves the optimal coordinates (the objective with its gradient, and the
start frame's exact derivative), split into its parts, each with a lever
on and off in the same process:

- ``chain``: the connection, d(A v)/dr, M v and d(v^T M v)/dr at the 72 line
  points by the planar-chain recursions (``mechanics/planar_chain.py``),
  against the general path (Drake's frame Jacobians);
- ``objective``: the exact objective with its gradient (Fourier rows for the
  basis products), on the chain path and on the general path;
- ``sensitivity``: the coordinate solve and the start frame's derivative,
  its least squares from one shared thin SVD against Drake's KKT solve
  followed by a fresh SVD in the adjoint (the code before), on the chain path;
  and on the general path with the shared SVD.

Beside the evaluation, its floating-point work as counted from the sizes of
its operations (``evaluation_flops``) and the time that work takes at the
rate of one large matrix product measured in the same run on one thread: a
lower bound that no rearrangement of these operations can beat.

Processor time (``time.process_time``), the best of several repeats: the
machine is shared, and the wall time of a loaded machine says more about the
load than about the code. Writes ``long_chains.md`` and ``long_chains.png``.

    python benchmarks/long_chains.py [--n 11 29 49 99] [--out results/benchmarks]
"""

import argparse
import time
from pathlib import Path

import _common as common  # first: it pins the BLAS threads
import numpy as np

DIMENSIONS = (11, 29, 49, 99)
COLUMNS = ("n", "links", "chain [ms]", "general [ms]", "objective, chain [ms]", "objective, general [ms]",
           "sensitivity, shared SVD [ms]", "sensitivity, KKT + SVD [ms]", "sensitivity, general path [ms]",
           "evaluation [ms]", "counted work [Mflop]", "work at the product rate [ms]", "evaluation over that bound")


def cpu_ms(f, repeats=5):
    """The best processor time of ``repeats`` calls of f [ms] (after one warm-up call)."""
    f()
    best = np.inf
    for _ in range(repeats):
        t0 = time.process_time()
        f()
        best = min(best, time.process_time() - t0)
    return 1e3 * best


def evaluation_flops(n: int, N: int, order: int, line_points: int) -> dict:
    """Real floating-point operations of one evaluation, term by term (a complex multiply-add is 8).

    n shape variables (a chain of K = n + 2 twists with the virtual rotation), N coordinate samples,
    the gait's Fourier order, the objective's line points. The terms:

    - ``svd``: the thin SVDs of the rotation problem (N n x N, real) and of the translation problem
      (the same size, complex: 4 times the real count), 6 m N^2 + 20 N^3 each (Golub and Van Loan's
      count for the R-SVD with U's first N columns and V);
    - ``adjoint``: per problem and per output (3), M mu and the rank-three gradient of M (m N each);
    - ``design``: the RBF values and gradients, G and Pa, and the reverse pass over the (3, N, n, N)
      tensors of the start frame's derivative (about 16 passes);
    - ``chain``: the recursions at the line points and, for the pullback, at 9 N points (three
      outputs times three rows), about 150 operations per twist and point;
    - ``basis``: the gradient through the Fourier basis, (3 + 1) rows of line_points x n by 2 K + 1.
    """
    m, K = N * n, n + 2
    svd = (6 * m * N**2 + 20 * N**3) * (1 + 4)
    adjoint = 3 * (2 * m * N + 3 * 2 * m * N) * (1 + 4)
    design = N * N * n * (6 + 16 * 3)
    chain = 150 * K * (line_points + 9 * N)
    basis = 2 * 4 * line_points * n * (2 * order + 1)
    return {"svd": svd, "adjoint": adjoint, "design": design, "chain": chain, "basis": basis}


def product_rate(size: int = 768) -> float:
    """Floating-point operations per second of one (size x size) real matrix product on this thread."""
    a = np.random.default_rng(0).normal(size=(size, size))
    seconds = cpu_ms(lambda: a @ a) / 1e3
    return 2 * size**3 / seconds


def measure(n: int) -> dict:
    from drake_geomp.app import initial_gait
    from drake_geomp.geometry import FourierParametrization
    from drake_geomp.geometry import coordinate_sensitivity as cs
    from drake_geomp.mechanics import load_system
    from drake_geomp.optimization import ExactEfficiency, GaitOptimizationOptions

    system = load_system(f"swimmer_{n + 1}")
    gait = initial_gait(system, "circle", system.direction_index)
    param = FourierParametrization(system.n, gait.order)
    c = param.to_coefficients(gait)
    coords, J = cs.optimal_coordinates_and_start_frame_jacobian(system, gait)
    objective = ExactEfficiency(system, param, coords, system.direction_index, GaitOptimizationOptions())
    objective.start_frame_drift = (c, J)
    r, v = objective.B0 @ c, objective.B1 @ c
    chain = system.planar_chain
    row = {"n": n, "links": n + 1}
    row["chain [ms]"] = cpu_ms(lambda: system.evaluate_along(r, v, check_limits=False))
    row["objective, chain [ms]"] = cpu_ms(lambda: objective(c))
    row["sensitivity, shared SVD [ms]"] = cpu_ms(lambda: cs.optimal_coordinates_and_start_frame_jacobian(system, gait))
    shared = cs.optimize_coordinates_from_samples
    cs.optimize_coordinates_from_samples = lambda *a, factors=None, **k: shared(*a, **k)
    try:
        row["sensitivity, KKT + SVD [ms]"] = cpu_ms(
            lambda: cs.optimal_coordinates_and_start_frame_jacobian(system, gait))
    finally:
        cs.optimize_coordinates_from_samples = shared
    system.planar_chain = None
    try:
        row["general [ms]"] = cpu_ms(lambda: system.evaluate_along(r, v, check_limits=False), 2)
        row["objective, general [ms]"] = cpu_ms(lambda: objective(c), 2)
        row["sensitivity, general path [ms]"] = cpu_ms(
            lambda: cs.optimal_coordinates_and_start_frame_jacobian(system, gait), 2)
    finally:
        system.planar_chain = chain
    row["evaluation [ms]"] = row["objective, chain [ms]"] + row["sensitivity, shared SVD [ms]"]
    from drake_geomp.geometry import default_settings

    flops = sum(evaluation_flops(n, default_settings(gait)[0], gait.order,
                                 3 * GaitOptimizationOptions().quadrature.line_samples).values())
    row["counted work [Mflop]"] = flops / 1e6
    row["work at the product rate [ms]"] = 1e3 * flops / product_rate()
    row["evaluation over that bound"] = row["evaluation [ms]"] / row["work at the product rate [ms]"]
    return row


def report(rows, state, argv) -> str:
    text = ["# Long chains: what each lever gives one evaluation\n\n", common.provenance_note(state, argv),
            "\nProcessor time of one evaluation's parts at the reference gait (best of several repeats; the "
            "machine is shared, so processor time, not wall time), each lever on and off in the same run. "
            "\"chain\" / \"general\": the connection and its derivatives along the gait at the 72 line points "
            "(the planar-chain recursions / Drake's frame Jacobians). \"objective\": the exact objective with its "
            "gradient. \"sensitivity\": the coordinate solve and the start frame's exact derivative, its least "
            "squares from one shared thin SVD, or by Drake's KKT solve and a fresh SVD in the adjoint (before), "
            "or on the general path. \"evaluation\": objective plus sensitivity, both on the chain path (a round "
            "in the gait's own coordinates; SNOPT's own work is not included). \"counted work\": the evaluation's "
            "floating-point operations counted from its operations' sizes (the thin SVDs of the two least-squares "
            "problems dominate; ``evaluation_flops`` lists the terms); \"work at the product rate\": that work at "
            "the rate of one large matrix product measured in this run on one thread, a lower bound on the "
            "evaluation's time.\n\n",
            common.markdown_table(COLUMNS, rows)]
    if len(rows) >= 2:
        text.append("\nLocal growth of the evaluation's processor time between consecutive sizes: "
                    + ", ".join(f"n = {a['n']} to {b['n']}: n^{np.log(b['evaluation [ms]'] / a['evaluation [ms]']) / np.log(b['n'] / a['n']):.2f}"
                                for a, b in zip(rows, rows[1:])) + ".\n")
        text.append("\nRatios measured in this run (general path over chain path): "
                    + ", ".join(f"n = {r['n']}: connection {r['general [ms]'] / r['chain [ms]']:.1f}x, "
                                f"objective {r['objective, general [ms]'] / r['objective, chain [ms]']:.1f}x, "
                                f"sensitivity {r['sensitivity, general path [ms]'] / r['sensitivity, shared SVD [ms]']:.1f}x"
                                for r in rows) + ".\n")
    return "".join(text)


def figure(rows, out_dir) -> Path:
    fig, ax = common.loglog_axes("One evaluation's parts, lever on (solid) and off (dashed)", "processor time [ms]")
    n = [r["n"] for r in rows]
    for on, off, label in (("chain [ms]", "general [ms]", "connection along the gait"),
                           ("objective, chain [ms]", "objective, general [ms]", "objective with gradient"),
                           ("sensitivity, shared SVD [ms]", "sensitivity, general path [ms]", "start-frame derivative")):
        line, = ax.plot(n, [float(r[on]) for r in rows], "o-", label=f"{label}: chain path")
        ax.plot(n, [float(r[off]) for r in rows], "s--", color=line.get_color(), label=f"{label}: general path")
    common.set_n_ticks(ax, n)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    return common.save_png(fig, out_dir, "long_chains")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, nargs="+", default=list(DIMENSIONS))
    parser.add_argument("--out", default=str(common.RESULTS))
    args = parser.parse_args(argv)
    state = common.machine_state()
    rows = []
    for n in args.n:
        rows.append(measure(n))
        print(", ".join(f"{k} {common.cell(v)}" for k, v in rows[-1].items()), flush=True)
        common.write_markdown(Path(args.out), "long_chains", report(rows, state, argv))
        figure(rows, Path(args.out))
    return rows


if __name__ == "__main__":
    main()
