"""Cost of optimal coordinates against the shape dimension n.

Gait-based method (RBFs sampled along the gait): chains of n + 1 links
built for the purpose, n = 2 ... 30, a serpenoid reference gait each. Wall
time split into sampling the connection and the least-squares solve, peak
Python memory (tracemalloc), and fitted growth exponents (time ~ n^p).

Full-grid baseline (the prior approach): m nodes per axis over the gait's
bounding box, n = 2, 3, ... until the next grid would pass the time or
memory budget; the growth per added dimension shows the exponential.

    python benchmarks/coordinate_scaling.py [--max-n 30] [--grid-nodes 9] [--budget-seconds 120]
"""

import argparse
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from drake_geomp.geometry.coordinate_grid_baseline import gait_box, grid_for_box, optimize_coordinates_on_grid
from drake_geomp.geometry.coordinate_optimization import (
    arc_length_samples,
    default_settings,
    optimize_coordinates_from_samples,
)
from drake_geomp.mechanics.locomotion_system import LocomotionSystem
from drake_geomp.mechanics.model_builders import chain_urdf, swimmer_config
from drake_geomp.optimization.gait_library import reference_gait


def chain(n, folder):
    path = Path(folder) / f"chain_{n + 1}.urdf"
    path.write_text(chain_urdf(f"chain_{n + 1}", n + 1))
    return LocomotionSystem(swimmer_config(n + 1, str(path), name=f"chain_{n + 1}"))


def gait_based(system):
    gait = reference_gait(system, 0.8)
    tracemalloc.start()
    t0 = time.perf_counter()
    N, c = default_settings(gait)
    _, r, tangents, _ = arc_length_samples(gait, N)
    A = system.evaluate(r, derivatives=False).A
    t1 = time.perf_counter()
    coords = optimize_coordinates_from_samples("SE2", r, tangents, A, c)
    t2 = time.perf_counter()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return t1 - t0, t2 - t1, peak, coords


def grid_based(system, m):
    gait = reference_gait(system, 0.8)
    lo, hi = gait_box(gait)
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
    return t1 - t0, t2 - t1, peak


def exponent(n, t):
    return np.polyfit(np.log(n), np.log(t), 1)[0]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--max-n", type=int, default=30)
    parser.add_argument("--grid-nodes", type=int, default=9, help="grid nodes per axis for the baseline")
    parser.add_argument("--budget-seconds", type=float, default=120.0, help="skip a grid predicted to take longer")
    parser.add_argument("--budget-gib", type=float, default=8.0, help="skip a grid predicted to need more memory")
    args = parser.parse_args(argv)
    dims = [n for n in (2, 3, 4, 5, 6, 8, 11, 14, 18, 22, 26, 30) if n <= args.max_n]
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        print("gait-based coordinate optimization (chains of n + 1 links)")
        print(f"{'n':>3} {'N':>4} {'sample [s]':>11} {'solve [s]':>10} {'total [s]':>10} {'peak [MiB]':>11}")
        for n in dims:
            system = chain(n, folder)
            gait_based(system)  # warm up
            ts, to, peak, coords = gait_based(system)
            rows.append((n, ts, to, peak))
            print(f"{n:3d} {coords.rbf_count:4d} {ts:11.4f} {to:10.4f} {ts + to:10.4f} {peak / 2**20:11.1f}")
        n = np.array([r[0] for r in rows], float)
        for label, col in (("sampling", 1), ("solve", 2), ("total", None)):
            t = np.array([r[1] + r[2] if col is None else r[col] for r in rows])
            print(f"growth exponent of the gait-based {label}: time ~ n^{exponent(n, t):.2f}")
        mem = np.array([r[3] for r in rows], float)
        print(f"growth exponent of the gait-based peak memory: ~ n^{exponent(n, mem):.2f}")
        twelve = [r for r in rows if r[0] == 11]
        if twelve:
            print(f"12-link swimmer (n = 11), whole run: {twelve[0][1] + twelve[0][2]:.4f} s")

        m = args.grid_nodes
        print(f"\nfull-grid baseline, {m} nodes per axis")
        print(f"{'n':>3} {'nodes':>9} {'sample [s]':>11} {'solve [s]':>10} {'peak [MiB]':>11}")
        grid_rows = []
        for n in range(2, args.max_n + 1):
            if len(grid_rows) >= 2:
                growth_t = (grid_rows[-1][1] + grid_rows[-1][2]) / (grid_rows[-2][1] + grid_rows[-2][2])
                growth_m = grid_rows[-1][3] / grid_rows[-2][3]
                next_t = (grid_rows[-1][1] + grid_rows[-1][2]) * growth_t
                next_m = grid_rows[-1][3] * growth_m
                if next_t > args.budget_seconds or next_m > args.budget_gib * 2**30:
                    print(f"n = {n}: stop, predicted {next_t:.0f} s and {next_m / 2**30:.1f} GiB "
                          f"(budget {args.budget_seconds:.0f} s, {args.budget_gib:.0f} GiB)")
                    break
            system = chain(n, folder)
            ts, to, peak = grid_based(system, m)
            grid_rows.append((n, ts, to, peak))
            print(f"{n:3d} {m ** n:9d} {ts:11.3f} {to:10.3f} {peak / 2**20:11.1f}")
        if len(grid_rows) >= 2:
            t = np.array([r[1] + r[2] for r in grid_rows])
            per_dim = np.exp(np.polyfit([r[0] for r in grid_rows], np.log(t), 1)[0])
            print(f"grid baseline: time grows x{per_dim:.1f} per added shape dimension (exponential in n)")
        for gr in grid_rows:
            gb = [r for r in rows if r[0] == gr[0]]
            if gb:
                print(f"n = {gr[0]}: grid / gait-based time ratio {(gr[1] + gr[2]) / (gb[0][1] + gb[0][2]):.1f}")


if __name__ == "__main__":
    main()
