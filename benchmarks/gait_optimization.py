"""Wall time and final exact efficiency of the gait optimization, against a direct baseline.

For each system the optimisation of ``drake-geomp optimize`` (exact
displacement in the gait's optimal coordinates, analytic gradients, SNOPT)
from the study seeds (3-link: the reference circle; N-link: the previous
swimmer's optimum from results/gaits; Cassie full: the reduced optimum).
For the 3- and 6-link swimmers also a direct baseline: SNOPT maximising the
exact efficiency in the original frame with central finite-difference
gradients over all coefficients and no coordinate optimization, same joint
limits and the same band on the other directions. Prints times, efficiencies
and the ratios.

    python benchmarks/gait_optimization.py [--systems swimmer_3 swimmer_6 ...] [--no-baseline]
"""

import argparse
import time
from pathlib import Path

import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue
from pydrake.solvers import MathematicalProgram, SnoptSolver, SolverOptions

from drake_geomp.analysis.displacement_reports import optimal_displacement_report
from drake_geomp.geometry.displacement import integrate_samples, path_length, sample_gait
from drake_geomp.geometry.gait import Gait
from drake_geomp.geometry.gait_parametrization import FourierParametrization
from drake_geomp.mechanics.systems import load_system
from drake_geomp.optimization.gait_library import embed_reduced_gait, reference_gait, refine_chain_gait
from drake_geomp.optimization.gait_optimization import GaitOptimizationOptions, optimize_gait
from drake_geomp.optimization.gait_program import LIMIT_MARGIN
from drake_geomp.simulation.reconstruction import group_coords

REPO = Path(__file__).resolve().parents[1]
SEEDS = {"swimmer_6": "swimmer_3", "swimmer_9": "swimmer_6", "swimmer_12": "swimmer_9", "cassie_full": "cassie_reduced"}


def seed_gait(system):
    source = SEEDS.get(system.name)
    if source is None:
        return reference_gait(system, 0.8)
    previous = Gait.load(REPO / "results" / "gaits" / f"{source}.json")
    if system.name.startswith("cassie"):
        return embed_reduced_gait(previous, load_system(source), system)
    return refine_chain_gait(previous, system.n, system.name)


def direct_baseline(system, gait, max_iterations=300, band=1e-2):
    """SNOPT on the exact efficiency (original frame) with finite-difference gradients."""
    param = FourierParametrization(system.n, gait.order)
    k = system.direction_index
    h = 1e-6
    evals = [0]

    def measure(c):
        g = param.to_gait(system.name, c)
        samples = sample_gait(system, g, 32)
        x = group_coords(system, integrate_samples(system.group, samples))
        evals[0] += 1
        return x, path_length(samples)

    def efficiency_and_others(c):
        x, S = measure(c)
        return x[k] / S, np.delete(x, k) / x[k]

    cache = {}

    def both(c):
        key = c.tobytes()
        if key not in cache:
            f0, o0 = efficiency_and_others(c)
            gf, go = np.zeros(len(c)), np.zeros((2, len(c)))
            for i in range(len(c)):
                e = np.zeros(len(c))
                e[i] = h
                fp, op = efficiency_and_others(c + e)
                fm, om = efficiency_and_others(c - e)
                gf[i], go[:, i] = (fp - fm) / (2 * h), (op - om) / (2 * h)
            cache.clear()
            cache[key] = (f0, gf, o0, go)
        return cache[key]

    def cost(z):
        c = ExtractValue(z).reshape(-1)
        f, gf, _, _ = both(c)
        return AutoDiffXd(-f, -gf @ ExtractGradient(z))

    def others(z):
        c = ExtractValue(z).reshape(-1)
        _, _, o, go = both(c)
        dz = ExtractGradient(z)
        return np.array([AutoDiffXd(o[i], go[i] @ dz) for i in range(2)])

    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(param.P.shape[1])
    prog.AddCost(cost, z)
    prog.AddConstraint(others, -np.full(2, band), np.full(2, band), z)
    tl = 2 * np.pi * np.arange(128) / 128
    BL = param.basis(tl).reshape(-1, param.P.shape[0])
    margin = LIMIT_MARGIN * (system.shape_upper - system.shape_lower)
    prog.AddLinearConstraint(BL, np.tile(system.shape_lower + margin, 128), np.tile(system.shape_upper - margin, 128), z)
    options = SolverOptions()
    options.SetOption(SnoptSolver.id(), "Major iterations limit", max_iterations)
    options.SetOption(SnoptSolver.id(), "Major optimality tolerance", 1e-5)
    c0 = param.to_coefficients(gait)
    if efficiency_and_others(c0)[0] < 0:
        c0 = param.to_coefficients(Gait(gait.system, gait.a0, gait.a, -gait.b))
    t0 = time.perf_counter()
    result = SnoptSolver().Solve(prog, c0, options)
    elapsed = time.perf_counter() - t0
    best = param.to_gait(system.name, result.GetSolution(z))
    return best, elapsed, evals[0], str(result.get_solution_result()).split(".")[-1]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--systems", nargs="*", default=["swimmer_3", "swimmer_6", "swimmer_9", "swimmer_12",
                                                          "cassie_reduced", "cassie_full"])
    parser.add_argument("--no-baseline", action="store_true")
    args = parser.parse_args(argv)
    print(f"{'system':15s} {'n':>3} {'time [s]':>9} {'evals':>6} {'efficiency (exact)':>19}  status")
    rows = {}
    for name in args.systems:
        system = load_system(name)
        gait = seed_gait(system)
        t0 = time.perf_counter()
        result = optimize_gait(system, gait, options=GaitOptimizationOptions(progress_every=0), progress=None)
        elapsed = time.perf_counter() - t0
        eff = optimal_displacement_report(system, result.gait, exact="simulator")["efficiency"]
        rows[name] = (elapsed, eff)
        print(f"{name:15s} {system.n:3d} {elapsed:9.1f} {result.evaluations:6d} {eff:19.6f}  {result.status}", flush=True)
    if args.no_baseline:
        return
    print("\ndirect baseline: exact efficiency, finite-difference gradients, no coordinate optimization")
    for name in [s for s in ("swimmer_3", "swimmer_6") if s in rows]:
        system = load_system(name)
        best, elapsed, evals, status = direct_baseline(system, seed_gait(system))
        eff = optimal_displacement_report(system, best, exact="simulator")["efficiency"]
        ours_t, ours_e = rows[name]
        print(f"{name:15s} baseline {elapsed:8.1f} s, {evals} evaluations, efficiency {eff:.6f} ({status}); "
              f"ours / baseline: efficiency {ours_e / eff:.4f}, time {ours_t / elapsed:.3f}", flush=True)


if __name__ == "__main__":
    main()
