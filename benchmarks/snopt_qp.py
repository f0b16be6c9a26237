"""SNOPT's own work per major iteration of a gait round: Cholesky against quasi-Newton QP subproblems.

A gait round gives SNOPT C = n (2K + 1) variables (C = 9 n at order 4),
all superbasic, with a dense quasi-Newton Hessian, two band rows and the
joint limits at 128 phases. For each swimmer, one round of the default
seed with the coordinates fixed (``GaitRound``, ``--iterations`` major
iterations) is solved twice: with SNOPT's default QP solver ("Cholesky":
the reduced Hessian's factor) and with "QPSolver QN" (the default of
``SolverOptions.snopt_qp_solver``). SNOPT's own time is the
round's processor time less that of the objective's evaluations. Prints
and writes (``snopt_qp.md``) per n: evaluations, SNOPT's milliseconds per
evaluation under each, their ratio, and the fitted growth exponents;
``snopt_qp.png`` draws them against C beside the objective's own time.

    python benchmarks/snopt_qp.py [--n 5 11 19 29 49] [--iterations 60] [--out results/benchmarks]
"""

import argparse
import time

import _common as common  # first: it pins the BLAS threads

DIMENSIONS = (5, 11, 19, 29, 49)
QP_SOLVERS = ("Cholesky", "QN")


def snopt_time(n: int, qp_solver: str, iterations: int) -> dict:
    """Processor time of one fixed-coordinate round on the (n + 1)-link swimmer, split into objective and SNOPT."""
    from drake_geomp.app import initial_gait
    from drake_geomp.geometry import optimize_coordinates
    from drake_geomp.mechanics import load_system
    from drake_geomp.optimization import (
        EvaluationLog,
        ExactEfficiency,
        GaitOptimizationOptions,
        GaitRound,
        SolverOptions,
        StopRequest,
        symmetry_parametrization,
    )

    system = load_system(f"swimmer_{n + 1}")
    gait = initial_gait(system, "circle", system.direction_index)
    options = GaitOptimizationOptions(solver=SolverOptions(max_iterations=iterations, snopt_qp_solver=qp_solver,
                                                           progress_every=0))
    param = symmetry_parametrization(system, gait.order, None)
    objective = ExactEfficiency(system, param, optimize_coordinates(system, gait), system.direction_index, options)
    spent = [0.0]

    def timed(c, evaluate=objective.__call__):
        t0 = time.process_time()
        out = evaluate(c)
        spent[0] += time.process_time() - t0
        return out

    log = EvaluationLog(lambda _msg: None, 0, "exact")
    rnd = GaitRound(system, param, _Timed(objective, timed), system.direction_index, options, False, log,
                    StopRequest(), 1, None)
    t0 = time.process_time()
    rnd.solve(param.decision_variables(gait))
    total = time.process_time() - t0
    return {"C": param.size, "evaluations": log.evaluations, "snopt_ms": 1000 * (total - spent[0]) / log.evaluations,
            "objective_ms": 1000 * spent[0] / log.evaluations}


class _Timed:
    """The objective with its calls timed (GaitRound calls the objective object)."""

    def __init__(self, objective, timed):
        self._objective, self._timed = objective, timed

    def __call__(self, c):
        return self._timed(c)

    def __getattr__(self, name):
        return getattr(self._objective, name)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, nargs="+", default=list(DIMENSIONS))
    parser.add_argument("--iterations", type=int, default=60)
    parser.add_argument("--out", default=str(common.RESULTS))
    args = parser.parse_args(argv)
    state = common.machine_state()
    from drake_geomp.blas_threads import single_threaded_blas

    rows = []
    with single_threaded_blas():
        for n in args.n:
            row = {"n": n}
            for qp in QP_SOLVERS:
                m = snopt_time(n, qp, args.iterations)
                row["variables C"] = m["C"]
                row[f"{qp}: evaluations"] = m["evaluations"]
                row[f"{qp}: SNOPT [ms/evaluation]"] = m["snopt_ms"]
                row[f"{qp}: objective [ms/evaluation]"] = m["objective_ms"]
            row["SNOPT Cholesky / QN"] = row["Cholesky: SNOPT [ms/evaluation]"] / row["QN: SNOPT [ms/evaluation]"]
            rows.append(row)
            print(" | ".join(f"{k} {common.cell(v)}" for k, v in row.items()), flush=True)
    sizes = [r["variables C"] for r in rows]
    exponents = {qp: common.fit_exponent(sizes, [r[f"{qp}: SNOPT [ms/evaluation]"] for r in rows]) for qp in QP_SOLVERS}
    for qp, p in exponents.items():
        print(f"{qp}: SNOPT's time per evaluation ~ C^{p:.2f}")
    columns = ["n", "variables C"] + [c for c in rows[0] if c not in ("n", "variables C")]
    text = ("# SNOPT's own work per evaluation of a gait round: Cholesky against quasi-Newton QP subproblems\n\n"
            + common.provenance_note(state, argv) + "\n" + " ".join(__doc__.split("\n\n")[1].split()) + "\n\n"
            + common.markdown_table(columns, rows) + "\n"
            + "".join(f"- {qp}: SNOPT's processor time per evaluation grows as C^{p:.2f}\n"
                      for qp, p in exponents.items()))
    print("wrote", common.write_markdown(args.out, "snopt_qp", text))
    fig, ax = common.loglog_axes("SNOPT's own work per evaluation of a gait round (swimmers, fixed coordinates)",
                                 "processor time per evaluation [ms]")
    ax.set_xlabel("decision variables C (9 per shape variable at order 4)")
    for qp, style in zip(QP_SOLVERS, ("o-", "s-")):
        ax.plot(sizes, [r[f"{qp}: SNOPT [ms/evaluation]"] for r in rows], style,
                label=f"SNOPT, {qp} QP subproblems (~C^{exponents[qp]:.2f})")
    ax.plot(sizes, [r["QN: objective [ms/evaluation]"] for r in rows], "k^--", label="the objective and its gradient")
    common.set_n_ticks(ax, sizes)
    ax.legend(fontsize=8)
    print("wrote", common.save_png(fig, args.out, "snopt_qp"))


if __name__ == "__main__":
    main()
