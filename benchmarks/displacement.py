"""Time of one period's exact displacement: fast Magnus integrator vs Drake Simulator.

For each swimmer and Cassie model, a reference gait; prints the wall time of
the fixed-step Magnus integrator (sampling the connection included) and of
the error-controlled Drake Simulator, their ratio, and their difference.

    python benchmarks/displacement.py [--repeats 3]
"""

import argparse
import time

import numpy as np

from drake_geomp.geometry import DEFAULT_STEPS, fast_displacement
from drake_geomp.mechanics import load_system
from drake_geomp.optimization import reference_gait
from drake_geomp.simulation import group_coords, simulate_gait


def best(fn, repeats):
    out, times = None, []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return out, min(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--systems", nargs="*", default=["swimmer_3", "swimmer_6", "swimmer_9", "swimmer_12",
                                                          "cassie_reduced", "cassie_full"])
    args = parser.parse_args(argv)
    print(f"fast integrator: {DEFAULT_STEPS} steps, 6th-order Magnus, {3 * DEFAULT_STEPS} connection samples")
    print(f"{'system':16s} {'n':>3s} {'fast [s]':>9s} {'simulator [s]':>14s} {'speed-up':>9s} {'|difference|':>13s}")
    for name in args.systems:
        system = load_system(name)
        gait = reference_gait(system, 0.7)
        G_fast, t_fast = best(lambda: fast_displacement(system, gait), args.repeats)
        result, t_sim = best(lambda: simulate_gait(system, gait), 1)
        diff = np.abs(group_coords(system, G_fast) - group_coords(system, result.g_final)).max()
        print(f"{name:16s} {system.n:3d} {t_fast:9.4f} {t_sim:14.3f} {t_sim / t_fast:9.1f} {diff:13.2e}")


if __name__ == "__main__":
    main()
