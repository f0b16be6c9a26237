"""How quickly the explorer answers a slider move, from the server's side.

For each system: a shape slider and a harmonic amplitude slider are set as a
browser would (Meshcat's slider value changes), and the time of the
explorer's next ``step`` (read the controls, recompute, redraw the robot,
the trail and the card) is measured. Prints the median and worst times of
``--moves`` moves and their ratio to the 0.2 s the explorer aims for.

    python benchmarks/explorer.py [--systems swimmer_12 cassie_full] [--moves 10]
"""

import argparse
import time

import numpy as np

from drake_geomp.app import open_meshcat, starting_gait
from drake_geomp.mechanics import load_system
from drake_geomp.visualization import Explorer, free_port

TARGET_S = 0.2


def step_time(explorer, slider, value) -> float:
    explorer.meshcat.SetSliderValue(slider, value)
    start = time.perf_counter()
    explorer.step()
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--systems", nargs="+", default=["swimmer_3", "swimmer_12", "cassie_full"])
    parser.add_argument("--moves", type=int, default=10)
    args = parser.parse_args(argv)
    meshcat = open_meshcat(free_port())
    print(f"{'system':14s} {'slider':14s} {'median [s]':>10s} {'worst [s]':>10s} {'worst / 0.2 s':>14s}")
    for name in args.systems:
        system = load_system(name)
        gait, _ = starting_gait(system, None)
        explorer = Explorer(system, gait, meshcat, "unused.json")
        explorer.step()
        lo, hi = explorer.system.shape_lower[0], explorer.system.shape_upper[0]
        lo, hi = (lo, hi) if np.isfinite(lo) and np.isfinite(hi) else (-1.0, 1.0)
        shape_values = np.linspace(0.7 * lo + 0.3 * hi, 0.3 * lo + 0.7 * hi, args.moves)
        cases = {system.shape_names[0]: shape_values, "amplitude 1": np.linspace(0.8, 1.1, args.moves)}
        for slider, values in cases.items():
            times = np.array([step_time(explorer, slider, v) for v in values])
            print(f"{name:14s} {slider:14s} {np.median(times):10.3f} {times.max():10.3f} {times.max() / TARGET_S:14.2f}")


if __name__ == "__main__":
    main()
