"""SNOPT's own work per major iteration against the number of variables: Cholesky or quasi-Newton QP subproblems.

A gait round gives SNOPT C = n (2K + 1) variables, all superbasic, with a
dense quasi-Newton Hessian. This benchmark times SNOPT alone on a problem of
that shape whose evaluations cost nothing: a convex quadratic in C variables
(eigenvalues spread over four decades, like a gait's Fourier coefficients)
with two nonlinear constraints (the band's two rows) and 128 x n/2 inactive
linear rows (joint limits at 128 phases), solved from the same start, under
SNOPT's default QP solver ("Cholesky": the reduced Hessian's factor
rebuilt for the subproblems) and under "QPSolver QN" (what the gait rounds
use). Prints, per C, the processor time per major iteration of each, their
ratio, and the fitted growth exponents; writes ``snopt_qp.md``.

    python benchmarks/snopt_qp.py [--sizes 45 99 171 261 441] [--iterations 60] [--out results/benchmarks]
"""

import argparse
import time

import _common as common  # first: it pins the BLAS threads
import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue
from pydrake.solvers import MathematicalProgram, SnoptSolver, SolverOptions

SIZES = (45, 99, 171, 261, 441)  # C of the 3-, 6-, 12-, 20-, 30- and 50-link swimmers at order 4 (n = 5 ... 49)
QP_SOLVERS = ("Cholesky", "QN")


def quadratic_problem(C: int, seed: int = 0):
    """A program over C variables and the counter of its cost's evaluations."""
    rng = np.random.default_rng(seed)
    Q_basis = np.linalg.qr(rng.normal(size=(C, C)))[0]
    Q = Q_basis @ np.diag(np.logspace(-3, 1, C)) @ Q_basis.T
    b = rng.normal(size=C)
    limit_rows = rng.normal(size=(128 * max(C // 18, 1), C)) / np.sqrt(C)
    calls = [0]

    def cost(z):
        calls[0] += 1
        if z.dtype == object:
            v, dv = ExtractValue(z).reshape(-1), ExtractGradient(z)
            return AutoDiffXd(0.5 * v @ Q @ v - b @ v, (Q @ v - b) @ dv)
        return 0.5 * z @ Q @ z - b @ z

    def band(z):
        if z.dtype == object:
            v, dv = ExtractValue(z).reshape(-1), ExtractGradient(z)
            return np.array([AutoDiffXd(0.01 * v[i] ** 2, 0.02 * v[i] * dv[i]) for i in (0, 1)])
        return 0.01 * np.asarray(z[:2]) ** 2

    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(C, "z")
    prog.AddCost(cost, z)
    prog.AddConstraint(band, -np.ones(2), np.ones(2), z)
    prog.AddLinearConstraint(limit_rows, -1e3 * np.ones(len(limit_rows)), 1e3 * np.ones(len(limit_rows)), z)
    return prog, calls


def time_per_iteration(C: int, qp_solver: str, iterations: int) -> dict:
    prog, calls = quadratic_problem(C)
    options = SolverOptions()
    sid = SnoptSolver.id()
    options.SetOption(sid, "Major iterations limit", iterations)
    options.SetOption(sid, "Major optimality tolerance", 1e-12)
    options.SetOption(sid, "Hessian", "full memory")
    options.SetOption(sid, "QPSolver", qp_solver)
    t0 = time.process_time()
    result = SnoptSolver().Solve(prog, np.full(C, 0.1), options)
    elapsed = time.process_time() - t0
    return {"seconds": elapsed, "evaluations": calls[0], "per_iteration": elapsed / max(calls[0], 1),
            "info": result.get_solver_details().info}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--iterations", type=int, default=60)
    parser.add_argument("--out", default=str(common.RESULTS))
    args = parser.parse_args(argv)
    state = common.machine_state()
    rows = []
    for C in args.sizes:
        row = {"variables C": C}
        for qp in QP_SOLVERS:
            m = time_per_iteration(C, qp, args.iterations)
            row[f"{qp} [ms/iteration]"] = 1000 * m["per_iteration"]
            row[f"{qp} evaluations"] = m["evaluations"]
        row["Cholesky / QN"] = row["Cholesky [ms/iteration]"] / row["QN [ms/iteration]"]
        rows.append(row)
        print(" ".join(f"{k} {common._cell(v)}" for k, v in row.items()), flush=True)
    sizes = [r["variables C"] for r in rows]
    exponents = {qp: common.fit_exponent(sizes, [r[f"{qp} [ms/iteration]"] for r in rows]) for qp in QP_SOLVERS}
    for qp, p in exponents.items():
        print(f"{qp}: time per iteration ~ C^{p:.2f}")
    columns = list(rows[0])
    text = ("# SNOPT's work per major iteration: Cholesky against quasi-Newton QP subproblems\n\n"
            + common.provenance_note(state, argv) + "\n" + __doc__.split("\n\n")[1].replace("\n", " ") + "\n\n"
            + common.markdown_table(columns, rows) + "\n"
            + "".join(f"- {qp}: processor time per iteration grows as C^{p:.2f}\n" for qp, p in exponents.items()))
    print("wrote", common.write_markdown(args.out, "snopt_qp", text))


if __name__ == "__main__":
    main()
