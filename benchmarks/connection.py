"""Time per shape point of the local connection A, and of A with dA/dr.

Swimmers of 3 to 24 links (built for the purpose), 64 random shape points
each, evaluated in one batch. Prints the times, their ratio, and the growth
exponent p of time ~ n^p fitted over the shape dimension n.

    python benchmarks/connection.py [--points 64] [--repeats 3]
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from drake_geomp.mechanics.locomotion_system import LocomotionSystem
from drake_geomp.mechanics.model_builders import chain_urdf, swimmer_config


def build_swimmer(n_links, folder):
    path = Path(folder) / f"swimmer_{n_links}.urdf"
    path.write_text(chain_urdf(f"swimmer_{n_links}", n_links))
    return LocomotionSystem(swimmer_config(n_links, str(path)))


def best_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=64)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--links", type=int, nargs="+", default=[3, 6, 9, 12, 18, 24])
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        print(f"{'links':>5} {'n':>3} {'A [ms/pt]':>10} {'A+dA [ms/pt]':>13} {'ratio':>6}")
        for N in args.links:
            system = build_swimmer(N, folder)
            shapes = rng.uniform(-1, 1, size=(args.points, system.n)) * min(1.0, 6.0 / N)
            t_A = best_time(lambda: system.evaluate(shapes, derivatives=False), args.repeats) / args.points
            t_dA = best_time(lambda: system.evaluate(shapes, derivatives=True), args.repeats) / args.points
            rows.append((system.n, t_A, t_dA))
            print(f"{N:5d} {system.n:3d} {t_A * 1e3:10.4f} {t_dA * 1e3:13.4f} {t_dA / t_A:6.2f}")
    n = np.array([r[0] for r in rows], float)
    for label, col in (("A", 1), ("A+dA", 2)):
        t = np.array([r[col] for r in rows])
        slope = np.polyfit(np.log(n), np.log(t), 1)[0]
        print(f"growth exponent of {label}: time ~ n^{slope:.2f}")


if __name__ == "__main__":
    main()
