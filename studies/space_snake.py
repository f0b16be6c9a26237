"""The space snake somersaulting in free fall: its optimal pitch gait, checked by Drake's multibody simulation.

The 20-link free-floating 3-D chain (``systems/space_snake_20.yaml``:
joints alternating pitch and yaw, zero momentum) is optimised from its
reference gait for a pure reorientation about its body y axis, with the
system file's half-turn symmetry (joints 1..10 free) and the band holding
roll and yaw near zero. Reported, all measured on the saved gait: the
efficiency (rotation per cycle / E1^(1/4), in the gait's optimal
coordinates), the rotation vector per cycle there and its angle from the y
axis, the phase-averaged axis of the net rotation in the original body frame
and its angle from y, the optimisation's wall time, evaluations and time per
evaluation, and the relative error of Drake's free-fall simulation (joints
tracking the gait, floating base free) against the exact reconstruction
after each number of periods.

Writes ``space_snake_20/gait.json`` and ``result.json`` (the optimisation
run) and ``space_snake.csv/.md``; ``--publish results`` copies the table
and the gait (``results/gaits/space_snake_20.json``) into the results
folder, with their provenance in ``results/provenance/space_snake.json``.

    python studies/space_snake.py --out out/space_snake [--publish results]
"""

import dataclasses as dc
import time
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import initial_gait, run_optimization, study_main
from drake_geomp.files import path_in, write_provenance, write_table
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system
from drake_geomp.optimization import GaitOptimizationOptions
from drake_geomp.simulation import simulate_free_fall
from drake_geomp.visualization import MeshcatRecording


@dc.dataclass
class Config:
    system: str = "space_snake_20"
    # Fourier order of the optimised gait (the reference gait has one harmonic, the others start at zero):
    # 2 harmonics of 10 free joints, 50 coefficients, against 90 at order 4.
    order: int = 2
    options: GaitOptimizationOptions = dc.field(default_factory=GaitOptimizationOptions)
    # Periods of each Drake free-fall run.
    periods: List[int] = dc.field(default_factory=lambda: [1, 3])
    # Save a Meshcat recording (HTML) of each free-fall run (not published).
    record: bool = False
    random_seed: int = 0


def axis_angle_deg(vector, k: int) -> float:
    """Angle [deg] between a rotation vector and the body axis k (0 x, 1 y, 2 z)."""
    v = np.asarray(vector, float)
    return float(np.degrees(np.arctan2(np.linalg.norm(np.delete(v, k)), v[k])))


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    system = cached_system(config.system)
    k = system.direction_index
    seed = initial_gait(system, "circle", k).with_order(config.order)
    summary = run_optimization(system, seed, path_in(output_dir, system.name), options=config.options,
                               init_label="reference gait", overwrite=True)
    gait = Gait.load(Path(summary["out_dir"]) / "gait.json")
    evaluations = summary["evaluations"]
    row = {"system": system.name, "n": system.n, "free_variables": int(system.n - len(system.symmetry_pairs)),
           "order": gait.order, "direction": summary["direction"], "outcome": summary["outcome"],
           "efficiency_exact": summary["efficiency_exact"], "efficiency_cbvi": summary["efficiency_cbvi"],
           "rotation_vector_per_cycle": " ".join(f"{v:.6f}" for v in summary["displacement_exact"]),
           "optimal_frame_axis_angle_deg": axis_angle_deg(summary["displacement_exact"], k),
           "axis_angle_deg": summary["rotation_axis_angle_deg"], "effort_E1": summary["effort"],
           "evaluations": evaluations, "wall_time_s": summary["wall_time_s"],
           "time_per_evaluation_s": summary["wall_time_s"] / max(evaluations, 1)}
    start = time.perf_counter()
    for periods in config.periods:
        html = path_in(output_dir, f"{system.name}_{periods}_periods", ".html") if config.record else None
        res = simulate_free_fall(system, gait, periods, recording=MeshcatRecording(html) if html else None)
        row[f"free_fall_relative_error_{periods}_periods"] = res.relative_error
        row[f"free_fall_max_momentum_{periods}_periods"] = res.max_momentum
        print(f"[{time.perf_counter() - start:6.1f}s] free fall x{periods}: relative rotation error "
              f"{res.relative_error:.2e}, tracking {res.max_tracking_error:.1e} rad", flush=True)
    write_table(output_dir, "space_snake", [row])
    return row


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/space_snake")


if __name__ == "__main__":
    main()
